"""A session's episodes and acts, derived from its events: what a teacher drops, undoes, redoes.

Nothing here is stored: episodes and acts are read off the stream every time, with the
retractions in force (``core.retraction``). Numbers are stable: episode N is the N-th episode
to begin in the stream, whether or not it (or anything else) is retracted now, so dropping or
restoring never renumbers.

**Khepera.** An episode is one learning episode: ``LearningStarted`` to ``LearningStopped``,
with the moulds, goals, negative examples, scaffold changes and k setting in between, and its
*set-up*: the scaffold changes and intermediate-mode executions made since the previous episode
ended. (The teaching effort already counts those scaffolds as the next episode's, so dropping
an episode drops them too.) An act is one teaching event: a learn start (with its k setting),
a mould, a goal, a negative example, a scaffold change, an intermediate-mode execution, a learn
stop, a table import.

**Robota.** An episode is one demonstration: the demonstrator's acts (key presses, touches,
tilts, movements) between two pauses, with the detector events they caused and any waits
between them. A *pause* is a stretch of more than the DRAMA memory span (``memory_ticks`` of
the session's parameters: a unit's trace is gone after that many ticks) from one act to the
next, so nothing before a pause can be associated with anything after it. A lone act between
two pauses (such as turning the doll back before a demonstration) associates nothing and is
no episode. The last demonstration is *in progress* while the session's clock is within the
memory span of its last act. An act is one demonstrator act with the detector events it
caused (up to the next act), or one network edit (erase, knowledge load); waits, sound
recordings and lesson bookkeeping change nothing learned and are not acts.

**Wheeled robots** have no episodes: the learner learns from everything it senses while it
follows the teacher robot, time passing included, not from demonstrations between pauses. An
act is one word said (by a person or the teacher robot's planner), one silent drive command
or one wait, with the time its command let pass and the events the robots produced meanwhile
(up to the next act): ``undo`` and ``redo`` walk those back.

A drop or an undo retracts an episode's or an act's events as a few contiguous version ranges
(:func:`ranges`), one ``EventsRetracted`` each.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from robota_teach.core.drama import DramaParams
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.khepera.events import (
    CompetenceExecuted,
    GoalMarked,
    LearningStarted,
    LearningStopped,
    MemoryKSet,
    NegativeExampleMarked,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.knn.events import MemoryTableImported
from robota_teach.core.retraction import BOOKKEEPING, Retractions
from robota_teach.core.robota.events import (
    DERIVED,
    INERT,
    NETWORK_EDITS,
    SENSOR_ACTS,
    ConnectionsErased,
    DemonstratorMoved,
    DollTilted,
    ItemDemonstrated,
    KeyPressed,
    KnowledgeLoaded,
    SensorChanged,
    SoundRecorded,
    SwitchTouched,
    TicksWaited,
)
from robota_teach.core.session import SessionStarted
from robota_teach.core.wheeled.events import (
    DERIVED as WHEELED_DERIVED,
)
from robota_teach.core.wheeled.events import (
    TEACHING_ACTS as WHEELED_ACTS,
)
from robota_teach.core.wheeled.events import (
    LeaderDriven,
    TimePassed,
    WordSpoken,
)

SETUP = (ScaffoldChanged, CompetenceExecuted)
KHEPERA_ACTS = (LearningStarted, LearningStopped, PrimitiveMoulded, GoalMarked,
                NegativeExampleMarked, ScaffoldChanged, CompetenceExecuted, MemoryKSet,
                MemoryTableImported)


@dataclass
class Episode:
    """One episode of a session, with the events it owns (what dropping it retracts)."""

    number: int
    members: list[StoredEvent] = field(default_factory=list)
    in_progress: bool = False
    retracted: str = "no"  # no, partly, yes
    details: dict[str, Any] = field(default_factory=dict)
    summary: str = ""

    def to_dict(self) -> dict[str, Any]:
        first, last = self.members[0], self.members[-1]
        return {
            "number": self.number, "positions": [first.position, last.position],
            "ticks": [min(e.tick for e in self.members), max(e.tick for e in self.members)],
            "events": len(self.members), "retracted": self.retracted,
            "in_progress": self.in_progress, "summary": self.summary, **self.details,
        }


@dataclass(frozen=True)
class Act:
    """One act of the teacher, with the events it consists of (what undoing it retracts)."""

    members: tuple[StoredEvent, ...]
    description: str

    def to_dict(self) -> dict[str, Any]:
        return {"act": self.description, "positions": [self.members[0].position,
                                                       self.members[-1].position],
                "tick": self.members[0].tick}


# ---- episodes -----------------------------------------------------------------------------

def episodes_of(events: Sequence[StoredEvent]) -> list[Episode]:
    """Every episode of a session's stream (all its events, in order)."""
    started = _started(events)
    if started.robot == "wheeled":
        raise ValidationError(
            f"session {started.name!r} is a wheeled session, which has no episodes: its "
            "learner learns from all it senses while following, not from demonstrations "
            "between pauses; `undo` and `redo` walk back its acts (radio, drive, wait), "
            "`retract` leaves out any range")
    retractions = Retractions.of(events)
    if started.robot == "khepera":
        found = _khepera_episodes(events, retractions)
    else:
        found = _robota_episodes(events, _memory_span(started))
    for episode in found:
        kept = [e for e in episode.members if not retractions.covers(e)]
        episode.retracted = "no" if len(kept) == len(episode.members) else (
            "partly" if kept else "yes")
        # what the episode teaches now (all it taught, once dropped)
        counted = kept or episode.members
        if started.robot == "khepera":
            episode.details = _khepera_details(episode.members, counted)
            episode.summary = _khepera_summary(episode.details)
        else:
            episode.details = _robota_details(counted)
            episode.summary = _robota_summary(episode.details, counted)
    return found


def _started(events: Sequence[StoredEvent]) -> SessionStarted:
    first = events[0].event if events else None
    if not isinstance(first, SessionStarted):
        raise ValueError("a session stream starts with SessionStarted")
    return first


class _KheperaParse:
    """One pass over a Khepera stream. Kept and retracted learning episodes are tracked apart
    (a dropped episode may lie inside a kept one whose stop was undone), each with its set-up."""

    def __init__(self, retractions: Retractions) -> None:
        self.retractions = retractions
        self.found: list[Episode] = []
        self.open: dict[bool, Episode | None] = {False: None, True: None}  # by "retracted"
        self.setup: dict[bool, list[StoredEvent]] = {False: [], True: []}

    def take(self, stored: StoredEvent) -> None:
        ev = stored.event
        if not isinstance(ev, KHEPERA_ACTS) or isinstance(ev, MemoryTableImported):
            return
        gone = self.retractions.covers(stored)
        if not gone:
            self.finish_undone()
            if self.open[True] is not None:
                self._close(True)  # kept teaching goes on: an undone episode lies behind it
        if isinstance(ev, LearningStarted):
            if self.open[gone] is not None:
                self._close(gone)
            episode = Episode(len(self.found) + 1, [*self.setup[gone], stored])
            self.found.append(episode)
            self.open[gone], self.setup[gone] = episode, []
            return
        if isinstance(ev, SETUP) and self.open[gone] is None:
            self.setup[gone].append(stored)  # set-up for the next episode of its kind
            return
        owner = self.open[gone] or (self.open[False] if gone else None)
        if owner is None:
            return
        owner.members.append(stored)
        if isinstance(ev, LearningStopped) and owner is self.open[gone]:
            self._close(gone)  # (an undone stop of a kept episode does not end it)

    def finish_undone(self) -> None:
        """Undone set-up acts no undone episode followed were acts of the kept episode still
        open then (if any)."""
        kept = self.open[False]
        if kept is not None and self.setup[True]:
            kept.members.extend(self.setup[True])
            self.setup[True] = []

    def _close(self, gone: bool) -> None:
        self.open[gone] = None
        self.setup = {False: [], True: []}


def _khepera_episodes(events: Sequence[StoredEvent], retractions: Retractions
                      ) -> list[Episode]:
    parse = _KheperaParse(retractions)
    for stored in events[1:]:
        parse.take(stored)
    parse.finish_undone()
    kept_open = parse.open[False]
    for episode in parse.found:
        episode.members.sort(key=lambda e: e.version)
        episode.in_progress = episode is kept_open
    return parse.found


def _khepera_details(members: Sequence[StoredEvent], counted: Sequence[StoredEvent]
                     ) -> dict[str, Any]:
    """The episode's competence, and what ``counted`` (its events that count) holds."""
    start = next(e.event for e in members if isinstance(e.event, LearningStarted))
    assert isinstance(start, LearningStarted)
    kinds = [type(e.event) for e in counted]
    k = [e.event.k for e in counted if isinstance(e.event, MemoryKSet)]
    return {
        "competence": start.label, "level": start.level,
        "moulds": kinds.count(PrimitiveMoulded), "goals": kinds.count(GoalMarked),
        "negatives": kinds.count(NegativeExampleMarked),
        "scaffolds": kinds.count(ScaffoldChanged), "k": k[-1] if k else None,
        "stopped": LearningStopped in kinds,
    }


def _khepera_summary(d: dict[str, Any]) -> str:
    parts = [_count(d["moulds"], "mould")]
    if d["goals"]:
        parts.append("goal" if d["goals"] == 1 else f"{d['goals']} goals")
    for key, noun in (("negatives", "negative"), ("scaffolds", "scaffold")):
        if d[key]:
            parts.append(_count(d[key], noun))
    return f"{d['competence']}: {', '.join(parts)}"


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def _memory_span(started: SessionStarted) -> int:
    return DramaParams.from_dict(dict(started.settings.get("drama", {}))).memory_ticks


def _robota_episodes(events: Sequence[StoredEvent], span: int) -> list[Episode]:
    groups: list[list[StoredEvent]] = []
    waits: list[StoredEvent] = []  # inside the group if another act of it follows
    last_act = None
    for stored in events[1:]:
        ev = stored.event
        if isinstance(ev, SENSOR_ACTS):
            if last_act is None or stored.tick - last_act > span:
                groups.append([])
            else:
                groups[-1].extend(waits)
            waits = []
            groups[-1].append(stored)
            last_act = stored.tick
        elif groups and isinstance(ev, (*DERIVED, ItemDemonstrated)):
            groups[-1].append(stored)
        elif groups and isinstance(ev, (TicksWaited, SoundRecorded)):
            waits.append(stored)
    clock = _clock(events)
    found: list[Episode] = []
    for n, group in enumerate(groups):
        acts = [e for e in group if isinstance(e.event, SENSOR_ACTS)]
        in_progress = n == len(groups) - 1 and clock - acts[-1].tick <= span
        if len(acts) < 2 and not in_progress:
            continue  # a lone act: nothing to associate
        found.append(Episode(len(found) + 1, sorted(group, key=lambda e: e.version),
                             in_progress))
    return found


def _clock(events: Sequence[StoredEvent]) -> int:
    """The tick the session's doll is at: after its last wait or timed act."""
    def end(e: StoredEvent) -> int:
        if isinstance(e.event, TicksWaited):
            return e.tick + e.event.ticks
        return e.tick + 1 if isinstance(e.event, (*SENSOR_ACTS, SoundRecorded)) else e.tick
    return max((end(e) for e in events), default=0)


def _robota_details(members: Sequence[StoredEvent]) -> dict[str, Any]:
    units: list[str] = []
    for e in members:
        if isinstance(e.event, SensorChanged) and e.event.value == 1 and e.event.unit not in units:
            units.append(e.event.unit)
    items = [e.event for e in members if isinstance(e.event, ItemDemonstrated)]
    return {
        "acts": sum(1 for e in members if isinstance(e.event, SENSOR_ACTS)),
        "units": units,
        "keys": [e.event.key for e in members if isinstance(e.event, KeyPressed)],
        "item": items[-1].item if items else None,
        "trial": items[-1].trial if items else None,
    }


def _robota_summary(details: dict[str, Any], members: Sequence[StoredEvent], shown: int = 8
                    ) -> str:
    said = [describe_act(e.event) for e in members if isinstance(e.event, SENSOR_ACTS)]
    text = ", ".join(said[:shown]) + (f", ... ({len(said)} acts)" if len(said) > shown else "")
    item = details["item"]
    return f"{item} (trial {details['trial']}): {text}" if item else text


def describe_act(event: DomainEvent) -> str:
    """A teaching act in a few words, as ``undo`` reports it."""
    match event:
        case KeyPressed(key=key):
            return f"key {key}"
        case SwitchTouched(switch=switch):
            return f"touch {switch}"
        case DollTilted(posture=posture):
            return f"tilt {posture}"
        case DemonstratorMoved(move=move):
            return move
        case ConnectionsErased(modality_a=a, modality_b=b):
            return f"erase {a}-{b}"
        case KnowledgeLoaded(source=source):
            return f"load {source}"
        case LearningStarted(level=level, label=label):
            return f"learn start {level} {label}"
        case LearningStopped(label=label):
            return f"learn stop {label}"
        case PrimitiveMoulded(action=action) | CompetenceExecuted(action=action):
            return f"mould {action}"
        case GoalMarked():
            return "goal"
        case NegativeExampleMarked(rejected=rejected, action=action):
            return f"negative {rejected} -> {action}"
        case ScaffoldChanged(change=change):
            return f"scaffold {change}"
        case MemoryKSet(label=label, k=k):
            return f"k {k} for {label}"
        case MemoryTableImported(competence=competence):
            return f"import {competence}"
        case WordSpoken(word=word, speaker=speaker):
            return f"radio {word}" if speaker == "human" else f"teacher says {word}"
        case LeaderDriven(command=command):
            return f"drive {command}"
        case TimePassed(ticks=ticks):
            return f"wait {ticks}"
    return event.event_type


# ---- acts ----------------------------------------------------------------------------------

def acts_of(events: Sequence[StoredEvent]) -> list[Act]:
    """Every act of a session's stream, in order."""
    robot = _started(events).robot
    if robot == "khepera":
        return _khepera_acts(events)
    if robot == "wheeled":
        return _wheeled_acts(events)
    return _robota_acts(events)


def _khepera_acts(events: Sequence[StoredEvent]) -> list[Act]:
    acts: list[list[StoredEvent]] = []
    for stored in events[1:]:
        ev = stored.event
        if not isinstance(ev, KHEPERA_ACTS):
            continue
        joins_start = (isinstance(ev, MemoryKSet) and acts
                       and isinstance(acts[-1][-1].event, LearningStarted)
                       and acts[-1][-1].version == stored.version - 1)
        if joins_start:
            acts[-1].append(stored)
        else:
            acts.append([stored])
    return [Act(tuple(a), describe_act(a[0].event)) for a in acts]


def _robota_acts(events: Sequence[StoredEvent]) -> list[Act]:
    acts: list[list[StoredEvent]] = []
    collecting = False
    for stored in events[1:]:
        ev = stored.event
        if isinstance(ev, (*SENSOR_ACTS, *NETWORK_EDITS)):
            acts.append([stored])
            collecting = isinstance(ev, SENSOR_ACTS)
        elif isinstance(ev, BOOKKEEPING):
            collecting = False
        elif collecting and isinstance(ev, DERIVED):
            acts[-1].append(stored)
    return [Act(tuple(a), describe_act(a[0].event)) for a in acts]


def _wheeled_acts(events: Sequence[StoredEvent]) -> list[Act]:
    """A word, drive or wait, with the time its command let pass (a ``TimePassed`` right
    after a word or a drive is the same command's) and the events produced up to the next."""
    acts: list[list[StoredEvent]] = []
    collecting = False
    for stored in events[1:]:
        ev = stored.event
        same_command = (isinstance(ev, TimePassed) and collecting and len(acts[-1]) == 1
                        and isinstance(acts[-1][0].event, WordSpoken | LeaderDriven)
                        and acts[-1][0].version == stored.version - 1)
        if isinstance(ev, WHEELED_ACTS) and not same_command:
            acts.append([stored])
            collecting = True
        elif isinstance(ev, BOOKKEEPING):
            collecting = False
        elif collecting and isinstance(ev, (*WHEELED_DERIVED, TimePassed)):
            acts[-1].append(stored)
    return [Act(tuple(a), describe_act(a[0].event)) for a in acts]


def is_act_start(events: Sequence[StoredEvent], stored: StoredEvent) -> bool:
    """Whether ``stored`` begins an act (so teaching went on after an undo)."""
    robot = _started(events).robot
    heads = {"khepera": KHEPERA_ACTS, "wheeled": WHEELED_ACTS}.get(
        robot, (*SENSOR_ACTS, *NETWORK_EDITS))
    return isinstance(stored.event, heads)


# ---- ranges --------------------------------------------------------------------------------

def ranges(events: Sequence[StoredEvent], members: Sequence[StoredEvent],
           skip: Callable[[StoredEvent], bool] | None = None) -> list[list[StoredEvent]]:
    """``members`` (events of ``events``) as runs of consecutive stream events to retract.

    A run may step over events no memory is folded from (waits, recordings, lesson
    bookkeeping) that are not members, but over nothing else; ``skip(member)`` leaves members
    out (those already retracted, for a drop).
    """
    wanted = {e.version for e in members if skip is None or not skip(e)}
    runs: list[list[StoredEvent]] = []
    current: list[StoredEvent] = []
    pending: list[StoredEvent] = []
    for stored in events:
        if stored.version in wanted:
            current.extend(pending)
            current.append(stored)
            pending = []
        elif current and isinstance(stored.event, INERT):
            pending.append(stored)
        elif current:
            runs.append(current)
            current, pending = [], []
    if current:
        runs.append(current)
    return runs
