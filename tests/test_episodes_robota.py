"""Robota episodes: demonstrations between pauses, dropped and restored; acts undone and redone.

"Taught with only demonstrations 1 and 3" is here a session really taught by the same commands
without demonstration 2, so its demonstration 3 happens some 330 ticks earlier than in the
session that dropped it. DRAMA's matrices (tp, cf and the challengers, fixed connections) are
still equal byte for byte: an association's sample is the activation ratio of two traces, which
depends only on the delay between the two inputs, and a pause is longer than the memory span,
so no trace reaches from one demonstration into the next. What differs, and is left out of the
comparison, is where the network's clock and its last input ticks are (absolute time).
"""

from __future__ import annotations

import json
from collections.abc import Callable

from robota_teach.app import robota
from robota_teach.app.drama_memory import network_at
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, sha256
from tests.episodes_helpers import listed, sound

Act = Callable[[EventStore, str], object]
PAUSE = 320  # ticks: more than the memory span of the default parameters (307)


def show(move: str) -> Act:
    return lambda s, n: robota.show(s, n, move)


def press(key: int) -> Act:
    return lambda s, n: robota.press(s, n, key)


def touch(switch: str) -> Act:
    return lambda s, n: robota.touch(s, n, switch)


def wait(ticks: int) -> Act:
    return lambda s, n: robota.wait(s, n, ticks)


DEMO_1 = [show("hand-left"), wait(10), press(2), wait(PAUSE)]
DEMO_2 = [show("look-left"), wait(5), show("hand-right"), wait(8), press(3), wait(PAUSE)]
DEMO_3 = [touch("mouth"), wait(6), press(4), wait(PAUSE)]


def teach(store: EventStore, name: str, acts: list[Act]) -> None:
    robota.new_session(store, name, 4)
    for act in acts:
        act(store, name)


def matrices(store: EventStore, session: str) -> bytes:
    return network_at(store, session)[0].matrices_bytes()


def test_demonstrations_are_the_acts_between_pauses(live_store, db_path) -> None:
    teach(live_store, "d", DEMO_1 + DEMO_2 + [*DEMO_3[:-1]])
    rows = listed(db_path, "d")
    assert [(e["number"], e["acts"], e["keys"], e["units"], e["summary"], e["in_progress"])
            for e in rows] == [
        (1, 2, [2], ["ir:chest_right", "key:2"], "hand-left, key 2", False),
        (2, 3, [3], ["ir:glasses_left", "ir:chest_left", "key:3"],
         "look-left, hand-right, key 3", False),
        (3, 2, [4], ["switch:mouth", "key:4"], "touch mouth, key 4", True),
    ]
    # each act takes a tick: demonstration 2 starts 1 + 10 + 1 + PAUSE ticks in, 3 after 16 more
    assert [e["ticks"][0] for e in rows] == [0, 12 + PAUSE, 12 + PAUSE + 16 + PAUSE]
    refused = cli(db_path, "episodes", "drop", "d", "3")
    assert refused.exit_code == 1
    assert refused.stderr == ("Error: episode 3 is still in progress; finish it before "
                              "dropping it (wait past the memory span)\n")


def test_a_lone_act_between_pauses_is_no_demonstration(live_store, db_path) -> None:
    teach(live_store, "d", [show("hand-left"), wait(PAUSE), *DEMO_1])
    assert [e["summary"] for e in listed(db_path, "d")] == ["hand-left, key 2"]


def test_drop_the_second_of_three_equals_teaching_only_1_and_3(live_store, db_path) -> None:
    teach(live_store, "d", DEMO_1 + DEMO_2 + DEMO_3)
    teach(live_store, "only-1-and-3", DEMO_1 + DEMO_3)
    whole = matrices(live_store, "d")
    assert whole != matrices(live_store, "only-1-and-3")
    result = cli(db_path, "episodes", "drop", "d", "2")
    assert result.exit_code == 0, result.stderr
    assert result.stdout == "Dropped episode 2 of d: look-left, hand-right, key 3\n"
    assert matrices(live_store, "d") == matrices(live_store, "only-1-and-3")
    diff = cli(db_path, "drama", "diff", "d", "only-1-and-3")
    assert diff.stdout.strip() == "no difference"
    exported = [db_path.parent / f"{name}.json" for name in ("d", "only-1-and-3")]
    for name, path in zip(("d", "only-1-and-3"), exported, strict=True):
        assert cli(db_path, "drama", "export", name, "-o", str(path)).exit_code == 0
    assert exported[0].read_text() == exported[1].read_text(), "drama export follows the drop"
    assert [e["retracted"] for e in listed(db_path, "d")] == ["no", "yes", "no"]
    sound(db_path, "d")
    assert cli(db_path, "episodes", "restore", "d", "2").exit_code == 0
    assert matrices(live_store, "d") == whole
    sound(db_path, "d")


def test_undo_walks_back_acts_and_equals_teaching_without_them(live_store, db_path) -> None:
    acts = DEMO_1 + DEMO_2[:-1]
    teach(live_store, "d", acts)
    teach(live_store, "without", DEMO_1 + [show("look-left"), wait(5), wait(8)])
    teach(live_store, "nothing", [wait(10), wait(5)])
    whole = matrices(live_store, "d")
    said = [json.loads(cli(db_path, "undo", "d", "--json").stdout)["act"]["act"]
            for _ in range(2)]
    assert said == ["key 3", "hand-right"]
    assert matrices(live_store, "d") == matrices(live_store, "without")
    for _ in range(3):
        assert cli(db_path, "undo", "d").exit_code == 0
    assert matrices(live_store, "d") == matrices(live_store, "nothing")
    before = sha256(db_path)
    refused = cli(db_path, "undo", "d")
    assert refused.exit_code == 1 and "nothing to undo" in refused.stderr
    assert sha256(db_path) == before
    for _ in range(5):
        assert cli(db_path, "redo", "d").exit_code == 0
    assert matrices(live_store, "d") == whole
    sound(db_path, "d")


def test_a_press_is_undone_with_the_detector_events_it_caused(live_store, db_path) -> None:
    teach(live_store, "d", DEMO_1)
    undone = json.loads(cli(db_path, "undo", "d", "--json").stdout)["act"]
    stream = live_store.read_stream("d")
    inside = [e.event_type for e in stream
              if undone["positions"][0] <= e.position <= undone["positions"][1]]
    # the key goes down, and up again during the pause (the wait inside the range is inert)
    assert inside == ["KeyPressed", "SensorChanged", "TicksWaited", "SensorChanged"]
    redo = cli(db_path, "redo", "d")
    assert redo.stdout == "Redone in d: key 2.\n"
    assert cli(db_path, "press", "d", "5").exit_code == 0
    again = cli(db_path, "undo", "d", "--json")
    assert json.loads(again.stdout)["act"]["act"] == "key 5"
