"""Knowledge export/load, state round trip and inspection helpers of ``drama.Drama``.

Knowledge format (JSON-able, tuples for sequences, so it fits an event payload)::

    {"format": "drama-knowledge", "version": 1, "decay": 0.98,
     "flip_ratio": true, "fire_at_delay": true,   # the reading tp was recorded with
     "units": ("key:1", ...),
     "connections": ((src, dst, tp, cf, fixed, tp_alt, cf_alt), ...),
     "erased": ((modality_a, modality_b), ...)}

Connections are off-diagonal, in row-major order. A 5-tuple (src, dst, tp, cf, fixed) is also
accepted on load (no challenger), e.g. for hand-written predefined knowledge.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from robota_teach.core.drama._params import Connection, DramaParams
from robota_teach.core.errors import ValidationError

if TYPE_CHECKING:
    from robota_teach.core.drama._network import Drama

FORMAT = "drama-knowledge"
STATE_FORMAT = "drama-state"
FIELDS = ("format", "version", "decay", "flip_ratio", "fire_at_delay", "units", "connections",
          "erased")


def check_document(data: Any) -> None:
    """Refuse a knowledge document with fields or shapes ``export_params`` never writes.

    Loading checks the values against a network; this checks the document on its own, before
    it is kept as an event: only the known fields, units a list of names, connections a list of
    5- or 7-field rows of scalars, erased a list of name pairs.
    """
    if not isinstance(data, dict):
        raise ValidationError("DRAMA knowledge must be a JSON object")
    unknown = sorted(str(k) for k in set(data) - set(FIELDS))
    if unknown:
        word = "field" if len(unknown) == 1 else "fields"
        raise ValidationError(f"unknown {word} in DRAMA knowledge: {', '.join(unknown)}")
    units = data.get("units", ())
    if not isinstance(units, list | tuple) or not all(isinstance(u, str) for u in units):
        raise ValidationError("DRAMA knowledge: units must be a list of unit names")
    for row in _rows(data, "connections"):
        if len(row) not in (5, 7) or not all(isinstance(x, str | int | float | bool)
                                              for x in row):
            raise ValidationError(f"DRAMA knowledge: bad connection {_short(row)}")
    for pair in _rows(data, "erased"):
        if len(pair) != 2 or not all(isinstance(m, str) for m in pair):
            raise ValidationError(f"DRAMA knowledge: bad erased pair {_short(pair)}")


def _rows(data: dict[str, Any], key: str) -> list[Any]:
    rows = data.get(key, ())
    if not isinstance(rows, list | tuple) or not all(isinstance(r, list | tuple) for r in rows):
        raise ValidationError(f"DRAMA knowledge: {key} must be a list of lists")
    return list(rows)


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _stored(net: Drama) -> npt.NDArray[np.bool_]:
    mask = (net._cf > 0) | net._fixed
    np.fill_diagonal(mask, False)
    return mask


def export_knowledge(net: Drama) -> dict[str, Any]:
    rows, cols = np.nonzero(_stored(net))
    names = net.units
    tp, cf, tpa, cfa = net._slot_matrices()
    conns = tuple(
        (names[s], names[d], float(tp[s, d]), float(cf[s, d]), bool(net._fixed[s, d]),
         float(tpa[s, d]), float(cfa[s, d]))
        for s, d in zip(rows.tolist(), cols.tolist(), strict=True)
    )
    return {
        "format": FORMAT,
        "version": 1,
        "decay": net.params.decay,
        "flip_ratio": net.params.flip_ratio,
        "fire_at_delay": net.params.fire_at_delay,
        "units": names,
        "connections": conns,
        "erased": net.erased_pairs,
    }


def load_knowledge(net: Drama, data: dict[str, Any], replace: bool, strict: bool) -> None:
    """Validate everything first, then write: a rejected load leaves ``net`` unchanged."""
    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("version") != 1:
        raise ValidationError("not DRAMA knowledge (format 'drama-knowledge', version 1)")
    if data.get("decay") != net.params.decay:
        raise ValidationError(
            f"DRAMA knowledge has decay {data.get('decay')!r}, this network {net.params.decay!r}:"
            " time parameters would mean other delays"
        )
    for name in ("flip_ratio", "fire_at_delay"):  # absent: written by the robust reading
        if data.get(name, True) != getattr(net.params, name):
            raise ValidationError(
                f"DRAMA knowledge has {name}={data.get(name, True)!r}, this network "
                f"{getattr(net.params, name)!r}: time parameters would mean other delays")
    conns = [c for c in (_check_connection(net, c, strict) for c in data.get("connections", ()))
             if c is not None]
    erased = [p for p in (_check_pair(net, p, strict) for p in data.get("erased", ()))
              if p is not None]
    if replace:
        for m in net._slot_matrices():
            m[:] = 0.0
        net._fixed[:] = False
        net._blocked[:] = False
        net._reset_diagonal()
    mats = net._slot_matrices()
    for s, d, fixed, values in conns:
        for m, v in zip(mats, values, strict=True):
            m[s, d] = v
        net._fixed[s, d] = fixed
    for a, b in erased:
        net._blocked[a, b] = net._blocked[b, a] = True


Checked = tuple[int, int, bool, tuple[float, float, float, float]]


def _check_connection(net: Drama, item: Any, strict: bool) -> Checked | None:
    try:
        src, dst, tp, cf, fixed, *rest = item
        numbers = [float(x) for x in (tp, cf, *rest)]
    except (TypeError, ValueError):
        raise ValidationError(
            f"bad DRAMA connection {item!r}: need (src, dst, tp, cf, fixed[, tp_alt, cf_alt])"
        ) from None
    if len(rest) not in (0, 2):
        raise ValidationError(f"bad DRAMA connection {item!r}: 5 or 7 fields expected")
    if src not in net._index or dst not in net._index:
        if strict:
            missing = src if src not in net._index else dst
            raise ValidationError(f"DRAMA knowledge names unit {missing!r}, not in this network")
        return None
    s, d = net._index[src], net._index[dst]
    if s == d or numbers[0] <= 0 or any(not (x >= 0 and math.isfinite(x)) for x in numbers):
        raise ValidationError(f"bad DRAMA connection {src} -> {dst}: values {numbers!r}")
    if not isinstance(fixed, bool):
        raise ValidationError(f"bad DRAMA connection {src} -> {dst}: fixed must be a bool")
    if not rest:
        numbers += [0.0, 0.0]
    tp_, cf_, tpa, cfa = numbers
    return s, d, fixed, (tp_, cf_, tpa, cfa)


def _check_pair(net: Drama, item: Any, strict: bool) -> tuple[int, int] | None:
    try:
        a, b = item
    except (TypeError, ValueError):
        raise ValidationError(f"bad erased modality pair {item!r}") from None
    if a not in net.modalities or b not in net.modalities:
        if strict:
            raise ValidationError(f"DRAMA knowledge erases unknown modality pair ({a}, {b})")
        return None
    return net.modalities.index(a), net.modalities.index(b)


def state_of(net: Drama) -> dict[str, Any]:
    names = net.units
    return {
        "format": STATE_FORMAT,
        "version": 1,
        "params": net.params.to_dict(),
        "clock": net.clock,
        "input_tick": _trace_out(names, net._input_tick),
        "echo_tick": _trace_out(names, net._echo_tick),
        "excite_tick": _trace_out(names, net._excite_tick),
        "knowledge": export_knowledge(net),
    }


def network_from_state(cls: type[Drama], data: dict[str, Any]) -> Drama:
    if not isinstance(data, dict) or data.get("format") != STATE_FORMAT:
        raise ValidationError("not a DRAMA state (format 'drama-state')")
    knowledge = data["knowledge"]
    net = cls(tuple(knowledge["units"]), DramaParams.from_legacy(dict(data["params"])))
    net.load_params(knowledge, replace=True, strict=True)
    net.clock = int(data["clock"])
    net._input_tick = _trace_in(net, data["input_tick"])
    net._echo_tick = _trace_in(net, data.get("echo_tick", ()))  # absent before echoes
    net._excite_tick = _trace_in(net, data["excite_tick"])
    return net


def _trace_out(names: tuple[str, ...], trace: dict[int, int]) -> tuple[tuple[str, int], ...]:
    return tuple((names[k], t) for k, t in sorted(trace.items(), key=lambda kt: (kt[1], kt[0])))


def _trace_in(net: Drama, items: Any) -> dict[int, int]:
    """A trace in firing order (tick, then unit index), as the network keeps it."""
    pairs = sorted(((int(t), net.index(n)) for n, t in items))
    return {k: t for t, k in pairs}


def list_connections(net: Drama, min_cf: float, limit: int | None) -> list[Connection]:
    mask = _stored(net) & ((net._cf > min_cf) | net._fixed)
    rows, cols = np.nonzero(mask)
    found = [
        Connection(
            net.units[s], net.units[d], float(net._tp[s, d]), float(net._cf[s, d]),
            _delay(net, float(net._tp[s, d]), bool(net._fixed[s, d])), bool(net._fixed[s, d]),
        )
        for s, d in zip(rows.tolist(), cols.tolist(), strict=True)
    ]
    found.sort(key=lambda c: (-c.cf, net._index[c.src], net._index[c.dst]))
    return found if limit is None else found[:limit]


def _delay(net: Drama, tp: float, fixed: bool) -> float:
    """A connection's delay in ticks as users read it (see ``Connection``)."""
    params = net.params
    offset = math.log(tp) / math.log(params.decay)
    if fixed:
        return offset + params.lag
    return offset if params.flip_ratio else -offset
