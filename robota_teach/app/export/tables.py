"""Step rows to Parquet (pyarrow, the ``export`` extra) and to CSV (standard library)."""

from __future__ import annotations

import csv
import io
from functools import lru_cache
from pathlib import Path
from typing import Any

from robota_teach.app.export.rows import KHEPERA_FEATURES, POSE, StepBatch, batches, columns_of
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore, SessionInfo

_INTS = ("episode", "step", "tick", "position")
_STRINGS = ("session", "kind", "competence", "primitive", "unit")


def require_pyarrow() -> Any:
    try:
        import pyarrow
    except ImportError:
        raise ValidationError("this format needs pyarrow: pip install 'robota-teach[export]'"
                              ) from None
    return pyarrow


def arrow_type(pa: Any, name: str) -> Any:
    if name in _INTS:
        return pa.int32() if name == "episode" else pa.int64()
    if name in _STRINGS:
        return pa.string()
    if name in KHEPERA_FEATURES or name in POSE:
        return pa.float64()
    if name == "collided":
        return pa.bool_()
    return pa.int8()  # a Robota unit's bit, or the changed bit's value


def arrow_schema(info: SessionInfo) -> Any:
    """The Parquet schema of a session's step rows (columns as ``columns_of`` names them)."""
    pa = require_pyarrow()
    return pa.schema([pa.field(name, arrow_type(pa, name)) for name in columns_of(info)],
                     metadata={"robota_teach.robot": info.robot})


def arrow_batch(batch: StepBatch, schema: Any) -> Any:
    """A batch as a pyarrow RecordBatch of ``schema``: numbers parsed a whole block at once."""
    pa = require_pyarrow()
    n = len(batch)
    block = batch.block_matrix()
    arrays: dict[str, Any] = {name: pa.array(block[:, k], arrow_type(pa, name))
                              for k, name in enumerate(batch.block_names)}
    if batch.robot == "khepera":
        poses = batch.pose_matrix()
        for k, name in enumerate(POSE):
            arrays[name] = (pa.nulls(n, pa.float64()) if poses is None else
                            pa.array(poses[0][:, k], pa.float64(), mask=poses[1]))
    arrays["session"] = pa.array([batch.session] * n, pa.string())
    for name, column in batch.cols.items():
        arrays[name] = pa.array(column, arrow_type(pa, name))
    return pa.RecordBatch.from_arrays([arrays[f.name] for f in schema], schema=schema)


def dictionary_columns(schema: Any) -> list[str]:
    """The columns worth dictionary-encoding: the strings (a session's name, kinds, labels),
    which repeat. Numbers are written plain: a dictionary of a batch's features or poses is
    as long as the batch and only costs time and bytes."""
    return [f.name for f in schema if f.name in _STRINGS]


def write_parquet(store: EventStore, session: str, out: Path, include_retracted: bool
                  ) -> dict[str, Any]:
    require_pyarrow()
    import pyarrow.parquet as pq

    info = store.get_session(session)
    schema = arrow_schema(info)
    rows = 0
    with pq.ParquetWriter(str(out), schema, use_dictionary=dictionary_columns(schema)) as writer:
        for batch in batches(store, info, include_retracted):
            writer.write_batch(arrow_batch(batch, schema))
            rows += len(batch)
    return {"rows": rows}


def write_csv(store: EventStore, session: str, out: Path, include_retracted: bool
              ) -> dict[str, Any]:
    """CSV with a header of column names; an empty field is a missing value (no pose)."""
    info = store.get_session(session)
    rows = 0
    with open(out, "w", encoding="utf-8", newline="") as handle:
        csv.writer(handle, lineterminator="\n").writerow(columns_of(info))
        for batch in batches(store, info, include_retracted):
            handle.write("".join(csv_lines(batch)))
            rows += len(batch)
    return {"rows": rows}


def csv_lines(batch: StepBatch) -> list[str]:
    """The batch's rows as CSV lines, as ``csv.writer`` writes them: the block's numbers are
    their stored text already, strings are quoted only where the csv module quotes them."""
    c = batch.cols
    session = csv_field(batch.session)
    lead = zip(c["episode"], map(csv_field, c["kind"]), c["step"], c["tick"], c["position"],
               strict=True)
    if batch.robot == "robota":
        return [f"{session},{_blank(e)},{k},{s},{t},{p},{csv_field(u)},{v},{bits}\n"
                for (e, k, s, t, p), u, v, bits in zip(lead, c["unit"], c["value"], batch.block,
                                                       strict=True)]
    return [f"{session},{_blank(e)},{k},{s},{t},{p},{csv_field(comp)},{features},"
            f"{csv_field(prim)},{',,' if pose is None else pose},{_flag(hit)}\n"
            for (e, k, s, t, p), comp, features, prim, pose, hit in zip(
                lead, c["competence"], batch.block, c["primitive"], batch.poses, c["collided"],
                strict=True)]


def _blank(value: Any) -> Any:
    return "" if value is None else value


def _flag(value: bool | None) -> str:
    return "" if value is None else str(int(value))


@lru_cache(maxsize=4096)
def csv_field(text: str) -> str:
    """``text`` as one field of a CSV row, quoted exactly as ``csv.writer`` quotes it."""
    if text and not any(ch in text for ch in ',"\r\n'):
        return text
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(("", text))
    return buffer.getvalue()[1:-1]
