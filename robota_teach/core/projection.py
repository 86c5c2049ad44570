"""Folding a session's events into its learned memory, whatever the robot.

A :class:`FoldAdapter` says how one robot's memory starts, takes one event, and is written to
and read from JSON. Everything else (retractions, checkpoints plus tail, equality of two folds)
is the same for every robot and lives here, pure.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any, Protocol

from robota_teach.core.events import StoredEvent
from robota_teach.core.retraction import BOOKKEEPING, Retractions, effective_events

Progress = Callable[[int, int], None]


class FoldAdapter(Protocol):
    """One robot's memory as a fold. ``apply`` may mutate and return ``state``."""

    robot: str

    def start(self) -> Any: ...

    def apply(self, state: Any, stored: StoredEvent) -> Any: ...

    def dump(self, state: Any) -> dict[str, Any]: ...

    def load(self, data: dict[str, Any]) -> Any: ...


def fold(adapter: FoldAdapter, events: Sequence[StoredEvent],
         progress: Progress | None = None, include_retracted: bool = False) -> Any:
    """A full rebuild: every effective (not retracted) event, from an empty memory.

    ``include_retracted`` folds the retracted events too (as if no retraction had been made).
    """
    if include_retracted:
        kept = [e for e in events if not isinstance(e.event, BOOKKEEPING)]
    else:
        kept = effective_events(events)
    state = adapter.start()
    for n, stored in enumerate(kept, start=1):
        state = adapter.apply(state, stored)
        if progress is not None and (n % 500 == 0 or n == len(kept)):
            progress(n, len(kept))
    return state


def fold_tail(adapter: FoldAdapter, state: Any, history: Sequence[StoredEvent],
              tail: Iterable[StoredEvent]) -> Any:
    """Advance ``state`` (the fold of ``history``) by ``tail``.

    Plain events are applied one by one. A retraction or restore changes which earlier events
    count, so it triggers a rebuild over everything seen so far: once for a run of consecutive
    bookkeeping events (one drop may be several retractions, valid only together).
    """
    seen = list(history)
    retractions = Retractions.of(seen)
    stale = False
    for stored in tail:
        seen.append(stored)
        if isinstance(stored.event, BOOKKEEPING):
            retractions.add(stored)
            stale = True
            continue
        if stale:
            state, stale = fold(adapter, seen[:-1]), False
        if not retractions.covers(stored):
            state = adapter.apply(state, stored)
    return fold(adapter, seen) if stale else state


def first_difference(left: Any, right: Any, path: str = "") -> str | None:
    """The path of the first place two JSON values differ, or None when they are equal."""
    if type(left) is not type(right):
        return path or "/"
    if isinstance(left, dict):
        for key in sorted(set(left) | set(right)):
            if key not in left or key not in right:
                return f"{path}/{key}"
            found = first_difference(left[key], right[key], f"{path}/{key}")
            if found:
                return found
        return None
    if isinstance(left, list | tuple):
        if len(left) != len(right):
            return f"{path} (length {len(left)} != {len(right)})"
        for n, (x, y) in enumerate(zip(left, right, strict=True)):
            found = first_difference(x, y, f"{path}[{n}]")
            if found:
                return found
        return None
    return None if left == right else (path or "/")
