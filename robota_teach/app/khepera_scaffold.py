"""A scaffold change's event details from loose arguments, shared by the CLI and the console."""

from __future__ import annotations

import math
from typing import Any

from robota_teach.core.errors import ValidationError
from robota_teach.core.wording import one_of, unknown

LAMP_VALUES = ("on", "off")


def scaffold_changes() -> tuple[str, ...]:
    """The changes `scaffold` takes, as the command line spells them."""
    from robota_teach.app.live_khepera import SCAFFOLD_ALIASES

    return tuple(SCAFFOLD_ALIASES)


def scaffold_details(change: str, value: str | None, oid: str | None, material: str | None,
                     name: str | None, x: float | None, y: float | None,
                     heading_deg: float | None, barcode: str | None) -> dict[str, Any]:
    """The event details of a scaffold change, from the command-line arguments."""

    def need(option: str, given: object) -> Any:
        if given is None:
            raise ValidationError(f"scaffold {change} needs --{option}")
        return given

    if change == "lamp":
        if value not in LAMP_VALUES:
            raise ValidationError(f"scaffold lamp needs {one_of(LAMP_VALUES)}")
        return {"on": value == "on"}
    if value is not None:
        raise ValidationError(f"scaffold {change} takes no positional value ({value!r})")
    if change == "object-place":
        return {"id": need("id", oid), "material": need("material", material),
                "x": need("x", x), "y": need("y", y)}
    if change == "object-remove":
        return {"id": need("id", oid)}
    if change == "robot-move":
        return {"x": need("x", x), "y": need("y", y),
                "heading": math.radians(need("heading-deg", heading_deg))}
    if change == "container-place":
        details: dict[str, Any] = {"name": need("name", name), "x": need("x", x),
                                   "y": need("y", y)}
        if barcode is not None:
            try:
                details["barcode"] = [int(b) for b in barcode.split(",")]
            except ValueError:
                raise ValidationError(f"--barcode must be comma-separated integers, got "
                                      f"{barcode!r}") from None
        return details
    if change == "container-remove":
        return {"name": need("name", name)}
    raise ValidationError(unknown("scaffold change", change, scaffold_changes()))
