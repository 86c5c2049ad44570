"""What the episode tests share: the episode list as the CLI prints it, and a soundness check."""

from __future__ import annotations

import json
from pathlib import Path

from tests.cli_helpers import cli


def listed(db: Path, session: str) -> list[dict]:
    """`episodes list SESSION --json`, its episodes."""
    result = cli(db, "episodes", "list", session, "--json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)["episodes"]


def sound(db: Path, session: str) -> None:
    """`replay --verify` of the session and `check` of the database both pass."""
    assert cli(db, "replay", session, "--verify").exit_code == 0
    assert cli(db, "check").exit_code == 0
