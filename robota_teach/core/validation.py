"""Checking a decoded payload against its event dataclass, field by field, before it is stored.

The rules come from the field annotations, so an event type is covered as soon as its fields are
typed: ``str``, ``int`` (never a bool, within 64 bits), ``float`` (a finite number, never a bool),
``bool``, ``None``, unions, ``Literal[...]``, ``tuple[X, ...]``, fixed tuples, ``dict[str, X]``
and ``Any`` (any JSON value of bounded depth, numbers finite and integers within 64 bits).
``Annotated[T, rule, ...]`` adds value rules: :class:`Between`, :class:`OneOf`, :class:`Length`,
:class:`Text`, or any object with a ``problem(value) -> str | None`` method.

``check_payload`` reports the first problem as an :class:`InvalidEventError` naming the field
(``state[3]``, ``settings.world``); it never changes the payload.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from robota_teach.core.errors import InvalidEventError
from robota_teach.core.events import DomainEvent

INT64_MIN = -(2**63)
INT64_MAX = 2**63 - 1
MAX_JSON_DEPTH = 64
"""Deepest nesting of a free-form (``Any``) value: deeper values are refused, not recursed."""

Checker = Callable[[Any, str], None]


class FieldProblem(Exception):
    """A payload value that does not fit its field; ``path`` names where."""

    def __init__(self, path: str, message: str) -> None:
        super().__init__(f"field {path!r}: {message}")
        self.path = path
        self.message = message


# ---- value rules for Annotated fields ---------------------------------------------------------

@dataclass(frozen=True)
class Between:
    """A number from ``low`` to ``high`` (inclusive; ``None`` leaves a side open)."""

    low: float | None = None
    high: float | None = None

    def problem(self, value: Any) -> str | None:
        if self.low is not None and value < self.low:
            return f"{_show(value)} is below the minimum {_num(self.low)}"
        if self.high is not None and value > self.high:
            return f"{_show(value)} is above the maximum {_num(self.high)}"
        return None


@dataclass(frozen=True)
class OneOf:
    """One of a fixed set of values (listed in the message when refused)."""

    choices: tuple[Any, ...]

    def problem(self, value: Any) -> str | None:
        if value in self.choices:
            return None
        return f"{_show(value)} is not one of {', '.join(map(str, self.choices))}"


@dataclass(frozen=True)
class Length:
    """A string or sequence with ``low`` to ``high`` items (characters for a string)."""

    low: int = 0
    high: int | None = None

    def problem(self, value: Any) -> str | None:
        n = len(value)
        if n < self.low:
            return "must not be empty" if self.low == 1 else f"has {n} items, needs {self.low}"
        if self.high is not None and n > self.high:
            return f"is {n} long, at most {self.high} allowed"
        return None


@dataclass(frozen=True)
class Text:
    """Printable text of ``1..max_length`` characters without outer whitespace (a name)."""

    max_length: int = 200

    def problem(self, value: Any) -> str | None:
        if not value:
            return "must not be empty"
        if len(value) > self.max_length:
            return f"is {len(value)} characters long, at most {self.max_length} allowed"
        if not value.isprintable():
            return "contains control characters"
        if value != value.strip():
            return "has leading or trailing spaces"
        return None


NonNegative = Between(0, INT64_MAX)
Positive = Between(1, INT64_MAX)
Tick = typing.Annotated[int, NonNegative]
Bit = typing.Annotated[int, OneOf((0, 1))]


# ---- checking a payload ---------------------------------------------------------------------

def check_payload(cls: type[DomainEvent], payload: Any) -> None:
    """Raise :class:`InvalidEventError` unless ``payload`` (decoded JSON) fits ``cls``."""
    if not isinstance(payload, dict):
        raise InvalidEventError(f"payload of {cls.event_type!r} must be a JSON object")
    fields = _fields(cls)
    for key in payload:
        if key not in fields:
            raise InvalidEventError(f"event {cls.event_type!r}: field {key!r} is not one of its "
                                    f"fields ({', '.join(fields)})")
    try:
        for name, (checker, required) in fields.items():
            if name in payload:
                checker(payload[name], name)
            elif required:
                raise FieldProblem(name, "missing")
    except FieldProblem as exc:
        raise InvalidEventError(f"event {cls.event_type!r}: {exc}") from None


def checker_for(hint: Any) -> Checker:
    """The checker of one annotation (also used by tests to see every event type is covered)."""
    return _checker(hint)


_FIELDS: dict[type, dict[str, tuple[Checker, bool]]] = {}


def _fields(cls: type[DomainEvent]) -> dict[str, tuple[Checker, bool]]:
    cached = _FIELDS.get(cls)
    if cached is not None:
        return cached
    hints = typing.get_type_hints(cls, include_extras=True)
    result = {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        required = f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        result[f.name] = (_checker(hints[f.name]), required)
    _FIELDS[cls] = result
    return result


def _checker(hint: Any) -> Checker:  # noqa: C901  (one branch per kind of annotation)
    origin = typing.get_origin(hint)
    if origin is typing.Annotated:
        base, *rules = typing.get_args(hint)
        return _with_rules(_checker(base), tuple(rules))
    if hint is Any:
        return _check_json
    if hint is type(None) or hint is None:
        return _check_none
    if hint in _SCALAR_CHECKERS:
        return _SCALAR_CHECKERS[hint]
    if origin is typing.Literal:
        return _with_rules(_check_json, (OneOf(typing.get_args(hint)),))
    if origin is typing.Union or origin is types.UnionType:
        return _union(tuple(_checker(arm) for arm in typing.get_args(hint)))
    if origin in (tuple, list, Sequence):
        args = typing.get_args(hint)
        if origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):
            return _fixed_tuple(tuple(_checker(a) for a in args))
        return _sequence(_checker(args[0]) if args else _check_json)
    if origin is dict:
        key, value = typing.get_args(hint) or (str, Any)
        if key is not str:
            raise TypeError(f"event fields may only use dict[str, ...], not {hint!r}")
        return _mapping(_checker(value))
    raise TypeError(f"no payload check for the annotation {hint!r}; use JSON-like types")


def _with_rules(base: Checker, rules: tuple[Any, ...]) -> Checker:
    def check(value: Any, path: str) -> None:
        base(value, path)
        for rule in rules:
            problem = rule.problem(value)
            if problem:
                raise FieldProblem(path, problem)

    return check


def _check_none(value: Any, path: str) -> None:
    if value is not None:
        raise FieldProblem(path, f"expected null, got {_kind(value)}")


def _check_str(value: Any, path: str) -> None:
    if value.__class__ is not str:
        raise FieldProblem(path, f"expected text, got {_kind(value)}")


def _check_int(value: Any, path: str) -> None:
    if value.__class__ is not int:
        raise FieldProblem(path, f"expected a whole number, got {_kind(value)}")
    if not INT64_MIN <= value <= INT64_MAX:
        raise FieldProblem(path, f"{_show(value)} does not fit in 64 bits")


def _check_float(value: Any, path: str) -> None:
    if value.__class__ is float:
        if not math.isfinite(value):
            raise FieldProblem(path, f"{value} is not a finite number")
    elif value.__class__ is int:
        _check_int(value, path)
    else:
        raise FieldProblem(path, f"expected a number, got {_kind(value)}")


def _check_bool(value: Any, path: str) -> None:
    if value.__class__ is not bool:
        raise FieldProblem(path, f"expected true or false, got {_kind(value)}")


_SCALAR_CHECKERS: dict[Any, Checker] = {
    str: _check_str, int: _check_int, float: _check_float, bool: _check_bool,
}


def _union(arms: tuple[Checker, ...]) -> Checker:
    def check(value: Any, path: str) -> None:
        problems = []
        for arm in arms:
            try:
                arm(value, path)
                return
            except FieldProblem as exc:
                problems.append(exc)
        raise problems[-1] if len(problems) == 1 else FieldProblem(
            path, " or ".join(p.message for p in problems))

    return check


def _sequence(item: Checker) -> Checker:
    if item is _check_float:  # the common case (state vectors, table rows): one fast pass
        def check_numbers(value: Any, path: str) -> None:
            if value.__class__ is not list:
                raise FieldProblem(path, f"expected a list, got {_kind(value)}")
            for n, v in enumerate(value):
                if v.__class__ is not float or v - v != 0.0:
                    _check_float(v, f"{path}[{n}]")

        return check_numbers

    def check(value: Any, path: str) -> None:
        if value.__class__ is not list:
            raise FieldProblem(path, f"expected a list, got {_kind(value)}")
        for n, v in enumerate(value):
            item(v, f"{path}[{n}]")

    return check


def _fixed_tuple(items: tuple[Checker, ...]) -> Checker:
    def check(value: Any, path: str) -> None:
        if value.__class__ is not list:
            raise FieldProblem(path, f"expected a list, got {_kind(value)}")
        if len(value) != len(items):
            raise FieldProblem(path, f"expected {len(items)} items, got {len(value)}")
        for n, (item, v) in enumerate(zip(items, value, strict=True)):
            item(v, f"{path}[{n}]")

    return check


def _mapping(item: Checker) -> Checker:
    def check(value: Any, path: str) -> None:
        if value.__class__ is not dict:
            raise FieldProblem(path, f"expected an object, got {_kind(value)}")
        for key, v in value.items():
            item(v, f"{path}.{key}")

    return check


def _check_json(value: Any, path: str, depth: int = 0) -> None:
    """Any JSON value: bounded depth, finite numbers, integers within 64 bits."""
    if depth > MAX_JSON_DEPTH:
        raise FieldProblem(path, f"nested more than {MAX_JSON_DEPTH} levels deep")
    kind = value.__class__
    if kind is str or kind is bool or value is None:
        return
    if kind is int or kind is float:
        _check_float(value, path)
    elif kind is list:
        for n, v in enumerate(value):
            _check_json(v, f"{path}[{n}]", depth + 1)
    elif kind is dict:
        for key, v in value.items():
            _check_json(v, f"{path}.{key}", depth + 1)
    else:
        raise FieldProblem(path, f"{_kind(value)} is not a JSON value")


def _kind(value: Any) -> str:
    names = {bool: "true/false", int: "a whole number", float: "a number", str: "text",
             list: "a list", dict: "an object", type(None): "null"}
    name = names.get(value.__class__, value.__class__.__name__)
    return f"{name} ({_show(value)})" if value.__class__ in (int, float, str) else name


def _show(value: Any, width: int = 40) -> str:
    text = repr(value) if isinstance(value, str) else str(value)
    return text if len(text) <= width else text[: width - 3] + "..."


def _num(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else str(value)
