"""Khepera episodes: list, drop and restore by number, undo and redo by act, re-teach.

"Taught with only episodes 1 and 3" is, for a Khepera, the fold of those two episodes' recorded
events in a fresh session. It cannot be a session re-taught by the same commands: the
simulator's sensor noise comes from one generator per session, and the robot is where episode
2 left it, so a re-taught episode 3 would sense other states. The memory (rows, weights, k,
effort) is a function of the recorded states and actions, which is what is compared. Undo is
compared with a session really taught without the undone acts: the same commands from the
same seed give the same states, so the acts that remain are recorded identically.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import pytest

from robota_teach.app import episodes, khepera
from robota_teach.app.database import open_store, projections_of
from robota_teach.app.khepera_memory import ADAPTER
from robota_teach.core.events import NewEvent, canonical_json
from robota_teach.core.khepera.competences import GOAL_LABEL
from robota_teach.core.retraction import BOOKKEEPING
from robota_teach.sim.khepera import STATE_FEATURES
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, sha256
from tests.episodes_helpers import listed, sound, undo_past_the_start_is_refused

Command = Callable[[EventStore, str], object]


def episode(label: str, actions: list[str], goal: bool = True) -> list[Command]:
    steps: list[Command] = [lambda s, n: khepera.learn_start(s, n, "task", label)]
    steps += [lambda s, n, a=a: khepera.mould(s, n, a) for a in actions]
    if goal:
        steps.append(lambda s, n: khepera.goal(s, n))
    return [*steps, lambda s, n: khepera.learn_stop(s, n)]


MOVE: Command = lambda s, n: khepera.scaffold(  # noqa: E731
    s, n, "robot-move", {"x": 50.0, "y": 44.0, "heading": 0.0})  # facing an obstacle
EPISODE_1 = episode("Avoid", ["forward", "forward", "turn_left"])
EPISODE_2 = [MOVE, *episode("Avoid", ["turn_right", "turn_right"])]  # set up by a scaffold
EPISODE_3 = episode("Avoid", ["backward", "forward"])


def teach(store: EventStore, name: str, commands: list[Command], seed: int = 3) -> None:
    khepera.new_session(store, name, seed, "obstacle-room")
    for command in commands:
        command(store, name)


def memory(store: EventStore, session: str) -> str:
    """The whole memory: hierarchy, tables (rows, k), effort, as canonical JSON."""
    return canonical_json(ADAPTER.dump(projections_of(store).state_at(session)[0]))


def shown(db: Path, session: str) -> dict:
    data = json.loads(cli(db, "memory", "show", session, "Avoid", "--json").stdout)
    return {key: data[key] for key in ("rows", "weights", "k", "size")}


def copy_without(store: EventStore, source: str, target: EventStore, name: str, first: int,
                 last: int) -> None:
    """A fresh session in ``target`` holding ``source``'s recorded events except positions
    first..last. (Its stored states no longer replay, so it lives in a database of its own,
    away from the `check` of the database under test.)"""
    info = store.get_session(source)
    kept = [NewEvent(e.event, e.tick) for e in store.read_stream(source)[1:]
            if not first <= e.position <= last and not isinstance(e.event, BOOKKEEPING)]
    target.create_session(name, "khepera", info.seed, settings=info.settings, first_events=kept)


def test_episodes_are_listed_with_their_competence_counts_and_set_up(live_store,
                                                                     db_path) -> None:
    teach(live_store, "k", EPISODE_1 + EPISODE_2 + EPISODE_3[:-1])
    start = live_store.read_stream("k")[1].position
    rows = listed(db_path, "k")
    assert [(e["number"], e["positions"], e["events"], e["summary"], e["in_progress"])
            for e in rows] == [
        (1, [start, start + 5], 6, "Avoid: 3 moulds, goal", False),
        (2, [start + 6, start + 11], 6, "Avoid: 2 moulds, goal, 1 scaffold", False),
        (3, [start + 12, start + 15], 4, "Avoid: 2 moulds, goal", True),
    ]
    assert rows[1] | {"ticks": None} == {
        "number": 2, "positions": [start + 6, start + 11], "ticks": None, "events": 6,
        "retracted": "no", "in_progress": False, "summary": "Avoid: 2 moulds, goal, 1 scaffold",
        "competence": "Avoid", "level": "task", "moulds": 2, "goals": 1, "negatives": 0,
        "scaffolds": 1, "k": None, "stopped": True}
    text = cli(db_path, "episodes", "list", "k").stdout.splitlines()
    assert [line.split("│")[5].strip() for line in text if line.startswith("│ 3")] == \
        ["in progress"]


def test_drop_the_second_of_three_then_restore_it(live_store, db_path) -> None:
    teach(live_store, "k", EPISODE_1 + EPISODE_2 + EPISODE_3)
    whole, whole_rows = memory(live_store, "k"), shown(db_path, "k")
    second = listed(db_path, "k")[1]["positions"]
    copy_db = db_path.with_name("copy.db")
    with open_store(str(copy_db)) as copies:
        copy_without(live_store, "k", copies, "only-1-and-3", *second)

        result = cli(db_path, "episodes", "drop", "k", "2")
        assert result.exit_code == 0, result.stderr
        assert result.stdout == "Dropped episode 2 of k: Avoid: 2 moulds, goal, 1 scaffold\n"
        assert memory(live_store, "k") == memory(copies, "only-1-and-3")
    assert shown(db_path, "k") == shown(copy_db, "only-1-and-3")
    assert shown(db_path, "k")["size"] == 4 + 3
    assert [e["retracted"] for e in listed(db_path, "k")] == ["no", "yes", "no"]
    sound(db_path, "k")

    assert cli(db_path, "episodes", "restore", "k", "2").exit_code == 0
    assert memory(live_store, "k") == whole
    assert shown(db_path, "k") == whole_rows
    sound(db_path, "k")


@pytest.mark.parametrize(("args", "message"), [
    (["drop", "k", "4"], "session 'k' has no episode 4 (it has episodes 1 to 3)"),
    (["drop", "k", "3"], "episode 3 is still in progress; finish it before dropping it "
                         "(learn stop)"),
    (["restore", "k", "1"], "episode 1 is not dropped; nothing to restore"),
    (["drop", "nobody", "1"], "no session named 'nobody'"),
])
def test_unknown_in_progress_or_undropped_episodes_are_refused(live_store, db_path, args,
                                                               message) -> None:
    teach(live_store, "k", EPISODE_1 + EPISODE_2 + EPISODE_3[:-1])
    before = sha256(db_path)
    result = cli(db_path, "episodes", *args)
    assert result.exit_code == 1
    assert result.stderr == f"Error: {message}\n"
    assert sha256(db_path) == before


def test_dropping_twice_is_refused_and_numbers_never_change(live_store, db_path) -> None:
    teach(live_store, "k", EPISODE_1 + EPISODE_2 + EPISODE_3)
    before = listed(db_path, "k")
    assert cli(db_path, "episodes", "drop", "k", "1", "3").exit_code == 0
    again = cli(db_path, "episodes", "drop", "k", "3")
    assert again.exit_code == 1 and again.stderr == "Error: episode 3 is dropped already\n"
    after = listed(db_path, "k")
    assert [(e["number"], e["positions"], e["summary"]) for e in after] == \
        [(e["number"], e["positions"], e["summary"]) for e in before]
    assert [e["retracted"] for e in after] == ["yes", "no", "yes"]
    assert shown(db_path, "k")["size"] == 3


def test_re_teaching_after_a_drop_shows_the_rows_leaving_and_arriving(live_store,
                                                                      db_path) -> None:
    teach(live_store, "k", EPISODE_1 + EPISODE_2)
    before = live_store.head_position()
    robot_at = [khepera.show(live_store, "k")["features"][n] for n in STATE_FEATURES]
    assert cli(db_path, "episodes", "drop", "k", "2").exit_code == 0
    for command in episode("Avoid", ["turn_left", "backward"], goal=False):
        command(live_store, "k")
    after = live_store.head_position()
    stream = live_store.read_stream("k")
    moulds = [e for e in stream if e.event_type in ("PrimitiveMoulded", "GoalMarked")]
    dropped_rows = [(e.event.state, getattr(e.event, "action", GOAL_LABEL)) for e in moulds[4:7]]
    new_rows = [(e.event.state, getattr(e.event, "action", GOAL_LABEL)) for e in moulds[7:]]
    assert list(new_rows[0][0]) == robot_at, "the world resumes where episode 2 left the robot"
    diff = json.loads(cli(db_path, "memory", "diff", "k", "Avoid", "--from", str(before),
                          "--to", str(after), "--json").stdout)

    def pairs(rows: list[dict]) -> Counter:
        return Counter((tuple(r["features"][n] for n in STATE_FEATURES), r["label"])
                       for r in rows)

    # (rows are compared as multisets: a row repeated exactly would not show as a change)
    dropped, new = Counter(dropped_rows), Counter(new_rows)
    assert not dropped & new and dropped.total() == 3 and new.total() == 2
    assert pairs(diff["rows_removed"]) == dropped
    assert pairs(diff["rows_added"]) == new
    assert [e["number"] for e in listed(db_path, "k")] == [1, 2, 3]
    sound(db_path, "k")


def test_undo_walks_back_acts_and_redo_brings_them_back(live_store, db_path) -> None:
    commands = EPISODE_1 + EPISODE_2
    teach(live_store, "k", commands)
    teach(live_store, "without-4", commands[:-4])
    teach(live_store, "nothing", [])
    whole = memory(live_store, "k")
    said = []
    for _ in range(4):
        result = cli(db_path, "undo", "k", "--json")
        assert result.exit_code == 0, result.stderr
        said.append(json.loads(result.stdout)["act"]["act"])
    assert said == ["learn stop Avoid", "goal", "mould turn_right", "mould turn_right"]
    assert memory(live_store, "k") == memory(live_store, "without-4")
    assert listed(db_path, "k")[1]["in_progress"], "the stop is undone: learning again"
    sound(db_path, "k")
    for _ in range(len(commands) - 4):
        assert cli(db_path, "undo", "k").exit_code == 0
    assert memory(live_store, "k") == memory(live_store, "nothing")
    undo_past_the_start_is_refused(db_path, "k")
    for _ in range(len(commands)):
        assert cli(db_path, "redo", "k").exit_code == 0
    assert memory(live_store, "k") == whole
    refused = cli(db_path, "redo", "k")
    assert refused.exit_code == 1 and "nothing to redo" in refused.stderr
    sound(db_path, "k")


def test_teaching_after_an_undo_forgets_the_redo_and_moulds_again(live_store,
                                                                   db_path) -> None:
    teach(live_store, "k", EPISODE_1)
    cli(db_path, "undo", "k")  # the stop
    cli(db_path, "undo", "k")  # the goal
    assert cli(db_path, "mould", "k", "backward").exit_code == 0, "still learning Avoid"
    refused = cli(db_path, "redo", "k")
    assert refused.exit_code == 1 and "until teaching goes on" in refused.stderr
    assert cli(db_path, "learn", "k", "stop").exit_code == 0
    assert [r["label"] for r in shown(db_path, "k")["rows"]] == \
        ["forward", "forward", "turn_left", "backward"]
    assert listed(db_path, "k")[0]["summary"] == "Avoid: 4 moulds"
    sound(db_path, "k")


def test_a_live_session_undoes_through_its_own_append(live_store) -> None:
    """The console's undo key: the same function, appending through the caller."""
    teach(live_store, "k", EPISODE_1)
    appended = []

    def append(events):
        stored = live_store.append("k", list(events), live_store.stream_version("k"))
        appended.extend(stored)
        return stored

    edit = episodes.undo(live_store, "k", append=append)
    assert edit.appended == appended and [e.event_type for e in appended] == ["EventsRetracted"]
    assert edit.to_dict()["act"]["act"] == "learn stop Avoid"
    assert episodes.redo(live_store, "k", append=append).appended[0].event_type == \
        "RetractionRestored"


def test_an_episode_resumed_after_undoing_past_a_later_one_keeps_its_number(
        live_store, db_path) -> None:
    """Undo all of episode 2 and the stop of episode 1, then teach on: that is episode 1."""
    teach(live_store, "k", EPISODE_1 + EPISODE_2)
    for _ in range(len(EPISODE_2) + 1):
        assert cli(db_path, "undo", "k").exit_code == 0
    assert cli(db_path, "mould", "k", "backward").exit_code == 0
    assert cli(db_path, "learn", "k", "stop").exit_code == 0
    rows = listed(db_path, "k")
    assert [(e["number"], e["retracted"], e["summary"], e["in_progress"]) for e in rows] == [
        (1, "partly", "Avoid: 4 moulds, goal", False),
        (2, "yes", "Avoid: 2 moulds, goal, 1 scaffold", False),
    ]
    refused = cli(db_path, "episodes", "drop", "k", "2")
    assert refused.stderr == "Error: episode 2 is dropped already\n"
    sound(db_path, "k")


def test_a_retraction_over_two_episodes_is_restored_only_with_both(live_store,
                                                                  db_path) -> None:
    teach(live_store, "k", EPISODE_1 + EPISODE_2 + EPISODE_3)
    rows = listed(db_path, "k")
    first, last = rows[1]["positions"][0], rows[2]["positions"][1]
    assert cli(db_path, "retract", "k", "--from", str(first), "--to", str(last)).exit_code == 0
    retraction = live_store.head_position()
    assert [e["retracted"] for e in listed(db_path, "k")] == ["no", "yes", "yes"]
    refused = cli(db_path, "episodes", "restore", "k", "2")
    assert refused.exit_code == 1
    assert refused.stderr == (f"Error: the retraction at position {retraction} also leaves out "
                              "episode 3; restore both together, or use `restore`\n")
    assert cli(db_path, "episodes", "restore", "k", "2", "3").exit_code == 0
    assert [e["retracted"] for e in listed(db_path, "k")] == ["no", "no", "no"]
