"""The live teaching session: one open, many acts, each one append; the same events as commands."""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from robota_teach.app import khepera, robota
from robota_teach.app import world_checkpoints as checkpoints
from robota_teach.app.database import open_store, projections_of
from robota_teach.app.integrity import check_database
from robota_teach.app.live import KheperaLive, RobotaLive, open_live
from robota_teach.app.replay import replay
from robota_teach.core.errors import ConcurrencyConflictError, ValidationError
from robota_teach.core.events import decode
from robota_teach.core.khepera.events import CompetenceExecuted
from robota_teach.core.retraction import EventsRetracted
from robota_teach.storage.store import EventStore

KheperaScript = list[Callable[[Any], Any]]


def khepera_script() -> KheperaScript:
    """Acts of every kind; each takes the live session or the app module + store pair."""
    return [
        lambda s: s.scaffold("robot-move", {"x": 30.0, "y": 30.0, "heading": 3.0}),
        lambda s: s.learn_start("sequence", "Spin"),
        lambda s: s.mould("turn_left", 3),
        lambda s: s.learn_stop(),
        lambda s: s.learn_start("task", "Avoid"),
        lambda s: s.mould("forward", 2),
        lambda s: s.mould("turn_right", 1, True),
        lambda s: s.mould("Spin"),
        lambda s: s.goal(),
        lambda s: s.negative("forward", "backward"),
        lambda s: s.learn_stop(),
        lambda s: s.scaffold("lamp", {"on": True}),
        lambda s: s.mould("forward", 4),
        lambda s: s.scaffold("object-place", {"id": "can", "material": "plastic", "x": 60.0,
                                               "y": 20.0}),
        lambda s: s.mould("Avoid"),
        lambda s: s.learn_start("behaviour", "Wander", 1),
        lambda s: s.mould("forward", 3),
        lambda s: s.mould("Avoid"),
        lambda s: s.learn_stop(),
        lambda s: s.mould("lower_arm"),
        lambda s: s.mould("close_gripper"),
        lambda s: s.scaffold("object-remove", {"id": "can"}),
        lambda s: s.mould("backward", 5, True),
    ]


class Commands:
    """The app functions the CLI calls, with the live session's act signatures."""

    def __init__(self, store: EventStore, name: str) -> None:
        self.store, self.name = store, name

    def __getattr__(self, act: str) -> Callable[..., Any]:
        function = getattr(khepera, act)
        return lambda *args: function(self.store, self.name, *args)


def rows(store: EventStore, name: str) -> list[tuple[str, int, str, int]]:
    """The stored rows of a session minus their wall-clock times."""
    return [(r.event_type, r.schema_version, r.payload, r.tick) for r in store.read_raw(name)]


def new_khepera(store: EventStore, name: str) -> None:
    khepera.new_session(store, name, 3, "light-room")


@pytest.fixture
def store(tmp_path: Path):  # type: ignore[no-untyped-def]
    with open_store(str(tmp_path / "live.db")) as s:
        yield s


def test_a_live_session_stores_the_same_bytes_as_commands(store: EventStore) -> None:
    new_khepera(store, "live")
    new_khepera(store, "cli")
    live = KheperaLive.open(store, "live")
    for act in khepera_script():
        act(live)
        act(Commands(store, "cli"))
    assert rows(store, "live")[1:] == rows(store, "cli")[1:]
    assert live.version == store.stream_version("live") == len(rows(store, "live"))
    assert check_database(store).ok
    assert replay(store, "live").ok


def test_an_act_reports_pose_named_features_changes_and_stored_positions(
    store: EventStore
) -> None:
    new_khepera(store, "k")
    live = KheperaLive.open(store, "k")
    live.learn_start("task", "T")
    before = live.features
    result = live.mould("forward", 2)
    assert [s.type for s in result.stored] == ["PrimitiveMoulded", "PrimitiveMoulded"]
    assert [s.position for s in result.stored] == [store.head_position() - 1,
                                                   store.head_position()]
    assert [s.primitive for s in result.steps] == ["forward", "forward"]
    assert result.pose == live.pose and result.features == live.features
    assert list(result.features) == list(khepera_feature_names())
    assert result.changed == {k: (before[k], v) for k, v in live.features.items()
                              if before[k] != v}
    assert result.learning == "T" and result.level == "task" and not result.warnings
    data = result.to_dict()
    assert data["events"] == 2 and data["stored"][1]["position"] == store.head_position()
    assert data["pose"]["heading_deg"] == pytest.approx(0.0, abs=5)


def khepera_feature_names() -> tuple[str, ...]:
    from robota_teach.sim.khepera import STATE_FEATURES

    return STATE_FEATURES


def test_pushing_into_an_obstacle_is_reported(store: EventStore) -> None:
    new_khepera(store, "k")
    live = KheperaLive.open(store, "k")
    live.scaffold("robot-move", {"x": 40.0, "y": 52.0, "heading": 1.5708})  # facing the wall
    result = live.mould("forward", 12)
    assert result.collisions > 0
    assert any(w.startswith("blocked:") for w in result.warnings)
    assert any(w.startswith("obstacle very close:") for w in result.warnings)
    assert result.features["repulsive_force"] >= 1000


def test_a_failed_act_stores_nothing_and_the_next_acts_are_unaffected(store: EventStore) -> None:
    new_khepera(store, "a")
    new_khepera(store, "b")
    live = KheperaLive.open(store, "a")
    other = KheperaLive.open(store, "b")
    for session in (live, other):
        session.learn_start("task", "T")
        session.mould("forward")
    before = rows(store, "a")
    for bad, message in ((lambda: live.mould("fly"), "unknown action"),
                         (lambda: live.learn_start("task", "U"), "already learning"),
                         (lambda: live.scaffold("robot-move", {"x": -1.0, "y": 2.0,
                                                               "heading": 0.0}), "outside|overl"),
                         (lambda: live.negative("forward", "forward"), "must correct")):
        with pytest.raises(ValidationError, match=message):
            bad()
        assert rows(store, "a") == before
    for session in (live, other):
        session.mould("turn_left", 2)
        session.goal()
    assert rows(store, "a")[1:] == rows(store, "b")[1:]


def test_a_stale_session_is_refused_and_catches_up(store: EventStore) -> None:
    new_khepera(store, "k")
    live = KheperaLive.open(store, "k")
    live.learn_start("task", "T")
    khepera.mould(store, "k", "forward")  # another command appends meanwhile
    with pytest.raises(ConcurrencyConflictError):
        live.mould("turn_left")
    live.mould("turn_left")  # rebuilt from the store after the failure
    assert [e.event_type for e in store.read_stream("k")][-2:] == ["PrimitiveMoulded"] * 2
    khepera.goal(store, "k")
    assert [e.event_type for e in live.sync()] == ["GoalMarked"]
    assert live.hierarchy.competences["T"].goals == 1
    live.learn_stop()
    assert replay(store, "k").ok


def test_execute_step_by_step_can_be_stopped_and_replays(store: EventStore) -> None:
    new_khepera(store, "k")
    live = KheperaLive.open(store, "k")
    live.learn_start("behaviour", "Go")
    live.mould("forward", 3)
    live.mould("turn_left")
    live.learn_stop()
    seen = []

    def watch(step: Any) -> bool:
        seen.append((step.index, step.primitive, step.pose))
        return step.index < 5

    result = live.execute("Go", watch=watch)
    assert [n for n, _, _ in seen] == [1, 2, 3, 4, 5] and result.stopped
    assert seen[-1][2] == result.pose
    last = store.read_stream("k")[-1].event
    assert isinstance(last, CompetenceExecuted) and last.stopped
    assert len(last.executed) == 5
    full = live.execute("Go")
    assert not full.stopped and len(full.steps) == 400  # a behaviour runs to its budget
    assert replay(store, "k").ok


def test_request_stop_stops_a_running_execution(store: EventStore) -> None:
    new_khepera(store, "k")
    live = KheperaLive.open(store, "k")
    live.learn_start("behaviour", "Go")
    live.mould("forward")
    live.learn_stop()

    def watch(step: Any) -> None:
        if step.index == 7:
            live.request_stop()

    assert len(live.execute("Go", watch=watch).steps) == 7
    assert replay(store, "k").ok


def test_an_old_competence_execution_reads_as_not_stopped() -> None:
    payload = json.dumps({"action": "Go", "continuous": False, "state": [0.0] * 11,
                          "executed": ["forward"], "capped": False})
    event = decode("CompetenceExecuted", 1, payload)
    assert isinstance(event, CompetenceExecuted) and event.stopped is False


def test_a_retraction_through_the_live_session_changes_what_the_robot_does(
    store: EventStore
) -> None:
    khepera.new_session(store, "k", 3, "empty")
    live = KheperaLive.open(store, "k")
    live.learn_start("behaviour", "Go")
    live.mould("forward", 4)
    live.learn_stop()
    live.learn_start("behaviour", "Go")
    episode = live.mould("turn_left", 8)
    live.learn_stop()
    first, last = episode.stored[0].version, live.version
    before = live.execute("Go", watch=lambda s: s.index < 6)
    assert "turn_left" in {s.primitive for s in before.steps}
    live.append_bookkeeping([EventsRetracted(first, last, "wrong turns")])
    assert live.hierarchy.competences["Go"].rows == 4
    after = live.execute("Go", watch=lambda s: s.index < 6)
    assert {s.primitive for s in after.steps} == {"forward"}
    assert check_database(store).ok and replay(store, "k").ok
    with pytest.raises(ValidationError, match="not a retraction"):
        live.append_bookkeeping([CompetenceExecuted("x", False, (0.0,) * 11)])


def test_the_projection_adopts_the_live_fold_and_equals_a_rebuild(store: EventStore) -> None:
    new_khepera(store, "k")
    live = KheperaLive.open(store, "k")
    for act in khepera_script():
        act(live)
    assert projections_of(store).difference_from_rebuild("k") is None
    assert live.hierarchy is projections_of(store).live_state("k").hierarchy


# ---- resuming from world checkpoints ---------------------------------------------------------

def teach_in_two_parts(store: EventStore, name: str, script: KheperaScript, split: int) -> None:
    first = KheperaLive.open(store, name)
    for act in script[:split]:
        act(first)
    second = KheperaLive.open(store, name)  # resumes from the latest world checkpoint
    assert not second.notes
    for act in script[split:]:
        act(second)


@pytest.mark.parametrize("every", [3])
def test_resuming_from_a_checkpoint_gives_the_events_of_resuming_from_the_start(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, every: int
) -> None:
    script = khepera_script()
    with open_store(str(tmp_path / "reference.db")) as reference:
        new_khepera(reference, "k")
        monkeypatch.setitem(checkpoints.EVERY, "khepera", 10**9)  # no checkpoint: from start
        teach_in_two_parts(reference, "k", script, 0)
        assert reference.nearest_checkpoint("world:k", at=10**9) is None
        expected = rows(reference, "k")
    monkeypatch.setitem(checkpoints.EVERY, "khepera", every)
    for split in range(1, len(script)):
        with open_store(str(tmp_path / f"split{split}.db")) as store:
            new_khepera(store, "k")
            teach_in_two_parts(store, "k", script, split)
            assert rows(store, "k") == expected, f"split at act {split}"
            assert store.nearest_checkpoint("world:k", at=10**9) is not None
            assert checkpoints.problems(store, "k") == []


def test_a_damaged_checkpoint_is_reported_and_replayed_around(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(checkpoints.EVERY, "khepera", 1)
    db = tmp_path / "k.db"
    script = khepera_script()
    with open_store(str(db)) as store:
        new_khepera(store, "k")
        new_khepera(store, "ref")
        teach_in_two_parts(store, "ref", script, 0)
        live = KheperaLive.open(store, "k")
        for act in script[:10]:
            act(live)
        position = store.head_position()
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE rt_checkpoints SET state = replace(state, '\"tick\":', "
                     "'\"tick\":1') WHERE projection = 'world:k' AND position = ?", (position,))
    conn.close()
    with open_store(str(db)) as store:
        problems = checkpoints.problems(store, "k")
        assert len(problems) == 1 and "digest mismatch" in problems[0]
        live = KheperaLive.open(store, "k")
        assert any("digest mismatch" in n and "from its start" in n for n in live.notes)
        for act in script[10:]:
            act(live)
        assert rows(store, "k")[1:] == rows(store, "ref")[1:]
        assert checkpoints.problems(store, "k") == [problems[0]]  # the bad row stays reported


def test_a_checkpoint_of_another_history_is_not_trusted(store: EventStore,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(checkpoints.EVERY, "khepera", 1)
    new_khepera(store, "k")
    live = KheperaLive.open(store, "k")
    live.mould("forward")
    row = store.nearest_checkpoint("world:k", at=store.head_position())
    assert row is not None
    with store.transaction() as conn:  # the same checkpoint filed after another event
        store.save_checkpoint(conn, "world:k", 1, row[1])
    assert any("another event" in p for p in checkpoints.problems(store, "k"))


# ---- Robota ----------------------------------------------------------------------------------

def robota_script() -> list[Callable[[Any], Any]]:
    return [
        lambda s: s.show("hand-left"),
        lambda s: s.wait(10),
        lambda s: s.press(2),
        lambda s: s.record(2, "hello"),
        lambda s: s.wait(30),
        lambda s: s.touch("mouth"),
        lambda s: s.tilt(),
        lambda s: s.wait(3),
        lambda s: s.tilt("vertical"),
        lambda s: s.show("look-right"),
        lambda s: s.press(2),
        lambda s: s.wait(200),
        lambda s: s.show("hand-left"),
        lambda s: s.wait(12),
    ]


class RobotaCommands:
    def __init__(self, store: EventStore, name: str) -> None:
        self.store, self.name = store, name

    def __getattr__(self, act: str) -> Callable[..., Any]:
        function = getattr(robota, act)
        return lambda *args: function(self.store, self.name, *args)


def test_a_live_doll_stores_the_same_bytes_as_commands(store: EventStore) -> None:
    robota.new_session(store, "live", 0)
    robota.new_session(store, "cli", 0)
    live = open_live(store, "live")
    assert isinstance(live, RobotaLive)
    for act in robota_script():
        act(live)
        act(RobotaCommands(store, "cli"))
    assert rows(store, "live")[1:] == rows(store, "cli")[1:]
    assert check_database(store).ok and replay(store, "live").ok


def test_a_doll_act_reports_what_happened_in_tick_order(store: EventStore) -> None:
    robota.new_session(store, "d", 0)
    live = RobotaLive.open(store, "d")
    result = live.show("hand-left")
    assert [(d.kind, d.unit, d.value) for d in result.timeline] == [
        ("sensor", "ir:chest_right", 1)]
    assert result.tick == 0 and result.clock == 1
    later = live.wait(20)
    happened = [(d.kind, d.unit, d.value) for d in later.timeline]
    assert ("actuator", "motor:arm_right", 1) in happened  # it mirrors the movement
    assert happened.index(("actuator", "motor:arm_right", 1)) < happened.index(
        ("actuator", "motor:arm_right", 0))  # and the arm comes down again
    ticks = [d.tick for d in later.timeline]
    assert ticks == sorted(ticks) and later.clock == 21
    assert later.to_dict()["actuators"][0] == {"tick": ticks[happened.index(
        ("actuator", "motor:arm_right", 1))], "unit": "motor:arm_right", "value": 1}


@pytest.mark.parametrize("every", [1, 7])
def test_a_doll_resumed_from_a_checkpoint_gives_the_events_of_the_start(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, every: int
) -> None:
    script = robota_script()
    with open_store(str(tmp_path / "reference.db")) as reference:
        robota.new_session(reference, "d", 0)
        monkeypatch.setitem(checkpoints.EVERY, "robota", 10**9)
        live = RobotaLive.open(reference, "d")
        for act in script:
            act(live)
        expected = rows(reference, "d")
    monkeypatch.setitem(checkpoints.EVERY, "robota", every)
    for split in range(1, len(script)):
        with open_store(str(tmp_path / f"split{split}.db")) as store:
            robota.new_session(store, "d", 0)
            first = RobotaLive.open(store, "d")
            for act in script[:split]:
                act(first)
            second = RobotaLive.open(store, "d")
            assert not second.notes
            for act in script[split:]:
                act(second)
            assert rows(store, "d") == expected, f"split at act {split}"
            assert checkpoints.problems(store, "d") == []


def test_replay_and_check_compare_each_world_checkpoint_with_the_replayed_world(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(checkpoints.EVERY, "khepera", 4)
    db = tmp_path / "k.db"
    with open_store(str(db)) as store:
        new_khepera(store, "k")
        live = KheperaLive.open(store, "k")
        for act in khepera_script():
            act(live)
        assert replay(store, "k").ok
        rows_ = checkpoints.rows(store, "k")
        position, text = rows_[len(rows_) // 2]
    forged = json.loads(text)
    forged["world"]["pose"][0] += 0.5  # a sound row (digest redone) of a world that never was
    body = checkpoints.canonical_json(forged["world"]).encode("utf-8")
    forged["digest"] = checkpoints.hashlib.sha256(body).hexdigest()
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE rt_checkpoints SET state = ? WHERE projection = 'world:k' AND "
                     "position = ?", (checkpoints.canonical_json(forged), position))
    conn.close()
    with open_store(str(db)) as store:
        assert checkpoints.problems(store, "k") == []  # only a replay can tell
        report = replay(store, "k")
        assert not report.ok and report.world == (
            f"world checkpoint at position {position} differs from the regenerated world at "
            "/pose[0]")
        assert any("differs from the regenerated world" in p
                   for p in check_database(store).problems)


def test_an_undo_through_the_live_session_stores_what_the_undo_command_stores(
    store: EventStore
) -> None:
    from robota_teach.app import episodes

    for name in ("live", "cli"):
        new_khepera(store, name)
    live = KheperaLive.open(store, "live")
    script = khepera_script()[:9]
    for act in script:
        act(live)
        act(Commands(store, "cli"))
    episodes.undo(store, "live", append=live.append_bookkeeping)
    episodes.undo(store, "cli")
    assert live.hierarchy.competences["Avoid"].goals == 0  # the goal was taken back
    for act in khepera_script()[9:11]:
        act(live)
        act(Commands(store, "cli"))
    assert rows(store, "live")[1:] == rows(store, "cli")[1:]
    assert replay(store, "live").ok and check_database(store).ok
