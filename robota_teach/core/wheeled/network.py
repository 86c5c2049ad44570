"""The wheeled robots' DRAMA networks: their units and their predefined knowledge.

Both robots are controlled through ``robota_teach.core.drama``. Predefined knowledge is fixed
connections (they fire their target a fixed number of ticks after their source turns on):

- the learner's **following** behaviour: each state of the beacon sensor drives one motor
  command (teacher to the left: turn left; to the right: turn right; ahead and far: move;
  ahead and close: stop);
- **obstacle avoidance**, on both robots: a bumper half backs the robot off, turns it away
  from the contact and stops it;
- the teacher's **vocabulary**: its action words drive its motors (radio -> motor), and the
  percepts of the vocabularies it names make it say their words (percept -> radio).

The learner's learned connections start empty; it learns with recall off while it is taught
(only the fixed connections fire) and recalls with learning off. Its learning is biased the
way the paper describes, by erasing (and so blocking) the connections between modalities where
no relevant correlation is expected (:data:`BIAS`): the beacon sensor and the motors are tied
to the rest only by the fixed reflexes, and the motors to the radio (the action words). Without
this the reflexes' own regularities (each beacon change is followed by a motor command, every
time) would out-vote every word in the winner-take-all.
"""

from __future__ import annotations

from typing import Any

from robota_teach.core.drama import DEFAULT_PRESET, Drama, DramaParams
from robota_teach.core.errors import ValidationError
from robota_teach.core.wheeled.place import PlaceCode
from robota_teach.core.wheeled.units import MOTORS, motor_unit, sensor_units
from robota_teach.core.wheeled.vocabulary import Vocabulary

FIXED_DELAY = 1
# The learner's DRAMA parameters where they differ from the defaults (docs/wheeled-experiments.md):
# the doll's memory span in seconds (15 s) at this robot's 100 ms ticks, and a wider tolerance
# on learned delays, since a follower's delays vary by a few tenths of a second.
DRAMA_DEFAULTS: dict[str, float] = {"decay": 0.96, "learn_tolerance": 6.0}
FOLLOWING = (
    ("beacon:left", "motor:turn_left"),
    ("beacon:right", "motor:turn_right"),
    ("beacon:ahead", "motor:move"),
    ("beacon:close", "motor:stop"),
)
# (bumper half, motor, delay in ticks). The learner backs off, turns away from the contact by
# about 75 degrees, drives on some 35 cm (round the obstacle) and stops; the teacher backs off,
# turns about 90 degrees and stops (its planner then finds its way). A contact dead ahead
# presses both halves; the motors then take the left turn (the world's PRIORITY).
LEARNER_AVOIDANCE = (
    ("bumper:left", "motor:back", 1), ("bumper:left", "motor:turn_right", 6),
    ("bumper:left", "motor:move", 36), ("bumper:left", "motor:stop", 56),
    ("bumper:right", "motor:back", 1), ("bumper:right", "motor:turn_left", 6),
    ("bumper:right", "motor:move", 36), ("bumper:right", "motor:stop", 56),
)
TEACHER_AVOIDANCE = (
    ("bumper:left", "motor:back", 1), ("bumper:left", "motor:turn_right", 6),
    ("bumper:left", "motor:stop", 26),
    ("bumper:right", "motor:back", 1), ("bumper:right", "motor:turn_left", 6),
    ("bumper:right", "motor:stop", 26),
)
AVOIDANCE_TICKS = 58  # the learner's beacon sensor is inhibited this long after a contact
TEACHER_AVOIDANCE_TICKS = 28
TEACHER_NAMES = ("landmarks", "compass", "inclination")
_SENSES = ("bumper", "compass", "incline", "light", "floor", "dist", "bearing")
BIAS: tuple[tuple[str, str], ...] = (
    *(("beacon", m) for m in ("beacon", "motor", "radio", *_SENSES)),
    *(("motor", m) for m in ("motor", *_SENSES)),
)


def learner_units(vocabulary: Vocabulary, place: PlaceCode) -> list[str]:
    return ([w.unit for w in vocabulary.words] + [motor_unit(m) for m in MOTORS]
            + sensor_units() + place.units())


def teacher_units(vocabulary: Vocabulary) -> list[str]:
    sensors = [u for u in sensor_units() if not u.startswith("beacon:")]
    return [w.unit for w in vocabulary.words] + [motor_unit(m) for m in MOTORS] + sensors


def params_of(settings: dict[str, Any]) -> DramaParams:
    """The DRAMA parameters of a session: its preset (``drama_preset``, paper or robust) with
    the parameters its settings carry (``drama``, every parameter the preset resolved to)."""
    overrides = settings.get("drama", {})
    if not isinstance(overrides, dict):
        raise ValidationError("the session's DRAMA parameters must be a table")
    return DramaParams.preset(str(settings.get("drama_preset", DEFAULT_PRESET)), overrides)


def build_learner(settings: dict[str, Any]) -> Drama:
    vocabulary = Vocabulary.from_list(settings["vocabulary"])
    net = Drama(learner_units(vocabulary, place_code(settings)), params_of(settings))
    for source, target in FOLLOWING:
        net.set_fixed(source, target, delay=FIXED_DELAY)
    for source, target, delay in LEARNER_AVOIDANCE:
        net.set_fixed(source, target, delay=delay)
    for a, b in settings.get("bias", BIAS):
        net.erase(a, b, keep_fixed=True)
    return net


def build_teacher(settings: dict[str, Any], names: tuple[str, ...]) -> Drama:
    """The teacher robot's network: only fixed connections. ``names``: the vocabularies whose
    percepts it names when it senses them."""
    vocabulary = Vocabulary.from_list(settings["vocabulary"])
    net = Drama(teacher_units(vocabulary), params_of(settings))
    for word in vocabulary.of("actions"):
        net.set_fixed(word.unit, word.means, delay=FIXED_DELAY)
    for kind in names:
        for word in vocabulary.of(kind):
            for percept in word.percepts:
                net.set_fixed(percept, word.unit, delay=FIXED_DELAY)
    for source, target, delay in TEACHER_AVOIDANCE:
        net.set_fixed(source, target, delay=delay)
    return net


def place_code(settings: dict[str, Any]) -> PlaceCode:
    raw = settings["place"]
    return PlaceCode(int(raw["rings"]), float(raw["ring_cm"]), float(raw["sector_deg"]))


def word_of_unit(unit: str) -> str:
    return unit.split(":", 1)[1]


