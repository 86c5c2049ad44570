"""What every command shares: error mapping, ``--version`` everywhere, output helpers.

A :class:`RobotaTeachError` (bad input or data) becomes one ``Error: ...`` line on stderr and
exit 1; click's usage errors exit 2. Any other exception is a bug and keeps its traceback.
"""

from __future__ import annotations

import json
import sys
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from robota_teach import __version__
from robota_teach.core.errors import RobotaTeachError

_CONSOLES = {"console": False, "err_console": True}  # name -> on stderr


def __getattr__(name: str) -> Any:
    """``console`` and ``err_console``: rich Consoles made on first import, so that importing
    the CLI does not import rich until a command that prints with it is loaded."""
    if name not in _CONSOLES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from rich.console import Console

    made = globals()[name] = Console(stderr=_CONSOLES[name])
    return made


def print_version(ctx: typer.Context, value: bool) -> None:
    if value and not ctx.resilient_parsing:
        typer.echo(f"robota-teach {__version__}")
        raise typer.Exit()


VersionFlag = Annotated[
    bool,
    typer.Option("--version", callback=print_version, is_eager=True,
                 help="Show the version and exit."),
]


def _version_option() -> Any:
    """A ``--version`` option built by typer itself, to attach to every command."""
    probe = typer.Typer()

    @probe.command()
    def _probe(version: VersionFlag = False) -> None:
        """Never run; only its option is used."""

    option = next(p for p in typer.main.get_command(probe).params if p.name == "version")
    option.expose_value = False
    return option


def _ensure_version_option(command: Any) -> None:
    if not any(getattr(p, "name", None) == "version" for p in command.params):
        command.params.append(_VERSION_OPTION)


_VERSION_OPTION = _version_option()


class CommandGroup(TyperGroup):
    """A typer group whose commands all take ``--version`` and report errors in one line."""

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        command = super().get_command(ctx, cmd_name)
        if command is not None:
            _ensure_version_option(command)
        return command

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except RobotaTeachError as exc:
            fail(str(exc))
        except OSError as exc:
            name = f": {exc.filename}" if getattr(exc, "filename", None) else ""
            fail(f"{exc.strerror or exc}{name}")
        except Exception as exc:
            if _is_database_error(exc):
                from robota_teach.storage.database import first_line

                fail(f"database error: {first_line(exc)}")
            raise


def _is_database_error(exc: Exception) -> bool:
    """An SQLAlchemy OperationalError (looked up only if SQLAlchemy was ever imported)."""
    sa_exc = sys.modules.get("sqlalchemy.exc")
    return sa_exc is not None and isinstance(exc, sa_exc.OperationalError)


def fail(message: str) -> None:
    """Report one ``Error: ...`` line on stderr and exit 1."""
    typer.echo(f"Error: {message}", err=True)
    raise typer.Exit(1)


def new_typer(help_text: str) -> typer.Typer:
    return typer.Typer(
        cls=CommandGroup,
        help=help_text,
        no_args_is_help=True,
        pretty_exceptions_enable=False,
        add_completion=False,
        rich_markup_mode=None,
    )


JsonFlag = Annotated[bool, typer.Option("--json", help="Print JSON instead of text or tables.")]
IncludeRetractedFlag = Annotated[
    bool,
    typer.Option("--include-retracted",
                 help="Count retracted events too (dropped episodes, undone acts)."),
]


def print_json(value: Any) -> None:
    sys.stdout.write(json.dumps(value, sort_keys=True, indent=2) + "\n")
