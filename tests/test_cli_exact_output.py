# ruff: noqa: E501  (the expected output is written out as printed, wide tables included)
"""The exact text of the commands users read most, on a small hand-taught Khepera session and a
Robota session, and the shape of their ``--json``: every expected line is written out here.

Rich pads a centred table title with spaces; lines are compared without trailing spaces where a
table is printed (``lines``), and whole everywhere else.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.cli_helpers import cli
from tests.exact_output_helpers import (
    EVENT_LINE,
    FEATURE_FLOATS,
    data,
    lines,
    out,
    refused,
    shape,
    teach,
)


@pytest.fixture(scope="module")
def taught(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The sessions ``k`` and ``d`` (see ``teach``); only read by the tests below."""
    return teach(tmp_path_factory.mktemp("exact"))


STATUS_K = """\
k (khepera), version 11, tick 18: not learning (moulds run in intermediate mode)
  pose: (40.0, 44.0) cm, heading +100 deg
  arm up, gripper closed, holding nothing
  state:
    repulsive_force    1647
    repulsive_angle    -0.2106
    light_distance     150
    light_angle        0
    bars_seen          0
    bar_size           0
    bar_std            0
    arm_up             1
    gripper_open       0
    object_in_gripper  0
    resistivity        0
competences:
  Avoid            task      7 rows, k 1, 1 goal, top weights: repulsive_force 1.38, repulsive_angle 1.38
last events:
        2  LearningStarted        tick      0  level="task" label="Avoid"
        3  PrimitiveMoulded       tick      3  action="forward" continuous=false executed=["forward"] pose=[40.0,30.0,0.7853981633974483]
        4  PrimitiveMoulded       tick      6  action="forward" continuous=false executed=["forward"] pose=[40.73485351836686,30.730999228276307,0.7801394070632823]
        5  ScaffoldChanged        tick      6  change="robot_moved" details={"heading":1.5707963267948966,"x":40.0,"y":42.0}
        6  PrimitiveMoulded       tick      9  action="forward" continuous=false executed=["forward"] pose=[40.0,42.0,1.5707963267948966]
        7  PrimitiveMoulded       tick     12  action="forward" continuous=false executed=["forward"] pose=[40.00172846607407,42.9761547466563,1.5672549533117524]
        8  PrimitiveMoulded       tick     15  action="turn_left" continuous=false executed=["turn_left"] pose=[40.00671076823805,44.01228181614958,1.564720610038477]
        9  PrimitiveMoulded       tick     18  action="turn_left" continuous=false executed=["turn_left"] pose=[40.006715374835004,44.01215868120845,1.651659096105913]
       10  GoalMarked             tick     18  pose=[40.0064645688836,44.01415218978128,1.7402410693721597]
       11  LearningStopped        tick     18  label="Avoid"
"""

STATUS_D = """\
d (robota), version 11, clock 52 ticks (2.6 s), 8 keys, posture vertical
  on: tilt:vertical
  sound slots: none recorded
strongest learned connections:
  ir:chest_right -> key:2: cf 1, tp 0.8007, delay 11.0 ticks
  key:2 -> ir:chest_right: cf 1, tp 1.2489, delay -11.0 ticks
  key:2 -> motor:arm_right: cf 1, tp 1.2239, delay -10.0 ticks
  motor:arm_right -> ir:chest_right: cf 1, tp 1.0204, delay -1.0 ticks
  motor:arm_right -> key:2: cf 1, tp 0.8171, delay 10.0 ticks
last events:
       13  DemonstratorMoved      tick      0  move="hand-left"
       14  SensorChanged          tick      0  unit="ir:chest_right" value=1 tick=0
       15  TicksWaited            tick      1  ticks=10
       16  ActuatorChanged        tick      1  unit="motor:arm_right" value=1 tick=1
       17  SensorChanged          tick      4  unit="ir:chest_right" value=0 tick=4
       18  ActuatorChanged        tick      7  unit="motor:arm_right" value=0 tick=7
       19  KeyPressed             tick     11  key=2
       20  SensorChanged          tick     11  unit="key:2" value=1 tick=11
       21  TicksWaited            tick     12  ticks=40
       22  SensorChanged          tick     13  unit="key:2" value=0 tick=13
"""

EPISODES_K = """\
                           1 episode of k (khepera)
┏━━━┳━━━━━━━━━━━┳━━━━━━━┳━━━━━━━━┳━━━━━━━┳━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━┓
┃ # ┃ positions ┃ ticks ┃ events ┃ state ┃ summary                           ┃
┡━━━╇━━━━━━━━━━━╇━━━━━━━╇━━━━━━━━╇━━━━━━━╇━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━┩
│ 1 │ 2-11      │ 0-18  │ 10     │       │ Avoid: 6 moulds, goal, 1 scaffold │
└───┴───────────┴───────┴────────┴───────┴───────────────────────────────────┘
"""

EPISODES_D = """\
                      1 episode of d (robota)
┏━━━┳━━━━━━━━━━━┳━━━━━━━┳━━━━━━━━┳━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━┓
┃ # ┃ positions ┃ ticks ┃ events ┃ state       ┃ summary          ┃
┡━━━╇━━━━━━━━━━━╇━━━━━━━╇━━━━━━━━╇━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━┩
│ 1 │ 13-22     │ 0-13  │ 9      │ in progress │ hand-left, key 2 │
└───┴───────────┴───────┴────────┴─────────────┴──────────────────┘
"""

SESSIONS = """\
                            2 sessions
┏━━━━━━┳━━━━━━━━━┳━━━━━━━━━━┳━━━━━━━━┳━━━━━━━━━━━━━━━━━━━━━━━━━━━┓
┃ name ┃ robot   ┃ kind     ┃ events ┃ created                   ┃
┡━━━━━━╇━━━━━━━━━╇━━━━━━━━━━╇━━━━━━━━╇━━━━━━━━━━━━━━━━━━━━━━━━━━━┩
│ k    │ khepera │ teaching │ 11     │ YYYY-MM-DDThh:mm:ss+00:00 │
│ d    │ robota  │ teaching │ 11     │ YYYY-MM-DDThh:mm:ss+00:00 │
└──────┴─────────┴──────────┴────────┴───────────────────────────┘
"""

DRAMA_D = """\
                              d at position 22
┏━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━┳━━━━━━━━┳━━━━┳━━━━━━━━━━━━━━━┳━━━━━━━┓
┃ source           ┃ target           ┃ tp     ┃ cf ┃ delay (ticks) ┃ fixed ┃
┡━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━╇━━━━━━━━╇━━━━╇━━━━━━━━━━━━━━━╇━━━━━━━┩
│ ir:chest_left    │ motor:arm_left   │ 0.9800 │ 1  │ 1             │ yes   │
│ ir:chest_right   │ key:2            │ 0.8007 │ 1  │ 11            │       │
│ ir:chest_right   │ motor:arm_right  │ 0.9800 │ 1  │ 1             │ yes   │
│ ir:glasses_left  │ motor:head_left  │ 0.9800 │ 1  │ 1             │ yes   │
│ ir:glasses_right │ motor:head_right │ 0.9800 │ 1  │ 1             │ yes   │
│ key:2            │ ir:chest_right   │ 1.2489 │ 1  │ -11           │       │
│ key:2            │ motor:arm_right  │ 1.2239 │ 1  │ -10           │       │
│ motor:arm_right  │ ir:chest_right   │ 1.0204 │ 1  │ -1            │       │
│ motor:arm_right  │ key:2            │ 0.8171 │ 1  │ 10            │       │
└──────────────────┴──────────────────┴────────┴────┴───────────────┴───────┘
9 connections over 23 units; erased modality pairs: none
DRAMA preset robust; deviations on: flip_ratio, cf_confirming, robust_tp, cues_are_inputs, inputs_associate, cue_wta, replay_episode, fire_at_delay, relative_e, fixed_exempt, quiet_learning
"""

def test_status_of_a_khepera_session(taught: Path) -> None:
    assert out(taught, "status", "k") == STATUS_K


def test_status_of_a_robota_session(taught: Path) -> None:
    assert out(taught, "status", "d") == STATUS_D


def test_status_json(taught: Path) -> None:
    khepera = data(taught, "status", "k")
    assert shape(khepera) == {
        "ambient": ["int"], "features": FEATURE_FLOATS,
        "gripper": {"arm_up": "bool", "carried": "null", "object_present": "bool",
                    "open": "bool"},
        "hierarchy": {"active": "null", "competences": [
            {"goals": "int", "k": "int", "label": "str", "level": "str", "rows": "int",
             "steps": [], "top_weights": ["object"], "uses": []}],
            "effort": {"Avoid": "object"}, "top": "null"},
        "ir": ["int"], "last_events": [EVENT_LINE],
        "learning": {"label": "null", "level": "null", "mode": "str"}, "notes": [],
        "pose": {"heading": "float", "heading_deg": "float", "x": "float", "y": "float"},
        "robot": "str", "session": "str", "tick": "int", "version": "int",
        "world": {"arena": {"height": "float", "width": "float"}, "containers": [],
                  "objects": [], "obstacles": [{"height": "float", "width": "float",
                                                "x": "float", "y": "float"}],
                  "robot": {"heading": "float", "x": "float", "y": "float"}}}
    assert (khepera["session"], khepera["robot"], khepera["version"], khepera["tick"]) == \
        ("k", "khepera", 11, 18)
    assert [e["position"] for e in khepera["last_events"]] == list(range(2, 12))
    assert khepera["hierarchy"]["competences"][0]["top_weights"][0] == {
        "feature": "repulsive_force", "weight": 1.3787834934861753}
    doll = data(taught, "status", "d")
    assert shape(doll) == {
        "clock": "int", "connections": [{"cf": "float", "delay_ticks": "float", "dst": "str",
                                         "src": "str", "tp": "float"}],
        "keys": "int", "last_events": [EVENT_LINE], "notes": [], "on": ["str"],
        "posture": "str", "robot": "str", "session": "str", "slots": {}, "version": "int"}
    assert (doll["clock"], doll["keys"], doll["on"], doll["posture"]) == \
        (52, 8, ["tilt:vertical"], "vertical")
    assert doll["last_events"][6] == {"position": 19, "summary": "key=2", "tick": 11,
                                      "type": "KeyPressed", "version": 8}


# ---- episodes list ----------------------------------------------------------------------------

def test_episodes_list(taught: Path) -> None:
    assert lines(out(taught, "episodes", "list", "k")) == EPISODES_K.splitlines()
    assert lines(out(taught, "episodes", "list", "d")) == EPISODES_D.splitlines()


def test_episodes_list_json(taught: Path) -> None:
    khepera = data(taught, "episodes", "list", "k")
    assert shape(khepera) == {"count": "int", "dropped": "int", "episodes": [
        {"competence": "str", "events": "int", "goals": "int", "in_progress": "bool",
         "k": "null", "level": "str", "moulds": "int", "negatives": "int", "number": "int",
         "positions": ["int"], "retracted": "str", "scaffolds": "int", "stopped": "bool",
         "summary": "str", "ticks": ["int"]}], "robot": "str", "session": "str"}
    assert khepera["episodes"][0] == {
        "competence": "Avoid", "events": 10, "goals": 1, "in_progress": False, "k": None,
        "level": "task", "moulds": 6, "negatives": 0, "number": 1, "positions": [2, 11],
        "retracted": "no", "scaffolds": 1, "stopped": True,
        "summary": "Avoid: 6 moulds, goal, 1 scaffold", "ticks": [0, 18]}
    doll = data(taught, "episodes", "list", "d")
    assert shape(doll) == {"count": "int", "dropped": "int", "episodes": [
        {"acts": "int", "events": "int", "in_progress": "bool", "item": "null",
         "keys": ["int"], "number": "int", "positions": ["int"], "retracted": "str",
         "summary": "str", "ticks": ["int"], "trial": "null", "units": ["str"]}],
        "robot": "str", "session": "str"}
    assert (doll["count"], doll["episodes"][0]["summary"], doll["episodes"][0]["units"]) == \
        (1, "hand-left, key 2", ["ir:chest_right", "key:2"])


# ---- sessions list ----------------------------------------------------------------------------

def test_sessions_list(taught: Path) -> None:
    shown, dates = re.subn(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\+00:00",
                           "YYYY-MM-DDThh:mm:ss+00:00", out(taught, "sessions", "list"))
    assert dates == 2 and lines(shown) == SESSIONS.splitlines()  # ISO 8601, to the second
    assert out(taught, "session", "list") == out(taught, "sessions", "list")


def test_sessions_list_json(taught: Path) -> None:
    rows = data(taught, "sessions", "list")
    assert shape(rows, 1) == [{"created_at": "str", "events": "int", "kind": "str",
                               "name": "str", "parent": "null", "robot": "str", "seed": "int",
                               "settings": "object"}]
    assert all(re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d{6})?\+00:00", r["created_at"])
               for r in rows)
    assert [(r["name"], r["robot"], r["kind"], r["events"], r["seed"]) for r in rows] == \
        [("k", "khepera", "teaching", 11, 3), ("d", "robota", "teaching", 11, 0)]
    assert rows[0]["settings"]["world_name"] == "obstacle-room"
    assert rows[1]["settings"]["drama_preset"] == "robust"


def test_the_sessions_alias_works_in_a_fresh_process(taught: Path) -> None:
    """`sessions list` is the first command the demo suggests; the alias must find its
    commands without `session` having been loaded in the same process."""
    command = Path(sys.executable).parent / "robota-teach"
    done = subprocess.run([str(command), "--db", str(taught), "sessions", "list", "--json"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert [r["name"] for r in json.loads(done.stdout)] == ["k", "d"]


# ---- drama show -------------------------------------------------------------------------------

def test_drama_show(taught: Path) -> None:
    assert lines(out(taught, "drama", "show", "d")) == DRAMA_D.splitlines()
    assert refused(taught, "drama", "show", "k") == (
        "Error: session 'k' is a khepera session; DRAMA is the network of robota and wheeled "
        "sessions (use `memory show` for a Khepera)\n")


def test_drama_show_json(taught: Path) -> None:
    shown = data(taught, "drama", "show", "d")
    switches = ("cf_confirming", "cue_wta", "cues_are_inputs", "fire_at_delay", "fixed_exempt",
                "flip_ratio", "inputs_associate", "quiet_learning", "relative_e",
                "replay_episode", "robust_tp")
    assert shape(shown) == {
        "at": "int", "connections": "int", "deviations": dict.fromkeys(switches, "bool"),
        "erased": [], "include_retracted": "bool",
        "parameters": {"T": "float", "a": "float", "decay": "float", "e": "float",
                       "fixed_cf": "float", "floor": "float", "learn_tolerance": "float",
                       **dict.fromkeys(switches, "bool")},
        "preset": "str", "preset_recorded": "bool", "session": "str",
        "strongest": [{"cf": "float", "delay_ticks": "float", "dst": "str", "fixed": "bool",
                       "src": "str", "tp": "float"}],
        "units": "int"}
    assert (shown["at"], shown["connections"], shown["units"], shown["preset"]) == \
        (22, 9, 23, "robust")
    assert shown["strongest"][1] == {"cf": 1.0, "delay_ticks": 11.0,
                                     "dst": "key:2", "fixed": False, "src": "ir:chest_right",
                                     "tp": 0.8007313507497958}


# ---- results as words: run, replay ----------------------------------------------------------

def test_run_and_replay_print_words_and_nothing_on_stderr(taught: Path, tmp_path: Path) -> None:
    db = tmp_path / "copy.db"
    db.write_bytes(taught.read_bytes())  # a run is stored: the shared database stays as it is
    assert lines(out(db, "run", "d", "--trigger", "key:2")) == """\
┌───────────────┬─────────────────────────────────────────────────────┐
│ session       │ d                                                   │
│ run           │ d.run1                                              │
│ trigger       │ key:2                                               │
│ trigger units │ key:2                                               │
│ actions       │ motor:arm_right at tick 2                           │
│ words         │ none                                                │
│ slots played  │ none                                                │
│ retrieved     │ ir:chest_right at tick 1, motor:arm_right at tick 2 │
└───────────────┴─────────────────────────────────────────────────────┘""".splitlines()
    assert lines(out(db, "replay", "d", "--verify")) == """\
┌─────────────┬─────┐
│ session     │ d   │
│ events      │ 11  │
│ regenerated │ 11  │
│ ok          │ yes │
│ divergence  │ -   │
│ memory      │ -   │
│ world       │ -   │
└─────────────┴─────┘""".splitlines()
    assert lines(out(db, "run", "k", "Avoid", "--steps", "5"))[14:17] == [
        "│ measures      │ collisions 0.0, steps 5.0          │",
        "│ start         │ x 40.0, y 30.0, heading 0.7854     │",
        "│ end           │ x 43.571, y 33.511, heading 0.7722 │"]


def test_check_counts_with_the_right_plurals(taught: Path, tmp_path: Path) -> None:
    assert out(taught, "check") == "22 events, 2 sessions, 2 memories checked: OK\n"
    one = tmp_path / "one.db"
    out(one, "session", "new", "d", "--robot", "robota")
    assert out(one, "check") == "1 event, 1 session, 1 memory checked: OK\n"


def test_a_missing_episode_is_named_with_what_there_is(taught: Path) -> None:
    assert refused(taught, "episodes", "drop", "k", "9") == \
        "Error: session 'k' has no episode 9 (it has only episode 1)\n"


def test_a_mistyped_session_is_answered_with_the_names_like_it(taught: Path) -> None:
    assert refused(taught, "status", "kk") == \
        "Error: no session named 'kk' (did you mean 'k'?)\n"
    assert refused(taught, "memory", "show", "dd", "Avoid") == \
        "Error: no session named 'dd' (did you mean 'd'?)\n"
    assert refused(taught, "status", "zzz") == "Error: no session named 'zzz'\n"
    shown = cli(taught, "drama", "show", "dd", "--json")
    assert json.loads(shown.stderr) == {"error": "no session named 'dd' (did you mean 'd'?)",
                                        "exit_code": 1, "type": "NotFoundError"}
