"""What the episode tests share: the episode list as the CLI prints it, a soundness check, and
the refusal of an undo past the session's start."""

from __future__ import annotations

import json
from pathlib import Path

from tests.cli_helpers import cli, sha256


def listed(db: Path, session: str) -> list[dict]:
    """`episodes list SESSION --json`, its episodes."""
    result = cli(db, "episodes", "list", session, "--json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)["episodes"]


def sound(db: Path, session: str) -> None:
    """`replay --verify` of the session and `check` of the database both pass."""
    assert cli(db, "replay", session, "--verify").exit_code == 0
    assert cli(db, "check").exit_code == 0


def undo_past_the_start_is_refused(db: Path, session: str) -> None:
    """One more `undo` at the session's start fails with one Error line and changes nothing."""
    before = sha256(db)
    refused = cli(db, "undo", session)
    assert refused.exit_code == 1
    assert refused.stderr == (f"Error: nothing to undo: no act of session {session!r} counts "
                              "any more (it is back at its start)\n")
    assert sha256(db) == before
