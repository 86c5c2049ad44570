"""SVG snapshots of the console at 80x24: the pictures in docs/teaching-by-hand.md.

Each scenario teaches a few acts and takes a screenshot; it must equal the SVG committed under
docs/images/. After a deliberate change of the screens, regenerate them with
``ROBOTA_TEACH_UPDATE_SNAPSHOTS=1 pytest tests/test_console_snapshots.py`` and look at them.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.console_helpers import choose, drive, form, ok

pytest.importorskip("textual")

IMAGES = Path(__file__).resolve().parent.parent / "docs" / "images"
UPDATE = os.environ.get("ROBOTA_TEACH_UPDATE_SNAPSHOTS") == "1"

AVOID = ["m", *choose(4), *form("30", "30", "180"), "l", *form("task", "Avoid"),
         "up", "up", "left", "left", "left"]

SCENARIOS: dict[str, tuple[tuple[str, ...], list[str]]] = {
    "console-khepera": (
        ("session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room", "--seed",
         "3"),
        [*AVOID, "g", "e"]),
    "console-khepera-learn": (
        ("session", "new", "k1", "--robot", "khepera", "--world", "obstacle-room", "--seed",
         "3"),
        ["l", "tab", "A", "v", "o", "i", "d"]),
    "console-khepera-tidy": (
        ("session", "new", "t1", "--robot", "khepera", "--world", "tidy-small", "--seed", "1"),
        ["l", *form("task", "Fetch"), "f", "o", "m", *choose(4), *form("18", "23", "-90"),
         "c", "r", "up", "up", "t", "left"]),
    "console-robota": (
        ("session", "new", "d1", "--robot", "robota", "--seed", "1"),
        ["r", *form("2", "hello"), "a", "full_stop", "full_stop", "2", "full_stop",
         "full_stop", "full_stop", "full_stop"]),
}


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_screen_looks_as_in_the_docs(name: str, tmp_path: Path) -> None:
    new, keys = SCENARIOS[name]
    db = tmp_path / "snap.db"
    ok(db, *new)
    svg = drive(db, new[2], keys, screenshot=tmp_path / f"{name}.svg")
    assert svg is not None
    expected = IMAGES / f"{name}.svg"
    if UPDATE:
        expected.write_text(svg, encoding="utf-8")
    actual = tmp_path / f"{name}.svg"
    actual.write_text(svg, encoding="utf-8")
    assert expected.exists(), f"no snapshot {expected}: run with ROBOTA_TEACH_UPDATE_SNAPSHOTS=1"
    assert svg == expected.read_text(encoding="utf-8"), (
        f"the {name} screen changed: compare {actual} with {expected}")
