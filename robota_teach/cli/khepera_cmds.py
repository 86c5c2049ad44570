"""Khepera teaching verbs: mould, learn start|stop, goal, negative, scaffold.

Each command parses its arguments, calls one function of ``robota_teach.app.khepera`` (which
checks the session is a khepera one and the action is known) and prints the outcome.
"""

from __future__ import annotations

from typing import Annotated, Any

import typer

from robota_teach.app.khepera_scaffold import LAMP_VALUES, scaffold_changes, scaffold_details
from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, print_json
from robota_teach.cli.render import changes_text, pose_text, say, stored_text
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.competences import PRIMITIVES
from robota_teach.core.khepera.events import LEVELS
from robota_teach.core.wording import one_of

SessionArg = Annotated[str, typer.Argument(help="A Khepera teaching session.")]
LEARN_STEPS = ("start", "stop")
ACTION_HELP = f"a primitive ({one_of(PRIMITIVES)}) or a competence the session has learned."


def materials() -> tuple[str, ...]:
    from robota_teach.sim.khepera.world import MATERIALS

    return MATERIALS


def container_names() -> tuple[str, ...]:
    from robota_teach.sim.khepera.world import CONTAINER_NAMES

    return CONTAINER_NAMES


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
    action: Annotated[str, typer.Argument(help=f"The action: {ACTION_HELP}")],
    times: Annotated[int, typer.Option("--times", min=1, max=1000,
                                       help="Repeat the action this many times.")] = 1,
    continuous: Annotated[bool, typer.Option(
        "--continuous", help="Run a competence without stopping after each primitive.")]
    = False,
    as_json: JsonFlag = False,
) -> None:
    """Move the robot through ACTION (recorded as a moulding step while learning).

    Example: robota-teach mould k1 forward --times 3
    """
    result = _app().mould(get_store(ctx), session, action, times, continuous)
    _report(result, as_json, f"mould {action}")


def learn(
    ctx: typer.Context,
    session: SessionArg,
    what: Annotated[str, typer.Argument(metavar="START|STOP", help=f"{one_of(LEARN_STEPS)}.")],
    level: Annotated[str | None, typer.Option(
        "--level", help=f"With start: {one_of(LEVELS)}.")] = None,
    label: Annotated[str | None, typer.Option(
        "--label", help="With start: the competence's name (an existing one gets more "
                        "episodes).")] = None,
    k: Annotated[int | None, typer.Option("--k", min=1, max=50,
                                          help="With start: k of the memory table, instead of "
                                               "its k rule.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """Start learning a competence (new, or more episodes of an existing one), or stop.

    Example: robota-teach learn k1 start --level task --label Avoid (and later: robota-teach
    learn k1 stop)
    """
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
    """Mark the current state as a goal of the task being learned.

    Example: robota-teach goal k1
    """
    _report(_app().goal(get_store(ctx), session), as_json, "goal")


def negative(
    ctx: typer.Context,
    session: SessionArg,
    rejected: Annotated[str, typer.Argument(
        help="The action that is wrong here: a primitive or a learned competence.")],
    action: Annotated[str, typer.Argument(help=f"What the robot should do instead: {ACTION_HELP}")],
    as_json: JsonFlag = False,
) -> None:
    """Negative example: in the current state REJECTED is wrong, do ACTION instead.

    Example: robota-teach negative k1 forward turn_left
    """
    _report(_app().negative(get_store(ctx), session, rejected, action), as_json, "negative")


def scaffold(
    ctx: typer.Context,
    session: SessionArg,
    change: Annotated[str, typer.Argument(help=f"{one_of(scaffold_changes())}.")],
    value: Annotated[str | None, typer.Argument(
        metavar="ON|OFF", help=f"For lamp: {one_of(LAMP_VALUES)}.")] = None,
    id: Annotated[str | None, typer.Option(
        "--id", help="For object-place and object-remove: the object's id.")] = None,
    material: Annotated[str | None, typer.Option(
        "--material", help=f"For object-place: {one_of(materials())}.")] = None,
    name: Annotated[str | None, typer.Option(
        "--name", help=f"For container-place and container-remove: {one_of(container_names())}."
    )] = None,
    x: Annotated[float | None, typer.Option("--x", metavar="CM",
                                            help="x position, in cm.")] = None,
    y: Annotated[float | None, typer.Option("--y", metavar="CM",
                                            help="y position, in cm.")] = None,
    heading_deg: Annotated[float | None, typer.Option(
        "--heading-deg", metavar="DEGREES",
        help="For robot-move: the heading in degrees (0 along +x, 90 along +y).")] = None,
    barcode: Annotated[str | None, typer.Option(
        "--barcode", metavar="WIDTHS",
        help="For container-place: bar widths, e.g. 3,1,3 (default: the container's own).")]
    = None,
    as_json: JsonFlag = False,
) -> None:
    """Change the environment around the robot (every change is recorded).

    Object-place and robot-move need --x and --y (robot-move also --heading-deg), object-place
    --id and --material, container-place --name, --x and --y.

    Example: robota-teach scaffold k1 object-place --id can1 --material plastic --x 60 --y 30
    (or: robota-teach scaffold k1 lamp on)
    """
    details = scaffold_details(change, value, id, material, name, x, y, heading_deg, barcode)
    _report(_app().scaffold(get_store(ctx), session, change, details), as_json,
            f"scaffold {change}")
