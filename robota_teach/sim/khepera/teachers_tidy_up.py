"""Scripted teachers of the Tidy Up behaviour and its negative examples (paper, figs. 5 and 6).

The behaviour chooses among the gripper sequences and the tasks. Before each choice the teacher
carries the robot to open floor facing away from the containers (``clear``), so the IR and
camera features are constant in the behaviour's memory and its choices rest on the gripper
(section 4.3 of the paper). The copper extension has the robot holding copper look round until its
camera shows the cupboard before it chooses to deliver, so the camera's view of the cupboard's
bar code is what selects MoveToCupDropObject, and adds the paper's two negative examples.

All the episodes of one call share one scaffold: the canisters are put back on the same spots
before every episode.
"""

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
    learner_choice,
    move_robot,
    random_pose,
)
from robota_teach.sim.khepera.teachers_tidy import (
    CANISTER_CLEARANCE,
    canister_gap,
    carry,
    face_container,
    facing,
    gripper_state,
    hidden_from,
    object_spot,
    place_object,
)
from robota_teach.sim.khepera.world import WorldObject

HOME = {"plastic": "basket", "copper": "cupboard"}


def tidy_choice(sim: KheperaSim, opt: dict[str, Any]) -> str:
    """The Tidy Up behaviour: which competence fits the gripper's state and what it holds."""
    arm_up, is_open, present = gripper_state(sim.state_vector())
    held = sim.carried_object()
    if held is not None and not is_open:
        return deliver_for(held.material, opt)
    if present and is_open and not arm_up:
        return str(opt["grab"])
    if is_open and not arm_up:
        return str(opt["find"])
    if is_open:
        return str(opt["ready"])
    return str(opt["recover"])


def deliver_for(material: str, opt: dict[str, Any]) -> str:
    return str(opt[f"deliver_{material}"] or opt["deliver_plastic"])


def clear_view(ops: TeachingOps, rng: np.random.Generator) -> None:
    """Placement: carry the robot (gripper as it is) to open floor, facing away from the
    containers, so its IR and camera read nothing."""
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


def sees(sim: KheperaSim, container: str) -> bool:
    """The camera shows bars, and (ground truth) the container is in its field of view."""
    return float(sim.state_vector()[4]) > 0 and facing(sim, container, B.CAMERA_FOV / 2)


def canisters(sim: KheperaSim, materials: tuple[str, ...]) -> list[WorldObject]:
    """The world's canisters of ``materials``; one of each missing material is made up."""
    objects = [o for o in sim.spec.objects if o.material in materials]
    for material in materials:
        if not any(o.material == material for o in objects):
            objects.append(WorldObject(f"{material}-1", material, 0.0, 0.0))
    return objects


def tidied(sim: KheperaSim, objects: list[WorldObject]) -> bool:
    inside = {o.id: c.name for c in sim.spec.containers for o in sim.objects_in(c.name)}
    return all(inside.get(o.id) == HOME[o.material] for o in objects)


def teach_tidy_up(ops: TeachingOps, label: str, level: str, episodes: int,
                  opt: dict[str, Any], rng: np.random.Generator) -> None:
    """Tidy Up (a behaviour): choose among the gripper sequences and the tasks by the state of
    the gripper and what it holds; each choice runs to its end. The canisters go back on the
    same spots before every episode (one scaffold). With ``find_cupboard`` the robot holding
    copper turns until its camera shows the cupboard, and only then is the copper delivery
    chosen (what the camera sees selects it, so the view is not cleared for that choice),
    backing off first from a container whose bar code is in view closer ahead than
    ``back_off`` cm; with ``look_anywhere`` a look-round starts from a pose in sight of the
    cupboard (a placement, see ``pose_in_sight_of``), so it is seen from many places, and
    with ``look_turn`` > 0 from a heading at most that many degrees short of it (see
    ``heading_short_of``); with ``copper_beside_basket`` the copper canister's spot is
    beside the basket; with ``ignore_other`` the first time it holds each material it is put
    in front of the other container, and the teacher rejects going there (the extension's
    two negative examples)."""
    materials = ("plastic", "copper") if opt["deliver_copper"] else ("plastic",)
    objects = canisters(ops.sim, materials)
    spots: list[tuple[float, float]] = []
    corrected: set[str] = set()
    for episode in range(episodes):
        practice = episode >= int(opt["demonstrations"])
        move_robot(ops, *random_pose(ops.sim, rng, 2.0))
        for n, obj in enumerate(objects):
            if len(spots) <= n:
                beside = obj.material == "copper" and opt["copper_beside_basket"]
                spots.append(spot_beside(ops.sim, rng, "basket") if beside
                             else object_spot(ops.sim, rng))
            place_object(ops, obj, spots[n], rng)
        ops.start(level, label)
        looking = False  # looking round for the cupboard
        for _ in range(int(opt["moulds"])):
            if tidied(ops.sim, objects):
                break
            held = ops.sim.carried_object()
            if opt["ignore_other"] and held is not None and held.material not in corrected \
                    and not gripper_state(ops.sim.state_vector())[1]:
                corrected.add(held.material)
                ignore_other(ops, label, held.material, opt, rng)
                continue
            choice = tidy_choice(ops.sim, opt)
            by_camera = camera_selects(held, choice, opt)
            if by_camera:
                choice = look_for_cupboard(ops, opt, rng, looking)
            elif opt["clear"] and choice != opt["grab"]:
                clear_view(ops, rng)
            looking = by_camera and choice == "turn_left"
            if backs_off(ops.sim, held, choice, opt):
                choice = "backward"  # close up the two bar codes look alike: back off first
            act(ops, label, choice, practice)
        ops.stop()


def camera_selects(held: WorldObject | None, choice: str, opt: dict[str, Any]) -> bool:
    """Whether ``choice`` is the copper delivery that the camera's view of the cupboard
    selects (``find_cupboard``): the view is then what the choice is recorded with."""
    return held is not None and held.material == "copper" and bool(opt["find_cupboard"]) \
        and choice == deliver_for("copper", opt)


def look_for_cupboard(ops: TeachingOps, opt: dict[str, Any], rng: np.random.Generator,
                      looking: bool) -> str:
    """The copper delivery once the camera shows the cupboard, else a turn to look round.
    With ``look_anywhere`` a new look-round starts from a pose in sight of the cupboard,
    with ``look_turn`` facing just right of it."""
    if not looking and opt["look_anywhere"] and not sees(ops.sim, "cupboard"):
        x, y, heading = pose_in_sight_of(ops.sim, rng, "cupboard")
        if opt["look_turn"] > 0:
            heading = heading_short_of(ops.sim, x, y, "cupboard", float(opt["look_turn"]), rng)
        move_robot(ops, x, y, heading)
    return deliver_for("copper", opt) if sees(ops.sim, "cupboard") else "turn_left"


def heading_short_of(sim: KheperaSim, x: float, y: float, container: str, degrees: float,
                     rng: np.random.Generator) -> float:
    """A heading from (x, y) with ``container`` just left of the camera's field of view, up
    to ``degrees`` beyond its edge: a short turn left brings it into view.

    A look-round from any heading moulds up to 72 turns for its one delivery, and TidyUp's
    memory then holds many times more turn rows than delivery rows; a view of the cupboard
    the delivery rows do not cover finds a turn row nearest, and the robot turns on."""
    c = next(c for c in sim.spec.containers if c.name == container)
    beyond = B.CAMERA_FOV / 2 + math.radians(float(rng.uniform(0.0, degrees)))
    return _wrap(math.atan2(c.y - y, c.x - x) - beyond)


SIGHT_CM = (10.0, 35.0)  # from the robot's centre to the container's, for pose_in_sight_of


def pose_in_sight_of(sim: KheperaSim, rng: np.random.Generator, container: str
                     ) -> tuple[float, float, float]:
    """A free robot pose, any heading, SIGHT_CM from ``container`` with nothing between: a
    look round from there brings the container into view. Any free pose if none turns up."""
    c = next(c for c in sim.spec.containers if c.name == container)
    for _ in range(200):
        x, y, heading = random_pose(sim, rng, 2.0)
        if SIGHT_CM[0] <= math.hypot(c.x - x, c.y - y) <= SIGHT_CM[1] and \
                hidden_from(sim.spec, x, y, container) is None:
            return x, y, heading
    return random_pose(sim, rng, 2.0)


def backs_off(sim: KheperaSim, held: WorldObject | None, choice: str,
              opt: dict[str, Any]) -> bool:
    """Holding copper, about to look round or deliver, with a container's bar code in view and
    its rim closer ahead than ``back_off`` cm."""
    return held is not None and held.material == "copper" and \
        choice in ("turn_left", deliver_for("copper", opt)) and \
        container_ahead(sim, float(opt["back_off"])) and float(sim.state_vector()[4]) > 0


BESIDE_GAP_CM = 4.5  # between the rims of a canister placed beside a container
AHEAD = math.radians(60)  # a container counts as ahead within this of the heading


def spot_beside(sim: KheperaSim, rng: np.random.Generator, container: str
                ) -> tuple[float, float]:
    """A canister spot BESIDE_GAP_CM from ``container``'s rim, clear of everything else by
    CANISTER_CLEARANCE: picking the canister up there leaves the robot against the container.
    Any free spot if none turns up."""
    c = next(c for c in sim.spec.containers if c.name == container)
    reach = B.CONTAINER_RADIUS + B.OBJECT_RADIUS + BESIDE_GAP_CM
    for _ in range(500):
        angle = float(rng.uniform(-math.pi, math.pi))
        x, y = c.x + reach * math.cos(angle), c.y + reach * math.sin(angle)
        if canister_gap(sim.spec, x, y) >= CANISTER_CLEARANCE:
            return round(x, 3), round(y, 3)
    return object_spot(sim, rng)


def container_ahead(sim: KheperaSim, gap_cm: float) -> bool:
    """Ground truth: a container's rim less than ``gap_cm`` from the robot's, within AHEAD of
    the heading."""
    pose = sim.pose
    return any(math.hypot(c.x - pose.x, c.y - pose.y) - B.CONTAINER_RADIUS - B.ROBOT_RADIUS
               < gap_cm and facing(sim, c.name, AHEAD) for c in sim.spec.containers)


def ignore_other(ops: TeachingOps, label: str, material: str, opt: dict[str, Any],
                 rng: np.random.Generator) -> None:
    """A negative example of the extension: in front of the other container, holding
    ``material``, going to that container is wrong; the right delivery is done instead."""
    other = "cupboard" if material == "plastic" else "basket"
    right = deliver_for(material, opt)
    wrong_default = deliver_for("copper" if material == "plastic" else "plastic", opt)
    face_container(ops, other, rng)
    wrong = learner_choice(ops, label) or wrong_default
    ops.negative(wrong if wrong != right else wrong_default, right)


def teach_dropped_object(ops: TeachingOps, label: str, level: str, episodes: int,
                         opt: dict[str, Any], rng: np.random.Generator) -> None:
    """The paper's negative example: the canister is taken out of the gripper while the robot
    carries it; in that state the teacher rejects what the robot would do and moulds the
    recovery sequence instead (GripperOpenArmUp)."""
    spot: tuple[float, float] | None = None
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
        spot = spot or object_spot(ops.sim, rng)
        place_object(ops, held, spot, rng)


def teach_ignore_container(ops: TeachingOps, label: str, level: str, episodes: int,
                           opt: dict[str, Any], rng: np.random.Generator) -> None:
    """The extension's two negative examples as episodes of their own: holding plastic in
    front of the cupboard, do not go to the cupboard; holding copper in front of the basket,
    do not go to the basket."""
    for episode in range(episodes):
        material = ("plastic", "copper")[episode % 2]
        carry(ops, material, rng)
        ops.start(level, label)
        ignore_other(ops, label, material, opt, rng)
        ops.stop()
