"""MemoryTableImported: rows packed as float64 (version 2), version 1 upcast, bad payloads."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robota_teach.core.errors import InvalidEventError
from robota_teach.core.events import canonical_json, decode, encode
from robota_teach.core.knn.events import MemoryTableImported
from tests.bad_inputs import assert_ok, assert_refused
from tests.cli_helpers import cli

ROWS = np.array([[1.5, -0.25], [3.0, 1e300]])
V1_PAYLOAD = {"competence": "Tab", "feature_names": ["a", "b"], "labels": ["x", "y"],
              "rows": [[1.5, -0.25], [3.0, 1e300]], "source": "t.c45"}


def test_the_rows_are_stored_as_base64_float64_bytes_exactly() -> None:
    event = MemoryTableImported.of("Tab", ["a", "b"], ROWS, ["x", "y"], "t.c45")
    assert encode(event) == (
        '{"competence":"Tab","feature_names":["a","b"],"labels":["x","y"],'
        '"rows":"AAAAAAAA+D8AAAAAAADQvwAAAAAAAAhAnHUAiDzkN34=","source":"t.c45"}')
    back = decode("MemoryTableImported", 2, encode(event))
    assert back == event
    assert np.array_equal(back.matrix(), ROWS)


def test_a_version_1_payload_is_upcast_to_the_same_values() -> None:
    event = decode("MemoryTableImported", 1, canonical_json(V1_PAYLOAD))
    assert event == MemoryTableImported.of("Tab", ["a", "b"], ROWS, ["x", "y"], "t.c45")


@pytest.mark.parametrize(("rows", "message"), [
    ([[1.5, "x"], [3.0, 1.0]], "field 'rows[0][1]': expected a number"),
    ([[1.5], [3.0, 1.0]], "field 'rows[0]': 1 values for 2 features"),
    ([[1.5, True], [3.0, 1.0]], "field 'rows[0][1]': expected a number, got true/false"),
    ([[1.5, 2.0]], "packs 2 values, but 2 rows of 2 features need 4"),
])
def test_a_bad_version_1_payload_is_refused_by_field(rows: list, message: str) -> None:
    with pytest.raises(InvalidEventError, match=message.replace("[", r"\[")):
        decode("MemoryTableImported", 1, canonical_json({**V1_PAYLOAD, "rows": rows}))


def test_a_session_with_a_version_1_import_reads_and_exports_as_before(tmp_path: Path) -> None:
    """An export holding the old event imports into a fresh database, whose table and
    classification equal those of the same rows imported now; the old bytes are kept."""
    data = tmp_path / "t.c45"
    data.write_text("1.5,-0.25,x\n3.0,1e300,y\n")
    new_db, old_db = tmp_path / "new.db", tmp_path / "old.db"
    assert_ok(new_db, "memory", "import", str(data), "--session", "m", "--competence", "Tab")
    exported = tmp_path / "m.jsonl"
    assert_ok(new_db, "export", "m", "-o", str(exported))
    lines = exported.read_text().splitlines()
    event = json.loads(lines[-1])
    assert (event["type"], event["schema_version"]) == ("MemoryTableImported", 2)
    old = {**event, "schema_version": 1, "payload": {**event["payload"],
                                                     "rows": V1_PAYLOAD["rows"]}}
    old_file = tmp_path / "old.jsonl"
    old_file.write_text("\n".join([*lines[:-1], canonical_json(old)]) + "\n")
    assert_ok(old_db, "import", str(old_file))
    shows = [json.loads(cli(db, "memory", "show", "m", "Tab", "--json").stdout)
             for db in (new_db, old_db)]
    assert shows[0]["rows"] == shows[1]["rows"] == [
        {"features": {"f1": 1.5, "f2": -0.25}, "label": "x"},
        {"features": {"f1": 3.0, "f2": 1e300}, "label": "y"}]
    assert shows[0]["weights"] == shows[1]["weights"]
    assert cli(old_db, "check").exit_code == 0
    again = tmp_path / "again.jsonl"
    assert_ok(old_db, "export", "m", "-o", str(again))
    assert json.loads(again.read_text().splitlines()[-1])["schema_version"] == 1


@pytest.mark.parametrize(("rows", "message"), [
    ("not base64!", "field 'payload.rows': is not base64 text"),
    ("AAAA", "field 'payload.rows': is 3 bytes, not a whole number of float64 values"),
    ("AAAAAAAA+H8=", "field 'payload.rows': holds a value that is not a finite number"),
    ("AAAAAAAA+D8=", "packs 1 values, but 1 rows of 2 features need 2"),
    ([[1.0, "x"]], "expected a number"),
])
def test_an_import_refuses_bad_packed_rows(tmp_path: Path, rows: object, message: str) -> None:
    data = tmp_path / "t.c45"
    data.write_text("1.5,-0.25,x\n")
    source, target = tmp_path / "source.db", tmp_path / "target.db"
    assert_ok(source, "memory", "import", str(data), "--session", "m", "--competence", "Tab")
    assert_ok(target, "init")
    exported = tmp_path / "m.jsonl"
    assert_ok(source, "export", "m", "-o", str(exported))
    lines = exported.read_text().splitlines()
    event = json.loads(lines[-1])
    version = 1 if isinstance(rows, list) else 2
    bad = {**event, "schema_version": version, "payload": {**event["payload"], "rows": rows}}
    exported.write_text("\n".join([*lines[:-1], canonical_json(bad)]) + "\n")
    assert_refused(target, "import", str(exported), message=message)


def test_the_same_file_imported_twice_stores_the_same_bytes(tmp_path: Path) -> None:
    data = tmp_path / "t.c45"
    data.write_text("".join(f"{i * 0.1!r},{-i - 0.5!r},{'ab'[i % 2]}\n" for i in range(50)))
    payloads = []
    for name in ("a.db", "b.db"):
        assert_ok(tmp_path / name, "memory", "import", str(data), "--session", "m",
                  "--competence", "Tab")
        exported = tmp_path / f"{name}.jsonl"
        assert_ok(tmp_path / name, "export", "m", "-o", str(exported))
        payloads.append(json.loads(exported.read_text().splitlines()[-1])["payload"])
    assert canonical_json(payloads[0]) == canonical_json(payloads[1])
    assert np.array_equal(
        decode("MemoryTableImported", 2, canonical_json(payloads[0])).matrix(),
        [[i * 0.1, -i - 0.5] for i in range(50)])


def test_a_100k_row_table_is_one_string_of_its_float64_bytes() -> None:
    X = np.random.default_rng(1).uniform(-1e3, 1e3, (100_000, 11))
    event = MemoryTableImported.of("Big", [f"f{i}" for i in range(11)], X, ["a"] * 100_000)
    assert len(event.rows) == 4 * -(-100_000 * 11 * 8 // 3)
    assert np.array_equal(decode("MemoryTableImported", 2, encode(event)).matrix(), X)
