"""Every built-in lesson's session replays to itself, and its memory equals a rebuild."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robota_teach.app.lessons import builtin_lessons
from tests.cli_helpers import cli

LESSONS = [h.name for h in builtin_lessons()]


@pytest.mark.slow
@pytest.mark.parametrize("lesson", LESSONS)
def test_replay_verify_passes_for_a_built_in_lesson(tmp_path: Path, lesson: str) -> None:
    db = tmp_path / "lesson.db"
    taught = cli(db, "lesson", "run", lesson, "--json")
    assert taught.exit_code == 0, taught.stderr
    result = cli(db, "replay", json.loads(taught.stdout)["session"], "--verify", "--json")
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["ok"] and report["events"] == report["regenerated"] > 1
    assert cli(db, "check").exit_code == 0
