"""Export a session to JSON Lines and import it back, byte-for-byte.

The first line is a header naming the format and its version and describing the session; every
other line is one stored event exactly as stored (type, schema version, payload, tick, wall-clock
time).

Import reads the whole file and checks every line before anything is stored: the header, each
envelope field, each payload field against its event's dataclass (see
:mod:`robota_teach.core.validation`), which events a stream of that robot and kind may hold,
that the header describes the session its first event starts, and every retraction and restore
(:func:`~robota_teach.core.retraction.check_stream`). The first problem is reported as one error
naming the line and the field. Then the session and its events are stored in one transaction,
or nothing is.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import json
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from robota_teach.core.errors import InvalidEventError, ValidationError
from robota_teach.core.events import (
    DomainEvent,
    StoredEvent,
    canonical_json,
    encode,
    from_payload,
    registered_types,
    upcast,
)
from robota_teach.core.retraction import BOOKKEEPING_TYPES, Retractions, check_stream
from robota_teach.core.session import SessionStarted
from robota_teach.core.validation import check_payload
from robota_teach.core.wording import count as count_of
from robota_teach.storage.store import EventStore, RawEvent, SessionInfo

FORMAT_NAME = "robota-teach-export"
FORMAT_VERSION = 1
HEADER_KEYS = {"format", "format_version", "session", "events"}
SESSION_KEYS = {"name", "robot", "seed", "kind", "parent", "created_at", "settings"}
EVENT_KEYS = {"version", "type", "schema_version", "payload", "tick", "recorded_at"}
MAX_TIMESTAMP_LENGTH = 40
"""Longest wall-clock timestamp (the width of the database column)."""
MAX_INT32 = 2**31 - 1
INT64_MAX = 2**63 - 1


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


@dataclass(frozen=True)
class ExportedEvent:
    """One event line of an export, checked: its line number and content."""

    line: int
    raw: RawEvent
    event: DomainEvent


@dataclass(frozen=True)
class SessionExport:
    """A whole export file, every line checked."""

    source: str
    info: SessionInfo
    events: list[ExportedEvent]

    def placed(self, head: int) -> list[tuple[RawEvent, StoredEvent]]:
        """The events as they will be stored after position ``head`` (at ``head + version``)."""
        return [(item.raw, StoredEvent(head + item.raw.version, self.info.name,
                                       item.raw.version, item.raw.event_type,
                                       item.raw.schema_version, item.raw.tick,
                                       item.raw.recorded_at, item.event))
                for item in self.events]


def read_export(lines: Iterable[str], source: str = "file") -> SessionExport:
    """Parse and check a whole export; raises ValidationError naming the line and field."""
    numbered = [(n, line) for n, line in enumerate(lines, start=1) if line.strip()]
    if not numbered:
        raise ValidationError(f"{source} is empty")
    header_line, header_text = numbered[0]
    info, expected_count, version = _parse_header(header_text, header_line, source)
    events = [_parse_event(text, n, source, version) for n, text in numbered[1:]]
    _check_stream(events, info, expected_count, source)
    return SessionExport(source, info, events)


def store_export(store: EventStore, export: SessionExport) -> SessionInfo:
    """Store a checked export: its session and events in one transaction, or nothing."""
    with store.transaction() as conn:
        store.insert_session(conn, export.info)
        placed = export.placed(store.head_position_in(conn))
        store.append_in(conn, export.info.name, [raw for raw, _ in placed], expected_version=0,
                        events=[stored.event for _, stored in placed])
    return export.info


def import_lines(store: EventStore, lines: Iterable[str], source: str = "file") -> SessionInfo:
    """Check a whole export, then store its session and events in one transaction."""
    return store_export(store, read_export(lines, source))


# ---- parsing ----------------------------------------------------------------------------------

def _reject_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


def _finite_float(text: str) -> float:
    value = float(text)
    if value - value != 0.0:
        raise ValueError(f"{text} does not fit in a 64-bit floating-point number")
    return value


def load_json(line: str, where: str) -> Any:
    """One JSON value, strictly: no NaN or Infinity, no number beyond a double, bounded depth."""
    try:
        return json.loads(line, parse_constant=_reject_constant, parse_float=_finite_float)
    except RecursionError:
        raise ValidationError(f"{where}: JSON nested too deeply") from None
    except ValueError as exc:
        detail = str(exc) if not isinstance(exc, json.JSONDecodeError) else exc.msg
        raise ValidationError(f"{where}: not valid JSON ({detail})") from None


def _load_object(line: str, where: str) -> dict[str, Any]:
    value = load_json(line, where)
    if not isinstance(value, dict):
        raise ValidationError(f"{where}: expected a JSON object")
    return value


def _keys(item: dict[str, Any], required: set[str], optional: set[str], where: str,
          prefix: str = "") -> None:
    missing = required - item.keys()
    if missing:
        raise ValidationError(f"{where}: missing field {prefix + sorted(missing)[0]!r}")
    extra = item.keys() - required - optional
    if extra:
        raise ValidationError(f"{where}: unknown field {prefix + sorted(extra)[0]!r}")


def _whole(value: Any, low: int, high: int, where: str, name: str) -> int:
    if value.__class__ is not int:
        shown = json.dumps(value)[:40]
        raise ValidationError(f"{where}: field {name!r} must be a whole number, got {shown}")
    if not low <= value <= high:
        raise ValidationError(f"{where}: field {name!r} must be from {low} to {high}, "
                              f"got {value}")
    return int(value)


def _timestamp(value: Any, where: str, name: str) -> str:
    ok = isinstance(value, str) and len(value) <= MAX_TIMESTAMP_LENGTH
    if ok:
        try:
            ok = dt.datetime.fromisoformat(value).tzinfo is not None
        except ValueError:
            ok = False
    if not ok:
        shown = json.dumps(value)[:40] if len(repr(value)) < 200 else "a long value"
        raise ValidationError(f"{where}: field {name!r} must be an ISO 8601 date and time with "
                              f"a time zone (at most {MAX_TIMESTAMP_LENGTH} characters), got "
                              f"{shown}")
    assert isinstance(value, str)
    return value


def _parse_header(line: str, lineno: int, source: str) -> tuple[SessionInfo, int, int]:
    where = f"{source} line {lineno}"
    header = _load_object(line, where)
    if header.get("format") != FORMAT_NAME:
        raise ValidationError(f"{source} is not a robota-teach export (no format header)")
    if header.get("left_out"):
        raise ValidationError(
            f"{source} leaves out {count_of(header['left_out'], 'retracted event')}, so it "
            "cannot become a session; export it with --include-retracted to copy the whole session"
        )
    version = header.get("format_version")
    if version.__class__ is not int or not 1 <= version <= FORMAT_VERSION:
        shown = json.dumps(version)[:40]
        raise ValidationError(
            f"{source} has export format version {shown}; this robota-teach reads versions 1 "
            f"to {FORMAT_VERSION}"
        )
    _keys(header, HEADER_KEYS, {"left_out"}, where)
    count = _whole(header["events"], 1, MAX_INT32, where, "events")
    session = header["session"]
    if not isinstance(session, dict):
        raise ValidationError(f"{where}: field 'session' must be a JSON object")
    _keys(session, SESSION_KEYS, set(), where, "session.")
    started = {k: session[k] for k in SESSION_KEYS - {"created_at"}}
    try:
        check_payload(SessionStarted, started)
    except InvalidEventError as exc:
        raise ValidationError(
            f"{where}: {str(exc).replace(repr('SessionStarted'), 'session', 1)}"
            .replace("field '", "field 'session.")
        ) from None
    created = _timestamp(session["created_at"], where, "session.created_at")
    info = SessionInfo(session["name"], session["robot"], session["seed"], session["kind"],
                       session["parent"], created, session["settings"])
    return info, count, int(version)


def _parse_event(line: str, lineno: int, source: str, format_version: int) -> ExportedEvent:
    where = f"{source} line {lineno}"
    item = _load_object(line, where)
    _keys(item, EVENT_KEYS, set(), where)
    version = _whole(item["version"], 1, MAX_INT32, where, "version")
    name = item["type"]
    cls = registered_types().get(name) if isinstance(name, str) else None
    if cls is None:
        shown = json.dumps(name)[:60]
        raise ValidationError(f"{where}: field 'type': unknown event type {shown}")
    schema_version = _whole(item["schema_version"], 1, cls.schema_version, where,
                            "schema_version")
    tick = _whole(item["tick"], 0, INT64_MAX, where, "tick")
    recorded_at = _timestamp(item["recorded_at"], where, "recorded_at")
    payload = item["payload"]
    if not isinstance(payload, dict):
        raise ValidationError(f"{where}: field 'payload' must be a JSON object")
    try:
        text = canonical_json(payload)
        _, current = upcast(name, schema_version, json.loads(text))
        check_payload(cls, current)
        event = from_payload(name, cls.schema_version, current)
    except InvalidEventError as exc:
        message = str(exc).replace("field '", "field 'payload.")
        raise ValidationError(f"{where}: {message}") from None
    except (KeyError, TypeError, ValueError) as exc:  # an upcaster refusing an old payload
        raise ValidationError(f"{where}: payload of {name!r} version {schema_version} cannot "
                              f"be read: {exc}") from None
    raw = RawEvent(version, name, schema_version, text, tick, recorded_at)
    return ExportedEvent(lineno, raw, event)


def _check_stream(events: Sequence[ExportedEvent], info: SessionInfo, count: int,
                  source: str) -> None:
    if len(events) != count:
        raise ValidationError(f"{source}: header announces {count} events, found {len(events)}")
    _check_start(events[0], info, source)
    for n, item in enumerate(events, start=1):
        where = f"{source} line {item.line}"
        if item.raw.version != n:
            raise ValidationError(f"{where}: stream version {item.raw.version}, expected {n}")
        _check_belongs(item, info, where, first=n == 1)
    line_of = {item.raw.version: item.line for item in events}
    check_stream([(item.raw.version, item.event) for item in events
                  if item.raw.event_type in BOOKKEEPING_TYPES],
                 where=lambda version: f"{source} line {line_of[version]}")


def _check_start(first: ExportedEvent, info: SessionInfo, source: str) -> None:
    """The first event starts the very session the header describes."""
    started = first.event
    where = f"{source} line {first.line}"
    if not isinstance(started, SessionStarted):
        raise ValidationError(f"{where}: the first event must be SessionStarted")
    header = SessionStarted(info.name, info.robot, info.seed, info.kind, info.parent,
                            info.settings)
    if encode(started) != encode(header):
        field = next(f.name for f in dataclasses.fields(SessionStarted)
                     if getattr(started, f.name) != getattr(header, f.name))
        raise ValidationError(
            f"{where}: field 'payload.{field}' does not match the header's session.{field}: "
            "the file describes another session than it holds"
        )


def _check_belongs(item: ExportedEvent, info: SessionInfo, where: str, first: bool) -> None:
    event = item.event
    if not first and isinstance(event, SessionStarted):
        raise ValidationError(f"{where}: a second SessionStarted: a stream starts one session "
                              "only")
    cls = type(event)
    if cls.robots is not None and info.robot not in cls.robots:
        raise ValidationError(f"{where}: a {info.robot} session cannot hold {cls.event_type} "
                              f"(an event of {', '.join(cls.robots)} sessions)")
    if cls.kinds is not None and info.kind not in cls.kinds:
        kind = "recorded run" if info.kind == "run" else f"{info.kind} session"
        raise ValidationError(f"{where}: a {kind} cannot hold {cls.event_type}")
