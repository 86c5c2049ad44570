"""C4.5 data and .names text: parsing, formatting and errors that name the line."""

from __future__ import annotations

import numpy as np
import pytest

from robota_teach.core.errors import ValidationError
from robota_teach.core.knn import c45
from robota_teach.core.knn.c45 import format_c45, format_names, parse_c45, parse_names


def test_parse_any_number_of_numeric_columns_named_f1_to_fn() -> None:
    names, X, labels = parse_c45("1,2.5,-3,left\n\n0.1, 1e-3 ,7,right\n")
    assert names == ["f1", "f2", "f3"]
    assert X.tolist() == [[1.0, 2.5, -3.0], [0.1, 0.001, 7.0]]
    assert labels == ["left", "right"]
    names, X, _ = parse_c45("4,a\n")
    assert names == ["f1"] and X.shape == (1, 1)


def test_format_then_parse_round_trips_values_exactly() -> None:
    rng = np.random.default_rng(0)
    X = rng.normal(0, 1e3, (25, 4))
    X[0, 0] = -0.0
    labels = [str(v) for v in rng.choice(["fwd", "turn_left"], 25)]
    names, back, back_labels = parse_c45(format_c45(X, labels))
    assert np.array_equal(back, X)
    assert back_labels == labels
    assert format_c45(X[:1], labels[:1]).startswith("0.0,")


def test_names_text_round_trip_and_use() -> None:
    text = format_names(["ir_left", "ir_right"], ["avoid", "forward", "avoid"])
    assert text.splitlines()[0] == "avoid, forward."
    assert parse_names(text) == (["avoid", "forward"], ["ir_left", "ir_right"])
    names, X, labels = parse_c45("0.5,1,avoid\n0,0,forward\n", text)
    assert names == ["ir_left", "ir_right"]
    assert labels == ["avoid", "forward"]


def test_names_comments_and_timbl_style_types_are_accepted() -> None:
    text = "| made by hand\na,b.  | classes\n\nx: continuous.\ny: Numeric.\n"
    assert parse_names(text) == (["a", "b"], ["x", "y"])


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ("1,2,a\n1,x,b\n", "line 2: feature 2: 'x' is not a number"),
        ("1,2,a\n\n1,b\n", "line 3: 2 fields, but earlier lines have 3"),
        ("1,2,?\n", "line 1: missing class label"),
        ("1,nan,a\n", "line 1: feature 2: 'nan' is not a finite number"),
        ("justone\n", "line 1: expected feature values and a class"),
        ("\n\n", "no rows"),
    ],
)
def test_bad_data_names_the_line(data: str, message: str) -> None:
    with pytest.raises(ValidationError, match=message.replace("?", r"\?")):
        parse_c45(data)


def test_names_errors_name_the_line() -> None:
    with pytest.raises(ValidationError, match="names line 3: expected 'name: continuous.'"):
        parse_names("a,b.\n\nbroken.\n")
    with pytest.raises(ValidationError, match="names line 1: an entry must end with '.'"):
        parse_names("a,b\n")
    with pytest.raises(ValidationError, match="declares 1 features, the data has 2"):
        parse_c45("1,2,a\n", "a.\nx: continuous.\n")
    with pytest.raises(ValidationError, match="line 2: class 'b' is not declared"):
        parse_c45("1,a\n2,b\n", "a.\nx: continuous.\n")


def test_format_rejects_text_that_would_break_the_file() -> None:
    with pytest.raises(ValidationError, match="must not contain ','"):
        format_c45([[1.0]], ["a,b"])
    with pytest.raises(ValidationError, match="must not contain ':'"):
        format_names(["x:y"], ["a"])
    with pytest.raises(ValidationError, match="finite"):
        format_c45([[float("inf")]], ["a"])


def test_unknown_class_is_allowed_for_files_to_classify() -> None:
    _, X, labels = parse_c45("1,2,?\n3,4,a\n", allow_unknown_class=True)
    assert labels == ["?", "a"]
    _, _, labels = parse_c45("1,?\n", "a.\nx: continuous.\n", allow_unknown_class=True)
    assert labels == ["?"]


def test_labels_with_underscores_take_the_fast_reader() -> None:
    text = "1.5,2,turn_left\n3,-4e2, raise_arm \n"
    assert c45._parse_fast(text, allow_unknown=False) is not None
    names, X, labels = c45.parse_c45(text)
    assert X.tolist() == [[1.5, 2.0], [3.0, -400.0]]
    assert labels == ["turn_left", "raise_arm"]


def test_an_underscore_in_a_number_is_refused_even_beside_underscore_labels() -> None:
    with pytest.raises(ValidationError, match="line 2: feature 1: '1_000' is not a number"):
        c45.parse_c45("1,2,turn_left\n1_000,2,turn_left\n")
