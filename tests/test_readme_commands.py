"""The README's command table is what ``robota-teach --help`` lists, and its first screen stays
short: what the tool is, then the two set-up commands (the demo, and the whole test suite)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

from robota_teach.cli.main import app
from tests.cli_helpers import runner
from tests.test_cli_help import parse

README = Path(__file__).resolve().parent.parent / "README.md"
TABLE_HEAD = "| command | what it does |\n|---|---|\n"


def help_rows(text: str) -> list[tuple[str, str]]:
    """The ``Commands:`` section of a ``--help``, as (name, whole description) rows."""
    rows: list[list[str]] = []
    for line in text.split("\nCommands:\n", 1)[1].splitlines():
        if not line.strip():
            break
        if re.match(r"  \S", line):  # a command's first line; deeper lines continue it
            name, description = line.split(None, 1)
            rows.append([name, description])
        else:
            rows[-1][1] += " " + line.strip()
    return [(name, description) for name, description in rows]


def readme_rows() -> list[tuple[str, str]]:
    text = README.read_text(encoding="utf-8")
    assert text.count(TABLE_HEAD) == 1
    rows = []
    for line in text.split(TABLE_HEAD, 1)[1].splitlines():
        if not line.startswith("|"):
            break
        found = re.fullmatch(r"\| `([a-z]+)` \| (.+) \|", line)
        assert found, line
        rows.append((found.group(1), found.group(2)))
    return rows


def test_the_readme_table_lists_the_commands_as_help_does() -> None:
    shown = runner.invoke(app, ["--help"], prog_name="robota-teach", terminal_width=80)
    assert shown.exit_code == 0
    listed = help_rows(shown.stdout)
    assert listed[:3] == [
        ("demo", "Teach both robots every built-in experiment, run and evaluate them, and "
                 "summarise."),
        ("run", "Execute what a session learned, recording the run as its own stream of "
                "events."),
        ("evaluate", "Measure what a session learned: success rate over trials."),
    ]
    assert not any(description.endswith("...") for _, description in listed)
    assert readme_rows() == listed


def test_help_lists_the_alias_sessions_only_in_the_session_row() -> None:
    listed = dict(help_rows(runner.invoke(app, ["--help"]).stdout))
    assert "sessions" not in listed
    assert listed["session"] == ("Create, list and show teaching sessions and recorded runs "
                                 "(`sessions` is the same group).")


def test_a_group_lists_its_commands_whole() -> None:
    shown = runner.invoke(app, ["memory", "--help"], terminal_width=80).stdout
    assert help_rows(shown)[2] == ("diff", "What changed: rows added and removed, weights, k, "
                                           "predictions flipped on a probe set.")


def test_the_first_screen_is_what_the_tool_is_then_two_set_up_commands() -> None:
    first = README.read_text(encoding="utf-8").split("\n## ", 1)[0]
    assert first.startswith("# robota-teach\n\nAn event-sourced teaching database and "
                            "command-line tool for teaching robots by demonstration.")
    blocks = re.findall(r"```(\w*)\n(.*?)```", first, re.S)
    assert blocks == [
        ("sh", "python3 -m venv .venv && .venv/bin/pip install -q . && "
               ".venv/bin/robota-teach demo\n"),
        ("sh", "python3 -m venv .venv && .venv/bin/pip install -q -e '.[test]' && "
               ".venv/bin/python -m pytest\n"),
    ]


def readme_invocations() -> list[list[str]]:
    """Every ``robota-teach ...`` command in the README's ``sh`` blocks, as arguments."""
    found = []
    for block in re.findall(r"```sh\n(.*?)```", README.read_text(encoding="utf-8"), re.S):
        for line in block.splitlines():
            for part in line.split("  #")[0].split("&&"):
                words = shlex.split(part)
                if words and words[0].endswith("robota-teach"):
                    found.append(words[1:])
    return found


def test_every_command_the_readme_shows_parses() -> None:
    shown = readme_invocations()
    assert len(shown) >= 30 and ["demo"] in shown
    eager = {"--install-completion", "--show-completion", "--help", "-h", "--version"}
    for args in shown:  # eager options act while parsing (one would install completion)
        if not eager & set(args):
            assert parse(args), args
