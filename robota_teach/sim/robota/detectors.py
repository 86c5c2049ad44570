"""Event detector modules: every sensor and actuator as bits, only changes forwarded.

The body proposes bit writes at logical ticks (one tick = 50 ms); a detector module remembers
the last value of each bit and forwards a write only if it changes the bit. All bits start at
0 except the tilt sensor's ``tilt:vertical`` (the doll starts upright).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from robota_teach.sim.robota.body import BitWrite


@dataclass
class EventDetectors:
    bits: dict[str, int] = field(default_factory=lambda: {"tilt:vertical": 1})

    def forward(self, writes: list[BitWrite]) -> list[BitWrite]:
        """The writes that change a bit, in the order given; the bits are updated."""
        changes = []
        for tick, unit, value in writes:
            if self.bits.get(unit, 0) != value:
                self.bits[unit] = value
                changes.append((tick, unit, value))
        return changes

    def value(self, unit: str) -> int:
        return self.bits.get(unit, 0)
