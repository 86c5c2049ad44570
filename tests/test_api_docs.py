"""docs/api.md runs as written: every Python block in order, in one namespace, in an empty
folder; a ```text block right after a Python block is exactly what that block prints."""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parent.parent / "docs" / "api.md"
BLOCK = re.compile(r"```(python|text)\n(.*?)```", re.S)


def blocks() -> list[tuple[int, str, str | None]]:
    """(line, code, expected output or None) of each Python block of the page."""
    text = DOC.read_text(encoding="utf-8")
    found = [(m.group(1), m.group(2), text.count("\n", 0, m.start()) + 1)
             for m in BLOCK.finditer(text)]
    out = []
    for n, (kind, body, line) in enumerate(found):
        if kind == "python":
            after = found[n + 1] if n + 1 < len(found) else None
            out.append((line, body, after[1] if after and after[0] == "text" else None))
    return out


def test_the_api_page_runs_and_prints_what_it_shows(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {"__name__": "api_doc"}
    examples = blocks()
    assert len(examples) >= 8
    for line, code, expected in examples:
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(code, f"docs/api.md:{line}", "exec"), namespace)  # noqa: S102
        if expected is not None:
            assert printed.getvalue() == expected, f"docs/api.md line {line}"
