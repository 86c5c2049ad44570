"""Robota's body: what the demonstrator's acts do to its sensors and what its motors do.

Assumed parameters (the paper gives only "a fixed interval" and "about half a second"; see
docs/robota-sim.md):

- one tick is 50 ms of robot time;
- an arm waves up when its motor unit fires and comes down ``ARM_UP_TICKS`` (0.3 s) later;
- the head turns left or right when its motor unit fires and returns to centre
  ``HEAD_RETURN_TICKS`` (0.5 s) later; turning to the other side meanwhile restarts the timer;
- an IR receptor is lit for ``IR_PULSE_TICKS`` (0.2 s) by one movement of the demonstrator;
- a switch stays closed ``TOUCH_TICKS`` (0.15 s), a key ``PRESS_TICKS`` (0.1 s);
- the tilt sensor has one bit per posture, the doll starts vertical;
- a sound slot lasts ``SLOT_TICKS`` (2 s); slots asked for while one plays wait their turn.

Motors are driven only by the network: mirroring and head-following are DRAMA connections
(predefined, erasable), not code here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from robota_teach.core.robota.units import MOVE_DETECTOR, TICK_MS, key_unit, switch_unit

ARM_UP_TICKS = 6
HEAD_RETURN_TICKS = 10
IR_PULSE_TICKS = 4
TOUCH_TICKS = 3
PRESS_TICKS = 2
SLOT_TICKS = 2000 // TICK_MS

# (tick, unit, value): a bit the body wants the detectors to see
BitWrite = tuple[int, str, int]


@dataclass
class Body:
    """The doll's mechanical state; methods return the bit writes an act or a motor causes.

    A bit that is on has a pending switch-off tick in ``off_at``; :meth:`due` hands out the
    switch-offs that have come due, so re-triggering a bit that is still on just extends it.
    """

    posture: str = "vertical"
    off_at: dict[str, int] = field(default_factory=dict)
    slots: dict[int, str] = field(default_factory=dict)
    speaker_free_at: int = 0

    def _pulse(self, tick: int, unit: str, duration: int, extend: bool = True) -> list[BitWrite]:
        if unit in self.off_at:
            if extend:
                self.off_at[unit] = max(self.off_at[unit], tick + duration)
            return []
        self.off_at[unit] = tick + duration
        return [(tick, unit, 1)]

    def due(self, until: int) -> list[BitWrite]:
        """Switch-offs due before ``until``, in tick order."""
        ready = sorted((t, u) for u, t in self.off_at.items() if t < until)
        for _tick, unit in ready:
            del self.off_at[unit]
        return [(t, u, 0) for t, u in ready]

    # ---- the demonstrator's side ----------------------------------------------------------

    def move_seen(self, tick: int, move: str) -> list[BitWrite]:
        return self._pulse(tick, MOVE_DETECTOR[move], IR_PULSE_TICKS)

    def switch_touched(self, tick: int, switch: str) -> list[BitWrite]:
        return self._pulse(tick, switch_unit(switch), TOUCH_TICKS)

    def key_pressed(self, tick: int, key: int) -> list[BitWrite]:
        return self._pulse(tick, key_unit(key), PRESS_TICKS)

    def tilted(self, tick: int, posture: str) -> list[BitWrite]:
        if posture == self.posture:
            return []
        old, self.posture = self.posture, posture
        return [(tick, f"tilt:{old}", 0), (tick, f"tilt:{posture}", 1)]

    def record_slot(self, key: int, text: str) -> None:
        self.slots[key] = text

    # ---- the network's side ----------------------------------------------------------------

    def motor_fired(self, tick: int, unit: str) -> list[BitWrite]:
        """The network fired motor ``unit`` at ``tick``: what the actuators do."""
        name = unit.split(":", 1)[1]
        if name.startswith("arm_"):
            return self._pulse(tick, unit, ARM_UP_TICKS, extend=False)
        side = name.removeprefix("head_")
        other = "motor:head_" + ("right" if side == "left" else "left")
        writes: list[BitWrite] = []
        if self.off_at.pop(other, None) is not None:
            writes.append((tick, other, 0))
        if unit in self.off_at:  # turned that way already: restart the return timer
            self.off_at[unit] = tick + HEAD_RETURN_TICKS
            return writes
        return writes + self._pulse(tick, unit, HEAD_RETURN_TICKS)

    def slot_requested(self, tick: int, key: int) -> tuple[int, str] | None:
        """The network fired ``key``'s unit: when its slot starts playing, and what it holds."""
        text = self.slots.get(key)
        if text is None:
            return None
        start = max(tick, self.speaker_free_at)
        self.speaker_free_at = start + SLOT_TICKS
        return start, text
