"""Retrieval and its scoring: what a trigger brings back, and whether it is what was taught.

Retrieval is the network's own side-effect-free query (``Drama.retrieve``): the trigger's
units are presented to a quiet copy of the dynamic state with learning off, and every unit the
network fires is listed with its offset in ticks from the trigger. With the printed absolute
tolerance of eq. 4 one connection can hold its target on over several consecutive ticks; that
is one activation, listed at its onset, as an event detector would forward it. (With the
relative tolerance a connection fires on one tick only, and every firing is listed.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from robota_teach.core.robota import network
from robota_teach.core.robota.units import modality

DEFAULT_MAX_TICKS = 400  # 20 s: the longest taught sequence takes about 12 s


@dataclass(frozen=True)
class Score:
    correct: bool
    order_ok: bool
    delay_error: int  # worst |retrieved - taught| delay, in ticks (0 if nothing to compare)


def retrieve(net: Any, trigger: list[str], max_ticks: int = DEFAULT_MAX_TICKS
             ) -> list[tuple[int, str]]:
    fired = network.retrieve(net, trigger, max_ticks)
    if network.relative_tolerance(net):
        return fired
    on_at = {(tick, unit) for tick, unit in fired}
    return [(tick, unit) for tick, unit in fired if (tick - 1, unit) not in on_at]


def score(
    targets: tuple[str, ...], delays: tuple[int, ...], retrieved: list[tuple[int, str]],
    kind: str, tolerance: int = 1,
) -> Score:
    """Compare a retrieval with what was taught.

    Only units of the targets' modality count (motors for a sequence, keys for a sentence).
    The order must match exactly. Delays compared: between consecutive targets, and for a
    sentence (taught forwards from its trigger) also from the trigger to the first word.
    """
    wanted = {modality(t) for t in targets}
    got = [(tick, unit) for tick, unit in retrieved if modality(unit) in wanted]
    if tuple(unit for _tick, unit in got) != targets:
        return Score(False, False, 0)
    ticks = [tick for tick, _unit in got]
    measured = [b - a for a, b in zip(ticks, ticks[1:], strict=False)]
    expected = list(delays[len(delays) - len(measured):]) if measured else []
    if kind == "sentence":
        measured = [ticks[0], *measured]
        expected = list(delays)
    error = max((abs(m - e) for m, e in zip(measured, expected, strict=True)), default=0)
    return Score(error <= tolerance, True, error)
