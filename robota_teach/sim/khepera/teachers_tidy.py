"""Scripted teachers of Tidy Up and its copper extension (paper, figures 5 and 6)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robota_teach.core.errors import ValidationError
from robota_teach.sim.khepera import body as B
from robota_teach.sim.khepera.sim import KheperaSim
from robota_teach.sim.khepera.teachers_base import (
    TeachingOps,
    act,
    gap_to_things,
    learner_choice,
    move_robot,
    random_pose,
)
from robota_teach.sim.khepera.world import WorldSpec


# ---------------------------------------------------------------------------- Tidy Up
def gripper_state(st: Any) -> tuple[bool, bool, bool]:
    """(arm up, gripper open, object present) from a state vector."""
    return st[7] > 0.5, st[8] > 0.5, st[9] > 0.5


def find_policy(st: Any) -> str:
    """Wander with the gripper lowered: turn away from what is close ahead or at the side
    (always left when it is dead ahead), turn towards a faint IR blob ahead that shows no bar
    code (a canister, not a container), else drive forward."""
    force, angle = st[0], st[1]
    if (force > 600 and abs(angle) < 2.3) or (force > 200 and 1.0 <= abs(angle) < 2.3):
        return "turn_right" if angle > 0.8 else "turn_left"
    if 25 < force < 250 and 0.1 < abs(angle) < 1.0 and st[4] == 0:
        return "turn_left" if angle > 0 else "turn_right"
    return "forward"


def facing(sim: KheperaSim, container: str, half_angle: float = math.radians(15)) -> bool:
    """Ground truth: the container's centre lies within ``half_angle`` of the heading."""
    pose = sim.pose
    for c in sim.spec.containers:
        if c.name == container:
            bearing = math.atan2(c.y - pose.y, c.x - pose.x) - pose.heading
            return abs((bearing + math.pi) % (2 * math.pi) - math.pi) < half_angle
    return False


DROP_SAFETY = 1.5  # cm: the teacher lets go this far inside the rim, so a learner that lets go
# a little early still hits the container


def in_drop_zone(sim: KheperaSim, container: str) -> bool:
    """Ground truth: an object let go now would fall well into ``container``."""
    for c in sim.spec.containers:
        if c.name == container:
            held = sim.carried_object()
            if held is None:
                return False
            reach = B.CONTAINER_RADIUS + B.DROP_MARGIN - DROP_SAFETY
            return math.hypot(held.x - c.x, held.y - c.y) <= reach
    return False


def hidden_behind(sim: KheperaSim, container: str) -> str | None:
    """Ground truth: the container that hides ``container`` from the robot, if one does."""
    pose, spec = sim.pose, sim.spec
    target = next((c for c in spec.containers if c.name == container), None)
    if target is None:
        return None
    dx, dy = target.x - pose.x, target.y - pose.y
    dist = math.hypot(dx, dy) or 1.0
    for c in spec.containers:
        if c.name == container:
            continue
        along = ((c.x - pose.x) * dx + (c.y - pose.y) * dy) / dist
        off = abs((c.x - pose.x) * dy - (c.y - pose.y) * dx) / dist
        if 0 < along < dist and off < B.CONTAINER_RADIUS:
            return c.name
    return None


def deliver_policy(sim: KheperaSim, st: Any, container: str) -> str:
    """Carrying: turn until the container is ahead (the teacher knows which bars are whose;
    the learner must tell them apart by their statistics), drive to it, let go over it."""
    force, angle = st[0], st[1]
    if in_drop_zone(sim, container):
        return "open_gripper"
    if st[4] > 0 and facing(sim, container):  # its bar code ahead, seen by the camera
        return "forward"
    occluder = hidden_behind(sim, container)
    if occluder is not None and st[4] > 0 and facing(sim, occluder) and force < 250:
        return "forward"  # hidden: drive towards what hides it, to get round it
    if force > 600 and abs(angle) < 1.2:
        return "turn_left"
    return "turn_left"


def ensure_ready(ops: TeachingOps, ready: str) -> None:
    """Intermediate mode: lower the arm and open the gripper before searching."""
    arm_up, is_open, _ = gripper_state(ops.sim.state_vector())
    if arm_up or not is_open:
        ops.execute(ready)


def floor_object(sim: KheperaSim, material: str) -> Any:
    return next((o for o in sim.floor_objects() if o.material == material), None)


def place_in_front(ops: TeachingOps, obj: Any, rng: np.random.Generator) -> None:
    """Scaffold: put a canister somewhere ahead of the robot, at reach of its IR."""
    pose = ops.sim.pose
    for _ in range(50):
        ahead = float(rng.uniform(9.0, 18.0))
        side = float(rng.uniform(-3.0, 3.0))
        x = pose.x + ahead * math.cos(pose.heading) - side * math.sin(pose.heading)
        y = pose.y + ahead * math.sin(pose.heading) + side * math.cos(pose.heading)
        spec = ops.sim.spec
        others = tuple(o for o in spec.objects if o.id != obj.id)
        probe = WorldSpec(spec.width, spec.height, spec.robot, None, False, spec.obstacles,
                          others, spec.containers)
        if gap_to_things(probe, x, y) > B.OBJECT_RADIUS + 2.0 - B.ROBOT_RADIUS:
            ops.scaffold("object_placed", id=obj.id, material=obj.material, x=round(x, 3),
                         y=round(y, 3))
            return


def remove_material(ops: TeachingOps, material: str) -> None:
    """Scaffold: take the objects of ``material`` away (they are extraneous to this lesson)."""
    for obj in list(ops.sim.spec.objects):
        if obj.material == material:
            ops.scaffold("object_removed", id=obj.id)


def teach_find_object(ops: TeachingOps, label: str, level: str, episodes: int,
                      opt: dict[str, Any], rng: np.random.Generator) -> None:
    """FindObject (a task): with the gripper lowered and open, wander and home in on a canister
    until it sits between the fingers; that state is the goal."""
    if opt["remove"]:
        remove_material(ops, str(opt["remove"]))
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        obj = floor_object(ops.sim, str(opt["material"]))
        if obj is None:
            raise ValidationError(f"find-object: no {opt['material']} object on the floor")
        move_robot(ops, *random_pose(ops.sim, rng, 2.0))
        if rng.random() < opt["near_share"]:
            place_in_front(ops, obj, rng)
        ensure_ready(ops, str(opt["ready"]))
        ops.start(level, label)
        for _ in range(int(opt["moulds"])):
            if gripper_state(ops.sim.state_vector())[2]:
                ops.goal()
                break
            act(ops, label, find_policy(ops.sim.state_vector()), practice)
        ops.stop()


def carry(ops: TeachingOps, material: str, rng: np.random.Generator) -> None:
    """Scaffold: robot somewhere free, holding a canister of ``material`` with the arm up."""
    move_robot(ops, *random_pose(ops.sim, rng, 2.0))
    held = ops.sim.carried_object()
    if held is None or held.material != material:
        obj = next((o for o in ops.sim.spec.objects if o.material == material), None)
        oid = obj.id if obj is not None else f"{material}-taught"
        if held is not None:
            ops.scaffold("object_removed", id=held.id)
        ops.scaffold("object_placed", id=oid, material=material, in_gripper=True)
    if not gripper_state(ops.sim.state_vector())[0]:
        ops.execute("raise_arm")


def teach_deliver(ops: TeachingOps, label: str, level: str, episodes: int,
                  opt: dict[str, Any], rng: np.random.Generator) -> None:
    """MoveTo<Container>DropObject (a task): holding a canister, find the container by its bar
    code, drive to it and open the gripper over it; empty-handed is the goal."""
    container = str(opt["container"])
    others = [c.name for c in ops.sim.spec.containers if c.name != container]
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        carry(ops, str(opt["material"]), rng)
        if others and rng.random() < opt["distractor_share"]:
            face_container(ops, others[0], rng, 12.0, 30.0)  # the other one in view first
        ops.start(level, label)
        for _ in range(int(opt["moulds"])):
            if not gripper_state(ops.sim.state_vector())[2]:
                break
            st = ops.sim.state_vector()
            act(ops, label, deliver_policy(ops.sim, st, container), practice)
        ops.goal()
        ops.stop()


def tidy_choice(sim: KheperaSim, opt: dict[str, Any]) -> str:
    """The Tidy Up behaviour: which competence fits the gripper's state and what it holds."""
    arm_up, is_open, present = gripper_state(sim.state_vector())
    held = sim.carried_object()
    if held is not None and not is_open:
        return str(opt[f"deliver_{held.material}"] or opt["deliver_plastic"])
    if present and is_open and not arm_up:
        return str(opt["grab"])
    if is_open and not arm_up:
        return str(opt["find"])
    if is_open:
        return str(opt["ready"])
    return str(opt["recover"])


def object_spot(sim: KheperaSim, rng: np.random.Generator) -> tuple[float, float]:
    """A free place for a canister on the floor, clear of things and of the robot."""
    pose = sim.pose
    for _ in range(500):
        x, y, _ = random_pose(sim, rng, 4.0)
        if math.hypot(x - pose.x, y - pose.y) > B.ROBOT_RADIUS + B.OBJECT_RADIUS + 4.0:
            return round(x, 3), round(y, 3)
    raise ValidationError("teacher: found no free place for a canister")


def scatter(ops: TeachingOps, rng: np.random.Generator, materials: tuple[str, ...]) -> None:
    """Scaffold: every object of ``materials`` back on the floor somewhere free."""
    for obj in ops.sim.spec.objects:
        if obj.material in materials:
            ops.scaffold("object_removed", id=obj.id)
            x, y = object_spot(ops.sim, rng)
            ops.scaffold("object_placed", id=obj.id, material=obj.material, x=x, y=y)


def clear_view(ops: TeachingOps, rng: np.random.Generator) -> None:
    """Scaffold: carry the robot (gripper as it is) to open floor, facing away from the
    containers, so its IR and camera read nothing: those features stay constant in the
    behaviour's memory and get no weight (paper, section 4.3)."""
    spec = ops.sim.spec
    for _ in range(300):
        try:
            x, y, h = random_pose(ops.sim, rng, B.IR_RANGE + 0.5)
        except ValidationError:
            return
        if all(abs(_wrap(math.atan2(c.y - y, c.x - x) - h)) > math.radians(60)
               for c in spec.containers):
            move_robot(ops, x, y, h)
            return


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def teach_tidy_up(ops: TeachingOps, label: str, level: str, episodes: int,
                  opt: dict[str, Any], rng: np.random.Generator) -> None:
    """Tidy Up (a behaviour): choose among the gripper sequences and the tasks by the state of
    the gripper and the resistivity of what it holds; each choice runs to its end. With
    ``clear`` the teacher moves the robot to open floor before each choice except Grab."""
    materials = ("plastic", "copper") if opt["deliver_copper"] else ("plastic",)
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        scatter(ops, rng, materials)
        move_robot(ops, *random_pose(ops.sim, rng, 2.0))
        ops.start(level, label)
        for _ in range(int(opt["moulds"])):
            choice = tidy_choice(ops.sim, opt)
            if opt["clear"] and choice != opt["grab"]:
                clear_view(ops, rng)
            act(ops, label, choice, practice)
        ops.stop()


def teach_dropped_object(ops: TeachingOps, label: str, level: str, episodes: int,
                         opt: dict[str, Any], rng: np.random.Generator) -> None:
    """The paper's negative example: the canister is taken out of the gripper while the robot
    carries it; in that state the teacher rejects what the robot would do and moulds the
    recovery sequence instead (GripperOpenArmUp)."""
    for _ in range(episodes):
        carry(ops, "plastic", rng)
        held = ops.sim.carried_object()
        assert held is not None
        ops.scaffold("object_removed", id=held.id)
        ops.start(level, label)
        wrong = learner_choice(ops, label) or str(opt["deliver"])
        if wrong == opt["recover"]:
            wrong = str(opt["deliver"])
        ops.negative(wrong, str(opt["recover"]))
        ops.stop()
        x, y = object_spot(ops.sim, rng)
        ops.scaffold("object_placed", id=held.id, material=held.material, x=x, y=y)


def teach_ignore_container(ops: TeachingOps, label: str, level: str, episodes: int,
                           opt: dict[str, Any], rng: np.random.Generator) -> None:
    """The extension's two negative examples: holding plastic in front of the cupboard, do not
    go to the cupboard; holding copper in front of the basket, do not go to the basket."""
    pairs = (("plastic", "cupboard", opt["deliver_copper"], opt["deliver_plastic"]),
             ("copper", "basket", opt["deliver_plastic"], opt["deliver_copper"]))
    for episode in range(episodes):
        material, other, wrong, right = pairs[episode % 2]
        carry(ops, material, rng)
        face_container(ops, other, rng)
        ops.start(level, label)
        ops.negative(str(wrong), str(right))
        ops.stop()


def face_container(ops: TeachingOps, name: str, rng: np.random.Generator,
                   near: float = 20.0, far: float = 30.0) -> None:
    """Scaffold: put the robot ``near``-``far`` cm from a container, facing it."""
    c = next(c for c in ops.sim.spec.containers if c.name == name)
    for _ in range(200):
        angle = float(rng.uniform(-math.pi, math.pi))
        dist = float(rng.uniform(near, far))
        x, y = c.x + dist * math.cos(angle), c.y + dist * math.sin(angle)
        if 0 < x < ops.sim.spec.width and 0 < y < ops.sim.spec.height and \
                gap_to_things(ops.sim.spec, x, y) > 1.0:
            move_robot(ops, x, y, math.atan2(c.y - y, c.x - x))
            return
    raise ValidationError(f"teacher: no free place facing the {name}")


