"""``episodes list|drop|restore``, ``undo`` and ``redo``: edit what a session learned, by episode
or by act, without rewriting its log."""

from __future__ import annotations

from typing import Annotated, Any

import typer
from rich.table import Table

from robota_teach.app import episodes as service
from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, console, new_typer, print_json
from robota_teach.core.wording import count

episodes_app = new_typer(
    "List a teaching session's episodes, and drop or restore them by number.\n\n"
    "A Khepera episode is one learning episode (learn start ... learn stop, with the scaffold "
    "changes that set it up); a Robota episode is one demonstration between pauses longer "
    "than the DRAMA memory span. Numbers never change.\n\n"
    "Example: robota-teach episodes list k1 && robota-teach episodes drop k1 2"
)

Session = Annotated[str, typer.Argument(help="A teaching session.")]
Numbers = Annotated[list[int], typer.Argument(help="Episode numbers, as `episodes list` shows.",
                                              min=1)]


def register(app: typer.Typer) -> None:
    app.add_typer(episodes_app, name="episodes")
    app.command("undo")(undo)
    app.command("redo")(redo)


@episodes_app.command("list")
def list_(ctx: typer.Context, session: Session, as_json: JsonFlag = False) -> None:
    """One row per episode: number, positions, ticks, whether it is dropped, a summary.

    Example: robota-teach episodes list k1 --json
    """
    data = service.list_episodes(get_store(ctx, create=False), session)
    if as_json:
        print_json(data)
        return
    table = Table("#", "positions", "ticks", "events", "state", "summary",
                  title=f"{count(data['count'], 'episode')} of {session} ({data['robot']})")
    table.columns[4].no_wrap = True
    for e in data["episodes"]:
        table.add_row(str(e["number"]), _span(e["positions"]), _span(e["ticks"]),
                      str(e["events"]), _state(e), e["summary"])
    console.print(table)


@episodes_app.command("drop")
def drop(
    ctx: typer.Context, session: Session, numbers: Numbers,
    reason: Annotated[str, typer.Option("--reason", help="Why (kept in the log).")] = "",
    as_json: JsonFlag = False,
) -> None:
    """Leave episodes out of the memory (their events stay in the log; `restore` undoes it).

    Example: robota-teach episodes drop k1 2 4 --reason "hit the wall"
    """
    edit = service.drop(get_store(ctx, create=False), session, numbers, reason)
    _render(edit.to_dict(), as_json, "Dropped")


@episodes_app.command("restore")
def restore(ctx: typer.Context, session: Session, numbers: Numbers,
            as_json: JsonFlag = False) -> None:
    """Bring dropped episodes back into the memory.

    Example: robota-teach episodes restore k1 2
    """
    edit = service.restore(get_store(ctx, create=False), session, numbers)
    _render(edit.to_dict(), as_json, "Restored")


def undo(ctx: typer.Context, session: Session, as_json: JsonFlag = False) -> None:
    """Take back the last teaching act (a mould, goal, scaffold, key press, radio word,
    drive, ...); repeat to walk back further. `redo` brings it back.

    Example: robota-teach undo k1 && robota-teach redo k1
    """
    edit = service.undo(get_store(ctx, create=False), session)
    data = edit.to_dict()
    if as_json:
        print_json(data)
        return
    act = data["act"]
    console.print(f"Undone in {session}: {act['act']} (tick {act['tick']}, "
                  f"{_positions(act['positions'])}).")


def redo(ctx: typer.Context, session: Session, as_json: JsonFlag = False) -> None:
    """Bring back the last act `undo` took, until something new is taught.

    Example: robota-teach redo k1
    """
    edit = service.redo(get_store(ctx, create=False), session)
    data = edit.to_dict()
    if as_json:
        print_json(data)
        return
    console.print(f"Redone in {session}: {data['act']}.")


def _render(data: dict[str, Any], as_json: bool, verb: str) -> None:
    if as_json:
        print_json(data)
        return
    for number, summary in zip(data["episodes"], data["summaries"], strict=True):
        console.print(f"{verb} episode {number} of {data['session']}: {summary}")


def _state(episode: dict[str, Any]) -> str:
    if episode["retracted"] == "yes":
        return "dropped"
    if episode["in_progress"]:
        return "in progress"
    return "partly undone" if episode["retracted"] == "partly" else ""


def _span(pair: list[int]) -> str:
    return str(pair[0]) if pair[0] == pair[1] else f"{pair[0]}-{pair[1]}"


def _positions(pair: list[int]) -> str:
    return f"position {pair[0]}" if pair[0] == pair[1] else f"positions {pair[0]}-{pair[1]}"
