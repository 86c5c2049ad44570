"""Robota step rows: each bit change, replay and retrieved unit, with every unit's bit after it.

The unit bits are the row's block (see ``rows.StepBatch``): their text is made again only when
a bit changes, so a row costs one decoded payload and a few appends whatever the doll's size.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from robota_teach.app.export.rows import (
    ROBOTA_LEAD,
    Record,
    Row,
    StepBatch,
    columns_of,
    payload_of,
)
from robota_teach.storage.store import EventStore, SessionInfo


def robota_batches(store: EventStore, info: SessionInfo, chunks: Iterable[list[Row]],
                   size: int, sources: bool) -> Iterator[StepBatch]:
    rows = _RobotaRows(info)
    for chunk in chunks:
        for r in map(Record._make, chunk):
            before = len(rows.batch)
            rows.add(r)
            batch = rows.batch
            if sources:
                batch.sources.append((r, len(batch) - before))
            if len(batch) >= size:
                yield batch
                rows.batch.clear()
    if len(rows.batch) or rows.batch.sources:
        yield rows.batch


class _RobotaRows:
    def __init__(self, info: SessionInfo) -> None:
        self.info = info
        self.columns = columns_of(info)
        self.units = self.columns[len(ROBOTA_LEAD):]
        self.index = {u: n for n, u in enumerate(self.units)}
        self.bits = [0] * len(self.units)
        self.bits_text = ",".join(map(str, self.bits))
        self.step = 0
        self.new_batch()

    def new_batch(self) -> None:
        self.batch = StepBatch("robota", self.info.name, self.columns, self.units)

    def add(self, r: Record) -> None:
        t = r.event_type
        if t in ("SensorChanged", "ActuatorChanged"):
            p = payload_of(r)
            kind = "sensor" if t == "SensorChanged" else "actuator"
            self._row(r, kind, p["unit"], int(p["value"]), int(p["tick"]), change=True)
        elif t == "SoundPlayed":
            p = payload_of(r)
            self._row(r, "sound", f"key:{p['key']}", 1, int(p["tick"]))
        elif t == "RetrievalRecorded":
            p = payload_of(r)
            for unit, tick in zip(p["units"], p["ticks"], strict=True):
                self._row(r, "retrieved", unit, 1, int(tick))

    def _row(self, r: Record, kind: str, unit: str, value: int, tick: int,
             change: bool = False) -> None:
        n = self.index.get(unit) if change else None
        if n is not None and self.bits[n] != value:
            self.bits[n] = value
            self.bits_text = ",".join(map(str, self.bits))
        c = self.batch.cols
        for name, v in (("episode", None), ("kind", kind), ("step", self.step), ("tick", tick),
                        ("position", r.position), ("unit", unit), ("value", value)):
            c[name].append(v)
        self.batch.block.append(self.bits_text)
        self.batch.positions.append(r.position)
        self.step += 1
