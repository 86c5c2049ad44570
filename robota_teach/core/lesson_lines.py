"""Where a field of a lesson file is: the line numbers that lesson errors name (``tomllib`` gives
values, not positions)."""

from __future__ import annotations

import re
from collections.abc import Sequence


def field_line(lines: Sequence[str], table: str | None, index: int, key: str | None) -> int:
    """The 1-based line of ``key`` in the ``index``-th ``[table]`` (or ``[[table]]``) of
    ``lines``, or of the table's header when ``key`` is None or not there; top-level fields
    when ``table`` is None. A table that is not there is looked for in the whole file."""
    start, end = _block(lines, table, index)
    if key is not None:
        pattern = re.compile(rf"^\s*\"?{re.escape(key)}\"?\s*=")
        for n in range(start, end):
            if pattern.match(lines[n]):
                return n + 1
    return start + 1 if table is not None else 1


def _block(lines: Sequence[str], table: str | None, index: int) -> tuple[int, int]:
    headers = [n for n, line in enumerate(lines) if line.strip().startswith("[")]
    if table is None:
        return 0, headers[0] if headers else len(lines)
    marks = [n for n in headers if lines[n].strip() in (f"[[{table}]]", f"[{table}]")]
    if index >= len(marks):
        return 0, len(lines)
    start = marks[index]
    later = [n for n in headers if n > start]
    return start, later[0] if later else len(lines)
