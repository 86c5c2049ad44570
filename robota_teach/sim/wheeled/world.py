"""A simulated wheeled session: two robots, their event detectors and networks, driven by acts.

Data flow of one tick ``t``: both robots move by their latched motor commands; their sensors
are read and the detectors forward the changes (``TeacherSensed``, ``LearnerSensed``) and the
motor changes (``TeacherActed``, ``LearnerActed``: a command fired at ``t - 1`` runs from
``t``); the teacher's network takes its rises, the words said to it and its drive commands,
and fires (action words -> motors, percepts -> words); words go on the air through the
teacher's noisy transmitter (``RadioSent``); the learner's network (the memory fold) takes its
rises and the words heard and fires (following and avoidance -> motors; in a run, recall ->
words it sends). Acts (``WordSpoken``, ``LeaderDriven``, ``TimePassed``, ``TeacherConfigured``)
take no time; lesson bookkeeping neither.

``replay`` rebuilds a world from a stored stream by re-applying its acts, and checks that the
regenerated events equal the stored ones, so a command always starts from the true state.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from robota_teach.core.drama import Drama
from robota_teach.core.errors import RobotaTeachError
from robota_teach.core.events import DomainEvent, NewEvent, StoredEvent
from robota_teach.core.retraction import BOOKKEEPING as MEMORY_EDITS  # about the memory
from robota_teach.core.robota.fold import NetworkDriver
from robota_teach.core.session import SessionStarted
from robota_teach.core.wheeled import fold, network
from robota_teach.core.wheeled.events import (
    DERIVED,
    LeaderDriven,
    LearnerActed,
    LearnerSensed,
    RadioSent,
    TeacherActed,
    TeacherConfigured,
    TeacherSensed,
    TimePassed,
    WordSpoken,
)
from robota_teach.core.wheeled.units import modality, motor_unit
from robota_teach.core.wheeled.vocabulary import Vocabulary
from robota_teach.sim.wheeled.arena import Arena, Pose
from robota_teach.sim.wheeled.noise import Sending, transmit
from robota_teach.sim.wheeled.sim import NOISE_PER_TICK, WheeledSim

PRIORITY = ("back", "stop", "turn_left", "turn_right", "move")  # two commands in one tick


class ReplayMismatchError(RobotaTeachError):
    """A stored stream does not re-simulate to itself (a corrupted or foreign stream)."""


@dataclass(frozen=True)
class Sample:
    """Where both robots were at the end of a tick (kept for plots and following checks)."""

    tick: int
    teacher: Pose
    learner: Pose


class WheeledWorld:
    def __init__(self, started: SessionStarted, learner: Drama | None = None) -> None:
        settings = started.settings
        self.started = started
        self.vocabulary = Vocabulary.from_list(settings["vocabulary"])
        self.arena = Arena.from_dict(settings["world"])
        learner_net = learner if learner is not None else network.build_learner(settings)
        self.sim = WheeledSim(self.arena, network.place_code(settings),
                              list(learner_net.units), network.teacher_units(self.vocabulary))
        self.rng = np.random.default_rng(started.seed)
        self.fold = fold.FoldState(NetworkDriver(learner_net), record=self._learner_fired)
        if learner is not None:  # a recorded run: the trained learner recalls, learns nothing
            self.fold.driver = NetworkDriver(learner, learn=False, recall=True)
        self.noise, self.names = 0.0, tuple[str, ...]()
        self.teacher = NetworkDriver(network.build_teacher(settings, ()), learn=False)
        self.clock = 0
        self.log: list[NewEvent] = [NewEvent(started, 0)]
        self.samples: list[Sample] = []
        self.keep_samples = False
        self._said: list[tuple[str, str]] = []  # (word, speaker) said at the current clock
        self._driven: list[str] = []
        self._on_air: list[tuple[Sending, str]] = []  # late and extra words still to go out
        self._teacher_cmd: str | None = None  # fired at the tick before, runs from this one
        self._learner_cmd: str | None = None
        self._learner_words: list[str] = []

    # ---- building ---------------------------------------------------------------------------

    @classmethod
    def replay(cls, stream: list[StoredEvent]) -> WheeledWorld:
        if not stream or not isinstance(stream[0].event, SessionStarted):
            raise ReplayMismatchError("the stream does not start with SessionStarted")
        world = cls(stream[0].event)
        for stored in stream[1:]:
            if not isinstance(stored.event, DERIVED):
                world.act(stored.event, stored.tick)
        regenerated = [(e.event, e.tick) for e in world.log]
        if regenerated != [(s.event, s.tick) for s in stream]:
            raise ReplayMismatchError(
                f"session {world.started.name!r} does not replay to its stored events")
        return world

    @property
    def net(self) -> Drama:
        return self.fold.net

    # ---- acting ----------------------------------------------------------------------------

    def act(self, event: DomainEvent, tick: int | None = None) -> int:
        """Apply one act (or record bookkeeping) at ``tick`` (default, and never before: now)."""
        if isinstance(event, MEMORY_EDITS):  # about the memory, not the robots
            self.log.append(NewEvent(event, self.clock if tick is None else tick))
            return self.clock
        at = self.clock if tick is None else max(tick, self.clock)
        self.advance(at)
        self.log.append(NewEvent(event, at))
        if isinstance(event, WordSpoken):
            self._said.append((event.word, event.speaker))
        elif isinstance(event, LeaderDriven):
            self._driven.append(event.command)
        elif isinstance(event, TeacherConfigured):
            self.noise, self.names = float(event.noise), tuple(event.names)
            self.teacher = NetworkDriver(network.build_teacher(self.started.settings,
                                                               self.names), learn=False)
        elif isinstance(event, TimePassed):
            self.advance(at + event.ticks)
        return at

    def advance(self, until: int) -> None:
        """Simulate every tick before ``until``."""
        while self.clock < until:
            self._tick(self.clock)
            self.clock += 1

    # ---- one tick --------------------------------------------------------------------------

    def _tick(self, t: int) -> None:
        noise = self.rng.standard_normal(NOISE_PER_TICK).tolist()
        teacher_changes, learner_changes = self.sim.step(t, noise)
        teacher_in = self._teacher_senses(t, teacher_changes)
        sent = self._teacher_network(t, teacher_in)
        for event in sent:
            self._emit(event)
        self._learner_senses(t, learner_changes, [e for e in sent if e.fault != "dropped"])
        if self.keep_samples:
            self.samples.append(Sample(t, self.sim.teacher.pose, self.sim.learner.pose))

    def _teacher_senses(self, t: int, changes: list[tuple[str, int]]) -> list[str]:
        inputs = []
        for unit, value in changes:
            self._emit(TeacherSensed(unit, value, t))
            if value:
                inputs.append(unit)
        if self._teacher_cmd is not None:
            self._switch(self.sim.teacher, self._teacher_cmd, t, TeacherActed)
            self._teacher_cmd = None
        return inputs

    def _teacher_network(self, t: int, sensed: list[str]) -> list[RadioSent]:
        """Tick the teacher's network; what goes on the air now.

        Its inputs: its sensor rises, the words said to it (its own receiver: an action word
        drives its motors) and silent drive commands. Words it says by itself (a percept it
        names) and the teacher planner's words go through its noisy transmitter; a person's
        words go out as typed."""
        said = self._said
        inputs = sensed + [self.vocabulary.get(w).unit for w, _speaker in said]
        inputs += [motor_unit(c) for c in self._driven]
        self._said, self._driven = [], []
        fired = self._present(self.teacher, t, inputs)
        command = _chosen([u for u in fired if modality(u) == "motor"])
        if command is not None:
            self._teacher_cmd = command
        named = [u.split(":", 1)[1] for u in fired if modality(u) == "radio" and u not in inputs]
        for word, speaker in [*said, *((w, "teacher") for w in named)]:
            if speaker == "human":
                self._on_air.append((Sending(t, word, ""), "human"))
                continue
            kind = self.vocabulary.get(word).vocabulary
            pool = tuple(w.word for w in self.vocabulary.of(kind))
            self._on_air += [(s, "teacher") for s in transmit(word, pool, t, self.noise,
                                                                self.rng)]
        now = [item for item in self._on_air if item[0].tick <= t]
        self._on_air = [item for item in self._on_air if item[0].tick > t]
        return [RadioSent(sender, s.word, self.vocabulary.get(s.word).bits, t, s.fault)
                for s, sender in now]

    def _learner_senses(self, t: int, changes: list[tuple[str, int]],
                        heard: list[RadioSent]) -> None:
        for unit, value in changes:
            self._record_input(LearnerSensed(unit, value, t), t)
        if self._learner_cmd is not None:
            for event in self._switch(self.sim.learner, self._learner_cmd, t, LearnerActed):
                fold.apply_event(self.fold, event, t)
            self._learner_cmd = None
        for sent in heard:
            fold.apply_event(self.fold, sent, t)
        if self.fold.pending:
            fold.flush(self.fold)
        else:
            self._settle_learner(t)
        for word in self._learner_words:
            self._emit(RadioSent("learner", word, self.vocabulary.get(word).bits, t))
        self._learner_words = []

    def _record_input(self, event: LearnerSensed, t: int) -> None:
        self._emit(event)
        fold.apply_event(self.fold, event, t)

    def _settle_learner(self, t: int) -> None:
        driver = self.fold.driver
        assert driver is not None
        driver.settle(t + 1, self.fold.record)

    def _learner_fired(self, tick: int, fired: list[str], inputs: list[str]) -> None:
        driven = [u for u in fired if u not in inputs]
        command = _chosen([u for u in driven if modality(u) == "motor"])
        if command is not None:
            self._learner_cmd = command
        self._learner_words += [u.split(":", 1)[1] for u in driven if modality(u) == "radio"]

    def _present(self, driver: NetworkDriver, t: int, inputs: list[str]) -> list[str]:
        fired: list[str] = []

        def keep(_tick: int, units: list[str], _inputs: list[str]) -> None:
            fired.extend(units)

        if inputs:
            driver.present(t, inputs, keep)
        else:
            driver.settle(t + 1, keep)
        return fired

    def _switch(self, robot: Any, command: str, t: int, kind: type) -> list[DomainEvent]:
        """Latch a new motor command; the detector reports the motor bits that changed."""
        old = robot.command
        robot.command = command
        if old == command:
            return []
        events = [kind(motor_unit(old), 0, t), kind(motor_unit(command), 1, t)]
        for event in events:
            self._emit(event)
        return events

    def _emit(self, event: DomainEvent) -> None:
        self.log.append(NewEvent(event, self.clock))

    # ---- reading ---------------------------------------------------------------------------

    def following_distance(self) -> float:
        return self.sim.distance()


def _chosen(motors: list[str]) -> str | None:
    commands = {u.split(":", 1)[1] for u in motors}
    return next((c for c in PRIORITY if c in commands), None)
