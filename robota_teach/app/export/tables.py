"""Step rows to Parquet (pyarrow, the ``export`` extra) and to CSV (standard library)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from robota_teach.app.export.rows import KHEPERA_FEATURES, columns_of, step_batches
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


def arrow_schema(info: SessionInfo) -> Any:
    """The Parquet schema of a session's step rows (columns as ``columns_of`` names them)."""
    pa = require_pyarrow()
    fields = []
    for name in columns_of(info):
        if name in _INTS:
            kind = pa.int32() if name == "episode" else pa.int64()
        elif name in _STRINGS:
            kind = pa.string()
        elif name in KHEPERA_FEATURES or name in ("x", "y", "heading"):
            kind = pa.float64()
        elif name == "collided":
            kind = pa.bool_()
        else:  # a Robota unit's bit, or the changed bit's value
            kind = pa.int8()
        fields.append(pa.field(name, kind))
    return pa.schema(fields, metadata={"robota_teach.robot": info.robot})


def write_parquet(store: EventStore, session: str, out: Path, include_retracted: bool
                  ) -> dict[str, Any]:
    pa = require_pyarrow()
    import pyarrow.parquet as pq

    info = store.get_session(session)
    schema = arrow_schema(info)
    rows = 0
    with pq.ParquetWriter(str(out), schema) as writer:
        for batch in step_batches(store, session, include_retracted):
            writer.write_batch(pa.RecordBatch.from_pydict(batch, schema=schema))
            rows += len(batch["session"])
    return {"rows": rows}


def write_csv(store: EventStore, session: str, out: Path, include_retracted: bool
              ) -> dict[str, Any]:
    """CSV with a header of column names; an empty field is a missing value (no pose)."""
    info = store.get_session(session)
    rows = 0
    with open(out, "w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(columns_of(info))
        for batch in step_batches(store, session, include_retracted):
            if "collided" in batch:
                batch["collided"] = [None if v is None else int(v) for v in batch["collided"]]
            writer.writerows(zip(*batch.values(), strict=True))
            rows += len(batch["session"])
    return {"rows": rows}



