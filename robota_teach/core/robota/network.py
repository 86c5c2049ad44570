"""The one place Robota talks to the DRAMA network (``robota_teach.core.drama``).

Units are addressed by name here; the network's indices stay inside this module. The session's
settings name the DRAMA preset (``drama_preset``: ``paper`` or ``robust``) and carry the
parameters (``drama``: a :class:`DramaParams` dict, overrides of the preset). A session
recorded before presets existed has no ``drama_preset``: its ``drama`` overrides apply to the
robust defaults, read as they were then (:meth:`DramaParams.from_legacy`), so it replays
identically. The predefined knowledge (mirror imitation and head phototaxis,
:data:`units.IMITATION`) is wired as fixed connections unless ``settings["imitation"]`` is
false.
"""

from __future__ import annotations

from typing import Any

from robota_teach.core.drama import DEFAULT_PRESET, Drama, DramaParams
from robota_teach.core.errors import ValidationError
from robota_teach.core.robota.units import IMITATION, unit_names

FIXED_DELAY_TICKS = 1  # a receptor lit at tick t drives its motor at tick t + 1


def params_of(settings: dict[str, Any]) -> DramaParams:
    """The DRAMA parameters a session's settings stand for."""
    overrides = settings.get("drama", {})
    if not isinstance(overrides, dict):
        raise ValidationError("the session's DRAMA parameters must be a table")
    preset = settings.get("drama_preset")
    if preset is None:
        return DramaParams.from_legacy(overrides)
    return DramaParams.preset(preset, overrides)


def preset_of(settings: dict[str, Any]) -> str:
    """The preset a session chose (``robust`` for sessions recorded before presets)."""
    return str(settings.get("drama_preset", DEFAULT_PRESET))


def build(keys: int, settings: dict[str, Any]) -> Drama:
    net = Drama(unit_names(keys), params_of(settings))
    if settings.get("imitation", True):
        for source, target in IMITATION:
            net.set_fixed(source, target, delay=FIXED_DELAY_TICKS)
    return net


def tick(net: Drama, inputs: list[str], learn: bool, recall: bool) -> list[str]:
    fired = net.tick([net.index(u) for u in inputs], learn=learn, recall=recall)
    return [net.units[i] for i in fired]


def advance_to_firing(net: Drama, ticks: int, recall: bool) -> tuple[int | None, list[str]]:
    """Run at most ``ticks`` input-free ticks, stopping just after the first that fires
    something: (its offset from the first of those ticks, the units fired), or (None, [])."""
    start = net.clock
    fired = net.advance_idle(ticks, recall=recall, until_firing=True)
    if not fired:
        return None, []
    return fired[0][0] - start, [net.units[u] for _t, u in fired]


def echo(net: Drama, units: list[str], learn: bool) -> None:
    net.echo([net.index(u) for u in units], learn=learn)


def quiet_learning(net: Drama) -> bool:
    return net.params.quiet_learning


def relative_tolerance(net: Drama) -> bool:
    return net.params.relative_e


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
