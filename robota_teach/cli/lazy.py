"""A command group whose commands are named in a table and imported only when used.

``robota-teach --help`` and ``--version`` then load no command module (and so no simulator,
projection, numpy, SQLAlchemy, matplotlib or scikit-learn); ``robota-teach mould ...`` loads the
one module that defines ``mould``. Each command module keeps its ``register(app)`` function;
the table says which module registers which top-level name, and what ``--help`` says of it.
Plain parameters of the commands built get a fast conversion (``cli.quick_params``).
``tests/test_cli_startup.py`` checks the table against what the modules really register.
"""

from __future__ import annotations

import importlib
from typing import Any, ClassVar, NamedTuple

import typer
from typer._click.exceptions import UsageError

from robota_teach.cli.framework import CommandGroup, new_typer
from robota_teach.cli.quick_params import speed_up


class LazyCommand(NamedTuple):
    module: str  # the module whose ``register(app)`` defines the command
    help: str  # the first paragraph of its help, as the group's --help lists it (whole)
    listed: bool = True  # False for another name of a listed command


class LazyGroup(CommandGroup):
    """A group that lists ``table`` and builds a command from its module on first use."""

    table: ClassVar[dict[str, LazyCommand]] = {}

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        speed_up(self)  # the group's own options (--db, --help)
        return list(super().parse_args(ctx, args))

    def list_commands(self, ctx: Any) -> list[str]:
        return [*self.table, *(name for name in self.commands if name not in self.table)]

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        entry = self.table.get(cmd_name)
        if cmd_name not in self.commands and entry is not None:
            self.commands.update(commands_of(entry.module, cmd_name))
        return super().get_command(ctx, cmd_name)

    def resolve_command(self, ctx: Any, args: list[str]) -> Any:
        try:
            return super().resolve_command(ctx, args)
        except UsageError as exc:
            from difflib import get_close_matches

            matches = get_close_matches(args[0], self.list_commands(ctx)) if args else []
            if matches and "Did you mean" not in exc.message:
                exc.message = (exc.message.rstrip(".") + ". Did you mean "
                               + ", ".join(repr(m) for m in matches) + "?")
            raise

    def command_rows(self, ctx: Any) -> list[tuple[str, str]]:
        """The table's commands (without building them) and any others registered."""
        rows = []
        for name in self.list_commands(ctx):
            entry = self.table.get(name)
            if entry is not None:
                if entry.listed:
                    rows.append((name, entry.help))
            elif not self.commands[name].hidden:
                rows.append((name, self.commands[name].get_short_help_str(limit=10_000)))
        return rows


_HOLDERS: dict[str, typer.Typer] = {}


def _holder(module_name: str) -> typer.Typer:
    """A typer app holding what module ``module_name`` registers (imported once)."""
    if module_name not in _HOLDERS:
        holder = new_typer("")
        importlib.import_module(module_name).register(holder)
        _HOLDERS[module_name] = holder
    return _HOLDERS[module_name]


def _named(info: Any) -> str:
    return str(info.name or typer.main.get_command_name(info.callback.__name__))


def commands_of(module_name: str, only: str | None = None) -> dict[str, Any]:
    """The click commands module ``module_name`` registers, by name; only the one named
    ``only`` when given (building a command costs time, so a run builds just its own)."""
    holder = _holder(module_name)
    built = new_typer("")

    @built.callback()
    def _group() -> None:
        """Only holds the module's commands."""

    built.registered_commands = [c for c in holder.registered_commands
                                 if only is None or _named(c) == only]
    built.registered_groups = [g for g in holder.registered_groups
                               if only is None or _named(g) == only]
    group = typer.main.get_command(built)
    speed_up(group)
    return dict(getattr(group, "commands", {}))
