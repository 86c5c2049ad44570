"""A wheeled session's step rows: every radio word, sensor change and motor act, with both poses.

One row per event the two robots' detectors and radios produced (``LearnerSensed``,
``LearnerActed``, ``TeacherSensed``, ``TeacherActed``, ``RadioSent``), in stored order. The
robots' poses are not stored (they follow from the acts): the session is re-simulated, as
``replay --verify`` does, and each row carries where both robots were at the end of its tick.
A session that does not re-simulate to its stored events is refused. Retracted events and the
retraction bookkeeping are left out unless asked for (the poses come from every act: retracting
a word edits the learner's memory, not what the robots did).

CSV, Parquet and MCAP take these rows; LeRobot datasets are refused (a wheeled session has no
fixed-rate observation and action frames). One tick is 100 ms.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from robota_teach.app.wheeled_eval import resimulate
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent, encode
from robota_teach.core.retraction import BOOKKEEPING_TYPES
from robota_teach.core.wheeled.events import (
    LearnerActed,
    LearnerSensed,
    RadioSent,
    TeacherActed,
    TeacherSensed,
)
from robota_teach.core.wheeled.units import TICK_MS
from robota_teach.sim.wheeled.world import Sample, WheeledWorld
from robota_teach.storage.store import EventStore, SessionInfo
from robota_teach.storage.transfer import retractions_of

ROBOT = "wheeled"
COLUMNS = ("session", "kind", "step", "tick", "position", "robot", "unit", "value", "word",
           "bits", "fault", "learner_x", "learner_y", "learner_heading", "teacher_x",
           "teacher_y", "teacher_heading")
POSES = COLUMNS[11:]
_KINDS: dict[type, tuple[str, str]] = {
    LearnerSensed: ("sensor", "learner"), LearnerActed: ("motor", "learner"),
    TeacherSensed: ("sensor", "teacher"), TeacherActed: ("motor", "teacher"),
}
_INTS = ("step", "tick", "position", "value")
_FLOATS = POSES
TICK_NS = TICK_MS * 1_000_000
BATCH_ROWS = 4096


def performed(store: EventStore, info: SessionInfo, stream: list[StoredEvent]) -> WheeledWorld:
    """The session's world performed again, with both robots' poses at every tick."""
    if info.kind == "run":
        from robota_teach.app.wheeled_runs import performed_run

        world = performed_run(store, info)
    else:
        world = resimulate(stream)
    if [(encode(e.event), e.tick) for e in world.log] != \
            [(encode(s.event), s.tick) for s in stream]:
        raise ValidationError(f"session {info.name!r} does not re-simulate to its stored "
                              "events (see `replay --verify`); its poses cannot be exported")
    return world


def step_rows(store: EventStore, session: str, include_retracted: bool = False
              ) -> Iterator[dict[str, Any]]:
    """The session's step rows, each a dict of column -> value (``COLUMNS``)."""
    info = store.get_session(session)
    stream = store.read_stream(session)
    poses = {s.tick: s for s in performed(store, info, stream).samples}
    retractions = None if include_retracted else retractions_of(store, session)
    step = 0
    for stored in stream:
        if retractions is not None and (stored.event_type in BOOKKEEPING_TYPES
                                        or retractions.covers(stored)):
            continue
        row = _row(stored, poses.get(stored.tick))
        if row is not None:
            yield {"session": session, "step": step, **row}
            step += 1


def step_batches(store: EventStore, session: str, include_retracted: bool = False,
                 size: int = BATCH_ROWS) -> Iterator[dict[str, list[Any]]]:
    """The step rows ``size`` at a time, as columns (``COLUMNS``)."""
    rows = step_rows(store, session, include_retracted)
    while batch := list(itertools.islice(rows, size)):
        yield {c: [r[c] for r in batch] for c in COLUMNS}


def _row(stored: StoredEvent, at: Sample | None) -> dict[str, Any] | None:
    event = stored.event
    if isinstance(event, RadioSent):
        kind, robot = "radio", event.sender
        fields: dict[str, Any] = {"unit": f"radio:{event.word}", "value": 1, "word": event.word,
                                  "bits": event.bits, "fault": event.fault}
    elif type(event) in _KINDS:
        kind, robot = _KINDS[type(event)]
        fields = {"unit": event.unit, "value": int(event.value),  # type: ignore[attr-defined]
                  "word": None, "bits": None, "fault": None}
    else:
        return None
    pose: dict[str, float | None] = dict.fromkeys(POSES)
    if at is not None:
        for who, p in (("learner", at.learner), ("teacher", at.teacher)):
            pose.update({f"{who}_x": round(p.x, 2), f"{who}_y": round(p.y, 2),
                         f"{who}_heading": round(p.heading, 5)})
    return {"kind": kind, "tick": stored.tick, "position": stored.position, "robot": robot,
            **fields, **pose}


def export(store: EventStore, session: str, fmt: str, out: Path, include_retracted: bool
           ) -> dict[str, Any]:
    """Write a wheeled session's step rows as ``fmt`` (csv, parquet or mcap)."""
    if fmt == "lerobot":
        raise ValidationError(f"session {session!r} is a wheeled session: LeRobot datasets need "
                              "fixed-rate frames; export it as csv, parquet, mcap or jsonl")
    writers = {"csv": _csv, "parquet": _parquet, "mcap": _mcap}
    return writers[fmt](step_rows(store, session, include_retracted), out)


def _csv(rows: Iterator[dict[str, Any]], out: Path) -> dict[str, Any]:
    """CSV with a header of column names; an empty field is a missing value."""
    count = 0
    with open(out, "w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(COLUMNS)
        for row in rows:
            writer.writerow([row[c] for c in COLUMNS])
            count += 1
    return {"rows": count}


def _parquet(rows: Iterator[dict[str, Any]], out: Path) -> dict[str, Any]:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise ValidationError("this format needs pyarrow: pip install 'robota-teach[export]'"
                              ) from None
    schema = pa.schema([pa.field(c, pa.int64() if c in _INTS else pa.float64()
                                 if c in _FLOATS else pa.string()) for c in COLUMNS],
                       metadata={"robota_teach.robot": ROBOT})
    count = 0
    with pq.ParquetWriter(str(out), schema) as writer:
        while batch := list(itertools.islice(rows, BATCH_ROWS)):
            writer.write_batch(pa.RecordBatch.from_pydict(
                {c: [r[c] for r in batch] for c in COLUMNS}, schema=schema))
            count += len(batch)
    return {"rows": count}


_TIME = {"type": "object", "properties": {"sec": {"type": "integer"},
                                          "nsec": {"type": "integer"}}}
_NUMBER = {"type": "number"}
_POINT = {"type": "object", "properties": {k: _NUMBER for k in ("x", "y", "z")}}
_QUATERNION = {"type": "object", "properties": {k: _NUMBER for k in ("x", "y", "z", "w")}}
SCHEMAS = {
    "robota_teach.WheeledStep": {"title": "robota_teach.WheeledStep", "type": "object",
                                 "properties": {"timestamp": _TIME, **{
                                     c: {"type": ["integer", "null"]} if c in _INTS
                                     else {"type": ["number", "null"]} if c in _FLOATS
                                     else {"type": ["string", "null"]} for c in COLUMNS}}},
    "foxglove.PoseInFrame": {"title": "foxglove.PoseInFrame", "type": "object", "properties": {
        "timestamp": _TIME, "frame_id": {"type": "string"}, "pose": {
            "type": "object", "properties": {"position": _POINT, "orientation": _QUATERNION}}}},
}
CHANNELS = {"/wheeled/steps": "robota_teach.WheeledStep",
            "/wheeled/learner/pose": "foxglove.PoseInFrame",
            "/wheeled/teacher/pose": "foxglove.PoseInFrame"}


def _mcap(rows: Iterator[dict[str, Any]], out: Path) -> dict[str, Any]:
    """An MCAP log for Foxglove: each step on ``/wheeled/steps``, and each robot's pose (in
    metres, frame ``arena``) on its own channel once for every tick with steps."""
    try:
        from mcap.writer import Writer
    except ImportError:
        raise ValidationError("MCAP export needs mcap: pip install 'robota-teach[export]'"
                              ) from None
    counts = dict.fromkeys(CHANNELS, 0)
    with open(out, "wb") as handle:
        writer = Writer(handle)
        writer.start(profile="", library="robota-teach")
        ids = {name: writer.register_schema(name, "jsonschema",
                                            json.dumps(s, sort_keys=True).encode())
               for name, s in SCHEMAS.items()}
        channels = {t: writer.register_channel(t, "json", ids[s]) for t, s in CHANNELS.items()}

        def put(topic: str, tick: int, message: dict[str, Any]) -> None:
            ns = tick * TICK_NS
            data = json.dumps(message, separators=(",", ":"), sort_keys=True).encode()
            writer.add_message(channels[topic], ns, data, ns, counts[topic])
            counts[topic] += 1

        last_pose = -1
        for row in rows:
            stamp = {"sec": row["tick"] * TICK_NS // 1_000_000_000,
                     "nsec": row["tick"] * TICK_NS % 1_000_000_000}
            put("/wheeled/steps", row["tick"], {"timestamp": stamp, **row})
            if row["learner_x"] is not None and row["tick"] != last_pose:
                last_pose = row["tick"]
                for who in ("learner", "teacher"):
                    put(f"/wheeled/{who}/pose", row["tick"], _pose(row, who, stamp))
        writer.finish()
    return {"rows": counts["/wheeled/steps"], "messages": counts}


def _pose(row: dict[str, Any], who: str, stamp: dict[str, int]) -> dict[str, Any]:
    half = row[f"{who}_heading"] / 2.0
    return {"timestamp": stamp, "frame_id": "arena", "pose": {
        "position": {"x": row[f"{who}_x"] / 100.0, "y": row[f"{who}_y"] / 100.0, "z": 0.0},
        "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)}}}
