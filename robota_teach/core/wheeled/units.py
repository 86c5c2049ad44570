"""Unit naming of the wheeled learner's DRAMA network: one unit per bit of sensor or actuator.

Every unit is named ``modality:detail``. The modalities are

- ``radio``: one unit per word of the session's vocabulary (the receiver decodes each radio
  bit-string into its word; an excited radio unit makes the learner transmit that word);
- ``motor``: the drive commands ``move``, ``turn_left``, ``turn_right``, ``stop``, ``back``;
- ``beacon``: where the teacher's beacon is (``left``, ``right``, ``ahead``, ``close``), the
  following behaviour's sensor;
- ``bumper``: ``left``, ``right`` (the two halves of the front bumper);
- ``compass``: ``N``, ``E``, ``S``, ``W``, the cardinal point the robot faces;
- ``incline``: ``up``, ``down``, ``level``;
- ``light``: ``bright`` (under the lamp); ``floor``: ``aluminium``;
- ``dist`` and ``bearing``: the polar co-ordinates of a landmark, from the learner's start
  point, forwarded when a landmark feature is sensed (see :mod:`.place`).

The predefined knowledge (following and obstacle avoidance) is fixed connections; see
:mod:`.network`.
"""

from __future__ import annotations

from robota_teach.core.errors import ValidationError
from robota_teach.core.wording import unknown

TICK_MS = 100  # one tick of the sensors, the motors and the networks, in ms of robot time

MOTORS = ("move", "turn_left", "turn_right", "stop", "back")
BEACON = ("left", "right", "ahead", "close")
BUMPERS = ("left", "right")
COMPASS = ("N", "E", "S", "W")
INCLINE = ("up", "down", "level")
LANDMARK_KINDS = ("box", "lamp", "foil")

# What the learner senses of each kind of landmark (its feature units).
FEATURES: dict[str, tuple[str, ...]] = {
    "box": ("bumper:left", "bumper:right"),
    "lamp": ("light:bright",),
    "foil": ("floor:aluminium",),
}
FEATURE_UNITS = tuple(u for kind in LANDMARK_KINDS for u in FEATURES[kind])

MAX_WAIT = 1_000_000


def modality(unit: str) -> str:
    return unit.split(":", 1)[0]


def detail(unit: str) -> str:
    return unit.split(":", 1)[1]


def radio_unit(word: str) -> str:
    return f"radio:{word}"


def motor_unit(command: str) -> str:
    return f"motor:{command}"


def sensor_units() -> list[str]:
    """Every sensor bit of a wheeled robot except the place units, in a fixed order."""
    return (
        [f"beacon:{b}" for b in BEACON]
        + [f"bumper:{b}" for b in BUMPERS]
        + [f"compass:{c}" for c in COMPASS]
        + [f"incline:{i}" for i in INCLINE]
        + ["light:bright", "floor:aluminium"]
    )


def check_motor(command: str) -> str:
    if command not in MOTORS:
        raise ValidationError(unknown("drive command", command, MOTORS))
    return command


def check_ticks(ticks: object, low: int = 1) -> int:
    if isinstance(ticks, bool) or not isinstance(ticks, int) or not low <= ticks <= MAX_WAIT:
        raise ValidationError(f"ticks must be a whole number from {low} to {MAX_WAIT}, "
                              f"got {ticks!r}")
    return ticks


def ticks_from_seconds(seconds: float) -> int:
    return int(round(seconds * 1000 / TICK_MS))


def seconds(ticks: float) -> float:
    return ticks * TICK_MS / 1000
