"""What every command shares: -h, --json errors, completion, piped output, one unit spelling,
the `session`/`sessions` group."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.main import get_command

from robota_teach.cli.main import app
from tests.bad_inputs import assert_ok, run_cli


def _leaf_commands() -> list[list[str]]:
    root = get_command(app)
    found: list[list[str]] = []

    def walk(group: Any, path: list[str]) -> None:
        ctx = None
        for name in group.list_commands(ctx):
            command = group.get_command(ctx, name)
            if hasattr(command, "list_commands"):
                walk(command, [*path, name])
            else:
                found.append([*path, name])

    walk(root, [])
    return found


LEAVES = _leaf_commands()


@pytest.fixture(scope="module")
def db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("framework") / "f.db"
    for args in (["session", "new", "k", "--robot", "khepera", "--world", "empty"],
                 ["session", "new", "r", "--robot", "robota"],
                 ["mould", "k", "forward"]):
        assert_ok(path, *args)
    return path


def test_there_are_many_commands_to_check() -> None:
    assert len(LEAVES) >= 40 and ["memory", "query"] in LEAVES and ["sessions", "list"] in LEAVES


@pytest.mark.parametrize("command", LEAVES, ids=" ".join)
def test_every_command_takes_h_and_help(db: Path, command: list[str]) -> None:
    short, long = run_cli(db, *command, "-h"), run_cli(db, *command, "--help")
    assert short.exit_code == long.exit_code == 0
    assert short.stdout == long.stdout and short.stdout.startswith("Usage: ")


@pytest.mark.parametrize("command", LEAVES, ids=" ".join)
def test_every_command_takes_json_and_reports_an_error_as_json(db: Path,
                                                                command: list[str]) -> None:
    result = run_cli(db, *command, "--json", "--no-such-option")
    assert result.exit_code == 2
    error = json.loads(result.stderr)
    assert error["exit_code"] == 2 and "--no-such-option" in error["error"]
    assert "--json" in run_cli(db, *command, "--help").stdout


def test_a_data_error_with_json_is_one_json_object(db: Path) -> None:
    result = run_cli(db, "memory", "show", "nope", "Go", "--json")
    assert result.exit_code == 1 and result.stdout == ""
    assert json.loads(result.stderr) == {"error": "no session named 'nope'", "exit_code": 1,
                                         "type": "NotFoundError"}


def test_shell_completion_is_offered(db: Path) -> None:
    shown = run_cli(db, "--help").stdout
    assert "--install-completion" in shown and "--show-completion" in shown


def test_piped_output_is_never_cut(db: Path) -> None:
    listed = run_cli(db, "events", "list", "--session", "k").stdout
    assert "…" not in listed
    events = json.loads(run_cli(db, "events", "list", "--session", "k", "--json").stdout)
    settings = json.dumps(events[0]["payload"]["settings"], sort_keys=True,
                          separators=(",", ":"), ensure_ascii=False)
    assert settings[-60:] in listed  # the end of a long payload is there, on one line


def test_dates_are_iso_8601_and_there_are_no_python_reprs(db: Path) -> None:
    rows = json.loads(run_cli(db, "sessions", "list", "--json").stdout)
    created = rows[0]["created_at"]
    table = run_cli(db, "sessions", "list").stdout
    assert created[:19] in table and created[:10] + "T" in table
    shown = run_cli(db, "session", "show", "k").stdout
    assert "parent: -" in shown and "None" not in shown


def test_session_and_sessions_are_one_group(db: Path, tmp_path: Path) -> None:
    fresh = tmp_path / "g.db"
    assert_ok(fresh, "sessions", "new", "a", "--robot", "robota")
    assert_ok(fresh, "session", "new", "b", "--robot", "robota")
    for group in ("session", "sessions"):
        names = [s["name"] for s in json.loads(assert_ok(fresh, group, "list", "--json").stdout)]
        assert names == ["a", "b"]
        assert json.loads(assert_ok(fresh, group, "show", "a", "--json").stdout)["name"] == "a"


@pytest.mark.parametrize(("args", "unit"), [
    (["show", "r", "hand_left"], "ir:chest_right"),
    (["show", "r", "hand-left"], "ir:chest_right"),
    (["touch", "r", "hand-left"], "switch:hand_left"),
    (["touch", "r", "hand_left"], "switch:hand_left"),
])
def test_unit_names_take_either_spelling(db: Path, tmp_path: Path, args: list[str],
                                         unit: str) -> None:
    from tests.bad_inputs import copy_db

    copy = copy_db(db, tmp_path)
    result = json.loads(assert_ok(copy, *args, "--json").stdout)
    assert unit in [bit["unit"] for bit in result["sensors"]]


@pytest.mark.parametrize("trigger", ["touch:hand-left", "touch:hand_left", "show:hand_left",
                                     "show:hand-left"])
def test_run_triggers_take_either_spelling(db: Path, tmp_path: Path, trigger: str) -> None:
    from tests.bad_inputs import copy_db

    copy = copy_db(db, tmp_path)
    result = json.loads(assert_ok(copy, "run", "r", "--trigger", trigger, "--json").stdout)
    expected = {"touch": "switch:hand_left", "show": "ir:chest_right"}[trigger.split(":")[0]]
    assert result["trigger_units"] == [expected]


def test_an_unknown_unit_lists_the_valid_ones(db: Path) -> None:
    result = run_cli(db, "touch", "r", "elbow")
    assert result.exit_code == 1
    assert "valid switches are foot_left, foot_right, hand_left, hand_right, mouth" in \
        result.stderr
