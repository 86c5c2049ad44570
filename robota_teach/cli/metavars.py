"""Help that reads naturally: ``SESSION...``, ``--seed N``, ``--plot FILE``.

typer shows a required argument as ``{session}`` in the usage line and ``session <str>`` or
``SESSION <list[str]>`` in the argument list, and an option's value as ``<int range>``. Here an
argument is named in capitals (``SESSION``, ``[COMPETENCE]``, ``NUMBERS...``) and an option's
value by what it is: ``N`` for a whole number, ``NUMBER`` for a decimal one, ``FILE`` for a path,
and the option's own name in capitals for a word (``--world WORLD``). A parameter that sets its
own ``metavar`` keeps it. Help text is wrapped at spaces only, never inside a hyphenated value
(``no-collision``, ``obstacle-room``), so that every value listed can be read and copied whole.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from typer._click import _textwrap
from typer.core import TyperArgument, TyperOption

_BY_TYPE = {int: "N", float: "NUMBER", Path: "FILE"}


class _WholeWordWrapper(_textwrap.TextWrapper):
    """click's help wrapper, breaking lines at spaces only (click builds one per paragraph)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("break_on_hyphens", False)
        super().__init__(*args, **kwargs)


_textwrap.TextWrapper = _WholeWordWrapper  # type: ignore[misc]


def range_text(low: float | None, high: float | None) -> str | None:
    """``from 1 to 10000``, ``at least 1``, ``at most 64``: bounds as help shows them."""
    if low is None and high is None:
        return None
    if high is None:
        return f"at least {low}"
    if low is None:
        return f"at most {high}"
    return f"from {low} to {high}"


class PlainArgument(TyperArgument):
    """An argument shown by its name alone: ``SESSION``, ``[OTHER]``, ``NUMBERS...``."""

    def _get_number_range_help_str(self) -> str | None:
        return range_text(self.min, self.max)

    def _rich_display_name(self) -> str:
        return self.display_name_raw + ("..." if self.nargs != 1 else "")

    def _usage_display_name(self) -> str:
        name = self._rich_display_name()
        return name if self.required else f"[{name}]"

    def display_type_rich(self, ctx: Any) -> str | None:
        return None


class PlainOption(TyperOption):
    """An option whose bounds read ``from 1 to 10000`` rather than ``1<=x<=10000``."""

    def _get_number_range_help_str(self) -> str | None:
        if self.count and self.min == 0 and self.max is None:
            return None
        return range_text(self.min, self.max)


def name_values_naturally(command: Any) -> None:
    """Give ``command``'s arguments and options the metavars described above."""
    for param in getattr(command, "params", ()):
        if isinstance(param, TyperArgument):
            if param.metavar is None:
                param.metavar = (param.name or "value").upper()
            param.__class__ = PlainArgument
        elif isinstance(param, TyperOption):
            if param.metavar is None and not (param.is_flag or param.count):
                param.metavar = option_metavar(param)
            param.__class__ = PlainOption


def option_metavar(option: TyperOption) -> str:
    kind = option.type_descriptor.annotation
    if kind in _BY_TYPE:
        return _BY_TYPE[kind]
    longest = max(option.opts, key=len).lstrip("-")
    return longest.upper()
