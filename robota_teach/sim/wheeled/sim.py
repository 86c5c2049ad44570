"""Two wheeled robots in one arena: motion, sensing and the learner's odometry, tick by tick.

``step(tick, noise)`` moves both robots by their latched commands and returns the sensor bits
that changed on each (their event detectors' output). Every tick draws the same number of
normals (``NOISE_PER_TICK``) from the world's Generator, so the draws never depend on what
happened. The learner's odometry integrates its measured wheel travel along its compass heading
from its start point; the locator turns that estimate into place units when a landmark feature
turns on (see ``core/wheeled/place.py``).
"""

from __future__ import annotations

import math

from robota_teach.core.wheeled.network import AVOIDANCE_TICKS
from robota_teach.core.wheeled.place import PlaceCode
from robota_teach.core.wheeled.units import FEATURE_UNITS
from robota_teach.sim.wheeled import body as B
from robota_teach.sim.wheeled.arena import Arena, Pose
from robota_teach.sim.wheeled.sensing import (
    Detector,
    beacon_state,
    compass_point,
    incline_state,
)

NOISE_PER_TICK = 13
Changes = list[tuple[str, int]]


class WheeledSim:
    def __init__(self, arena: Arena, place: PlaceCode, learner_units: list[str],
                 teacher_units: list[str]) -> None:
        self.arena, self.place = arena, place
        self.teacher = B.Robot(arena.teacher, B.TEACHER_DRIVE)
        self.learner = B.Robot(arena.learner, B.LEARNER_DRIVE)
        self.estimate = (0.0, 0.0)  # the learner's odometric position, from its start
        self.learner_bits = Detector({u: n for n, u in enumerate(learner_units)})
        self.teacher_bits = Detector({u: n for n, u in enumerate(teacher_units)})
        self.inhibited_until = -1
        self._beacon: str | None = None
        self._place: tuple[str, ...] | None = None

    def step(self, tick: int, noise: list[float]) -> tuple[Changes, Changes]:
        """One tick: motion, then both robots' sensing; (teacher changes, learner changes)."""
        B.step_motion(self.teacher, [self.learner.pose], self.arena, noise[0:3])
        travelled = B.step_motion(self.learner, [self.teacher.pose], self.arena, noise[3:6])
        heading = self.learner.pose.heading + B.COMPASS_NOISE * noise[7]
        measured = travelled * (1.0 + B.ODOMETRY_NOISE * noise[6])
        ex, ey = self.estimate
        self.estimate = (ex + measured * math.cos(heading), ey + measured * math.sin(heading))
        teacher = self._common_bits(self.teacher.pose, self.learner.pose, self.teacher_bits,
                                    self.teacher.pose.heading + B.COMPASS_NOISE * noise[8],
                                    noise[11])
        learner = self._common_bits(self.learner.pose, self.teacher.pose, self.learner_bits,
                                    heading, noise[12])
        learner |= self._beacon_bits(tick, learner, noise[9], noise[10])
        learner |= self._place_bits(learner)
        return self.teacher_bits.update(teacher), self.learner_bits.update(learner)

    def _common_bits(self, pose: Pose, other: Pose, detector: Detector, compass_heading: float,
                     incline_noise: float) -> set[str]:
        bits = set()
        left, right = B.bumpers(pose, [other], self.arena)
        if left:
            bits.add("bumper:left")
        if right:
            bits.add("bumper:right")
        bearing = B.compass_bearing(compass_heading)
        bits.add("compass:" + compass_point(bearing, detector.value("compass:")))
        slope = B.pitch(self.arena, pose) + B.INCLINE_NOISE * incline_noise
        bits.add("incline:" + incline_state(slope, detector.value("incline:")))
        if B.under_lamp(self.arena, pose):
            bits.add("light:bright")
        if B.on_foil(self.arena, pose):
            bits.add("floor:aluminium")
        return bits

    def _beacon_bits(self, tick: int, bits: set[str], bearing_noise: float,
                     range_noise: float) -> set[str]:
        """The following behaviour's sensor; inhibited while obstacle avoidance runs."""
        pressed = {"bumper:left", "bumper:right"} & bits
        if pressed - self.learner_bits.on:
            self.inhibited_until = tick + AVOIDANCE_TICKS
        if tick < self.inhibited_until:
            self._beacon = None
            return set()
        me, teacher = self.learner.pose, self.teacher.pose
        bearing = B.wrap(math.atan2(teacher.y - me.y, teacher.x - me.x) - me.heading)
        bearing += B.BEACON_BEARING_NOISE * bearing_noise
        facing = B.wrap(teacher.heading - me.heading) + B.BEACON_BEARING_NOISE * bearing_noise
        distance = math.hypot(teacher.x - me.x, teacher.y - me.y)
        distance *= 1.0 + B.BEACON_RANGE_NOISE * range_noise
        self._beacon = beacon_state(bearing, distance, facing, self._beacon)
        return {"beacon:" + self._beacon}

    def _place_bits(self, bits: set[str]) -> set[str]:
        """The landmark locator: polar co-ordinates while a landmark feature is sensed."""
        if not any(u in bits for u in FEATURE_UNITS):
            self._place = None
            return set()
        if self._place is None:
            self._place = self.place.encode(*self.estimate)
        return set(self._place)

    def distance(self) -> float:
        """Centre-to-centre distance between the two robots, cm."""
        t, s = self.teacher.pose, self.learner.pose
        return math.hypot(t.x - s.x, t.y - s.y)
