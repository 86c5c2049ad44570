"""DRAMA presets per session, motors as network units, old sessions, and `drama load` input."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from robota_teach.app import robota as app
from robota_teach.core.drama import DEVIATIONS
from robota_teach.core.events import StoredEvent, canonical_json
from robota_teach.core.robota import fold
from robota_teach.core.robota.events import (
    ConnectionsErased,
    DemonstratorMoved,
    KeyPressed,
    TicksWaited,
)
from robota_teach.core.robota.lesson_format import parse_lesson
from robota_teach.core.session import SessionStarted
from robota_teach.sim.robota.teacher import teach
from robota_teach.sim.robota.world import RobotaWorld
from tests.cli_helpers import cli, sha256

LESSONS = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"
KEY5 = ("motor:arm_right", "motor:head_right", "motor:arm_left", "motor:head_left")


def digest(world: RobotaWorld) -> tuple[int, str, str]:
    h = hashlib.sha256()
    for e in world.log:
        h.update(canonical_json({"t": e.tick, "type": e.event.event_type,
                                 "p": dataclasses.asdict(e.event)}).encode())
    return len(world.log), h.hexdigest(), hashlib.sha256(world.matrices_bytes()).hexdigest()


def test_a_session_recorded_before_presets_replays_exactly_as_it_did():
    """Settings without a preset: the robust reading, motors not inputs, overrides as then.

    The digests were taken with the code as it was before presets and motor inputs existed.
    """
    lesson = parse_lesson((LESSONS / "robota-sequences.toml").read_text(), "x")
    settings = {"keys": 8, "tick_ms": 50, "drama": {"T": 2.5}}
    world = RobotaWorld(SessionStarted("old", "robota", 3, settings=settings))
    teach(world, lesson, np.random.default_rng(3))
    world.act(ConnectionsErased("ir", "key"))
    for move in ("hand-left", "look-left", "hand-right"):
        world.act(DemonstratorMoved(move))
        world.act(TicksWaited(15))
    world.act(KeyPressed(2))
    world.act(TicksWaited(400))
    assert digest(world) == (
        193, "ba0dfd1116238d5b0e0e5cef19570b906aa220e68b735fe8ce5e4c4667fe5515",
        "58927ddf208ad40c4c0646aa832fcc7b8c51ef2d9b17c9e08f9a6e89d928f52b")


def test_session_new_records_the_preset_and_drama_show_shows_it(tmp_path):
    db = tmp_path / "p.db"
    made = cli(db, "session", "new", "lit", "--robot", "robota", "--drama", "paper")
    assert made.exit_code == 0
    assert made.stdout.strip() == "Session 'lit' (robota, seed 0, DRAMA paper) created."
    assert cli(db, "session", "new", "rob", "--robot", "robota").exit_code == 0
    events = json.loads(cli(db, "events", "list", "--session", "lit", "--json").stdout)
    settings = events[0]["payload"]["settings"]
    assert settings["drama_preset"] == "paper" and settings["motor_inputs"] is True
    assert settings["drama"]["e"] == 0.005 and settings["drama"]["flip_ratio"] is False
    lit = json.loads(cli(db, "drama", "show", "lit", "--json").stdout)
    rob = json.loads(cli(db, "drama", "show", "rob", "--json").stdout)
    assert (lit["preset"], rob["preset"]) == ("paper", "robust")
    assert lit["deviations"] == dict.fromkeys(DEVIATIONS, False)
    assert rob["deviations"] == dict.fromkeys(DEVIATIONS, True)
    text = cli(db, "drama", "show", "lit").stdout
    assert text.splitlines()[-1] == "DRAMA preset paper; deviations on: none"


def test_a_bad_preset_is_refused_before_anything_is_written(tmp_path):
    db = tmp_path / "p.db"
    assert cli(db, "session", "new", "a", "--robot", "robota").exit_code == 0
    before = sha256(db)
    bad = cli(db, "session", "new", "b", "--robot", "robota", "--drama", "literal")
    assert bad.exit_code == 1
    assert bad.stderr.strip() == (
        "Error: unknown DRAMA preset 'literal': valid DRAMA presets are paper, robust")
    wrong = cli(db, "session", "new", "k", "--robot", "khepera", "--drama", "paper")
    assert wrong.stderr.strip() == "Error: --drama applies to robota and wheeled sessions only"
    assert sha256(db) == before


def test_drama_show_of_a_session_from_before_presets(store):
    store.create_session("old", "robota", 0, settings={"keys": 8, "tick_ms": 50})
    shown = app.drama_show(store, "old")
    assert (shown["preset"], shown["preset_recorded"]) == ("robust", False)


# ------------------------------------------------------------------- motors as units
@pytest.fixture
def sequences(store):
    app.run_lesson(store, LESSONS / "robota-sequences.toml", None, None)
    return store


def test_a_key_learns_its_motor_sequence_as_associations(sequences):
    net = app.learned_network(sequences, "robota-sequences")
    from_key = {c.dst: round(c.delay) for c in net.connections() if c.src == "key:5"
                and c.dst.startswith("motor:")}
    # key 5: movements at 0, 10, 30, 80, each motor one tick after its receptor (1, 11, 31,
    # 81), the key 10 ticks after the last movement (90)
    assert from_key == {"motor:arm_right": -89, "motor:head_right": -79,
                        "motor:arm_left": -59, "motor:head_left": -9}


def _moves(result: dict) -> tuple[list[str], list[int]]:
    units = [a["unit"] for a in result["actions"]]
    ticks = [a["tick"] for a in result["actions"]]
    return units, [b - a for a, b in zip(ticks, ticks[1:], strict=False)]


def test_after_erasing_ir_motor_key_5_still_moves_its_sequence_but_imitation_stops(sequences):
    """The imitation is gone (ir -> motor was fixed), the key -> motor knowledge is not."""
    app.drama_erase(sequences, "robota-sequences", "ir", "motor")
    units, gaps = _moves(app.run(sequences, "robota-sequences", "key:5", None))
    assert units == list(KEY5) and gaps == [10, 20, 50]
    shown = app.run(sequences, "robota-sequences", "show:hand-left", None)
    assert shown["actions"] == []


def test_after_erasing_ir_key_key_5_recalls_only_its_motors(sequences):
    app.drama_erase(sequences, "robota-sequences", "ir", "key")
    result = app.run(sequences, "robota-sequences", "key:5", None)
    assert [r["unit"] for r in result["retrieved"]] == list(KEY5)
    assert _moves(result) == (list(KEY5), [10, 20, 50])
    assert app.evaluate(sequences, "robota-sequences")["successes"] == 8


def test_without_motor_inputs_the_erase_leaves_key_5_motionless(store):
    """What an old session meant: the key knew only IR percepts, motors moved by the wiring."""
    lesson = parse_lesson((LESSONS / "robota-sequences.toml").read_text(), "x")
    world = RobotaWorld(SessionStarted("old", "robota", 1, settings={"keys": 8}))
    teach(world, lesson, np.random.default_rng(1))
    world.act(ConnectionsErased("ir", "motor"))
    recalled = [world.net.units[u] for _t, u in world.net.retrieve(["key:5"], 400)]
    assert sorted(recalled) == ["ir:chest_left", "ir:chest_right", "ir:glasses_left",
                                "ir:glasses_right"]


def test_motor_echoes_fold_from_the_store_as_the_live_doll_had_them(sequences):
    stream = sequences.read_stream("robota-sequences")
    folded = fold.fold(stream)
    assert folded.net.matrices_bytes() == RobotaWorld.replay(stream).matrices_bytes()


def test_the_printed_equations_on_the_doll_a_shown_hand_starts_a_loop():
    """Paper preset, `show hand-left` at tick 0 (ir:chest_right lit), computed by hand:

    - the fixed ir -> motor connection (tp = 0.98**0 = 1, G reads y_ir(t-1) = 1) moves
      motor:arm_right at tick 1, and the arm's detector echoes it at 1;
    - eq. 1, first sample on motor -> ir: y_ir / y_motor = 0.98 / 1; eq. 2: cf = a = 1;
    - eq. 4: motor -> ir fires when y_motor(t-1) = 0.98, two ticks after the motor: ir at 3,
      the fixed connection moves the motor again at 4, ir at 6, motor at 7, ...; eq. 3: an
      excited unit is at 1, then 0.98, then 0.9604;
    - the arm comes down at 7 (up 6 ticks) and rises again at 10: the echo is a second
      association at the same ratio, tp = (0.98 * 1 + 0.98) / 2 = 0.98, cf = 2.
    """
    world = RobotaWorld(SessionStarted("p", "robota", 0, settings=app.settings_for(
        8, preset="paper")))
    world.act(DemonstratorMoved("hand-left"))
    for tick in range(1, 12):
        world.act(TicksWaited(1))
        net = world.net
        assert net.clock == tick + 1
        assert net.activation("ir:chest_right") == pytest.approx(0.98 ** (tick % 3))
        assert net.activation("motor:arm_right") == pytest.approx(0.98 ** ((tick - 1) % 3))
        learned = [(c.src, c.dst, c.tp, c.cf) for c in net.connections() if not c.fixed]
        assert learned == [("motor:arm_right", "ir:chest_right", pytest.approx(0.98),
                            1.0 if tick < 10 else 2.0)]
    arm = [(e.tick, e.event.value) for e in world.log
           if getattr(e.event, "unit", None) == "motor:arm_right"]
    assert arm == [(1, 1), (7, 0), (10, 1)]


@pytest.mark.parametrize("preset", ["paper", "robust"])
def test_same_seed_same_bytes_with_either_preset(store, tmp_path, preset):
    other = type(store).open(str(tmp_path / "other.db"))
    for db in (store, other):
        app.new_session(db, "s", seed=2, drama=preset)
        for move in ("hand-left", "look-right", "hand-right"):
            app.show(db, "s", move)
            app.wait(db, "s", 17)
        app.press(db, "s", 3)
        app.wait(db, "s", 40)
        app.press(db, "s", 3)
        app.wait(db, "s", 60)
    worlds = [RobotaWorld.replay(db.read_stream("s")) for db in (store, other)]
    assert worlds[0].matrices_bytes() == worlds[1].matrices_bytes()
    assert fold.fold(store.read_stream("s")).net.matrices_bytes() == worlds[0].matrices_bytes()
    assert [(e.tick, e.event) for e in worlds[0].log] == [(e.tick, e.event) for e in worlds[1].log]
    other.close()


# ------------------------------------------------------------------------- drama load
@pytest.mark.parametrize("text, message", [
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    ('{"format": "drama-knowledge", "version": 1, "decay": 0.98, "x": [[[[]]]]}',
     "unknown field in DRAMA knowledge: x"),
    ('{"format": "drama-knowledge", "version": 1, "decay": 0.98, "connections": [[[[[1]]]]]}',
     "bad connection"),
    ('{"format": "drama-knowledge", "version": 1, "decay": 0.98, "units": [["key:1"]]}',
     "units must be a list of unit names"),
    ("[1, 2]", "must be a JSON object"),
])
def test_drama_load_refuses_bad_documents_cleanly(tmp_path, text, message):
    db = tmp_path / "l.db"
    assert cli(db, "session", "new", "s", "--robot", "robota").exit_code == 0
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    before = sha256(db)
    result = cli(db, "drama", "load", "s", str(bad))
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: ") and message in lines[0]
    assert "Traceback" not in result.stderr + result.stdout
    assert sha256(db) == before


def test_knowledge_of_the_other_reading_is_refused(store, tmp_path):
    app.new_session(store, "lit", seed=0, drama="paper")
    app.new_session(store, "rob", seed=0)
    knowledge = tmp_path / "k.json"
    app.drama_export(store, "rob", knowledge)
    with pytest.raises(Exception, match="flip_ratio"):
        app.drama_load(store, "lit", knowledge)


# ------------------------------------------------------------- fold equivalence, property
EVENT_UNITS = ["switch:foot_left", "key:1", "key:2", "ir:chest_left", "ir:glasses_right"]
MOTORS = ("motor:arm_left", "motor:head_right")


@pytest.mark.parametrize("preset", ["robust", "paper"])
def test_folds_with_motor_echoes_agree_at_every_split(preset):
    from robota_teach.app.robota_memory import ADAPTER, network_of
    from robota_teach.core.projection import fold as fold_all
    from tests.test_fold_equivalence import assert_equivalent, robota_session

    @settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(robota_session(app.settings_for(8, preset=preset), EVENT_UNITS, MOTORS))
    def check(events: list[StoredEvent]) -> None:
        assert_equivalent(ADAPTER, events)
        full = network_of(fold_all(ADAPTER, events)).matrices_bytes()
        for split in (len(events) // 3, len(events) // 2):
            state = ADAPTER.load(ADAPTER.dump(fold_all(ADAPTER, events[:split])))
            for stored in events[split:]:
                state = ADAPTER.apply(state, stored)
            assert network_of(state).matrices_bytes() == full

    check()
