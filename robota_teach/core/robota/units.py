"""Unit naming of Robota's DRAMA network: one unit per bit of sensor or actuator information.

Every unit is named ``modality:detail``. The modalities are

- ``ir``: the four infra-red receptors (``chest_left``, ``chest_right`` on the doll's chest,
  ``glasses_left``, ``glasses_right`` on the demonstrator's glasses);
- ``switch``: the five touch switches;
- ``tilt``: one bit per posture the tilt sensor distinguishes (``horizontal``, ``vertical``);
- ``key``: one bit per keyboard key, keys numbered ``1..N``;
- ``motor``: the actuator bits driven by the network (``arm_left``, ``arm_right``: the arm is
  up; ``head_left``, ``head_right``: the head is turned that way).

The imitation (mirroring) and the head phototaxis are predefined knowledge: :data:`IMITATION`
lists the fixed detector -> motor connections the network starts with.
"""

from __future__ import annotations

from robota_teach.core.errors import ValidationError
from robota_teach.core.wording import unknown

IR_DETECTORS = ("chest_left", "chest_right", "glasses_left", "glasses_right")
SWITCHES = ("foot_left", "foot_right", "hand_left", "hand_right", "mouth")
POSTURES = ("horizontal", "vertical")
MOTORS = ("arm_left", "arm_right", "head_left", "head_right")
MODALITIES = ("ir", "switch", "tilt", "key", "motor")
MOVES = ("hand-left", "hand-right", "look-left", "look-right")
DEFAULT_KEYS = 8
TICK_MS = 50  # one tick of the detectors and the network, in milliseconds of robot time
MAX_KEYS = 256

# The demonstrator's movement -> the receptor it lights. Facing the doll, the demonstrator's
# left hand is in front of the doll's right side (mirror imitation); the glasses' left receptor
# sees the ear emitters when the demonstrator looks left.
MOVE_DETECTOR = {
    "hand-left": "ir:chest_right",
    "hand-right": "ir:chest_left",
    "look-left": "ir:glasses_left",
    "look-right": "ir:glasses_right",
}

# Predefined knowledge: which receptor drives which motor (fixed DRAMA connections).
IMITATION = (
    ("ir:chest_left", "motor:arm_left"),
    ("ir:chest_right", "motor:arm_right"),
    ("ir:glasses_left", "motor:head_left"),
    ("ir:glasses_right", "motor:head_right"),
)


MOVE_MOTOR = {move: dict(IMITATION)[unit] for move, unit in MOVE_DETECTOR.items()}


def ticks_from_seconds(seconds: float) -> int:
    return int(round(seconds * 1000 / TICK_MS))


def key_unit(key: int) -> str:
    return f"key:{key}"


def switch_unit(switch: str) -> str:
    return f"switch:{switch}"


def modality(unit: str) -> str:
    return unit.split(":", 1)[0]


def detail(unit: str) -> str:
    return unit.split(":", 1)[1]


def unit_names(keys: int = DEFAULT_KEYS) -> list[str]:
    """All units of a doll with ``keys`` keys, in the network's fixed order."""
    check_key_count(keys)
    return (
        [f"ir:{d}" for d in IR_DETECTORS]
        + [f"switch:{s}" for s in SWITCHES]
        + [f"tilt:{p}" for p in POSTURES]
        + [key_unit(k) for k in range(1, keys + 1)]
        + [f"motor:{m}" for m in MOTORS]
    )


def check_key_count(keys: object) -> int:
    if not isinstance(keys, int) or isinstance(keys, bool) or not 1 <= keys <= MAX_KEYS:
        raise ValidationError(f"keys must be a whole number from 1 to {MAX_KEYS}, got {keys!r}")
    return keys


def check_key(key: object, keys: int) -> int:
    """``key`` as a key number of a ``keys``-key keyboard, or a ValidationError naming the valid."""
    try:
        number = int(str(key))
    except ValueError:
        number = 0
    if not 1 <= number <= keys or isinstance(key, bool):
        raise ValidationError(f"unknown key {key!r}: valid keys are 1 to {keys}")
    return number


def check_switch(switch: str) -> str:
    name = switch.replace("-", "_")
    if name not in SWITCHES:
        raise ValidationError(unknown("switch", switch, SWITCHES, "switches"))
    return name


def check_move(move: str) -> str:
    """A demonstrator movement; ``hand_left`` is accepted for ``hand-left``."""
    name = move.replace("_", "-")
    if name not in MOVES:
        raise ValidationError(unknown("movement", move, MOVES))
    return name


def check_modality(name: str) -> str:
    if name not in MODALITIES:
        raise ValidationError(unknown("modality", name, MODALITIES, "modalities"))
    return name


def check_posture(posture: str) -> str:
    if posture not in POSTURES:
        raise ValidationError(unknown("posture", posture, POSTURES))
    return posture


def normalise_trigger(trigger: str, keys: int) -> str:
    """``trigger`` spelled the one stored way (``touch:hand-left`` -> ``touch:hand_left``)."""
    kind, _, arg = trigger.partition(":")
    checks = {"key": lambda a: str(check_key(a, keys)), "touch": check_switch,
              "show": check_move, "tilt": check_posture}
    if kind not in checks:
        trigger_units(trigger, keys)  # raises, naming the valid forms
    return f"{kind}:{checks[kind](arg)}"


def trigger_units(trigger: str, keys: int) -> list[str]:
    """The units a retrieval trigger (``key:K``, ``touch:SWITCH``, ``show:MOVE``,
    ``tilt:POSTURE``) lights, or a ValidationError naming what is valid."""
    kind, _, arg = trigger.partition(":")
    if kind == "key":
        return [key_unit(check_key(arg, keys))]
    if kind == "touch":
        return [switch_unit(check_switch(arg))]
    if kind == "show":
        return [MOVE_DETECTOR[check_move(arg)]]
    if kind == "tilt":
        return [f"tilt:{check_posture(arg)}"]
    raise ValidationError(
        f"unknown trigger {trigger!r}: use key:K, touch:SWITCH, show:MOVE or tilt:POSTURE"
    )
