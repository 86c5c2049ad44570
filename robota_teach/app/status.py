"""``status``: where a teaching session is now, what it learned, and its last events.

The session is opened as a live session (``app.live``: resumed from its latest world
checkpoint), so this costs what one teaching command costs; nothing is appended.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from robota_teach.app.live import KheperaLive, RobotaLive, open_live
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent
from robota_teach.storage.store import EventStore

LAST_EVENTS = 10
TIMELINE_TICKS = 400  # the doll's last 20 s, for --plot


def status(store: EventStore, session: str, last: int = LAST_EVENTS,
           plot: Path | None = None) -> dict[str, Any]:
    """The live session's ``view()``, its ``last`` events, and a figure of it now if ``plot``."""
    if last < 0:
        raise ValidationError(f"--last must be 0 or more, got {last}")
    if store.get_session(session).robot == "wheeled":  # no live session: re-simulated
        from robota_teach.app.wheeled_status import view as wheeled_view

        view, version = wheeled_view(store, session, plot)
    else:
        live = open_live(store, session)
        view, version = live.view(), live.version
        if plot is not None:
            draw(store, live, Path(plot))
            view["plot"] = str(plot)
    recent = store.read_stream(session, after_version=max(0, version - last))
    view["last_events"] = [describe(e) for e in recent] if last else []
    return view


def describe(stored: StoredEvent) -> dict[str, Any]:
    """An event by position, type and tick, with a one-line summary of its payload."""
    return {"position": stored.position, "version": stored.version, "type": stored.event_type,
            "tick": stored.tick, "summary": summary(stored.event.to_payload())}


def summary(payload: dict[str, Any]) -> str:
    """``key=value`` for each payload field but the state vector, every value whole (a
    terminal may cut the line; JSON and pipes get it all)."""
    parts = []
    for key, value in payload.items():
        if key == "state":
            continue
        text = json.dumps(value, separators=(",", ":"), sort_keys=True, ensure_ascii=False)
        parts.append(f"{key}={text}")
    return " ".join(parts)


def draw(store: EventStore, live: KheperaLive | RobotaLive, out: Path) -> None:
    """The Khepera's world as it is now, or the doll's last ``TIMELINE_TICKS`` ticks."""
    if isinstance(live, KheperaLive):
        from robota_teach.sim.khepera.plot import plot_run

        pose = live.sim.pose
        plot_run(live.sim.spec, [pose], str(out),
                 f"{live.name} now (version {live.version}, tick {live.sim.tick})")
        return
    from robota_teach.sim.robota.timeline_plot import plot_timeline

    clock = live.clock
    since = max(0, clock - TIMELINE_TICKS)
    recent = [e for e in store.read_stream(live.name, after_version=max(0, live.version - 4000))
              if e.tick >= since]
    plot_timeline(out, recent, since, clock, f"{live.name}: the doll's last "
                  f"{(clock - since) * 50 / 1000:g} s (posture {live.world.body.posture})")
