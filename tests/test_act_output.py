"""What teaching commands print: pose, changed features, warnings; the doll's timeline; status."""

from __future__ import annotations

import json
from pathlib import Path

from tests.cli_helpers import cli, ok


def test_a_mould_prints_the_pose_the_changed_features_and_a_blocked_step(db_path: Path) -> None:
    ok(db_path, "session", "new", "k", "--robot", "khepera", "--world", "light-room")
    ok(db_path, "scaffold", "k", "robot-move", "--x", "40", "--y", "52", "--heading-deg", "90")
    out = ok(db_path, "mould", "k", "forward", "--times", "12")
    lines = out.splitlines()
    assert lines[0].startswith("mould forward: 12 events stored (positions 3-14) in 'k'; "
                               "not learning;")
    assert lines[1].startswith("  pose: (40.") and " cm, heading +" in lines[1]
    assert lines[2].startswith("  changed: repulsive_force 391 -> 2983, repulsive_angle ")
    assert any(line.startswith("  warning: blocked: ") for line in lines)
    assert any(line.startswith("  warning: obstacle very close: repulsive force ")
               for line in lines)
    data = json.loads(ok(db_path, "mould", "k", "forward", "--json"))
    assert data["collisions"] == 1 and data["steps"][0]["collided"] is True
    assert data["stored"][0]["position"] == 15 and data["events"] == 1
    assert set(data["features"]) >= {"repulsive_force", "light_distance", "resistivity"}
    assert data["warnings"][0].startswith("blocked: 1 of 1 step could not")


def test_a_doll_act_prints_what_happened_in_tick_order(db_path: Path) -> None:
    ok(db_path, "session", "new", "d", "--robot", "robota")
    ok(db_path, "show", "d", "hand-left")
    out = ok(db_path, "wait", "d", "10").splitlines()
    assert out[0] == "wait 10: 4 events stored (positions 4-7) in 'd'; now at tick 11."
    assert out[1:] == ["  tick       1  motor:arm_right -> 1",
                       "  tick       4  ir:chest_right -> 0",
                       "  tick       7  motor:arm_right -> 0"]
    ok(db_path, "record", "d", "2", "hello")
    data = json.loads(ok(db_path, "press", "d", "2", "--json"))
    assert [t["unit"] for t in data["timeline"]] == ["key:2"]
    assert data["sensors"] == [{"tick": 12, "unit": "key:2", "value": 1}]


def test_status_shows_a_khepera_now_and_draws_its_world(db_path: Path, tmp_path: Path) -> None:
    ok(db_path, "session", "new", "k", "--robot", "khepera", "--world", "obstacle-room")
    ok(db_path, "learn", "k", "start", "--level", "task", "--label", "Avoid")
    ok(db_path, "mould", "k", "turn_left", "--times", "2")
    figure = tmp_path / "now.png"
    out = ok(db_path, "status", "k", "--last", "2", "--plot", str(figure))
    lines = out.splitlines()
    assert lines[:5] == ["k (khepera), version 4, tick 6: learning 'Avoid' (task)",
                         "  pose: (40.0, 30.0) cm, heading +55 deg",
                         "  arm up, gripper closed, holding nothing",
                         "  state:",
                         "    repulsive_force    0"]
    assert lines[-6:] == [
        "competences:",
        "  Avoid            task      2 rows, k 1, 0 goals, top weights: none",
        "last events:",
        '        3  PrimitiveMoulded       tick      3  action="turn_left" continuous=false '
        'executed=["turn_left"] pose=[40.0,30.0,0.7853981633974483]',
        '        4  PrimitiveMoulded       tick      6  action="turn_left" continuous=false '
        'executed=["turn_left"] pose=[39.998073690547926,29.997899030046717,0.8720825479172536]',
        f"figure written to {figure}"]
    assert figure.stat().st_size > 5000
    data = json.loads(ok(db_path, "status", "k", "--json"))
    assert data["learning"] == {"mode": "train", "label": "Avoid", "level": "task"}
    assert data["version"] == 4 and len(data["last_events"]) == 4 and len(data["ir"]) == 8
    assert data["pose"]["heading_deg"] == data["pose"]["heading_deg"]  # finite


def test_status_shows_the_doll_and_draws_its_timeline(db_path: Path, tmp_path: Path) -> None:
    ok(db_path, "session", "new", "d", "--robot", "robota")
    ok(db_path, "show", "d", "hand-left")
    ok(db_path, "wait", "d", "10")
    ok(db_path, "press", "d", "2")
    figure = tmp_path / "doll.png"
    out = ok(db_path, "status", "d", "--plot", str(figure))
    assert out.splitlines()[:4] == [
        "d (robota), version 9, clock 12 ticks (0.6 s), 8 keys, posture vertical",
        "  on: key:2, tilt:vertical",
        "  sound slots: none recorded",
        "strongest learned connections:"]
    assert figure.stat().st_size > 5000
    data = json.loads(ok(db_path, "status", "d", "--json"))
    assert data["on"] == ["key:2", "tilt:vertical"] and data["clock"] == 12


def test_status_refuses_what_is_not_a_teaching_session(db_path: Path) -> None:
    ok(db_path, "session", "new", "d", "--robot", "robota")
    missing = cli(db_path, "status", "nobody")
    assert missing.exit_code == 1 and missing.stderr.startswith("Error: no session")
    ok(db_path, "run", "d", "--trigger", "key:1")
    run = cli(db_path, "status", "d.run1")
    assert run.exit_code == 1 and "recorded run" in run.stderr


def test_status_prints_each_event_whole_when_piped(db_path: Path) -> None:
    ok(db_path, "session", "new", "k", "--robot", "khepera", "--world", "obstacle-room")
    line = ok(db_path, "status", "k").splitlines()[-1]
    assert line.startswith('        1  SessionStarted         tick      0  name="k" '
                           'robot="khepera" seed=0 kind="teaching" parent=null settings=')
    assert line.endswith(',"world_name":"obstacle-room"}') and "…" not in line
    data = json.loads(ok(db_path, "status", "k", "--json"))
    assert data["last_events"][0]["summary"] == line.split("tick      0  ")[1]
