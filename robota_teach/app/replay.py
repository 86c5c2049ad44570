"""Deterministic replay: re-execute a session's teaching commands (or a recorded run) and compare.

Each robot has a replay module (named in ``app.robots``) with
``regenerate(events, progress, observe) -> list[NewEvent]``:
it reads the teaching *commands* out of the stored events (which primitive was moulded, which
key pressed, which scaffold changed), re-executes them in a fresh simulator seeded from the
session's ``SessionStarted``, and returns the events that produces. Replay then compares them
with the stored ones, payloads byte for byte (canonical JSON), ticks included, wall-clock times
aside; that a rebuild of the memory equals the stored projection; and that every world checkpoint
equals the world the replay regenerated at its position. A recorded run is
executed again from its settings (world, seed, competence or trigger, and the teaching session's
memory at the version it ran from) by the robot's runs module, and compared the same way.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from robota_teach.app import world_checkpoints as checkpoints
from robota_teach.app.database import projections_of
from robota_teach.app.robots import robot_support
from robota_teach.core.errors import NotFoundError
from robota_teach.core.events import NewEvent, StoredEvent, encode
from robota_teach.storage.store import EventStore

Progress = Callable[[str, int, int], None]


@dataclass
class ReplayReport:
    session: str
    events: int
    regenerated: int
    divergence: str | None = None
    memory: str | None = None
    world: str | None = None  # the first world checkpoint that is bad or differs

    @property
    def ok(self) -> bool:
        return self.divergence is None and self.memory is None and self.world is None

    @property
    def problem(self) -> str | None:
        return self.divergence or self.memory or self.world

    def to_dict(self) -> dict[str, Any]:
        return {"session": self.session, "events": self.events, "regenerated": self.regenerated,
                "ok": self.ok, "divergence": self.divergence, "memory": self.memory,
                "world": self.world}


def replay(store: EventStore, session: str, verify: bool = True,
           progress: Progress | None = None) -> ReplayReport:
    info = store.get_session(session)
    stored = store.read_stream(session)
    if info.kind == "run":  # a recorded run: executed again from its settings
        regenerated = robot_support(info.robot).runs().regenerate(store, info)
    elif info.kind == "teaching":
        worlds = checkpoints.Verifier(store, session) if verify else None
        regenerated = robot_support(info.robot).replay().regenerate(
            stored, progress, None if worlds is None else worlds.observe)
    else:
        raise NotFoundError(f"session {session!r} is a {info.kind}; it cannot be replayed")
    report = ReplayReport(session, len(stored), len(regenerated))
    if verify and info.kind == "run":
        report.divergence = first_divergence(stored, regenerated)
    elif verify:
        report.divergence = first_divergence(stored, regenerated)
        report.world = next(iter(worlds.finish()), None) if worlds is not None else None
        memory = projections_of(store)
        if memory.adapter(info.robot) is not None:
            report.memory = memory.difference_from_rebuild(session)
    return report


def first_divergence(stored: Sequence[StoredEvent], regenerated: Sequence[NewEvent]) -> str | None:
    """Name the first stored event the regenerated ones disagree with, or None.

    A tampered command regenerates as itself, so its first consequence is what differs; the
    message therefore also names the event just before the divergence.
    """
    for n, (old, new) in enumerate(zip(stored, regenerated, strict=False)):
        problem = _mismatch(old, new)
        if problem:
            where = f"position {old.position} ({old.event_type}, version {old.version})"
            before = (f"; the event before it is position {stored[n - 1].position} "
                      f"({stored[n - 1].event_type})") if n else ""
            return f"{where}: {problem}{before}"
    if len(stored) != len(regenerated):
        return (f"stored {len(stored)} events, regenerated {len(regenerated)}: the first "
                f"{min(len(stored), len(regenerated))} agree")
    return None


def _mismatch(old: StoredEvent, new: NewEvent) -> str | None:
    if old.event_type != new.event.event_type:
        return f"field 'type': stored {old.event_type!r}, regenerated {new.event.event_type!r}"
    if old.tick != new.tick:
        return f"field 'tick': stored {old.tick}, regenerated {new.tick}"
    old_text, new_text = encode(old.event), encode(new.event)
    if old_text != new_text:
        name, a, b = _first_field(json.loads(old_text), json.loads(new_text))
        return f"field {name!r}: stored {a}, regenerated {b}"
    return None


def _first_field(old: dict[str, Any], new: dict[str, Any]) -> tuple[str, str, str]:
    for key in sorted(set(old) | set(new)):
        if old.get(key) != new.get(key):
            where, a, b = _first_item(key, old.get(key), new.get(key))
            return where, _show(a), _show(b)
    return "payload", "(canonical form differs)", ""


def _first_item(where: str, a: Any, b: Any) -> tuple[str, Any, Any]:
    """Descend into lists of equal length (a trajectory chunk's columns) to the first
    differing item, e.g. ``poses[7][0]``."""
    while isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        n = next(i for i, (x, y) in enumerate(zip(a, b, strict=True)) if x != y)
        where, a, b = f"{where}[{n}]", a[n], b[n]
    return where, a, b


def _show(value: Any, width: int = 120) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= width else text[: width - 1] + "…"
