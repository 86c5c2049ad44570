"""Wheeled sessions: `undo` and `redo` walk back radio, drive and wait acts; there are no
episodes to list or drop (the learner learns from all it senses while it follows).

Undoing the last N acts is compared with a session really taught by the same commands
without them: the same seed and the same earlier commands give the same events, so the
learner's DRAMA network must be equal byte for byte.
"""

from __future__ import annotations

import json
from collections.abc import Callable

import pytest

from robota_teach.app import wheeled
from robota_teach.app.drama_memory import network_at
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, sha256
from tests.episodes_helpers import sound, undo_past_the_start_is_refused

Act = Callable[[EventStore, str], object]
ACTS: list[Act] = [
    lambda s, n: wheeled.radio(s, n, "box", ticks=5),
    lambda s, n: wheeled.drive(s, n, "move", ticks=20),
    lambda s, n: wheeled.wait(s, n, 30),
    lambda s, n: wheeled.radio(s, n, "lamp", ticks=3),
]
NO_EPISODES = ("Error: session 'w' is a wheeled session, which has no episodes: its learner "
               "learns from all it senses while following, not from demonstrations between "
               "pauses; `undo` and `redo` walk back its acts (radio, drive, wait), `retract` "
               "leaves out any range\n")


def teach(store: EventStore, name: str, acts: list[Act]) -> None:
    wheeled.new_session(store, name, 2)
    for act in acts:
        act(store, name)


def matrices(store: EventStore, session: str) -> bytes:
    return network_at(store, session)[0].matrices_bytes()


def test_undo_walks_back_acts_and_equals_teaching_without_them(live_store, db_path) -> None:
    teach(live_store, "w", ACTS)
    teach(live_store, "without-2", ACTS[:2])
    teach(live_store, "nothing", [])
    whole = matrices(live_store, "w")
    assert whole != matrices(live_store, "without-2")
    said = [json.loads(cli(db_path, "undo", "w", "--json").stdout)["act"] for _ in range(2)]
    assert [a["act"] for a in said] == ["radio lamp", "wait 30"]
    assert [a["tick"] for a in said] == [55, 25]
    assert matrices(live_store, "w") == matrices(live_store, "without-2")
    sound(db_path, "w")
    for _ in range(2):
        assert cli(db_path, "undo", "w").exit_code == 0
    assert matrices(live_store, "w") == matrices(live_store, "nothing")
    undo_past_the_start_is_refused(db_path, "w")
    redone = [cli(db_path, "redo", "w").stdout for _ in range(4)]
    assert redone == [f"Redone in w: {act}.\n"
                      for act in ("radio box", "drive move", "wait 30", "radio lamp")]
    assert matrices(live_store, "w") == whole
    sound(db_path, "w")


def test_a_radio_act_is_undone_with_the_time_it_let_pass(live_store, db_path) -> None:
    teach(live_store, "w", ACTS[:1])
    undone = json.loads(cli(db_path, "undo", "w", "--json").stdout)["act"]
    stream = live_store.read_stream("w")
    assert [undone["positions"][0], undone["positions"][1]] == \
        [stream[1].position, stream[-2].position]
    assert [e.event_type for e in stream[1:3]] == ["WordSpoken", "TimePassed"]
    assert stream[-1].event_type == "EventsRetracted"


@pytest.mark.parametrize("args", [["list", "w"], ["drop", "w", "1"], ["restore", "w", "1"]])
def test_episodes_are_refused_for_a_wheeled_session(live_store, db_path, args) -> None:
    teach(live_store, "w", ACTS)
    before = sha256(db_path)
    refused = cli(db_path, "episodes", *args)
    assert refused.exit_code == 1
    assert refused.stderr == NO_EPISODES
    assert sha256(db_path) == before


def test_a_wheeled_lesson_undoes_the_teacher_robots_last_word(db_path) -> None:
    assert cli(db_path, "lesson", "run", "wheeled-actions").exit_code == 0
    undone = cli(db_path, "undo", "wheeled-actions", "--json")
    assert undone.exit_code == 0, undone.stderr
    assert json.loads(undone.stdout)["act"]["act"].startswith("teacher says ")
    assert cli(db_path, "redo", "wheeled-actions").exit_code == 0
    sound(db_path, "wheeled-actions")
