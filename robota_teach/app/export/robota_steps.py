"""Robota step rows: each bit change, replay and retrieved unit, with every unit's bit after it.

The unit bits are the row's block (see ``rows.StepBatch``): their text is made again only when
a bit changes, so a row costs one decoded payload and a few appends whatever the doll's size.

A teaching row's episode is the one ``episodes list`` numbers: the episode of the teaching act
(key press, touch, tilt, demonstrator move) the change follows. The episodes are found from the
acts and waits alone, read before the rows (a small part of the stream); a run's rows are its
episode 1, as a Khepera run's are.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Callable, Iterable, Iterator

from robota_teach.app.export.rows import (
    ROBOTA_LEAD,
    Record,
    Row,
    StepBatch,
    columns_of,
    payload_of,
)
from robota_teach.core.episodes import SENSOR_ACTS, episodes_of
from robota_teach.core.robota.events import SoundRecorded, TicksWaited
from robota_teach.storage.store import EventStore, SessionInfo

EpisodeOf = Callable[[int], int | None]


def robota_batches(store: EventStore, info: SessionInfo, chunks: Iterable[list[Row]],
                   size: int, sources: bool) -> Iterator[StepBatch]:
    rows = _RobotaRows(info, episode_numbers(store, info))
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


def episode_numbers(store: EventStore, info: SessionInfo) -> EpisodeOf:
    """Row position -> its episode number (None outside every episode)."""
    if info.kind == "run":
        return lambda _position: 1
    clocked = (*SENSOR_ACTS, TicksWaited, SoundRecorded)
    names = ["SessionStarted", *(t.event_type for t in clocked)]
    events = sorted((e for name in names for e in store.read_all(stream=info.name,
                                                                 event_type=name)),
                    key=lambda e: e.position)
    last = store.read_stream(info.name, after_version=store.stream_version(info.name) - 1)
    if last and (not events or last[-1].position != events[-1].position):
        events.append(last[-1])  # its tick may be the doll's clock (the last episode open?)
    acts = [e.position for e in events if isinstance(e.event, SENSOR_ACTS)]
    number = {m.position: episode.number for episode in episodes_of(events)
              for m in episode.members if isinstance(m.event, SENSOR_ACTS)}

    def episode_of(position: int) -> int | None:
        before = bisect_left(acts, position) - 1  # the last act before the row's event
        return None if before < 0 else number.get(acts[before])

    return episode_of


class _RobotaRows:
    def __init__(self, info: SessionInfo, episode_of: EpisodeOf) -> None:
        self.info = info
        self.episode_of = episode_of
        self.columns = columns_of(info)
        self.units = self.columns[len(ROBOTA_LEAD):]
        self.index = {u: n for n, u in enumerate(self.units)}
        self.bits = [0] * len(self.units)
        self.bits_text = ",".join(map(str, self.bits))
        self.step = 0
        self.episode: int | None = None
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
        episode = self.episode_of(r.position)
        if episode != self.episode:
            self.episode, self.step = episode, 0  # steps count within an episode, as Khepera's
        c = self.batch.cols
        for name, v in (("episode", episode), ("kind", kind), ("step", self.step),
                        ("tick", tick), ("position", r.position), ("unit", unit),
                        ("value", value)):
            c[name].append(v)
        self.batch.block.append(self.bits_text)
        self.batch.positions.append(r.position)
        self.step += 1
