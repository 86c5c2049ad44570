"""Inspecting Khepera memories: show (at any position), query and explain, diff, C4.5 interop."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robota_teach.app.database import memory_reader
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.core.khepera.competences import check_label
from robota_teach.core.knn import MemoryTable, c45
from robota_teach.core.knn.events import MemoryTableImported
from robota_teach.core.wording import unknown
from robota_teach.storage.reading import EventReader

if TYPE_CHECKING:
    from robota_teach.storage.store import EventStore

WEIGHT_TOLERANCE = 1e-12


def tables_at(store: EventReader, session: str, at: int | None = None,
              include_retracted: bool = False) -> tuple[dict[str, MemoryTable], int]:
    """Every memory table of a Khepera session at a position (default: now); retracted
    events are left out unless ``include_retracted``."""
    info = store.get_session(session)
    if info.robot != "khepera":
        raise ValidationError(
            f"session {session!r} is a {info.robot} session; memory tables are Khepera's "
            "(use `drama show` for a Robota)"
        )
    state, position = memory_reader(store).state_at(session, at, include_retracted)
    return state.tables(), position


def table_of(store: EventReader, session: str, competence: str, at: int | None = None,
             include_retracted: bool = False) -> tuple[MemoryTable, int]:
    tables, position = tables_at(store, session, at, include_retracted)
    if competence not in tables:
        known = ", ".join(sorted(tables)) or "none yet"
        raise NotFoundError(
            f"session {session!r} has no memory table {competence!r} at position {position} "
            f"(tables: {known})"
        )
    return tables[competence], position


def show(store: EventReader, session: str, competence: str, at: int | None = None,
         include_retracted: bool = False) -> dict[str, Any]:
    table, position = table_of(store, session, competence, at, include_retracted)
    return {"session": session, "competence": competence, "at": position,
            "include_retracted": include_retracted,
            "size": len(table), "k": table.effective_k(), "k_rule": table.k is None,
            "weights": _weights(table),
            "rows": [{"features": _named(table, f), "label": label}
                     for f, label in table.rows()]}


FILLS = ("typical",)
"""How ``memory query --fill`` completes a state: ``typical`` takes each missing feature's
median over the table's rows."""


def parse_state(text: str, feature_names: tuple[str, ...]) -> tuple[dict[str, float], list[str]]:
    """``name=value,...`` into the values given, and the features it leaves out."""
    values: dict[str, float] = {}
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        name, sep, value = part.partition("=")
        name = name.strip()
        if not sep:
            raise ValidationError(f"--state: expected name=value, got {part!r}")
        if name not in feature_names:
            raise ValidationError(
                "--state: " + unknown("feature", name, feature_names)
            )
        try:
            values[name] = float(value)
        except ValueError:
            raise ValidationError(f"--state: {name} = {value.strip()!r} is not a number") from None
        if not abs(values[name]) <= c45.MAX_MAGNITUDE:
            raise ValidationError(f"--state: {name} must be a finite number of magnitude at "
                                  f"most {c45.MAX_MAGNITUDE:g}")
    missing = [n for n in feature_names if n not in values]
    return values, missing


def query(store: EventReader, session: str, competence: str, state: str,
          k: int | None = None, at: int | None = None, fill: str | None = None
          ) -> dict[str, Any]:
    """The choice of ``competence`` in ``state``; features left out are an error unless
    ``fill`` says how to complete them (see :data:`FILLS`)."""
    if fill is not None and fill not in FILLS:
        raise ValidationError(unknown("--fill", fill, FILLS, "values"))
    table, position = table_of(store, session, competence, at)
    if len(table) == 0:
        raise ValidationError(f"memory table {competence!r} is empty at position {position}")
    values, missing = parse_state(state, table.feature_names)
    if missing and fill is None:
        raise ValidationError(
            f"--state leaves out {', '.join(missing)}; give every feature, or --fill typical "
            "to take the table's median for the ones left out"
        )
    filled = dict(zip(table.feature_names, _medians(table), strict=True)) if missing else {}
    x = [values[n] if n in values else filled[n] for n in table.feature_names]
    explanation = table.explain(x, k)
    return {"session": session, "competence": competence, "at": position,
            "state": _named(table, x), "filled": {n: filled[n] for n in missing},
            **explanation.to_dict()}


def _medians(table: MemoryTable) -> list[float]:
    rows = np.asarray([features for features, _ in table.rows()], dtype=float)
    return [float(v) for v in np.median(rows, axis=0)]


def diff_tables(a: MemoryTable, b: MemoryTable) -> dict[str, Any]:
    """Rows added and removed (as multisets), weights and k changed, predictions flipped."""
    if a.feature_names != b.feature_names:
        raise ValidationError("the two tables have different features; they cannot be diffed")
    before, after = _multiset(a), _multiset(b)
    added = [r for r, n in after.items() for _ in range(n - before.get(r, 0))]
    removed = [r for r, n in before.items() for _ in range(n - after.get(r, 0))]
    wa, wb = a.feature_weights(), b.feature_weights()
    weights = {name: {"from": float(x), "to": float(y)}
               for name, x, y in zip(a.feature_names, wa, wb, strict=True)
               if abs(x - y) > WEIGHT_TOLERANCE}
    probes = sorted({f for f, _ in a.rows()} | {f for f, _ in b.rows()})
    flipped = []
    if probes and len(a) and len(b):
        for probe, pa, pb in zip(probes, a.predict(probes), b.predict(probes), strict=True):
            if pa != pb:
                flipped.append({"state": _named(a, probe), "from": pa, "to": pb})
    k_change = None if a.effective_k() == b.effective_k() else \
        {"from": a.effective_k(), "to": b.effective_k()}
    return {
        "rows_added": [{"features": _named(a, f), "label": lab} for f, lab in added],
        "rows_removed": [{"features": _named(a, f), "label": lab} for f, lab in removed],
        "weights_changed": weights, "k_changed": k_change, "predictions_flipped": flipped,
        "probes": len(probes), "size": {"from": len(a), "to": len(b)},
    }


def is_empty_diff(diff: dict[str, Any]) -> bool:
    return not (diff["rows_added"] or diff["rows_removed"] or diff["weights_changed"]
                or diff["k_changed"] or diff["predictions_flipped"])


def diff_positions(store: EventReader, session: str, competence: str, from_position: int,
                   to_position: int) -> dict[str, Any]:
    a = _table_or_empty(store, session, competence, from_position)
    b = _table_or_empty(store, session, competence, to_position)
    return {"session": session, "competence": competence, "from": from_position,
            "to": to_position, **diff_tables(a, b)}


def diff_sessions(store: EventReader, session_a: str, session_b: str,
                  competence: str | None) -> dict[str, Any]:
    tables_a, _ = tables_at(store, session_a)
    tables_b, _ = tables_at(store, session_b)
    names = [competence] if competence else sorted(set(tables_a) | set(tables_b))
    if competence and competence not in tables_a and competence not in tables_b:
        raise NotFoundError(f"neither session has a memory table {competence!r}")
    diffs = {}
    for name in names:
        a = tables_a.get(name) or _empty_like(tables_b[name])
        b = tables_b.get(name) or _empty_like(tables_a[name])
        diffs[name] = diff_tables(a, b)
    return {"from": session_a, "to": session_b, "competences": diffs}


# ---- C4.5 interop ------------------------------------------------------------------------

def export_c45(store: EventReader, session: str, competence: str, output: Path) -> dict[str, Any]:
    if output.suffix == ".names":
        raise ValidationError(f"{output}: the feature names go to a .names file beside the data, "
                              "which would overwrite it; name the data file e.g. "
                              f"{output.with_suffix('.data').name}")
    table, position = table_of(store, session, competence)
    rows = table.rows()
    output.write_text(c45.format_c45([f for f, _ in rows], [lab for _, lab in rows]),
                      encoding="utf-8")
    names = output.with_suffix(".names")
    names.write_text(c45.format_names(table.feature_names, table.labels), encoding="utf-8")
    return {"session": session, "competence": competence, "at": position, "rows": len(rows),
            "data": str(output), "names": str(names)}


def read_c45(path: Path, allow_unknown_class: bool = False) -> tuple[list[str], np.ndarray,
                                                                     list[str]]:
    """A C4.5 data file, with the ``.names`` file beside it when there is one."""
    text = _read_text(path)
    names_file = path.with_suffix(".names")
    names_text = _read_text(names_file) if names_file.is_file() and names_file != path else None
    try:
        return c45.parse_c45(text, names_text, allow_unknown_class=allow_unknown_class)
    except ValidationError as exc:
        raise ValidationError(f"{path.name}: {exc}") from None


def import_c45(store: EventStore, path: Path, session: str, competence: str) -> dict[str, Any]:
    """Append a C4.5 table to ``competence`` in ``session`` (created if missing) as one event."""
    check_label(competence)
    names, X, labels = read_c45(path)
    event = MemoryTableImported.of(competence, names, X, labels, path.name)
    try:
        info = store.get_session(session)
    except NotFoundError:
        store.create_session(session, "khepera", 0, settings={"imported": True},
                             first_events=[event])
    else:
        if info.robot != "khepera" or info.kind != "teaching":
            raise ValidationError(f"session {session!r} is not a khepera teaching session")
        existing, _ = tables_at(store, session)
        if competence in existing and existing[competence].feature_names != tuple(names):
            raise ValidationError(
                f"table {competence!r} has features "
                f"{', '.join(existing[competence].feature_names)}; the file has {', '.join(names)}"
            )
        store.append(session, [event], store.stream_version(session))
    return {"session": session, "competence": competence, "rows": len(labels),
            "features": names}


def classify(store: EventReader, session: str, competence: str, input_file: Path,
             k: int | None = None) -> list[str]:
    table, _ = table_of(store, session, competence)
    names, X, _labels = read_c45(input_file, allow_unknown_class=True)
    if X.shape[1] != len(table.feature_names):
        raise ValidationError(
            f"{input_file.name} has {X.shape[1]} features, table {competence!r} has "
            f"{len(table.feature_names)}"
        )
    return table.predict(X, k)


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise NotFoundError(f"no file {path}") from None
    except UnicodeDecodeError:
        raise ValidationError(f"{path} is not a text file") from None


def _table_or_empty(store: EventReader, session: str, competence: str, at: int) -> MemoryTable:
    tables, _ = tables_at(store, session, at)
    if competence in tables:
        return tables[competence]
    later, _ = tables_at(store, session)
    if competence not in later:
        raise NotFoundError(f"session {session!r} has no memory table {competence!r}")
    return _empty_like(later[competence])


def _empty_like(table: MemoryTable) -> MemoryTable:
    return MemoryTable(table.feature_names, table.k)


def _multiset(table: MemoryTable) -> dict[tuple[tuple[float, ...], str], int]:
    counts: dict[tuple[tuple[float, ...], str], int] = {}
    for row in table.rows():
        counts[row] = counts.get(row, 0) + 1
    return counts


def _weights(table: MemoryTable) -> dict[str, float]:
    if len(table) == 0:
        return {name: 0.0 for name in table.feature_names}
    return {n: float(w) for n, w in zip(table.feature_names, table.feature_weights(),
                                        strict=True)}


def _named(table: MemoryTable, features: Any) -> dict[str, float]:
    return {n: float(v) for n, v in zip(table.feature_names, features, strict=True)}
