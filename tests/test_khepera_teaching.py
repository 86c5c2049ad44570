"""The Khepera teaching model: the hierarchy fold, action selection, negatives, scaffolding."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from robota_teach.app import khepera
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.competences import GOAL_LABEL, PRIMITIVES, STATE_FEATURES
from robota_teach.core.khepera.events import (
    CompetenceExecuted,
    GoalMarked,
    LearningStarted,
    LearningStopped,
    MemoryKSet,
    NegativeExampleMarked,
    PrimitiveMoulded,
    ScaffoldChanged,
)
from robota_teach.core.khepera.hierarchy import Hierarchy, apply, rebuild
from robota_teach.core.khepera.selection import execute
from robota_teach.sim import khepera as sim
from robota_teach.sim.khepera import Container, Pose, WorldSpec, dump_world_toml, load_world
from robota_teach.storage.store import EventStore

ZERO = (0.0,) * len(STATE_FEATURES)
ONE = (1.0,) * len(STATE_FEATURES)


def state(**values: float) -> tuple[float, ...]:
    vector = dict.fromkeys(STATE_FEATURES, 0.0) | values
    return tuple(vector[name] for name in STATE_FEATURES)


def demo_events() -> list[Any]:
    """A sequence, a task using it (with a goal), a behaviour using the task and a primitive."""
    return [
        LearningStarted("sequence", "Grab"),
        PrimitiveMoulded("lower_arm", False, ZERO, ("lower_arm",)),
        PrimitiveMoulded("close_gripper", False, ZERO, ("close_gripper",)),
        LearningStopped("Grab"),
        ScaffoldChanged("lamp_switched", {"on": True}),
        LearningStarted("task", "Fetch"),
        PrimitiveMoulded("Grab", False, ZERO, ("lower_arm", "close_gripper")),
        GoalMarked(ONE),
        LearningStopped("Fetch"),
        LearningStarted("behaviour", "Main"),
        PrimitiveMoulded("Fetch", False, ZERO, ()),
        PrimitiveMoulded("forward", False, ONE, ("forward",)),
        LearningStopped("Main"),
    ]


class FakeSim:
    """A duck-typed simulator: closing the gripper turns every feature to 1."""

    def __init__(self) -> None:
        self.state = list(ZERO)
        self.steps: list[str] = []

    def state_vector(self) -> list[float]:
        return self.state

    def step(self, primitive: str, continuous: bool = False) -> tuple[list[float], dict]:
        self.steps.append(primitive)
        if primitive == "close_gripper":
            self.state = list(ONE)
        return self.state, {"collided": False}


def test_core_names_match_the_simulator() -> None:
    assert PRIMITIVES == sim.PRIMITIVES
    assert STATE_FEATURES == sim.STATE_FEATURES


def test_rebuild_equals_folding_one_by_one_at_every_split() -> None:
    events = demo_events()
    whole = rebuild(events).summary()
    for split in range(len(events) + 1):
        state_: Hierarchy | None = rebuild(events[:split]) if split else None
        for event in events[split:]:
            state_ = apply(state_, event)
        assert state_ is not None and state_.summary() == whole


def test_hierarchy_records_levels_steps_goals_and_effort() -> None:
    h = rebuild(demo_events())
    assert h.competences["Grab"].steps == ("lower_arm", "close_gripper")
    assert h.competences["Fetch"].goals == 1 and len(h.tables["Fetch"]) == 2
    assert h.tables["Fetch"].labels == ["Grab", GOAL_LABEL]
    assert h.top == "Main" and h.competences["Main"].uses == {"Fetch"}
    assert h.effort["Fetch"].to_dict() == {"moulding_steps": 1, "scaffolds": 1, "episodes": 1}
    assert "Fetch" in h.actions() and set(PRIMITIVES) <= set(h.actions())


def test_free_flow_execution_goes_down_the_hierarchy() -> None:
    h = rebuild(demo_events())
    fake = FakeSim()
    trace = execute(h, fake, "Main", max_steps=5)
    assert [s.chain for s in trace.steps[:3]] == [
        ("Main", "Fetch", "Grab", "lower_arm"),
        ("Main", "Fetch", "Grab", "close_gripper"),
        ("Main", "forward"),
    ]
    assert trace.reason == "steps" and len(trace.steps) == 5  # a behaviour never ends
    task = execute(h, FakeSim(), "Fetch", max_steps=50)
    assert task.reason == "goal" and task.primitives == ("lower_arm", "close_gripper")


def test_a_task_already_at_its_goal_hands_over_to_the_next_choice() -> None:
    events = demo_events()
    fake = FakeSim()
    fake.state = list(ONE)  # Fetch's nearest record is its goal: it has nothing to do
    events[-3] = PrimitiveMoulded("Fetch", False, ONE, ())
    events[-2] = PrimitiveMoulded("backward", False, ZERO, ("backward",))
    trace = execute(rebuild(events), fake, "Main", max_steps=3)
    assert trace.primitives == ("backward",) * 3


def test_a_task_that_never_reaches_its_goal_is_capped_and_reported() -> None:
    events = [LearningStarted("task", "Spin"), PrimitiveMoulded("turn_left", False, ZERO, ()),
              GoalMarked(ONE), LearningStopped("Spin")]
    trace = execute(rebuild(events), FakeSim(), "Spin", max_steps=100, task_step_cap=10)
    assert len(trace.steps) == 10 and trace.capped_tasks == 1


@pytest.mark.parametrize(
    ("events", "message"),
    [
        ([PrimitiveMoulded("forward", False, ZERO)], "not learning"),
        ([LearningStarted("task", "T"), PrimitiveMoulded("fly", False, ZERO)], "unknown action"),
        ([LearningStarted("sequence", "S"), GoalMarked(ZERO)], "only a task has goals"),
        ([LearningStarted("task", "T"), LearningStarted("task", "U")], "already learning"),
        ([LearningStarted("task", "forward")], "primitive name"),
        ([LearningStarted("plan", "P")], "unknown level"),
        ([LearningStarted("task", "T"), PrimitiveMoulded("T", False, ZERO)], "unknown action .T."),
        ([LearningStarted("task", "T"), LearningStopped("T")], "no examples"),
        ([LearningStarted("task", "T"), PrimitiveMoulded("forward", False, (1.0,))], "features"),
        ([*demo_events()[:4], LearningStarted("task", "Grab")], "cannot be extended"),
    ],
)
def test_the_fold_refuses_events_that_make_no_sense(events: list[Any], message: str) -> None:
    with pytest.raises(ValidationError, match=message):
        rebuild(events)


def test_a_cycle_through_an_extended_competence_is_refused() -> None:
    events = [*demo_events(), LearningStarted("task", "Fetch")]
    with pytest.raises(ValidationError, match="cannot use itself"):
        rebuild([*events, PrimitiveMoulded("Main", False, ZERO)])


def test_a_negative_example_is_a_correcting_row_and_is_remembered() -> None:
    carrying = state(arm_up=1.0, object_in_gripper=1.0, resistivity=0.9)
    dropped = state(arm_up=1.0)
    events = [
        *demo_events()[:4],
        LearningStarted("behaviour", "Tidy"),
        PrimitiveMoulded("forward", False, carrying, ()),
        NegativeExampleMarked(dropped, "forward", "Grab", False, ()),
        LearningStopped("Tidy"),
    ]
    h = rebuild(events)
    assert h.competences["Tidy"].negatives == [("forward", "Grab")]
    assert h.tables["Tidy"].rows()[-1] == (dropped, "Grab")
    assert h.choose("Tidy", list(dropped)) == "Grab"
    assert h.choose("Tidy", list(carrying)) == "forward"
    with pytest.raises(ValidationError, match="must correct"):
        rebuild([*events[:-1], NegativeExampleMarked(dropped, "Grab", "Grab")])


def test_memory_k_override_rebuilds_the_table_and_is_used() -> None:
    events = [*demo_events(), MemoryKSet("Main", 1)]
    h = rebuild(events)
    assert h.tables["Main"].k == 1 and h.k_of == {"Main": 1}
    assert h.tables["Main"].rows() == rebuild(demo_events()).tables["Main"].rows()
    with pytest.raises(ValidationError, match="k must be"):
        rebuild([*demo_events(), MemoryKSet("Main", 0)])


def test_intermediate_mode_executions_are_not_training_records() -> None:
    events = demo_events()
    events.insert(8, CompetenceExecuted("Grab", False, ZERO, ("lower_arm", "close_gripper")))
    assert rebuild(events).summary()["competences"] == rebuild(demo_events()).summary()[
        "competences"]


# ------------------------------------------------------------------- with the simulator
def containers_world(tmp_path: Path) -> str:
    """A 100 x 80 arena holding only the two bar-coded containers."""
    containers = (Container("basket", 15.0, 65.0, (1, 1, 1, 1)),
                  Container("cupboard", 85.0, 15.0, (3, 1, 3)))
    spec = WorldSpec(100.0, 80.0, Pose(50.0, 40.0, 0.0), containers=containers)
    path = tmp_path / "containers.toml"
    path.write_text(dump_world_toml(spec), encoding="utf-8")
    return str(path)


def teach_turning(store: EventStore, session: str, poses: list[tuple[float, float, float]]
                  ) -> None:
    """A 'LookAround' task: from each pose, turn left three times, then the goal."""
    for x, y, heading in poses:
        khepera.scaffold(store, session, "robot-move", {"x": x, "y": y, "heading": heading})
        khepera.learn_start(store, session, "task", "LookAround")
        khepera.mould(store, session, "turn_left", times=3)
        khepera.goal(store, session)
        khepera.learn_stop(store, session)


def weights(store: EventStore, session: str, label: str) -> dict[str, float]:
    h = rebuild(store.read_stream(session))
    return dict(zip(STATE_FEATURES, h.tables[label].feature_weights().tolist(), strict=True))


def test_scaffolding_shows_in_the_weights(store: EventStore, tmp_path: Path) -> None:
    """Removing the containers makes the bar features constant: their gain drops to 0."""
    rng = np.random.default_rng(7)
    poses = [(float(rng.uniform(30, 70)), float(rng.uniform(25, 55)),
              float(rng.uniform(-np.pi, np.pi))) for _ in range(12)]
    world = containers_world(tmp_path)
    khepera.new_session(store, "cluttered", 1, world)
    teach_turning(store, "cluttered", poses)
    khepera.new_session(store, "scaffolded", 1, world)
    for name in ("basket", "cupboard"):
        khepera.scaffold(store, "scaffolded", "container-remove", {"name": name})
    teach_turning(store, "scaffolded", poses)
    before, after = weights(store, "cluttered", "LookAround"), weights(store, "scaffolded",
                                                                        "LookAround")
    bars = ("bars_seen", "bar_size", "bar_std")
    assert all(before[f] > 0 for f in bars)
    assert all(after[f] == 0.0 for f in bars)
    assert rebuild(store.read_stream("scaffolded")).effort["LookAround"].scaffolds == 14


def test_each_command_resumes_the_world_where_it_was(store: EventStore) -> None:
    khepera.new_session(store, "s", 3, "obstacle-room")
    one_by_one = [khepera.mould(store, "s", "forward") for _ in range(3)]
    khepera.new_session(store, "t", 3, "obstacle-room")
    at_once = khepera.mould(store, "t", "forward", times=3)
    assert (one_by_one[-1]["state"], one_by_one[-1]["tick"]) == (at_once["state"],
                                                                 at_once["tick"])
    s, t = khepera.open_session(store, "s").sim.pose, khepera.open_session(store, "t").sim.pose
    assert s == t
    start = load_world("obstacle-room").robot
    assert np.hypot(s.x - start.x, s.y - start.y) > 2.5  # three 1 cm steps, a little noise


def test_bad_input_leaves_the_store_unchanged(store: EventStore, tmp_path: Path) -> None:
    khepera.new_session(store, "s", 1, "empty")
    store.create_session("doll", "robota", 0)
    khepera.learn_start(store, "s", "task", "T")
    before = store.event_counts()
    with pytest.raises(ValidationError, match="unknown action 'fly'.*forward"):
        khepera.mould(store, "s", "fly")
    with pytest.raises(ValidationError, match="robota session"):
        khepera.mould(store, "doll", "forward")
    with pytest.raises(ValidationError, match="unknown level"):
        khepera.learn_start(store, "s", "plan", "X")
    with pytest.raises(ValidationError, match="must correct"):
        khepera.negative(store, "s", "forward", "forward")
    with pytest.raises(ValidationError, match="outside the arena|overlaps"):
        khepera.scaffold(store, "s", "robot-move", {"x": -5.0, "y": 10.0, "heading": 0.0})
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nrobot = "khepera"\ndescription = "d"\nworld = "empty"\n'
                   'seed = 1\n\n[[teach]]\ncompetence = "A"\nlevel = "task"\n'
                   'teacher = "nobody"\n', encoding="utf-8")
    with pytest.raises(ValidationError, match=r"bad.toml line 10: teach 1: field 'teacher'"):
        khepera.run_lesson(store, bad, None, None)
    assert store.event_counts() == before


def test_a_checkpoint_continues_the_fold_exactly() -> None:
    events = [*demo_events(), MemoryKSet("Main", 1)]
    for split in range(len(events) + 1):
        restored = Hierarchy.from_state(rebuild(events[:split]).to_state())
        for event in events[split:]:
            restored.apply(event)
        assert restored.to_state() == rebuild(events).to_state()


def find_object_lesson(folder: Path, options: str) -> Path:
    """The tidy-up room teaching only GripperOpenArmDown and 4 FindObject episodes with
    ``options`` (besides copper removed and one scaffold)."""
    tidy = (Path(khepera.__file__).parents[1] / "lessons" / "khepera-tidy-up.toml").read_text()
    head = tidy[:tidy.index("[[teach]]")].replace('seed = 3', 'seed = 4')
    lesson = folder / "find.toml"
    lesson.write_text(head + f'''[[teach]]
competence = "GripperOpenArmDown"
level = "sequence"
actions = ["open_gripper", "lower_arm"]

[[teach]]
competence = "FindObject"
level = "task"
teacher = "find-object"
episodes = 4
options = {{ remove = "copper", scaffolds = 1, {options} }}
''')
    return lesson


def test_find_object_episodes_can_start_touching_a_container(store: EventStore,
                                                             tmp_path: Path) -> None:
    """``contact_share = 1``: every FindObject episode starts 0.2-1.5 cm from a container's rim,
    facing it (where a search begins after a delivery)."""
    lesson = find_object_lesson(tmp_path, "near_share = 0.0, contact_share = 1.0, moulds = 5")
    session = khepera.run_lesson(store, lesson, None, None)["session"]
    events = [s.event for s in store.read_stream(session)]
    containers = [(c["x"], c["y"]) for c in events[0].settings["world"]["containers"]]
    starts = [next(m for m in reversed(events[:i]) if isinstance(m, ScaffoldChanged)
                   and m.change == "robot_moved")
              for i, e in enumerate(events)
              if isinstance(e, LearningStarted) and e.label == "FindObject"]
    assert len(starts) == 4
    for moved in starts:
        x, y, heading = moved.details["x"], moved.details["y"], moved.details["heading"]
        cx, cy = min(containers, key=lambda c: (c[0] - x) ** 2 + (c[1] - y) ** 2)
        gap = np.hypot(cx - x, cy - y) - sim.body.CONTAINER_RADIUS - sim.body.ROBOT_RADIUS
        assert 0.2 <= gap <= 1.5 + 1e-6
        facing = np.arctan2(cy - y, cx - x) - heading
        assert abs((facing + np.pi) % (2 * np.pi) - np.pi) <= 0.3 + 1e-6


def test_find_object_can_mould_continuous_steps(store: EventStore, tmp_path: Path) -> None:
    """``continuous = true``: every FindObject mould is a continuous step (for a task that will
    run continuously); the default moulds discrete ones."""
    def moulds(options: str, name: str) -> list[PrimitiveMoulded]:
        lesson = find_object_lesson(tmp_path, options)
        session = khepera.run_lesson(store, lesson, name, None)["session"]
        label = None
        found = []
        for e in (s.event for s in store.read_stream(session)):
            if isinstance(e, LearningStarted):
                label = e.label
            elif isinstance(e, PrimitiveMoulded) and label == "FindObject":
                found.append(e)
        return found

    continuous = moulds("near_share = 0.0, moulds = 20, continuous = true", "continuous")
    discrete = moulds("near_share = 0.0, moulds = 20", "discrete")
    assert continuous and all(m.continuous for m in continuous)
    assert discrete and not any(m.continuous for m in discrete)
