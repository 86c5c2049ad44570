"""Drawing a wheeled run: the arena, its landmarks and hill, both paths, and the words said."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from robota_teach.sim.wheeled.arena import Arena, Pose
from robota_teach.sim.wheeled.body import ROBOT_RADIUS

COLOURS = {"teacher": "tab:blue", "learner": "tab:red", "human": "tab:green"}


def plot_run(path: Path | str, arena: Arena, teacher: Sequence[Pose], learner: Sequence[Pose],
             words: Sequence[tuple[str, str, float, float]], title: str = "") -> None:
    """Write a PNG of a run; ``words`` are (sender, word, x, y): where each word was said."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle

    fig, ax = plt.subplots(figsize=(9.0, 1.0 + 7.0 * arena.height / arena.width))
    ax.add_patch(Rectangle((0, 0), arena.width, arena.height, fill=False, lw=2, ec="black"))
    for hill in arena.hills:
        for radius in (hill.top, hill.radius):
            ax.add_patch(Circle((hill.x, hill.y), radius, fill=False, ls=":",
                                ec="tab:brown", lw=1))
        ax.annotate("hill", (hill.x, hill.y), ha="center", va="center", fontsize=7,
                    color="tab:brown")
    if arena.foil is not None:
        f = arena.foil
        ax.add_patch(Rectangle((f.x, f.y), f.width, f.height, fc="0.85", ec="0.5", hatch="//"))
        ax.annotate("foil", f.centre, ha="center", va="center", fontsize=7)
    if arena.lamp is not None:
        lamp = arena.lamp
        ax.add_patch(Circle((lamp.x, lamp.y), lamp.radius, fc="lightyellow", ec="gold"))
        ax.plot(lamp.x, lamp.y, marker="*", ms=14, color="gold", mec="black", ls="none")
    if arena.box is not None:
        b = arena.box
        ax.add_patch(Rectangle((b.x, b.y), b.width, b.height, fc="0.55", ec="0.3"))
        ax.annotate("box", b.centre, ha="center", va="center", fontsize=7, color="white")
    for name, poses in (("teacher", teacher), ("learner", learner)):
        if poses:
            ax.plot([p.x for p in poses], [p.y for p in poses], color=COLOURS[name], lw=1.0,
                    label=f"{name} path", alpha=0.8)
            _robot(ax, poses[-1], COLOURS[name])
    for sender, word, x, y in words:
        colour = COLOURS.get(sender, "black")
        ax.plot(x, y, marker="o", ms=3, color=colour, ls="none")
        ax.annotate(word, (x, y), xytext=(3, 3), textcoords="offset points", fontsize=6,
                    color=colour)
    for sender in sorted({s for s, *_ in words}):
        ax.plot([], [], marker="o", ms=3, ls="none", color=COLOURS.get(sender, "black"),
                label=f"words said by the {sender}")
    ax.set_xlim(-5, arena.width + 5)
    ax.set_ylim(-5, arena.height + 5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm, east)")
    ax.set_ylabel("y (cm, north)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _robot(ax: object, pose: Pose, colour: str) -> None:
    from matplotlib.patches import Circle

    r = ROBOT_RADIUS
    ax.add_patch(Circle((pose.x, pose.y), r, fc="none", ec=colour, lw=1.5))  # type: ignore[attr-defined]
    ax.plot([pose.x, pose.x + r * math.cos(pose.heading)],  # type: ignore[attr-defined]
            [pose.y, pose.y + r * math.sin(pose.heading)], color=colour, lw=1.5)
