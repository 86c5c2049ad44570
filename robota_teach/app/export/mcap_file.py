"""A session as an MCAP log (the ``mcap`` package, the ``export`` extra), for Foxglove.

Messages are JSON with JSON-schema schemas, the encoding Foxglove reads without plugins, and
are timestamped by tick (one tick is 50 ms of robot time). Channels:

- ``/khepera/state`` (``robota_teach.KheperaState``): the named state features of every step;
- ``/khepera/primitive`` (``robota_teach.Primitive``): the action of every step and the
  competence that chose it;
- ``/khepera/pose`` (``foxglove.PoseInFrame``): where the robot was, in metres, in frame
  ``arena`` (only where the session recorded it: runs);
- ``/robota/drama`` (``robota_teach.UnitActivity``): every unit change, replay and retrieval;
- ``/teaching/events`` (``robota_teach.TeachingEvent``): every stored event (trajectory chunks
  aside: their steps are the messages above), with its position and payload.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from robota_teach.app.export.rows import KHEPERA_FEATURES, ROBOTA_LEAD, RowBuilder, records
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore

TICK_NS = 50_000_000
_TIME = {"type": "object", "title": "time", "properties": {
    "sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0}}}
_NUMBER = {"type": "number"}
_STEP = {"timestamp": _TIME, "session": {"type": "string"}, "episode": {"type": ["integer",
         "null"]}, "step": {"type": "integer"}, "position": {"type": "integer"}}


def _schema(title: str, properties: dict[str, Any]) -> bytes:
    return json.dumps({"title": title, "type": "object", "properties": properties},
                      sort_keys=True).encode()


SCHEMAS: dict[str, bytes] = {
    "robota_teach.KheperaState": _schema("robota_teach.KheperaState", {
        **_STEP, **{name: _NUMBER for name in KHEPERA_FEATURES}}),
    "robota_teach.Primitive": _schema("robota_teach.Primitive", {
        **_STEP, "kind": {"type": "string"}, "competence": {"type": "string"},
        "primitive": {"type": "string"}, "collided": {"type": ["boolean", "null"]}}),
    "foxglove.PoseInFrame": _schema("foxglove.PoseInFrame", {
        "timestamp": _TIME, "frame_id": {"type": "string"},
        "pose": {"type": "object", "properties": {
            "position": {"type": "object", "properties": {"x": _NUMBER, "y": _NUMBER,
                                                          "z": _NUMBER}},
            "orientation": {"type": "object", "properties": {"x": _NUMBER, "y": _NUMBER,
                                                             "z": _NUMBER, "w": _NUMBER}}}}}),
    "robota_teach.UnitActivity": _schema("robota_teach.UnitActivity", {
        **_STEP, "kind": {"type": "string"}, "unit": {"type": "string"},
        "value": {"type": "integer"}, "active": {"type": "array", "items": {"type": "string"}}}),
    "robota_teach.TeachingEvent": _schema("robota_teach.TeachingEvent", {
        "timestamp": _TIME, "session": {"type": "string"}, "position": {"type": "integer"},
        "version": {"type": "integer"}, "tick": {"type": "integer"}, "type": {"type": "string"},
        "payload": {"type": "object"}}),
}
CHANNELS = {"/khepera/state": "robota_teach.KheperaState",
            "/khepera/primitive": "robota_teach.Primitive",
            "/khepera/pose": "foxglove.PoseInFrame",
            "/robota/drama": "robota_teach.UnitActivity",
            "/teaching/events": "robota_teach.TeachingEvent"}


def _time(tick: int) -> dict[str, int]:
    ns = tick * TICK_NS
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _pose(x: float, y: float, heading: float, stamp: dict[str, int]) -> dict[str, Any]:
    half = heading / 2.0
    return {"timestamp": stamp, "frame_id": "arena", "pose": {
        "position": {"x": x / 100.0, "y": y / 100.0, "z": 0.0},
        "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)}}}


class _Log:
    def __init__(self, writer: Any) -> None:
        self.writer = writer
        ids = {name: writer.register_schema(name, "jsonschema", data)
               for name, data in SCHEMAS.items()}
        self.channels = {topic: writer.register_channel(topic, "json", ids[schema])
                         for topic, schema in CHANNELS.items()}
        self.counts = dict.fromkeys(CHANNELS, 0)

    def put(self, topic: str, tick: int, message: dict[str, Any]) -> None:
        data = json.dumps(message, separators=(",", ":"), sort_keys=True).encode()
        ns = tick * TICK_NS
        self.writer.add_message(self.channels[topic], ns, data, ns, self.counts[topic])
        self.counts[topic] += 1


def write_mcap(store: EventStore, session: str, out: Path, include_retracted: bool
               ) -> dict[str, Any]:
    try:
        from mcap.writer import Writer
    except ImportError:
        raise ValidationError("MCAP export needs mcap: pip install 'robota-teach[export]'"
                              ) from None
    info = store.get_session(session)
    builder = RowBuilder(info)
    rows = 0
    with open(out, "wb") as handle:
        writer = Writer(handle)
        writer.start(profile="", library="robota-teach")
        log = _Log(writer)
        for r in records(store, session, include_retracted):
            if r.event_type != "TrajectoryRecorded" and not r.retracted:
                log.put("/teaching/events", r.tick, {
                    "timestamp": _time(r.tick), "session": session, "position": r.position,
                    "version": r.version, "tick": r.tick, "type": r.event_type,
                    "payload": r.payload})
            if builder.add(r):
                rows += _step_messages(log, builder.take(), info.robot)
        writer.finish()
    return {"rows": rows, "messages": dict(log.counts)}


def _step_messages(log: _Log, batch: dict[str, list[Any]], robot: str) -> int:
    names = list(batch)
    n = 0
    for values in zip(*batch.values(), strict=True):
        row = dict(zip(names, values, strict=True))
        stamp = _time(row["tick"])
        step = {"timestamp": stamp, "session": row["session"], "episode": row["episode"],
                "step": row["step"], "position": row["position"]}
        if robot == "khepera":
            log.put("/khepera/state", row["tick"],
                    {**step, **{f: row[f] for f in KHEPERA_FEATURES}})
            log.put("/khepera/primitive", row["tick"], {
                **step, "kind": row["kind"], "competence": row["competence"],
                "primitive": row["primitive"], "collided": row["collided"]})
            if row["x"] is not None:
                log.put("/khepera/pose", row["tick"],
                        _pose(row["x"], row["y"], row["heading"], stamp))
        else:
            active = [u for u in names[len(ROBOTA_LEAD):] if row[u]]
            log.put("/robota/drama", row["tick"], {**step, "kind": row["kind"],
                                                   "unit": row["unit"], "value": row["value"],
                                                   "active": active})
        n += 1
    return n
