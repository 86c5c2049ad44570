"""The noisy teacher: faults of the teacher robot's transmitter.

Each word the teacher robot means to send is corrupted with probability ``rate``,
independently. A corrupted word suffers one fault, chosen with equal odds:

- ``wrong``: another word of the same vocabulary goes out instead;
- ``dropped``: nothing goes out;
- ``extra``: the word goes out, and a spurious word of the same vocabulary follows at a tick
  drawn uniformly from the next ``EXTRA_WITHIN`` ticks;
- ``late``: the word goes out 1 to ``MAX_LATE`` ticks late.

The same four faults as the doll's noisy demonstrator (a wrong unit of the same pool, a dropped
event, an extra event, a shifted event), except that a radio cannot send before the teacher
means to, so a shift is always late. A person's words (``radio`` on the command line) are sent
as typed. Every draw comes from the world's numpy Generator, four uniforms per word, so the
stream of draws does not depend on which fault came out.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

FAULTS = ("wrong", "dropped", "extra", "late")
MAX_LATE = 5
EXTRA_WITHIN = 30


class Sending(NamedTuple):
    tick: int
    word: str
    fault: str


def transmit(word: str, pool: tuple[str, ...], tick: int, rate: float,
             rng: np.random.Generator) -> list[Sending]:
    """What goes on the air when the teacher means to send ``word`` at ``tick``."""
    corrupt, which, pick, when = rng.random(4)
    if rate <= 0 or corrupt >= rate:
        return [Sending(tick, word, "")]
    fault = FAULTS[min(int(which * len(FAULTS)), len(FAULTS) - 1)]
    others = [w for w in pool if w != word] or [word]
    other = others[min(int(pick * len(others)), len(others) - 1)]
    if fault == "wrong":
        return [Sending(tick, other, "wrong")]
    if fault == "dropped":  # recorded, but nothing reaches the air
        return [Sending(tick, word, "dropped")]
    if fault == "extra":
        later = tick + 1 + min(int(when * EXTRA_WITHIN), EXTRA_WITHIN - 1)
        return [Sending(tick, word, ""), Sending(later, other, "extra")]
    return [Sending(tick + 1 + min(int(when * MAX_LATE), MAX_LATE - 1), word, "late")]
