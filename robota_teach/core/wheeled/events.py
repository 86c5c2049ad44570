"""The wheeled-robot experiments' domain events.

Acts (what a teacher did, re-applied on replay): ``WordSpoken`` (a word said by the teacher
robot's own planner or by a person at the command line), ``LeaderDriven`` (a silent drive
command to the teacher robot) and ``TimePassed``. Everything else is what the simulated robots
did in answer, and is regenerated on replay: their event detectors' changes
(``LearnerSensed``, ``LearnerActed``, ``TeacherSensed``, ``TeacherActed``) and every word that
went on the air (``RadioSent``). The learner's DRAMA network is a fold of the learner's
detector events and the words it heard (see :mod:`.fold`). Derived events repeat their tick in
a ``tick`` field so a payload is meaningful on its own.
"""

from __future__ import annotations

from dataclasses import dataclass

from robota_teach.core.events import DomainEvent, event_type
from robota_teach.core.validation import Bit, Tick

WHEELED = {"robots": ("wheeled",)}

SPEAKERS = ("teacher", "human")
SENDERS = ("teacher", "human", "learner")


@event_type("WordSpoken", version=1, **WHEELED)
@dataclass(frozen=True)
class WordSpoken(DomainEvent):
    """``speaker`` (``teacher``: the teacher robot's planner; ``human``) said ``word``.

    It goes on the air through the teacher robot's transmitter (whose noise may change it),
    and the teacher robot's own receiver hears it: an action word drives its motors.
    """

    word: str
    speaker: str


@event_type("LeaderDriven", version=1, **WHEELED)
@dataclass(frozen=True)
class LeaderDriven(DomainEvent):
    """A silent drive command (``move``, ``turn_left``, ...) to the teacher robot's motors."""

    command: str


@event_type("TimePassed", version=1, **WHEELED)
@dataclass(frozen=True)
class TimePassed(DomainEvent):
    ticks: int


@dataclass(frozen=True)
class _BitChanged(DomainEvent):
    """An event detector's bit ``unit`` changed to ``value`` at ``tick``."""

    unit: str
    value: Bit
    tick: Tick


@event_type("LearnerSensed", version=1, **WHEELED)
@dataclass(frozen=True)
class LearnerSensed(_BitChanged):
    """A learner sensor bit changed; a change to 1 is an input to its DRAMA unit."""


@event_type("LearnerActed", version=1, **WHEELED)
@dataclass(frozen=True)
class LearnerActed(_BitChanged):
    """A learner motor bit changed (the motor now runs that command); a change to 1 is an
    input to its unit, one tick after the network fired the command."""


@event_type("TeacherSensed", version=1, **WHEELED)
@dataclass(frozen=True)
class TeacherSensed(_BitChanged):
    """A teacher robot sensor bit changed."""


@event_type("TeacherActed", version=1, **WHEELED)
@dataclass(frozen=True)
class TeacherActed(_BitChanged):
    """A teacher robot motor bit changed."""


@event_type("RadioSent", version=1, **WHEELED)
@dataclass(frozen=True)
class RadioSent(DomainEvent):
    """``sender``'s transmitter put ``bits`` (the word ``word``) on the air.

    ``fault`` is the transmitter noise that shaped it: ``""`` (none), ``wrong`` (another word
    than meant), ``extra`` (a spurious word), ``late``, or ``dropped`` (meant, but nothing went
    on the air: no one hears it). A word from the teacher or a person is
    heard by the learner at this tick; the learner's own words are not fed back to it.
    """

    sender: str
    word: str
    bits: str
    tick: int
    fault: str = ""


@event_type("VocabularyChecked", version=1, **WHEELED)
@dataclass(frozen=True)
class VocabularyChecked(DomainEvent):
    """The lesson's teacher checked one vocabulary with learning paused, after ``round``."""

    vocabulary: str
    round: int
    correct: int
    total: int


@event_type("TeacherConfigured", version=1, **WHEELED)
@dataclass(frozen=True)
class TeacherConfigured(DomainEvent):
    """The teacher robot was set up for a lesson: which vocabularies' percepts it names by
    itself (its fixed percept -> radio connections) and its transmitter's noise rate."""

    names: tuple[str, ...]
    noise: float


# ---- groupings ----------------------------------------------------------------------------

TEACHING_ACTS = (WordSpoken, LeaderDriven, TimePassed)
"""What a teacher does (a word, a silent drive, time passing): re-applied on replay, and what
``undo`` walks back, each with the events it caused."""
DERIVED = (LearnerSensed, LearnerActed, TeacherSensed, TeacherActed, RadioSent)
"""What the robots' detectors and transmitters report in answer: regenerated on replay."""
