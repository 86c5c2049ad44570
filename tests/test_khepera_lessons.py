"""Khepera lessons: the declarative format, and the paper's experiments as acceptance tests.

Success criteria are defined in docs/khepera-teaching.md (and ``core/khepera/criteria.py``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from robota_teach.app import khepera
from robota_teach.app.khepera_eval import teaching_hierarchy
from robota_teach.app.lessons import LESSON_DIR, builtin_lessons
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.lesson_format import parse_lesson
from robota_teach.sim.khepera.perception import STATE_FEATURES
from robota_teach.sim.khepera.teachers import option_specs
from robota_teach.storage.store import EventStore

KHEPERA_LESSONS = {"scared-of-light", "scared-of-light-flat", "tidy-up", "tidy-up-copper"}

HEADER = 'name = "mine"\nrobot = "khepera"\ndescription = "d"\nworld = "empty"\nseed = 1\n'


def lesson_path(name: str) -> Path:
    return LESSON_DIR / f"khepera-{name}.toml"


# ----------------------------------------------------------------------------- format
def test_every_built_in_khepera_lesson_is_listed_and_valid() -> None:
    listed = {h.name for h in builtin_lessons() if h.robot == "khepera"}
    assert listed == KHEPERA_LESSONS
    for name in KHEPERA_LESSONS:
        path = lesson_path(name)
        lesson = parse_lesson(path.read_text(encoding="utf-8"), path.name, option_specs())
        assert lesson.name == name and lesson.steps and lesson.evaluation is not None


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("[[teach]]\ncompetence = \"A\"\nlevel = \"task\"\nteacher = \"nobody\"\n",
         r"mine.toml line 10: teach 1: field 'teacher': unknown teacher 'nobody'"),
        ("[[teach]]\ncompetence = \"S\"\nlevel = \"sequence\"\nactions = [\"fly\"]\n",
         r"line 10: teach 1: field 'actions': unknown action 'fly'"),
        ("[[teach]]\ncompetence = \"forward\"\nlevel = \"task\"\nteacher = \"deliver\"\n",
         r"line 8: teach 1: field 'competence': .*primitive name"),
        ("[[teach]]\ncompetence = \"A\"\nlevel = \"plan\"\nteacher = \"deliver\"\n",
         r"line 9: teach 1: field 'level': unknown level 'plan'"),
        ("[[teach]]\ncompetence = \"A\"\nlevel = \"task\"\nteacher = \"deliver\"\n"
         "options = { container = \"fridge\" }\n",
         r"line 11: teach 1: field 'container': must be one of basket, cupboard, got"),
        ("[[teach]]\ncompetence = \"A\"\nlevel = \"task\"\nteacher = \"deliver\"\n"
         "episodes = 0\n", r"line 11: teach 1: field 'episodes': must be between"),
        ("[[teach]]\ncompetence = \"A\"\nlevel = \"task\"\nteacher = \"deliver\"\ncolour = 1\n",
         r"line 11: teach 1: field 'colour': unknown field"),
        ("", r"missing required field 'teach'"),
        ("[[teach]]\ncompetence = \"A\"\nlevel = \"task\"\nteacher = \"deliver\"\n"
         "[evaluation]\ncriterion = \"tidy\"\n",
         r"line 12: evaluation: field 'criterion': unknown criterion 'tidy': valid criteria are"),
        ("teach = [\n", r"mine.toml: not valid TOML"),
    ],
)
def test_lesson_errors_name_the_line_and_the_field(body: str, message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        parse_lesson(HEADER + "\n" + body, "mine.toml", option_specs())


def test_a_wrong_robot_or_a_bad_inline_world_is_refused(store: EventStore,
                                                        tmp_path: Path) -> None:
    with pytest.raises(ValidationError, match="line 2: field 'robot'"):
        parse_lesson(HEADER.replace('"khepera"', '"robota"'), "x.toml", option_specs())
    path = tmp_path / "world.toml"
    path.write_text(HEADER.replace('world = "empty"\n', "") +
                    "[world]\narena = { width = -1.0, height = 5.0 }\n"
                    "robot = { x = 1.0, y = 1.0 }\n"
                    "[[teach]]\ncompetence = \"S\"\nlevel = \"sequence\"\n"
                    "actions = [\"forward\"]\n", encoding="utf-8")
    with pytest.raises(ValidationError, match=r"world.toml: \[world\]: .*arena.width"):
        khepera.run_lesson(store, path, None, None)
    assert store.list_sessions() == []


def test_a_user_lesson_runs_and_reports_the_effort(store: EventStore, tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(HEADER.replace('"empty"', '"light-room"') +
                    "[[teach]]\ncompetence = \"Back\"\nlevel = \"sequence\"\n"
                    "actions = [\"backward\", \"backward\"]\n\n"
                    "[[teach]]\ncompetence = \"Avoid\"\nlevel = \"task\"\n"
                    "teacher = \"avoid-obstacles\"\nepisodes = 4\nk = 1\n", encoding="utf-8")
    report = khepera.run_lesson(store, path, "mine-1", 9)
    assert report["session"] == "mine-1" and report["seed"] == 9
    assert report["effort"]["Back"] == {"moulding_steps": 2, "scaffolds": 0, "episodes": 1}
    assert report["effort"]["Avoid"]["episodes"] == 4
    assert report["totals"]["episodes"] == 5
    h = teaching_hierarchy(store, "mine-1")[1]
    assert h.tables["Avoid"].k == 1 and h.competences["Back"].steps == ("backward",) * 2


# ------------------------------------------------------------------------- determinism
def test_same_lesson_and_seed_give_identical_events_and_evaluation(tmp_path: Path) -> None:
    payloads, results = [], []
    for run in ("a", "b"):
        with EventStore.open(str(tmp_path / f"{run}.db")) as store:
            khepera.run_lesson(store, lesson_path("scared-of-light"), "s", None)
            payloads.append([(r.event_type, r.payload, r.tick) for r in store.read_raw("s")])
            results.append(khepera.evaluate(store, "s", None, 6, 11))
    assert payloads[0] == payloads[1] and len(payloads[0]) > 1000
    assert results[0] == results[1]


# -------------------------------------------------------------------------- acceptance
# Each lesson at teaching seeds 0, 1 and 2, evaluated with 50 trials at evaluation seed 100
# (benchmarks/khepera_seeds.py prints the whole table, teaching seeds 0-9 x 100-102).
TEACH_SEEDS = (0, 1, 2)
EVAL_SEED = 100
TRIALS = 50


@pytest.fixture(scope="module")
def at_seed(tmp_path_factory: pytest.TempPathFactory):
    """Teach a lesson at a seed once per module: (store, lesson report)."""
    db = tmp_path_factory.mktemp("acceptance") / "acceptance.db"
    with EventStore.open(str(db)) as store:
        reports: dict[tuple[str, int], dict] = {}

        def teach(name: str, seed: int) -> tuple[EventStore, dict]:
            if (name, seed) not in reports:
                reports[name, seed] = khepera.run_lesson(store, lesson_path(name),
                                                         f"{name}-{seed}", seed)
            return store, reports[name, seed]

        yield teach


def evaluated(store: EventStore, report: dict, criterion: str | None = None) -> dict:
    return khepera.evaluate(store, report["session"], None, TRIALS, EVAL_SEED, jobs=2,
                            criterion=criterion)


@pytest.mark.slow
@pytest.mark.parametrize("seed", TEACH_SEEDS)
@pytest.mark.parametrize("lesson", ["scared-of-light", "scared-of-light-flat"])
def test_scared_of_light_succeeds_without_collision_in_90_percent(at_seed, lesson: str,
                                                                   seed: int) -> None:
    store, report = at_seed(lesson, seed)
    result = evaluated(store, report)
    assert result["criterion"] == "scared-of-light" and result["trials"] == TRIALS
    assert result["success_rate"] >= 0.9, result["failures"]
    expected = {"AvoidAhead", "AvoidBehind", "Advance", "Retreat", "ScaredOfLight"} \
        if lesson == "scared-of-light" else {"ScaredOfLight"}
    assert set(report["budget"]) == expected and report["top"] == "ScaredOfLight"


@pytest.mark.slow
@pytest.mark.parametrize("seed", TEACH_SEEDS)
def test_tidy_up_puts_the_plastic_away_in_85_percent_within_the_paper_budget(
        at_seed, seed: int) -> None:
    store, report = at_seed("tidy-up", seed)
    assert report["budget_summary"]["steps"] == 7
    assert report["budget_summary"]["max_scaffolds_per_competence"] <= 3
    assert report["budget_summary"]["max_episodes_per_scaffold"] <= 15
    h = teaching_hierarchy(store, report["session"])[1]
    assert h.competences["TidyUp"].negatives[-1][1] == "GripperOpenArmUp"  # dropped object
    result = evaluated(store, report)
    assert result["criterion"] == "tidy-up" and result["success_rate"] >= 0.85, \
        result["failures"]


@pytest.mark.slow
@pytest.mark.parametrize("seed", TEACH_SEEDS)
def test_copper_extension_in_80_percent_and_tidy_up_still_in_85(at_seed, seed: int) -> None:
    store, report = at_seed("tidy-up-copper", seed)
    assert report["budget_summary"]["max_scaffolds_per_competence"] <= 3
    assert report["budget_summary"]["max_episodes_per_scaffold"] <= 15
    hierarchy = teaching_hierarchy(store, report["session"])[1]
    negatives = hierarchy.competences["TidyUp"].negatives
    cup_rows = [row for row, label in hierarchy.tables["TidyUp"].rows()
                if label == "MoveToCupDropObject"]
    bars_seen = STATE_FEATURES.index("bars_seen")
    assert cup_rows and all(row[bars_seen] > 0 for row in cup_rows)  # chosen by the camera
    assert ("MoveToCupDropObject", "MoveToBasketDropObject") in negatives
    assert ("MoveToBasketDropObject", "MoveToCupDropObject") in negatives
    both = evaluated(store, report)
    assert both["criterion"] == "tidy-up-copper" and both["success_rate"] >= 0.8, \
        both["failures"]
    alone = evaluated(store, report, criterion="tidy-up")
    assert alone["success_rate"] >= 0.85, alone["failures"]
