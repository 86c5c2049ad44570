"""The live projection mechanism, with a toy memory: incremental, checkpoints, retraction."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from robota_teach.app import projections
from robota_teach.app.projections import MemoryProjections
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent
from robota_teach.core.retraction import EventsRetracted, RetractionRestored
from robota_teach.storage.store import EventStore
from tests.store_helpers import TestNoted


class SumAdapter:
    """Memory = the list of every TestNoted.n seen, in order."""

    robot = "khepera"

    def start(self) -> list[int]:
        return []

    def apply(self, state: list[int], stored: StoredEvent) -> list[int]:
        if isinstance(stored.event, TestNoted):
            if stored.event.text == "boom":
                raise ValidationError("the fold refuses this event")
            state.append(stored.event.n)
        return state

    def dump(self, state: list[int]) -> dict[str, Any]:
        return {"seen": list(state)}

    def load(self, data: dict[str, Any]) -> list[int]:
        return list(data["seen"])


@pytest.fixture
def store(any_url: str):
    """These run on SQLite and on PostgreSQL: projections commit in the append's transaction."""
    with EventStore.open(any_url) as s:
        yield s


@pytest.fixture
def live(store: EventStore) -> MemoryProjections:
    memory = MemoryProjections(store, adapters={"khepera": SumAdapter()}).attach()
    store.create_session("s", "khepera", 1)
    return memory


def append(store: EventStore, *ns: int, text: str = "") -> None:
    store.append("s", [TestNoted(n, text) for n in ns], store.stream_version("s"))


def test_memory_follows_appends_and_tracks_the_position(store, live) -> None:
    append(store, 1, 2)
    append(store, 3)
    state, _ = live.state_at("s")
    assert state == [1, 2, 3]
    assert store.load_projection("memory:s")[0] == store.head_position()
    assert live.difference_from_rebuild("s") is None


def test_a_refused_event_leaves_log_and_projection_unchanged(store, live) -> None:
    append(store, 1)
    before = store.load_projection("memory:s")
    with pytest.raises(ValidationError):
        append(store, 2, 3, text="boom")
    assert store.stream_version("s") == 2
    assert store.load_projection("memory:s") == before
    append(store, 4)
    assert live.state_at("s")[0] == [1, 4]


def test_state_at_any_position_is_checkpoint_plus_tail(store, live, monkeypatch) -> None:
    monkeypatch.setattr(projections, "CHECKPOINT_MIN", 5)
    for n in range(40):
        append(store, n)
    positions = [e.position for e in store.read_stream("s")]
    assert store.nearest_checkpoint("memory:s", at=positions[-1]) is not None
    for k, position in enumerate(positions):
        assert live.state_at("s", position)[0] == list(range(max(0, k)))
    # a fresh process (no live cache) sees the same
    fresh = MemoryProjections(store, adapters={"khepera": SumAdapter()})
    assert fresh.state_at("s")[0] == list(range(40))


def test_retract_and_restore(store, live) -> None:
    append(store, 1)
    append(store, 2, 3)
    append(store, 4)
    bad = [e.position for e in store.read_stream("s") if getattr(e.event, "n", 0) in (2, 3)]
    store.append("s", [EventsRetracted(bad[0], bad[-1])], store.stream_version("s"))
    assert live.state_at("s")[0] == [1, 4]
    append(store, 5)
    assert live.state_at("s")[0] == [1, 4, 5]
    retraction = store.read_stream("s")[-2].position
    store.append("s", [RetractionRestored(retraction)], store.stream_version("s"))
    assert live.state_at("s")[0] == [1, 2, 3, 4, 5]
    assert live.difference_from_rebuild("s") is None
    assert len(store.read_stream("s")) == 8, "the log itself is never rewritten"


def test_rebuild_equals_the_live_projection(store, live) -> None:
    for n in range(10):
        append(store, n)
    assert live.rebuild("s") == live.state_at("s")[0]
    assert live.difference_from_rebuild("s") is None


def test_a_retraction_refolds_from_the_checkpoint_before_what_it_reaches(store, monkeypatch
                                                                         ) -> None:
    monkeypatch.setattr(projections, "CHECKPOINT_MIN", 5)
    folded: list[int] = []

    class Counting(SumAdapter):
        def apply(self, state: list[int], stored: StoredEvent) -> list[int]:
            folded.append(stored.position)
            return super().apply(state, stored)

    adapters = {"khepera": Counting()}
    live = MemoryProjections(store, adapters=adapters).attach()
    store.create_session("s", "khepera", 1)
    for n in range(60):
        append(store, n)
    version = {e.event.n: e.version for e in store.read_stream("s")
               if isinstance(e.event, TestNoted)}

    def folds_of(append_it: Callable[[], object]) -> int:
        """How many events the projection folded to take in one append."""
        folded.clear()
        append_it()
        return len(folded)

    def retract(lo: int, hi: int) -> int:
        return folds_of(lambda: store.append("s", [EventsRetracted(version[lo], version[hi])],
                                             store.stream_version("s")))

    def expect(kept: list[int]) -> None:
        assert live.state_at("s")[0] == kept
        assert live.difference_from_rebuild("s") is None  # equal to a full rebuild
        fresh = MemoryProjections(store, adapters={"khepera": SumAdapter()})
        assert fresh.state_at("s")[0] == kept  # and so is a process without the live state

    # the last acts: folded from the checkpoint before them (at most 5 events back, and the
    # tail after it), not from the start
    assert retract(55, 57) == 12  # after the checkpoint before 55, less the 3
    expect([n for n in range(60) if not 55 <= n <= 57])
    assert retract(3, 4) > 50  # an early one reaches behind every checkpoint after it
    expect([n for n in range(60) if n not in (3, 4) and not 55 <= n <= 57])
    before = store.read_stream("s")[-1].position - 1  # just before the (3, 4) retraction
    for reader in (live, MemoryProjections(store, adapters={"khepera": SumAdapter()})):
        assert reader.state_at("s", before)[0] == [n for n in range(60) if not 55 <= n <= 57]
    for n in range(60, 70):
        append(store, n)
        version[n] = store.stream_version("s")
    # undo the act just taught: folded from the checkpoint the refold above left, 60..68
    assert retract(69, 69) == 9
    expect([n for n in range(69) if n not in (3, 4) and not 55 <= n <= 57])
    late = next(e for e in store.read_stream("s")
                if e.event == EventsRetracted(version[55], version[57]))
    restored = folds_of(lambda: store.append("s", [RetractionRestored(late.version)],
                                             store.stream_version("s")))
    assert restored > 50  # every checkpoint before 55 predates the (3, 4) retraction
    expect([n for n in range(69) if n not in (3, 4)])
