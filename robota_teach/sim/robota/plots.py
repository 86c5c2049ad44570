"""Plots of the doll: a run's timeline against its demonstration, and the DRAMA network.

Timelines draw every bit as a bar from the tick it rose to the tick it fell (its duration), and
a replayed sound slot as a 2-second bar carrying its word, so a proto-sentence reads along the
time axis. The network plot shows the confidence factors (cf) beside the delays the time
parameters (tp) encode, units grouped by modality with separators between the groups.
:func:`draw_timeline` and :func:`draw_network` build the figures (tests read their artists);
:func:`plot_run` and :func:`plot_heatmap` write them.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from robota_teach.core.robota.events import ActuatorChanged, SensorChanged, SoundPlayed
from robota_teach.core.robota.units import MODALITIES, TICK_MS, modality
from robota_teach.sim.figures import png_unless_named

SLOT_TICKS = 40  # a sound slot lasts 2 s
FONT = 9  # points: readable when printed one column wide
MODALITY_NAMES = {"ir": "infra-red", "switch": "touch", "tilt": "tilt", "key": "keys",
                  "motor": "motors"}


@dataclass(frozen=True)
class Bar:
    """One unit on from ``start`` for ``ticks`` ticks; ``word`` for a replayed sound slot."""

    unit: str
    start: int
    ticks: int
    word: str = ""


def bars_of(events: Iterable[Any], origin: int = 0, window: tuple[int, int] | None = None
            ) -> list[Bar]:
    """The bars of a log's sensor, actuator and sound events (objects with ``.event``), ticks
    relative to ``origin``; a bit still on at the end lasts one tick. ``window`` (relative
    ticks) keeps the bars that start inside it."""
    rose: dict[str, int] = {}
    bars: list[Bar] = []
    last = origin
    for item in events:
        ev = getattr(item, "event", item)
        if isinstance(ev, SensorChanged | ActuatorChanged):
            last = max(last, ev.tick)
            if ev.value == 1:
                rose.setdefault(ev.unit, ev.tick)
            elif ev.unit in rose:
                start = rose.pop(ev.unit)
                bars.append(Bar(ev.unit, start - origin, max(1, ev.tick - start)))
        elif isinstance(ev, SoundPlayed):
            bars.append(Bar(f"key:{ev.key}", ev.tick - origin, SLOT_TICKS, ev.text))
    bars.extend(Bar(unit, start - origin, 1) for unit, start in rose.items())
    if window is not None:
        bars = [b for b in bars if window[0] <= b.start <= window[1]]
    return sorted(bars, key=lambda b: (b.start, b.unit))


def last_presentation(events: Iterable[Any], units: Sequence[str]) -> int | None:
    """The tick the trigger's units last rose in a teaching log."""
    ticks = [ev.tick for ev in (getattr(i, "event", i) for i in events)
             if isinstance(ev, SensorChanged) and ev.value == 1 and ev.unit in units]
    return ticks[-1] if ticks else None


def _order(units: Iterable[str]) -> list[str]:
    """Units grouped by modality in the network's order, sorted within a group."""
    rank = {m: n for n, m in enumerate(MODALITIES)}

    def key(unit: str) -> tuple[int, int, str]:
        detail = unit.partition(":")[2]
        return (rank.get(modality(unit), len(rank)), int(detail) if detail.isdigit() else -1,
                detail)

    return sorted(set(units), key=key)


def draw_timeline(panels: Sequence[tuple[str, Sequence[Bar]]], title: str = "") -> Any:
    """One panel per (heading, bars), sharing the time axis (seconds from each panel's 0)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = _order(b.unit for _h, bars in panels for b in bars)
    row = {u: n for n, u in enumerate(names)}
    height = 1.2 + 0.32 * max(len(names), 2)
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, height * len(panels)), sharex=True,
                             squeeze=False)
    for axis, (heading, bars) in zip(axes[:, 0], panels, strict=True):
        for b in bars:
            colour = f"C{MODALITIES.index(modality(b.unit)) % 10}" \
                if modality(b.unit) in MODALITIES else "0.4"
            start, width = b.start * TICK_MS / 1000, b.ticks * TICK_MS / 1000
            axis.broken_barh([(start, width)], (row[b.unit] - 0.35, 0.7), facecolors=colour,
                             edgecolors="black", linewidth=0.4)
            if b.word:
                axis.annotate(f"\u201c{b.word}\u201d", (start + width / 2, row[b.unit]),
                              ha="center", va="center", fontsize=FONT, fontweight="bold")
        axis.set_yticks(range(len(names)), names, fontsize=FONT)
        axis.set_ylim(-0.6, len(names) - 0.4)
        axis.invert_yaxis()
        axis.set_title(heading, fontsize=FONT + 1)
        axis.grid(axis="x", alpha=0.3)
        axis.tick_params(axis="x", labelsize=FONT)
        _separate(axis, names, horizontal=True)
    axes[-1, 0].set_xlabel("seconds", fontsize=FONT + 1)
    if title:
        fig.suptitle(title, fontsize=FONT + 2)
    fig.tight_layout()
    return fig


def plot_run(path: Path, trigger: str, stream: Sequence[Any], trigger_units: list[str],
             retrieved: list[dict[str, Any]], memory: int, *, run_log: Sequence[Any] = (),
             title: str = "") -> None:
    """A run against its demonstration: the bits around the trigger's last teaching
    presentation, and what the doll did after the trigger (from ``run_log``, the run's events;
    without it, the retrieved units as one-tick bars)."""
    import matplotlib.pyplot as plt

    at = last_presentation(stream, trigger_units)
    taught = bars_of(stream, at, (-memory, memory)) if at is not None else []
    if run_log:
        got = bars_of(run_log)
    else:
        got = [Bar(u, 0, 1) for u in trigger_units] + \
            [Bar(str(r["unit"]), int(r["tick"]), 1) for r in retrieved]
    fig = draw_timeline([("demonstration (0 = the trigger's last presentation)", taught),
                         (f"retrieval by {trigger} (0 = trigger)", got)], title)
    fig.savefig(path, dpi=110, bbox_inches="tight", format=png_unless_named(path))
    plt.close(fig)


def _groups(names: Sequence[str]) -> list[tuple[str, int, int]]:
    """(modality, first index, last index) of each run of one modality in ``names``."""
    out: list[tuple[str, int, int]] = []
    for n, u in enumerate(names):
        m = modality(u)
        if out and out[-1][0] == m:
            out[-1] = (m, out[-1][1], n)
        else:
            out.append((m, n, n))
    return out


def _separate(axis: Any, names: Sequence[str], horizontal: bool = True,
              vertical: bool = False) -> None:
    """Lines between modality groups (their gid is ``modality-separator`` for tests)."""
    for _m, first, _last in _groups(names)[1:]:
        if horizontal:
            axis.axhline(first - 0.5, color="black", lw=1.0, gid="modality-separator")
        if vertical:
            axis.axvline(first - 0.5, color="black", lw=1.0, gid="modality-separator")


def draw_network(names: Sequence[str], cf: np.ndarray, delay_s: np.ndarray, title: str = ""
                 ) -> Any:
    """cf and the delays (seconds, from tp) of every connection source -> target, side by
    side, units grouped by modality. Self-connections (the decay) and absent connections are
    left blank."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    order = [names.index(u) for u in _order(names)]
    ordered = [names[i] for i in order]
    cf = cf[np.ix_(order, order)].astype(float)
    delay_s = delay_s[np.ix_(order, order)].astype(float)
    absent = (cf <= 0) | np.eye(len(ordered), dtype=bool)
    size = 2.5 + 0.26 * len(ordered)
    fig, axes = plt.subplots(1, 2, figsize=(2 * size + 2.2, size + 0.8))
    for axis, values, cmap, label in ((axes[0], cf, "viridis", "confidence factor cf"),
                                      (axes[1], delay_s, "magma_r", "delay from tp (s)")):
        note = label if values is cf else "seconds (< 0: the target came first)"
        image = axis.imshow(np.ma.masked_where(absent, values), cmap=cmap)
        axis.set_xticks(range(len(ordered)), ordered, rotation=90, fontsize=FONT - 1)
        axis.set_yticks(range(len(ordered)), ordered, fontsize=FONT - 1)
        axis.set_xlabel("target unit", fontsize=FONT + 1)
        axis.set_ylabel("source unit", fontsize=FONT + 1)
        axis.set_title(label, fontsize=FONT + 1)
        _separate(axis, ordered, horizontal=True, vertical=True)
        bar = fig.colorbar(image, ax=axis, fraction=0.046, pad=0.03)
        bar.set_label(note, fontsize=FONT)
        bar.ax.tick_params(labelsize=FONT - 1)
    if title:
        fig.suptitle(title, fontsize=FONT + 2)
    fig.tight_layout()
    return fig


def plot_heatmap(path: Path, names: list[str], cf: np.ndarray, title: str,
                 delay_s: np.ndarray | None = None) -> None:
    """Write :func:`draw_network` (delays blank when ``delay_s`` is not given)."""
    import matplotlib.pyplot as plt

    delays = np.zeros_like(cf, dtype=float) if delay_s is None else delay_s
    fig = draw_network(names, cf, delays, title)
    fig.savefig(path, dpi=110, bbox_inches="tight", format=png_unless_named(path))
    plt.close(fig)
