"""What every command shares: error mapping, ``--version`` and ``--json`` everywhere, ``-h``,
option bounds, output helpers.

A :class:`RobotaTeachError` (bad input or data) becomes one ``Error: ...`` line on stderr and
exit 1; click's usage errors exit 2. With ``--json`` anywhere on the command line the same error
is a JSON object on stderr instead. Any other exception is a bug and keeps its traceback.

Every command's options are checked the same way before it runs: whole numbers must fit in 64
bits (seeds must also be 0 or more), and decimal numbers must be finite.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from typer._click.globals import get_current_context
from typer.core import TyperGroup

from robota_teach import __version__
from robota_teach.cli.metavars import name_values_naturally
from robota_teach.core.errors import RobotaTeachError, ValidationError
from robota_teach.core.validation import INT64_MAX, INT64_MIN

PIPED_WIDTH = 10_000
"""Output width when stdout is not a terminal: tables and values are never cut for a pipe."""
HELP_OPTIONS = ["-h", "--help"]
JSON_META = "robota_teach.json"


_CONSOLES = {"console": False, "err_console": True}  # name -> on stderr


def __getattr__(name: str) -> Any:
    """``console`` and ``err_console``: rich Consoles made on first use, so that importing the
    CLI does not import rich until a command that prints with it is loaded. When they do not
    write to a terminal they are as wide as their content: nothing is cut for a pipe."""
    if name not in _CONSOLES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from rich.console import Console, ConsoleDimensions

    class PipeAwareConsole(Console):
        @property
        def size(self) -> ConsoleDimensions:
            size = super().size
            if self.is_terminal or self._width is not None:
                return size
            return ConsoleDimensions(PIPED_WIDTH, size.height)

        @size.setter
        def size(self, new_size: tuple[int, int]) -> None:
            Console.size.fset(self, new_size)  # type: ignore[attr-defined]

    made = globals()[name] = PipeAwareConsole(stderr=_CONSOLES[name])
    return made


def piped() -> bool:
    """True when stdout is not a terminal (full values, nothing cut to fit)."""
    return not sys.stdout.isatty()


def print_version(ctx: typer.Context, value: bool) -> None:
    if value and not ctx.resilient_parsing:
        typer.echo(f"robota-teach {__version__}")
        raise typer.Exit()


VersionFlag = Annotated[
    bool,
    typer.Option("--version", callback=print_version, is_eager=True,
                 help="Show the version and exit."),
]
JsonFlag = Annotated[bool, typer.Option("--json", help="Print JSON (errors too, on stderr).")]


def _probe_option(name: str) -> Any:
    """An option built by typer itself (``--version``, ``--json``), to attach to any command."""
    probe = typer.Typer()

    @probe.command()
    def _probe(version: VersionFlag = False, as_json: JsonFlag = False) -> None:
        """Never run; only its options are used."""

    option = next(p for p in typer.main.get_command(probe).params if p.name == name)
    option.expose_value = False
    return option


_VERSION_OPTION = _probe_option("version")
_JSON_OPTION = _probe_option("as_json")


def _prepare_command(command: Any) -> None:
    """Give a command ``--version`` and ``--json``, bound its numeric options and name its
    values naturally in help (once)."""
    if getattr(command, "_rt_prepared", False):
        return
    command._rt_prepared = True
    names = {getattr(p, "name", None) for p in command.params}
    if "version" not in names:
        command.params.append(_VERSION_OPTION)
    if "as_json" not in names and "json" not in names:
        command.params.append(_JSON_OPTION)
    if command.callback is not None:
        command.callback = _checked(command.callback)
    name_values_naturally(command)


def _checked(callback: Any) -> Any:
    @functools.wraps(callback)
    def run(*args: Any, **kwargs: Any) -> Any:
        ctx = get_current_context(silent=True) if kwargs else None
        for name, value in kwargs.items():
            if name in OUTPUT_OPTIONS and isinstance(value, Path):
                problem = output_problem(value, folder_allowed=name == "output")
                if problem:
                    raise ValidationError(problem)
                continue
            param = None if ctx is None else next(
                (p for p in ctx.command.params if p.name == name), None)
            problem = option_problem(name, value, getattr(param, "min", None))
            if problem and ctx is not None:
                raise typer.BadParameter(problem, ctx=ctx, param=param)  # type: ignore[arg-type]
        return callback(*args, **kwargs)

    return run


OUTPUT_OPTIONS = frozenset({"plot", "output"})
"""Options naming a file a command writes: checked before it simulates or records anything."""


def option_problem(name: str, value: Any, minimum: Any = None) -> str | None:
    """Why an option's value is refused before the command runs (None when it is fine)."""
    if isinstance(value, bool) or value is None:
        return None
    if isinstance(value, int):
        low = 0 if name == "seed" else INT64_MIN
        if isinstance(minimum, int):
            low = max(low, minimum)
        if not low <= value <= INT64_MAX:
            return f"{value} is not in the range {low} to {INT64_MAX}"
    elif isinstance(value, float) and not math.isfinite(value):
        return f"{value} is not a finite number"
    return None


def output_problem(path: Path, folder_allowed: bool = False) -> str | None:
    """Why a file cannot be written at ``path`` (its folder missing, or a folder itself, which
    only ``-o`` of a format written as a folder may name)."""
    if path.is_dir() and not folder_allowed:
        return f"{path} is a folder, not a file"
    folder = path.parent
    if not folder.is_dir():
        return f"cannot write {path}: folder {folder} does not exist"
    if not os.access(folder, os.W_OK):
        return f"cannot write {path}: folder {folder} is not writable"
    return None


class CommandGroup(TyperGroup):
    """A typer group whose commands all take ``--version``, ``--json`` and ``-h``, check their
    options, and report errors in one line (or one JSON object)."""

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        command = super().get_command(ctx, cmd_name)
        if command is not None:
            _prepare_command(command)
        return command

    def command_rows(self, ctx: Any) -> list[tuple[str, str]]:
        """Each listed command and the first paragraph of its help, whole."""
        rows = []
        for name in self.list_commands(ctx):
            command = self.get_command(ctx, name)
            if command is not None and not command.hidden:
                rows.append((name, command.get_short_help_str(limit=10_000)))
        return rows

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        """The commands as ``--help`` lists them: wrapped to the width, never cut short."""
        rows = self.command_rows(ctx)
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)

    def invoke(self, ctx: Any) -> Any:
        if JSON_META not in ctx.meta:
            ctx.meta[JSON_META] = _json_requested(ctx)
        try:
            return super().invoke(ctx)
        except typer.Exit:
            raise
        except Exception as exc:  # noqa: BLE001  (report() re-raises what is not ours)
            report(exc, ctx)


def _json_requested(ctx: Any) -> bool:
    rest = [*getattr(ctx, "_protected_args", ()), *ctx.args]
    if "--" in rest:
        rest = rest[: rest.index("--")]
    return "--json" in rest


def report(exc: Exception, ctx: Any) -> None:
    """Turn a user-facing exception into one error line (or JSON object) and the exit code."""
    from robota_teach.cli.errors import describe_error

    described = describe_error(exc, ctx)
    if described is None:
        raise exc
    message, code = described
    if ctx.meta.get(JSON_META):
        payload = {"error": message, "exit_code": code, "type": type(exc).__name__}
        sys.stderr.write(json.dumps(payload, sort_keys=True) + "\n")
    elif code == 2:
        assert hasattr(exc, "show")
        exc.show()
    else:
        typer.echo(f"Error: {message}", err=True)
    raise typer.Exit(code)


def fail(message: str) -> None:
    """Report one ``Error: ...`` line on stderr and exit 1."""
    raise _CommandFailed(message)


class _CommandFailed(RobotaTeachError):
    """Raised by :func:`fail`: reported like any bad input."""


def new_typer(help_text: str, *, completion: bool = False) -> typer.Typer:
    """A command group; ``completion`` adds ``--install-completion`` (for the root)."""
    return typer.Typer(
        cls=CommandGroup,
        help=help_text,
        no_args_is_help=True,
        pretty_exceptions_enable=False,
        add_completion=completion,
        rich_markup_mode=None,
        context_settings={"help_option_names": HELP_OPTIONS},
    )


IncludeRetractedFlag = Annotated[
    bool,
    typer.Option("--include-retracted",
                 help="Count retracted events too (dropped episodes, undone acts)."),
]


def print_json(value: Any) -> None:
    sys.stdout.write(json.dumps(value, sort_keys=True, indent=2) + "\n")


def shorten(text: str, width: int) -> str:
    """``text`` cut to ``width`` for a terminal; whole when the output is piped."""
    if piped() or len(text) <= width:
        return text
    return text[: width - 1] + "…"
