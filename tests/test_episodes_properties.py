"""Property test: any mix of teaching, drops, restores, undos and redos keeps episodes sound.

Random Khepera streams (learning episodes with moulds, goals, scaffolds, k settings) are edited
by random operations planned by ``core.editing`` with the memory fold to check against (some
episodes mould an earlier competence, so a drop can break a later one). After every operation:
episode numbers and starts never change, every event belongs to at most one episode, dropped
episodes are wholly left out, the memory folds without error (an edit that would break it is
refused, never stored), and undo followed by redo gives the memory back.

``EXAMPLES`` (environment) runs more examples than the suite's default, to hunt for cases.
"""

from __future__ import annotations

import os
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robota_teach.app.khepera_memory import ADAPTER
from robota_teach.core import editing
from robota_teach.core.episodes import episodes_of
from robota_teach.core.errors import RobotaTeachError
from robota_teach.core.events import StoredEvent, canonical_json
from robota_teach.core.khepera.events import (
    LearningStarted,
    LearningStopped,
    PrimitiveMoulded,
)
from robota_teach.core.projection import fold
from robota_teach.core.retraction import Retractions
from robota_teach.core.session import SessionStarted
from tests.test_fold_equivalence import STATE, episode

OPERATIONS = st.lists(
    st.tuples(st.sampled_from(["undo", "redo", "drop", "restore", "teach"]),
              st.integers(1, 6)),
    min_size=1, max_size=12)
EXAMPLES = int(os.environ.get("EXAMPLES", "80"))


@st.composite
def using_find(draw: st.DrawFn) -> list[Any]:
    """A behaviour episode that moulds the task Find as one of its actions."""
    actions = draw(st.lists(st.sampled_from(["Find", "forward", "turn_left"]), min_size=1,
                            max_size=3))
    return [LearningStarted("behaviour", "Seek"), PrimitiveMoulded("Find", False, draw(STATE)),
            *[PrimitiveMoulded(a, False, draw(STATE)) for a in actions],
            LearningStopped("Seek")]


TAUGHT = st.lists(episode(), min_size=1, max_size=3).flatmap(
    lambda eps: st.just(eps) | st.lists(using_find(), max_size=1).map(
        lambda more: eps + more if any(e[0].label == "Find" for e in eps) else eps))


def append(stream: list[StoredEvent], events: list[Any]) -> None:
    for event in events:
        n = len(stream) + 1
        stream.append(StoredEvent(n * 2, "s", n, event.event_type, event.schema_version,
                                  n, "", event))


def memory(stream: list[StoredEvent]) -> str:
    return canonical_json(ADAPTER.dump(fold(ADAPTER, stream)))


def apply(stream: list[StoredEvent], op: str, n: int, more: list[Any]) -> None:
    try:
        if op == "undo":
            append(stream, [editing.plan_undo(stream, "s", ADAPTER)[1]])
        elif op == "redo":
            append(stream, [editing.plan_redo(stream, "s", ADAPTER)[1]])
        elif op == "drop":
            append(stream, editing.plan_drop(stream, [n], "s", adapter=ADAPTER)[1])
        elif op == "restore":
            append(stream, editing.plan_restore(stream, [n], "s", ADAPTER)[1])
        else:
            if Retractions.of(stream).covers(stream[-1]) or _learning(stream):
                return  # teach only from a clean end (the CLI would refuse otherwise)
            append(stream, more)
    except RobotaTeachError:
        return  # refused: nothing appended


def _learning(stream: list[StoredEvent]) -> bool:
    return fold(ADAPTER, stream).hierarchy.active is not None


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(TAUGHT, OPERATIONS, st.lists(episode(), max_size=3))
def test_edits_keep_episodes_stable_and_memories_valid(taught, operations, later) -> None:
    stream: list[StoredEvent] = []
    append(stream, [SessionStarted("s", "khepera", 1)])
    for events in taught:
        append(stream, events)
    starts: dict[int, int] = {}
    for op, n in operations:
        before = len(stream)
        apply(stream, op, n, later.pop(0) if op == "teach" and later else [])
        found = episodes_of(stream)
        for episode_ in found:
            start = next(e.position for e in episode_.members
                         if e.event_type == "LearningStarted")
            assert starts.setdefault(episode_.number, start) == start, "numbers never move"
        members = [e.version for ep in found for e in ep.members]
        assert len(members) == len(set(members)), "an event in two episodes"
        retractions = Retractions.of(stream)
        for episode_ in found:
            if episode_.retracted == "yes":
                assert all(retractions.covers(e) for e in episode_.members)
        state = memory(stream)  # folds without a ValidationError
        if op == "undo" and len(stream) > before:
            append(stream, [editing.plan_redo(stream, "s", ADAPTER)[1]])
            redone = memory(stream)
            append(stream, [editing.plan_undo(stream, "s", ADAPTER)[1]])
            assert memory(stream) == state
            assert redone == memory(stream[:before])
