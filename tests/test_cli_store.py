"""The database commands as a user runs them: init, sessions, events, export, import, refusals."""

from __future__ import annotations

import json
import re
import sqlite3
from pathlib import Path

import pytest

from robota_teach.core.events import NewEvent
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, sha256
from tests.store_helpers import TestMeasured, TestNoted


@pytest.fixture
def filled_db(db_path: Path) -> Path:
    with EventStore.open(str(db_path)) as store:
        store.create_session("teach-1", "khepera", 7, settings={"world": "empty"},
                             first_events=[NewEvent(TestNoted(1, "héllo"), tick=3)])
        store.append("teach-1", [NewEvent(TestMeasured(1.5, "mm"), tick=9)], expected_version=2)
        store.create_session("teach-2", "robota", 8)
    return db_path


@pytest.fixture
def taught_db(db_path: Path) -> Path:
    """A real Khepera session, 'teach-1': one task taught with two moulds and a goal."""
    for args in (["session", "new", "teach-1", "--robot", "khepera", "--world", "empty",
                  "--seed", "7"],
                 ["learn", "teach-1", "start", "--level", "task", "--label", "Go"],
                 ["mould", "teach-1", "forward", "--times", "2"], ["goal", "teach-1"],
                 ["learn", "teach-1", "stop"]):
        assert cli(db_path, *args).exit_code == 0, args
    return db_path


def test_init_creates_a_database(db_path: Path) -> None:
    result = cli(db_path, "init")
    assert result.exit_code == 0, result.output
    assert db_path.exists()


def test_sessions_and_events_as_json(filled_db: Path) -> None:
    sessions = json.loads(cli(filled_db, "sessions", "list", "--json").stdout)
    assert [(s["name"], s["robot"], s["events"]) for s in sessions] == [
        ("teach-1", "khepera", 3), ("teach-2", "robota", 1)]
    shown = json.loads(cli(filled_db, "sessions", "show", "teach-1", "--json").stdout)
    assert shown["events_by_type"] == {"SessionStarted": 1, "TestMeasured": 1, "TestNoted": 1}
    events = json.loads(cli(filled_db, "events", "list", "--session", "teach-1", "--json").stdout)
    assert [e["type"] for e in events] == ["SessionStarted", "TestNoted", "TestMeasured"]
    assert events[1]["payload"] == {"n": 1, "text": "héllo"} and events[1]["tick"] == 3
    page = json.loads(cli(filled_db, "events", "list", "--after", "1", "--limit", "2",
                          "--json").stdout)
    assert [e["position"] for e in page] == [2, 3]
    typed = json.loads(cli(filled_db, "events", "list", "--type", "SessionStarted",
                           "--json").stdout)
    assert [e["session"] for e in typed] == ["teach-1", "teach-2"]


def test_tables_are_printed_for_people(filled_db: Path) -> None:
    result = cli(filled_db, "sessions", "list")
    assert result.exit_code == 0
    shown = re.sub(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00", "YYYY-MM-DDThh:mm:ss+00:00",
                   result.stdout)
    assert [line.rstrip() for line in shown.splitlines()] == [
        "                             2 sessions",
        "┏━━━━━━━━━┳━━━━━━━━━┳━━━━━━━━━━┳━━━━━━━━┳━━━━━━━━━━━━━━━━━━━━━━━━━━━┓",
        "┃ name    ┃ robot   ┃ kind     ┃ events ┃ created                   ┃",
        "┡━━━━━━━━━╇━━━━━━━━━╇━━━━━━━━━━╇━━━━━━━━╇━━━━━━━━━━━━━━━━━━━━━━━━━━━┩",
        "│ teach-1 │ khepera │ teaching │ 3      │ YYYY-MM-DDThh:mm:ss+00:00 │",
        "│ teach-2 │ robota  │ teaching │ 1      │ YYYY-MM-DDThh:mm:ss+00:00 │",
        "└─────────┴─────────┴──────────┴────────┴───────────────────────────┘"]


def test_export_import_export_is_byte_identical(taught_db: Path, tmp_path: Path) -> None:
    first, second, fresh = tmp_path / "a.jsonl", tmp_path / "b.jsonl", tmp_path / "fresh.db"
    assert cli(taught_db, "export", "teach-1", "-o", str(first)).exit_code == 0
    assert cli(fresh, "import", str(first)).exit_code == 0
    assert cli(fresh, "export", "teach-1", "-o", str(second)).exit_code == 0
    assert first.read_bytes() == second.read_bytes()
    header = json.loads(first.read_text(encoding="utf-8").splitlines()[0])
    assert header["format"] == "robota-teach-export" and header["format_version"] == 1


def test_import_refuses_a_conflicting_session_and_changes_nothing(
    taught_db: Path, tmp_path: Path
) -> None:
    exported = tmp_path / "a.jsonl"
    cli(taught_db, "export", "teach-1", "-o", str(exported))
    before = sha256(taught_db)
    result = cli(taught_db, "import", str(exported))
    assert result.exit_code == 1
    assert result.stderr.strip() == "Error: session 'teach-1' already exists"
    assert sha256(taught_db) == before


@pytest.mark.parametrize(
    ("mangle", "message"),
    [
        (lambda lines: lines[:-1], "header announces 6 events, found 5"),
        (lambda lines: [*lines[:2], lines[3], lines[2], *lines[4:]], "stream version"),
        (lambda lines: lines[:2] + ["{not json"] + lines[3:], "line 3: not valid JSON"),
        (lambda lines: [lines[0].replace('"robota-teach-export"', '"other"')] + lines[1:],
         "not a robota-teach export"),
        (lambda lines: lines[:3] + [lines[3].replace("PrimitiveMoulded", "Bogus")] + lines[4:],
         "line 4: field 'type': unknown event type \"Bogus\""),
    ],
)
def test_a_malformed_import_is_refused_whole(
    taught_db: Path, tmp_path: Path, mangle, message: str
) -> None:
    exported, broken, fresh = tmp_path / "a.jsonl", tmp_path / "b.jsonl", tmp_path / "f.db"
    cli(taught_db, "export", "teach-1", "-o", str(exported))
    lines = exported.read_text(encoding="utf-8").splitlines()
    broken.write_text("\n".join(mangle(lines)) + "\n", encoding="utf-8")
    cli(fresh, "init")
    result = cli(fresh, "import", str(broken))
    assert result.exit_code == 1
    assert result.stderr.startswith("Error: ") and message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert json.loads(cli(fresh, "sessions", "list", "--json").stdout) == []


def test_a_database_from_a_newer_version_is_refused_untouched(filled_db: Path) -> None:
    with sqlite3.connect(filled_db) as conn:
        conn.execute("UPDATE rt_meta SET value = '99' WHERE key = 'schema_version'")
    conn.close()
    before = sha256(filled_db)
    for args in (["sessions", "list"], ["init"], ["events", "list"]):
        result = cli(filled_db, *args)
        assert result.exit_code == 1, args
        assert result.stderr.startswith("Error: ") and "newer" in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
    assert sha256(filled_db) == before


@pytest.mark.parametrize("content", [b"hello, not a database\n", b"\x00\x01\x02" * 100])
def test_a_non_database_file_is_refused_untouched(tmp_path: Path, content: bytes) -> None:
    foreign = tmp_path / "notes.txt"
    foreign.write_bytes(content)
    before = sha256(foreign)
    for args in (["sessions", "list"], ["init"]):
        result = cli(foreign, *args)
        assert result.exit_code == 1
        assert result.stderr.strip() == (
            f"Error: {foreign} is not a robota-teach database (not an SQLite file)"
        )
    assert sha256(foreign) == before


def test_a_foreign_sqlite_database_is_refused_untouched(tmp_path: Path) -> None:
    foreign = tmp_path / "other.db"
    with sqlite3.connect(foreign) as conn:
        conn.execute("CREATE TABLE contacts (name TEXT)")
    conn.close()
    before = sha256(foreign)
    result = cli(foreign, "init")
    assert result.exit_code == 1 and "not a robota-teach database" in result.stderr
    assert sha256(foreign) == before


def test_usage_errors_exit_2_and_every_command_has_version(filled_db: Path) -> None:
    assert cli(filled_db, "events", "list", "--bogus").exit_code == 2
    for args in (["--version"], ["events", "list", "--version"], ["export", "--version"]):
        result = cli(filled_db, *args)
        assert result.exit_code == 0 and result.stdout.startswith("robota-teach ")
    assert "--help" in cli(filled_db, "sessions", "show", "--help").stdout


def test_missing_database_and_session_are_clear_errors(tmp_path: Path, filled_db: Path) -> None:
    result = cli(tmp_path / "none.db", "sessions", "list")
    assert result.exit_code == 1 and "no database at" in result.stderr
    assert not (tmp_path / "none.db").exists()
    result = cli(filled_db, "sessions", "show", "nope")
    assert result.exit_code == 1 and result.stderr.strip() == "Error: no session named 'nope'"


def test_db_from_environment(filled_db: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from typer.testing import CliRunner

    from robota_teach.cli.main import app

    monkeypatch.setenv("ROBOTA_TEACH_DB", str(filled_db))
    result = CliRunner().invoke(app, ["sessions", "list", "--json"])
    assert [s["name"] for s in json.loads(result.stdout)] == ["teach-1", "teach-2"]


def test_a_khepera_session_starts_in_the_default_world(tmp_path: Path) -> None:
    db = tmp_path / "k.db"
    result = cli(db, "session", "new", "k", "--robot", "khepera")
    assert result.exit_code == 0, result.stderr
    shown = json.loads(cli(db, "sessions", "show", "k", "--json").stdout)
    assert shown["settings"]["world_name"] == "obstacle-room"
    assert cli(db, "mould", "k", "forward").exit_code == 0
