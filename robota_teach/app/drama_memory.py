"""Inspecting a Robota's DRAMA network as a projection: at any position, and diffs."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robota_teach.app.database import projections_of
from robota_teach.app.robota_memory import network_of
from robota_teach.core.drama import Drama
from robota_teach.core.errors import ValidationError
from robota_teach.core.robota.network import preset_of
from robota_teach.storage.store import EventStore

TOLERANCE = 1e-9


DRAMA_ROBOTS = ("robota", "wheeled")  # the robots whose memory is a DRAMA network


def network_at(store: EventStore, session: str, at: int | None = None,
               include_retracted: bool = False) -> tuple[Drama, int]:
    info = store.get_session(session)
    if info.robot not in DRAMA_ROBOTS:
        raise ValidationError(
            f"session {session!r} is a {info.robot} session; DRAMA is the network of "
            f"{' and '.join(DRAMA_ROBOTS)} sessions (use `memory show` for a Khepera)"
        )
    state, position = projections_of(store).state_at(session, at, include_retracted)
    if state.driver is None:
        raise ValidationError(f"session {session!r} has no network at position {position}")
    if info.robot == "wheeled":
        from robota_teach.app.wheeled_memory import ADAPTER

        net = ADAPTER.network_of(state)
        assert net is not None
        return net, position
    return network_of(state), position


def show(store: EventStore, session: str, at: int | None = None, limit: int = 20,
         plot: Path | None = None, include_retracted: bool = False) -> dict[str, Any]:
    net, position = network_at(store, session, at, include_retracted)
    conns = sorted(net.connections(), key=lambda c: (-c.cf, c.src, c.dst))
    settings = store.get_session(session).settings
    result: dict[str, Any] = {
        "session": session, "at": position, "include_retracted": include_retracted,
        "units": len(net.units),
        "preset": preset_of(settings), "preset_recorded": "drama_preset" in settings,
        "parameters": net.params.to_dict(), "deviations": net.params.deviations(),
        "connections": len(conns), "erased": [list(p) for p in net.erased_pairs],
        "strongest": [_connection(c) for c in conns[:limit]],
    }
    if plot is not None:
        draw_network_at(store, session, net, position, plot)
        result["plot"] = str(plot)
    return result


def draw_network_at(store: EventStore, session: str, net: Drama, position: int, out: Path
                    ) -> None:
    """The network figure: cf beside the delays tp encodes, titled by session and tick."""
    import numpy as np

    from robota_teach.core.robota.units import TICK_MS
    from robota_teach.sim.robota.plots import plot_heatmap

    names = list(net.units)
    index = {u: n for n, u in enumerate(names)}
    _tp, cf, _fixed = net.matrices()
    delays = np.zeros_like(cf, dtype=float)
    for c in net.connections():
        delays[index[c.src], index[c.dst]] = c.delay * TICK_MS / 1000
    tick = 0
    for event in store.read_all(stream=session, until=position):  # streamed: the last tick
        tick = event.tick
    plot_heatmap(out, names, cf, f"DRAMA network of {session} at tick {tick} "
                 f"({tick * TICK_MS / 1000:.1f} s)", delays)


def diff_networks(a: Drama, b: Drama, tolerance: float = TOLERANCE) -> dict[str, Any]:
    """Connections gained, lost, and changed in tp or cf by more than ``tolerance``."""
    before = {(c.src, c.dst): c for c in a.connections()}
    after = {(c.src, c.dst): c for c in b.connections()}
    changed = []
    for key in sorted(before.keys() & after.keys()):
        x, y = before[key], after[key]
        if abs(x.tp - y.tp) > tolerance or abs(x.cf - y.cf) > tolerance or x.fixed != y.fixed:
            changed.append({"src": key[0], "dst": key[1], "tp": {"from": x.tp, "to": y.tp},
                            "cf": {"from": x.cf, "to": y.cf}})
    return {
        "gained": [_connection(after[k]) for k in sorted(after.keys() - before.keys())],
        "lost": [_connection(before[k]) for k in sorted(before.keys() - after.keys())],
        "changed": changed,
        "units": {"only_from": sorted(set(a.units) - set(b.units)),
                  "only_to": sorted(set(b.units) - set(a.units))},
        "tolerance": tolerance,
    }


def is_empty(diff: dict[str, Any]) -> bool:
    return not (diff["gained"] or diff["lost"] or diff["changed"]
                or diff["units"]["only_from"] or diff["units"]["only_to"])


def diff_positions(store: EventStore, session: str, from_position: int, to_position: int,
                   tolerance: float = TOLERANCE) -> dict[str, Any]:
    a, _ = network_at(store, session, from_position)
    b, _ = network_at(store, session, to_position)
    return {"session": session, "from": from_position, "to": to_position,
            **diff_networks(a, b, tolerance)}


def diff_sessions(store: EventStore, session_a: str, session_b: str,
                  tolerance: float = TOLERANCE) -> dict[str, Any]:
    a, _ = network_at(store, session_a)
    b, _ = network_at(store, session_b)
    return {"from": session_a, "to": session_b, **diff_networks(a, b, tolerance)}


def _connection(c: Any) -> dict[str, Any]:
    return {"src": c.src, "dst": c.dst, "tp": c.tp, "cf": c.cf,
            "delay_ticks": round(c.delay, 3), "fixed": c.fixed}
