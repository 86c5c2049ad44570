"""Wheeled sessions through the app and the CLI: teaching by hand, bad input, the tool chain."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from robota_teach.app import wheeled as app
from robota_teach.core.errors import NotFoundError, ValidationError
from tests.cli_helpers import cli, sha256

LESSON = """\
name = "tiny-compass"
robot = "wheeled"
seed = 2
world = "hill-arena"

[teaching]
vocabularies = ["compass"]
rounds = 2
min_rounds = 2
check = false
erase = [["radio", "motor"]]
"""


def teach_foil_by_hand(store, name: str = "h") -> None:
    """A person drives the teacher robot round a loop that crosses the foil, three times,
    saying 'foil' each time it is on it (a lap takes longer than the learner's memory span)."""
    app.new_session(store, name, seed=4, world="landmark-arena")
    app.drive(store, name, "turn_right", 20)  # face east
    for _lap in range(3):
        app.drive(store, name, "move", 93)  # 140 cm east: the teacher reaches the foil
        app.radio(store, name, "foil", 80)  # name it, drive on across it
        for ticks in (33, 173, 33):  # north, west, south: round the loop
            app.drive(store, name, "turn_left", 20)
            app.drive(store, name, "move", ticks)
        app.drive(store, name, "turn_left", 20)


def test_a_person_teaches_a_landmark_word_through_radio_and_drive(store):
    teach_foil_by_hand(store)
    result = app.evaluate(store, "h")
    foil = next(i for i in result["vocabularies"]["landmarks"]["items"] if i["word"] == "foil")
    assert foil["recalls"] == ["floor:aluminium"] and foil["word_to_percept"]
    assert foil["says"] == ["foil"] and foil["percept_to_word"]
    place = next(i for i in result["places"]["items"] if i["word"] == "foil")
    assert place["error_cm"] is not None and place["error_cm"] <= result["places"]["bound_cm"]
    assert result["following"]["within_bound"]


def test_teaching_verbs_record_what_both_robots_did(store):
    app.new_session(store, "w", seed=3)
    said = app.radio(store, "w", "move", 10)
    assert said["heard"] == [{"tick": 0, "sender": "human", "word": "move", "bits": "01001",
                              "fault": ""}]
    assert [b["unit"] for b in said["acted"] if b["value"]] == ["motor:move"]
    driven = app.drive(store, "w", "turn-left", 30)  # the CLI spelling works too
    assert driven["tick"] == 10 and driven["clock"] == 40
    assert app.wait(store, "w", 5)["clock"] == 45
    assert app.radio(store, "w", "00011")["heard"][0]["word"] == "north"  # by its bit-string
    types = [e.event_type for e in store.read_stream("w")]
    assert types[:3] == ["SessionStarted", "WordSpoken", "TimePassed"]
    assert {"RadioSent", "LearnerSensed", "LearnerActed", "TeacherActed"} <= set(types)


@pytest.mark.parametrize("call, message", [
    (lambda s: app.radio(s, "w", "fly"), "unknown word 'fly'"),
    (lambda s: app.radio(s, "w", "move", 0), "ticks must be"),
    (lambda s: app.drive(s, "w", "jump"), "unknown drive command 'jump'"),
    (lambda s: app.wait(s, "w", -3), "ticks must be"),
    (lambda s: app.radio(s, "d", "move"), "robota session"),
    (lambda s: app.run(s, "w.run9"), "no session"),
])
def test_bad_input_is_refused_and_leaves_the_store_unchanged(store, call, message):
    app.new_session(store, "w", seed=0)
    app.radio(store, "w", "stop")
    store.create_session("d", "robota", 0, settings={"keys": 8})
    before = [(e.event_type, e.tick) for e in store.read_stream("w")]
    with pytest.raises((ValidationError, NotFoundError), match=message):
        call(store)
    assert [(e.event_type, e.tick) for e in store.read_stream("w")] == before


def test_cli_refuses_bad_input_with_one_error_line_and_no_change(db_path, tmp_path):
    assert cli(db_path, "session", "new", "w", "--robot", "wheeled").exit_code == 0
    assert cli(db_path, "session", "new", "d", "--robot", "robota").exit_code == 0
    digest = sha256(db_path)
    bad_lesson = tmp_path / "bad.toml"
    bad_lesson.write_text(LESSON.replace('["compass"]', '["smells"]'))
    for args, message in [
        (("radio", "w", "fly"), "unknown word 'fly'"),
        (("drive", "w", "jump"), "unknown drive command"),
        (("radio", "d", "move"), "is a robota session"),
        (("press", "w", "1"), "is a wheeled session"),
        (("run", "w", "--trigger", "key:1"), "a wheeled run takes only"),
        (("evaluate", "w", "Avoid"), "COMPETENCE applies to a khepera session only"),
        (("session", "new", "x", "--robot", "wheeled", "--world", "moon"), "no wheeled arena"),
        (("lesson", "run", str(bad_lesson)), "bad.toml line 7: field 'teaching.vocabularies'"),
        (("radio", "nobody", "move"), "no session named 'nobody'"),
    ]:
        result = cli(db_path, *args)
        assert result.exit_code == 1, args
        assert result.stderr.strip().splitlines() == [f"Error: {result.stderr.strip()[7:]}"]
        assert message in result.stderr, (args, result.stderr)
    assert sha256(db_path) == digest


def test_a_lesson_runs_and_the_whole_tool_chain_covers_the_session(db_path, tmp_path):
    lesson = tmp_path / "tiny.toml"
    lesson.write_text(LESSON)
    taught = cli(db_path, "lesson", "run", str(lesson), "--json")
    assert taught.exit_code == 0, taught.stderr
    report = json.loads(taught.stdout)
    assert report["effort"]["vocabularies"]["compass"]["rounds"] == 2
    scored = json.loads(cli(db_path, "evaluate", "tiny-compass", "--json").stdout)
    compass = scored["vocabularies"]["compass"]
    assert set(scored["vocabularies"]) == {"compass"} and compass["checks"] == 8
    assert [i["word"] for i in compass["items"]] == ["north", "east", "south", "west"]
    assert scored["trials"] == 8 and scored["following"]["within_bound"]
    plot = tmp_path / "run.png"
    ran = json.loads(cli(db_path, "run", "tiny-compass", "--plot", str(plot), "--json").stdout)
    assert ran["run"] == "tiny-compass.run1" and plot.stat().st_size > 10_000
    shown = json.loads(cli(db_path, "drama", "show", "tiny-compass", "--json").stdout)
    assert shown["units"] > 80
    assert any(c["src"].startswith("radio:") for c in shown["strongest"])
    diff = json.loads(cli(db_path, "drama", "diff", "tiny-compass", "--from", "1", "--to",
                          "200", "--json").stdout)
    assert diff["gained"]
    assert '"ok": true' in cli(db_path, "replay", "tiny-compass", "--verify", "--json").stdout
    assert cli(db_path, "check").exit_code == 0


def test_retracting_words_changes_the_memory_and_keeps_the_database_sound(store, db_path):
    app.new_session(store, "w", seed=1)
    app.radio(store, "w", "move", 30)
    app.radio(store, "w", "stop", 30)
    events = store.read_stream("w")
    spoken = [e.position for e in events if e.event_type == "WordSpoken"]
    before = cli(db_path, "drama", "show", "w", "--json").stdout
    result = cli(db_path, "retract", "w", "--from", str(spoken[0]),
                 "--to", str(events[-1].position), "--reason", "test")
    assert result.exit_code == 0, result.stderr
    assert cli(db_path, "drama", "show", "w", "--json").stdout != before
    assert cli(db_path, "check").exit_code == 0
    assert '"ok": true' in cli(db_path, "replay", "w", "--verify", "--json").stdout


def test_lesson_files_report_the_line_and_field_of_a_mistake(tmp_path):
    from robota_teach.core.wheeled.lesson_format import parse_lesson

    for change, message in [
        (('robot = "wheeled"', 'robot = "robota"'), "line 2: field 'robot'"),
        (("rounds = 2", "rounds = 0"), "line 8: field 'teaching.rounds'"),
        (("check = false", "check = 3"), "field 'teaching.check'"),
        (('[["radio", "motor"]]', '[["radio", "smell"]]'), "line 11: field 'teaching.erase'"),
        (("[teaching]", "colour = 1\n[teaching]"), "line 6: field 'colour': unknown field"),
        (("min_rounds = 2", "min_rounds = 5"), "must not exceed rounds"),
    ]:
        with pytest.raises(ValidationError, match=message):
            parse_lesson(LESSON.replace(*change), "mine.toml")
    words = LESSON + '\n[words]\nnorth = { bits = "0", means = "compass:N" }\n'
    with pytest.raises(ValidationError, match="field 'words.north'"):
        parse_lesson(words, "mine.toml")


def test_builtin_lessons_parse_and_list_under_the_wheeled_robot(db_path):
    listed = json.loads(cli(db_path, "lesson", "list", "--json").stdout)
    wheeled = sorted(entry["name"] for entry in listed if entry["robot"] == "wheeled")
    assert wheeled == ["wheeled-actions", "wheeled-compass", "wheeled-inclination",
                       "wheeled-landmarks", "wheeled-tour"]
    for name in wheeled:
        path = Path(__file__).resolve().parent.parent / "robota_teach" / "lessons"
        from robota_teach.core.wheeled.lesson_format import parse_lesson

        parse_lesson((path / f"{name}.toml").read_text(), name)


def test_the_demo_teaches_a_wheeled_lesson_once_and_reuses_it(tmp_path):
    from robota_teach.app.database import open_store
    from robota_teach.app.demo import Experiment, run_demo
    from robota_teach.app.integrity import check_database
    from robota_teach.cli.demo_cmds import success_text

    small = (Experiment("wheeled-compass", "Wheeled: compass", "no figures"),)
    with open_store(str(tmp_path / "demo.db")) as store:
        first = run_demo(store, experiments=small)
        second = run_demo(store, experiments=small)
        assert [r.reused for r in first + second] == [False, True]
        assert first[0].evaluation == second[0].evaluation
        assert set(first[0].effort) == {"rounds", "words", "seconds"}
        assert success_text(first[0].evaluation).endswith("words right both ways")
        assert check_database(store).ok


def test_a_wheeled_session_takes_a_drama_preset_and_records_every_parameter(db_path):
    result = cli(db_path, "session", "new", "p", "--robot", "wheeled", "--drama", "paper")
    assert result.exit_code == 0 and "DRAMA paper" in result.stdout
    settings = json.loads(cli(db_path, "sessions", "show", "p", "--json").stdout)["settings"]
    assert settings["drama_preset"] == "paper"
    assert settings["drama"]["decay"] == 0.96 and settings["drama"]["robust_tp"] is False
    assert cli(db_path, "radio", "p", "move", "--ticks", "20").exit_code == 0
    assert '"ok": true' in cli(db_path, "replay", "p", "--verify", "--json").stdout
    bad = cli(db_path, "session", "new", "q", "--robot", "wheeled", "--drama", "fast")
    assert bad.exit_code == 1 and "unknown DRAMA preset 'fast'" in bad.stderr


def test_status_shows_both_robots_what_the_learner_heard_and_its_memory(store, db_path,
                                                                        tmp_path):
    app.new_session(store, "w", seed=1)
    app.radio(store, "w", "move", 40)
    app.radio(store, "w", "stop", 40)
    view = json.loads(cli(db_path, "status", "w", "--json", "--last", "2").stdout)
    assert (view["robot"], view["version"], view["clock"], view["seconds"]) == (
        "wheeled", 22, 80, 8.0)
    assert view["teacher"]["command"] == view["learner"]["command"] == "stop"
    assert view["on"] == ["beacon:close", "compass:N", "incline:level"]
    assert view["heard"] == {"actions": {"move": 1, "stop": 1}}
    assert view["learned_connections"] == 20 and len(view["connections"]) == 10
    assert [e["position"] for e in view["last_events"]] == [21, 22]
    shown = cli(db_path, "status", "w", "--plot", str(tmp_path / "now.png"))
    assert shown.exit_code == 0 and (tmp_path / "now.png").stat().st_size > 0
    assert shown.stdout.splitlines()[0] == "w (wheeled), version 22, clock 80 ticks (8 s)"
    assert "  heard (actions): move x1, stop x1" in shown.stdout.splitlines()
    spoken = [e.position for e in store.read_stream("w") if e.event_type == "WordSpoken"]
    cli(db_path, "retract", "w", "--from", str(spoken[0]), "--to", "22", "--reason", "test")
    after = json.loads(cli(db_path, "status", "w", "--json").stdout)
    assert after["learned_connections"] == 0 and after["heard"] == view["heard"]


@pytest.mark.parametrize("payload, field", [
    ({"unit": "bumper", "value": 2, "tick": 3}, "value"),
    ({"unit": "bumper", "value": 1, "tick": -1}, "tick"),
])
def test_a_detector_change_is_a_bit_at_a_tick(payload: dict, field: str) -> None:
    from robota_teach.core.errors import InvalidEventError
    from robota_teach.core.validation import check_payload
    from robota_teach.core.wheeled.events import LearnerActed, LearnerSensed, TeacherSensed

    for cls in (LearnerSensed, LearnerActed, TeacherSensed):
        with pytest.raises(InvalidEventError, match=f"field '{field}'"):
            check_payload(cls, payload)
