"""How the teacher robot shows each vocabulary once (one round), leading the learner around.

A round is a few *episodes*; in each the teacher names one thing while the learner, following,
comes to sense or do it too. Between episodes both robots stand still for longer than the
learner's memory span (``quiet``), so the learner never associates one episode's word with
another episode's percept: what the teacher said last has faded before the next word (the
doll's lessons pause a memory span between trials for the same reason). Before an episode the
teacher waits until the learner has caught up and stopped.

- ``actions``: a turn (45 to 130 degrees, towards free space), a short silent drive that
  lines the learner up behind, then a move (80 to 150 cm); the turn and the move are said as
  their words and ended with ``stop``; the words drive the teacher's motors (its fixed
  radio -> motor connections), and the learner, following, does the same;
- ``compass``: a quarter turn to face a cardinal point with room ahead, then a short drive;
  the teacher names the point its compass reaches (fixed compass -> radio);
- ``inclination``: a crossing of the hill along a random chord, stopping after each change of
  slope once the teacher has driven on far enough for the learner to feel it too;
- ``landmarks``: every landmark once, in random order: the teacher bumps into the box and goes
  round its corner, and drives across the lamp's light and the foil, naming each when it
  senses it (fixed feature -> radio).

Randomness comes from the Generator passed in (the teacher's own, not the world's).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from robota_teach.sim.wheeled.arena import Arena
from robota_teach.sim.wheeled.pilot import WALL_MARGIN, Pilot, clear_path

SETTLE = 6  # ticks of stillness after a turn that is not an episode of its own
QUIET_MARGIN = 10  # ticks beyond the learner's memory span between two episodes
CATCH_UP = 150  # ticks the teacher waits at most for the learner to stop behind it
KEEP_UP = 60  # ticks the touring teacher waits at most for the learner to come close
CROSSING = 40.0  # cm beyond a hill's foot where a crossing starts and ends
LANDMARK_RUN = 45.0  # cm the teacher runs up to and past a lamp or a foil
FOLLOW_ON = 60.0  # cm the teacher drives on after a change of slope before it stops
CORNER_GAP = 12.0  # cm from the box's corner where the teacher touches its face
LINE_UP = 70.0  # cm of silent driving that lines the learner up behind the teacher


def quiet(pilot: Pilot) -> None:
    """Let the learner catch up and stop, then stand still longer than its memory span."""
    caught_up(pilot)
    pilot.pause(pilot.world.net.memory_ticks + QUIET_MARGIN)


def caught_up(pilot: Pilot) -> None:
    """Wait (a while at most) until the learner has stopped close behind."""
    for _ in range(CATCH_UP):
        if pilot.world.sim.learner.command == "stop" and pilot.world.sim.distance() < 90.0:
            return
        pilot.step()


def _inside(arena: Arena, x: float, y: float) -> bool:
    m = WALL_MARGIN
    return m <= x <= arena.width - m and m <= y <= arena.height - m


def open_ground(pilot: Pilot) -> tuple[float, float]:
    """The nearest of the arena's quarter centres the teacher can drive to in a straight line
    (where it goes when it finds no other way)."""
    arena, p = pilot.world.arena, pilot.pose
    hubs = [(arena.width * fx, arena.height * fy) for fx in (0.25, 0.75) for fy in (0.25, 0.75)]
    hubs.sort(key=lambda h: math.hypot(h[0] - p.x, h[1] - p.y))
    free = [h for h in hubs if clear_path(arena, p.x, p.y, *h, margin=5.0)]
    return (free or hubs)[0]


def random_point(arena: Arena, rng: np.random.Generator, x0: float, y0: float,
                 near: float, far: float, heading: float | None = None,
                 turn: tuple[float, float] = (0.0, math.pi)) -> tuple[float, float] | None:
    """A free point ``near`` to ``far`` cm away, reachable in a straight line; with
    ``heading``, one needing a turn whose size lies in ``turn`` (signed: + left)."""
    for _ in range(200):
        base, spread = (0.0, (-math.pi, math.pi)) if heading is None else (heading, turn)
        angle = base + rng.uniform(*spread)
        dist = rng.uniform(near, far)
        x, y = x0 + dist * math.cos(angle), y0 + dist * math.sin(angle)
        if _inside(arena, x, y) and clear_path(arena, x0, y0, x, y):
            return x, y
    return None


def actions_round(pilot: Pilot, rng: np.random.Generator) -> None:
    sides = [1.0, -1.0]
    rng.shuffle(sides)
    for side in sides:
        p = pilot.pose
        low, high = math.radians(45.0), math.radians(130.0)
        span = (low, high) if side > 0 else (-high, -low)
        target = random_point(pilot.world.arena, rng, p.x, p.y, 80.0, 150.0, p.heading, span)
        if target is None:  # no room on that side: turn the other way
            target = random_point(pilot.world.arena, rng, p.x, p.y, 80.0, 150.0, p.heading,
                                  (-span[1], -span[0]))
        if target is None:  # cornered: out into the open first (silently), then next time
            _silently(pilot, lambda: pilot.go_to(*open_ground(pilot)))
            quiet(pilot)
            continue
        caught_up(pilot)
        heading = math.atan2(target[1] - p.y, target[0] - p.x)
        pilot.turn_to(heading)
        quiet(pilot)
        _line_up(pilot, heading, target)
        pilot.go_to(*target)
        quiet(pilot)


def _line_up(pilot: Pilot, heading: float, target: tuple[float, float]) -> None:
    """A short silent drive along ``heading``, so the learner ends up straight behind the
    teacher before the move is named (else it would first turn to face it again)."""
    p = pilot.pose
    reach = min(LINE_UP, max(0.0, math.hypot(target[0] - p.x, target[1] - p.y) - 40.0))
    if reach > 10.0:
        _silently(pilot, lambda: pilot.go_to(p.x + reach * math.cos(heading),
                                             p.y + reach * math.sin(heading)))
        quiet(pilot)


def _silently(pilot: Pilot, drive: Callable[[], object]) -> None:
    speaking, pilot.speak_actions = pilot.speak_actions, False
    try:
        drive()
    finally:
        pilot.speak_actions = speaking


def compass_round(pilot: Pilot, rng: np.random.Generator, turns: int = 4) -> None:
    seen = pilot.world.sim.teacher_bits
    for _ in range(turns):
        p = pilot.pose
        facing = round(p.heading / (math.pi / 2)) * (math.pi / 2)
        options = [facing + math.pi / 2, facing - math.pi / 2]
        rng.shuffle(options)
        options.sort(key=lambda h: pilot.visits.get(_point(h), 0))
        for heading, dist in [(h, d) for d in (rng.uniform(50.0, 90.0), 35.0) for h in options]:
            x, y = p.x + dist * math.cos(heading), p.y + dist * math.sin(heading)
            if _inside(pilot.world.arena, x, y) and clear_path(pilot.world.arena, p.x, p.y, x, y):
                caught_up(pilot)
                pilot.turn_to(heading)
                pilot.pause(SETTLE)
                pilot.go_to(x, y)
                quiet(pilot)
                point = seen.value("compass:")
                pilot.visits[point or ""] = pilot.visits.get(point or "", 0) + 1
                break


def _point(heading: float) -> str:
    bearing = (90.0 - math.degrees(heading)) % 360.0
    return "NESW"[int(((bearing + 45.0) % 360.0) // 90.0)]


def inclination_round(pilot: Pilot, rng: np.random.Generator) -> None:
    arena = pilot.world.arena
    for hill in arena.hills:
        reach = hill.radius + CROSSING
        for _ in range(50):
            angle = rng.uniform(-math.pi, math.pi)
            offset = rng.uniform(-0.5, 0.5) * hill.top
            ux, uy = math.cos(angle), math.sin(angle)
            sx, sy = hill.x - reach * ux - offset * uy, hill.y - reach * uy + offset * ux
            ex, ey = hill.x + reach * ux - offset * uy, hill.y + reach * uy + offset * ux
            if all(_inside(arena, x, y) for x, y in ((sx, sy), (ex, ey))) and \
                    clear_path(arena, sx, sy, ex, ey) and \
                    clear_path(arena, pilot.pose.x, pilot.pose.y, sx, sy):
                pilot.go_to(sx, sy)
                quiet(pilot)
                _cross(pilot, ex, ey)
                break


def _cross(pilot: Pilot, x: float, y: float) -> None:
    """Drive to (x, y); after each change of the teacher's slope, drive on FOLLOW_ON cm (so the
    learner behind it feels it too), stop and stand quiet."""
    detector = pilot.world.sim.teacher_bits
    for _ in range(8):
        caught_up(pilot)
        start = detector.value("incline:")

        def changed(slope: str | None = start) -> bool:
            return detector.value("incline:") != slope

        if pilot.go_to(x, y, until=changed) != "until":
            break
        p = pilot.pose
        run = min(FOLLOW_ON, math.hypot(x - p.x, y - p.y))
        pilot.go_to(p.x + run * math.cos(p.heading), p.y + run * math.sin(p.heading))
        quiet(pilot)
    quiet(pilot)


Still = Callable[[Pilot], None]


def landmarks_round(pilot: Pilot, rng: np.random.Generator) -> None:
    arena = pilot.world.arena
    kinds = list(arena.landmarks())
    rng.shuffle(kinds)
    for kind in kinds:
        caught_up(pilot)
        visit(pilot, kind, rng, quiet)
        quiet(pilot)


def tour_round(pilot: Pilot, rng: np.random.Generator) -> None:
    """The landmarks in a fixed order and by the same ways each time (the choices are drawn
    from a Generator seeded afresh for each landmark), without standing still, so that the
    learner can record how long it takes from each to the next."""
    for n, kind in enumerate(pilot.world.arena.landmarks()):
        visit(pilot, kind, np.random.default_rng(n), _keep_up)


def _keep_up(pilot: Pilot) -> None:
    """Wait, a little at most, for the learner to come within following distance."""
    for _ in range(KEEP_UP):
        if pilot.world.sim.distance() < 60.0:
            return
        pilot.step()


def visit(pilot: Pilot, kind: str, rng: np.random.Generator, still: Still) -> None:
    if kind == "box":
        visit_box(pilot, rng, still)
    else:
        visit_area(pilot, kind, rng, still)


def visit_area(pilot: Pilot, kind: str, rng: np.random.Generator, still: Still) -> None:
    """Drive straight across the lamp's light or the foil, through its centre (first out into
    the open if no straight way to the start of the run is free)."""
    arena = pilot.world.arena
    position = arena.landmark_position(kind)
    assert position is not None
    cx, cy = position
    for _ in range(4):
        run = _area_run(arena, pilot.pose.x, pilot.pose.y, cx, cy, rng)
        if run is not None:
            (sx, sy), (ex, ey) = run
            pilot.go_to(sx, sy)
            still(pilot)
            pilot.go_to(ex, ey)
            return
        detour = random_point(arena, rng, pilot.pose.x, pilot.pose.y, 40.0, 120.0)
        pilot.go_to(*(detour or open_ground(pilot)))


def _area_run(arena: Arena, x: float, y: float, cx: float, cy: float,
              rng: np.random.Generator) -> tuple[tuple[float, float], tuple[float, float]] | None:
    for _ in range(40):
        angle = rng.uniform(-math.pi, math.pi)  # from all sides, so places average out
        ux, uy = math.cos(angle), math.sin(angle)
        start = (cx - 1.6 * LANDMARK_RUN * ux, cy - 1.6 * LANDMARK_RUN * uy)
        end = (cx + LANDMARK_RUN * ux, cy + LANDMARK_RUN * uy)
        if _inside(arena, *start) and _inside(arena, *end) and \
                clear_path(arena, x, y, *start) and clear_path(arena, *start, *end):
            return start, end
    return None


def visit_box(pilot: Pilot, rng: np.random.Generator, still: Still) -> None:
    """Bump into the middle of the box's nearest face, then go round its corner."""
    arena = pilot.world.arena
    box = arena.box
    assert box is not None
    cx, cy = box.centre
    p = pilot.pose
    faces = [  # (outward normal angle, face centre)
        (0.0, (box.x + box.width, cy)), (math.pi, (box.x, cy)),
        (math.pi / 2, (cx, box.y + box.height)), (-math.pi / 2, (cx, box.y)),
    ]
    faces.sort(key=lambda f: math.hypot(p.x - f[1][0], p.y - f[1][1]))
    for normal, (fx, fy) in faces:
        nx, ny = math.cos(normal), math.sin(normal)
        ax, ay = fx + 70.0 * nx, fy + 70.0 * ny
        if not _inside(arena, ax, ay) or not clear_path(arena, p.x, p.y, ax, ay, 10.0):
            continue
        # Touch the face near its left-hand end (as the teacher sees it): a contact dead
        # ahead turns it left, so it then has only a short way along the face to the corner.
        half = (box.height if abs(nx) > 0.5 else box.width) / 2
        lx, ly = math.cos(normal - math.pi / 2), math.sin(normal - math.pi / 2)
        fx, fy = fx + (half - CORNER_GAP) * lx, fy + (half - CORNER_GAP) * ly
        ax, ay = ax + (half - CORNER_GAP) * lx, ay + (half - CORNER_GAP) * ly
        pilot.go_to(ax, ay)
        still(pilot)
        pilot.go_to(fx, fy, until=pilot.touching)
        pilot.pause(SETTLE)
        _round_corner(pilot, normal, fx, fy, rng)
        return


def _round_corner(pilot: Pilot, normal: float, fx: float, fy: float,
                  rng: np.random.Generator) -> None:
    """Along the face (14 cm off it) the way the avoidance reflex turned the teacher, past the
    corner, then along the next face: a learner cutting the corner behind it bumps the box.
    (fx, fy) is where the teacher touched the face."""
    nx, ny = math.cos(normal), math.sin(normal)
    off = 14.0
    heading = pilot.pose.heading
    side = 1.0 if math.cos(heading - normal - math.pi / 2) >= 0 else -1.0
    tx, ty = math.cos(normal + side * math.pi / 2), math.sin(normal + side * math.pi / 2)
    to_end = CORNER_GAP if side < 0 else 2 * _half_face(pilot, normal) - CORNER_GAP
    corner = (fx + nx * off + tx * (to_end + off), fy + ny * off + ty * (to_end + off))
    beyond = (corner[0] - nx * 40.0, corner[1] - ny * 40.0)
    for point in (corner, beyond):
        if not _inside(pilot.world.arena, *point):
            return
        pilot.go_to(*point)


def _half_face(pilot: Pilot, normal: float) -> float:
    box = pilot.world.arena.box
    assert box is not None
    return (box.height if abs(math.cos(normal)) > 0.5 else box.width) / 2
