"""What the Khepera screen shows, drawn as Rich text: the arena, the state, the hierarchy.

Pure functions of the simulator's ground truth and the hierarchy; no Textual here, so they are
tested on their own. The arena is a character grid whose cells are twice as tall as wide (as a
terminal's are), fitted to the space the screen gives it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rich.text import Text

from robota_teach.core.khepera.competences import GOAL_LABEL, STATE_FEATURES
from robota_teach.sim.khepera import Pose, WorldSpec
from robota_teach.sim.khepera import body as B

MATERIAL_STYLE = {"plastic": ("p", "bold bright_blue"), "copper": ("c", "bold dark_orange")}
CONTAINER_STYLE = {"basket": "green", "cupboard": "magenta"}
ARROWS = "→↗↑↖←↙↓↘"  # heading in eighths of a turn, counter-clockwise from +x
IR_LEVELS = "·▁▂▃▄▅▆▇█"
TRACE_LENGTH = 80


@dataclass(frozen=True)
class Grid:
    """Maps arena centimetres to character cells (``cols`` x ``rows``, y pointing up)."""

    width: float
    height: float
    cols: int
    rows: int

    @property
    def cell(self) -> float:
        """Centimetres per column; a row is two columns tall."""
        return max(self.width / self.cols, self.height / (2.0 * self.rows))

    @property
    def used(self) -> tuple[int, int]:
        """Columns and rows the arena covers at this scale."""
        c = self.cell
        return (max(1, min(self.cols, math.ceil(self.width / c - 1e-9))),
                max(1, min(self.rows, math.ceil(self.height / (2.0 * c) - 1e-9))))

    def at(self, x: float, y: float) -> tuple[int, int]:
        """(column, row) of a point; row 0 is the top (the far wall)."""
        cols, rows = self.used
        c = self.cell
        col = min(cols - 1, max(0, int(x / c)))
        row = min(rows - 1, max(0, int((self.height - y) / (2.0 * c))))
        return col, row

    def centre(self, col: int, row: int) -> tuple[float, float]:
        c = self.cell
        return (col + 0.5) * c, self.height - (row + 0.5) * 2.0 * c


def heading_arrow(heading: float) -> str:
    eighth = round((heading % (2.0 * math.pi)) / (math.pi / 4.0)) % 8
    return ARROWS[eighth]


def draw_arena(spec: WorldSpec, trace: Sequence[Pose], cols: int, rows: int) -> Text:
    """The arena inside a wall frame, fitted to ``cols`` x ``rows`` cells (frame included)."""
    grid = Grid(spec.width, spec.height, max(1, cols - 2), max(1, rows - 2))
    used_cols, used_rows = grid.used
    cells: list[list[tuple[str, str]]] = [[(" ", "")] * used_cols for _ in range(used_rows)]

    def put(x: float, y: float, glyph: str, style: str) -> None:
        col, row = grid.at(x, y)
        cells[row][col] = (glyph, style)

    for row in range(used_rows):
        for col in range(used_cols):
            x, y = grid.centre(col, row)
            if any(o.x <= x <= o.x + o.width and o.y <= y <= o.y + o.height
                   for o in spec.obstacles):
                cells[row][col] = ("█", "grey50")
            elif any(math.hypot(x - c.x, y - c.y) <= B.CONTAINER_RADIUS
                     for c in spec.containers):
                name = next(c.name for c in spec.containers
                            if math.hypot(x - c.x, y - c.y) <= B.CONTAINER_RADIUS)
                cells[row][col] = ("░", CONTAINER_STYLE.get(name, "white"))
    for pose in trace[-TRACE_LENGTH:]:
        col, row = grid.at(pose.x, pose.y)
        if cells[row][col][0] == " ":
            cells[row][col] = ("·", "red")
    for container in spec.containers:
        _label(cells, grid, container.x, container.y, _container_label(spec, container.name,
                                                                       container.barcode),
               f"bold {CONTAINER_STYLE.get(container.name, 'white')}")
    contained = {oid for oid, _ in spec.contents}
    for obj in spec.objects:
        if obj.id not in contained and obj.id != spec.carried:
            glyph, style = MATERIAL_STYLE.get(obj.material, ("o", "bold"))
            put(obj.x, obj.y, glyph, style)
    if spec.lamp is not None:
        put(spec.lamp[0], spec.lamp[1], "*", "bold yellow" if spec.lamp_on else "grey42")
    robot = spec.robot
    put(robot.x, robot.y, heading_arrow(robot.heading), "bold red")
    if spec.carried is not None:
        material = next((o.material for o in spec.objects if o.id == spec.carried), "")
        glyph, style = MATERIAL_STYLE.get(material, ("o", "bold"))
        reach = B.ROBOT_RADIUS + B.OBJECT_RADIUS
        gx = robot.x + reach * math.cos(robot.heading)
        gy = robot.y + reach * math.sin(robot.heading)
        if grid.at(gx, gy) != grid.at(robot.x, robot.y):
            put(gx, gy, glyph, f"{style} reverse")
    return _framed(cells)


def _container_label(spec: WorldSpec, name: str, barcode: Sequence[int]) -> str:
    inside = sum(1 for _, where in spec.contents if where == name)
    return f"{name[0].upper()}{''.join(str(b) for b in barcode)}:{inside}"


def _label(cells: list[list[tuple[str, str]]], grid: Grid, x: float, y: float, text: str,
           style: str) -> None:
    col, row = grid.at(x, y)
    start = max(0, min(len(cells[row]) - len(text), col - len(text) // 2))
    for i, ch in enumerate(text[: len(cells[row])]):
        cells[row][start + i] = (ch, style)


def _framed(cells: list[list[tuple[str, str]]]) -> Text:
    width = len(cells[0])
    out = Text()
    out.append("┌" + "─" * width + "┐\n", "grey62")
    for row in cells:
        out.append("│", "grey62")
        for glyph, style in row:
            out.append(glyph, style)
        out.append("│\n", "grey62")
    out.append("└" + "─" * width + "┘", "grey62")
    return out


def gripper_line(spec: WorldSpec, arm_up: bool, gripper_open: bool) -> str:
    held = spec.carried
    material = next((o.material for o in spec.objects if o.id == held), "")
    holding = f"holding {held} ({material})" if held else "empty"
    return (f"arm {'up' if arm_up else 'down'} · gripper "
            f"{'open' if gripper_open else 'closed'} · {holding}")


def pose_line(pose: Pose) -> str:
    return f"x {pose.x:.1f} y {pose.y:.1f} {math.degrees(pose.heading):.0f}°"


def format_feature(value: float) -> str:
    if float(value).is_integer() and abs(value) < 1e6:
        return f"{value:.0f}"
    return f"{value:.2f}"


def draw_state(state: Sequence[float], changed: set[str], ir: Sequence[int]) -> Text:
    """The 11 state features by name (those the last act changed in bold), then IR bars."""
    out = Text()
    for name, value in zip(STATE_FEATURES, state, strict=True):
        style = "bold yellow" if name in changed else ""
        out.append(f"{name:<17}", style or "grey70")
        out.append(f"{format_feature(value):>9}\n", style)
    out.append("IR L", "grey70")
    for n, reading in enumerate(ir):
        if n == 6:
            out.append("R back ", "grey70")
        level = min(len(IR_LEVELS) - 1, round(reading / B.IR_MAX * (len(IR_LEVELS) - 1)))
        out.append(IR_LEVELS[level],
                   "bold red" if reading > B.IR_FLOOR else "grey50")
    return out


def draw_hierarchy(summary: dict[str, Any]) -> Text:
    """Each competence: level, rows (or steps), k and its most informative features.

    ``summary`` is the live session's hierarchy summary (``hierarchy_summary``)."""
    out = Text(no_wrap=True, overflow="ellipsis")
    competences = summary["competences"]
    if not competences:
        out.append("nothing learned yet", "grey50")
        return out
    for comp in competences:
        label = comp["label"]
        marker = "▶ " if label == summary["active"] else ("★ " if label == summary["top"]
                                                         else "  ")
        out.append(marker, "bold green")
        out.append(label, "bold")
        out.append(f" {comp['level']}", "cyan")
        if comp["level"] == "sequence":
            out.append(f" {len(comp['steps'])} steps: {' '.join(comp['steps'])}\n")
            continue
        out.append(f" {comp['rows']} rows k={comp.get('k', '-')}")
        if comp["goals"]:
            out.append(f" {comp['goals']} {GOAL_LABEL}")
        out.append("\n")
        weights = comp.get("top_weights") or []
        if weights:
            out.append("  " + " ".join(f"{w['feature']} {w['weight']:.2f}" for w in weights)
                       + "\n", "grey70")
    out.rstrip()
    return out
