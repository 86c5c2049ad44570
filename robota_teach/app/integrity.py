"""``check``: is a database whole? Positions, versions, payloads, projections, checkpoints
and replays.

Every stored event must decode and fit its event type's fields; every teaching session's stored
memory (its projection row, each of its checkpoints) must equal a fold of its events from
scratch, and the session is replayed in a fresh simulator (``app.replay``): its events, memory
and world checkpoints must be exactly what re-executing its commands gives. Damaged rows are
reported, never raised: a damaged checkpoint or projection row is only a cache, and ``rebuild``
writes it anew.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from robota_teach.app.database import projections_of
from robota_teach.app.projections import projection_name
from robota_teach.app.replay import replay
from robota_teach.core.errors import DATA_ERRORS, InvalidEventError, ValidationError
from robota_teach.core.events import StoredEvent, canonical_json, decode, registered_types, upcast
from robota_teach.core.projection import FoldAdapter, first_difference, fold_tail
from robota_teach.core.retraction import check_stream
from robota_teach.core.validation import check_payload
from robota_teach.storage.store import EventStore, SessionInfo

Progress = Callable[[str, int, int], None]
REBUILD = " (rebuild)"  # replaced by the rebuild command of the session in the report


@dataclass
class CheckReport:
    events: int = 0
    sessions: int = 0
    projections: int = 0
    checkpoints: int = 0
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def to_dict(self) -> dict[str, object]:
        return {"ok": self.ok, "events": self.events, "sessions": self.sessions,
                "projections_checked": self.projections, "checkpoints_checked": self.checkpoints,
                "problems": self.problems}


def check_database(store: EventStore, progress: Progress | None = None) -> CheckReport:
    report = CheckReport()
    _check_log(store, report)
    sessions = store.list_sessions()
    report.sessions = len(sessions)
    memory = projections_of(store)
    for n, info in enumerate(sessions, start=1):
        if progress is not None:
            progress("projections", n, len(sessions))
        adapter = memory.adapter(info.robot) if info.kind == "teaching" else None
        if adapter is None:
            continue
        report.projections += 1
        problems = _check_memory(store, adapter, info, report)
        report.problems += [f"session {info.name!r}: {p}".replace(
            REBUILD, f" (`robota-teach rebuild {info.name}` writes it anew)") for p in problems]
    return report


def _check_log(store: EventStore, report: CheckReport) -> None:
    """Positions contiguous from 1, versions contiguous per stream, every payload fits."""
    versions: dict[str, int] = {}
    expected_position = 1
    known = {s.name for s in store.list_sessions()}
    for raw in store.iter_raw():
        report.events += 1
        position, stream, version, event_type, schema_version, payload = raw
        if position != expected_position:
            report.problems.append(f"position {position} follows {expected_position - 1}")
        expected_position = position + 1
        if version != versions.get(stream, 0) + 1:
            report.problems.append(
                f"position {position}: stream {stream!r} version {version} follows "
                f"{versions.get(stream, 0)}"
            )
        versions[stream] = version
        problem = payload_problem(event_type, schema_version, payload)
        if problem:
            report.problems.append(f"position {position}: {problem}")
    for stream in sorted(set(versions) - known):
        report.problems.append(f"stream {stream!r} has events but no session record")


def payload_problem(event_type: str, schema_version: int, payload: str) -> str | None:
    """Why a stored payload does not decode or does not fit its event type (None if it does)."""
    try:
        decode(event_type, schema_version, payload)
        cls = registered_types()[event_type]
        _, current = upcast(event_type, schema_version, json.loads(payload))
        check_payload(cls, current)
    except InvalidEventError as exc:
        return str(exc)
    except DATA_ERRORS as exc:
        return f"payload of {event_type!r} cannot be read: {exc}"
    return None


def _check_memory(store: EventStore, adapter: FoldAdapter,
                  info: SessionInfo, report: CheckReport) -> list[str]:
    try:
        events = list(store.read_all(stream=info.name))
    except DATA_ERRORS as exc:
        return [f"its memory cannot be checked: an event does not decode ({exc})"]
    name = projection_name(info.name)
    problems = _retraction_problems(events)
    problems += _check_checkpoints(store, adapter, name, events, report)
    row = store.load_projection(name)
    if row is not None:
        problems += _projection_row_problems(row, {p for p, _ in store.checkpoints(name)})
    if problems:
        return problems
    return _replayed(store, info.name)


def _retraction_problems(events: list[StoredEvent]) -> list[str]:
    """Its retractions and restores must be ones an import would take (see ``check_stream``)."""
    position = {e.version: e.position for e in events}
    try:
        check_stream([(e.version, e.event) for e in events],
                     lambda v: f"position {position[v]} (version {v})", stored=True)
    except ValidationError as exc:
        return [str(exc)]
    return []


def _replayed(store: EventStore, session: str) -> list[str]:
    """A teaching session against a rebuild of its memory and a full re-simulating replay:
    the regenerated events and world checkpoints must equal the stored ones exactly."""
    try:
        report = replay(store, session, verify=True)
    except DATA_ERRORS as exc:
        return [f"cannot be replayed: {exc}"]
    memory = [report.memory + REBUILD] if report.memory else []
    return memory + [p for p in (report.divergence, report.world) if p]


def _projection_row_problems(row: tuple[int, str], checkpoints: set[int]) -> list[str]:
    try:
        checkpoint = json.loads(row[1])["checkpoint"]
        if checkpoint is not None and (checkpoint.__class__ is not int
                                       or checkpoint not in checkpoints):
            return [f"its projection row names checkpoint {json.dumps(checkpoint)}, which does "
                    "not exist" + REBUILD]
    except DATA_ERRORS as exc:
        return [f"its projection row is damaged ({type(exc).__name__}: {exc})" + REBUILD]
    return []


def _check_checkpoints(store: EventStore, adapter: FoldAdapter, name: str,
                       events: list[StoredEvent], report: CheckReport) -> list[str]:
    """Each checkpoint must read back and equal the fold of the events up to its position."""
    problems = []
    state: Any = adapter.start()
    seen: list[StoredEvent] = []
    for position, text in store.checkpoints(name):
        report.checkpoints += 1
        tail = [e for e in events[len(seen):] if e.position <= position]
        state = fold_tail(adapter, state, seen, tail)
        seen += tail
        try:
            saved = json.loads(text)
            adapter.load(saved["state"])
            stored_state, count = saved["state"], saved["events"]
        except DATA_ERRORS as exc:
            problems.append(f"checkpoint at position {position} is damaged "
                            f"({type(exc).__name__}: {exc})" + REBUILD)
            continue
        fresh = json.loads(canonical_json(adapter.dump(state)))
        where = first_difference(stored_state, fresh)
        if where is not None:
            problems.append(f"checkpoint at position {position} differs from a rebuild at "
                            f"{where}" + REBUILD)
        elif count != len(seen):
            problems.append(f"checkpoint at position {position} counts {count} events, the "
                            f"session has {len(seen)} up to there" + REBUILD)
    return problems
