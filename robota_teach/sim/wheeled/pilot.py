"""The teacher robot's planner: turns, drives to points, pauses, always through recorded acts.

A pilot steers the teacher robot of a :class:`WheeledWorld` with drive commands. When it
teaches the action vocabulary it gives each command as the action's word (the word drives the
teacher's motors through its fixed radio -> motor connections, and the learner hears it);
otherwise it drives silently (``LeaderDriven``). It plans with the teacher's true pose (a
scripted teacher knows where it is); the learner knows nothing of the plan.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from robota_teach.core.wheeled.events import LeaderDriven, WordSpoken
from robota_teach.core.wheeled.network import TEACHER_AVOIDANCE_TICKS
from robota_teach.sim.wheeled.arena import Arena, Pose, Rect
from robota_teach.sim.wheeled.body import ROBOT_RADIUS, TEACHER_DRIVE, wrap
from robota_teach.sim.wheeled.world import WheeledWorld

TURN_TOLERANCE = math.radians(2.0)
MOVE_LIMIT = 600  # ticks one straight drive may take at most
WALL_MARGIN = 35.0  # cm between a planned point and a wall
BOX_MARGIN = 30.0  # cm between a planned path and the box
LEARNER_CLEARANCE = 2 * ROBOT_RADIUS + 10.0  # cm between the teacher's way and the learner
MAX_TURN = math.radians(110.0)  # sharper turns are made through a point to one side
REAIM_EVERY = 25  # ticks between checks that a silent drive is still on course
WAIT_AT = 60.0  # cm: a driving teacher whose learner is this far behind stops and waits ...
RESUME_AT = 45.0  # ... until it is this close again (or WAIT_LIMIT ticks have passed)
WAIT_LIMIT = 200


class Pilot:
    def __init__(self, world: WheeledWorld, speak_actions: bool = False,
                 waits: bool = True) -> None:
        self.world = world
        self.speak_actions = speak_actions
        self.waits = waits
        self.action_words = {w.means.split(":", 1)[1]: w.word
                             for w in world.vocabulary.of("actions")}
        self.visits: dict[str, int] = {}  # how often each cardinal point was shown

    @property
    def pose(self) -> Pose:
        return self.world.sim.teacher.pose

    def step(self, ticks: int = 1) -> None:
        self.world.advance(self.world.clock + ticks)

    def command(self, command: str) -> None:
        word = self.action_words.get(command) if self.speak_actions else None
        if word is not None:
            self.world.act(WordSpoken(word, "teacher"))
        else:
            self.world.act(LeaderDriven(command))

    def latency(self) -> int:
        """Ticks from a command to the motor running it."""
        return 3 if self.speak_actions else 2

    def turn_to(self, heading: float) -> None:
        """Turn in place to ``heading``; a correction smaller than the turn the motor makes
        before a stop takes effect is not made."""
        error = wrap(heading - self.pose.heading)
        early = TEACHER_DRIVE.turn_rad * (self.latency() - 0.5)
        if abs(error) <= max(TURN_TOLERANCE, early):
            return
        self.command("turn_left" if error > 0 else "turn_right")
        for _ in range(int(math.pi / TEACHER_DRIVE.turn_rad) + 20):
            now = wrap(heading - self.pose.heading)
            if abs(now) <= early or now * error < 0:
                break
            self.step()
        self.command("stop")
        self.step(self.latency())

    def go_to(self, x: float, y: float, until: Callable[[], bool] | None = None) -> str:
        """Drive to (x, y). Returns ``reached``; ``until`` when that condition came true on
        the way (the teacher is left moving); ``contact`` when it bumped into something (the
        avoidance reflex is left to finish); ``blocked`` when it stopped short. A target behind
        the teacher is reached through points to one side, so it never turns back onto the
        learner following it."""
        for _ in range(3):
            p = self.pose
            turn = wrap(math.atan2(y - p.y, x - p.x) - p.heading)
            if abs(turn) <= MAX_TURN:
                break
            side = 1.0 if turn > 0 else -1.0
            via = None
            for reach in (60.0, 40.0, 25.0):
                angle = p.heading + side * math.radians(80.0)
                point = (p.x + reach * math.cos(angle), p.y + reach * math.sin(angle))
                if clear_path(self.world.arena, p.x, p.y, *point):
                    via = point
                    break
            if via is None:
                break
            outcome = self._drive(*via, until)
            if outcome != "reached":
                return outcome
        return self._drive(x, y, until)

    def _drive(self, x: float, y: float, until: Callable[[], bool] | None) -> str:
        side = self._around_learner(x, y)
        if side is not None:
            outcome = self._straight(*side, until)
            if outcome != "reached":
                return outcome
        return self._straight(x, y, until)

    def _straight(self, x: float, y: float, until: Callable[[], bool] | None) -> str:
        self.turn_to(math.atan2(y - self.pose.y, x - self.pose.x))
        if self.world.sim.teacher.command != "move":
            self.command("move")
        early = TEACHER_DRIVE.move_cm * (self.latency() - 0.5)
        outcome = "blocked"
        for waited in range(MOVE_LIMIT):
            p = self.pose
            ahead = (x - p.x) * math.cos(p.heading) + (y - p.y) * math.sin(p.heading)
            if ahead <= early:  # level with the target (drift may carry it a little aside)
                outcome = "reached"
                break
            if self.touching():
                self.step(TEACHER_AVOIDANCE_TICKS)  # the reflex backs off, turns away and stops
                return "contact"
            if until is not None and until():
                return "until"
            if waited > self.latency() and self.world.sim.teacher.command != "move":
                break
            if self._learner_ahead():  # it came round in front: stop rather than bump it
                break
            if not self.speak_actions and waited % REAIM_EVERY == REAIM_EVERY - 1 \
                    and self._off_course(x, y):
                return self._straight(x, y, until)
            if self.waits and self.world.sim.distance() > WAIT_AT:
                self._wait_for_learner()
            self.step()
        self.command("stop")
        self.step(self.latency())
        return outcome

    def _wait_for_learner(self) -> None:
        """Stop until the learner, left behind, has come close again; then drive on. Silent
        even while the teacher names its actions: the pause is not an action it teaches."""
        self.world.act(LeaderDriven("stop"))
        for _ in range(WAIT_LIMIT):
            if self.world.sim.distance() <= RESUME_AT:
                break
            self.step()
        self.world.act(LeaderDriven("move"))
        self.step(2)

    def _off_course(self, x: float, y: float) -> bool:
        """Drifted so far aside that the target would be missed: stop, turn, go on."""
        p = self.pose
        dx, dy = x - p.x, y - p.y
        aside = abs(-dx * math.sin(p.heading) + dy * math.cos(p.heading))
        return aside > 6.0 and math.hypot(dx, dy) > 30.0

    def _learner_ahead(self) -> bool:
        me, other = self.pose, self.world.sim.learner.pose
        gap = math.hypot(other.x - me.x, other.y - me.y)
        bearing = wrap(math.atan2(other.y - me.y, other.x - me.x) - me.heading)
        return gap < 2 * ROBOT_RADIUS + 12.0 and abs(bearing) < math.radians(70.0)

    def _around_learner(self, x: float, y: float) -> tuple[float, float] | None:
        """A point beside the learner when the straight way to (x, y) runs through it."""
        me, other = self.pose, self.world.sim.learner.pose
        if _point_to_segment(other.x, other.y, me.x, me.y, x, y) >= LEARNER_CLEARANCE:
            return None
        away = math.atan2(other.y - me.y, other.x - me.x)
        best = None
        for side in (1.0, -1.0):
            angle = away + side * math.radians(75.0)
            point = (me.x + 40.0 * math.cos(angle), me.y + 40.0 * math.sin(angle))
            if clear_path(self.world.arena, me.x, me.y, *point):
                room = _point_to_segment(other.x, other.y, point[0], point[1], x, y)
                if best is None or room > best[0]:
                    best = (room, point)
        return None if best is None else best[1]

    def pause(self, ticks: int) -> None:
        if ticks > 0:
            self.step(ticks)

    def touching(self) -> bool:
        return bool({"bumper:left", "bumper:right"} & self.world.sim.teacher_bits.on)


def clear_path(arena: Arena, x0: float, y0: float, x1: float, y1: float,
               margin: float = BOX_MARGIN) -> bool:
    """The segment stays off the walls and ``margin`` away from the box."""
    inner = WALL_MARGIN - 10.0
    for x, y in ((x0, y0), (x1, y1)):
        if not (inner <= x <= arena.width - inner and inner <= y <= arena.height - inner):
            return False
    if arena.box is None:
        return True
    start = segment_to_rect(arena.box, x0, y0, x0, y0)
    need = min(margin + ROBOT_RADIUS, start - 0.5)  # leaving from beside the box is fine
    return segment_to_rect(arena.box, x0, y0, x1, y1) >= need and \
        segment_to_rect(arena.box, x1, y1, x1, y1) >= margin + ROBOT_RADIUS


def segment_to_rect(rect: Rect, x0: float, y0: float, x1: float, y1: float) -> float:
    """Smallest distance from a segment to a rectangle (sampled every 2 cm)."""
    steps = max(1, int(math.hypot(x1 - x0, y1 - y0) / 2.0))
    best = math.inf
    for k in range(steps + 1):
        x, y = x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps
        cx = min(max(x, rect.x), rect.x + rect.width)
        cy = min(max(y, rect.y), rect.y + rect.height)
        best = min(best, math.hypot(x - cx, y - cy))
    return best


def _point_to_segment(px: float, py: float, x0: float, y0: float, x1: float,
                      y1: float) -> float:
    dx, dy = x1 - x0, y1 - y0
    length2 = dx * dx + dy * dy
    k = 0.0 if length2 == 0 else max(0.0, min(1.0, ((px - x0) * dx + (py - y0) * dy) / length2))
    return math.hypot(px - x0 - k * dx, py - y0 - k * dy)
