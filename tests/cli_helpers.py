"""Running the real CLI in-process, with stdout and stderr kept apart."""

from __future__ import annotations

import hashlib
from pathlib import Path

from typer.testing import CliRunner

from robota_teach.cli.main import app

runner = CliRunner()


def cli(db: Path | str, *args: str, input: str | None = None):  # noqa: A002
    """Invoke ``robota-teach --db DB ARGS...`` and return the click Result."""
    return runner.invoke(app, ["--db", str(db), *args], input=input, catch_exceptions=False)


def ok(db: Path | str, *args: str) -> str:
    """Run the CLI, assert it succeeded (showing its stderr if not), return its stdout."""
    result = cli(db, *args)
    assert result.exit_code == 0, result.stderr
    return str(result.stdout)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()
