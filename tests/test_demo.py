"""The demo's bookkeeping: a first run teaches, a second reuses; both leave a sound database.
What the demo command prints, exactly, on two of the experiments."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import pytest

from robota_teach.app.database import open_store
from robota_teach.app.demo import NEXT_COMMANDS, Experiment, run_demo
from robota_teach.app.integrity import check_database
from robota_teach.cli import demo_cmds
from tests.cli_helpers import cli

SMALL = (
    Experiment("robota-sequences", "Robota: eight action sequences", "complete success"),
    Experiment("scared-of-light", "Khepera: Scared of Light", "executed successfully",
               trials=3, seed=5),
)


def test_a_second_demo_run_reuses_the_sessions_and_passes_check(tmp_path: Path) -> None:
    with open_store(str(tmp_path / "demo.db")) as store:
        first = run_demo(store, experiments=SMALL)
        events = store.head_position()
        second = run_demo(store, experiments=SMALL)
        assert [r.reused for r in first] == [False, False]
        assert [r.reused for r in second] == [True, True]
        assert [r.effort for r in first] == [r.effort for r in second]
        assert [r.evaluation for r in first] == [r.evaluation for r in second]
        taught = {r.session for r in first}
        assert all(len(store.read_stream(s)) > 1 for s in taught)
        assert store.head_position() > events, "the second run records its runs"
        for name in taught:  # teaching sessions unchanged by the second run
            assert store.get_session(name).kind == "teaching"
        assert check_database(store).ok
    assert first[0].evaluation["success_rate"] == 1.0
    # the Khepera lesson's effort in the paper's terms (the lesson's own teaching seed)
    assert first[1].effort == {"competences": 5, "episodes": 92,
                               "max_scaffolds_per_competence": 2,
                               "max_episodes_per_scaffold": 40, "moulds": 983}


SUMMARY = """\
                                                                        robota-teach demo: taught, measured, and what the paper reports
┏━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━┳━━━━━━━━━━━━━━━━━━━━━━━┓
┃ experiment                     ┃ teaching effort                                                                                              ┃ success measured                     ┃ paper                 ┃
┡━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━━╇━━━━━━━━━━━━━━━━━━━━━━━┩
│ Robota: eight action sequences │ 8 demonstrations, 8 key presses, 1 trial per item at most, 1 round, 157.65 s of robot time                   │ 8/8 (100%), delays off by <= 0 ticks │ complete success      │
│ Khepera: Scared of Light       │ 5 competences, 92 episodes, 2 scaffolds per competence at most, 40 episodes per scaffold at most, 983 moulds │ 3/3 (100%), 0 collisions             │ executed successfully │
└────────────────────────────────┴──────────────────────────────────────────────────────────────────────────────────────────────────────────────┴──────────────────────────────────────┴───────────────────────┘

Report of every experiment: {report}/index.html
The sessions are in {db}. Next, try:
"""  # noqa: E501  (the table as the demo prints it to a pipe)


def test_the_demo_command_prints_its_summary_and_json_names_the_report(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(demo_cmds, "run_demo", functools.partial(run_demo, experiments=SMALL))
    db, report = tmp_path / "demo.db", tmp_path / "pages"
    first = cli(db, "demo", "--report", str(report))
    assert first.exit_code == 0, first.stderr
    lines = [line.rstrip() for line in first.stdout.splitlines()]
    expected = SUMMARY.format(report=report, db=db).splitlines()
    assert lines == expected + [f"  {command}" for command in NEXT_COMMANDS]
    second = cli(db, "demo", "--report", str(report), "--json")
    assert second.exit_code == 0, second.stderr
    shown = json.loads(second.stdout)
    assert sorted(shown) == ["database", "experiments", "next", "pages", "report"]
    assert shown["report"] == str(report / "index.html") and (report / "index.html").is_file()
    assert shown["pages"] == [str(report / "demo-robota-sequences.html"),
                              str(report / "demo-scared-of-light.html")]
    assert (shown["database"], shown["next"]) == (str(db), list(NEXT_COMMANDS))
    assert [(e["session"], e["reused"], e["run"]) for e in shown["experiments"]] == [
        ("demo-robota-sequences", True, "demo-robota-sequences.run2"),
        ("demo-scared-of-light", True, "demo-scared-of-light.run2")]
    assert shown["experiments"][1]["evaluation"]["success_rate"] == 1.0
