"""``check``: is a database whole? Positions, versions, payloads, projections, and replays.

Every teaching session is replayed in a fresh simulator (``app.replay``): its events, memory and
world checkpoints must be exactly what re-executing its commands gives."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from robota_teach.app.database import projections_of
from robota_teach.app.replay import replay
from robota_teach.core.errors import InvalidEventError, RobotaTeachError
from robota_teach.core.events import decode
from robota_teach.storage.store import EventStore

Progress = Callable[[str, int, int], None]


@dataclass
class CheckReport:
    events: int = 0
    sessions: int = 0
    projections: int = 0
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def to_dict(self) -> dict[str, object]:
        return {"ok": self.ok, "events": self.events, "sessions": self.sessions,
                "projections_checked": self.projections, "problems": self.problems}


def check_database(store: EventStore, progress: Progress | None = None) -> CheckReport:
    report = CheckReport()
    _check_log(store, report)
    sessions = store.list_sessions()
    report.sessions = len(sessions)
    memory = projections_of(store)
    for n, info in enumerate(sessions, start=1):
        if progress is not None:
            progress("projections", n, len(sessions))
        if info.kind != "teaching" or memory.adapter(info.robot) is None:
            continue
        report.projections += 1
        report.problems.extend(f"session {info.name!r}: {p}" for p in _replayed(store, info.name))
    return report


def _replayed(store: EventStore, session: str) -> list[str]:
    """A teaching session against a rebuild of its memory and a full re-simulating replay:
    the regenerated events and world checkpoints must equal the stored ones exactly."""
    try:
        report = replay(store, session, verify=True)
    except RobotaTeachError as exc:
        return [f"cannot be replayed: {exc}"]
    return [p for p in (report.memory, report.divergence, report.world) if p]


def _check_log(store: EventStore, report: CheckReport) -> None:
    """Positions contiguous from 1, versions contiguous per stream, every payload decodes."""
    versions: dict[str, int] = {}
    expected_position = 1
    known = {s.name for s in store.list_sessions()}
    for raw in store.iter_raw():
        report.events += 1
        position, stream, version, event_type, schema_version, payload = raw
        if position != expected_position:
            report.problems.append(f"position {position} follows {expected_position - 1}")
        expected_position = position + 1
        if version != versions.get(stream, 0) + 1:
            report.problems.append(
                f"position {position}: stream {stream!r} version {version} follows "
                f"{versions.get(stream, 0)}"
            )
        versions[stream] = version
        try:
            decode(event_type, schema_version, payload)
        except InvalidEventError as exc:
            report.problems.append(f"position {position}: {exc}")
    for stream in sorted(set(versions) - known):
        report.problems.append(f"stream {stream!r} has events but no session record")
