"""Plots: a run's timeline against the demonstration, and a heatmap of DRAMA confidences."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.core.events import StoredEvent
from robota_teach.core.robota.events import ActuatorChanged, SensorChanged
from robota_teach.core.robota.units import TICK_MS


def _rises_around(stream: list[StoredEvent], units: list[str], memory: int
                  ) -> list[tuple[int, str]]:
    """Bits that rose within the memory span around the trigger's last teaching presentation."""
    rises = [(s.event.tick, s.event.unit) for s in stream
             if isinstance(s.event, SensorChanged | ActuatorChanged) and s.event.value == 1]
    shown = [t for t, u in rises if u in units]
    if not shown:
        return []
    at = shown[-1]
    return [(t - at, u) for t, u in rises if at - memory <= t <= at + memory]


def plot_run(path: Path, trigger: str, stream: list[StoredEvent], trigger_units: list[str],
             retrieved: list[dict[str, Any]], memory: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    taught = _rises_around(stream, trigger_units, memory)
    got = [(0, u) for u in trigger_units] + [(int(r["tick"]), str(r["unit"])) for r in retrieved]
    names = sorted({u for _t, u in taught} | {u for _t, u in got})
    row = {u: n for n, u in enumerate(names)}
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 2 + 0.35 * max(len(names), 2) * 2),
                                      sharex=True)
    for axis, points, title in ((top, taught, "demonstration (0 = trigger's last presentation)"),
                                (bottom, got, f"retrieval by {trigger} (0 = trigger)")):
        seconds = [t * TICK_MS / 1000 for t, _u in points]
        axis.scatter(seconds, [row[u] for _t, u in points], marker="|", s=300)
        axis.set_yticks(range(len(names)), names)
        axis.set_title(title)
        axis.grid(axis="x", alpha=0.3)
    bottom.set_xlabel("seconds")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_heatmap(path: Path, names: list[str], cf: np.ndarray, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    off = cf.copy()
    np.fill_diagonal(off, 0.0)
    size = 3 + 0.22 * len(names)
    fig, axis = plt.subplots(figsize=(size + 1.5, size))
    image = axis.imshow(off, cmap="viridis")
    axis.set_xticks(range(len(names)), names, rotation=90, fontsize=6)
    axis.set_yticks(range(len(names)), names, fontsize=6)
    axis.set_xlabel("target unit")
    axis.set_ylabel("source unit")
    axis.set_title(title)
    fig.colorbar(image, ax=axis, label="cf")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
