"""Parsing plain ``str``, ``bool``, ``int``, ``float`` and ``Path`` parameters without Pydantic.

typer converts every parameter through a Pydantic ``TypeAdapter``. Importing Pydantic and
building the adapters costs about as much CPU as a whole teaching act, on every command. For
parameters annotated plainly ``str``, ``bool``, ``int`` or ``float`` (optionally with ``min``/
``max``, no parser, no clamping), :func:`speed_up` puts in front of typer's conversion a check
that accepts exactly the values that conversion accepts unchanged: a string for ``str``, a bool
for ``bool``; an int, or a string
of decimal digits, within the bounds for ``int``; an int, float or decimal numeral for ``float``;
for a plain ``Path`` (no path checks asked for), a non-empty string naming no file, or a
readable one.
Anything else (a value out of range, ``1_000``, ``inf``, ...) goes to typer's own conversion, so
the result and every error message are typer's (``tests/test_cli_startup.py`` compares both).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from typer._click.core import Context
from typer._coercion import RuntimeParam, build_runtime_param

from robota_teach.cli.framework import HELP_OPTIONS

_INT = re.compile(r"[+-]?[0-9]{1,18}")
_FLOAT = re.compile(r"[+-]?(?:[0-9]{1,30}(?:\.[0-9]{0,30})?|\.[0-9]{1,30})(?:[eE][+-]?[0-9]{1,3})?")


@dataclass(frozen=True)
class QuickParam(RuntimeParam):
    """typer's runtime conversion of one plain parameter, with a fast path for plain values."""

    descriptor: Any = None
    _full: list[RuntimeParam] = field(default_factory=list)

    def _coerce_value(self, value: Any, param: Any, ctx: Any) -> Any:
        quick = self._quick(value)
        if quick is not None:
            return quick
        if not self._full:
            self._full.append(build_runtime_param(self.descriptor))
        return self._full[0]._coerce_value(value, param=param, ctx=ctx)

    def _quick(self, value: Any) -> Any:
        kind, info = self.annotation, self.parameter_info
        if kind is Path:
            return _quick_path(value)
        if kind is str or kind is bool:
            return value if type(value) is kind else None
        if type(value) is str:
            pattern = _INT if kind is int else _FLOAT
            if not pattern.fullmatch(value):
                return None
            value = kind(value)
        elif not (type(value) is kind or (kind is float and type(value) is int)):
            return None
        inside = ((info.min is None or value >= info.min)
                  and (info.max is None or value <= info.max))
        return kind(value) if inside else None


def _quick_path(value: Any) -> Path | None:
    """What typer's conversion gives a plain ``Path`` parameter, when that is plain to see."""
    if type(value) is not str or not value or "\0" in value:
        return None
    if os.path.exists(value) and not os.access(value, os.R_OK):
        return None  # typer says it is not readable
    return Path(value)


def _plain_path(info: Any) -> bool:
    """A ``Path`` parameter that asks for none of typer's path checks beyond readability."""
    return (not info.exists and info.file_okay and info.dir_okay and not info.writable
            and info.readable and not info.resolve_path and not info.allow_dash
            and info.path_type is None)


def speed_up(command: Any) -> None:
    """Give every plain ``str``/``bool``/``int``/``float`` parameter of ``command`` (and of its
    subcommands) the fast path; other parameters keep typer's conversion as it is."""
    for sub in getattr(command, "commands", {}).values():
        speed_up(sub)
    params = list(getattr(command, "params", ()))
    if hasattr(command, "get_help_option"):  # made on first use, so make it now
        params.append(command.get_help_option(Context(command, help_option_names=HELP_OPTIONS)))
    for param in params:
        descriptor = getattr(param, "type_descriptor", None)
        if descriptor is None or not hasattr(param, "_runtime_param"):
            continue
        info = descriptor.parameter_info
        plain = ((descriptor.annotation in (str, bool, int, float)
                  or (descriptor.annotation is Path and _plain_path(info)))
                 and descriptor.file_annotation is None
                 and info.parser is None and not info.clamp)
        if plain:
            param._runtime_param = QuickParam(info, descriptor.annotation, descriptor)
