"""The teaching budget in the paper's terms, counted from hand-made event lists."""

from __future__ import annotations

from robota_teach.core.khepera.budget import (
    CAP_FACTOR,
    budget_summary,
    task_caps,
    teaching_budget,
)
from robota_teach.core.khepera.events import (
    CompetenceExecuted,
    GoalMarked,
    LearningStarted,
    LearningStopped,
    NegativeExampleMarked,
    PrimitiveMoulded,
    ScaffoldChanged,
)

STATE = (0.0,) * 11


def robot_to(x: float) -> ScaffoldChanged:
    return ScaffoldChanged("robot_moved", {"x": x, "y": 5.0, "heading": 0.0})


def canister_at(x: float) -> ScaffoldChanged:
    return ScaffoldChanged("object_placed", {"id": "p1", "material": "plastic", "x": x, "y": 9.0})


def episode(label: str, moulds: int, goal: bool = True, level: str = "task") -> list:
    events: list = [LearningStarted(level, label)]
    events += [PrimitiveMoulded("forward", False, STATE, ("forward",))] * moulds
    if goal:
        events.append(GoalMarked(STATE))
    return events + [LearningStopped(label)]


def test_moving_the_robot_is_a_placement_and_a_new_set_up_is_a_scaffold() -> None:
    events = [canister_at(10.0)]
    for x in (1.0, 2.0, 3.0):  # three episodes, the robot put elsewhere each time
        events += [robot_to(x), *episode("Find", 2)]
    events += [canister_at(20.0), robot_to(4.0), *episode("Find", 3)]
    budget = teaching_budget(events)["Find"]
    assert budget.episodes == 4 and budget.moulds == 9 and budget.placements == 4
    assert budget.scaffolds == 2 and budget.max_episodes_per_scaffold == 3
    assert budget.to_dict()["episodes_per_scaffold"] == [3, 1]


def test_setting_the_same_environment_up_again_is_the_same_scaffold() -> None:
    events = []
    for _ in range(4):  # the canister put back on its spot before every episode
        events += [canister_at(10.0), *episode("Tidy", 1, goal=False, level="behaviour")]
    assert teaching_budget(events)["Tidy"].scaffolds == 1


def test_a_change_during_an_episode_makes_that_episode_a_scaffold_of_its_own() -> None:
    dropped = [canister_at(10.0), LearningStarted("behaviour", "Tidy"),
               ScaffoldChanged("object_removed", {"id": "p1"}),
               NegativeExampleMarked(STATE, "Deliver", "Recover", False, ("open_gripper",)),
               LearningStopped("Tidy")]
    events = [canister_at(10.0), *episode("Tidy", 2, goal=False, level="behaviour"), *dropped,
              *dropped]
    budget = teaching_budget(events)["Tidy"]
    assert budget.scaffolds == 2 and sorted(budget.per_scaffold.values()) == [1, 2]
    assert budget.moulds == 4  # two moulds and two negative examples


def test_the_lamp_is_a_scaffold() -> None:
    events = []
    for on in (True, False, True, False):
        events += [ScaffoldChanged("lamp_switched", {"on": on}),
                   *episode("Light", 1, goal=False, level="behaviour")]
    assert sorted(teaching_budget(events)["Light"].per_scaffold.values()) == [2, 2]


def test_the_summary_gives_the_papers_figures() -> None:
    events = [canister_at(10.0), *episode("Grab", 2, goal=False, level="sequence"),
              *episode("Find", 4), *episode("Find", 1), canister_at(5.0), *episode("Find", 1)]
    summary = budget_summary(teaching_budget(events))
    assert summary == {"competences": 2, "max_scaffolds_per_competence": 2,
                       "max_episodes_per_scaffold": 2, "moulds": 8, "episodes": 4}


def test_a_task_may_run_twice_as_long_as_its_longest_goal_episode() -> None:
    practice = [LearningStarted("task", "Find"),
                CompetenceExecuted("Find", False, STATE, ("forward",) * 200),  # robot acts
                PrimitiveMoulded("turn_left", False, STATE, ("turn_left",)),
                GoalMarked(STATE), LearningStopped("Find")]
    events = [*episode("Find", 30), *practice, *episode("Find", 500, goal=False),
              *episode("Wander", 400, goal=False, level="behaviour")]
    budget = teaching_budget(events)
    assert budget["Find"].longest_goal_episode == 201  # the goal-less 500 do not count
    assert task_caps(budget, 150) == {"Find": CAP_FACTOR * 201}
    assert task_caps(teaching_budget(episode("Short", 3)), 150) == {"Short": 150}


def test_continuous_moulds_count_for_the_cap_by_their_time() -> None:
    """A continuous primitive lasts a third of a discrete one: a task moulded continuously gets
    the cap of the discrete task that takes the robot as long (evaluation scales it back)."""
    continuous = [LearningStarted("task", "Find"),
                  *[PrimitiveMoulded("forward", True, STATE, ("forward",))] * 300,
                  CompetenceExecuted("Find", True, STATE, ("forward",) * 100),
                  GoalMarked(STATE), LearningStopped("Find")]
    budget = teaching_budget(continuous)
    assert budget["Find"].longest_goal_episode == 134  # ceil(400 / 3)
    assert budget["Find"].moulds == 300
    assert task_caps(budget, 150) == {"Find": CAP_FACTOR * 134}
