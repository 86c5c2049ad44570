"""Retract and restore refuse what makes no sense, and a retraction survives export and import.

A retraction names its session's own stream versions, never reaches past the events before it,
and is checked the same way when a session is imported.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robota_teach.app import khepera
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent, canonical_json, decode
from robota_teach.core.retraction import (
    EventsRetracted,
    RetractionRestored,
    Retractions,
    check_stream,
    effective_events,
)
from robota_teach.core.session import SessionStarted
from robota_teach.storage.store import EventStore, RawEvent
from tests.cli_helpers import cli, sha256


def two_episodes(store: EventStore, name: str = "k") -> None:
    """Avoid taught twice: three forwards, then two left turns (positions printed below)."""
    khepera.new_session(store, name, 3, "obstacle-room")
    for actions in (["forward"] * 3, ["turn_left"] * 2):
        khepera.learn_start(store, name, "task", "Avoid")
        for action in actions:
            khepera.mould(store, name, action)
        khepera.learn_stop(store, name)


def positions(store: EventStore, session: str, event_type: str) -> list[int]:
    return [e.position for e in store.read_stream(session) if e.event_type == event_type]


def rows(db: Path, session: str = "k", competence: str = "Avoid") -> list[str]:
    shown = json.loads(cli(db, "memory", "show", session, competence, "--json").stdout)
    return [r["label"] for r in shown["rows"]]


def test_retracting_past_the_end_is_refused_and_teaching_goes_on(live_store, db_path) -> None:
    two_episodes(live_store)
    before = sha256(db_path)
    result = cli(db_path, "retract", "k", "--from", "2", "--to", "1000000")
    assert result.exit_code == 1
    assert result.stderr.startswith("Error: --to 1000000 is beyond the end of the session")
    assert sha256(db_path) == before
    assert cli(db_path, "learn", "k", "start", "--level", "task", "--label", "Avoid").exit_code == 0
    assert cli(db_path, "mould", "k", "backward").exit_code == 0
    assert cli(db_path, "learn", "k", "stop").exit_code == 0
    assert rows(db_path) == ["forward"] * 3 + ["turn_left"] * 2 + ["backward"]
    assert cli(db_path, "check").exit_code == 0


@pytest.mark.parametrize(("first", "last", "message"), [
    ("9", "3", "--from 9 is after --to 3"),
    ("0", "3", "positions start at 1"),
    ("1", "3", "first event (its start) cannot be retracted"),
])
def test_malformed_ranges_are_refused(live_store, db_path, first, last, message) -> None:
    two_episodes(live_store)
    before = sha256(db_path)
    result = cli(db_path, "retract", "k", "--from", first, "--to", last)
    assert result.exit_code == 1 and message in result.stderr, result.stderr
    assert sha256(db_path) == before


def test_bookkeeping_and_already_retracted_ranges_are_refused(live_store, db_path) -> None:
    two_episodes(live_store)
    second = positions(live_store, "k", "LearningStarted")[1]
    end = live_store.head_position()
    assert cli(db_path, "retract", "k", "--from", str(second), "--to", str(end)).exit_code == 0
    retraction = live_store.head_position()
    before = sha256(db_path)
    again = cli(db_path, "retract", "k", "--from", str(second), "--to", str(end))
    assert again.exit_code == 1 and "already left out" in again.stderr
    over = cli(db_path, "retract", "k", "--from", str(second), "--to", str(retraction))
    assert over.exit_code == 1 and "cannot contain retract or restore" in over.stderr
    not_one = cli(db_path, "restore", "k", str(second))
    assert not_one.exit_code == 1
    assert f"no retraction in force at position {second} (in force: {retraction})" in \
        not_one.stderr
    assert sha256(db_path) == before
    assert cli(db_path, "restore", "k", str(retraction)).exit_code == 0
    twice = cli(db_path, "restore", "k", str(retraction))
    assert twice.exit_code == 1 and "in force: none" in twice.stderr


def test_a_retraction_survives_export_and_import_elsewhere(live_store, db_path,
                                                          tmp_path) -> None:
    """Versions, not global positions: the imported session lands at other positions."""
    two_episodes(live_store)
    second = positions(live_store, "k", "LearningStarted")[1]
    cli(db_path, "retract", "k", "--from", str(second), "--to", str(live_store.head_position()))
    assert rows(db_path) == ["forward"] * 3
    exported = tmp_path / "k.jsonl"
    assert cli(db_path, "export", "k", "-o", str(exported), "--include-retracted").exit_code == 0
    other = tmp_path / "other.db"
    for name in ("a", "b", "c"):
        cli(other, "session", "new", name, "--robot", "robota")
    assert cli(other, "import", str(exported)).exit_code == 0
    assert rows(other) == ["forward"] * 3
    assert cli(other, "check").exit_code == 0
    assert cli(other, "replay", "k", "--verify").exit_code == 0


def _export_with(path: Path, db: Path, tmp: Path, payload: dict, event_type: str,
                 schema: int = 2) -> Path:
    """The export of session k with one more bookkeeping line appended by hand."""
    exported = tmp / "k.jsonl"
    assert cli(db, "export", "k", "-o", str(exported), "--include-retracted").exit_code == 0
    lines = exported.read_text().splitlines()
    header = json.loads(lines[0])
    header["events"] += 1
    last = json.loads(lines[-1])
    extra = {**last, "version": last["version"] + 1, "type": event_type,
             "schema_version": schema, "payload": payload}
    path.write_text("\n".join([canonical_json(header), *lines[1:], canonical_json(extra)]) + "\n")
    return path


@pytest.mark.parametrize(("event_type", "payload", "schema", "message"), [
    ("EventsRetracted", {"from_version": 2, "to_version": 1000000, "reason": "", "undo": False},
     2, "retraction reaches version 1000000, beyond the events before it"),
    ("EventsRetracted", {"from_version": 1, "to_version": 3, "reason": "", "undo": False},
     2, "the session's start (version 1) cannot be retracted"),
    ("EventsRetracted", {"from_version": 5, "to_version": 3, "reason": "", "undo": False},
     2, "retraction from version 5 is after its end 3"),
    ("EventsRetracted", {"from_position": 2, "to_position": 4, "reason": ""},
     1, "this EventsRetracted names global positions of the database it was written in "
        "(schema 1), which mean nothing in another"),
    ("RetractionRestored", {"retraction_version": 3}, 2, "restores version 3, which is no "
     "retraction in force"),
])
def test_an_import_refuses_bad_retractions(live_store, db_path, tmp_path, event_type, payload,
                                           schema, message) -> None:
    two_episodes(live_store)
    bad = _export_with(tmp_path / "bad.jsonl", db_path, tmp_path, payload, event_type, schema)
    other = tmp_path / "other.db"
    cli(other, "session", "new", "a", "--robot", "robota")
    before = sha256(other)
    result = cli(other, "import", str(bad))
    assert result.exit_code == 1
    assert result.stderr == f"Error: {bad} line 12: {message}\n"
    assert sha256(other) == before


# ---- the pure rules ----------------------------------------------------------------------

def _stream(*events) -> list[StoredEvent]:
    return [StoredEvent(n * 10, "s", n, e.event_type, e.schema_version, n, "", e)
            for n, e in enumerate(events, start=1)]


def test_a_retraction_never_covers_itself_or_what_comes_after_it() -> None:
    start = SessionStarted("s", "khepera", 1)
    stream = _stream(start, start, EventsRetracted(2, 99), start, EventsRetracted(4, 4), start)
    retractions = Retractions.of(stream)
    assert [retractions.covers(e) for e in stream] == [False, True, False, True, False, False]
    assert [e.version for e in effective_events(stream)] == [1, 6]


def test_schema_1_retractions_still_count_by_position_where_they_were_written() -> None:
    legacy = decode("EventsRetracted", 1, '{"from_position":20,"reason":"x","to_position":30}')
    assert legacy == EventsRetracted(None, None, "x", False, (20, 30))
    start = SessionStarted("s", "khepera", 1)
    stream = _stream(start, start, start, start, legacy)  # positions 10, 20, 30, 40, 50
    assert [e.version for e in effective_events(stream)] == [1, 4]
    restore = decode("RetractionRestored", 1, '{"retraction_position":50}')
    assert [e.version for e in effective_events([*stream, *_stream(*[start] * 6)[5:]])] == \
        [1, 4, 6]
    stream.append(StoredEvent(60, "s", 6, restore.event_type, 2, 6, "", restore))
    assert [e.version for e in effective_events(stream)] == [1, 2, 3, 4]


def test_new_retraction_payloads_name_versions_only() -> None:
    assert EventsRetracted(4, 9, "bad").to_payload() == {
        "from_version": 4, "to_version": 9, "reason": "bad", "undo": False}
    assert RetractionRestored(7).to_payload() == {"retraction_version": 7}


def test_check_stream_accepts_a_well_formed_history() -> None:
    check_stream([(5, EventsRetracted(2, 4)), (6, RetractionRestored(5)),
                  (9, EventsRetracted(7, 8))])
    with pytest.raises(ValidationError, match="version 7: retraction range contains"):
        check_stream([(5, EventsRetracted(2, 4)), (7, EventsRetracted(3, 6))])


def test_raw_schema_1_rows_are_honoured_in_their_own_database(live_store, db_path) -> None:
    """A database written before retractions named versions keeps its meaning."""
    two_episodes(live_store)
    second = positions(live_store, "k", "LearningStarted")[1]
    end = live_store.head_position()
    payload = canonical_json({"from_position": second, "to_position": end, "reason": ""})
    raw = RawEvent(0, "EventsRetracted", 1, payload, 9, live_store.clock())
    with live_store.transaction() as conn:
        live_store.append_in(conn, "k", [raw], live_store.stream_version("k"))
    assert rows(db_path) == ["forward"] * 3
    assert cli(db_path, "check").exit_code == 0
    restored = cli(db_path, "restore", "k", str(end + 1))
    assert restored.exit_code == 0, restored.stderr
    assert rows(db_path) == ["forward"] * 3 + ["turn_left"] * 2


def test_replay_verifies_after_a_retracted_stop_and_more_teaching(live_store, db_path) -> None:
    """Replay honours retractions as it goes: moulding after a retracted stop still learns."""
    two_episodes(live_store)
    stop = positions(live_store, "k", "LearningStopped")[-1]
    assert cli(db_path, "retract", "k", "--from", str(stop), "--to", str(stop)).exit_code == 0
    assert cli(db_path, "mould", "k", "backward").exit_code == 0
    assert cli(db_path, "learn", "k", "stop").exit_code == 0
    assert rows(db_path) == ["forward"] * 3 + ["turn_left"] * 2 + ["backward"]
    result = cli(db_path, "replay", "k", "--verify", "--json")
    assert result.exit_code == 0, result.stdout
    assert cli(db_path, "check").exit_code == 0


def test_export_and_memory_show_leave_retracted_events_out_unless_asked(
        live_store, db_path, tmp_path) -> None:
    two_episodes(live_store)
    second = positions(live_store, "k", "LearningStarted")[1]
    end = live_store.head_position()
    cli(db_path, "retract", "k", "--from", str(second), "--to", str(end))
    assert rows(db_path) == ["forward"] * 3
    shown = json.loads(cli(db_path, "memory", "show", "k", "Avoid", "--include-retracted",
                           "--json").stdout)
    assert [r["label"] for r in shown["rows"]] == ["forward"] * 3 + ["turn_left"] * 2
    view, whole = tmp_path / "view.jsonl", tmp_path / "whole.jsonl"
    result = cli(db_path, "export", "k", "-o", str(view))
    said = " ".join(result.stdout.split())  # rich wraps long lines
    assert said.replace(" ", "") == f"Exported 6 events of 'k' to {view} (5 retracted left " \
        "out).".replace(" ", "")
    lines = [json.loads(line) for line in view.read_text().splitlines()]
    assert lines[0]["left_out"] == 5 and lines[0]["events"] == 6
    assert [e["version"] for e in lines[1:]] == [1, 2, 3, 4, 5, 6]
    assert cli(db_path, "export", "k", "-o", str(whole), "--include-retracted").exit_code == 0
    assert len(whole.read_text().splitlines()) == 1 + 11
    other = tmp_path / "other.db"
    refused = cli(other, "import", str(view))
    assert refused.exit_code == 1
    assert refused.stderr == (f"Error: {view} leaves out 5 retracted events, so it cannot "
                              "become a session; export it with --include-retracted to copy "
                              "the whole session\n")


def test_the_exporters_helper_reads_only_bookkeeping_and_agrees(live_store, db_path) -> None:
    from robota_teach.storage.transfer import retractions_of

    two_episodes(live_store)
    second = positions(live_store, "k", "LearningStarted")[1]
    mould = str(second + 1)
    assert cli(db_path, "retract", "k", "--from", mould, "--to", mould).exit_code == 0
    stream = live_store.read_stream("k")
    left_out = retractions_of(live_store, "k")
    assert [e.version for e in stream if left_out.kept(e)] == \
        [e.version for e in effective_events(stream)] == [1, 2, 3, 4, 5, 6, 7, 9, 10]


@pytest.mark.parametrize(("payload", "message"), [
    ({"from_version": 3, "to_version": 99, "reason": "", "undo": False},
     "retraction reaches version 99, beyond the events before it"),
    ({"from_version": 6, "to_version": 3, "reason": "", "undo": False},
     "retraction from version 6 is after its end 3"),
])
def test_check_reports_a_stored_retraction_no_import_would_take(live_store, db_path, payload,
                                                                message) -> None:
    two_episodes(live_store)
    raw = RawEvent(0, "EventsRetracted", 2, canonical_json(payload), 9, live_store.clock())
    with live_store.transaction() as conn:
        bad = live_store.append_in(conn, "k", [raw], live_store.stream_version("k"))[0]
    report = json.loads(cli(db_path, "check", "--json").stdout)
    assert report["ok"] is False
    assert report["problems"][0] == (f"session 'k': position {bad.position} (version "
                                     f"{bad.version}): {message}")
