"""Every command's help: an example that parses, names that read naturally, and the valid values
of every option or argument whose value comes from a fixed table, exactly as the code accepts them.
"""

from __future__ import annotations

import re
import shlex
from typing import Any

import pytest
from typer.main import get_command

from robota_teach.cli.main import ALIASES, COMMANDS, app
from tests.cli_helpers import runner

ROOT = get_command(app)


def _leaves() -> dict[str, Any]:
    """Every command that runs (not a group), by its path: ``memory show``."""
    found: dict[str, Any] = {}

    def walk(group: Any, path: list[str]) -> None:
        for name in group.list_commands(None):
            command = group.get_command(None, name)
            if command.hidden:
                continue
            if hasattr(command, "list_commands"):
                walk(command, [*path, name])
            else:
                found[" ".join([*path, name])] = command

    walk(ROOT, [])
    return found


LEAVES = _leaves()


def help_of(path: str) -> str:
    result = runner.invoke(app, [*path.split(), "--help"], catch_exceptions=False,
                           prog_name="robota-teach")
    assert result.exit_code == 0, result.stderr
    return result.stdout


def examples_of(command: Any) -> list[list[str]]:
    """The invocations after ``Example:`` in a command's help, as argument lists (without
    ``robota-teach``): ``Example: A (or: B)`` and ``A && B`` give two each."""
    text = " ".join((command.help or "").split())
    _, found, after = text.partition("Example: ")
    assert found, "no example"
    invocations = []
    for piece in re.split(r"\(or: |\(and later: |\(a Robota session: |&&|\(|\)", after):
        piece = piece.strip()
        if piece.startswith("robota-teach "):
            invocations.append(shlex.split(piece)[1:])
    return invocations


def parse(args: list[str]) -> str:
    """Parse ``robota-teach ARGS`` as the CLI would, without running it; the command's path."""
    ctx = ROOT.make_context("robota-teach", list(args))
    command, path = ROOT, []
    rest = [*ctx._protected_args, *ctx.args]
    while hasattr(command, "resolve_command"):
        name, command, rest = command.resolve_command(ctx, rest)
        path.append(name)
        ctx = command.make_context(name, rest, parent=ctx)
        rest = [*getattr(ctx, "_protected_args", ()), *ctx.args]
    assert rest == [], f"left over: {rest}"
    return " ".join(path)


def test_there_are_many_commands() -> None:
    assert len(LEAVES) >= 45 and {"memory show", "run", "session new", "drama erase"} <= set(LEAVES)


@pytest.mark.parametrize("path", sorted(LEAVES))
def test_every_command_shows_an_example_of_itself_that_parses(path: str) -> None:
    examples = examples_of(LEAVES[path])
    assert examples, "no example invocation"
    own = [args for args in examples if parse(args) == path]
    assert own, f"no example runs {path}: {examples}"
    for args in examples:
        parse(args)  # every invocation shown parses (options exist, values convert)


@pytest.mark.parametrize("path", sorted(LEAVES))
def test_help_names_arguments_and_values_naturally(path: str) -> None:
    shown = help_of(path)
    for typer_style in ("{", "<str>", "<int", "<float", "<path>", "list[", "x>=", "<=x"):
        assert typer_style not in shown, (typer_style, shown)
    usage = shown.splitlines()[0]
    assert usage == usage.rstrip() and re.fullmatch(r"Usage: robota-teach [a-z ]+ \[OPTIONS\]"
                                                    r"( [A-Z_|=.,\[\]]+)*", usage), usage


def test_list_arguments_and_options_read_as_words() -> None:
    report = help_of("report")
    assert report.startswith("Usage: robota-teach report [OPTIONS] SESSION...\n")
    assert "  SESSION...  Teaching sessions to report on.  [required]\n" in report
    assert "  -o, --output DIR " in report and "  --trials N " in report
    drop = help_of("episodes drop")
    assert drop.startswith("Usage: robota-teach episodes drop [OPTIONS] SESSION NUMBERS...\n")
    assert "  NUMBERS...  Episode numbers, as `episodes list` shows.  [at least 1; required]" \
        in drop
    run = help_of("run")
    assert run.startswith("Usage: robota-teach run [OPTIONS] SESSION [COMPETENCE]\n")
    assert "  --plot FILE " in run and "  --seed N " in run
    assert "[default: 1; from 1 to 1000]" in help_of("mould")
    assert "  --at POS " in help_of("memory show")


def test_help_never_breaks_a_hyphenated_value_across_lines() -> None:
    for path in ("run", "evaluate", "session new", "scaffold", "lesson run"):
        for line in help_of(path).splitlines():
            assert not line.endswith("-"), (path, line)


def _groups() -> dict[str, Any]:
    """The root (``""``) and every group, by path."""
    found = {"": ROOT}
    for name in COMMANDS:
        command = ROOT.get_command(None, name)
        if hasattr(command, "list_commands"):
            found[name] = command
    return found


GROUPS = _groups()


def test_the_walk_reaches_every_command_of_the_lazy_table() -> None:
    walked = {path.split()[0] for path in LEAVES}
    listed = {name for name, entry in COMMANDS.items() if entry.listed}
    assert walked == listed, "a command of the table the help tests never see"
    for alias in set(COMMANDS) - listed:  # another name: the same commands, the same help
        target = next(n for n in listed if COMMANDS[n].help == COMMANDS[alias].help)
        assert GROUPS[alias].list_commands(None) == GROUPS[target].list_commands(None)
        assert help_of(alias).replace(f"robota-teach {alias} ", f"robota-teach {target} ") == \
            help_of(target)


@pytest.mark.parametrize("path", sorted(p for p in GROUPS if p not in ALIASES))
def test_every_group_shows_an_example_that_parses(path: str) -> None:
    examples = examples_of(GROUPS[path])
    assert examples, "no example invocation"
    reached = [parse(args) for args in examples]
    assert all(p.startswith(path) for p in reached), reached
    assert all(p in LEAVES for p in reached)


@pytest.mark.parametrize("path", sorted(GROUPS))
def test_a_group_help_names_its_commands_without_reprs(path: str) -> None:
    shown = runner.invoke(app, [*path.split(), "--help"], prog_name="robota-teach").stdout
    for python_style in ("{", "<str>", "list[", "None", "…"):
        assert python_style not in shown, (python_style, shown)
    assert not [line for line in shown.splitlines()[1:] if line.endswith("...")], "cut short"
