"""A Khepera session as a LeRobot v2.1 dataset (pyarrow, the ``export`` extra).

Of a teaching session, each moulding episode (learn start ... learn stop with at least one step)
is an episode; its frames are its moulding steps, negative examples and goal marks in order,
its task the label of the competence being taught. A recorded run is one episode: its steps,
the task the competence it ran. ``observation.state`` is the named state vector, ``action`` the
chosen action one-hot over the dataset's action names (the primitives, then the competences
used as actions, then ``@goal``). A Robota session is refused (see :func:`write_lerobot`).
Layout::

    data/chunk-000/episode_000000.parquet ...
    meta/info.json  meta/episodes.jsonl  meta/tasks.jsonl  meta/episodes_stats.jsonl

Two streaming passes over the session: the first finds the episodes, tasks and action names,
the second writes each episode's frames in batches, with running statistics.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np

from robota_teach.app.export.rows import KHEPERA_FEATURES, StepBatch, batches, numbers
from robota_teach.app.export.tables import require_pyarrow
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.competences import GOAL_LABEL, PRIMITIVES
from robota_teach.storage.store import EventStore, SessionInfo
from robota_teach.storage.transfer import retractions_of

CODEBASE_VERSION = "v2.1"
FPS = 20  # one frame per teaching step, at the simulator's tick rate (50 ms)
CHUNKS_SIZE = 1000
DATA_PATH = "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet"
FRAME_KINDS = ("mould", "negative", "goal")
RUN_KINDS = ("run",)
BATCH = 2048  # rows read at a time (see rows.BATCH_ROWS)


class _Frames:
    """The frame rows of one batch: rows of ``kinds`` inside an episode only; their states
    parsed on use, all at once. ``task``: every frame's task (a run's), else the row's
    competence."""

    def __init__(self, batch: StepBatch, kinds: tuple[str, ...], task: str | None) -> None:
        c = batch.cols
        keep = [i for i, (kind, ep) in enumerate(zip(c["kind"], c["episode"], strict=True))
                if kind in kinds and ep is not None]
        self.episode: list[int] = [c["episode"][i] for i in keep]
        self.task: list[str] = [c["competence"][i] if task is None else task for i in keep]
        self.action: list[str] = [c["primitive"][i] for i in keep]
        self._texts = ([batch.block[i] for i in keep], [batch.positions[i] for i in keep])
        self._states: np.ndarray | None = None

    def states(self, lo: int, hi: int) -> np.ndarray:
        if self._states is None:
            texts, positions = self._texts
            self._states = numbers(texts, len(KHEPERA_FEATURES), positions).astype(np.float32)
        return self._states[lo:hi]


def _frames(store: EventStore, info: SessionInfo, everything: bool, retractions: Any
            ) -> Iterator[_Frames]:
    kinds: tuple[str, ...]
    if info.kind == "run":
        kinds, task = RUN_KINDS, str(info.settings.get("competence", ""))
    else:
        kinds, task = FRAME_KINDS, None
    for batch in batches(store, info, everything, retractions, size=BATCH):
        yield _Frames(batch, kinds, task)


def _survey(store: EventStore, info: SessionInfo, everything: bool, retractions: Any
            ) -> tuple[dict[int, tuple[str, int]], list[str]]:
    """Pass one: session episode -> (task, frames), and the action names."""
    episodes: dict[int, tuple[str, int]] = {}
    actions: set[str] = set()
    for frames in _frames(store, info, everything, retractions):
        for ep, task in zip(frames.episode, frames.task, strict=True):
            episodes[ep] = (task, episodes.get(ep, (task, 0))[1] + 1)
        actions.update(frames.action)
    names = [p for p in PRIMITIVES]
    names += sorted(a for a in actions if a not in PRIMITIVES and a != GOAL_LABEL)
    if GOAL_LABEL in actions:
        names.append(GOAL_LABEL)
    return episodes, names


class _Stats:
    """Running min, max, mean, std and count of one feature (LeRobot's per-episode stats)."""

    def __init__(self) -> None:
        self.n = 0
        self.total: Any = 0.0
        self.squares: Any = 0.0
        self.lo: Any = None
        self.hi: Any = None

    def add(self, values: np.ndarray) -> None:
        values = values.reshape(len(values), -1).astype(np.float64)
        self.n += len(values)
        self.total = self.total + values.sum(axis=0)
        self.squares = self.squares + (values ** 2).sum(axis=0)
        lo, hi = values.min(axis=0), values.max(axis=0)
        self.lo = lo if self.lo is None else np.minimum(self.lo, lo)
        self.hi = hi if self.hi is None else np.maximum(self.hi, hi)

    def to_dict(self) -> dict[str, list[float]]:
        mean = self.total / self.n
        std = np.sqrt(np.maximum(self.squares / self.n - mean ** 2, 0.0))
        return {"min": self.lo.tolist(), "max": self.hi.tolist(), "mean": mean.tolist(),
                "std": std.tolist(), "count": [self.n]}


def features(actions: list[str]) -> dict[str, Any]:
    scalar = {"shape": [1], "names": None}
    return {
        "observation.state": {"dtype": "float32", "shape": [len(KHEPERA_FEATURES)],
                              "names": list(KHEPERA_FEATURES)},
        "action": {"dtype": "float32", "shape": [len(actions)], "names": actions},
        "timestamp": {"dtype": "float32", **scalar},
        "frame_index": {"dtype": "int64", **scalar},
        "episode_index": {"dtype": "int64", **scalar},
        "index": {"dtype": "int64", **scalar},
        "task_index": {"dtype": "int64", **scalar},
    }


class _Writer:
    """Pass two: each episode's frames into its own Parquet file, with its statistics."""

    def __init__(self, root: Path, episodes: dict[int, tuple[str, int]], actions: list[str],
                 stats_file: IO[str]) -> None:
        self.pa = require_pyarrow()
        self.root = root
        self.index_of = {ep: n for n, ep in enumerate(sorted(episodes))}
        self.tasks = sorted({task for task, _ in episodes.values()})
        self.task_index = {t: n for n, t in enumerate(self.tasks)}
        self.action_index = {a: n for n, a in enumerate(actions)}
        pa = self.pa
        self.schema = pa.schema([
            ("observation.state", pa.list_(pa.float32(), len(KHEPERA_FEATURES))),
            ("action", pa.list_(pa.float32(), len(actions))),
            ("timestamp", pa.float32()), ("frame_index", pa.int64()),
            ("episode_index", pa.int64()), ("index", pa.int64()), ("task_index", pa.int64())])
        self.writer: Any = None
        self.sink: Any = None
        self.episode: int | None = None
        self.frame = self.index = 0
        self.stats: dict[str, _Stats] = {}
        self.stats_file = stats_file  # a line as each episode closes (too many to hold)

    def write(self, frames: _Frames) -> None:
        start = 0
        eps = frames.episode
        for i in range(1, len(eps) + 1):
            if i == len(eps) or eps[i] != eps[start]:
                self._write_run(frames, start, i)
                start = i

    def _write_run(self, frames: _Frames, lo: int, hi: int) -> None:
        if lo == hi:
            return
        if frames.episode[lo] != self.episode:
            self._close()
            self._open(frames.episode[lo])
        n = hi - lo
        assert self.episode is not None
        states = frames.states(lo, hi)
        actions = np.zeros((n, len(self.action_index)), dtype=np.float32)
        actions[np.arange(n), [self.action_index[a] for a in frames.action[lo:hi]]] = 1.0
        frame_numbers = np.arange(self.frame, self.frame + n, dtype=np.int64)
        columns: dict[str, np.ndarray] = {
            "observation.state": states, "action": actions,
            "timestamp": (frame_numbers / FPS).astype(np.float32), "frame_index": frame_numbers,
            "episode_index": np.full(n, self.index_of[self.episode], dtype=np.int64),
            "index": np.arange(self.index, self.index + n, dtype=np.int64),
            "task_index": np.full(n, self.task_index[frames.task[lo]], dtype=np.int64)}
        pa = self.pa
        arrays = [pa.FixedSizeListArray.from_arrays(pa.array(v.ravel()), v.shape[1])
                  if v.ndim == 2 else pa.array(v) for v in columns.values()]
        self.writer.write_batch(pa.RecordBatch.from_arrays(arrays, schema=self.schema))
        for name, values in columns.items():
            self.stats.setdefault(name, _Stats()).add(values)
        self.frame += n
        self.index += n

    def _open(self, episode: int) -> None:
        import pyarrow.parquet as pq

        index = self.index_of[episode]
        path = self.root / DATA_PATH.format(episode_chunk=index // CHUNKS_SIZE,
                                            episode_index=index)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.sink = self.pa.OSFile(str(path), "wb")
        self.writer = pq.ParquetWriter(self.sink, self.schema)
        self.episode, self.frame, self.stats = episode, 0, {}

    def _close(self) -> None:
        if self.writer is None or self.episode is None:
            return
        self.writer.close()
        self.sink.close()
        stats = {name: s.to_dict() for name, s in self.stats.items()}
        self.stats_file.write(json.dumps({"episode_index": self.index_of[self.episode],
                                          "stats": stats}, sort_keys=True) + "\n")
        self.writer = None

    def finish(self) -> None:
        self._close()


def write_lerobot(store: EventStore, session: str, out: Path, include_retracted: bool
                  ) -> dict[str, Any]:
    info = store.get_session(session)
    if info.robot != "khepera":
        raise ValidationError(
            f"session {session!r} is a {info.robot} session: a LeRobot dataset pairs each "
            "frame's observation with the action taken in it, and a DRAMA robot learns "
            "associations between sensor and actuator changes, not actions chosen frame by "
            "frame; export it as parquet, csv or mcap")
    require_pyarrow()
    retractions = None if include_retracted else retractions_of(store, session)
    episodes, actions = _survey(store, info, include_retracted, retractions)
    if not episodes:
        what = "steps" if info.kind == "run" else "moulding episode"
        raise ValidationError(f"session {session!r} has no {what} to export")
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ValidationError(f"{out} exists and is not an empty directory")
    (out / "meta").mkdir(parents=True, exist_ok=True)
    with open(out / "meta" / "episodes_stats.jsonl", "w", encoding="utf-8") as stats:
        writer = _Writer(out, episodes, actions, stats)
        for frames in _frames(store, info, include_retracted, retractions):
            writer.write(frames)
        writer.finish()
    _write_meta(out, info, episodes, actions, writer)
    return {"episodes": len(episodes), "frames": writer.index, "tasks": len(writer.tasks)}


def _write_meta(out: Path, info: SessionInfo, episodes: dict[int, tuple[str, int]],
                actions: list[str], writer: _Writer) -> None:
    total = len(episodes)
    meta = {
        "codebase_version": CODEBASE_VERSION, "robot_type": "khepera",
        "total_episodes": total, "total_frames": writer.index,
        "total_tasks": len(writer.tasks), "total_videos": 0,
        "total_chunks": (total - 1) // CHUNKS_SIZE + 1, "chunks_size": CHUNKS_SIZE,
        "fps": FPS, "splits": {"train": f"0:{total}"}, "data_path": DATA_PATH,
        "video_path": None, "features": features(actions),
    }
    (out / "meta" / "info.json").write_text(json.dumps(meta, indent=4) + "\n", encoding="utf-8")
    lines = [json.dumps({"episode_index": writer.index_of[ep], "tasks": [task],
                         "length": length, "session": info.name, "session_episode": ep})
             for ep, (task, length) in sorted(episodes.items())]
    _lines(out / "meta" / "episodes.jsonl", lines)
    _lines(out / "meta" / "tasks.jsonl",
           [json.dumps({"task_index": n, "task": t}) for n, t in enumerate(writer.tasks)])


def _lines(path: Path, lines: list[str]) -> None:
    path.write_text("".join(line + "\n" for line in lines), encoding="utf-8")
