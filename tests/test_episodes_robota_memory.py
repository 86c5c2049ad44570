"""A Robota's dropped demonstrations are gone for its lesson checks and `evaluate` too.

The doll itself saw every demonstration (its own network carries them all, which is why the
memory is a fold that can leave them out): a lesson taught on in a session with dropped
demonstrations checks its items against the memory, and `evaluate` tests only what the kept
demonstrations taught.
"""

from __future__ import annotations

import json
from pathlib import Path

from robota_teach.app import robota
from robota_teach.app.drama_memory import network_at
from robota_teach.core.robota.retrieval import retrieve
from robota_teach.core.robota.units import trigger_units
from tests.cli_helpers import cli
from tests.episodes_helpers import sound
from tests.test_episodes_robota import DEMO_1, DEMO_2, PAUSE, press, show, teach, wait

# key 1 taught the head's sequence; robota-sequences teaches key 1 the arms' (hand-left, -right)
MOVES_3 = [show("hand-right"), wait(6), press(4), wait(PAUSE)]  # a key by hand needs a move
WRONG_KEY_1 = [show("look-right"), wait(10), show("look-left"), wait(10), press(1), wait(PAUSE)]


def evaluated(db: Path, session: str) -> dict:
    result = cli(db, "evaluate", session, "--json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


def test_lesson_checks_retrieve_from_the_memory_without_dropped_demonstrations(
        live_store, db_path) -> None:
    robota.new_session(live_store, "s", 1, 8)
    for act in WRONG_KEY_1 * 3:
        act(live_store, "s")
    assert cli(db_path, "episodes", "drop", "s", "1", "2", "3").exit_code == 0
    run = cli(db_path, "lesson", "run", "robota-sequences", "--session", "s", "--json")
    assert run.exit_code == 0, run.stderr
    report = json.loads(run.stdout)
    # checked against the doll's own network, key 1 failed twice more (3 rounds, 10 demos)
    assert (report["effort"]["rounds"], report["effort"]["demonstrations"]) == (1, 8)
    assert report["success_rate"] == 1.0
    checks = [e for e in live_store.read_stream("s") if e.event_type == "RetrievalChecked"]
    assert len(checks) == 8 and all(e.event.correct for e in checks)
    for check in checks:
        memory = network_at(live_store, "s", check.position)[0]
        units = trigger_units(check.event.trigger, 8)
        assert check.event.retrieved == tuple(u for _t, u in retrieve(memory, units))
    key_1 = next(e for e in checks if e.event.trigger == "key:1")
    doll = network_at(live_store, "s", key_1.position, include_retracted=True)[0]
    assert [u for _t, u in retrieve(doll, trigger_units("key:1", 8))][:2] == \
        ["ir:glasses_right", "motor:head_right"], "the doll still has the dropped sequence"
    evaluation = evaluated(db_path, "s")
    assert (evaluation["trials"], evaluation["success_rate"]) == (8, 1.0)
    sound(db_path, "s")


def test_evaluate_tests_only_the_keys_kept_demonstrations_taught(live_store, db_path) -> None:
    teach(live_store, "d", DEMO_1 + DEMO_2 + MOVES_3)
    teach(live_store, "only-1-and-3", DEMO_1 + MOVES_3)
    assert [i["item"] for i in evaluated(db_path, "d")["items"]] == ["key 2", "key 3", "key 4"]
    assert cli(db_path, "episodes", "drop", "d", "2").exit_code == 0
    after = evaluated(db_path, "d")
    assert [i["item"] for i in after["items"]] == ["key 2", "key 4"]
    assert after | {"session": None} == evaluated(db_path, "only-1-and-3") | {"session": None}
    assert cli(db_path, "episodes", "restore", "d", "2").exit_code == 0
    assert [i["item"] for i in evaluated(db_path, "d")["items"]] == ["key 2", "key 3", "key 4"]
