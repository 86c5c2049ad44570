"""The README's step-by-step teaching example runs as written and prints what the README shows."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

from tests.cli_helpers import cli

README = Path(__file__).resolve().parent.parent / "README.md"


def blocks_after(heading: str) -> tuple[list[str], list[str]]:
    """The ``sh`` block after ``heading`` and the ``text`` block after that, as lines."""
    text = README.read_text(encoding="utf-8")
    rest = text[text.index(heading):]
    sh = re.search(r"```sh\n(.*?)```", rest, re.S)
    shown = re.search(r"```text\n(.*?)```", rest, re.S)
    assert sh is not None and shown is not None
    return sh.group(1).splitlines(), shown.group(1).splitlines()


def commands(lines: list[str]) -> list[list[str]]:
    found = []
    for line in lines:
        for part in line.split("#")[0].split("&&"):
            words = shlex.split(part)
            if words:
                assert words[0] == "robota-teach"
                found.append(words[1:])
    return found


def test_the_step_by_step_example_runs_and_prints_what_the_readme_shows(db_path: Path) -> None:
    flow, shown = blocks_after("Teaching step by step")
    printed: dict[str, str] = {}
    for args in commands(flow):
        result = cli(db_path, *args)
        assert result.exit_code == 0, (args, result.stderr)
        printed.setdefault(" ".join(args), result.stdout)
    expected: dict[str, list[str]] = {}
    current = None
    for line in shown:
        if line.startswith("$ "):
            (args,) = commands([line[2:]])
            current = " ".join(args)
            if current not in printed:
                result = cli(db_path, *args)
                assert result.exit_code == 0, (args, result.stderr)
                printed[current] = result.stdout
            expected[current] = []
        else:
            assert current is not None
            expected[current].append(line)
    assert expected  # the README shows some output
    for command, lines in expected.items():
        if lines:
            assert printed[command].splitlines() == lines, command
