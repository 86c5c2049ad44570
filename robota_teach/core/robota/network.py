"""The one place Robota talks to the DRAMA network (``robota_teach.core.drama``).

Units are addressed by name here; the network's indices stay inside this module. The session's
settings may carry ``drama`` parameter overrides (a :class:`DramaParams` dict); the predefined
knowledge (mirror imitation and head phototaxis, :data:`units.IMITATION`) is wired as fixed
connections unless ``settings["imitation"]`` is false.
"""

from __future__ import annotations

from typing import Any

from robota_teach.core.drama import Drama, DramaParams
from robota_teach.core.robota.units import IMITATION, unit_names

FIXED_DELAY_TICKS = 1  # a receptor lit at tick t drives its motor at tick t + 1


def build(keys: int, settings: dict[str, Any]) -> Drama:
    params = DramaParams.from_dict(dict(settings.get("drama", {})))
    net = Drama(unit_names(keys), params)
    if settings.get("imitation", True):
        for source, target in IMITATION:
            net.set_fixed(source, target, delay=FIXED_DELAY_TICKS)
    return net


def tick(net: Drama, inputs: list[str], learn: bool, recall: bool) -> list[str]:
    fired = net.tick([net.index(u) for u in inputs], learn=learn, recall=recall)
    return [net.units[i] for i in fired]


def advance(net: Drama, ticks: int, recall: bool) -> list[tuple[int, list[str]]]:
    """Run ``ticks`` input-free ticks (the fast idle path); the firings grouped by tick, as
    offsets from the first of those ticks."""
    start = net.clock
    grouped: dict[int, list[str]] = {}
    for when, unit in net.advance_idle(ticks, recall=recall):
        grouped.setdefault(when - start, []).append(net.units[unit])
    return sorted(grouped.items())


def quiet_copy(net: Drama) -> Drama:
    """A copy whose activity has died away (its trace left to decay on the idle path)."""
    twin = net.copy()
    twin.advance_idle(twin.memory_ticks + 1)
    return twin


def retrieve(net: Drama, trigger: list[str], max_ticks: int | None) -> list[tuple[int, str]]:
    fired = net.retrieve([net.index(u) for u in trigger], max_ticks)
    return [(offset, net.units[unit]) for offset, unit in fired]


def erase(net: Drama, modality_a: str, modality_b: str) -> None:
    net.erase(modality_a, modality_b)


def load(net: Drama, params: dict[str, Any]) -> None:
    net.load_params(params, replace=True, strict=True)


def export(net: Drama) -> dict[str, Any]:
    return net.export_params()


def copy(net: Drama) -> Drama:
    return net.copy()


def memory_ticks(net: Drama) -> int:
    return net.memory_ticks


def matrices_bytes(net: Drama) -> bytes:
    return net.matrices_bytes()
