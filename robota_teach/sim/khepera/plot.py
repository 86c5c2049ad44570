"""Drawing a run: the arena, obstacles, lamp, objects, containers and the path taken."""

from __future__ import annotations

import math
from collections.abc import Sequence

from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.world import Pose, WorldSpec

_MATERIAL_COLOURS = {"plastic": "tab:blue", "copper": "tab:orange"}
_CONTAINER_COLOURS = {"basket": "tab:green", "cupboard": "tab:purple"}


def plot_run(spec: WorldSpec, path: Sequence[Pose], out_file: str, title: str = "") -> None:
    """Write a PNG (or any format matplotlib infers from ``out_file``) of one run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle

    fig, ax = plt.subplots(figsize=(8.2, 7.0 * spec.height / max(spec.width, 1e-9) + 0.6))
    ax.add_patch(Rectangle((0, 0), spec.width, spec.height, fill=False, lw=2, ec="black"))
    for box in spec.obstacles:
        ax.add_patch(Rectangle((box.x, box.y), box.width, box.height, fc="0.55", ec="0.3"))
    for c in spec.containers:
        ax.add_patch(Circle((c.x, c.y), B.CONTAINER_RADIUS, fc="white", lw=2,
                            ec=_CONTAINER_COLOURS.get(c.name, "black")))
        held = [oid for oid, name in spec.contents if name == c.name]
        ax.annotate(f"{c.name} {''.join(map(str, c.barcode))}\n{len(held)} inside", (c.x, c.y),
                    ha="center", va="center", fontsize=7)
    contained = {oid for oid, _ in spec.contents}
    for o in spec.objects:
        if o.id in contained:
            continue  # counted in its container's label
        carried = o.id == spec.carried
        ax.add_patch(Circle((o.x, o.y), B.OBJECT_RADIUS, fc=_MATERIAL_COLOURS.get(o.material),
                            ec="tab:red" if carried else "black", lw=1.5 if carried else 0.5))
    if spec.lamp is not None:
        ax.plot(*spec.lamp, marker="*", ms=18, mec="black",
                color="gold" if spec.lamp_on else "0.85", ls="none",
                label="lamp on" if spec.lamp_on else "lamp off")
    if path:
        ax.plot([p.x for p in path], [p.y for p in path], color="tab:red", lw=1.2,
                label="path")
        _draw_robot(ax, path[0], "0.6")
        _draw_robot(ax, path[-1], "tab:red")
    for material, colour in _MATERIAL_COLOURS.items():
        if any(o.material == material for o in spec.objects):
            ax.plot([], [], "o", color=colour, label=material)
    ax.set_xlim(-2, spec.width + 2)
    ax.set_ylim(-2, spec.height + 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.8)
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(out_file, dpi=110)
    plt.close(fig)


def _draw_robot(ax: object, pose: Pose, colour: str) -> None:
    from matplotlib.patches import Circle

    r = B.ROBOT_RADIUS
    ax.add_patch(Circle((pose.x, pose.y), r, fc="none", ec=colour, lw=1.5))  # type: ignore[attr-defined]
    ax.plot([pose.x, pose.x + r * math.cos(pose.heading)],  # type: ignore[attr-defined]
            [pose.y, pose.y + r * math.sin(pose.heading)], color=colour, lw=1.5)
