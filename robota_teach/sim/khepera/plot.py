"""Drawing a run: the arena, the objects where they started and where they ended, the path in
time, where it started and ended, and every collision.

:func:`draw_run` builds the figure (tests read its artists); :func:`plot_run` writes it to a file.
A collision is a bump: the first blocked motion against a contact (pushing on against the same
wall is one collision), counted as the simulator counts them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from robota_teach.sim.figures import png_unless_named
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.world import Pose, WorldSpec

MATERIAL_COLOURS = {"plastic": "tab:blue", "copper": "tab:orange"}
CONTAINER_COLOURS = {"basket": "tab:green", "cupboard": "tab:purple"}
DRIVING = frozenset({"forward", "backward", "turn_left", "turn_right"})
FONT = 9  # points: readable when the figure is printed one column wide


def bumps(primitives: Sequence[str], blocked: Sequence[bool]) -> list[int]:
    """Indices of the steps that began a collision: a blocked motion after an unblocked one
    (arm and gripper steps neither touch nor leave a contact)."""
    found, touching = [], False
    for i, (primitive, hit) in enumerate(zip(primitives, blocked, strict=True)):
        if primitive not in DRIVING:
            continue
        if hit and not touching:
            found.append(i)
        touching = hit
    return found


def draw_run(spec: WorldSpec, path: Sequence[Pose], *, start: WorldSpec | None = None,
             ticks: Sequence[int] | None = None, primitives: Sequence[str] | None = None,
             blocked: Sequence[bool] | None = None, tick_s: float = 0.05,
             title: str = "") -> Any:
    """The figure of one run. ``spec`` is the world as the run left it, ``start`` as it began
    (default: ``spec``); ``path`` the poses before each step and after the last; ``ticks`` the
    tick of each pose (colours the path by time); ``primitives`` and ``blocked`` per step
    (mark the collisions)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    fig, ax = plt.subplots(figsize=(8.6, 6.4 * spec.height / max(spec.width, 1e-9) + 0.8))
    ax.add_patch(Rectangle((0, 0), spec.width, spec.height, fill=False, lw=2, ec="black"))
    for box in spec.obstacles:
        ax.add_patch(Rectangle((box.x, box.y), box.width, box.height, fc="0.55", ec="0.3"))
    _draw_containers(ax, spec)
    _draw_objects(ax, start or spec, spec)
    if spec.lamp is not None:
        ax.plot(*spec.lamp, marker="*", ms=18, mec="black",
                color="gold" if spec.lamp_on else "0.85", ls="none",
                label="lamp on" if spec.lamp_on else "lamp off")
    if path:
        _draw_path(fig, ax, path, ticks, tick_s)
        if primitives is not None and blocked is not None:
            _draw_collisions(ax, path, primitives, blocked)
    ax.set_xlim(-2, spec.width + 2)
    ax.set_ylim(-2, spec.height + 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)", fontsize=FONT + 1)
    ax.set_ylabel("y (cm)", fontsize=FONT + 1)
    ax.tick_params(labelsize=FONT)
    ax.legend(loc="upper left", bbox_to_anchor=(1.22, 1.0), fontsize=FONT, framealpha=0.9)
    if title:
        ax.set_title(title, fontsize=FONT + 2)
    fig.tight_layout()
    return fig


def plot_run(spec: WorldSpec, path: Sequence[Pose], out_file: str, title: str = "",
             **details: Any) -> None:
    """Write the figure of :func:`draw_run` to ``out_file`` (PNG, or what its suffix says)."""
    import matplotlib.pyplot as plt

    fig = draw_run(spec, path, title=title, **details)
    fig.savefig(out_file, dpi=110, bbox_inches="tight", format=png_unless_named(out_file))
    plt.close(fig)


def _draw_containers(ax: Any, spec: WorldSpec) -> None:
    from matplotlib.patches import Circle

    for c in spec.containers:
        ax.add_patch(Circle((c.x, c.y), B.CONTAINER_RADIUS, fc="white", lw=2,
                            ec=CONTAINER_COLOURS.get(c.name, "black")))
        held = sorted(oid for oid, name in spec.contents if name == c.name)
        inside = ", ".join(held) if held else "empty"
        ax.annotate(f"{c.name}\n{inside}", (c.x, c.y), ha="center", va="center",
                    fontsize=FONT - 1)


def _draw_objects(ax: Any, start: WorldSpec, end: WorldSpec) -> None:
    """Each object's starting place (dashed outline) and where it ended (filled; in a
    container it is named in the container's label), with an arrow when it moved."""
    from matplotlib.patches import Circle, FancyArrowPatch

    started = {o.id: o for o in start.objects}
    contained = dict(end.contents)
    where = {c.name: (c.x, c.y) for c in end.containers}
    for o in start.objects:
        ax.add_patch(Circle((o.x, o.y), B.OBJECT_RADIUS, fill=False, ls="--", lw=1.2,
                            ec=MATERIAL_COLOURS.get(o.material, "black")))
    for o in end.objects:
        carried = o.id == end.carried
        at = where.get(contained[o.id], (o.x, o.y)) if o.id in contained else (o.x, o.y)
        if o.id not in contained:
            ax.add_patch(Circle((o.x, o.y), B.OBJECT_RADIUS, lw=1.5 if carried else 0.5,
                                fc=MATERIAL_COLOURS.get(o.material, "0.5"),
                                ec="tab:red" if carried else "black"))
        first = started.get(o.id)
        if first is not None and math.hypot(at[0] - first.x, at[1] - first.y) > 0.5:
            ax.add_patch(FancyArrowPatch((first.x, first.y), at, arrowstyle="->",
                                         mutation_scale=10, color="0.35", lw=0.8, ls=":"))
    materials = [m for m in MATERIAL_COLOURS if any(o.material == m for o in start.objects)]
    for m in materials:
        ax.plot([], [], "o", color=MATERIAL_COLOURS[m], label=f"{m} object, where it ended")
    if materials:
        ax.plot([], [], "o", mfc="none", mec="0.3", ls="none", label="object's starting place")


def _draw_path(fig: Any, ax: Any, path: Sequence[Pose], ticks: Sequence[int] | None,
               tick_s: float) -> None:
    from matplotlib.collections import LineCollection

    xy = [(p.x, p.y) for p in path]
    if ticks is not None and len(ticks) == len(path) and len(path) > 1:
        seconds = [t * tick_s for t in ticks]
        lines = LineCollection([[a, b] for a, b in zip(xy, xy[1:], strict=False)],
                               cmap="viridis", lw=1.8, label="path (colour: time)")
        lines.set_array(seconds[:-1])
        lines.set_clim(seconds[0], max(seconds[-1], seconds[0] + tick_s))
        ax.add_collection(lines)
        bar = fig.colorbar(lines, ax=ax, fraction=0.04, pad=0.02)
        bar.set_label("time (s)", fontsize=FONT + 1)
        bar.ax.tick_params(labelsize=FONT)
    else:
        ax.plot([x for x, _ in xy], [y for _, y in xy], color="tab:red", lw=1.2, label="path")
    _draw_robot(ax, path[0], "0.45")
    _draw_robot(ax, path[-1], "tab:red")
    ax.plot(path[0].x, path[0].y, marker="o", ms=7, mfc="white", mec="0.2", ls="none",
            label="start")
    ax.plot(path[-1].x, path[-1].y, marker="s", ms=7, mfc="tab:red", mec="black", ls="none",
            label="end")


def _draw_collisions(ax: Any, path: Sequence[Pose], primitives: Sequence[str],
                     blocked: Sequence[bool]) -> None:
    hits = bumps(primitives, blocked)
    points = [path[i + 1] for i in hits]  # where the robot stopped against the contact
    ax.plot([p.x for p in points], [p.y for p in points], marker="X", ms=9, mfc="tab:red",
            mec="black", ls="none", label=f"collision ({len(points)})", zorder=5)


def _draw_robot(ax: Any, pose: Pose, colour: str) -> None:
    from matplotlib.patches import Circle

    r = B.ROBOT_RADIUS
    ax.add_patch(Circle((pose.x, pose.y), r, fc="none", ec=colour, lw=1.5))
    ax.plot([pose.x, pose.x + r * math.cos(pose.heading)],
            [pose.y, pose.y + r * math.sin(pose.heading)], color=colour, lw=1.5)


def plot_trajectory(start: WorldSpec, trajectory: Any, out_file: str, title: str = "",
                    tick_s: float = 0.05) -> None:
    """Write the figure of a recorded run (a ``core.trajectory.Trajectory`` with its end)."""
    path = [Pose(*p) for p in trajectory.path]
    end = WorldSpec.from_dict(trajectory.world) if trajectory.world else start
    plot_run(end, path, out_file, title, start=start, ticks=[*trajectory.ticks,
                                                              trajectory.end_tick],
             primitives=trajectory.primitives, blocked=trajectory.collided, tick_s=tick_s)


def run_title(run: str, competence: str, ticks: Sequence[int], tick_s: float = 0.05) -> str:
    """A run's title: the run session, what it ran, and the ticks it spans (never a position)."""
    first, last = (ticks[0], ticks[-1]) if ticks else (0, 0)
    return (f"{run}: {competence}, ticks {first}-{last} "
            f"({(last - first) * tick_s:.1f} s)")


LEVEL_ROWS = ("behaviour", "task", "sequence", "primitive")
LEVEL_COLOURS = {"behaviour": "#f4c2c2", "task": "#c6dbef", "sequence": "#d9f0d3",
                 "primitive": "#eeeeee"}


def draw_hierarchy(levels: Mapping[str, str], uses: Mapping[str, Sequence[str]],
                   title: str = "") -> Any:
    """A competence hierarchy: one row per level (behaviours on top, primitives at the
    bottom), an arrow from each competence to every action it was taught with.
    ``levels``: label -> level (anything not named is a primitive)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = set(levels) | {a for used in uses.values() for a in used}
    rows: dict[str, list[str]] = {level: [] for level in LEVEL_ROWS}
    for name in sorted(names):
        rows[levels.get(name, "primitive")].append(name)
    shown = [level for level in LEVEL_ROWS if rows[level]]
    widest = max(len(rows[level]) for level in shown)
    fig, ax = plt.subplots(figsize=(max(5.0, 1.9 * widest), 1.2 + 1.1 * len(shown)))
    at: dict[str, tuple[float, float]] = {}
    for y, level in enumerate(reversed(shown)):
        for n, name in enumerate(rows[level]):
            at[name] = ((n + 0.5) * widest / len(rows[level]), float(y))
    for parent, used in uses.items():
        for child in used:
            ax.annotate("", xy=at[child], xytext=at[parent], gid="uses",
                        arrowprops={"arrowstyle": "->", "color": "0.4", "lw": 0.9,
                                    "shrinkA": 12, "shrinkB": 12})
    for name, (px, py) in at.items():
        level = levels.get(name, "primitive")
        ax.text(px, py, name, ha="center", va="center", fontsize=FONT, gid=f"node:{level}",
                bbox={"boxstyle": "round,pad=0.35", "fc": LEVEL_COLOURS[level], "ec": "0.3"})
    for y, level in enumerate(reversed(shown)):
        ax.text(-0.35, y, level, ha="right", va="center", fontsize=FONT, style="italic")
    ax.set_xlim(-1.4, widest + 0.2)
    ax.set_ylim(-0.6, len(shown) - 0.4)
    ax.axis("off")
    if title:
        ax.set_title(title, fontsize=FONT + 1)
    fig.tight_layout()
    return fig
