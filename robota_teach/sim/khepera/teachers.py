"""Scripted teachers that reproduce the paper's teaching (Saunders et al. 2006, section 5).

A teacher plays the human trainer: it scaffolds the world (moves the robot, switches the lamp,
places objects), presses start/stop learning, moulds the robot through actions and marks goals
and negative examples. It may read the ground truth (pose, lamp, objects) and the raw sensors to
decide what to do; the learner only ever sees the state vectors recorded in the events. The
strategies live in ``teachers_light``, ``teachers_tidy`` and ``teachers_tidy_up``; this module
names them for lessons.
"""

from __future__ import annotations

from typing import Any

from robota_teach.sim.khepera.teachers_base import Teacher, TeachingOps
from robota_teach.sim.khepera.teachers_light import teach_avoid, teach_scared_of_light
from robota_teach.sim.khepera.teachers_tidy import teach_deliver, teach_find_object
from robota_teach.sim.khepera.teachers_tidy_up import (
    teach_dropped_object,
    teach_ignore_container,
    teach_tidy_up,
)
from robota_teach.sim.khepera.world import CONTAINER_NAMES, MATERIALS

__all__ = ["TEACHERS", "Teacher", "TeachingOps", "option_specs"]

# ------------------------------------------------------------------------- registry
LAMP_CHOICES = ("random", "alternate", "on", "off")
TIDY_OPTIONS: dict[str, tuple[Any, ...] | type] = {
    "find": str, "ready": str, "grab": str, "recover": str, "deliver_plastic": str,
    "deliver_copper": str, "moulds": int, "demonstrations": int, "clear": bool,
    "find_cupboard": bool, "ignore_other": bool, "back_off": float,
    "copper_beside_basket": bool, "look_anywhere": bool, "look_turn": float}
TIDY_DEFAULTS = {"find": "FindObject", "ready": "GripperOpenArmDown", "grab": "Grab",
                 "recover": "GripperOpenArmUp", "deliver_plastic": "MoveToBasketDropObject",
                 "deliver_copper": "", "clear": True, "find_cupboard": False,
                 "ignore_other": False, "back_off": 0.0, "copper_beside_basket": False,
                 "look_anywhere": False, "look_turn": 0.0}

TEACHERS: dict[str, Teacher] = {
    t.name: t
    for t in (
        Teacher("avoid-obstacles", ("task",),
                {"lamp": LAMP_CHOICES, "direction": ("ahead", "behind"),
                 "other_side_share": float, "free_share": float},
                {"lamp": "off", "direction": "ahead", "other_side_share": 0.2,
                 "free_share": 0.2}, teach_avoid),
        Teacher("scared-of-light", ("behaviour",),
                {"lamp": LAMP_CHOICES, "advance": str, "retreat": str, "moulds": int,
                 "near_share": float, "open_floor": bool, "light_only": bool,
                 "demonstrations": int},
                {"lamp": "random", "advance": "", "retreat": "", "moulds": 25,
                 "near_share": 0.5, "open_floor": False,
                 "light_only": False, "demonstrations": 1000}, teach_scared_of_light),
        Teacher("find-object", ("task",),
                {"material": MATERIALS, "ready": str, "remove": str, "near_share": float,
                 "contact_share": float, "moulds": int, "demonstrations": int,
                 "scaffolds": int, "continuous": bool, "spots": ("random", "varied")},
                {"material": "plastic", "ready": "GripperOpenArmDown", "remove": "",
                 "near_share": 0.5, "contact_share": 0.0, "moulds": 300,
                 "demonstrations": 1000, "scaffolds": 3, "continuous": False,
                 "spots": "random"},
                teach_find_object),
        Teacher("deliver", ("task",),
                {"material": MATERIALS, "container": CONTAINER_NAMES, "moulds": int,
                 "demonstrations": int, "distractor_share": float, "scaffolds": (1, 2)},
                {"material": "plastic", "container": "basket", "moulds": 200,
                 "demonstrations": 1000, "distractor_share": 0.3, "scaffolds": 2},
                teach_deliver),
        Teacher("tidy-up", ("behaviour",), dict(TIDY_OPTIONS),
                {**TIDY_DEFAULTS, "moulds": 12, "demonstrations": 1000}, teach_tidy_up),
        Teacher("dropped-object", ("behaviour",),
                {"deliver": str, "recover": str},
                {"deliver": "MoveToBasketDropObject", "recover": "GripperOpenArmUp"},
                teach_dropped_object),
        Teacher("ignore-container", ("behaviour",),
                {"deliver_plastic": str, "deliver_copper": str},
                {"deliver_plastic": "MoveToBasketDropObject",
                 "deliver_copper": "MoveToCupDropObject"}, teach_ignore_container),
    )
}


def option_specs() -> dict[str, dict[str, tuple[Any, ...] | type]]:
    """Each teacher's options, for validating lesson files."""
    return {name: dict(t.options) for name, t in TEACHERS.items()}
