"""Robota through the app and the CLI: verbs, bad input, wiring, transfer, determinism."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robota_teach.app import robota as app
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.core.robota import fold
from robota_teach.core.robota.events import ActuatorChanged, ConnectionsErased, KnowledgeLoaded
from robota_teach.sim.robota.world import RobotaWorld
from tests.cli_helpers import cli
from tests.png_checks import assert_png_drawing

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"


def rises(result: dict) -> list[str]:
    return [a["unit"] for a in result["actuators"] if a["value"] == 1]


def test_verbs_record_detector_events_and_the_doll_mirrors(store):
    app.new_session(store, "s", seed=3)
    shown = app.show(store, "s", "hand-left")
    assert shown["sensors"] == [{"tick": 0, "unit": "ir:chest_right", "value": 1}]
    waited = app.wait(store, "s", 20)
    assert rises(waited) == ["motor:arm_right"]
    assert app.touch(store, "s", "foot_left")["sensors"][0]["unit"] == "switch:foot_left"
    assert app.tilt(store, "s")["sensors"][-1]["unit"] == "tilt:horizontal"
    app.record(store, "s", "2", "hello")
    assert app.press(store, "s", 2)["sensors"][0]["unit"] == "key:2"
    types = [e.event_type for e in store.read_stream("s")]
    assert types[0] == "SessionStarted" and "SoundRecorded" in types


@pytest.mark.parametrize("call, message", [
    (lambda s: app.press(s, "s", "9"), "valid keys are 1 to 8"),
    (lambda s: app.press(s, "s", "x"), "valid keys are 1 to 8"),
    (lambda s: app.touch(s, "s", "knee"), "foot_left, foot_right, hand_left, hand_right, mouth"),
    (lambda s: app.show(s, "s", "jump"), "hand-left, hand-right, look-left, look-right"),
    (lambda s: app.tilt(s, "s", "upside-down"), "horizontal, vertical"),
    (lambda s: app.wait(s, "s", 0), "ticks must be"),
    (lambda s: app.record(s, "s", 1, "  "), "needs some text"),
    (lambda s: app.drama_erase(s, "s", "ir", "smell"), "valid modalities"),
    (lambda s: app.run(s, "s", "sing:loud", None), "unknown trigger"),
])
def test_bad_input_raises_and_leaves_the_store_unchanged(store, call, message):
    app.new_session(store, "s", seed=0)
    app.show(store, "s", "look-left")
    before = [(e.event_type, e.tick) for e in store.read_stream("s")]
    with pytest.raises(ValidationError, match=message):
        call(store)
    assert [(e.event_type, e.tick) for e in store.read_stream("s")] == before
    assert [s.name for s in store.list_sessions()] == ["s"]


def test_bad_knowledge_file_is_refused_without_change(store, tmp_path):
    app.new_session(store, "s", seed=0)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "drama-knowledge", "version": 1, "decay": 0.5}))
    version = store.stream_version("s")
    with pytest.raises(ValidationError):
        app.drama_load(store, "s", bad)
    with pytest.raises(ValidationError):
        app.drama_load(store, "s", tmp_path / "missing.json")
    assert store.stream_version("s") == version


def test_commands_refuse_a_session_of_another_robot_or_a_missing_one(store):
    store.create_session("k", "khepera", 0, settings={})
    with pytest.raises(ValidationError, match="khepera session"):
        app.press(store, "k", 1)
    with pytest.raises(NotFoundError):
        app.press(store, "nobody", 1)


def test_erasing_the_imitation_stops_mirroring_and_loading_it_back_restores_it(store, tmp_path):
    app.new_session(store, "s", seed=0)
    wiring = tmp_path / "wiring.json"
    app.drama_export(store, "s", wiring)
    app.drama_erase(store, "s", "ir", "motor")
    app.show(store, "s", "hand-right")
    assert rises(app.wait(store, "s", 20)) == []
    app.drama_load(store, "s", wiring)
    app.show(store, "s", "hand-right")
    assert rises(app.wait(store, "s", 20)) == ["motor:arm_left"]
    events = [e.event for e in store.read_stream("s")]
    assert ConnectionsErased("ir", "motor") in events
    assert any(isinstance(e, KnowledgeLoaded) and e.source == "wiring.json" for e in events)


def test_a_trained_network_loaded_into_a_new_session_retrieves_the_same(store, tmp_path):
    app.run_lesson(store, LESSONS / "robota-sequences.toml", "teacher", seed=1)
    knowledge = tmp_path / "k.json"
    app.drama_export(store, "teacher", knowledge)
    app.new_session(store, "pupil", seed=9, keys=8)
    app.drama_load(store, "pupil", knowledge)
    for key in range(1, 9):
        taught = app.run(store, "teacher", f"key:{key}", None)["actions"]
        copied = app.run(store, "pupil", f"key:{key}", None)["actions"]
        assert taught and copied == taught
    assert app.run(store, "pupil", "key:1", None)["run"] == "pupil.run9"  # a session per run


def test_same_seed_gives_byte_identical_matrices_after_a_rebuild(store, tmp_path):
    other = type(store).open(str(tmp_path / "other.db"))
    for db in (store, other):
        app.run_lesson(db, LESSONS / "robota-sentences.toml", "s", seed=4)
        app.show(db, "s", "look-left")
    rebuilt = [RobotaWorld.replay(db.read_stream("s")).matrices_bytes() for db in (store, other)]
    folded = fold.fold(store.read_stream("s")).net.matrices_bytes()
    assert rebuilt[0] == rebuilt[1] == folded
    payloads = [[(e.event_type, e.tick, e.event) for e in db.read_stream("s")]
                for db in (store, other)]
    assert payloads[0] == payloads[1]
    other.close()


def test_the_fold_matches_the_live_doll_across_many_small_commands(store):
    app.new_session(store, "s", seed=0)
    for move in ("hand-left", "look-right", "hand-right"):
        app.show(store, "s", move)
        app.wait(store, "s", 13)
    app.press(store, "s", 4)
    app.wait(store, "s", 500)
    app.press(store, "s", 4)
    stream = store.read_stream("s")
    state = fold.FoldState()
    for stored in stream:
        fold.apply(state, stored)
    fold.finish(state)
    assert state.net.matrices_bytes() == RobotaWorld.replay(stream).matrices_bytes()
    assert any(isinstance(e.event, ActuatorChanged) for e in stream)


def test_run_records_its_own_session_and_plots(store, tmp_path):
    app.run_lesson(store, LESSONS / "robota-sentences.toml", None, None)
    result = app.run(store, "robota-sentences", "touch:mouth", tmp_path / "run.png")
    assert [w["word"] for w in result["words"]] == ["you", "touch", "my", "mouth"]
    assert [s["text"] for s in result["slots_played"]] == ["you", "touch", "my", "mouth"]
    assert_png_drawing(tmp_path / "run.png")
    info = store.get_session(result["run"])
    assert (info.kind, info.parent) == ("run", "robota-sentences")
    with pytest.raises(ValidationError, match="recorded run"):
        app.press(store, result["run"], 1)
    types = {e.event_type for e in store.read_stream(result["run"])}
    assert {"SwitchTouched", "SensorChanged", "SoundPlayed"} <= types


def test_cli_verbs_drama_show_and_errors(tmp_path):
    db = tmp_path / "c.db"
    assert cli(db, "session", "new", "c", "--robot", "robota", "--keys", "10").exit_code == 0
    shown = cli(db, "show", "c", "hand-left", "--json")
    assert json.loads(shown.stdout)["sensors"][0]["unit"] == "ir:chest_right"
    assert cli(db, "wait", "c", "30").exit_code == 0
    bad = cli(db, "press", "c", "11")
    assert bad.exit_code == 1
    assert bad.stderr.strip() == "Error: unknown key '11': valid keys are 1 to 10"
    out = cli(db, "drama", "show", "c", "--json", "--plot", str(tmp_path / "h.png"))
    data = json.loads(out.stdout)
    fixed = {(c["src"], c["dst"]) for c in data["strongest"] if c["fixed"]}
    assert ("ir:chest_right", "motor:arm_right") in fixed
    assert (tmp_path / "h.png").exists()
    assert cli(db, "drama", "export", "c", "-o", str(tmp_path / "k.json")).exit_code == 0
    assert cli(db, "drama", "erase", "c", "key", "key").exit_code == 0
    assert cli(db, "drama", "load", "c", str(tmp_path / "k.json")).exit_code == 0
    assert cli(db, "run", "c", "--trigger", "key:3", "--json").exit_code == 0
    evaluated = json.loads(cli(db, "evaluate", "c", "--json").stdout)
    assert {"trials", "successes", "success_rate", "max_delay_error_ticks"} <= set(evaluated)
