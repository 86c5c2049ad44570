# ruff: noqa: E501  (the expected output is written out as printed, wide tables included)
"""The exact text of ``memory show``, ``query`` and ``diff`` on a small hand-taught Khepera
session, and the shape of their ``--json``: every expected line is written out here."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.exact_output_helpers import FEATURE_FLOATS, data, lines, out, refused, shape, teach


@pytest.fixture(scope="module")
def taught(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The sessions ``k`` and ``d`` (see ``teach``); only read by the tests below."""
    return teach(tmp_path_factory.mktemp("exact"))


MEMORY_SHOW_K = """\
Avoid in k at position 22: 7 rows, k = 1 (k rule)
                weights
┏━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━┓
┃ feature           ┃ information gain ┃
┡━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━┩
│ repulsive_force   │ 1.378783         │
│ repulsive_angle   │ 1.378783         │
│ light_distance    │ 0.000000         │
│ light_angle       │ 0.000000         │
│ bars_seen         │ 0.000000         │
│ bar_size          │ 0.000000         │
│ bar_std           │ 0.000000         │
│ arm_up            │ 0.000000         │
│ gripper_open      │ 0.000000         │
│ object_in_gripper │ 0.000000         │
│ resistivity       │ 0.000000         │
└───────────────────┴──────────────────┘
                                                                                     rows
┏━━━┳━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━┳━━━━━━━━━━━┳━━━━━━━━━━┳━━━━━━━━━┳━━━━━━━━┳━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━┓
┃ # ┃ label     ┃ repulsive_force ┃ repulsive_angle ┃ light_distance ┃ light_angle ┃ bars_seen ┃ bar_size ┃ bar_std ┃ arm_up ┃ gripper_open ┃ object_in_gripper ┃ resistivity ┃
┡━━━╇━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━╇━━━━━━━━━━━╇━━━━━━━━━━╇━━━━━━━━━╇━━━━━━━━╇━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━┩
│ 0 │ forward   │ 0               │ 0               │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
│ 1 │ forward   │ 0               │ 0               │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
│ 2 │ forward   │ 616.506         │ -0.00732335     │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
│ 3 │ forward   │ 1005.51         │ -0.008302       │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
│ 4 │ turn_left │ 1639.81         │ 0.0868967       │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
│ 5 │ turn_left │ 1694.68         │ -0.103303       │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
│ 6 │ @goal     │ 1647.43         │ -0.210627       │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
└───┴───────────┴─────────────────┴─────────────────┴────────────────┴─────────────┴───────────┴──────────┴─────────┴────────┴──────────────┴───────────────────┴─────────────┘
"""

MEMORY_SHOW_K_AT_5 = """\
Avoid in k at position 5: 2 rows, k = 1 (k rule)
                weights
┏━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━┓
┃ feature           ┃ information gain ┃
┡━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━┩
│ repulsive_force   │ 0.000000         │
│ repulsive_angle   │ 0.000000         │
│ light_distance    │ 0.000000         │
│ light_angle       │ 0.000000         │
│ bars_seen         │ 0.000000         │
│ bar_size          │ 0.000000         │
│ bar_std           │ 0.000000         │
│ arm_up            │ 0.000000         │
│ gripper_open      │ 0.000000         │
│ object_in_gripper │ 0.000000         │
│ resistivity       │ 0.000000         │
└───────────────────┴──────────────────┘
                                                                                    rows
┏━━━┳━━━━━━━━━┳━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━┳━━━━━━━━━━━┳━━━━━━━━━━┳━━━━━━━━━┳━━━━━━━━┳━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━┓
┃ # ┃ label   ┃ repulsive_force ┃ repulsive_angle ┃ light_distance ┃ light_angle ┃ bars_seen ┃ bar_size ┃ bar_std ┃ arm_up ┃ gripper_open ┃ object_in_gripper ┃ resistivity ┃
┡━━━╇━━━━━━━━━╇━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━╇━━━━━━━━━━━╇━━━━━━━━━━╇━━━━━━━━━╇━━━━━━━━╇━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━┩
│ 0 │ forward │ 0               │ 0               │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
│ 1 │ forward │ 0               │ 0               │ 150            │ 0           │ 0         │ 0        │ 0       │ 1      │ 0            │ 0                 │ 0           │
└───┴─────────┴─────────────────┴─────────────────┴────────────────┴─────────────┴───────────┴──────────┴─────────┴────────┴──────────────┴───────────────────┴─────────────┘
"""

MEMORY_QUERY_K = """\
chosen: turn_left (k = 1, votes: turn_left 1)
features left out, taken as the table's median: light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
                  level 1: distance 1.50935
┏━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━┳━━━━━━━┳━━━━━━━━━━━━━━━━━━━━━━┓
┃ feature           ┃ weight  ┃ query ┃ row 4: turn_left     ┃
┡━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━╇━━━━━━━╇━━━━━━━━━━━━━━━━━━━━━━┩
│ repulsive_force   │ 1.37878 │ 3000  │ 1639.81 (1.10665)    │
│ repulsive_angle   │ 1.37878 │ 0     │ 0.0868967 (0.402697) │
│ light_distance    │ 0       │ 150   │ 150 (0)              │
│ light_angle       │ 0       │ 0     │ 0 (0)                │
│ bars_seen         │ 0       │ 0     │ 0 (0)                │
│ bar_size          │ 0       │ 0     │ 0 (0)                │
│ bar_std           │ 0       │ 0     │ 0 (0)                │
│ arm_up            │ 0       │ 1     │ 1 (0)                │
│ gripper_open      │ 0       │ 0     │ 0 (0)                │
│ object_in_gripper │ 0       │ 0     │ 0 (0)                │
│ resistivity       │ 0       │ 0     │ 0 (0)                │
└───────────────────┴─────────┴───────┴──────────────────────┘
                weights
┏━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━┓
┃ feature           ┃ information gain ┃
┡━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━┩
│ repulsive_force   │ 1.378783         │
│ repulsive_angle   │ 1.378783         │
│ light_distance    │ 0.000000         │
│ light_angle       │ 0.000000         │
│ bars_seen         │ 0.000000         │
│ bar_size          │ 0.000000         │
│ bar_std           │ 0.000000         │
│ arm_up            │ 0.000000         │
│ gripper_open      │ 0.000000         │
│ object_in_gripper │ 0.000000         │
│ resistivity       │ 0.000000         │
└───────────────────┴──────────────────┘
"""

MEMORY_DIFF_K = """\
Avoid: 2 -> 7 rows, 5 added, 0 removed
  + forward: repulsive_force=616.506, repulsive_angle=-0.00732335, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
  + forward: repulsive_force=1005.51, repulsive_angle=-0.008302, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
  + turn_left: repulsive_force=1639.81, repulsive_angle=0.0868967, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
  + turn_left: repulsive_force=1694.68, repulsive_angle=-0.103303, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
  + @goal: repulsive_force=1647.43, repulsive_angle=-0.210627, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
  weight repulsive_force: 0.000000 -> 1.378783
  weight repulsive_angle: 0.000000 -> 1.378783
  prediction forward -> turn_left at repulsive_force=1639.81, repulsive_angle=0.0868967, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
  prediction forward -> @goal at repulsive_force=1647.43, repulsive_angle=-0.210627, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
  prediction forward -> turn_left at repulsive_force=1694.68, repulsive_angle=-0.103303, light_distance=150, light_angle=0, bars_seen=0, bar_size=0, bar_std=0, arm_up=1, gripper_open=0, object_in_gripper=0, resistivity=0
"""

# ---- status ---------------------------------------------------------------------------------


# ---- memory show, query, diff -----------------------------------------------------------------

def test_memory_show(taught: Path) -> None:
    assert lines(out(taught, "memory", "show", "k", "Avoid")) == MEMORY_SHOW_K.splitlines()
    assert lines(out(taught, "memory", "show", "k", "Avoid", "--at", "5")) == \
        MEMORY_SHOW_K_AT_5.splitlines()


def test_memory_show_json(taught: Path) -> None:
    shown = data(taught, "memory", "show", "k", "Avoid")
    assert shape(shown) == {"at": "int", "competence": "str", "include_retracted": "bool",
                            "k": "int", "k_rule": "bool",
                            "rows": [{"features": FEATURE_FLOATS, "label": "str"}],
                            "session": "str", "size": "int", "weights": FEATURE_FLOATS}
    assert [row["label"] for row in shown["rows"]] == [
        "forward", "forward", "forward", "forward", "turn_left", "turn_left", "@goal"]
    assert (shown["at"], shown["k"], shown["k_rule"], shown["size"]) == (22, 1, True, 7)
    assert shown["weights"]["repulsive_angle"] == 1.3787834934861753


def test_memory_query(taught: Path) -> None:
    shown = out(taught, "memory", "query", "k", "Avoid", "--state",
                "repulsive_force=3000,repulsive_angle=0", "--fill", "typical")
    assert lines(shown) == MEMORY_QUERY_K.splitlines()


def test_memory_query_json(taught: Path) -> None:
    answer = data(taught, "memory", "query", "k", "Avoid", "--state",
                  "repulsive_force=3000,repulsive_angle=0", "--fill", "typical")
    filled = {k: v for k, v in FEATURE_FLOATS.items()
              if k not in ("repulsive_force", "repulsive_angle")}
    assert shape(answer) == {
        "at": "int", "competence": "str", "filled": filled, "k": "int", "label": "str",
        "levels": [{"distance": "float", "level": "int", "rows": [
            {"contributions": ["float"], "distance": "float", "features": ["float"],
             "index": "int", "label": "str"}]}],
        "session": "str", "state": FEATURE_FLOATS, "tie_break": "null",
        "votes": {"turn_left": "int"}, "weights": FEATURE_FLOATS}
    assert (answer["label"], answer["votes"], answer["levels"][0]["rows"][0]["index"]) == \
        ("turn_left", {"turn_left": 1}, 4)
    assert answer["filled"]["light_distance"] == 150.0 and answer["filled"]["arm_up"] == 1.0


def test_memory_diff(taught: Path) -> None:
    assert out(taught, "memory", "diff", "k", "Avoid", "--from", "5", "--to", "11") == \
        MEMORY_DIFF_K
    assert out(taught, "memory", "diff", "k", "Avoid", "--from", "11", "--to", "22") == \
        "Avoid: no difference (7 rows)\n"


def test_memory_diff_json(taught: Path) -> None:
    diff = data(taught, "memory", "diff", "k", "Avoid", "--from", "5", "--to", "11")
    assert shape(diff) == {
        "competence": "str", "from": "int", "k_changed": "null",
        "predictions_flipped": [{"from": "str", "state": FEATURE_FLOATS, "to": "str"}],
        "probes": "int", "rows_added": [{"features": FEATURE_FLOATS, "label": "str"}],
        "rows_removed": [], "session": "str", "size": {"from": "int", "to": "int"},
        "to": "int", "weights_changed": {"repulsive_angle": {"from": "float", "to": "float"},
                                         "repulsive_force": {"from": "float", "to": "float"}}}
    assert (diff["size"], diff["probes"]) == ({"from": 2, "to": 7}, 6)
    assert [(f["from"], f["to"]) for f in diff["predictions_flipped"]] == [
        ("forward", "turn_left"), ("forward", "@goal"), ("forward", "turn_left")]


@pytest.mark.parametrize("args", [
    ("memory", "show", "d", "Avoid"),
    ("memory", "query", "d", "Avoid", "--state", "repulsive_force=1"),
    ("memory", "diff", "d", "Avoid", "--from", "13", "--to", "22"),
])
def test_memory_commands_refuse_a_robota_session_in_one_line(taught: Path,
                                                             args: tuple[str, ...]) -> None:
    assert refused(taught, *args) == ("Error: session 'd' is a robota session; memory tables "
                                      "are Khepera's (use `drama show` for a Robota)\n")
