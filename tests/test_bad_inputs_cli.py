"""The command-line corpus: bad options, bad databases, bad sessions, bad files and paths.

Every case is refused with exit 1 and one ``Error:`` line (or exit 2 with click's usage message)
and leaves the database byte for byte unchanged; a read command on a missing database leaves
no file behind.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from tests.bad_inputs import assert_ok, assert_refused, copy_db, fingerprint, run_cli

BIG = str(2**64)
NEG_BIG = str(-(2**64))


@pytest.fixture(scope="module")
def cli_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Sessions of every kind: a taught Khepera 'k' (with a retraction), a Robota 'r', a table
    imported from C4.5 'm', and a recorded run of 'k'."""
    folder = tmp_path_factory.mktemp("cli-corpus")
    db = folder / "corpus.db"
    (folder / "t.c45").write_text("1,2,left\n3,4,right\n5,6,left\n", encoding="utf-8")
    for args in (
        ["session", "new", "k", "--robot", "khepera", "--world", "empty", "--seed", "7"],
        ["learn", "k", "start", "--level", "task", "--label", "Go"],
        ["mould", "k", "forward", "--times", "2"], ["goal", "k"], ["learn", "k", "stop"],
        ["session", "new", "r", "--robot", "robota", "--seed", "3"],
        ["press", "r", "1"], ["wait", "r", "20"],
        ["memory", "import", str(folder / "t.c45"), "--session", "m", "--competence", "Tab"],
        ["retract", "k", "--from", "4", "--to", "4"],
        ["run", "k", "Go", "--steps", "3"],
    ):
        assert_ok(db, *args)
    return db


INT_OPTIONS = [
    ["events", "list", "--after", "{}"],
    ["events", "list", "--limit", "{}"],
    ["memory", "show", "k", "Go", "--at", "{}"],
    ["memory", "query", "k", "Go", "--state", "light_distance=1", "--at", "{}"],
    ["memory", "query", "k", "Go", "--state", "light_distance=1", "--k", "{}"],
    ["memory", "diff", "k", "Go", "--from", "{}", "--to", "5"],
    ["memory", "diff", "k", "Go", "--from", "1", "--to", "{}"],
    ["retract", "k", "--from", "{}", "--to", "5"],
    ["retract", "k", "--from", "2", "--to", "{}"],
    ["restore", "k", "{}"],
    ["session", "new", "x", "--robot", "khepera", "--seed", "{}"],
    ["session", "new", "x", "--robot", "robota", "--keys", "{}"],
    ["lesson", "run", "scared-of-light", "--session", "x", "--seed", "{}"],
    ["run", "k", "Go", "--seed", "{}"],
    ["run", "k", "Go", "--steps", "{}"],
    ["evaluate", "k", "Go", "--trials", "{}"],
    ["evaluate", "k", "Go", "--seed", "{}"],
    ["mould", "k", "forward", "--times", "{}"],
    ["learn", "k", "start", "--level", "task", "--label", "B", "--k", "{}"],
    ["wait", "r", "{}"],
    ["drama", "show", "r", "--at", "{}"],
    ["drama", "show", "r", "--limit", "{}"],
    ["drama", "diff", "r", "--from", "{}", "--to", "3"],
]


@pytest.mark.parametrize("value", [BIG, NEG_BIG])
@pytest.mark.parametrize("args", INT_OPTIONS, ids=lambda a: " ".join(a).replace("{}", "N"))
def test_an_integer_beyond_64_bits_is_a_usage_error(cli_db: Path, args: list[str],
                                                    value: str) -> None:
    assert_refused(cli_db, *(a.replace("{}", value) for a in args), code=2)


SEED_OPTIONS = [
    ["session", "new", "x", "--robot", "khepera", "--seed", "-1"],
    ["session", "new", "x", "--robot", "robota", "--seed", "-5"],
    ["lesson", "run", "scared-of-light", "--session", "x", "--seed", "-5"],
    ["lesson", "run", "robota-sequences", "--session", "x", "--seed", "-1"],
    ["run", "k", "Go", "--seed", "-1"],
    ["evaluate", "k", "Go", "--seed", "-2"],
]


@pytest.mark.parametrize("args", SEED_OPTIONS, ids=" ".join)
def test_a_negative_seed_is_refused_by_every_command(cli_db: Path, args: list[str]) -> None:
    message = assert_refused(cli_db, *args, code=2)
    assert "0 to 9223372036854775807" in message


@pytest.mark.parametrize("value", ["1e400", "-1e400", "nan", "inf", "-inf"])
@pytest.mark.parametrize("option", ["--x", "--y", "--heading-deg"])
def test_a_number_that_is_not_finite_is_a_usage_error(cli_db: Path, option: str,
                                                      value: str) -> None:
    args = {"--x": "1", "--y": "1", "--heading-deg": "0", option: value}
    flat = [item for pair in args.items() for item in pair]
    assert_refused(cli_db, "scaffold", "k", "robot-move", *flat, code=2)


def test_a_drama_diff_tolerance_that_is_not_finite_is_refused(cli_db: Path) -> None:
    assert_refused(cli_db, "drama", "diff", "r", "--from", "1", "--to", "3", "--tolerance",
                   "inf", code=2)


READ_COMMANDS = [
    ["sessions", "list"], ["session", "show", "k"], ["events", "list"], ["check"],
    ["memory", "show", "k", "Go"], ["drama", "show", "r"], ["replay", "k"],
    ["export", "k", "-o", "{tmp}/x.jsonl"], ["mould", "k", "forward"], ["press", "r", "1"],
    ["learn", "k", "stop"], ["run", "k"], ["evaluate", "k"], ["rebuild"],
    ["retract", "k", "--from", "2", "--to", "2"], ["goal", "k"], ["wait", "r", "3"],
]


@pytest.mark.parametrize("args", READ_COMMANDS, ids=" ".join)
def test_a_command_on_a_missing_database_creates_no_file(tmp_path: Path,
                                                         args: list[str]) -> None:
    missing = tmp_path / "typo.db"
    message = assert_refused(missing, *(a.format(tmp=tmp_path) for a in args))
    assert "no database at" in message


@pytest.mark.parametrize(("target", "message"), [
    ("", "empty name"),
    ("   ", "empty name"),
    ("mysql://user@localhost/lab", "driver is not installed"),
    ("postgresql+psycopg2://user@localhost/lab", "driver is not installed"),
    ("postgresql+psycopg://user@localhost:abc/lab", "port is not a number"),
    ("nosuchdb://x/y", "unknown kind of database"),
    ("sqlite://", "in-memory"),
])
def test_a_database_that_cannot_be_used_is_one_error(target: str, message: str) -> None:
    result = run_cli(target, "sessions", "list")
    assert result.exit_code == 1, result.stderr
    assert result.stderr.count("Error: ") == 1 and message in result.stderr, result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("target", [
    "postgresql+psycopg://lab:s3cr@t/pw@127.0.0.1:1/lab",
    "postgresql+psycopg://lab:plain-secret@127.0.0.1:1/lab",
    "postgresql+psycopg://lab:s3cr%40t@127.0.0.1:1/lab",
    "sqlite://u:s3cr@t@/nodir/x.db",
    "mysql://lab:s3cr@t@localhost/lab",
    "postgresql+psycopg://lab:s3cr@t@localhost:abc/lab",
])
def test_no_message_shows_a_password(target: str) -> None:
    result = run_cli(target, "sessions", "list")
    assert result.exit_code == 1
    for secret in ("s3cr", "plain-secret", "pw@", "t/pw"):
        assert secret not in result.stderr, result.stderr
    assert "***" in result.stderr or "no database" in result.stderr, result.stderr


def test_a_sqlite_url_with_a_driver_name_is_a_sqlite_file(cli_db: Path) -> None:
    result = run_cli(f"sqlite+pysqlite:///{cli_db}", "sessions", "list", "--json")
    assert result.exit_code == 0 and '"k"' in result.stdout


def test_a_directory_or_a_foreign_file_is_not_a_database(tmp_path: Path) -> None:
    assert_refused(tmp_path, "sessions", "list", message="is a directory")
    text = tmp_path / "notes.db"
    text.write_text("just notes\n")
    assert_refused(text, "sessions", "list", message="not an SQLite file")


@pytest.mark.parametrize("args", [["sessions", "list"], ["check"], ["mould", "k", "forward"],
                                  ["memory", "show", "k", "Go"], ["events", "list"]],
                         ids=" ".join)
def test_a_damaged_sqlite_file_is_reported_as_damaged(cli_db: Path, tmp_path: Path,
                                                      args: list[str]) -> None:
    db = copy_db(cli_db, tmp_path)
    data = bytearray(db.read_bytes())
    page = 4096
    for offset in range(page, len(data), 2):  # every page but the header page: garbage
        data[offset] = 0xA5
    db.write_bytes(bytes(data))
    message = assert_refused(db, *args)
    assert "is damaged" in message and "PRAGMA integrity_check" in message


SESSION_COMMANDS = [
    ["session", "show", "{s}"], ["mould", "{s}", "forward"], ["goal", "{s}"],
    ["learn", "{s}", "stop"], ["negative", "{s}", "forward", "turn_left"],
    ["scaffold", "{s}", "lamp", "on"], ["press", "{s}", "1"], ["touch", "{s}", "hand-left"],
    ["show", "{s}", "hand-left"], ["tilt", "{s}"], ["record", "{s}", "1", "hi"],
    ["wait", "{s}", "3"], ["run", "{s}"], ["evaluate", "{s}"], ["replay", "{s}"],
    ["memory", "show", "{s}", "Go"], ["drama", "show", "{s}"], ["export", "{s}", "-o", "x"],
    ["retract", "{s}", "--from", "2", "--to", "2"], ["restore", "{s}", "3"],
    ["rebuild", "{s}"], ["drama", "erase", "{s}", "key", "motor"],
]


@pytest.mark.parametrize("args", SESSION_COMMANDS, ids=" ".join)
def test_an_unknown_session_is_one_error(cli_db: Path, args: list[str]) -> None:
    assert_refused(cli_db, *(a.format(s="nope") for a in args),
                   message="no session named 'nope'")


WRONG_ROBOT = [
    ["mould", "r", "forward"], ["goal", "r"], ["learn", "r", "start", "--level", "task",
                                               "--label", "X"],
    ["scaffold", "r", "lamp", "on"], ["memory", "show", "r", "Go"],
    ["memory", "query", "r", "Go", "--state", "a=1"], ["press", "k", "1"],
    ["show", "k", "hand-left"], ["wait", "k", "3"], ["drama", "show", "k"],
    ["drama", "erase", "k", "key", "motor"], ["run", "r", "--world", "empty"],
]


@pytest.mark.parametrize("args", WRONG_ROBOT, ids=" ".join)
def test_a_command_for_the_other_robot_is_refused(cli_db: Path, args: list[str]) -> None:
    assert_refused(cli_db, *args)


IMPORTED_TABLE_SESSION = [
    ["mould", "m", "forward"], ["learn", "m", "start", "--level", "task", "--label", "X"],
    ["learn", "m", "stop"], ["goal", "m"], ["negative", "m", "forward", "turn_left"],
    ["scaffold", "m", "lamp", "on"], ["run", "m"], ["evaluate", "m", "--trials", "2"],
]


@pytest.mark.parametrize("args", IMPORTED_TABLE_SESSION, ids=" ".join)
def test_teaching_a_session_made_by_memory_import_is_refused(cli_db: Path,
                                                             args: list[str]) -> None:
    assert_refused(cli_db, *args)


def test_a_session_made_by_memory_import_still_replays_and_checks(cli_db: Path) -> None:
    assert_ok(cli_db, "replay", "m", "--verify")
    assert assert_ok(cli_db, "check").stdout.rstrip().endswith("OK")


def test_a_recorded_run_cannot_be_taught(cli_db: Path) -> None:
    for args in (["mould", "k.run1", "forward"], ["goal", "k.run1"],
                 ["memory", "show", "k.run1", "Go"]):
        assert_refused(cli_db, *args)


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n\x00\xff\xfe\x00" * 40,
                                     b"\xff\xfe" + "arena".encode("utf-16-le"),
                                     b"[arena]\nwidth = 'wide'\n", b"not = [toml\n", b""])
def test_a_bad_world_file_is_refused(cli_db: Path, tmp_path: Path, content: bytes) -> None:
    world = tmp_path / "w.toml"
    world.write_bytes(content)
    assert_refused(cli_db, "session", "new", "w", "--robot", "khepera", "--world", str(world))
    assert_refused(cli_db, "run", "k", "Go", "--world", str(world))


def test_a_missing_world_is_refused(cli_db: Path, tmp_path: Path) -> None:
    assert_refused(cli_db, "session", "new", "w", "--robot", "khepera", "--world",
                   str(tmp_path / "none.toml"))
    assert_refused(cli_db, "session", "new", "w", "--robot", "khepera", "--world", "moon")


@pytest.mark.parametrize("args", [
    ["run", "k", "Go", "--plot", "/nonexistent-dir/x.png"],
    ["run", "r", "--trigger", "key:1", "--plot", "/nonexistent-dir/x.png"],
    ["export", "k", "-o", "/nonexistent-dir/k.jsonl"],
    ["memory", "export", "k", "Go", "-o", "/nonexistent-dir/k.c45"],
    ["drama", "export", "r", "-o", "/nonexistent-dir/r.json"],
    ["drama", "show", "r", "--plot", "/nonexistent-dir/h.png"],
], ids=" ".join)
def test_an_unwritable_output_path_is_refused_before_anything_is_recorded(
    cli_db: Path, args: list[str]
) -> None:
    assert_refused(cli_db, *args)


def test_an_output_path_that_is_a_directory_is_refused(cli_db: Path, tmp_path: Path) -> None:
    assert_refused(cli_db, "run", "k", "Go", "--plot", str(tmp_path))
    assert_refused(cli_db, "export", "k", "-o", str(tmp_path), "--format", "jsonl")


def test_memory_export_refuses_to_overwrite_its_data_with_the_names_file(
    cli_db: Path, tmp_path: Path
) -> None:
    assert_refused(cli_db, "memory", "export", "k", "Go", "-o", str(tmp_path / "t.names"),
                   message=".names")


def test_a_plot_is_written_at_exactly_the_named_path(cli_db: Path, tmp_path: Path) -> None:
    db = copy_db(cli_db, tmp_path)
    target = tmp_path / "pathplot"
    result = assert_ok(db, "run", "k", "Go", "--steps", "2", "--plot", str(target))
    assert target.is_file() and not (tmp_path / "pathplot.png").exists()
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert str(target) in result.stdout


def test_mould_times_has_a_documented_upper_bound(cli_db: Path) -> None:
    assert "less than or equal to 1000" in assert_refused(
        cli_db, "mould", "k", "forward", "--times", "1001", code=2)
    assert "1000" in run_cli(cli_db, "mould", "-h").stdout


def test_concurrent_runs_of_one_session_each_get_a_name(cli_db: Path, tmp_path: Path) -> None:
    import concurrent.futures
    import json
    import subprocess
    import sys

    db = copy_db(cli_db, tmp_path)
    command = [str(Path(sys.executable).parent / "robota-teach"), "--db", str(db), "run", "k", "Go",
               "--steps", "2", "--json"]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda _: subprocess.run(command, capture_output=True,
                                                         text=True), range(4)))
    assert [r.returncode for r in results] == [0] * 4, [r.stderr for r in results]
    names = sorted(json.loads(r.stdout)["run"] for r in results)
    assert names == ["k.run2", "k.run3", "k.run4", "k.run5"]


def test_a_sqlite_database_is_never_written_by_read_commands(cli_db: Path) -> None:
    before = fingerprint(cli_db)
    for args in (["sessions", "list"], ["events", "list", "--json"], ["check"],
                 ["memory", "show", "k", "Go"], ["drama", "show", "r"],
                 ["replay", "k", "--verify"]):
        assert_ok(cli_db, *args)
    assert fingerprint(cli_db) == before
    with sqlite3.connect(cli_db) as conn:
        assert conn.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    conn.close()


def test_a_password_that_is_also_a_word_of_the_url_masks_only_itself() -> None:
    from robota_teach.storage.messages import mask_credentials

    target = "postgresql+psycopg://admin:postgres@db.lab:5432/lab"
    assert mask_credentials(f"Database {target} is ready", target) == (
        "Database postgresql+psycopg://admin:***@db.lab:5432/lab is ready")
    assert mask_credentials("password 'postgres' refused", target) == "password '***' refused"
