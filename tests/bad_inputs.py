"""Shared machinery of the bad-input corpus (tests/test_bad_inputs_*.py).

Every case runs the real CLI in process and asserts what a user relies on: exit status 1 with
exactly one ``Error: ...`` line on stderr (2 with click's usage message for usage errors), no
traceback, and the database byte for byte unchanged (the SQLite file and its WAL, if any).
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from typer.testing import CliRunner

from robota_teach.cli.main import app

runner = CliRunner()


def run_cli(db: Path | str, *args: str):  # noqa: ANN201  (a click Result)
    return runner.invoke(app, ["--db", str(db), *args], catch_exceptions=False)


def fingerprint(db: Path) -> tuple[str, ...]:
    """sha256 of the database file and of each of its side files (WAL, shared memory)."""
    if db.is_dir():
        return ("a directory",)
    parts = []
    for path in (db, db.with_name(db.name + "-wal"), db.with_name(db.name + "-journal")):
        parts.append(hashlib.sha256(path.read_bytes()).hexdigest() if path.exists() else "-")
    return tuple(parts)


def assert_refused(db: Path, *args: str, code: int = 1, message: str | None = None) -> str:
    """Run the command; it must be refused cleanly and leave ``db`` as it was. Returns stderr."""
    before = fingerprint(db) if db.exists() else None
    result = run_cli(db, *args)
    stderr = result.stderr
    assert result.exit_code == code, (args, result.exit_code, result.stdout, stderr)
    assert "Traceback" not in stderr + result.stdout, stderr
    errors = [line for line in stderr.splitlines() if line.startswith("Error: ")]
    assert len(errors) == 1, stderr
    if code == 1:
        assert stderr.strip().splitlines() == errors, stderr
    if message is not None:
        assert message in errors[0], (message, errors[0])
    if before is None:
        assert not db.exists(), f"{args} created {db}"
    else:
        assert fingerprint(db) == before, f"{args} changed the database"
    return errors[0]


def assert_ok(db: Path, *args: str) -> Any:
    result = run_cli(db, *args)
    assert result.exit_code == 0, (args, result.stdout, result.stderr)
    return result


def copy_db(source: Path, target_dir: Path) -> Path:
    target = target_dir / source.name
    shutil.copyfile(source, target)
    return target


Lines = list[dict[str, Any]]
Mutation = Callable[[Lines], Lines | str]


def export_records(path: Path) -> Lines:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


def renamed(records: Lines, name: str) -> Lines:
    """A copy of an export whose session is called ``name`` (so it can be imported again)."""
    out = json.loads(json.dumps(records))
    out[0]["session"]["name"] = name
    out[1]["payload"]["name"] = name
    return out


def write_lines(path: Path, records: Lines | str) -> Path:
    text = records if isinstance(records, str) else "".join(
        json.dumps(r, sort_keys=True) + "\n" for r in records)
    path.write_text(text, encoding="utf-8")
    return path
