"""Khepera memories as projections: show at a position, query, diff, retract, replay, import."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import pytest

from robota_teach.app import khepera, memory
from robota_teach.app.database import open_store, projections_of
from robota_teach.core.trajectory import Trajectory
from robota_teach.sim.khepera import STATE_FEATURES
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli


@pytest.fixture
def live_store(db_path: Path):
    with open_store(str(db_path)) as store:
        yield store


def teach_episode(store: EventStore, session: str, label: str, actions: list[str],
                  level: str = "task", goal: bool = True) -> None:
    khepera.learn_start(store, session, level, label)
    for action in actions:
        khepera.mould(store, session, action)
    if goal:
        khepera.goal(store, session)
    khepera.learn_stop(store, session)


def small_session(store: EventStore, name: str = "s", seed: int = 5) -> None:
    khepera.new_session(store, name, seed, "obstacle-room")
    teach_episode(store, name, "Wander", ["forward", "forward", "turn_left", "forward"])


def moulded_rows(store: EventStore, session: str, after: int) -> list[tuple]:
    """(state, action) of every moulding step stored after ``after``, as the table holds them."""
    return [(tuple(e.event.state), e.event.action) for e in store.read_stream(session)
            if e.position > after and e.event_type == "PrimitiveMoulded"]


def test_show_at_a_position_sees_the_table_as_it_was(live_store, db_path) -> None:
    small_session(live_store)
    middle = live_store.head_position()
    teach_episode(live_store, "s", "Wander", ["backward", "turn_right"])
    now = json.loads(cli(db_path, "memory", "show", "s", "Wander", "--json").stdout)
    then = json.loads(cli(db_path, "memory", "show", "s", "Wander", "--at", str(middle),
                          "--json").stdout)
    assert (then["size"], now["size"]) == (5, 8)  # 4 moulds + 1 goal, then 2 moulds + 1 goal
    assert now["rows"][:5] == then["rows"]
    assert set(now["weights"]) == set(now["rows"][0]["features"])
    assert (now["k"], now["k_rule"]) == (1, True)  # the k rule gives 1 below 30 rows


def test_query_explains_the_choice(live_store, db_path) -> None:
    small_session(live_store)
    shown = json.loads(cli(db_path, "memory", "show", "s", "Wander", "--json").stdout)
    first = shown["rows"][0]
    same = [n for n, r in enumerate(shown["rows"]) if r["features"] == first["features"]]
    votes = {}
    for n in same:
        votes[shown["rows"][n]["label"]] = votes.get(shown["rows"][n]["label"], 0) + 1
    state = ",".join(f"{name}={value!r}" for name, value in first["features"].items())
    result = cli(db_path, "memory", "query", "s", "Wander", "--state", state, "--k", "1",
                 "--json")
    data = json.loads(result.stdout)
    assert data["votes"] == votes and data["tie_break"] is None
    assert data["label"] == max(votes, key=votes.__getitem__)
    assert data["k"] == 1 and data["levels"][0]["level"] == 1
    assert data["levels"][0]["distance"] == 0.0 and data["filled"] == {}
    row = data["levels"][0]["rows"][0]
    assert [r["index"] for r in data["levels"][0]["rows"]] == same
    assert row["contributions"] == [0.0] * 11
    bad = cli(db_path, "memory", "query", "s", "Wander", "--state", "speed=3")
    assert bad.exit_code == 1 and "unknown feature 'speed'" in bad.stderr


def test_query_refuses_features_left_out_unless_filled(live_store, db_path) -> None:
    small_session(live_store)
    partial = cli(db_path, "memory", "query", "s", "Wander", "--state", "light_distance=150")
    assert partial.exit_code == 1
    assert partial.stderr.startswith("Error: --state leaves out repulsive_force, ")
    assert "--fill typical" in partial.stderr
    shown = json.loads(cli(db_path, "memory", "show", "s", "Wander", "--json").stdout)
    column = sorted(r["features"]["repulsive_force"] for r in shown["rows"])
    filled = json.loads(cli(db_path, "memory", "query", "s", "Wander", "--state",
                            "light_distance=150", "--fill", "typical", "--json").stdout)
    middle = len(column) // 2
    median = column[middle] if len(column) % 2 else (column[middle - 1] + column[middle]) / 2
    assert filled["filled"]["repulsive_force"] == median
    assert filled["state"]["light_distance"] == 150.0 and "light_distance" not in filled["filled"]
    assert sorted(filled["filled"]) == sorted(set(shown["weights"]) - {"light_distance"})


def test_adding_one_episode_diffs_to_exactly_its_rows(live_store, db_path) -> None:
    small_session(live_store)
    before = live_store.head_position()
    teach_episode(live_store, "s", "Wander", ["backward", "turn_right"], goal=False)
    after = live_store.head_position()
    data = json.loads(cli(db_path, "memory", "diff", "s", "Wander", "--from", str(before),
                          "--to", str(after), "--json").stdout)
    added = [(tuple(r["features"][n] for n in STATE_FEATURES), r["label"])
             for r in data["rows_added"]]
    assert added == moulded_rows(live_store, "s", before)
    assert data["rows_removed"] == []


def test_identical_sessions_diff_to_nothing(live_store, db_path) -> None:
    small_session(live_store, "a", seed=9)
    small_session(live_store, "b", seed=9)
    data = json.loads(cli(db_path, "memory", "diff", "a", "b", "--json").stdout)
    assert all(memory.is_empty_diff(d) for d in data["competences"].values())
    assert cli(db_path, "memory", "diff", "a", "b").stdout == "Wander: no difference (5 rows)\n"


def test_retracting_a_wrong_episode_restores_the_prediction(live_store, db_path) -> None:
    khepera.new_session(live_store, "r", 3, "empty")
    teach_episode(live_store, "r", "Go", ["forward"] * 4, level="behaviour", goal=False)
    state = ",".join(f"{k}={v!r}" for k, v in zip(
        STATE_FEATURES, live_store.read_stream("r")[-2].event.state, strict=True))

    def chosen() -> str:
        return json.loads(cli(db_path, "memory", "query", "r", "Go", "--state", state, "--k", "1",
                              "--json").stdout)["label"]

    assert chosen() == "forward"
    start = live_store.head_position() + 1
    teach_episode(live_store, "r", "Go", ["turn_left"] * 6, level="behaviour", goal=False)
    end = live_store.head_position()
    flipped = chosen()
    result = cli(db_path, "retract", "r", "--from", str(start), "--to", str(end), "--json")
    assert result.exit_code == 0, result.stderr
    assert chosen() == "forward"
    events = json.loads(cli(db_path, "events", "list", "--session", "r", "--json").stdout)
    assert events[-1]["type"] == "EventsRetracted"
    assert len(events) == end - live_store.read_stream("r")[0].position + 2, "log kept whole"
    retraction = events[-1]["position"]
    assert cli(db_path, "restore", "r", str(retraction)).exit_code == 0
    assert chosen() == flipped
    assert cli(db_path, "check").exit_code == 0


def test_bad_retractions_are_refused_and_change_nothing(live_store, db_path) -> None:
    small_session(live_store)
    before = live_store.head_position()
    for args, message in ((["--from", "9", "--to", "3"], "after"),
                          (["--from", "1", "--to", "2"], "first event"),
                          (["--from", "900", "--to", "901"], "beyond the end")):
        result = cli(db_path, "retract", "s", *args)
        assert result.exit_code == 1 and message in result.stderr
    assert live_store.head_position() == before


def test_replay_verifies_and_names_a_tampered_position(live_store, db_path) -> None:
    small_session(live_store)
    ok = cli(db_path, "replay", "s", "--verify", "--json")
    assert ok.exit_code == 0 and json.loads(ok.stdout)["ok"] is True
    target = [e for e in live_store.read_stream("s") if e.event_type == "PrimitiveMoulded"][2]
    with sqlite3.connect(db_path) as conn:
        payload = json.loads(conn.execute("SELECT payload FROM rt_events WHERE position = ?",
                                          (target.position,)).fetchone()[0])
        payload["state"][0] += 1.0
        conn.execute("UPDATE rt_events SET payload = ? WHERE position = ?",
                     (json.dumps(payload, sort_keys=True, separators=(",", ":")),
                      target.position))
    conn.close()
    bad = cli(db_path, "replay", "s", "--verify")
    assert bad.exit_code == 1
    assert f"position {target.position}" in bad.stderr
    assert "field 'state[0]': stored 1.0" in bad.stderr


def test_check_finds_a_projection_that_drifted(live_store, db_path) -> None:
    small_session(live_store)
    assert cli(db_path, "check").exit_code == 0
    with sqlite3.connect(db_path) as conn:
        conn.execute("DELETE FROM rt_events WHERE position = (SELECT max(position) FROM "
                     "rt_events)")
    conn.close()
    result = cli(db_path, "check", "--json")
    assert result.exit_code == 1
    assert any("tracked position" in p for p in json.loads(result.stdout)["problems"])


def test_rebuild_gives_the_projection_back(live_store, db_path) -> None:
    small_session(live_store)
    before = projections_of(live_store).state_at("s")[0].hierarchy.summary()
    with sqlite3.connect(db_path) as conn:
        conn.execute("DELETE FROM rt_projections")
        conn.execute("DELETE FROM rt_checkpoints")
    conn.close()
    assert cli(db_path, "check").exit_code == 1
    assert cli(db_path, "rebuild").exit_code == 0
    assert cli(db_path, "check").exit_code == 0
    with open_store(str(db_path)) as fresh:
        assert projections_of(fresh).state_at("s")[0].hierarchy.summary() == before


def test_run_uses_the_memory_without_a_retracted_episode(live_store, db_path) -> None:
    khepera.new_session(live_store, "r", 3, "empty")
    teach_episode(live_store, "r", "Go", ["forward"] * 4, level="behaviour", goal=False)
    start = live_store.head_position() + 1
    teach_episode(live_store, "r", "Go", ["turn_left"] * 8, level="behaviour", goal=False)
    end = live_store.head_position()

    def first_actions() -> list[str]:
        result = cli(db_path, "run", "r", "--steps", "5", "--json")
        assert result.exit_code == 0, result.stderr
        run = json.loads(result.stdout)["run"]
        return Trajectory.from_events(live_store.read_stream(run)).primitives

    before = first_actions()
    assert cli(db_path, "retract", "r", "--from", str(start), "--to", str(end)).exit_code == 0
    assert set(first_actions()) == {"forward"} != set(before)


def test_a_khepera_table_exports_its_state_feature_names(live_store, db_path, tmp_path) -> None:
    small_session(live_store)
    out = tmp_path / "wander.data"
    assert cli(db_path, "memory", "export", "s", "Wander", "--format", "c45", "-o",
               str(out)).exit_code == 0
    names = out.with_suffix(".names").read_text(encoding="utf-8")
    for feature in STATE_FEATURES:
        assert f"{feature}:" in names
    assert len(out.read_text(encoding="utf-8").splitlines()) == 5
    assert cli(db_path, "memory", "import", str(out), "--session", "copy",
               "--competence", "Wander").exit_code == 0
    shown = json.loads(cli(db_path, "memory", "show", "copy", "Wander", "--json").stdout)
    assert list(shown["weights"]) == sorted(STATE_FEATURES)  # names came from the .names file


def test_teaching_after_a_retraction_no_longer_offers_the_retracted_competence(
    live_store, db_path
) -> None:
    khepera.new_session(live_store, "t", 2, "empty")
    start = live_store.head_position() + 1
    teach_episode(live_store, "t", "Wrong", ["forward", "turn_left"], level="sequence",
                  goal=False)
    end = live_store.head_position()
    assert cli(db_path, "retract", "t", "--from", str(start), "--to", str(end)).exit_code == 0
    result = cli(db_path, "mould", "t", "Wrong")
    assert result.exit_code == 1 and "unknown action 'Wrong'" in result.stderr
    assert cli(db_path, "mould", "t", "forward").exit_code == 0
    assert cli(db_path, "replay", "t", "--verify").exit_code == 0
