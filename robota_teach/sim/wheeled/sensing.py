"""From raw readings to sensor bits, and event detectors that forward only changes.

Each sensor is a set of bits (one-hot for the compass, the inclination and the beacon). The
thresholds have hysteresis so that a reading hovering at a boundary does not flicker. The
event detector keeps the bits of one robot and reports the ones that changed, in the robot's
fixed unit order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robota_teach.core.wheeled.units import COMPASS

COMPASS_HYSTERESIS = 5.0  # degrees past the 45-degree boundary before the point changes
INCLINE_ON = math.radians(4.0)
INCLINE_OFF = math.radians(2.0)
BEACON_TURN_ON = math.radians(20.0)  # this far off (bearing or facing): turn
BEACON_STEER_ON = math.radians(8.0)  # ... or this far, when already following a moving teacher
BEACON_TURN_OFF = math.radians(4.0)  # ... until this close
BEACON_CLOSE = 38.0  # cm to the teacher: stop
BEACON_FAR = 48.0  # cm to the teacher: move again


def compass_point(bearing_deg: float, previous: str | None) -> str:
    nearest = COMPASS[int(((bearing_deg + 45.0) % 360.0) // 90.0)]
    if previous is None or nearest == previous:
        return nearest
    centre = 90.0 * COMPASS.index(previous)
    off = abs((bearing_deg - centre + 180.0) % 360.0 - 180.0)
    return nearest if off > 45.0 + COMPASS_HYSTERESIS else previous


def incline_state(slope: float, previous: str | None) -> str:
    if slope > INCLINE_ON:
        return "up"
    if slope < -INCLINE_ON:
        return "down"
    if abs(slope) < INCLINE_OFF or previous is None:
        return "level"
    return previous


def beacon_state(bearing: float, distance: float, facing: float, previous: str | None) -> str:
    """What the following behaviour should do, as the beacon sensor reports it.

    ``bearing``: where the teacher is (radians, + left); ``facing``: which way it faces,
    relative to the learner's own heading (+ left); ``distance``: centre to centre, cm. Far
    from the teacher the learner heads for it (``left``/``right`` turn towards it, ``ahead``
    moves); close to it, it turns to face the way the teacher faces (``left``/``right``) and
    otherwise stands (``close``). So when the teacher turns on the spot, the learner behind it
    turns the same way; when the teacher drives off, the learner follows.
    """
    far = distance > BEACON_FAR or (previous == "ahead" and distance > BEACON_CLOSE)
    error = bearing if far else facing
    if previous in ("left", "right"):
        side = 1.0 if previous == "left" else -1.0
        if error * side > BEACON_TURN_OFF:
            return previous
    elif abs(error) > (BEACON_STEER_ON if previous == "ahead" else BEACON_TURN_ON):
        return "left" if error > 0 else "right"
    return "ahead" if distance >= BEACON_CLOSE and (far or previous in ("left", "right")) \
        else "close"


@dataclass
class Detector:
    """The bits of one robot; ``update`` returns the changes as (unit, value), in unit order."""

    order: dict[str, int]
    on: set[str] = field(default_factory=set)

    current: dict[str, str] = field(default_factory=dict)  # modality -> detail, one-hot ones

    def update(self, bits: set[str]) -> list[tuple[str, int]]:
        if bits == self.on:
            return []
        changed = sorted(bits ^ self.on, key=self.order.__getitem__)
        self.on = set(bits)
        for unit in changed:
            if unit in bits:
                modality, detail = unit.split(":", 1)
                self.current[modality] = detail
        return [(unit, 1 if unit in bits else 0) for unit in changed]

    def value(self, prefix: str) -> str | None:
        """The detail of the one bit that is on in a one-hot modality (``prefix`` is
        ``modality:``), if any."""
        detail = self.current.get(prefix[:-1])
        return detail if detail is not None and prefix + detail in self.on else None
