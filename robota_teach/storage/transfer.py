"""Export a session to JSON Lines and import it back, byte-for-byte.

The first line is a header naming the format and its version and describing the session; every
other line is one stored event exactly as stored (type, schema version, payload, tick, wall-clock
time). Import is all or nothing and refuses a session that already exists.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from typing import Any

from robota_teach.core.errors import InvalidEventError, ValidationError
from robota_teach.core.events import StoredEvent, canonical_json, decode
from robota_teach.core.retraction import BOOKKEEPING_TYPES, Retractions, check_stream
from robota_teach.core.session import ROBOT_KINDS, SessionStarted
from robota_teach.storage.store import EventStore, RawEvent, SessionInfo

FORMAT_NAME = "robota-teach-export"
FORMAT_VERSION = 1
EVENT_KEYS = {"version", "type", "schema_version", "payload", "tick", "recorded_at"}


def export_lines(store: EventStore, session: str, include_retracted: bool = True
                 ) -> Iterator[str]:
    """The lines (without newlines) of a session's export file, streamed from the store.

    With ``include_retracted`` (a copy to import elsewhere) every event, as stored. Without, the
    events the memory is folded from: retracted events and the retractions themselves are left
    out, their count is in the header (``left_out``), and ``import`` refuses the file, since a
    session cannot go on from a log with holes in it. (Two streaming passes: one counts.)
    """
    info = store.get_session(session)
    total = store.stream_version(session)
    header: dict[str, Any] = {"format": FORMAT_NAME, "format_version": FORMAT_VERSION,
                              "session": info.to_dict()}
    retractions = None if include_retracted else retractions_of(store, session)
    kept = total
    if retractions is not None:
        kept = sum(1 for row in store.iter_stream_raw(session) if _kept(retractions, row))
        if kept < total:
            header["left_out"] = total - kept
    yield canonical_json({**header, "events": kept})
    for row in store.iter_stream_raw(session):
        if retractions is not None and not _kept(retractions, row):
            continue
        _, version, etype, schema_version, payload, tick, at = row
        yield canonical_json(
            {"version": version, "type": etype, "schema_version": schema_version,
             "payload": json.loads(payload), "tick": tick, "recorded_at": at}
        )


def retractions_of(store: EventStore, session: str) -> Retractions:
    """The retractions in force in ``session``, read from its bookkeeping events alone."""
    marks = [e for name in sorted(BOOKKEEPING_TYPES)
             for e in store.read_all(stream=session, event_type=name)]
    return Retractions.of(sorted(marks, key=lambda e: e.position))


def _kept(retractions: Retractions, row: tuple[Any, ...]) -> bool:
    position, version, etype = row[0], row[1], row[2]
    if etype in BOOKKEEPING_TYPES:
        return False
    return not retractions.covers(StoredEvent(position, "", version, etype, 0, 0, "", None))  # type: ignore[arg-type]


def import_lines(store: EventStore, lines: Iterable[str], source: str = "file") -> SessionInfo:
    """Validate a whole export, then store its session and events in one transaction."""
    numbered = [(n, line) for n, line in enumerate(lines, start=1) if line.strip()]
    if not numbered:
        raise ValidationError(f"{source} is empty")
    info, expected_count = _parse_header(numbered[0][1], source)
    raws = [_parse_event(line, n, source) for n, line in numbered[1:]]
    _check_events(raws, info, expected_count, source)
    with store.transaction() as conn:
        store.insert_session(conn, info)
        store.append_in(conn, info.name, raws, expected_version=0)
    return info


def _load(line: str, lineno: int, source: str) -> dict[str, Any]:
    try:
        value = json.loads(line)
    except ValueError:
        raise ValidationError(f"{source} line {lineno}: not valid JSON") from None
    if not isinstance(value, dict):
        raise ValidationError(f"{source} line {lineno}: expected a JSON object")
    return value


def _parse_header(line: str, source: str) -> tuple[SessionInfo, int]:
    header = _load(line, 1, source)
    if header.get("format") != FORMAT_NAME:
        raise ValidationError(f"{source} is not a robota-teach export (no format header)")
    if header.get("left_out"):
        raise ValidationError(
            f"{source} leaves out {header['left_out']} retracted event(s), so it cannot become a "
            "session; export it with --include-retracted to copy the whole session"
        )
    version = header.get("format_version")
    if not isinstance(version, int) or version > FORMAT_VERSION:
        raise ValidationError(
            f"{source} has export format version {version!r}; this robota-teach reads "
            f"version {FORMAT_VERSION}"
        )
    s = header.get("session")
    try:
        assert isinstance(s, dict)
        info = SessionInfo(
            str(s["name"]), str(s["robot"]), int(s["seed"]), str(s["kind"]),
            None if s["parent"] is None else str(s["parent"]), str(s["created_at"]),
            dict(s["settings"]),
        )
        count = int(header["events"])
    except (AssertionError, KeyError, TypeError, ValueError):
        raise ValidationError(f"{source} line 1: malformed session header") from None
    if info.robot not in ROBOT_KINDS:
        raise ValidationError(f"{source} line 1: unknown robot {info.robot!r}")
    return info, count


def _parse_event(line: str, lineno: int, source: str) -> RawEvent:
    item = _load(line, lineno, source)
    missing = EVENT_KEYS - item.keys()
    if missing:
        raise ValidationError(f"{source} line {lineno}: missing field {sorted(missing)[0]!r}")
    try:
        raw = RawEvent(
            int(item["version"]), str(item["type"]), int(item["schema_version"]),
            canonical_json(item["payload"]), int(item["tick"]), str(item["recorded_at"]),
        )
        decode(raw.event_type, raw.schema_version, raw.payload)
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"{source} line {lineno}: {exc}") from None
    except InvalidEventError as exc:
        raise ValidationError(f"{source} line {lineno}: {exc}") from None
    return raw


def _check_events(raws: list[RawEvent], info: SessionInfo, count: int, source: str) -> None:
    if len(raws) != count:
        raise ValidationError(f"{source}: header announces {count} events, found {len(raws)}")
    for n, raw in enumerate(raws, start=1):
        if raw.version != n:
            raise ValidationError(
                f"{source} line {n + 1}: stream version {raw.version}, expected {n}"
            )
    first = decode(raws[0].event_type, raws[0].schema_version, raws[0].payload) if raws else None
    if not isinstance(first, SessionStarted) or first.name != info.name:
        raise ValidationError(f"{source}: the first event must start session {info.name!r}")
    bookkeeping = [(raw.version, decode(raw.event_type, raw.schema_version, raw.payload))
                   for raw in raws if raw.event_type in BOOKKEEPING_TYPES]
    check_stream(bookkeeping, where=lambda version: f"{source} line {version + 1}")
