"""The memory corpus: bad C4.5 files, labels, states and queries, each one clean error."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.bad_inputs import assert_ok, assert_refused


@pytest.fixture(scope="module")
def memory_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("memory-corpus")
    db = folder / "m.db"
    (folder / "t.c45").write_text("1,2,left\n3,4,right\n5,6,left\n", encoding="utf-8")
    assert_ok(db, "memory", "import", str(folder / "t.c45"), "--session", "m",
              "--competence", "Tab")
    return db


@pytest.mark.parametrize("competence", ["", " ", "\n", "a\nb", "x" * 10_000, "1abc", "forward",
                                        "has space", "a,b", "ünïcode"])
def test_an_invalid_competence_label_is_refused(memory_db: Path, tmp_path: Path,
                                                competence: str) -> None:
    data = tmp_path / "d.c45"
    data.write_text("1,2,left\n", encoding="utf-8")
    message = "is a primitive name" if competence == "forward" else "invalid competence label"
    for session in ("m", "new-session"):
        assert_refused(memory_db, "memory", "import", str(data), "--session", session,
                       "--competence", competence, message=message)


BAD_C45 = {
    "huge positive": ("1e308,2,left\n", "beyond"),
    "huge negative": ("-1e308,2,left\n", "beyond"),
    "overflowing": ("1e400,2,left\n", "not a finite number"),
    "nan": ("nan,2,left\n", "not a finite number"),
    "inf": ("2,-inf,left\n", "not a finite number"),
    "word": ("one,2,left\n", "'one' is not a number"),
    "underscore number": ("1_000,2,left\n", "is not a number"),
    "missing label": ("1,2,\n", "missing class label"),
    "unknown label": ("1,2,?\n", "missing class label"),  # '?' is for files to classify
    "one field": ("1\n", "expected feature values and a class"),
    "ragged": ("1,2,left\n1,2,3,left\n", "line 2: 4 fields"),
    "empty": ("", "holds no rows"),
    "blank": ("\n \n", "holds no rows"),
    "empty feature": (",2,left\n", "is not a number"),
    "other width than table": ("1,2,3,left\n", "features"),
}


@pytest.mark.parametrize(("text", "message"), BAD_C45.values(), ids=BAD_C45.keys())
def test_a_bad_c45_file_is_refused(memory_db: Path, tmp_path: Path, text: str,
                                   message: str) -> None:
    data = tmp_path / "d.c45"
    data.write_text(text, encoding="utf-8")
    assert_refused(memory_db, "memory", "import", str(data), "--session", "m",
                   "--competence", "Tab", message=message)
    if "?" not in text:
        assert_refused(memory_db, "memory", "classify", "m", "Tab", "--input", str(data))


BAD_NAMES = {
    "no classes": ("a: continuous.\n", "declares no features"),
    "no period": ("left, right\na: continuous.\nb: continuous.\n", "must end with '.'"),
    "too few features": ("left, right.\na: continuous.\n", "declares 1 features"),
    "duplicate feature": ("left, right.\na: continuous.\na: continuous.\n", "duplicate"),
    "undeclared class": ("up, down.\na: continuous.\nb: continuous.\n", "not declared"),
    "empty": ("", "no class list"),
}


@pytest.mark.parametrize(("names", "message"), BAD_NAMES.values(), ids=BAD_NAMES.keys())
def test_a_bad_names_file_is_refused(memory_db: Path, tmp_path: Path, names: str,
                                     message: str) -> None:
    data = tmp_path / "d.c45"
    data.write_text("1,2,left\n", encoding="utf-8")
    (tmp_path / "d.names").write_text(names, encoding="utf-8")
    assert_refused(memory_db, "memory", "import", str(data), "--session", "fresh",
                   "--competence", "Tab", message=message)


def test_a_binary_or_missing_c45_file_is_refused(memory_db: Path, tmp_path: Path) -> None:
    binary = tmp_path / "b.c45"
    binary.write_bytes(b"\xff\xfe\x00\x81" * 64)
    assert_refused(memory_db, "memory", "import", str(binary), "--session", "m",
                   "--competence", "Tab", message="not a text file")
    assert_refused(memory_db, "memory", "import", str(tmp_path / "none.c45"), "--session", "m",
                   "--competence", "Tab", message="no file")
    assert_refused(memory_db, "memory", "import", str(tmp_path), "--session", "m",
                   "--competence", "Tab")


@pytest.mark.parametrize(("state", "extra", "message"), [
    ("f1=1", [], "leaves out f2"),
    ("f1=1,f2=2", ["--fill", "mean"], "unknown --fill 'mean'"),
    ("f1=nan,f2=1", [], "finite"),
    ("f1=1e308,f2=1", [], "finite number of magnitude"),
    ("f1=1,f2=x", [], "is not a number"),
    ("f3=1", [], "unknown feature 'f3'"),
    ("f1", [], "expected name=value"),
    ("f1=1,f2=2", ["--k", "0"], ""),
])
def test_a_bad_query_is_refused(memory_db: Path, state: str, extra: list[str],
                                message: str) -> None:
    code = 2 if "--k" in extra else 1
    assert_refused(memory_db, "memory", "query", "m", "Tab", "--state", state, *extra,
                   code=code, message=message or None)


def test_a_full_or_filled_query_is_answered(memory_db: Path) -> None:
    assert '"label": "left"' in assert_ok(memory_db, "memory", "query", "m", "Tab", "--state",
                                          "f1=1,f2=2", "--json").stdout
    filled = assert_ok(memory_db, "memory", "query", "m", "Tab", "--state", "f1=3",
                       "--fill", "typical", "--json").stdout
    assert '"filled": {\n    "f2": 4.0\n  }' in filled


@pytest.mark.parametrize("args", [
    ["memory", "show", "m", "Nope"], ["memory", "query", "m", "Nope", "--state", "f1=1"],
    ["memory", "classify", "m", "Nope", "--input", "x.c45"],
    ["memory", "export", "m", "Nope", "-o", "out.c45"],
    ["memory", "diff", "m", "Nope", "--from", "1", "--to", "2"],
    ["memory", "export", "m", "Tab", "-o", "t.c45", "--format", "arff"],
    ["memory", "import", "t.c45", "--session", "m", "--competence", "Tab", "--format", "csv"],
    ["memory", "diff", "m"], ["memory", "diff", "m", "Tab", "--from", "1"],
], ids=" ".join)
def test_unknown_tables_and_formats_are_refused(memory_db: Path, args: list[str]) -> None:
    assert_refused(memory_db, *args)
