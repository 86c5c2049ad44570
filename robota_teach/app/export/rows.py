"""A session as a table: one row per step, in named columns, streamed in batches.

Every export format reads a session through :func:`raw_records` (its stored rows in order,
payloads still JSON text, retracted and bookkeeping rows left out unless asked for) and a
robot's batch builder (:mod:`.khepera_steps`, :mod:`.robota_steps`), which turns them into
:class:`StepBatch` es of up to ``BATCH_ROWS`` rows. Nothing holds the whole session.

A batch is built column by column and keeps each row's numbers (the Khepera state features,
the Robota unit bits) as the JSON text they are stored as: a CSV line is that text spliced in,
and Parquet parses a whole batch of it at once (:func:`numbers`). Decoding every payload with
``json.loads`` and building rows in Python cost several microseconds a step; slicing the
canonical payloads costs a fraction of one.

Khepera rows: each moulding step, negative example and goal mark of a teaching session (inside
the learn start ... learn stop episode it belongs to), each intermediate-mode execution (outside
any episode), and each step of a recorded run. Robota rows: each sensor or actuator bit change,
loudspeaker replay and (in a run) retrieved unit, with every unit's bit after it.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any, NamedTuple

import numpy as np

from robota_teach.core.errors import InvalidEventError
from robota_teach.core.events import registered_types, upcast
from robota_teach.core.khepera.competences import STATE_FEATURES
from robota_teach.core.retraction import BOOKKEEPING_TYPES, Retractions
from robota_teach.core.robota.units import DEFAULT_KEYS, unit_names
from robota_teach.storage.store import EventStore, SessionInfo
from robota_teach.storage.transfer import retractions_of

BATCH_ROWS = 2048
"""Rows a batch holds: 8192 cost no less time, but the allocator kept what the larger
batches freed, so a 100k-event export peaked a third higher than a 10k one (bench_export)."""
KHEPERA_FEATURES: tuple[str, ...] = STATE_FEATURES
"""The names of the Khepera state vector's entries, in order: the one list every export uses."""

COMMON = ("session", "episode", "kind", "step", "tick", "position")
KHEPERA_COLUMNS = (*COMMON, "competence", *KHEPERA_FEATURES, "primitive", "x", "y", "heading",
                   "collided")
POSE = ("x", "y", "heading")
ROBOTA_LEAD = (*COMMON, "unit", "value")
EPISODE_MARKS = frozenset({"LearningStarted", "LearningStopped"})


class Record(NamedTuple):
    """One stored row as exports read it: the payload still its stored JSON text."""

    position: int
    version: int
    event_type: str
    schema_version: int
    text: str
    tick: int


Row = tuple[int, int, str, int, str, int]
"""A :class:`Record`'s fields as a plain tuple, as the store hands them over."""


def raw_chunks(store: EventStore, session: str, include_retracted: bool = False,
               retractions: Retractions | None = None) -> Iterator[list[Row]]:
    """The session's stored rows in order, a list at a time; retracted ones and the
    retraction bookkeeping are left out unless ``include_retracted``. Retracted episode starts
    and stops still come, so episodes keep their numbers when one is dropped."""
    if retractions is None and not include_retracted:
        retractions = retractions_of(store, session)
    skipped = () if include_retracted else sorted(BOOKKEEPING_TYPES)
    for rows in store.iter_stream_chunks(session, skip_types=skipped):
        if retractions is None or not retractions.active:
            yield rows
        else:
            covers = retractions.covers_at
            yield [r for r in rows if r[2] in EPISODE_MARKS or not covers(r[1], r[0])]


def raw_records(store: EventStore, session: str, include_retracted: bool = False,
                retractions: Retractions | None = None) -> Iterator[Record]:
    """``raw_chunks`` one :class:`Record` at a time."""
    for rows in raw_chunks(store, session, include_retracted, retractions):
        yield from map(Record._make, rows)


_CURRENT: dict[str, int] = {}


def is_current(r: Record) -> bool:
    """Whether a record's payload is of its type's current schema (no upcast to make)."""
    if not _CURRENT:
        _CURRENT.update({name: cls.schema_version for name, cls in registered_types().items()})
    return r.schema_version == _CURRENT.get(r.event_type, r.schema_version)


def payload_of(r: Record) -> dict[str, Any]:
    """A record's payload decoded and upcast to the current schema of its type."""
    payload: dict[str, Any] = json.loads(r.text)
    if not is_current(r):
        _, payload = upcast(r.event_type, r.schema_version, payload)
    return payload


def robota_columns(keys: int) -> tuple[str, ...]:
    return (*ROBOTA_LEAD, *unit_names(keys))


def columns_of(info: SessionInfo) -> tuple[str, ...]:
    if info.robot == "khepera":
        return KHEPERA_COLUMNS
    if info.robot == "wheeled":  # wheeled_steps.py builds those rows
        from robota_teach.app.export.wheeled_steps import COLUMNS

        return COLUMNS
    return robota_columns(int(info.settings.get("keys", DEFAULT_KEYS)))


class StepBatch:
    """Step rows column by column. ``block`` holds each row's run of numeric columns (the
    Khepera features, the Robota unit bits) as comma-separated JSON numbers; ``poses`` each
    Khepera row's ``x,y,heading`` likewise, or None; ``cols`` the other columns but the
    session's name. ``sources`` (when asked for) are the records the rows came from, each with
    its number of rows, in order."""

    def __init__(self, robot: str, session: str, columns: tuple[str, ...],
                 block: tuple[str, ...]) -> None:
        self.robot = robot
        self.session = session
        self.columns = columns
        self.block_names = block
        skip = {"session", *block, *(POSE if robot == "khepera" else ())}
        self.cols: dict[str, list[Any]] = {c: [] for c in columns if c not in skip}
        self.block: list[str] = []
        self.poses: list[str | None] = []
        self.positions: list[int] = []
        self.sources: list[tuple[Record, int]] = []

    def __len__(self) -> int:
        return len(self.block)

    def clear(self) -> None:
        """Empty every column in place (the builder goes on filling the same lists)."""
        for column in (*self.cols.values(), self.block, self.poses, self.positions,
                       self.sources):
            column.clear()

    def block_matrix(self) -> np.ndarray:
        """The block columns as a float64 matrix, one row per step."""
        return numbers(self.block, len(self.block_names), self.positions)

    def pose_matrix(self) -> tuple[np.ndarray, np.ndarray | None] | None:
        """The poses as a float64 (rows, 3) matrix and the mask of rows without one (None when
        every row has one); None when no row has a pose."""
        poses, missing = self.poses, self.poses.count(None)
        if missing == len(poses):
            return None
        if not missing:
            return numbers(poses, 3, self.positions), None  # type: ignore[arg-type]
        keep = [n for n, p in enumerate(poses) if p is not None]
        mask = np.ones(len(poses), bool)
        mask[keep] = False
        values = np.zeros((len(poses), 3))
        values[keep] = numbers([poses[n] for n in keep], 3,  # type: ignore[misc]
                               [self.positions[n] for n in keep])
        return values, mask

    def to_columns(self) -> dict[str, list[Any]]:
        """The rows as plain Python values, column by column (``columns_of`` order)."""
        n = len(self)
        block = _json_rows(self.block)
        extra = dict(zip(self.block_names, ([row[k] for row in block]
                                            for k in range(len(self.block_names))),
                         strict=True))
        if self.robot == "khepera":
            poses = _json_rows([p if p is not None else "null,null,null" for p in self.poses])
            extra.update({name: [row[k] for row in poses] for k, name in enumerate(POSE)})
        extra["session"] = [self.session] * n
        return {name: list(self.cols[name]) if name in self.cols else extra[name]
                for name in self.columns}


def _json_rows(texts: list[str]) -> list[list[Any]]:
    rows: list[list[Any]] = json.loads("[[" + "],[".join(texts) + "]]") if texts else []
    return rows


def numbers(texts: list[str], width: int, positions: list[int]) -> np.ndarray:
    """Rows of ``width`` comma-separated JSON numbers as a float64 matrix, parsed in one go
    (by pyarrow when installed: its parser rounds exactly as Python's ``float`` does)."""
    if not texts:
        return np.zeros((0, width))
    joined = ",".join(texts)
    try:
        import pyarrow as pa
        import pyarrow.compute as pc
    except ImportError:
        try:
            flat = np.array([float(v) for v in joined.split(",")])
        except ValueError:
            flat = np.zeros(0)
    else:
        try:
            cast = pc.cast(pc.split_pattern(pa.array([joined]), ",").flatten(), pa.float64())
        except (pa.ArrowInvalid, ValueError):
            flat = np.zeros(0)
        else:  # its values buffer as it is (to_numpy would import pandas, if installed)
            flat = np.frombuffer(cast.buffers()[1], np.float64, len(cast), cast.offset * 8)
    if flat.size != len(texts) * width:
        raise InvalidEventError(_bad_row(texts, width, positions))
    return flat.reshape(len(texts), width)


def _bad_row(texts: list[str], width: int, positions: list[int]) -> str:
    for text, position in zip(texts, positions, strict=True):
        parts = text.split(",")
        try:
            [float(v) for v in parts]
        except ValueError:
            return f"position {position}: {text!r} is not a list of numbers"
        if len(parts) != width:
            return f"position {position}: {len(parts)} values where {width} belong"
    return "a step row's numbers could not be read"


def step_batches(store: EventStore, session: str, include_retracted: bool = False,
                 size: int = BATCH_ROWS) -> Iterator[dict[str, list[Any]]]:
    """The session's step rows, ``size`` at a time, as columns (see ``columns_of``)."""
    info = store.get_session(session)
    if info.robot == "wheeled":
        from robota_teach.app.export.wheeled_steps import step_batches as wheeled_batches

        yield from wheeled_batches(store, session, include_retracted, size)
        return
    for batch in batches(store, info, include_retracted, size=size):
        yield batch.to_columns()


def step_rows(store: EventStore, session: str, include_retracted: bool = False
              ) -> Iterator[dict[str, Any]]:
    """The session's step rows one at a time, each a dict of column name -> value."""
    for batch in step_batches(store, session, include_retracted):
        names = list(batch)
        for values in zip(*batch.values(), strict=True):
            yield dict(zip(names, values, strict=True))


def batches(store: EventStore, info: SessionInfo, include_retracted: bool = False,
            retractions: Retractions | None = None, size: int = BATCH_ROWS,
            sources: bool = False) -> Iterator[StepBatch]:
    """The session's rows as :class:`StepBatch` es: a batch ends after the record that brings
    it to ``size`` rows (a run's chunk adds many at once). ``sources``: keep the records.

    There is one batch object, emptied when the next batch is asked for: use its rows (or copy
    them) before. So a consumer's batch and the next one never both take up memory."""
    chunks = raw_chunks(store, info.name, include_retracted, retractions)
    if info.robot == "khepera":
        from robota_teach.app.export.khepera_steps import khepera_batches

        return khepera_batches(info, chunks, size, sources)
    from robota_teach.app.export.robota_steps import robota_batches

    return robota_batches(store, info, chunks, size, sources)
