"""SVG snapshots of the console at 80x24: the pictures in docs/teaching-by-hand.md.

Each scenario teaches a few acts and takes a screenshot; it must equal the SVG committed under
docs/images/. After a deliberate change of the screens, regenerate them with
``ROBOTA_TEACH_UPDATE_SNAPSHOTS=1 pytest tests/test_console_snapshots.py`` and look at them.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.console_helpers import Step, choose, drive, form, ok, settled

pytest.importorskip("textual")

IMAGES = Path(__file__).resolve().parent.parent / "docs" / "images"
UPDATE = os.environ.get("ROBOTA_TEACH_UPDATE_SNAPSHOTS") == "1"

AVOID = ["m", *choose(4), *form("30", "30", "180"), "l", *form("task", "Avoid"),
         "up", "up", "left", "left", "left"]
OBSTACLE_ROOM = ("session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room",
                 "--seed", "3")
WANDER = [("scaffold", "k1", "robot-move", "--x", "30", "--y", "30", "--heading-deg", "180"),
          ("learn", "k1", "start", "--level", "task", "--label", "Avoid"),
          ("mould", "k1", "turn_left", "--times", "4"), ("goal", "k1"), ("learn", "k1", "stop"),
          ("learn", "k1", "start", "--level", "behaviour", "--label", "Wander"),
          ("mould", "k1", "forward", "--times", "3"), ("mould", "k1", "Avoid"),
          ("learn", "k1", "stop")]

# name: (session, the commands that set it up, the keys pressed in the console)
SCENARIOS: dict[str, tuple[str, list[tuple[str, ...]], list[Step]]] = {
    "console-khepera": ("k1", [OBSTACLE_ROOM], [*AVOID, "g", "e"]),
    "console-khepera-learn": ("k1", [OBSTACLE_ROOM], ["l", "tab", "A", "v", "o", "i", "d"]),
    "console-khepera-execute": ("k1", [OBSTACLE_ROOM, *WANDER], [
        "x", *choose(1), settled, *["full_stop", settled] * 11]),
    "console-khepera-tidy": (
        "t1", [("session", "new", "t1", "--robot", "khepera", "--world", "tidy-small", "--seed",
                "1")],
        ["l", *form("task", "Fetch"), "f", "o", "m", *choose(4), *form("18", "23", "-90"),
         "c", "r", "up", "up", "t", "left"]),
    "console-robota": (
        "d1", [("session", "new", "d1", "--robot", "robota", "--seed", "1")],
        ["r", *form("2", "hello"), "a", "full_stop", "full_stop", "2", "full_stop",
         "full_stop", "full_stop", "full_stop"]),
}


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_screen_looks_as_in_the_docs(name: str, tmp_path: Path) -> None:
    session, commands, keys = SCENARIOS[name]
    db = tmp_path / "snap.db"
    for command in commands:
        ok(db, *command)
    svg = drive(db, session, keys, screenshot=tmp_path / f"{name}.svg")
    assert svg is not None
    expected = IMAGES / f"{name}.svg"
    if UPDATE:
        expected.write_text(svg, encoding="utf-8")
    actual = tmp_path / f"{name}.svg"
    actual.write_text(svg, encoding="utf-8")
    assert expected.exists(), f"no snapshot {expected}: run with ROBOTA_TEACH_UPDATE_SNAPSHOTS=1"
    assert svg == expected.read_text(encoding="utf-8"), (
        f"the {name} screen changed: compare {actual} with {expected}")
