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
from functools import lru_cache
from pathlib import Path
from typing import Any

from robota_teach.app.export.rows import (
    KHEPERA_FEATURES,
    Record,
    StepBatch,
    batches,
    is_current,
    payload_of,
)
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore
from robota_teach.storage.transfer import retractions_of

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


def _json(value: Any) -> str:
    """``value`` as a message's JSON has it (sorted keys, compact, ASCII)."""
    return json.dumps(value, separators=(",", ":"), sort_keys=True)


def _template(fields: dict[str, str]) -> str:
    """A ``str.format`` template of a JSON object whose values are ``fields`` (replacement
    fields or JSON), keys sorted as ``_json`` sorts them: filled in, it is ``_json`` of the
    message."""
    return "{{" + ",".join(f"{_json(k)}:{fields[k]}" for k in sorted(fields)) + "}}"


def _fields(*names: str) -> dict[str, str]:
    """Replacement fields named as the message's keys."""
    return {name: "{" + name + "}" for name in names}


_HEAD = _fields("timestamp", "session", "episode", "step", "position")
_STATE = _template({**_HEAD, **{f: "{" + str(n) + "}" for n, f in enumerate(KHEPERA_FEATURES)}})
_PRIMITIVE = _template({**_HEAD, **_fields("kind", "competence", "primitive", "collided")})
_DRAMA = _template({**_HEAD, **_fields("kind", "unit", "value", "active")})
_POSE = _template({"timestamp": "{timestamp}", "frame_id": '"arena"', "pose": _template({
    "position": _template({"x": "{x}", "y": "{y}", "z": "0.0"}),
    "orientation": _template({"x": "0.0", "y": "0.0", "z": "{z}", "w": "{w}"})})})
_TEACHING = _template(_fields("timestamp", "session", "position", "version", "tick", "type",
                              "payload"))
_FLAG = {None: "null", True: "true", False: "false"}


def _stamp(tick: int) -> str:
    """The ``{sec, nsec}`` time of a tick, as JSON."""
    ns = tick * TICK_NS
    return f'{{"nsec":{ns % 1_000_000_000},"sec":{ns // 1_000_000_000}}}'


@lru_cache(maxsize=4096)
def _text(value: str) -> str:
    return _json(value)


class _Log:
    def __init__(self, writer: Any) -> None:
        self.writer = writer
        ids = {name: writer.register_schema(name, "jsonschema", data)
               for name, data in SCHEMAS.items()}
        self.channels = {topic: writer.register_channel(topic, "json", ids[schema])
                         for topic, schema in CHANNELS.items()}
        self.counts = dict.fromkeys(CHANNELS, 0)

    def put(self, topic: str, tick: int, message: str) -> None:
        ns = tick * TICK_NS
        self.writer.add_message(self.channels[topic], ns, message.encode(), ns,
                                self.counts[topic])
        self.counts[topic] += 1


def write_mcap(store: EventStore, session: str, out: Path, include_retracted: bool
               ) -> dict[str, Any]:
    try:
        from mcap.writer import Writer
    except ImportError:
        raise ValidationError("MCAP export needs mcap: pip install 'robota-teach[export]'"
                              ) from None
    info = store.get_session(session)
    retractions = None if include_retracted else retractions_of(store, session)
    put = _khepera_steps if info.robot == "khepera" else _robota_steps
    rows = 0
    with open(out, "wb") as handle:
        writer = Writer(handle)
        writer.start(profile="", library="robota-teach")
        log = _Log(writer)
        name = _text(session)
        for batch in batches(store, info, include_retracted, retractions, sources=True):
            at = 0
            for r, n in batch.sources:
                gone = retractions is not None and retractions.covers_at(r.version, r.position)
                if r.event_type != "TrajectoryRecorded" and not gone:
                    log.put("/teaching/events", r.tick, _TEACHING.format(
                        timestamp=_stamp(r.tick), session=name, position=r.position,
                        version=r.version, tick=r.tick, type=_text(r.event_type),
                        payload=_payload_text(r)))
                put(log, batch, at, at + n, name)
                at += n
            rows += len(batch)
        writer.finish()
    return {"rows": rows, "messages": dict(log.counts)}


def _payload_text(r: Record) -> str:
    """A stored payload as the message's JSON: canonical JSON in ASCII is that already."""
    if r.text.isascii() and is_current(r):
        return r.text
    return _json(payload_of(r))


def _khepera_steps(log: _Log, batch: StepBatch, lo: int, hi: int, session: str) -> None:
    c = batch.cols
    for i in range(lo, hi):
        tick = c["tick"][i]
        episode = c["episode"][i]
        head = {"timestamp": _stamp(tick), "session": session, "step": c["step"][i],
                "position": c["position"][i], "episode": "null" if episode is None else episode}
        log.put("/khepera/state", tick, _STATE.format(*batch.block[i].split(","), **head))
        log.put("/khepera/primitive", tick, _PRIMITIVE.format(
            kind=_text(c["kind"][i]), competence=_text(c["competence"][i]),
            primitive=_text(c["primitive"][i]), collided=_FLAG[c["collided"][i]], **head))
        pose = batch.poses[i]
        if pose is not None:
            x, y, heading = (float(v) for v in pose.split(","))
            half = heading / 2.0
            log.put("/khepera/pose", tick, _POSE.format(
                timestamp=head["timestamp"], x=repr(x / 100.0), y=repr(y / 100.0),
                z=repr(math.sin(half)), w=repr(math.cos(half))))


def _robota_steps(log: _Log, batch: StepBatch, lo: int, hi: int, session: str) -> None:
    c = batch.cols
    units = batch.block_names
    for i in range(lo, hi):
        tick = c["tick"][i]
        episode = c["episode"][i]
        log.put("/robota/drama", tick, _DRAMA.format(
            timestamp=_stamp(tick), session=session, step=c["step"][i],
            position=c["position"][i], episode="null" if episode is None else episode,
            kind=_text(c["kind"][i]), unit=_text(c["unit"][i]), value=c["value"][i],
            active=_active(units, batch.block[i])))


@lru_cache(maxsize=1024)
def _active(units: tuple[str, ...], bits: str) -> str:
    """The units whose bit is set, as a JSON list."""
    return _json([u for u, bit in zip(units, json.loads(f"[{bits}]"), strict=True) if bit])
