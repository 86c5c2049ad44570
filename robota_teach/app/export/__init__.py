"""Exporting a session: JSON Lines (for ``import``), Parquet, CSV, MCAP and LeRobot datasets.

``export_session`` is the one entry point; :mod:`.rows` gives the step rows every format is
made of (``step_rows`` and ``step_batches`` serve notebooks too). Parquet, MCAP and LeRobot need
the ``export`` extra (pyarrow, mcap); JSON Lines and CSV need nothing more.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from robota_teach.app.export.rows import (
    KHEPERA_FEATURES,
    columns_of,
    raw_records,
    step_batches,
    step_rows,
)
from robota_teach.core.errors import ValidationError
from robota_teach.core.wording import unknown
from robota_teach.storage.store import EventStore
from robota_teach.storage.transfer import export_lines

Writer = Callable[[EventStore, str, Path, bool], dict[str, Any]]


def _jsonl(store: EventStore, session: str, out: Path, include_retracted: bool
           ) -> dict[str, Any]:
    """The session's events as ``import`` reads them (complete with ``include_retracted``)."""
    events, left_out = -1, 0
    with open(out, "w", encoding="utf-8") as handle:
        for line in export_lines(store, session, include_retracted):
            if events < 0:
                left_out = int(json.loads(line).get("left_out", 0))
            handle.write(line + "\n")
            events += 1
    return {"events": events, "left_out": left_out}


def _writer(fmt: str) -> Writer:
    if fmt == "jsonl":
        return _jsonl
    if fmt in ("parquet", "csv"):
        from robota_teach.app.export import tables

        return tables.write_parquet if fmt == "parquet" else tables.write_csv
    if fmt == "mcap":
        from robota_teach.app.export.mcap_file import write_mcap

        return write_mcap
    from robota_teach.app.export.lerobot import write_lerobot

    return write_lerobot


FORMATS = ("jsonl", "parquet", "csv", "mcap", "lerobot")


def export_session(store: EventStore, session: str, fmt: str, out: Path,
                   include_retracted: bool = False) -> dict[str, Any]:
    """Write ``session`` to ``out`` in format ``fmt`` (a directory for ``lerobot``)."""
    if fmt not in FORMATS:
        raise ValidationError(unknown("export format", fmt, FORMATS))
    robot = store.get_session(session).robot
    out = Path(out)
    if fmt != "lerobot" and out.is_dir():
        raise ValidationError(f"{out} is a directory; give a file name")
    if robot == "wheeled" and fmt != "jsonl":  # step rows of their own (wheeled_steps.py)
        from robota_teach.app.export import wheeled_steps

        result = wheeled_steps.export(store, session, fmt, out, include_retracted)
    else:
        result = _writer(fmt)(store, session, out, include_retracted)
    return {"session": session, "format": fmt, "output": str(out),
            "include_retracted": include_retracted, **result}


__all__ = ["FORMATS", "KHEPERA_FEATURES", "columns_of", "export_session", "raw_records",
           "step_batches", "step_rows"]
