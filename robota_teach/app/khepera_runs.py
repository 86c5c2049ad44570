"""Recorded Khepera runs: keeping evaluation trials, executing a run again, drawing it again.

A run session (``run``, or one trial kept by ``evaluate --keep``) stores in its settings the
world it ran in, the competence, the step budget, the criterion and the teaching session's
version at the time; its events are the trajectory chunks and the ``RunFinished`` summary. That
is all a replay needs: the memory of the teaching session at that version, the same world and
seed, and the same executor give the same events, byte for byte.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robota_teach.app.database import projections_of
from robota_teach.app.khepera_eval import rerun
from robota_teach.app.khepera_trials import KeptTrial
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import NewEvent, StoredEvent
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.session import SessionStarted
from robota_teach.core.trajectory import Trajectory
from robota_teach.sim.khepera import WorldSpec
from robota_teach.sim.khepera.plot import plot_trajectory, run_title
from robota_teach.storage.store import EventStore, SessionInfo, free_run_names


class TrialKeeper:
    """Collects evaluation trials (``evaluate --keep``) and stores each as a run session.

    Hand it to the evaluation as its recorder; :meth:`commit` then writes every kept trial in
    one transaction, so an evaluation keeps all its trials or none.
    """

    def __init__(self, store: EventStore, session: str) -> None:
        self.store = store
        self.session = session
        self.teaching_version = store.stream_version(session)
        self.kept: list[KeptTrial] = []

    def __call__(self, kept: KeptTrial) -> None:
        self.kept.append(kept)

    def commit(self) -> list[str]:
        """Store the kept trials as ``SESSION.runN`` sessions, under the next free numbers
        (chosen inside the transaction, so a concurrent run cannot take one); returns their
        names."""
        store = self.store
        with store.transaction() as conn:
            names = free_run_names(conn, self.session, len(self.kept))
            for name, kept in zip(names, self.kept, strict=True):
                settings = {**kept.settings, "teaching_version": self.teaching_version}
                started = SessionStarted(name, "khepera", kept.seed, "run", self.session,
                                         settings)
                raws = store.encode([started, *kept.events])
                store.insert_session(conn, SessionInfo(name, "khepera", kept.seed, "run",
                                                       self.session, raws[0].recorded_at,
                                                       settings))
                store.append_in(conn, name, raws, 0,
                                [started, *(e.event for e in kept.events)])
        return names


def hierarchy_at_version(store: EventStore, session: str, version: int) -> Hierarchy:
    """The session's memory (retractions applied) as it was after its event ``version``."""
    events = store.read_stream(session, after_version=version - 1, until_version=version)
    if not events:
        raise ValidationError(f"session {session!r} has no event at version {version}")
    state, _ = projections_of(store).state_at(session, events[-1].position)
    hierarchy: Hierarchy = state.hierarchy
    return hierarchy


def regenerate(store: EventStore, info: SessionInfo) -> list[NewEvent]:
    """Execute a recorded run again from its settings: its SessionStarted, then its events."""
    s = info.settings
    parent = _parent(store, info)
    spec = WorldSpec.from_dict(s["world"])
    h = hierarchy_at_version(store, parent.name, int(s["teaching_version"]))
    record = rerun(h, spec, info.seed, dict(s))
    started = SessionStarted(info.name, "khepera", info.seed, "run", info.parent, dict(s))
    return [NewEvent(started, 0), *record.events()]


def plot(store: EventStore, info: SessionInfo, stream: list[StoredEvent], out: Path
         ) -> dict[str, Any]:
    """Draw a recorded run from its stored trajectory, as ``run --plot`` drew it."""
    trajectory = Trajectory.from_events(stream)
    if trajectory.end_pose is None:
        raise ValidationError(f"run {info.name!r} was recorded without its trajectory "
                              "(by an older version); run it again to plot it")
    start = WorldSpec.from_dict(info.settings["world"])
    title = run_title(info.name, str(info.settings.get("competence")),
                      [*trajectory.ticks, trajectory.end_tick])
    plot_trajectory(start, trajectory, str(out), title)
    return {"run": info.name, "session": info.parent, "steps": len(trajectory),
            "plot": str(out)}


def _parent(store: EventStore, info: SessionInfo) -> SessionInfo:
    if info.parent is None:
        raise ValidationError(f"run {info.name!r} names no teaching session")
    return store.get_session(info.parent)
