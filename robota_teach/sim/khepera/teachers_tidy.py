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
    move_robot,
    random_pose,
)


# ---------------------------------------------------------------------------- Tidy Up
def gripper_state(st: Any) -> tuple[bool, bool, bool]:
    """(arm up, gripper open, object present) from a state vector."""
    return st[7] > 0.5, st[8] > 0.5, st[9] > 0.5


HOMING_REACH = 8.0  # cm from the rim: a canister the IR can see, which the teacher homes in on
HOMING_FIELD = math.radians(80)  # ... if it lies within this of the heading
ALIGNED_CM = 0.6  # lateral offset the teacher accepts before driving on (the fingers take 1 cm)
SAME_SIDE = 0.5  # rad: homing only where the IR vector points near the canister (it dominates)


def find_action(sim: KheperaSim) -> str:
    """FindObject with the gripper lowered: home in on a canister the robot senses, else wander.

    Homing uses what the teacher sees (the canister's true bearing, only while the IR senses
    something): with two things in view the IR vector points between them, and a rule on it
    alone turns back and forth between the two. Wandering uses the IR alone: turn left from
    what is close ahead or at the side, else drive forward.
    """
    st = sim.state_vector()
    force, angle = float(st[0]), float(st[1])
    target = canister_in_reach(sim) if force > 25 else None
    if target is not None and abs(target[1] - angle) < SAME_SIDE:
        distance, bearing = target
        lateral = (distance + B.ROBOT_RADIUS + B.OBJECT_RADIUS) * math.sin(bearing)
        if abs(lateral) > ALIGNED_CM:
            return "turn_left" if bearing > 0 else "turn_right"
        return "forward"
    if (force > 600 and abs(angle) < 2.3) or (force > 300 and 1.0 <= abs(angle) < 2.3):
        return "turn_left"
    return "forward"


def canister_in_reach(sim: KheperaSim) -> tuple[float, float] | None:
    """Ground truth: (gap in cm, bearing) of the nearest floor canister the teacher would home
    in on, or None."""
    pose = sim.pose
    best = None
    for o in sim.floor_objects():
        gap = math.hypot(o.x - pose.x, o.y - pose.y) - B.ROBOT_RADIUS - B.OBJECT_RADIUS
        bearing = math.atan2(o.y - pose.y, o.x - pose.x) - pose.heading
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        if gap < HOMING_REACH and abs(bearing) < HOMING_FIELD and (best is None or gap < best[0]):
            best = (gap, bearing)
    return best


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
    return hidden_from(sim.spec, sim.pose.x, sim.pose.y, container)


def hidden_from(spec: Any, x: float, y: float, container: str) -> str | None:
    """Ground truth: the container that hides ``container`` from a robot at (x, y), if any."""
    target = next((c for c in spec.containers if c.name == container), None)
    if target is None:
        return None
    dx, dy = target.x - x, target.y - y
    dist = math.hypot(dx, dy) or 1.0
    for c in spec.containers:
        if c.name == container:
            continue
        along = ((c.x - x) * dx + (c.y - y) * dy) / dist
        off = abs((c.x - x) * dy - (c.y - y) * dx) / dist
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


ROBOT_CLEARANCE = 4.0  # cm from a new canister spot's rim to the robot's


def clear_of_robot(sim: KheperaSim, x: float, y: float) -> bool:
    """Whether a canister centred at (x, y) lies ROBOT_CLEARANCE clear of the robot."""
    pose = sim.pose
    return math.hypot(x - pose.x, y - pose.y) > B.ROBOT_RADIUS + B.OBJECT_RADIUS + ROBOT_CLEARANCE


def object_spot(sim: KheperaSim, rng: np.random.Generator) -> tuple[float, float]:
    """A free place for a canister on the floor, clear of things and of the robot."""
    for _ in range(500):
        x, y, _ = random_pose(sim, rng, 4.0)
        if clear_of_robot(sim, x, y):
            return round(x, 3), round(y, 3)
    raise ValidationError("teacher: found no free place for a canister")


SPOT_KINDS = ("open", "wall", "corner")
"""With ``spots = "varied"`` the scaffolds' canister spots, in turn: on open floor, by a wall,
in a corner (the places a search meets, chosen by the teacher rather than left to chance)."""
OPEN_FLOOR_CM = 14.0  # open floor: every wall farther than this from the canister's centre
BY_WALL_CM = 9.0  # by a wall: one wall nearer than this, the others farther than OPEN_FLOOR_CM
CORNER_CM = 10.0  # in a corner: two walls nearer than this
CANISTER_CLEARANCE = 4.0  # cm from the canister's rim to anything, as in the evaluation worlds


def spot_of_kind(sim: KheperaSim, rng: np.random.Generator, kind: str) -> tuple[float, float]:
    """A free place for a canister of ``kind`` (see SPOT_KINDS), clear of things by
    CANISTER_CLEARANCE and of the robot; any free place if none turns up."""
    spec = sim.spec
    edge = B.OBJECT_RADIUS + CANISTER_CLEARANCE
    for _ in range(5000):
        x = float(rng.uniform(edge, spec.width - edge))
        y = float(rng.uniform(edge, spec.height - edge))
        if canister_gap(spec, x, y) < CANISTER_CLEARANCE or not clear_of_robot(sim, x, y):
            continue
        if _is_kind(kind, sorted((x, y, spec.width - x, spec.height - y))):
            return round(x, 3), round(y, 3)
    return object_spot(sim, rng)


def canister_gap(spec: Any, x: float, y: float) -> float:
    """Free distance (cm) from the rim of a canister centred at (x, y) to the nearest wall or
    thing."""
    return gap_to_things(spec, x, y) + B.ROBOT_RADIUS - B.OBJECT_RADIUS


def _is_kind(kind: str, walls: list[float]) -> bool:
    """Whether a canister whose distances to the four walls are ``walls`` (ascending) lies in a
    place of ``kind``."""
    if kind == "open":
        return walls[0] > OPEN_FLOOR_CM
    if kind == "wall":
        return walls[0] < BY_WALL_CM and walls[1] > OPEN_FLOOR_CM
    return walls[1] < CORNER_CM


def place_object(ops: TeachingOps, obj: Any, spot: tuple[float, float],
                 rng: np.random.Generator) -> None:
    """Scaffold: the canister on the floor at ``spot`` (moving the robot off it if need be)."""
    for _ in range(100):
        pose = ops.sim.pose
        if math.hypot(spot[0] - pose.x, spot[1] - pose.y) >= \
                B.ROBOT_RADIUS + B.OBJECT_RADIUS + 0.5:
            break
        move_robot(ops, *random_pose(ops.sim, rng, 2.0))
    ops.scaffold("object_placed", id=obj.id, material=obj.material, x=spot[0], y=spot[1])


def face_object(ops: TeachingOps, obj: Any, rng: np.random.Generator) -> bool:
    """Placement: the robot 9-18 cm from the canister, roughly facing it (not a scaffold)."""
    for _ in range(100):
        angle = float(rng.uniform(-math.pi, math.pi))
        dist = float(rng.uniform(9.0, 18.0))
        x, y = obj.x + dist * math.cos(angle), obj.y + dist * math.sin(angle)
        if 0 < x < ops.sim.spec.width and 0 < y < ops.sim.spec.height and \
                gap_to_things(ops.sim.spec, x, y) > 0.5:
            heading = math.atan2(obj.y - y, obj.x - x) + float(rng.uniform(-0.3, 0.3))
            move_robot(ops, x, y, heading)
            return True
    return False


CONTACT_GAP = (0.2, 1.5)  # cm between the rims when the robot starts touching a container


def place_for_search(ops: TeachingOps, obj: Any, opt: dict[str, Any],
                     rng: np.random.Generator) -> None:
    """Placement for one FindObject episode: facing the canister (``near_share`` of them),
    touching a container (``contact_share``), else anywhere free."""
    draw = rng.random()
    if draw < opt["near_share"] and face_object(ops, obj, rng):
        return
    if opt["near_share"] <= draw < opt["near_share"] + opt["contact_share"] and \
            touch_container(ops, rng):
        return
    move_robot(ops, *random_pose(ops.sim, rng, 2.0))


def touch_container(ops: TeachingOps, rng: np.random.Generator) -> bool:
    """Placement: the robot nearly touching a container, facing it (not a scaffold).

    A search begins where a delivery left the robot, against the container. There the IR reads
    as much as a canister between the fingers does, and a FindObject never shown that place
    may take it for its goal."""
    containers = ops.sim.spec.containers
    if not containers:
        return False
    c = containers[int(rng.integers(len(containers)))]
    for _ in range(100):
        angle = float(rng.uniform(-math.pi, math.pi))
        dist = B.CONTAINER_RADIUS + B.ROBOT_RADIUS + float(rng.uniform(*CONTACT_GAP))
        x, y = c.x + dist * math.cos(angle), c.y + dist * math.sin(angle)
        if gap_to_things(ops.sim.spec, x, y) >= CONTACT_GAP[0] and \
                min(x, y, ops.sim.spec.width - x, ops.sim.spec.height - y) > B.ROBOT_RADIUS + 2:
            heading = math.atan2(c.y - y, c.x - x) + float(rng.uniform(-0.3, 0.3))
            move_robot(ops, x, y, heading)
            return True
    return False


def remove_material(ops: TeachingOps, material: str) -> None:
    """Scaffold: take the objects of ``material`` away (they are extraneous to this lesson)."""
    for obj in list(ops.sim.spec.objects):
        if obj.material == material:
            ops.scaffold("object_removed", id=obj.id)


def scaffold_of(episode: int, episodes: int, scaffolds: int) -> int:
    """Which of ``scaffolds`` consecutive set-ups an episode is taught in (equal shares)."""
    per = -(-episodes // max(1, scaffolds))
    return episode // per


def teach_find_object(ops: TeachingOps, label: str, level: str, episodes: int,
                      opt: dict[str, Any], rng: np.random.Generator) -> None:
    """FindObject (a task): with the gripper lowered and open, wander and home in on a canister
    until it sits between the fingers; that state is the goal.

    The episodes are taught in ``scaffolds`` set-ups, each with the canister at one new spot
    (anywhere free, or with ``spots = "varied"`` in turn on open floor, by a wall, in a corner);
    within one, only the robot is put somewhere else between episodes (facing the canister in
    ``near_share`` of them, touching a container in ``contact_share``). ``continuous`` moulds
    continuous steps, as continuous execution will run them."""
    if opt["remove"]:
        remove_material(ops, str(opt["remove"]))
    current = -1
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        obj = next((o for o in ops.sim.spec.objects if o.material == opt["material"]), None)
        if obj is None:
            raise ValidationError(f"find-object: no {opt['material']} object in the world")
        if scaffold_of(episode, episodes, int(opt["scaffolds"])) != current:
            current = scaffold_of(episode, episodes, int(opt["scaffolds"]))
            spot = object_spot(ops.sim, rng) if opt["spots"] == "random" else \
                spot_of_kind(ops.sim, rng, SPOT_KINDS[current % len(SPOT_KINDS)])
            place_object(ops, obj, spot, rng)
            obj = floor_object(ops.sim, str(opt["material"]))
        place_for_search(ops, obj, opt, rng)
        ensure_ready(ops, str(opt["ready"]))
        ops.start(level, label)
        for _ in range(int(opt["moulds"])):
            if gripper_state(ops.sim.state_vector())[2]:
                ops.goal()
                break
            act(ops, label, find_action(ops.sim), practice, bool(opt["continuous"]))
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
    code, drive to it and open the gripper over it; empty-handed is the goal.

    With ``scaffolds`` = 2 the first half of the episodes is taught with the other containers
    taken away (only the right bar code is ever in view), the second half with them back, the
    robot then sometimes starting in front of the other one (``distractor_share``)."""
    container = str(opt["container"])
    others = [c for c in ops.sim.spec.containers if c.name != container]
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        alone = int(opt["scaffolds"]) > 1 and scaffold_of(episode, episodes, 2) == 0
        present = {c.name for c in ops.sim.spec.containers}
        for other in others:
            if alone and other.name in present:
                ops.scaffold("container_removed", name=other.name)
            elif not alone and other.name not in present:
                ops.scaffold("container_placed", name=other.name, x=other.x, y=other.y,
                             barcode=list(other.barcode))
        carry(ops, str(opt["material"]), rng)
        if others and not alone and rng.random() < opt["distractor_share"]:
            face_container(ops, others[0].name, rng, 12.0, 30.0)  # the other one in view
        ops.start(level, label)
        for _ in range(int(opt["moulds"])):
            if not gripper_state(ops.sim.state_vector())[2]:
                break
            st = ops.sim.state_vector()
            act(ops, label, deliver_policy(ops.sim, st, container), practice)
        ops.goal()
        ops.stop()


def face_container(ops: TeachingOps, name: str, rng: np.random.Generator,
                   near: float = 20.0, far: float = 30.0) -> None:
    """Placement: the robot ``near``-``far`` cm from a container, facing it."""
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
