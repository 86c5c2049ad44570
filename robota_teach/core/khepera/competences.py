"""Names shared by the Khepera teaching model: primitives, state features, labels, competences.

The primitive and feature names are the simulator's pinned interface (the paper's Tables 2 and
1); core cannot import the simulator, so they are repeated here and a test checks they agree.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.events import LEVELS
from robota_teach.core.wording import unknown

PRIMITIVES: tuple[str, ...] = (
    "forward",
    "backward",
    "turn_right",
    "turn_left",
    "raise_arm",
    "lower_arm",
    "open_gripper",
    "close_gripper",
)

STATE_FEATURES: tuple[str, ...] = (
    "repulsive_force",
    "repulsive_angle",
    "light_distance",
    "light_angle",
    "bars_seen",
    "bar_size",
    "bar_std",
    "arm_up",
    "gripper_open",
    "object_in_gripper",
    "resistivity",
)

GOAL_LABEL = "@goal"
"""Class label of a goal record in a task's memory table (cannot clash with a user label)."""

_LABEL_RE = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]{0,63}$")


def check_label(label: str) -> None:
    """A competence label: a letter then letters, digits, '_' or '-'; never a primitive name."""
    if not isinstance(label, str) or not _LABEL_RE.match(label):
        raise ValidationError(
            f"invalid competence label {label!r}: use a letter followed by letters, digits, "
            "'_' or '-' (at most 64 characters)"
        )
    if label in PRIMITIVES:
        raise ValidationError(f"label {label!r} is a primitive name; choose another label")


def check_level(level: str) -> None:
    if level not in LEVELS:
        raise ValidationError(unknown("level", level, LEVELS))


def check_state(state: tuple[float, ...]) -> None:
    if len(state) != len(STATE_FEATURES):
        raise ValidationError(
            f"a state vector has {len(STATE_FEATURES)} features, got {len(state)}"
        )


@dataclass
class Effort:
    """Teaching effort spent on one competence."""

    moulding_steps: int = 0
    scaffolds: int = 0
    episodes: int = 0

    def to_dict(self) -> dict[str, int]:
        return {
            "moulding_steps": self.moulding_steps,
            "scaffolds": self.scaffolds,
            "episodes": self.episodes,
        }


@dataclass
class Competence:
    """A learned competence. A sequence keeps ``steps`` (action names); a task or behaviour a
    memory table.

    ``uses`` is every action label it was taught with (to refuse cycles); ``negatives`` keeps
    (rejected, corrected) pairs of its negative examples; ``goals`` counts goal records.
    """

    label: str
    level: str
    steps: tuple[str, ...] = ()
    rows: int = 0
    goals: int = 0
    negatives: list[tuple[str, str]] = field(default_factory=list)
    uses: set[str] = field(default_factory=set)

    def to_dict(self) -> dict[str, object]:
        return {
            "label": self.label,
            "level": self.level,
            "steps": list(self.steps),
            "rows": self.rows,
            "goals": self.goals,
            "negatives": [list(n) for n in self.negatives],
            "uses": sorted(self.uses),
        }
