"""Every drop, restore, undo and redo is folded before it is stored: an edit whose result is no
valid session is refused with one `Error:` line, and the database stays as it was.

The first case was found by the property test (tests/test_episodes_properties.py): drop the
last episode, undo (that takes back the previous episode's learn stop), restore the dropped
episode. Its learn start would then come while the previous episode is open again.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from robota_teach.app import episodes, khepera
from robota_teach.app.live import KheperaLive
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore
from tests.cli_helpers import cli, sha256
from tests.episodes_helpers import listed, sound
from tests.test_episodes_khepera import memory

VALID_ACTIONS = ("forward, backward, turn_right, turn_left, raise_arm, lower_arm, open_gripper, "
                 "close_gripper")


def find_episode(store: EventStore, name: str) -> None:
    khepera.learn_start(store, name, "task", "Find")
    khepera.mould(store, name, "forward")
    khepera.goal(store, name)
    khepera.learn_stop(store, name)


def three_episodes(store: EventStore) -> None:
    khepera.new_session(store, "k", 3, "obstacle-room")
    for _ in range(3):
        find_episode(store, "k")


def refused(db: Path, *args: str) -> str:
    """Run a command that must be refused; return its stderr (the database is unchanged)."""
    before = sha256(db)
    result = cli(db, *args)
    assert result.exit_code == 1, result.stdout
    assert sha256(db) == before
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("Error: ")
    return result.stderr


def test_restoring_an_episode_after_the_stop_before_it_was_undone_is_refused(
        live_store, db_path) -> None:
    three_episodes(live_store)
    whole = memory(live_store, "k")
    assert cli(db_path, "episodes", "drop", "k", "3").exit_code == 0
    undone = cli(db_path, "undo", "k")
    assert undone.stdout.startswith("Undone in k: learn stop Find (tick 6, position 9)")
    assert refused(db_path, "episodes", "restore", "k", "3") == (
        "Error: restoring episode 3 would leave no valid session: its learn start task Find "
        "at position 10 would fail (already learning 'Find'; stop it first); first redo or "
        "restore what was undone or dropped before it\n")
    assert [e["retracted"] for e in listed(db_path, "k")] == ["no", "partly", "yes"]
    sound(db_path, "k")
    assert cli(db_path, "redo", "k").exit_code == 0  # the stop is back: now it can come back
    assert cli(db_path, "episodes", "restore", "k", "3").exit_code == 0
    assert memory(live_store, "k") == whole
    sound(db_path, "k")


def test_a_live_session_refused_an_edit_teaches_on(live_store, db_path) -> None:
    """The console's path: the edit goes through the live session's own append, which is
    rolled back whole; the live session rebuilds itself and the next act works."""
    three_episodes(live_store)
    episodes.drop(live_store, "k", [3])
    episodes.undo(live_store, "k")
    live = KheperaLive.open(live_store, "k")
    before = sha256(db_path)
    with pytest.raises(ValidationError, match="^restoring episode 3 would leave no valid"):
        episodes.restore(live_store, "k", [3], append=live.append_bookkeeping)
    assert sha256(db_path) == before
    live.mould("forward")
    live.learn_stop()
    assert [e["retracted"] for e in listed(db_path, "k")] == ["no", "partly", "yes"]
    assert listed(db_path, "k")[1]["summary"] == "Find: 2 moulds, goal"
    sound(db_path, "k")


def test_a_competence_a_later_one_uses_cannot_be_dropped_before_it(live_store,
                                                                    db_path) -> None:
    khepera.new_session(live_store, "k", 3, "obstacle-room")
    find_episode(live_store, "k")
    khepera.learn_start(live_store, "k", "sequence", "Twice")
    khepera.mould(live_store, "k", "Find")
    khepera.mould(live_store, "k", "forward")
    khepera.learn_stop(live_store, "k")
    assert refused(db_path, "episodes", "drop", "k", "1") == (
        "Error: dropping episode 1 would leave no valid session: its mould Find at position 7 "
        f"would fail (unknown action 'Find': valid actions are {VALID_ACTIONS}); drop or undo "
        "what depends on it first\n")
    assert cli(db_path, "episodes", "drop", "k", "1", "2").exit_code == 0, "both together"
    assert refused(db_path, "episodes", "restore", "k", "2").startswith(
        "Error: restoring episode 2 would leave no valid session: its mould Find at position 7 "
        "would fail (unknown action 'Find'")
    assert cli(db_path, "episodes", "restore", "k", "1", "2").exit_code == 0
    assert [e["retracted"] for e in listed(db_path, "k")] == ["no", "no"]
    sound(db_path, "k")
