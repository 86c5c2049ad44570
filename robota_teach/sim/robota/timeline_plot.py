"""A figure of what the doll sensed and did over a span of ticks: one row of on-bars per unit."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from robota_teach.core.events import StoredEvent
from robota_teach.core.robota.events import ActuatorChanged, SensorChanged, SoundPlayed
from robota_teach.core.robota.units import TICK_MS

_SLOT_SECONDS = 2.0


def on_intervals(events: Sequence[StoredEvent], start: int, end: int
                 ) -> dict[str, list[tuple[int, int]]]:
    """For each detector and motor unit, the tick intervals it was on within [start, end]."""
    since: dict[str, int] = {}
    found: dict[str, list[tuple[int, int]]] = {}
    for stored in events:
        ev = stored.event
        if not isinstance(ev, SensorChanged | ActuatorChanged):
            continue
        if ev.value == 1:
            since.setdefault(ev.unit, ev.tick)
        elif ev.unit in since:
            found.setdefault(ev.unit, []).append((since.pop(ev.unit), ev.tick))
        else:  # on since before the events given
            found.setdefault(ev.unit, []).append((start, ev.tick))
    for unit, tick in since.items():
        found.setdefault(unit, []).append((tick, end))
    return {u: [(max(a, start), min(b, end)) for a, b in spans if b >= start and a <= end]
            for u, spans in sorted(found.items())}


def plot_timeline(out: Path, events: Sequence[StoredEvent], start: int, end: int,
                  title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spans = {u: s for u, s in on_intervals(events, start, end).items() if s}
    sounds = [e.event for e in events if isinstance(e.event, SoundPlayed)
              and start <= e.event.tick <= end]
    names = list(spans) + (["speaker"] if sounds else [])
    fig, axis = plt.subplots(figsize=(9, 1.5 + 0.3 * max(len(names), 2)))
    seconds = TICK_MS / 1000
    for row, unit in enumerate(spans):
        colour = "tab:red" if unit.startswith("motor:") else "tab:blue"
        axis.broken_barh([(a * seconds, max(b - a, 1) * seconds) for a, b in spans[unit]],
                         (row - 0.35, 0.7), color=colour)
    for sound in sounds:
        axis.broken_barh([(sound.tick * seconds, _SLOT_SECONDS)], (len(spans) - 0.35, 0.7),
                         color="tab:green")
        axis.annotate(sound.text, (sound.tick * seconds, len(spans)), fontsize=7, va="center")
    axis.set_yticks(range(len(names)), names, fontsize=7)
    axis.set_xlim(start * seconds, max(end, start + 1) * seconds)
    axis.set_xlabel("seconds of the doll's clock")
    axis.set_title(title)
    axis.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
