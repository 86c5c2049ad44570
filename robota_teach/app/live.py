"""Live teaching sessions: a session opened once, kept in memory, taught act by act.

A live session holds the robot's world, its learned memory and the stream version. Each act
simulates, validates, appends its events in ONE ``store.append(..., expected_version=...)``
(with a world checkpoint in the same transaction when one is due), lets the memory projection
fold them, and returns a result describing what happened. Nothing is re-simulated per act, so
an act costs the same at the 100th event as at the 10,000th. The CLI teaching commands open a
live session, do one act and print its result; a console keeps one open. Both go through the
same code, so a session taught either way has the same events, byte for byte.

Opening::

    from robota_teach.app.live import open_live
    live = open_live(store, "k1")        # KheperaLive or RobotaLive, by the session's robot

Opening resumes from the session's latest world checkpoint and replays only the events after
it (a damaged or foreign checkpoint is skipped: the session is replayed from its start, and
``live.notes`` says so). ``store`` should come from ``app.database.open_store`` (memory
projections attached; they are attached on first use otherwise).

Khepera (``KheperaLive``) acts, each returning a ``KheperaAct``::

    live.mould(action, times=1, continuous=False)   # a moulding step, or intermediate mode
    live.learn_start(level, label, k=None)          # level: sequence, task or behaviour
    live.learn_stop()
    live.goal()
    live.negative(rejected, action, continuous=False)
    live.scaffold(change, details)   # change: object-place, object-remove, lamp, robot-move,
                                     # container-place, container-remove (details as the
                                     # ScaffoldChanged event: {"on": True}, {"x":..,"y":..,
                                     # "heading": radians}, {"id":..,"material":..,"x":..,"y":..})
    live.execute(action, continuous=False, watch=None)

``execute`` runs a primitive or learned competence step by step: ``watch(step)`` is called
after every primitive with an ``ExecutionStep`` (index, primitive, chain, collided, pose, state,
features); returning False stops it there, as does ``live.request_stop()`` from another thread
(a UI runs ``execute`` in a worker thread). One ``CompetenceExecuted`` is appended when the
execution ends or stops (``stopped`` true when it was cut short), so replay re-runs exactly
the primitives that ran.

A ``KheperaAct`` has ``session``, ``act``, ``stored`` (``StoredInfo``: position, version, type,
tick of each event appended), ``pose`` (``PoseInfo``: x, y, heading in radians), ``state`` and
``features`` (the 11 state features by name), ``changed`` (feature -> (before, after)),
``steps`` (``StepInfo`` per primitive run: primitive, collided, ticks, grasped, dropped),
``collisions``, ``warnings`` (a blocked step; an obstacle within about 1 cm), ``learning`` and
``level`` (the competence being learned, or None), ``tick``, ``stopped``; ``to_dict()`` is the
``--json`` form. Read-only views: ``live.sim`` (ground truth), ``live.hierarchy``, ``live.pose``,
``live.features``, ``live.view()`` (a dict of everything a status display shows).

Robota (``RobotaLive``) acts, each returning a ``RobotaAct``::

    live.press(key); live.touch(switch); live.show(move); live.tilt(posture=None)
    live.record(key, text); live.wait(ticks)
    live.erase(modality_a, modality_b); live.load_knowledge(name, data)

``wait(n)`` lets n ticks of 50 ms pass: a UI runs the doll in real time by calling it with the
ticks elapsed (pause: stop calling; step: ``wait(1)``). A ``RobotaAct`` has ``session``, ``act``,
``stored``, ``tick`` (when the act happened), ``clock`` (the doll's clock after it) and
``timeline``: every detector, actuator and loudspeaker event the act caused, in tick order
(``DollEvent``: tick, kind sensor/actuator/sound, unit, value). ``live.view()``: clock, posture,
bits on, sound slots, strongest learned connections; ``live.world`` is the simulated doll.

Both kinds:

- ``live.version``: the stream version the next append must follow.
- An act that fails raises (``ValidationError`` etc.) and stores nothing; the session is then
  rebuilt from the store before the next act, so a half-done act leaves no trace in memory.
  Acts are not re-entrant: an act while another runs raises ``ValidationError``.
- ``live.append_bookkeeping(events)``: append retractions/restores (``EventsRetracted``,
  ``RetractionRestored``, already validated by the caller) through the session: its memory
  follows at once (this is how an undo key retracts the last act).
- ``live.sync()``: after someone else appended to the session (another command, an undo
  function given the store), catch up with those events; returns them.
- ``live.reload()``: rebuild everything from the store.
"""

from __future__ import annotations

from robota_teach.app.live_khepera import ExecutionStep, KheperaLive, Watcher
from robota_teach.app.live_report import (
    DollEvent,
    KheperaAct,
    PoseInfo,
    RobotaAct,
    StepInfo,
    StoredInfo,
)
from robota_teach.app.live_robota import RobotaLive
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore

__all__ = [
    "DollEvent",
    "ExecutionStep",
    "KheperaAct",
    "KheperaLive",
    "PoseInfo",
    "RobotaAct",
    "RobotaLive",
    "StepInfo",
    "StoredInfo",
    "Watcher",
    "open_live",
]


def open_live(store: EventStore, session: str) -> KheperaLive | RobotaLive:
    """The live session of teaching session ``session``, whichever robot it teaches."""
    info = store.get_session(session)
    if info.robot == "khepera":
        return KheperaLive(store, info)
    if info.robot == "robota":
        return RobotaLive(store, info)
    raise ValidationError(f"session {session!r} is a {info.robot} session; live teaching "
                          "serves khepera and robota sessions (teach a wheeled one with "
                          "radio, drive and wait)")
