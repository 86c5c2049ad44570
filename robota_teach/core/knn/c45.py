"""C4.5 data and .names text, as TiMBL reads it (``-F C4.5``): parsing and formatting only.

Data: one row per line, comma-separated numeric feature values, the class label last; blank
lines are skipped. Names: the class list on the first entry (``a, b, c.``), then one
``name: continuous.`` entry per feature; ``|`` starts a comment. Without a names text the
features are called f1..fn.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from robota_teach.core.errors import ValidationError
from robota_teach.core.knn._table import MAX_MAGNITUDE

_FORBIDDEN_IN_LABEL = (",", "|", "\n", "\r")
_FORBIDDEN_IN_NAME = (",", "|", ":", "\n", "\r")


def parse_c45(
    text: str, names_text: str | None = None, *, allow_unknown_class: bool = False
) -> tuple[list[str], np.ndarray, list[str]]:
    """Parse C4.5 data into (feature names, X as an (n, f) float array, labels).

    Every field is stripped of surrounding whitespace, as TiMBL reads it. With
    ``allow_unknown_class`` (test files to classify) a class of ``?`` is accepted and returned
    as ``"?"``. Well-formed files take a fast path (numpy's C reader); anything it cannot read
    is parsed line by line, which names the line and field of the problem.
    """
    parsed = _parse_fast(text, allow_unknown_class)
    if parsed is None:
        parsed = _parse_slow(text, allow_unknown_class)
    X, labels, line_numbers = parsed
    n_features = X.shape[1]
    if names_text is None:
        return [f"f{i}" for i in range(1, n_features + 1)], X, labels
    classes, names = parse_names(names_text)
    if len(names) != n_features:
        raise ValidationError(
            f"the names file declares {len(names)} features, the data has {n_features}"
        )
    declared = set(classes) | ({"?"} if allow_unknown_class else set())
    for label, number in zip(labels, line_numbers, strict=True):
        if label not in declared:
            raise ValidationError(
                f"line {number}: class {label!r} is not declared in the names file"
            )
    return names, X, labels


Parsed = tuple[np.ndarray, list[str], list[int]]


def _parse_fast(text: str, allow_unknown: bool) -> Parsed | None:
    """The common case in one numpy pass; None when anything is unusual (the slow path then
    finds and names it)."""
    numbered = [(n, line) for n, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if not numbered:
        return None
    lines = [line for _, line in numbered]
    if "_" in text and any("_" in line.rpartition(",")[0] for line in lines):
        return None  # float() reads 1_000; TiMBL does not (labels may hold "_")
    commas = {line.count(",") for line in lines}
    if len(commas) != 1 or min(commas) < 1:
        return None
    width = commas.pop()
    try:
        X = np.loadtxt(lines, delimiter=",", usecols=range(width), dtype=float, comments=None,
                       ndmin=2, quotechar=None)
    except ValueError:
        return None
    if not (np.abs(X) <= MAX_MAGNITUDE).all():
        return None
    labels = [line.rpartition(",")[2].strip() for line in lines]
    if not all(labels) or (not allow_unknown and "?" in labels):
        return None
    return X, labels, [n for n, _ in numbered]


def _parse_slow(text: str, allow_unknown: bool) -> Parsed:
    rows: list[list[float]] = []
    labels: list[str] = []
    line_numbers: list[int] = []
    width: int | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        fields = [field.strip() for field in line.split(",")]
        if len(fields) < 2:
            raise ValidationError(
                f"line {number}: expected feature values and a class, got {line!r}"
            )
        if width is None:
            width = len(fields)
        elif len(fields) != width:
            raise ValidationError(
                f"line {number}: {len(fields)} fields, but earlier lines have {width}"
            )
        rows.append([_number(field, number, column) for column, field in enumerate(fields[:-1], 1)])
        labels.append(_label(fields[-1], number, allow_unknown))
        line_numbers.append(number)
    if width is None:
        raise ValidationError("the C4.5 data holds no rows")
    return np.asarray(rows, dtype=float).reshape(len(rows), width - 1), labels, line_numbers


def parse_names(names_text: str) -> tuple[list[str], list[str]]:
    """Parse a C4.5 .names text into (class labels, feature names)."""
    classes: list[str] | None = None
    names: list[str] = []
    for number, raw in enumerate(names_text.splitlines(), start=1):
        line = raw.split("|", 1)[0].strip()
        if not line:
            continue
        if not line.endswith("."):
            raise ValidationError(f"names line {number}: an entry must end with '.', got {line!r}")
        body = line[:-1]
        if classes is None:
            classes = [part.strip() for part in body.split(",")]
            if not all(classes):
                raise ValidationError(f"names line {number}: empty class name in {line!r}")
            continue
        name, colon, kind = body.partition(":")
        if not colon or not name.strip() or not kind.strip():
            raise ValidationError(
                f"names line {number}: expected 'name: continuous.', got {line!r}"
            )
        if name.strip() in names:
            raise ValidationError(f"names line {number}: duplicate feature name {name.strip()!r}")
        names.append(name.strip())
    if classes is None:
        raise ValidationError("the names file holds no class list")
    if not names:
        raise ValidationError("the names file declares no features")
    return classes, names


def format_c45(X: np.ndarray | Sequence[Sequence[float]], labels: Sequence[str]) -> str:
    """C4.5 data text; values are written with Python's shortest round-trip repr."""
    matrix = np.asarray(X, dtype=float)
    if matrix.ndim != 2 or len(matrix) != len(labels):
        raise ValidationError(f"{len(matrix)} rows need {len(matrix)} labels, got {len(labels)}")
    if not np.isfinite(matrix).all():
        raise ValidationError("C4.5 export needs finite feature values")
    lines = []
    for row, label in zip(matrix.tolist(), labels, strict=True):
        _check_text(label, _FORBIDDEN_IN_LABEL, "label")
        lines.append(",".join([*(repr(value + 0.0) for value in row), label]))
    return "".join(line + "\n" for line in lines)


def format_names(feature_names: Sequence[str], labels: Sequence[str]) -> str:
    """C4.5 .names text: the distinct labels (first-seen order), then each feature as numeric."""
    classes = list(dict.fromkeys(labels))
    if not classes:
        raise ValidationError("a names file needs at least one class label")
    for label in classes:
        _check_text(label, _FORBIDDEN_IN_LABEL, "label")
    for name in feature_names:
        _check_text(name, _FORBIDDEN_IN_NAME, "feature name")
    lines = [", ".join(classes) + ".", ""]
    lines += [f"{name}: continuous." for name in feature_names]
    return "\n".join(lines) + "\n"


def _number(field: str, line: int, column: int) -> float:
    try:
        if "_" in field:
            raise ValueError(field)
        value = float(field)
    except ValueError:
        raise ValidationError(f"line {line}: feature {column}: {field!r} is not a number") from None
    if not math.isfinite(value):
        raise ValidationError(f"line {line}: feature {column}: {field!r} is not a finite number")
    if abs(value) > MAX_MAGNITUDE:
        raise ValidationError(f"line {line}: feature {column}: {field!r} is beyond "
                              f"±{MAX_MAGNITUDE:g} (feature ranges must stay finite)")
    return value


def _label(field: str, line: int, allow_unknown: bool) -> str:
    if not field or (field == "?" and not allow_unknown):
        raise ValidationError(f"line {line}: missing class label")
    return field


def _check_text(value: str, forbidden: tuple[str, ...], what: str) -> None:
    if not isinstance(value, str) or not value.strip() or value != value.strip():
        raise ValidationError(f"{what} {value!r} must be non-empty text without outer spaces")
    for char in forbidden:
        if char in value:
            raise ValidationError(f"{what} {value!r} must not contain {char!r}")
