"""Words for messages: counts with the right plural, and lists of valid values.

Every message a user reads says ``1 event`` and ``2 events`` (never ``event(s)``), and lists
values as ``a, b or c``, never as a Python list.
"""

from __future__ import annotations

from collections.abc import Iterable


def count(n: int, noun: str, plural: str | None = None) -> str:
    """``1 event``, ``0 events``, ``2 events``; give ``plural`` when it is not noun + s."""
    return f"{n} {noun if n == 1 else plural or noun + 's'}"


def one_of(values: Iterable[object], conjunction: str = "or") -> str:
    """``a``, ``a or b``, ``a, b or c``: values as a sentence lists them."""
    items = [str(v) for v in values]
    if len(items) <= 1:
        return "".join(items)
    return f"{', '.join(items[:-1])} {conjunction} {items[-1]}"


def unknown(thing: str, value: object, valid: Iterable[object], things: str | None = None) -> str:
    """The one way a refusal names the valid values: ``unknown primitive 'jump': valid
    primitives are forward, backward, ...``; ``things`` when the plural is not thing + s."""
    shown = repr(value) if isinstance(value, str) else str(value)
    return f"unknown {thing} {shown}: valid {things or thing + 's'} are " \
           f"{', '.join(str(v) for v in valid)}"
