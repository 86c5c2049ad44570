"""``robota-teach teach``: how it starts, and how it refuses."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import robota_teach.console as console
from tests.cli_helpers import cli
from tests.console_helpers import ok


def test_without_textual_teach_says_how_to_install_it(db_path: Path, monkeypatch) -> None:
    ok(db_path, "session", "new", "k1", "--robot", "khepera")
    monkeypatch.setattr(console, "textual_available", lambda: False)
    result = cli(db_path, "teach", "k1")
    assert result.exit_code == 1
    assert result.stderr == ("Error: the console needs Textual, which is not installed: "
                             "pip install 'robota-teach[console]'\n")


@pytest.mark.parametrize("args, message", [
    (("teach", "nobody"), "Error: no session named 'nobody'"),
    (("teach", "d1.run1"), "Error: session 'd1.run1' is a recorded run"),
])
def test_teach_refuses_a_missing_session_or_a_recorded_run(db_path: Path, args, message) -> None:
    ok(db_path, "session", "new", "d1", "--robot", "robota")
    ok(db_path, "run", "d1", "--trigger", "key:1")
    result = cli(db_path, *args)
    assert result.exit_code == 1
    assert result.stderr.startswith(message), result.stderr
    assert result.stderr.count("\n") == 1


def test_the_command_group_does_not_import_textual() -> None:
    code = ("import sys, robota_teach.cli.main; "
            "print('textual' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out == "False\n"
