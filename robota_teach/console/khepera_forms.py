"""The scaffold menu's forms: what each change asks for, and the event details it makes."""

from __future__ import annotations

import math
from typing import Any

from robota_teach.console.teaching import KheperaTeaching

SCAFFOLDS = [
    ("object-place", "place an object"),
    ("object-remove", "remove an object"),
    ("lamp-on", "switch the lamp on"),
    ("lamp-off", "switch the lamp off"),
    ("robot-move", "move the robot"),
    ("container-place", "place a container"),
    ("container-remove", "remove a container"),
]


def scaffold_fields(change: str | None, teaching: KheperaTeaching
                    ) -> list[tuple[str, str, str]] | None:
    """The form of a scaffold change, prefilled from the world as it is."""
    pose = teaching.sim.pose
    spec = teaching.sim.spec
    ahead_x = pose.x + 8.0 * math.cos(pose.heading)
    ahead_y = pose.y + 8.0 * math.sin(pose.heading)
    if change == "object-place":
        return [("id", "object id", f"obj-{len(spec.objects) + 1}"),
                ("material", "material (plastic or copper)", "plastic"),
                ("x", "x (cm)", f"{ahead_x:.1f}"), ("y", "y (cm)", f"{ahead_y:.1f}")]
    if change == "object-remove":
        return [("id", "object id", spec.objects[0].id if spec.objects else "")]
    if change == "robot-move":
        return [("x", "x (cm)", f"{pose.x:.1f}"), ("y", "y (cm)", f"{pose.y:.1f}"),
                ("heading_deg", "heading (degrees)", f"{math.degrees(pose.heading):.0f}")]
    if change == "container-place":
        return [("name", "name (basket or cupboard)", "basket"),
                ("x", "x (cm)", f"{ahead_x:.1f}"), ("y", "y (cm)", f"{ahead_y:.1f}"),
                ("barcode", "bar widths, e.g. 3,1,3 (empty: the default)", "")]
    if change == "container-remove":
        return [("name", "container name",
                 spec.containers[0].name if spec.containers else "basket")]
    return None


def scaffold_details(change: str, answer: dict[str, str]) -> dict[str, Any]:
    """Event details from a scaffold form, built by the very function ``scaffold`` uses."""
    from robota_teach.app.khepera_scaffold import scaffold_details as from_arguments
    from robota_teach.core.errors import ValidationError

    def number(key: str) -> float | None:
        if key not in answer:
            return None
        try:
            return float(answer[key])
        except ValueError:
            raise ValidationError(f"{key} must be a number, got {answer[key]!r}") from None

    return from_arguments(change, None, answer.get("id"), answer.get("material"),
                          answer.get("name"), number("x"), number("y"), number("heading_deg"),
                          answer.get("barcode") or None)
