"""The Python API for notebooks and scripts: ``import robota_teach as rt``.

A thin face over the application layer: every method calls the same app function a command
calls, so a session taught from Python has the same events, byte for byte, as one taught on
the command line. Teaching acts go through one live teaching session per :class:`Session`
object (``app.live``): the world and memory stay in memory between acts, so an act costs one
append. Bad input raises the ``robota_teach.core.errors`` exceptions (``ValidationError``,
``NotFoundError``, ...) and stores nothing. docs/api.md shows it at work.
"""

from __future__ import annotations

import builtins
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from robota_teach.app.database import open_store, projections_of
from robota_teach.app.lessons import find_lesson, robot_module
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.storage.store import EventStore, SessionInfo

PANDAS_MISSING = "to_pandas needs pandas: pip install 'robota-teach[pandas]'"


def open(target: str | Path = "robota-teach.db", create: bool = True) -> Database:  # noqa: A001
    """Open a database: a SQLite file path, or an SQLAlchemy URL (``postgresql+psycopg://...``)."""
    return Database(str(target), create=create)


class Database:
    """An open database. ``db.sessions`` lists, gets and creates sessions; close it when done
    (or use it as a context manager)."""

    def __init__(self, target: str, create: bool = True) -> None:
        self.target = target
        self.store: EventStore = open_store(target, create=create)
        self.sessions = Sessions(self)

    def close(self) -> None:
        self.store.close()

    def __enter__(self) -> Database:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<robota_teach.Database {self.target!r}>"

    def teach(self, lesson: str, session: str | None = None, seed: int | None = None
              ) -> Session:
        """Teach a built-in lesson (or a lesson file) with its scripted teacher, as
        ``lesson run`` does; returns the session it taught (its ``effort`` attribute holds
        the lesson's result)."""
        header = find_lesson(lesson)
        result = robot_module(header.robot).run_lesson(self.store, header.path, session, seed)
        taught = self.sessions.get(str(result["session"]))
        taught.effort = result
        return taught

    def report(self, sessions: builtins.list[str], out: str | Path, trials: int = 20,
               seed: int = 0) -> dict[str, Any]:
        """Write an HTML report per session into ``out`` (``robota-teach report``); returns
        the index and page paths."""
        from robota_teach.app.report import write_reports

        return write_reports(self.store, list(sessions), Path(out), trials=trials, seed=seed)

    def check(self) -> dict[str, Any]:
        """Is the whole database sound? (``robota-teach check``)."""
        from robota_teach.app.integrity import check_database

        report: dict[str, Any] = check_database(self.store).to_dict()
        return report


class Sessions:
    """The sessions of a database: ``list()``, ``get(name)``, ``new(name, ...)``, and
    ``db.sessions[name]``, ``name in db.sessions``, iteration."""

    def __init__(self, db: Database) -> None:
        self._db = db

    def list(self, kind: str | None = None) -> list[Session]:
        """Every session (``kind``: ``teaching`` or ``run`` to keep only those)."""
        return [self._wrap(info) for info in self._db.store.list_sessions(kind=kind)]

    def names(self, kind: str | None = None) -> builtins.list[str]:
        return [info.name for info in self._db.store.list_sessions(kind=kind)]

    def get(self, name: str) -> Session:
        return self._wrap(self._db.store.get_session(name))

    def new(self, name: str, robot: str = "khepera", seed: int = 0, *,
            world: str | None = None, keys: int = 8) -> Session:
        """A new teaching session: a Khepera in ``world`` (a built-in world's name or a world
        file; default ``obstacle-room``), or a Robota with ``keys`` keys."""
        module = robot_module(robot)
        if robot == "khepera":
            info = module.new_session(self._db.store, name, seed, world)
        else:
            if world is not None:
                raise ValidationError("world applies to a khepera session only")
            info = module.new_session(self._db.store, name, seed, keys)
        return self._wrap(info)

    def __getitem__(self, name: str) -> Session:
        return self.get(name)

    def __contains__(self, name: object) -> bool:
        try:
            self._db.store.get_session(str(name))
        except NotFoundError:
            return False
        return True

    def __iter__(self) -> Iterator[Session]:
        return iter(self.list())

    def __len__(self) -> int:
        return len(self._db.store.list_sessions())

    def _wrap(self, info: SessionInfo) -> Session:
        if info.kind == "teaching" and info.robot == "khepera":
            return KheperaSession(self._db, info)
        if info.kind == "teaching" and info.robot == "robota":
            return RobotaSession(self._db, info)
        return Session(self._db, info)


class Session:
    """One session (a teaching session or a recorded run): its facts, its events as a table,
    its memory, replay. Teaching sessions are :class:`KheperaSession` or
    :class:`RobotaSession`, which add the teaching acts, ``run`` and ``evaluate``."""

    effort: dict[str, Any] | None = None
    """What teaching it took (set by ``Database.teach``)."""
    result: dict[str, Any] | None = None
    """A recorded run's summary (set by ``run``)."""

    def __init__(self, db: Database, info: SessionInfo) -> None:
        self.db = db
        self.info = info

    # ---- facts -------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.info.name

    @property
    def robot(self) -> str:
        return self.info.robot

    @property
    def seed(self) -> int:
        return self.info.seed

    @property
    def kind(self) -> str:
        """``teaching`` or ``run``."""
        return self.info.kind

    @property
    def parent(self) -> str | None:
        """The teaching session a run was made from."""
        return self.info.parent

    @property
    def settings(self) -> dict[str, Any]:
        return self.info.settings

    @property
    def store(self) -> EventStore:
        return self.db.store

    @property
    def version(self) -> int:
        """The number of events in the session's stream."""
        return self.store.stream_version(self.name)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r} ({self.robot} {self.kind})>"

    def events(self) -> list[Any]:
        """The session's stored events, in order (``StoredEvent``: position, version, tick,
        event_type, event)."""
        return self.store.read_stream(self.name)

    # ---- data --------------------------------------------------------------------------------
    def rows(self, include_retracted: bool = False) -> Iterator[dict[str, Any]]:
        """The step rows ``export --format parquet`` writes, one dict per row."""
        from robota_teach.app.export import step_rows

        return step_rows(self.store, self.name, include_retracted)

    def to_pandas(self, include_retracted: bool = False) -> Any:
        """The step rows as a pandas DataFrame (the columns of the Parquet export)."""
        pd = require_pandas()
        from robota_teach.app.export import columns_of, step_batches

        frames = [pd.DataFrame(batch) for batch in
                  step_batches(self.store, self.name, include_retracted)]
        if not frames:
            return pd.DataFrame(columns=list(columns_of(self.info)))
        return pd.concat(frames, ignore_index=True)

    def export(self, path: str | Path, format: str = "jsonl",  # noqa: A002
               include_retracted: bool = False) -> dict[str, Any]:
        """Write the session as ``robota-teach export`` does (jsonl, parquet, csv, mcap,
        lerobot)."""
        from robota_teach.app.export import export_session

        return export_session(self.store, self.name, format, Path(path), include_retracted)

    def replay(self, verify: bool = True) -> dict[str, Any]:
        """Re-simulate the session and compare it with what is stored (``replay --verify``)."""
        from robota_teach.app.replay import replay

        report: dict[str, Any] = replay(self.store, self.name, verify).to_dict()
        return report

    def plot(self, path: str | Path) -> dict[str, Any]:
        """Draw a recorded run again (``plot SESSION.runN``)."""
        from robota_teach.app.runs import plot_run

        return plot_run(self.store, self.name, Path(path))

    def runs(self) -> list[Session]:
        """The recorded runs of this session, in the order they were made."""
        return [self.db.sessions._wrap(s) for s in self.store.list_sessions(kind="run")
                if s.parent == self.name]

    # ---- memory ------------------------------------------------------------------------------
    def memory(self, competence: str | None = None, at: int | None = None,
               include_retracted: bool = False) -> Any:
        """What the session learned, as of position ``at`` (default: now). A Khepera: its
        ``Hierarchy`` of competences, or the ``MemoryTable`` of ``competence``. A Robota:
        its DRAMA network."""
        if self.robot == "robota":
            if competence is not None:
                raise ValidationError("a Robota's memory is one network; give no competence")
            return self.network(at, include_retracted)
        if competence is not None:
            from robota_teach.app.memory import table_of

            return table_of(self.store, self.name, competence, at, include_retracted)[0]
        state, _ = projections_of(self.store).state_at(self.name, at, include_retracted)
        return state.hierarchy

    def network(self, at: int | None = None, include_retracted: bool = False) -> Any:
        """A Robota's DRAMA network (``rt.Drama``) as of position ``at`` (default: now)."""
        from robota_teach.app.drama_memory import network_at

        return network_at(self.store, self.name, at, include_retracted)[0]

    def _live(self) -> Any:
        """The live teaching session acts go through, caught up with the store."""
        live = getattr(self, "_live_session", None)
        if live is None:
            from robota_teach.app.live import open_live

            live = open_live(self.store, self.name)
            self._live_session = live
        else:
            live.sync()
        return live


class KheperaSession(Session):
    """A Khepera teaching session: moulding and scaffolding acts, run, evaluate.

    Each act returns a ``KheperaAct`` (pose, named features, steps, warnings, the events
    stored; ``to_dict()`` is the CLI's ``--json``)."""

    def mould(self, action: str, times: int = 1, continuous: bool = False) -> Any:
        return self._live().mould(action, times, continuous)

    def learn_start(self, level: str, label: str, k: int | None = None) -> Any:
        return self._live().learn_start(level, label, k)

    def learn_stop(self) -> Any:
        return self._live().learn_stop()

    def goal(self) -> Any:
        return self._live().goal()

    def negative(self, rejected: str, action: str, continuous: bool = False) -> Any:
        return self._live().negative(rejected, action, continuous)

    def scaffold(self, change: str, **details: Any) -> Any:
        """``change``: object-place, object-remove, lamp, robot-move, container-place,
        container-remove; ``details`` as the event records them (``on=True``; ``x=, y=,
        heading=`` in radians; ``id=, material=, x=, y=``; ``name=, x=, y=``)."""
        return self._live().scaffold(change, details)

    def execute(self, action: str, continuous: bool = False) -> Any:
        """Run a primitive or learned competence in the teaching world (intermediate mode)."""
        return self._live().execute(action, continuous)

    def run(self, competence: str | None = None, *, world: str | None = None, seed: int = 0,
            steps: int | None = None, plot: str | Path | None = None) -> Session:
        """Execute what was learned in a fresh world, as ``run`` does; returns the recorded run
        session (its ``result`` attribute holds the run's summary)."""
        from robota_teach.app.khepera import run

        result = run(self.store, self.name, competence, world, seed, steps,
                     Path(plot) if plot is not None else None)
        return self._recorded(result)

    def evaluate(self, competence: str | None = None, trials: int = 20, seed: int = 0,
                 keep: bool = False) -> dict[str, Any]:
        """Success over ``trials`` randomised worlds, as ``evaluate`` reports it."""
        from robota_teach.app.khepera import evaluate

        result: dict[str, Any] = evaluate(self.store, self.name, competence, trials, seed, keep)
        return result

    def view(self) -> dict[str, Any]:
        """The world and hierarchy now (pose, features, sensors, learning, competences)."""
        view: dict[str, Any] = self._live().view()
        return view

    def _recorded(self, result: dict[str, Any]) -> Session:
        run = self.db.sessions.get(str(result["run"]))
        run.result = result
        return run


class RobotaSession(Session):
    """A Robota teaching session: the demonstrator's acts, run, evaluate.

    Each act returns a ``RobotaAct`` (the tick, the doll's clock, everything its detectors
    saw and it did; ``to_dict()`` is the CLI's ``--json``)."""

    def press(self, key: int | str) -> Any:
        return self._live().press(key)

    def touch(self, switch: str) -> Any:
        return self._live().touch(switch)

    def show(self, move: str) -> Any:
        return self._live().show(move)

    def tilt(self, posture: str | None = None) -> Any:
        return self._live().tilt(posture)

    def record(self, key: int | str, text: str) -> Any:
        return self._live().record(key, text)

    def wait(self, ticks: int) -> Any:
        """Let ``ticks`` ticks of 50 ms pass."""
        return self._live().wait(ticks)

    def run(self, trigger: str = "key:1", plot: str | Path | None = None) -> Session:
        """Present ``trigger`` (``key:K``, ``touch:SWITCH``, ``show:MOVE``, ``tilt:POSTURE``)
        to the trained doll; returns the recorded run session (``result``: what it did)."""
        from robota_teach.app.robota import run

        result = run(self.store, self.name, trigger, Path(plot) if plot is not None else None)
        recorded = self.db.sessions.get(str(result["run"]))
        recorded.result = result
        return recorded

    def evaluate(self) -> dict[str, Any]:
        """Retrieve every taught item and score order and delays, as ``evaluate`` does."""
        from robota_teach.app.robota import evaluate

        result: dict[str, Any] = evaluate(self.store, self.name)
        return result

    def view(self) -> dict[str, Any]:
        """The doll now: clock, posture, bits on, sound slots, strongest connections."""
        view: dict[str, Any] = self._live().view()
        return view


def require_pandas() -> Any:
    try:
        import pandas
    except ImportError:
        raise ImportError(PANDAS_MISSING) from None
    return pandas

