"""The import corpus: malformed, foreign and inconsistent export files, each refused whole.

Each case starts from a real export (a taught Khepera session, a Robota session), renamed so
that the untouched file would be accepted, and breaks one thing. Every refusal names the line
(and field) and leaves the database byte for byte as it was.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from tests.bad_inputs import (
    Lines,
    Mutation,
    assert_ok,
    assert_refused,
    copy_db,
    export_records,
    renamed,
    run_cli,
    write_lines,
)

DELETE = object()


@pytest.fixture(scope="module")
def corpus_db(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Lines, Lines]:
    """A database with a taught Khepera session 'k' and a Robota session 'r', and their exports."""
    folder = tmp_path_factory.mktemp("import-corpus")
    db = folder / "corpus.db"
    for args in (
        ["session", "new", "k", "--robot", "khepera", "--world", "empty", "--seed", "7"],
        ["learn", "k", "start", "--level", "task", "--label", "Go"],
        ["mould", "k", "forward", "--times", "2"], ["goal", "k"], ["learn", "k", "stop"],
        ["mould", "k", "turn_left"],
        ["session", "new", "r", "--robot", "robota", "--seed", "3"],
        ["press", "r", "1"], ["show", "r", "hand-left"], ["wait", "r", "20"], ["press", "r", "2"],
    ):
        assert_ok(db, *args)
    for name in ("k", "r"):
        assert_ok(db, "export", name, "-o", str(folder / f"{name}.jsonl"))
    return db, export_records(folder / "k.jsonl"), export_records(folder / "r.jsonl")


def _index(records: Lines, where: int | str) -> int:
    if isinstance(where, int):
        return where
    return next(n for n, r in enumerate(records) if n and r["type"] == where)


def put(where: int | str, path: str, value: Any) -> Mutation:
    """Set (or with DELETE remove) ``path`` (dotted, numbers index lists) in one record."""

    def mutate(records: Lines) -> Lines:
        target: Any = records[_index(records, where)]
        *parents, last = path.split(".")
        for key in parents:
            target = target[int(key)] if isinstance(target, list) else target[key]
        key_or_index: Any = int(last) if isinstance(target, list) else last
        if value is DELETE:
            del target[key_or_index]
        else:
            target[key_or_index] = value
        return records

    return mutate


def both(path: str, value: Any) -> Mutation:
    """Change a session field in the header and in the SessionStarted payload alike."""

    def mutate(records: Lines) -> Lines:
        records[0]["session"][path] = value
        records[1]["payload"][path] = value
        return records

    return mutate


def text(fn: Any) -> Mutation:
    """A mutation of the file's text (lines joined), for what JSON cannot express."""

    def mutate(records: Lines) -> str:
        lines = [json.dumps(r, sort_keys=True) for r in records]
        return fn(lines)

    return mutate


def insert(where: int, record_of: Any) -> Mutation:
    def mutate(records: Lines) -> Lines:
        record = record_of(records)
        records.insert(where, record)
        for n, r in enumerate(records[1:], start=1):
            r["version"] = n
        records[0]["events"] = len(records) - 1
        return records

    return mutate


def event(kind: str, payload: dict[str, Any], tick: int = 0, schema: int = 1) -> Any:
    def make(records: Lines) -> dict[str, Any]:
        return {"version": 0, "type": kind, "schema_version": schema,
                "payload": payload, "tick": tick, "recorded_at": records[1]["recorded_at"]}

    return make


def nested(depth: int) -> Any:
    value: Any = 1
    for _ in range(depth):
        value = [value]
    return value


HEADER_CASES: dict[str, tuple[Mutation, str]] = {
    "format version 0": (put(0, "format_version", 0), "export format version 0"),
    "format version -7": (put(0, "format_version", -7), "export format version -7"),
    "format version true": (put(0, "format_version", True), "export format version true"),
    "format version 3": (put(0, "format_version", 3), "export format version 3"),
    "format version text": (put(0, "format_version", "2"), "export format version \"2\""),
    "format version null": (put(0, "format_version", None), "export format version null"),
    "format version 1.5": (put(0, "format_version", 1.5), "export format version 1.5"),
    "no format": (put(0, "format", DELETE), "not a robota-teach export"),
    "other format": (put(0, "format", "other"), "not a robota-teach export"),
    "header not object": (text(lambda ls: "\n".join(["[1, 2]", *ls[1:]])),
                          "line 1: expected a JSON object"),
    "events count wrong": (put(0, "events", 99), "header announces 99 events"),
    "events count negative": (put(0, "events", -1), "field 'events'"),
    "events count text": (put(0, "events", "7"), "field 'events'"),
    "events count bool": (put(0, "events", True), "field 'events'"),
    "events count huge": (put(0, "events", 2**70), "field 'events'"),
    "header extra key": (put(0, "comment", "hi"), "unknown field 'comment'"),
    "no session": (put(0, "session", DELETE), "missing field 'session'"),
    "session not object": (put(0, "session", "k"), "field 'session' must be a JSON object"),
    "session missing seed": (put(0, "session.seed", DELETE), "missing field 'session.seed'"),
    "session extra key": (put(0, "session.owner", "me"), "unknown field 'session.owner'"),
    "name empty": (both("name", ""), "field 'session.name': must not be empty"),
    "name spaces": (both("name", " k9"), "leading or trailing spaces"),
    "name newline": (both("name", "k\n9"), "control characters"),
    "name 10000 chars": (both("name", "n" * 10_000), "at most 200"),
    "name number": (both("name", 123), "expected text"),
    "name null": (both("name", None), "expected text"),
    "robot drama": (both("robot", "drama"), "is not one of khepera, robota"),
    "robot os.path": (both("robot", "os.path"), "is not one of khepera, robota"),
    "robot number": (both("robot", 1), "expected text"),
    "seed fraction": (both("seed", 3.9), "field 'session.seed': expected a whole number"),
    "seed text": (both("seed", "s"), "field 'session.seed': expected a whole number"),
    "seed negative": (both("seed", -1), "below the minimum 0"),
    "seed 2**64": (both("seed", 2**64), "does not fit in 64 bits"),
    "seed bool": (both("seed", True), "expected a whole number"),
    "kind weird": (both("kind", "weird"), "is not one of teaching, run"),
    "kind null": (both("kind", None), "expected text"),
    "parent number": (both("parent", 5), "field 'session.parent'"),
    "parent empty": (both("parent", ""), "field 'session.parent'"),
    "settings text": (both("settings", "x"), "field 'session.settings': expected an object"),
    "settings list": (both("settings", []), "field 'session.settings': expected an object"),
    "settings null": (both("settings", None), "field 'session.settings': expected an object"),
    "settings deep": (both("settings", {"x": nested(200)}), "nested more than"),
    "created_at word": (put(0, "session.created_at", "yesterday"), "ISO 8601"),
    "created_at 2MB": (put(0, "session.created_at", "2" * 2_000_000), "ISO 8601"),
    "created_at naive": (put(0, "session.created_at", "2026-01-01T00:00:00"), "time zone"),
    "created_at number": (put(0, "session.created_at", 5), "ISO 8601"),
}

ENVELOPE_CASES: dict[str, tuple[Mutation, str]] = {
    "version text": (put(2, "version", "3"), "line 3: field 'version' must be a whole number"),
    "version fraction": (put(2, "version", 3.7), "line 3: field 'version'"),
    "version bool": (put(2, "version", True), "line 3: field 'version'"),
    "version 0": (put(2, "version", 0), "line 3: field 'version' must be from 1"),
    "version huge": (put(2, "version", 2**40), "line 3: field 'version' must be from 1"),
    "version skipped": (put(3, "version", 9), "line 4: stream version 9, expected 3"),
    "type unknown": (put(2, "type", "Bogus"), "line 3: field 'type': unknown event type"),
    "type module path": (put(2, "type", "os.path"), "unknown event type \"os.path\""),
    "type number": (put(2, "type", 12), "unknown event type 12"),
    "type null": (put(2, "type", None), "unknown event type null"),
    "schema version 0": (put(2, "schema_version", 0), "field 'schema_version' must be from 1"),
    "schema version newer": (put(2, "schema_version", 2), "field 'schema_version'"),
    "schema version text": (put(2, "schema_version", "1"), "field 'schema_version'"),
    "schema version bool": (put(2, "schema_version", True), "field 'schema_version'"),
    "tick negative": (put(3, "tick", -1), "line 4: field 'tick' must be from 0"),
    "tick fraction": (put(3, "tick", 3.99), "line 4: field 'tick' must be a whole number"),
    "tick text": (put(3, "tick", "3"), "line 4: field 'tick' must be a whole number"),
    "tick bool": (put(3, "tick", False), "line 4: field 'tick' must be a whole number"),
    "tick 2**64": (put(3, "tick", 2**64), "line 4: field 'tick' must be from 0"),
    "recorded_at word": (put(3, "recorded_at", "now"), "line 4: field 'recorded_at'"),
    "recorded_at 2MB": (put(3, "recorded_at", "9" * 2_000_000), "line 4: field 'recorded_at'"),
    "recorded_at null": (put(3, "recorded_at", None), "line 4: field 'recorded_at'"),
    "payload text": (put(3, "payload", "x"), "line 4: field 'payload' must be a JSON object"),
    "payload list": (put(3, "payload", [1]), "line 4: field 'payload' must be a JSON object"),
    "missing tick": (put(3, "tick", DELETE), "line 4: missing field 'tick'"),
    "missing payload": (put(3, "payload", DELETE), "line 4: missing field 'payload'"),
    "extra envelope key": (put(3, "note", 1), "line 4: unknown field 'note'"),
    "position given": (put(3, "position", 4), "line 4: unknown field 'position'"),
    "left out events": (put(0, "left_out", 2), "leaves out 2 retracted events"),
}

PAYLOAD_CASES: dict[str, tuple[Mutation, str]] = {
    "action number": (put("PrimitiveMoulded", "payload.action", 5), "field 'payload.action'"),
    "action empty": (put("PrimitiveMoulded", "payload.action", ""), "must not be empty"),
    "action long": (put("PrimitiveMoulded", "payload.action", "a" * 100), "at most 64"),
    "continuous int": (put("PrimitiveMoulded", "payload.continuous", 0), "expected true or false"),
    "continuous text": (put("PrimitiveMoulded", "payload.continuous", "no"), "true or false"),
    "continuous null": (put("PrimitiveMoulded", "payload.continuous", None), "true or false"),
    "state text": (put("PrimitiveMoulded", "payload.state", "x"), "field 'payload.state'"),
    "state item text": (put("PrimitiveMoulded", "payload.state.3", "a"), "payload.state[3]"),
    "state item bool": (put("PrimitiveMoulded", "payload.state.0", True), "payload.state[0]"),
    "state item null": (put("PrimitiveMoulded", "payload.state.1", None), "payload.state[1]"),
    "state object": (put("PrimitiveMoulded", "payload.state", {}), "field 'payload.state'"),
    "state too short": (put("PrimitiveMoulded", "payload.state", [1.0]), "line 4: "),
    "executed number": (put("PrimitiveMoulded", "payload.executed", 5), "payload.executed"),
    "executed item number": (put("PrimitiveMoulded", "payload.executed", [5]),
                             "payload.executed[0]"),
    "executed unknown primitive": (put("PrimitiveMoulded", "payload.executed", ["fly"]),
                                   "field 'executed[0]': stored \"fly\""),
    "mould extra field": (put("PrimitiveMoulded", "payload.speed", 3),
                          "field 'payload.speed' is not one of its fields"),
    "mould missing field": (put("PrimitiveMoulded", "payload.state", DELETE),
                            "field 'payload.state': missing"),
    "level weird": (put("LearningStarted", "payload.level", "weird"), "is not one of"),
    "label empty": (put("LearningStarted", "payload.label", ""), "must not be empty"),
    "label number": (put("LearningStarted", "payload.label", 7), "expected text"),
    "label primitive": (put("LearningStarted", "payload.label", "forward"), "primitive name"),
    "stop other label": (put("LearningStopped", "payload.label", "Other"), "not 'Other'"),
    "goal state text": (put("GoalMarked", "payload.state", ["x"]), "payload.state[0]"),
    "executed capped text": (put("CompetenceExecuted", "payload.capped", "yes"),
                             "payload.capped"),
    "state changed": (put("PrimitiveMoulded", "payload.state.2", 149.5),
                      "does not re-execute to the events it holds"),
    "tick changed": (put("PrimitiveMoulded", "tick", 1),
                     "does not re-execute to the events it holds"),
}

STREAM_CASES: dict[str, tuple[Mutation, str]] = {
    "second session start": (insert(3, lambda rs: json.loads(json.dumps(rs[1]))),
                             "line 4: a second SessionStarted"),
    "first not start": (insert(1, event("LearningStopped", {"label": "Go"})),
                        "line 2: the first event must be SessionStarted"),
    "robota event in khepera": (insert(3, event("KeyPressed", {"key": 1})),
                                "line 4: a khepera session cannot hold KeyPressed"),
    "wheeled event in khepera": (insert(3, event("LearnerSensed",
                                                 {"unit": "bumper", "value": 1, "tick": 3})),
                                 "line 4: a khepera session cannot hold LearnerSensed"),
    "wheeled word in khepera": (insert(3, event("WordSpoken",
                                                {"word": "move", "speaker": "human"})),
                                "line 4: a khepera session cannot hold WordSpoken"),
    "run event in teaching": (
        insert(3, event("RunStepped", {"step": 0, "state": [0.0] * 11, "chain": ["forward"],
                                       "collided": False})),
        "line 4: a teaching session cannot hold RunStepped"),
    "drama event in khepera": (insert(3, event("ConnectionsErased",
                                               {"modality_a": "key", "modality_b": "motor"})),
                               "cannot hold ConnectionsErased"),
    "header robot differs": (put(0, "session.robot", "robota"),
                             "field 'payload.robot' does not match the header"),
    "header seed differs": (put(0, "session.seed", 8), "field 'payload.seed' does not match"),
    "header settings differ": (put(0, "session.settings", {}),
                               "field 'payload.settings' does not match"),
    "header kind run": (both("kind", "run"), "a recorded run cannot hold LearningStarted"),
    "retraction past the end": (
        insert(8, event("EventsRetracted", {"from_version": 5, "to_version": 600, "reason": "",
                                            "undo": False}, schema=2)), "line 9: "),
    "retraction of positions": (
        insert(8, event("EventsRetracted", {"from_position": 2, "to_position": 3,
                                            "reason": ""})), "line 9: "),
    "restore of nothing": (insert(8, event("RetractionRestored", {"retraction_version": 3},
                                           schema=2)), "line 9: "),
    "world invalid": (both("settings", {"world": {"arena": "big"}, "world_name": "x"}),
                      "world"),
    "no world": (both("settings", {}), "has no world to teach or run in"),
}

TEXT_CASES: dict[str, tuple[Mutation, str]] = {
    "empty file": (text(lambda ls: ""), "is empty"),
    "blank lines only": (text(lambda ls: "\n\n  \n"), "is empty"),
    "bad json line": (text(lambda ls: "\n".join([*ls[:2], "{not json", *ls[3:]])),
                      "line 3: not valid JSON"),
    "truncated line": (text(lambda ls: "\n".join([*ls[:3], ls[3][: len(ls[3]) // 2]])),
                       "line 4: not valid JSON"),
    "NaN literal": (text(lambda ls: "\n".join([*ls[:3], ls[3].replace("150.0", "NaN"),
                                              *ls[4:]])), "line 4: not valid JSON"),
    "Infinity literal": (text(lambda ls: "\n".join([*ls[:3], ls[3].replace("150.0", "Infinity"),
                                                   *ls[4:]])), "line 4: not valid JSON"),
    "1e400 in payload": (text(lambda ls: "\n".join([*ls[:3], ls[3].replace("150.0", "1e400"),
                                                   *ls[4:]])), "line 4: not valid JSON"),
    "1e400 as seed": (text(lambda ls: "\n".join([ls[0].replace('"seed": 7', '"seed": 1e400'),
                                                 *ls[1:]])), "line 1: not valid JSON"),
    "deep nesting line": (text(lambda ls: "\n".join([*ls[:3], "[" * 100_000 + "]" * 100_000,
                                                    *ls[4:]])), "line 4: JSON nested too deeply"),
    "deep nesting header": (text(lambda ls: "\n".join(["{\"a\":" * 50_000 + "1" + "}" * 50_000,
                                                      *ls[1:]])), "line 1:"),
    "event is a list": (text(lambda ls: "\n".join([*ls[:3], "[]", *ls[4:]])),
                        "line 4: expected a JSON object"),
    "huge integer text": (text(lambda ls: "\n".join([*ls[:3], ls[3].replace('"tick": ',
                                                     '"tick": 9' + "9" * 5000 + ", \"x\": "),
                                                     *ls[4:]])), "line 4: not valid JSON"),
}

ROBOTA_CASES: dict[str, tuple[Mutation, str]] = {
    "key zero": (put("KeyPressed", "payload.key", 0), "field 'payload.key': 0 is below"),
    "key negative": (put("KeyPressed", "payload.key", -3), "field 'payload.key'"),
    "key text": (put("KeyPressed", "payload.key", "1"), "field 'payload.key'"),
    "key bool": (put("KeyPressed", "payload.key", True), "field 'payload.key'"),
    "key beyond keyboard": (put("KeyPressed", "payload.key", 99), "unknown DRAMA unit 'key:99'"),
    "ticks zero": (put("TicksWaited", "payload.ticks", 0), "field 'payload.ticks'"),
    "ticks huge": (put("TicksWaited", "payload.ticks", 2**70), "field 'payload.ticks'"),
    "sensor value 2": (put("SensorChanged", "payload.value", 2), "field 'payload.value'"),
    "sensor tick negative": (put("SensorChanged", "payload.tick", -1), "field 'payload.tick'"),
    "sensor unit number": (put("SensorChanged", "payload.unit", 3), "field 'payload.unit'"),
    "move unknown": (put("DemonstratorMoved", "payload.move", "dance"), "does not re-execute"),
    "settings keys text": (both("settings", {"keys": "eight", "tick_ms": 50}),
                           "line 2: SessionStarted does not fit the session's memory"),
    "khepera event in robota": (insert(3, event("GoalMarked", {"state": [0.0] * 11})),
                                "a robota session cannot hold GoalMarked"),
    "header robot khepera": (put(0, "session.robot", "khepera"),
                             "field 'payload.robot' does not match the header"),
    "both robot khepera": (both("robot", "khepera"), "a khepera session cannot hold"),
}


def _cases(table: dict[str, tuple[Mutation, str]]) -> list[Any]:
    return [pytest.param(mutation, message, id=name) for name, (mutation, message)
            in table.items()]


def _import_refused(tmp_path: Path, db: Path, records: Lines, mutation: Mutation,
                    message: str, name: str) -> None:
    broken = mutation(renamed(records, name))
    path = write_lines(tmp_path / "broken.jsonl", broken)
    assert_refused(db, "import", str(path), message=message)
    assert run_cli(db, "sessions", "show", name).exit_code == 1


@pytest.mark.parametrize(("mutation", "message"), _cases(
    {**HEADER_CASES, **ENVELOPE_CASES, **PAYLOAD_CASES, **STREAM_CASES, **TEXT_CASES}))
def test_a_broken_khepera_export_is_refused_whole(
    corpus_db: tuple[Path, Lines, Lines], tmp_path: Path, mutation: Mutation, message: str
) -> None:
    db, khepera, _ = corpus_db
    _import_refused(tmp_path, db, khepera, mutation, message, "k-copy")


@pytest.mark.parametrize(("mutation", "message"), _cases(ROBOTA_CASES))
def test_a_broken_robota_export_is_refused_whole(
    corpus_db: tuple[Path, Lines, Lines], tmp_path: Path, mutation: Mutation, message: str
) -> None:
    db, _, robota = corpus_db
    _import_refused(tmp_path, db, robota, mutation, message, "r-copy")


@pytest.mark.parametrize("robot", ["khepera", "robota"])
def test_an_intact_renamed_export_is_accepted_and_usable(
    corpus_db: tuple[Path, Lines, Lines], tmp_path: Path, robot: str
) -> None:
    """The control case: the same file unbroken imports, checks, and can be taught further."""
    source, khepera, robota = corpus_db
    db = copy_db(source, tmp_path)
    records = renamed(khepera if robot == "khepera" else robota, "copy")
    assert_ok(db, "import", str(write_lines(tmp_path / "ok.jsonl", records)))
    assert assert_ok(db, "check").stdout.rstrip().endswith("OK")
    assert_ok(db, "replay", "copy", "--verify")
    if robot == "khepera":
        assert_ok(db, "memory", "show", "copy", "Go")
        assert_ok(db, "mould", "copy", "forward")
    else:
        assert_ok(db, "drama", "show", "copy")
        assert_ok(db, "press", "copy", "3")
    assert assert_ok(db, "check").stdout.rstrip().endswith("OK")


def test_a_nonexistent_or_binary_or_directory_file_is_refused(
    corpus_db: tuple[Path, Lines, Lines], tmp_path: Path
) -> None:
    db, _, _ = corpus_db
    assert_refused(db, "import", str(tmp_path / "none.jsonl"), code=1)
    binary = tmp_path / "b.jsonl"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe" * 50)
    assert_refused(db, "import", str(binary), message="not UTF-8 text")
    assert_refused(db, "import", str(tmp_path), code=1)


def test_a_retraction_means_the_same_events_in_the_importing_database(
    corpus_db: tuple[Path, Lines, Lines], tmp_path: Path
) -> None:
    """Every event gets a new position in another database; a retraction still leaves out the
    same events."""
    source, _, _ = corpus_db
    db = copy_db(source, tmp_path)
    events = json.loads(assert_ok(db, "events", "list", "--session", "k", "--json").stdout)
    moulds = [e["position"] for e in events if e["type"] == "PrimitiveMoulded"]
    assert_ok(db, "retract", "k", "--from", str(moulds[1]), "--to", str(moulds[1]))
    before = json.loads(assert_ok(db, "memory", "show", "k", "Go", "--json").stdout)
    assert_ok(db, "export", "k", "-o", str(tmp_path / "k.jsonl"), "--include-retracted")
    fresh = tmp_path / "fresh.db"
    assert_ok(fresh, "session", "new", "filler", "--robot", "robota")  # shifts every position
    assert_ok(fresh, "import", str(tmp_path / "k.jsonl"))
    after = json.loads(assert_ok(fresh, "memory", "show", "k", "Go", "--json").stdout)
    assert after["rows"] == before["rows"] and after["size"] == before["size"] == 2
    assert assert_ok(fresh, "check").stdout.rstrip().endswith("OK")
