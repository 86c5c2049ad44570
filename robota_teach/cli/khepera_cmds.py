"""Khepera teaching verbs: mould, learn start|stop, goal, negative, scaffold.

Each command parses its arguments, calls one function of ``robota_teach.app.khepera`` (which
checks the session is a khepera one and the action is known) and prints the outcome.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer

from robota_teach.app.khepera_scaffold import scaffold_details
from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, print_json
from robota_teach.cli.render import changes_text, pose_text, say, stored_text
from robota_teach.core.errors import ValidationError

SessionArg = Annotated[str, typer.Argument(help="A khepera teaching session.")]


def register(app: typer.Typer) -> None:
    app.command("mould")(mould)
    app.command("learn")(learn)
    app.command("goal")(goal)
    app.command("negative")(negative)
    app.command("scaffold")(scaffold)


def _app() -> Any:
    from robota_teach.app import khepera

    return khepera


def _report(result: dict[str, Any], as_json: bool, what: str) -> None:
    """What the act did: the events stored, the pose, the features that changed, warnings."""
    if as_json:
        print_json(result)
        return
    learning = result.get("learning")
    where = f"learning {learning!r} ({result.get('level')})" if learning else "not learning"
    say(f"{what}: {stored_text(result)} in {result['session']!r}; {where}; "
        f"tick {result['tick']}.")
    say(f"  pose: {pose_text(result['pose'])}")
    say(f"  changed: {changes_text(result['changed'])}")
    for warning in result["warnings"]:
        say(f"  warning: {warning}")


def mould(
    ctx: typer.Context,
    session: SessionArg,
    action: Annotated[str, typer.Argument(help="A primitive or a learned competence.")],
    times: Annotated[int, typer.Option("--times", min=1, max=1000,
                                       help="Repeat the action (1 to 1000 times).")] = 1,
    continuous: Annotated[bool, typer.Option("--continuous", help="Do not stop after it.")]
    = False,
    as_json: JsonFlag = False,
) -> None:
    """Move the robot through ACTION (recorded as a moulding step while learning)."""
    result = _app().mould(get_store(ctx), session, action, times, continuous)
    _report(result, as_json, f"mould {action}")


def learn(
    ctx: typer.Context,
    session: SessionArg,
    what: Annotated[str, typer.Argument(help="start or stop.")],
    level: Annotated[str | None, typer.Option("--level", help="sequence, task or behaviour.")]
    = None,
    label: Annotated[str | None, typer.Option("--label", help="Name of the competence.")] = None,
    k: Annotated[int | None, typer.Option("--k", min=1, max=50,
                                          help="Override the memory table's k rule.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """Start learning a competence (new, or more episodes of an existing one), or stop."""
    khepera = _app()
    store = get_store(ctx)
    if what == "start":
        if level is None or label is None:
            raise ValidationError("learn start needs --level and --label")
        result = khepera.learn_start(store, session, level, label, k)
    elif what == "stop":
        if level is not None or label is not None or k is not None:
            raise ValidationError("learn stop takes no --level or --label")
        result = khepera.learn_stop(store, session)
    else:
        raise ValidationError(f"learn expects 'start' or 'stop', got {what!r}")
    _report(result, as_json, f"learn {what}")


def goal(ctx: typer.Context, session: SessionArg, as_json: JsonFlag = False) -> None:
    """Mark the current state as a goal of the task being learned."""
    _report(_app().goal(get_store(ctx), session), as_json, "goal")


def negative(
    ctx: typer.Context,
    session: SessionArg,
    rejected: Annotated[str, typer.Argument(help="The action that is wrong here.")],
    action: Annotated[str, typer.Argument(help="What the robot should do instead.")],
    as_json: JsonFlag = False,
) -> None:
    """Negative example: in the current state REJECTED is wrong, do ACTION instead."""
    _report(_app().negative(get_store(ctx), session, rejected, action), as_json, "negative")


def scaffold(
    ctx: typer.Context,
    session: SessionArg,
    change: Annotated[str, typer.Argument(
        help="object-place, object-remove, lamp, robot-move, container-place, container-remove")],
    value: Annotated[str | None, typer.Argument(help="lamp: on or off.")] = None,
    id: Annotated[str | None, typer.Option("--id", help="Object id.")] = None,
    material: Annotated[str | None, typer.Option("--material", help="plastic or copper.")]
    = None,
    name: Annotated[str | None, typer.Option("--name", help="Container: basket or cupboard.")]
    = None,
    x: Annotated[float | None, typer.Option("--x", help="x in cm.")] = None,
    y: Annotated[float | None, typer.Option("--y", help="y in cm.")] = None,
    heading_deg: Annotated[float | None, typer.Option("--heading-deg", help="Robot heading.")]
    = None,
    barcode: Annotated[str | None, typer.Option("--barcode", help="Bar widths, e.g. 3,1,3.")]
    = None,
    as_json: JsonFlag = False,
) -> None:
    """Change the environment around the robot (every change is recorded)."""
    details = scaffold_details(change, value, id, material, name, x, y, heading_deg, barcode)
    _report(_app().scaffold(get_store(ctx), session, change, details), as_json,
            f"scaffold {change}")


