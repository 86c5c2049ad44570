"""A session as a table: one row per step, in named columns, streamed in batches.

Every export format reads a session through :func:`records` (its events in order, payloads
decoded to plain JSON and upcast, retracted and bookkeeping events left out unless asked for)
and :class:`RowBuilder` (those events as step rows). Nothing holds the whole session: rows are
handed on in batches of ``BATCH_ROWS``.

Khepera rows: each moulding step, negative example and goal mark of a teaching session (inside
the learn start ... learn stop episode it belongs to), each intermediate-mode execution (outside
any episode), and each step of a recorded run. Robota rows: each sensor or actuator bit change,
loudspeaker replay and (in a run) retrieved unit, with every unit's bit after it.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any, NamedTuple

from robota_teach.core.events import StoredEvent, registered_types, upcast
from robota_teach.core.khepera.competences import GOAL_LABEL, STATE_FEATURES
from robota_teach.core.retraction import BOOKKEEPING_TYPES, Retractions
from robota_teach.core.robota.units import DEFAULT_KEYS, unit_names
from robota_teach.core.trajectory import competence_of
from robota_teach.storage.store import EventStore, SessionInfo
from robota_teach.storage.transfer import retractions_of

BATCH_ROWS = 8192
KHEPERA_FEATURES: tuple[str, ...] = STATE_FEATURES
"""The names of the Khepera state vector's entries, in order: the one list every export uses."""

COMMON = ("session", "episode", "kind", "step", "tick", "position")
KHEPERA_COLUMNS = (*COMMON, "competence", *KHEPERA_FEATURES, "primitive", "x", "y", "heading",
                   "collided")
ROBOTA_LEAD = (*COMMON, "unit", "value")
EPISODE_MARKS = frozenset({"LearningStarted", "LearningStopped"})


class Record(NamedTuple):
    """One stored event as exports read it: its payload as plain JSON (current schema)."""

    position: int
    version: int
    event_type: str
    payload: dict[str, Any]
    tick: int
    retracted: bool = False


def records(store: EventStore, session: str, include_retracted: bool = False,
            retractions: Retractions | None = None) -> Iterator[Record]:
    """The session's events in order, streamed; retracted ones and the retraction bookkeeping
    are left out unless ``include_retracted``. Retracted episode starts and stops still come,
    marked ``retracted``, so episodes keep their numbers when one is dropped."""
    if retractions is None and not include_retracted:
        retractions = retractions_of(store, session)
    active = retractions is not None and bool(retractions.active)
    current = {name: cls.schema_version for name, cls in registered_types().items()}
    loads = json.loads
    for position, version, etype, schema_version, text, tick, _ in store.iter_stream_raw(session):
        retracted = active and retractions.covers(  # type: ignore[union-attr]
            StoredEvent(position, session, version, etype, 0, tick, "", None))  # type: ignore[arg-type]
        if (retracted and etype not in EPISODE_MARKS) or (
                etype in BOOKKEEPING_TYPES and not include_retracted):
            continue
        payload = loads(text)
        if schema_version != current.get(etype, schema_version):
            _, payload = upcast(etype, schema_version, payload)
        yield Record(position, version, etype, payload, tick, retracted)


def robota_columns(keys: int) -> tuple[str, ...]:
    return (*ROBOTA_LEAD, *unit_names(keys))


def columns_of(info: SessionInfo) -> tuple[str, ...]:
    if info.robot == "khepera":
        return KHEPERA_COLUMNS
    return robota_columns(int(info.settings.get("keys", DEFAULT_KEYS)))


class RowBuilder:
    """Turns records into rows, kept column by column until :meth:`take` hands them on."""

    def __init__(self, info: SessionInfo) -> None:
        self.info = info
        self.columns = columns_of(info)
        self.cols: dict[str, list[Any]] = {c: [] for c in self.columns}
        self.rows = 0
        self.episode: int | None = None  # 1-based, counting every episode the session began
        self.episodes = 0
        self.competence = ""
        self.step = 0
        self.bits = {u: 0 for u in self.columns[len(ROBOTA_LEAD):]}

    def take(self) -> dict[str, list[Any]]:
        """The rows built so far, as columns; the builder starts a new batch."""
        batch, self.cols, self.rows = self.cols, {c: [] for c in self.columns}, 0
        return batch

    def add(self, r: Record) -> int:
        """Add the rows of one record; returns how many."""
        before = self.rows
        if self.info.robot == "khepera":
            self._khepera(r)
        else:
            self._robota(r)
        return self.rows - before

    # ---- Khepera ---------------------------------------------------------------------------
    def _khepera(self, r: Record) -> None:
        t, p = r.event_type, r.payload
        if t == "PrimitiveMoulded":
            self._teach(r, "mould", p["action"], p["state"])
        elif t == "NegativeExampleMarked":
            self._teach(r, "negative", p["action"], p["state"])
        elif t == "GoalMarked":
            self._teach(r, "goal", GOAL_LABEL, p["state"])
        elif t == "CompetenceExecuted":
            self._teach(r, "execute", p["action"], p["state"], competence="")
        elif t == "LearningStarted":
            self.episodes += 1
            self.episode, self.competence, self.step = self.episodes, p["label"], 0
        elif t == "LearningStopped":
            self.episode, self.competence, self.step = None, "", 0
        elif t == "TrajectoryRecorded":
            self._chunk(r)
        elif t == "RunStepped":
            chain = tuple(p["chain"])
            self._row(r, "run", p["step"], r.tick, competence_of(chain), chain[-1], p["state"],
                      None, p["collided"], episode=1)

    def _teach(self, r: Record, kind: str, action: str, state: list[float],
               competence: str | None = None) -> None:
        episode = self.episode if competence is None else None
        self._row(r, kind, self.step, r.tick, self.competence if competence is None else "",
                  action, state, None, None, episode=episode)
        self.step += 1

    def _chunk(self, r: Record) -> None:
        """A trajectory chunk is columnar already: its columns extend the batch's."""
        p, c = r.payload, self.cols
        n, first = len(p["chains"]), p["first_step"]
        for name, value in (("session", self.info.name), ("episode", self._run_episode()),
                            ("kind", "run"), ("position", r.position)):
            c[name].extend([value] * n)
        c["step"].extend(range(first, first + n))
        c["tick"].extend(p["ticks"])
        c["competence"].extend([competence_of(chain) for chain in p["chains"]])
        c["primitive"].extend([chain[-1] for chain in p["chains"]])
        for name, column in zip(KHEPERA_FEATURES, zip(*p["states"], strict=True), strict=True):
            c[name].extend(column)
        for name, column in zip(("x", "y", "heading"), zip(*p["poses"], strict=True),
                                strict=True):
            c[name].extend(column)
        c["collided"].extend(p["collided"])
        self.rows += n

    def _run_episode(self) -> int:
        trial = self.info.settings.get("trial")
        return int(trial) + 1 if trial is not None else 1

    def _row(self, r: Record, kind: str, step: int, tick: int, competence: str, primitive: str,
             state: list[float], pose: list[float] | None, collided: bool | None,
             episode: int | None) -> None:
        c = self.cols
        c["session"].append(self.info.name)
        c["episode"].append(episode)
        c["kind"].append(kind)
        c["step"].append(step)
        c["tick"].append(tick)
        c["position"].append(r.position)
        c["competence"].append(competence)
        for name, value in zip(KHEPERA_FEATURES, state, strict=True):
            c[name].append(value)
        c["primitive"].append(primitive)
        x, y, h = pose if pose is not None else (None, None, None)
        c["x"].append(x)
        c["y"].append(y)
        c["heading"].append(h)
        c["collided"].append(collided)
        self.rows += 1

    # ---- Robota ----------------------------------------------------------------------------
    def _robota(self, r: Record) -> None:
        t, p = r.event_type, r.payload
        if t in ("SensorChanged", "ActuatorChanged"):
            kind = "sensor" if t == "SensorChanged" else "actuator"
            self._bit_row(r, kind, p["unit"], int(p["value"]), int(p["tick"]))
        elif t == "SoundPlayed":
            self._bit_row(r, "sound", f"key:{p['key']}", 1, int(p["tick"]), change=False)
        elif t == "RetrievalRecorded":
            for unit, tick in zip(p["units"], p["ticks"], strict=True):
                self._bit_row(r, "retrieved", unit, 1, int(tick), change=False)

    def _bit_row(self, r: Record, kind: str, unit: str, value: int, tick: int,
                 change: bool = True) -> None:
        if change and unit in self.bits:
            self.bits[unit] = value
        c = self.cols
        for name, v in (("session", self.info.name), ("episode", None), ("kind", kind),
                        ("step", self.step), ("tick", tick), ("position", r.position),
                        ("unit", unit), ("value", value)):
            c[name].append(v)
        for name, bit in self.bits.items():
            c[name].append(bit)
        self.step += 1
        self.rows += 1


def step_batches(store: EventStore, session: str, include_retracted: bool = False,
                 size: int = BATCH_ROWS) -> Iterator[dict[str, list[Any]]]:
    """The session's step rows, ``size`` at a time, as columns (see ``columns_of``)."""
    builder = RowBuilder(store.get_session(session))
    for record in records(store, session, include_retracted):
        builder.add(record)
        if builder.rows >= size:
            yield builder.take()
    if builder.rows:
        yield builder.take()


def step_rows(store: EventStore, session: str, include_retracted: bool = False
              ) -> Iterator[dict[str, Any]]:
    """The session's step rows one at a time, each a dict of column name -> value."""
    for batch in step_batches(store, session, include_retracted):
        names = list(batch)
        for values in zip(*batch.values(), strict=True):
            yield dict(zip(names, values, strict=True))
