"""Robota teaching verbs (press, touch, show, tilt, record, wait) and ``drama`` network commands.

Each command parses its arguments, calls one function of ``robota_teach.app.robota`` (which
checks the session is a robota one and the key, switch or movement is valid) and prints what
the doll's detectors saw and what it did.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from robota_teach.app import drama_memory
from robota_teach.cli.context import get_store
from robota_teach.cli.framework import (
    IncludeRetractedFlag,
    JsonFlag,
    console,
    new_typer,
    print_json,
)
from robota_teach.cli.render import say, stored_text, timeline_text
from robota_teach.core.errors import ValidationError
from robota_teach.core.robota.units import MODALITIES, MOVES, POSTURES, SWITCHES
from robota_teach.core.wording import count, one_of

SessionArg = Annotated[str, typer.Argument(help="A Robota teaching session.")]
ModalityArg = Annotated[str, typer.Argument(metavar="MODALITY", help=f"{one_of(MODALITIES)}.")]

drama_app = new_typer("Show, diff, erase, export and load a Robota or wheeled session's DRAMA "
                      "network.\n\n"
                      "Example: robota-teach drama show d1 --plot heatmap.png")


def register(app: typer.Typer) -> None:
    for name, command in (("press", press), ("touch", touch), ("show", show), ("tilt", tilt),
                          ("record", record), ("wait", wait)):
        app.command(name)(command)
    app.add_typer(drama_app, name="drama")


def _app() -> Any:
    from robota_teach.app import robota

    return robota


def _report(result: dict[str, Any], as_json: bool, what: str) -> None:
    """What the act did: the events stored, then what the doll saw and did, in tick order."""
    if as_json:
        print_json(result)
        return
    say(f"{what}: {stored_text(result)} in {result['session']!r}; now at tick "
        f"{result['clock']}.")
    for item in result["timeline"]:
        say(f"  {timeline_text(item)}")


def press(ctx: typer.Context, session: SessionArg,
          key: Annotated[str, typer.Argument(
              help="Key number, from 1 to the session's keys (8 unless `session new --keys` "
                   "said otherwise).")],
          as_json: JsonFlag = False) -> None:
    """Press KEY on the doll's keyboard.

    Example: robota-teach press d1 2
    """
    _report(_app().press(get_store(ctx), session, key), as_json, f"press {key}")


def touch(ctx: typer.Context, session: SessionArg,
          switch: Annotated[str, typer.Argument(
              help=f"{one_of(SWITCHES)} (hand-left works too).")],
          as_json: JsonFlag = False) -> None:
    """Touch one of the doll's switches.

    Example: robota-teach touch d1 hand_left
    """
    _report(_app().touch(get_store(ctx), session, switch), as_json, f"touch {switch}")


def show(ctx: typer.Context, session: SessionArg,
         move: Annotated[str, typer.Argument(
             help=f"The demonstrator's movement: {one_of(MOVES)} (hand_left works too).")],
         as_json: JsonFlag = False) -> None:
    """Make a movement in front of the doll (it mirrors it through its predefined wiring).

    Example: robota-teach show d1 hand-left
    """
    _report(_app().show(get_store(ctx), session, move), as_json, f"show {move}")


def tilt(ctx: typer.Context, session: SessionArg,
         posture: Annotated[str | None, typer.Option(
             "--to", metavar="POSTURE",
             help=f"{one_of(POSTURES)} (default: the other posture).")] = None,
         as_json: JsonFlag = False) -> None:
    """Tilt the doll (upright <-> lying).

    Example: robota-teach tilt d1 --to horizontal
    """
    _report(_app().tilt(get_store(ctx), session, posture), as_json, "tilt")


def record(ctx: typer.Context, session: SessionArg,
           key: Annotated[str, typer.Argument(help="Key number whose sound slot to record.")],
           text: Annotated[str, typer.Argument(help="What the 2-second recording says.")],
           as_json: JsonFlag = False) -> None:
    """Record the sound slot of KEY (TEXT stands for the recording).

    Example: robota-teach record d1 2 "hello"
    """
    _report(_app().record(get_store(ctx), session, key, text), as_json, f"record {key}")


def wait(ctx: typer.Context,
         session: Annotated[str, typer.Argument(help="A Robota or wheeled teaching session.")],
         ticks: Annotated[int, typer.Argument(
             help="Ticks to let pass (50 ms on the doll, 100 ms on the wheeled robots).")],
         as_json: JsonFlag = False) -> None:
    """Let TICKS ticks pass (the robots keep acting on what they sense and retrieve).

    Example: robota-teach wait d1 320
    """
    store = get_store(ctx)
    if store.get_session(session).robot == "wheeled":
        from robota_teach.cli.wheeled_cmds import wait as wait_wheeled

        wait_wheeled(ctx, session, ticks, as_json)
        return
    _report(_app().wait(store, session, ticks), as_json, f"wait {ticks}")


@drama_app.command("show")
def drama_show(
    ctx: typer.Context, session: SessionArg,
    at: Annotated[int | None, typer.Option(
        "--at", min=0, metavar="POS", help="As it was at this position of the event log.")]
    = None,
    limit: Annotated[int, typer.Option("--limit", min=1,
                                       help="How many connections to list.")] = 20,
    plot: Annotated[Path | None, typer.Option("--plot",
                                              help="Draw a heatmap of cf to this PNG.")] = None,
    include_retracted: IncludeRetractedFlag = False,
    as_json: JsonFlag = False,
) -> None:
    """The strongest connections of the session's network, by unit name, with tp and cf.

    Retracted events (dropped episodes, undone acts) are left out unless --include-retracted.

    Example: robota-teach drama show d1 --limit 10 --plot heatmap.png
    """
    result = drama_memory.show(get_store(ctx, create=False), session, at, limit, plot,
                               include_retracted)
    if as_json:
        print_json(result)
        return
    table = Table("source", "target", "tp", "cf", "delay (ticks)", "fixed",
                  title=f"{session} at position {result['at']}")
    for c in result["strongest"]:
        table.add_row(c["src"], c["dst"], f"{c['tp']:.4f}", f"{c['cf']:g}",
                      f"{c['delay_ticks']:g}", "yes" if c["fixed"] else "")
    console.print(table)
    erased = ", ".join(f"{a}-{b}" for a, b in result["erased"]) or "none"
    console.print(f"{count(result['connections'], 'connection')} over "
                  f"{count(result['units'], 'unit')}; erased modality pairs: {erased}")
    on = [name for name, value in result["deviations"].items() if value]
    recorded = "" if result["preset_recorded"] else " (recorded before presets)"
    console.print(f"DRAMA preset {result['preset']}{recorded}; deviations on: "
                  f"{', '.join(on) or 'none'}")
    if "plot" in result:
        console.print(f"heatmap written to {result['plot']}")


@drama_app.command("diff")
def drama_diff(
    ctx: typer.Context,
    session: SessionArg,
    other: Annotated[str | None, typer.Argument(help="A second session to compare with.")]
    = None,
    from_position: Annotated[int | None, typer.Option(
        "--from", min=0, metavar="POS", help="The earlier position of one session.")] = None,
    to_position: Annotated[int | None, typer.Option(
        "--to", min=0, metavar="POS", help="The later position of one session.")] = None,
    tolerance: Annotated[float, typer.Option("--tolerance", min=0.0,
                                             help="Ignore tp/cf changes up to this.")] = 1e-9,
    as_json: JsonFlag = False,
) -> None:
    """Connections gained, lost, or changed in tp or cf: between positions or sessions.

    Forms: `drama diff SESSION --from POS --to POS`, or `drama diff SESSION_A SESSION_B`.

    Example: robota-teach drama diff d1 --from 1 --to 20
    """
    store = get_store(ctx, create=False)
    if other is None:
        if from_position is None or to_position is None:
            raise ValidationError("use: drama diff SESSION --from POS --to POS, or two sessions")
        data = drama_memory.diff_positions(store, session, from_position, to_position, tolerance)
    else:
        if from_position is not None or to_position is not None:
            raise ValidationError("--from/--to compare positions of one session, not two")
        data = drama_memory.diff_sessions(store, session, other, tolerance)
    if as_json:
        print_json(data)
        return
    if drama_memory.is_empty(data):
        console.print("no difference")
        return
    for key, sign in (("gained", "+"), ("lost", "-")):
        for c in data[key]:
            console.print(f"{sign} {c['src']} -> {c['dst']}: tp {c['tp']:.4f}, cf {c['cf']:g}")
    for c in data["changed"]:
        console.print(f"~ {c['src']} -> {c['dst']}: tp {c['tp']['from']:.4f} -> "
                      f"{c['tp']['to']:.4f}, cf {c['cf']['from']:g} -> {c['cf']['to']:g}")


@drama_app.command("erase")
def drama_erase(
    ctx: typer.Context, session: SessionArg,
    modality_a: ModalityArg,
    modality_b: ModalityArg,
    as_json: JsonFlag = False,
) -> None:
    """Erase (and stop learning) every connection between two modalities.

    Example: robota-teach drama erase d1 ir motor
    """
    result = _app().drama_erase(get_store(ctx), session, modality_a, modality_b)
    _report(result, as_json, f"erase {modality_a}-{modality_b}")


@drama_app.command("export")
def drama_export(
    ctx: typer.Context, session: SessionArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="JSON file to write.")],
    as_json: JsonFlag = False,
) -> None:
    """Write the network's knowledge (all connections) to a JSON file.

    Example: robota-teach drama export d1 -o knowledge.json
    """
    result = _app().drama_export(get_store(ctx, create=False), session, output)
    if as_json:
        print_json(result)
        return
    say(f"{count(result['connections'], 'connection')} of {session!r} written to "
        f"{result['file']}.")


@drama_app.command("load")
def drama_load(
    ctx: typer.Context, session: SessionArg,
    file: Annotated[Path, typer.Argument(help="A file written by `drama export`.")],
    as_json: JsonFlag = False,
) -> None:
    """Download knowledge into the session's network, replacing its connections.

    Example: robota-teach drama load d1 knowledge.json
    """
    _report(_app().drama_load(get_store(ctx), session, file), as_json, f"load {file.name}")
