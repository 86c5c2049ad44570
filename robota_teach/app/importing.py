"""``import``: a session exported by ``export`` comes in whole, checked, or not at all.

Beyond the line-by-line checks of :mod:`robota_teach.storage.transfer`, a teaching session must
be usable once stored: its events must fold into its robot's memory (what ``memory show``,
``check`` and ``rebuild`` do) and its teaching commands must re-execute to the very events it
holds (what every teaching command and ``replay --verify`` do). Both are tried on the file's
events before the transaction that stores them.
"""

from __future__ import annotations

from collections.abc import Iterable

from robota_teach.app.projections import adapter_for
from robota_teach.app.replay import first_divergence
from robota_teach.app.robots import robot_support
from robota_teach.core.errors import DATA_ERRORS, RobotaTeachError, ValidationError
from robota_teach.core.events import StoredEvent
from robota_teach.core.retraction import effective_events
from robota_teach.storage.store import EventStore, SessionInfo
from robota_teach.storage.transfer import SessionExport, read_export, store_export


def import_session(store: EventStore, lines: Iterable[str], source: str) -> SessionInfo:
    """Check a whole export (lines, fold, replay), then store it in one transaction."""
    export = read_export(lines, source)
    check_usable(export)
    return store_export(store, export)


def check_usable(export: SessionExport) -> None:
    """Refuse a teaching session whose events do not fold or do not replay to themselves."""
    if export.info.kind != "teaching":
        return
    stored = [event for _, event in export.placed(0)]
    line_of = {event.position: item.line for event, item in zip(stored, export.events,
                                                                 strict=True)}
    _check_fold(export, stored, line_of)
    _check_replay(export, stored)


def _check_fold(export: SessionExport, stored: list[StoredEvent], line_of: dict[int, int]
                ) -> None:
    adapter = adapter_for(export.info.robot)
    if adapter is None:
        return
    state = adapter.start()
    for event in effective_events(stored):
        try:
            state = adapter.apply(state, event)
        except DATA_ERRORS as exc:
            raise ValidationError(
                f"{export.source} line {line_of[event.position]}: {event.event_type} does not "
                f"fit the session's memory: {_reason(exc)}"
            ) from None
    try:
        adapter.load(adapter.dump(state))
    except DATA_ERRORS as exc:
        raise ValidationError(f"{export.source}: the session's memory cannot be stored: "
                              f"{_reason(exc)}") from None


def _check_replay(export: SessionExport, stored: list[StoredEvent]) -> None:
    module = robot_support(export.info.robot).replay()
    try:
        divergence = first_divergence(stored, module.regenerate(stored, None))
    except DATA_ERRORS as exc:
        divergence = _reason(exc)
    if divergence:
        raise ValidationError(
            f"{export.source}: the session's teaching does not re-execute to the events it "
            f"holds ({divergence}); positions count from 1 at the session's first event"
        )


def _reason(exc: BaseException) -> str:
    if isinstance(exc, RobotaTeachError):
        return str(exc)
    detail = str(exc) or type(exc).__name__
    return f"{type(exc).__name__}: {detail}" if isinstance(exc, KeyError) else detail
