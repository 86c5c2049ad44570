"""Shared by the exact-output tests: the small sessions they read, and how they read output."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from tests.cli_helpers import cli

TEACHING = (
    ("session", "new", "k", "--robot", "khepera", "--world", "obstacle-room", "--seed", "3"),
    ("learn", "k", "start", "--level", "task", "--label", "Avoid"),
    ("mould", "k", "forward", "--times", "2"),
    ("scaffold", "k", "robot-move", "--x", "40", "--y", "42", "--heading-deg", "90"),
    ("mould", "k", "forward", "--times", "2"),
    ("mould", "k", "turn_left", "--times", "2"),
    ("goal", "k"),
    ("learn", "k", "stop"),
    ("session", "new", "d", "--robot", "robota"),
    ("show", "d", "hand-left"),
    ("wait", "d", "10"),
    ("press", "d", "2"),
    ("wait", "d", "40"),
)


def teach(folder: Path) -> Path:
    """A Khepera session ``k`` (one Avoid episode: 6 moulds around a move, a goal) and a Robota
    session ``d`` (a movement, a key press), in a new database in ``folder``."""
    db = folder / "teach.db"
    for args in TEACHING:
        result = cli(db, *args)
        assert result.exit_code == 0, (args, result.stderr)
    return db


def out(db: Path, *args: str) -> str:
    result = cli(db, *args)
    assert result.exit_code == 0, result.stderr
    assert result.stderr == ""
    return result.stdout


def lines(text: str) -> list[str]:
    return [line.rstrip() for line in text.splitlines()]


def data(db: Path, *args: str) -> Any:
    return json.loads(out(db, *args, "--json"))


def refused(db: Path, *args: str) -> str:
    """The one line a refusal prints (exit 1, nothing on stdout)."""
    result = cli(db, *args)
    assert (result.exit_code, result.stdout) == (1, ""), result.stdout
    assert result.stderr.count("\n") == 1
    return result.stderr


def shape(value: Any, depth: int = 3) -> Any:
    """A JSON value's schema: keys and value types, ``depth`` objects down (a list by the shape
    its items share)."""
    if isinstance(value, dict):
        return {k: shape(v, depth - 1) for k, v in value.items()} if depth else "object"
    if isinstance(value, list):
        shapes = [shape(v, depth) for v in value]
        assert all(s == shapes[0] for s in shapes), "a list of unlike items"
        return shapes[:1]
    return {type(None): "null", bool: "bool", int: "int", float: "float", str: "str"}[type(value)]


FEATURE_FLOATS = {name: "float" for name in (
    "arm_up", "bar_size", "bar_std", "bars_seen", "gripper_open", "light_angle",
    "light_distance", "object_in_gripper", "repulsive_angle", "repulsive_force", "resistivity")}
EVENT_LINE = {"position": "int", "summary": "str", "tick": "int", "type": "str", "version": "int"}
