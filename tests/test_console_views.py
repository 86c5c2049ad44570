"""What the console draws, from the world alone: the arena, the state panel, the doll."""

from __future__ import annotations

import math

import pytest

from robota_teach.sim.khepera import Container, Obstacle, Pose, WorldObject, WorldSpec

pytest.importorskip("textual")

from robota_teach.console import khepera_view, robota_view  # noqa: E402

SPEC = WorldSpec(
    width=80.0, height=60.0, robot=Pose(40.0, 30.0, 0.0), lamp=(70.0, 50.0), lamp_on=True,
    obstacles=(Obstacle(10.0, 10.0, 8.0, 8.0),),
    objects=(WorldObject("p1", "plastic", 20.0, 40.0), WorldObject("c1", "copper", 60.0, 20.0),
             WorldObject("c2", "copper", 9.0, 51.0)),
    containers=(Container("basket", 10.0, 50.0, (1, 1, 1, 1)),),
    contents=(("c2", "basket"),),
)


def lines(spec: WorldSpec, cols: int = 42, rows: int = 14, trace=()) -> list[str]:  # noqa: ANN001
    return khepera_view.draw_arena(spec, list(trace), cols, rows).plain.splitlines()


def cell(grid: list[str], spec: WorldSpec, x: float, y: float, cols: int = 42,
         rows: int = 14) -> str:
    g = khepera_view.Grid(spec.width, spec.height, cols - 2, rows - 2)
    col, row = g.at(x, y)
    return grid[row + 1][col + 1]


def test_the_arena_is_framed_by_walls_and_fits_the_space_given() -> None:
    grid = lines(SPEC)
    assert len(grid) <= 14 and all(len(line) <= 42 for line in grid)
    assert grid[0].startswith("┌") and grid[0].endswith("┐")
    assert grid[-1].startswith("└") and all(line[0] == "│" for line in grid[1:-1])
    bigger = lines(SPEC, 100, 40)
    assert len(bigger) > len(grid) and len(bigger[0]) > len(grid[0])


def test_boxes_lamp_objects_containers_and_the_robot_are_where_the_world_has_them() -> None:
    grid = lines(SPEC)
    assert cell(grid, SPEC, 14.0, 14.0) == "█"  # inside the box
    assert cell(grid, SPEC, 70.0, 50.0) == "*"  # the lamp
    assert cell(grid, SPEC, 20.0, 40.0) == "p" and cell(grid, SPEC, 60.0, 20.0) == "c"
    assert "B1111:1" in "\n".join(grid)  # the basket: its bar code and the canister inside
    assert cell(grid, SPEC, 40.0, 30.0) == "→"  # heading 0: facing +x


@pytest.mark.parametrize("degrees, arrow", [(0, "→"), (90, "↑"), (180, "←"), (-90, "↓"),
                                             (45, "↗"), (-135, "↙")])
def test_the_robot_points_along_its_heading(degrees: int, arrow: str) -> None:
    assert khepera_view.heading_arrow(math.radians(degrees)) == arrow


def test_the_lamp_is_lit_only_when_on_and_a_carried_object_is_drawn_ahead() -> None:
    lit = khepera_view.draw_arena(SPEC, [], 42, 14)
    off = khepera_view.draw_arena(
        WorldSpec(**{**SPEC.__dict__, "lamp_on": False}), [], 42, 14)
    assert _style_of(lit, "*") == "bold yellow" and _style_of(off, "*") == "grey42"
    carrying = WorldSpec(**{**SPEC.__dict__, "carried": "p1"})
    grid = lines(carrying)
    assert cell(grid, carrying, 20.0, 40.0) == " "  # not on the floor any more
    assert cell(grid, carrying, 44.25, 30.0) == "p"  # just in front of the robot


def test_the_trace_marks_the_recent_path() -> None:
    trace = [Pose(30.0 + i, 30.0, 0.0) for i in range(8)]
    grid = lines(SPEC, trace=trace)
    assert cell(grid, SPEC, 31.0, 30.0) == "·"


def test_the_state_panel_names_every_feature_and_marks_those_that_changed() -> None:
    state = (1357.0, -0.5, 150.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    text = khepera_view.draw_state(state, {"repulsive_force"}, [0, 0, 900, 1023, 0, 0, 0, 0])
    rows = text.plain.splitlines()
    assert rows[0].split() == ["repulsive_force", "1357"]
    assert rows[1].split() == ["repulsive_angle", "-0.50"]
    assert len(rows) == 12 and rows[-1] == "IR L··▇█··R back ··"
    assert any(span.style == "bold yellow" for span in text.spans)


def test_the_doll_shows_its_arms_head_and_touched_switches() -> None:
    def bits(*on: str):  # noqa: ANN202
        return lambda unit: 1 if unit in on else 0

    rest = robota_view.draw_doll(bits(), "vertical").plain.splitlines()
    waving = robota_view.draw_doll(bits("motor:arm_right", "motor:head_left",
                                        "switch:mouth"), "vertical").plain.splitlines()
    assert "(o o)" in rest[1] and "\\" not in rest[1]
    assert waving[1].lstrip().startswith("\\") and "( oo)" in waving[1]
    assert "■" in waving[2] and "■" not in rest[2]


def _style_of(text, glyph: str) -> str:  # noqa: ANN001
    """The style of the first ``glyph`` in ``text``."""
    index = text.plain.index(glyph)
    return next(str(s.style) for s in text.spans if s.start <= index < s.end)
