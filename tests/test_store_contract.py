"""The event store contract, run against a SQLite file and a real PostgreSQL server."""

from __future__ import annotations

import multiprocessing as mp

import pytest

from robota_teach.core.errors import ConcurrencyConflictError, InvalidEventError
from robota_teach.core.events import NewEvent
from robota_teach.storage.store import EventStore
from tests.store_helpers import TestNoted

WRITERS = 4
APPENDS_PER_WRITER = 25


class TestEventStoreContract:
    @pytest.fixture
    def store(self, any_url: str):
        with EventStore.open(any_url) as s:
            yield s

    def test_append_and_read_back(self, store: EventStore) -> None:
        events = [NewEvent(TestNoted(n, f"t{n}"), tick=10 * n) for n in range(3)]
        stored = store.append("s1", events, expected_version=0)
        assert [e.version for e in stored] == [1, 2, 3]
        back = store.read_stream("s1")
        assert [e.event for e in back] == [e.event for e in events]
        assert [e.tick for e in back] == [0, 10, 20]
        assert [e.position for e in back] == [e.position for e in stored]
        assert store.stream_version("s1") == 3
        assert store.stream_version("missing") == 0

    def test_stale_expected_version_is_a_conflict(self, store: EventStore) -> None:
        store.append("s1", [TestNoted(1)], expected_version=0)
        with pytest.raises(ConcurrencyConflictError) as info:
            store.append("s1", [TestNoted(2)], expected_version=0)
        assert (info.value.expected, info.value.actual) == (0, 1)
        assert [e.event for e in store.read_stream("s1")] == [TestNoted(1)]

    def test_positions_are_gap_free_and_increasing_across_streams(self, store: EventStore) -> None:
        store.append("a", [TestNoted(1), TestNoted(2)], expected_version=0)
        with pytest.raises(ConcurrencyConflictError):
            store.append("b", [TestNoted(3)], expected_version=5)
        store.append("b", [TestNoted(4)], expected_version=0)
        store.append("a", [TestNoted(5)], expected_version=2)
        positions = [e.position for e in store.read_all()]
        assert positions == [1, 2, 3, 4]
        assert [e.position for e in store.read_all(after=2, limit=1)] == [3]
        assert [e.event.n for e in store.read_all(stream="a")] == [1, 2, 5]

    def test_failing_batch_leaves_nothing_behind(self, store: EventStore) -> None:
        store.append("s1", [TestNoted(1)], expected_version=0)
        bad = TestNoted(2, text="x"), TestNoted(3, text=float("nan"))  # type: ignore[arg-type]
        with pytest.raises(InvalidEventError):
            store.append("s1", list(bad), expected_version=1)
        with pytest.raises(ConcurrencyConflictError):
            store.append("s1", [TestNoted(4), TestNoted(5)], expected_version=7)
        assert [e.event.n for e in store.read_all()] == [1]
        assert store.head_position() == 1

    def test_concurrent_writers_lose_nothing(self, any_url: str) -> None:
        EventStore.open(any_url).close()  # create the schema before the writers race
        ctx = mp.get_context("spawn")
        start = ctx.Barrier(WRITERS)
        with ctx.Pool(WRITERS, initializer=_share_barrier, initargs=(start,)) as pool:
            results = pool.starmap(_writer, [(any_url, w) for w in range(WRITERS)])
        acknowledged = [ack for acks, _ in results for ack in acks]
        with EventStore.open(any_url) as store:
            stored = list(store.read_all())
        assert sorted((e.event.n, e.event.text) for e in stored) == sorted(acknowledged)
        assert len(acknowledged) == WRITERS * APPENDS_PER_WRITER
        assert [e.position for e in stored] == list(range(1, len(stored) + 1))
        assert [e.version for e in stored] == list(range(1, len(stored) + 1))
        # A reported conflict is genuine: another writer had appended in between.
        assert all(genuine for _, conflicts in results for genuine in conflicts)


_START: object = None


def _share_barrier(barrier: object) -> None:
    global _START
    _START = barrier


def _writer(url: str, writer: int) -> tuple[list[tuple[int, str]], list[bool]]:
    """Append to one shared stream, re-reading the version after each reported conflict.

    Returns the acknowledged events and, for each conflict, whether it was genuine.
    """
    acknowledged: list[tuple[int, str]] = []
    conflicts: list[bool] = []
    with EventStore.open(url) as store:
        _START.wait()  # type: ignore[attr-defined]  # all writers race from the same moment
        n = 0
        while n < APPENDS_PER_WRITER:
            version = store.stream_version("shared")
            try:
                store.append("shared", [TestNoted(n, f"w{writer}")], expected_version=version)
            except ConcurrencyConflictError as exc:
                conflicts.append(exc.expected == version and exc.actual > version)
                continue
            acknowledged.append((n, f"w{writer}"))
            n += 1
    return acknowledged, conflicts
