"""World checkpoints: a teaching session's simulator state at a position of its stream.

They sit beside the memory checkpoints (``rt_checkpoints``), named ``world:SESSION``, one row per
checkpointed position, and are written in the transaction of the append whose last event they
follow. A command resumes the world from the latest one and replays only the events after it.

A row's state is canonical JSON::

    {"format": 1, "robot": "khepera", "version": 812,
     "event": "<sha256 of the event at that position>",
     "digest": "<sha256 of the canonical JSON of world>", "world": {...}}

``version`` is the stream version of the event at the row's position and ``event`` a digest of
that event, so a checkpoint is only trusted for the very history it was taken after; ``digest``
covers the world state itself. :func:`decode` checks the form and the digest and raises
:class:`CheckpointError`; :func:`latest` also checks the event; :func:`problems` checks every
row of a session that way, and a :class:`Verifier` during ``replay --verify`` (and ``check``)
also compares each row with the world the replay regenerates there. A command that meets a bad
row replays from the start.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

from robota_teach.core.errors import RobotaTeachError
from robota_teach.core.events import StoredEvent, canonical_json, encode
from robota_teach.core.projection import first_difference
from robota_teach.storage.store import EventStore

FORMAT = 1
LATEST = 2**62  # a position after any real one ("the latest checkpoint")
EVERY = {"khepera": 32, "robota": 256}
"""A checkpoint is written once at least this many events came since the last one. A Khepera
event costs a simulator step to replay and a checkpoint is about 1 kB; a Robota act writes
several events and its checkpoint (the DRAMA network) is about 10 kB."""


class CheckpointError(RobotaTeachError):
    """A world checkpoint row is damaged or does not belong to the history it sits in."""


@dataclass(frozen=True)
class WorldCheckpoint:
    position: int
    robot: str
    version: int
    event: str
    world: dict[str, Any]
    tick: int = 0  # the tick of the event it follows (known once that event was read)


def checkpoint_name(session: str) -> str:
    return f"world:{session}"


def event_digest(stored: StoredEvent) -> str:
    """A digest of one stored event: its type, schema version and canonical payload."""
    text = f"{stored.event_type}\n{stored.schema_version}\n{encode(stored.event)}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def encode_checkpoint(robot: str, last: StoredEvent, world: dict[str, Any]) -> str:
    body = canonical_json(world)
    return canonical_json({
        "format": FORMAT, "robot": robot, "version": last.version, "event": event_digest(last),
        "digest": hashlib.sha256(body.encode("utf-8")).hexdigest(), "world": world,
    })


def decode(position: int, text: str) -> WorldCheckpoint:
    """The checkpoint a row holds; CheckpointError if it is not well-formed or its digest fails."""
    where = f"world checkpoint at position {position}"
    try:
        data = json.loads(text)
    except (TypeError, ValueError) as exc:
        raise CheckpointError(f"{where}: not JSON ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"{where}: not a format-{FORMAT} checkpoint")
    world, robot, version, event = (data.get(k) for k in ("world", "robot", "version", "event"))
    if not (isinstance(world, dict) and isinstance(robot, str) and isinstance(version, int)
            and isinstance(event, str)):
        raise CheckpointError(f"{where}: missing or mistyped fields")
    digest = hashlib.sha256(canonical_json(world).encode("utf-8")).hexdigest()
    if digest != data.get("digest"):
        raise CheckpointError(f"{where}: digest mismatch (the row was changed or damaged)")
    return WorldCheckpoint(position, robot, version, event, world)


def latest(store: EventStore, session: str) -> tuple[WorldCheckpoint, list[StoredEvent]] | None:
    """The session's latest world checkpoint and the stored events after it, or None.

    CheckpointError when the row is damaged or taken after another history than the stored one.
    """
    row = store.nearest_checkpoint(checkpoint_name(session), at=LATEST)
    if row is None:
        return None
    checkpoint = decode(*row)
    events = list(store.read_all(stream=session, after=checkpoint.position - 1))
    check_event(checkpoint, events[0] if events else None)
    return replace(checkpoint, tick=events[0].tick), events[1:]


def check_event(checkpoint: WorldCheckpoint, stored: StoredEvent | None) -> None:
    """CheckpointError unless ``stored`` is the event the checkpoint was taken after."""
    where = f"world checkpoint at position {checkpoint.position}"
    if stored is None or stored.position != checkpoint.position:
        raise CheckpointError(f"{where}: the session has no event at that position")
    if stored.version != checkpoint.version or event_digest(stored) != checkpoint.event:
        raise CheckpointError(f"{where}: taken after another event than the one stored there")


def problems(store: EventStore, session: str) -> list[str]:
    """What is wrong with the session's world checkpoint rows, short of replaying it: damaged
    rows and rows taken after another event than the one stored there (empty when sound)."""
    found = rows(store, session)
    if not found:
        return []
    by_position = {e.position: e for e in store.read_all(stream=session)}
    bad = []
    for position, text in found:
        try:
            check_event(decode(position, text), by_position.get(position))
        except CheckpointError as exc:
            bad.append(str(exc))
    return bad


def rows(store: EventStore, session: str) -> list[tuple[int, str]]:
    """Every world checkpoint row of the session as stored, (position, state), oldest first."""
    found = []
    at = LATEST
    while (row := store.nearest_checkpoint(checkpoint_name(session), at=at)) is not None:
        found.append(row)
        at = row[0] - 1
    return found[::-1]


class Verifier:
    """Compares a session's world checkpoints with the worlds a replay regenerates.

    ``observe(stored, world_state)`` is called by a replay after each stored event, with a
    function giving the regenerated world's checkpoint state; ``problems`` then lists every
    checkpoint row that is damaged, belongs to another history, or differs from its world.
    """

    def __init__(self, store: EventStore, session: str) -> None:
        self.problems: list[str] = []
        self._pending: dict[int, str] = dict(rows(store, session))

    def observe(self, stored: StoredEvent, world_state: Callable[[], dict[str, Any]]) -> None:
        text = self._pending.pop(stored.position, None)
        if text is None:
            return
        try:
            checkpoint = decode(stored.position, text)
            check_event(checkpoint, stored)
        except CheckpointError as exc:
            self.problems.append(str(exc))
            return
        regenerated = world_state()
        if canonical_json(regenerated) != canonical_json(checkpoint.world):
            where = first_difference(checkpoint.world, regenerated) or "/"
            self.problems.append(f"world checkpoint at position {stored.position} differs from "
                                 f"the regenerated world at {where}")

    def finish(self) -> list[str]:
        """The problems found; rows the replay never reached name no event of the session."""
        for position in sorted(self._pending):
            self.problems.append(f"world checkpoint at position {position}: the session has "
                                 "no event at that position")
        self._pending = {}
        return self.problems


@contextmanager
def written_with(store: EventStore, session: str, make: Callable[[StoredEvent], str | None]
                 ) -> Iterator[list[int]]:
    """While inside, every append to ``session`` also stores ``make(last stored event)`` as a
    world checkpoint at that event's position, in the append's own transaction (unless
    ``make`` returns None). The positions written are collected in the list yielded."""
    written: list[int] = []

    def listener(conn: Any, stream: str, stored: list[StoredEvent]) -> None:
        if stream != session or not stored:
            return
        text = make(stored[-1])
        if text is not None:
            store.save_checkpoint(conn, checkpoint_name(session), stored[-1].position, text)
            written.append(stored[-1].position)

    store.listeners.append(listener)
    try:
        yield written
    finally:
        store.listeners.remove(listener)
