"""SQLite's flush setting: full by default, normal on request, anything else refused."""

from __future__ import annotations

from pathlib import Path

import pytest
from sqlalchemy import text

from robota_teach.storage.database import open_engine
from tests.cli_helpers import cli, sha256

FULL, NORMAL = 2, 1  # what PRAGMA synchronous reports


def synchronous_of(db_path: Path) -> int:
    engine = open_engine(str(db_path))
    try:
        with engine.connect() as conn:
            return int(conn.execute(text("PRAGMA synchronous")).scalar_one())
    finally:
        engine.dispose()


def test_every_connection_syncs_fully_by_default(db_path: Path,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("ROBOTA_TEACH_SQLITE_SYNC", raising=False)
    assert synchronous_of(db_path) == FULL


@pytest.mark.parametrize("given", ["normal", "NORMAL", " normal "])
def test_normal_leaves_the_flush_to_the_operating_system(given: str, db_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROBOTA_TEACH_SQLITE_SYNC", given)
    assert synchronous_of(db_path) == NORMAL


def test_a_session_taught_with_normal_reads_back_the_same(db_path: Path,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROBOTA_TEACH_SQLITE_SYNC", "normal")
    for args in (["session", "new", "s", "--robot", "khepera", "--world", "empty", "--seed", "3"],
                 ["mould", "s", "forward", "--times", "3"]):
        assert cli(db_path, *args).exit_code == 0, args
    monkeypatch.delenv("ROBOTA_TEACH_SQLITE_SYNC")
    assert cli(db_path, "check").exit_code == 0


def test_an_unknown_mode_is_refused_and_the_database_left_alone(
        db_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    assert cli(db_path, "init").exit_code == 0
    before = sha256(db_path)
    monkeypatch.setenv("ROBOTA_TEACH_SQLITE_SYNC", "off")
    result = cli(db_path, "session", "new", "s", "--robot", "khepera", "--seed", "1")
    assert result.exit_code == 1
    assert result.stderr.strip() == ("Error: unknown ROBOTA_TEACH_SQLITE_SYNC 'off': valid "
                                     "values are full, normal")
    assert sha256(db_path) == before
