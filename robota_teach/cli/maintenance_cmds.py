"""Keeping memories honest: rebuild, retract, restore, check and replay."""

from __future__ import annotations

from typing import Annotated

import typer

from robota_teach.app import integrity, maintenance
from robota_teach.app import replay as replay_service
from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, console, fail, print_json
from robota_teach.cli.teach_cmds import progress_bar, render_result
from robota_teach.core.wording import count

Session = Annotated[str, typer.Argument(help="A teaching session.")]


def register(app: typer.Typer) -> None:
    app.command("rebuild")(rebuild)
    app.command("retract")(retract)
    app.command("restore")(restore)
    app.command("check")(check)
    app.command("replay")(replay)


def rebuild(
    ctx: typer.Context,
    session: Annotated[str | None, typer.Argument(
        help="The session whose memory to rebuild (default: every session's).")] = None,
    as_json: JsonFlag = False,
) -> None:
    """Rebuild learned memories from scratch, from the event log.

    Example: robota-teach rebuild k1
    """
    store = get_store(ctx, create=False)
    with progress_bar("rebuilding") as progress:
        names = maintenance.rebuild(store, session, progress)
    if as_json:
        print_json({"rebuilt": list(names)})
        return
    console.print(f"Rebuilt {count(len(names), 'session memory', 'session memories')}.")


def retract(
    ctx: typer.Context,
    session: Session,
    from_position: Annotated[int, typer.Option(
        "--from", metavar="POS", help="First position to leave out.")],
    to_position: Annotated[int, typer.Option(
        "--to", metavar="POS", help="Last position to leave out.")],
    reason: Annotated[str, typer.Option("--reason", help="Why (kept in the log).")] = "",
    as_json: JsonFlag = False,
) -> None:
    """Forget a bad demonstration: its events stay in the log but leave the memory.

    Positions are those `events list --session SESSION` shows. To drop a whole episode by its
    number, `episodes drop` is simpler.

    Example: robota-teach retract k1 --from 3 --to 5 --reason "bumped the wall"
    """
    store = get_store(ctx, create=False)
    result = maintenance.retract(store, session, from_position, to_position, reason)
    render_result(result, as_json)


def restore(
    ctx: typer.Context,
    session: Session,
    retraction: Annotated[int, typer.Argument(
        metavar="POS", help="Position of the retraction to undo, as `retract` printed it.")],
    as_json: JsonFlag = False,
) -> None:
    """Undo a retraction.

    Example: robota-teach restore k1 8
    """
    store = get_store(ctx, create=False)
    render_result(maintenance.restore(store, session, retraction), as_json)


def check(ctx: typer.Context, as_json: JsonFlag = False) -> None:
    """Verify the database: positions, versions, payloads, memories, and replays.

    Every memory is compared with a rebuild, and every teaching session is replayed in a fresh
    simulator: its events and world checkpoints must be exactly what its commands give.

    Example: robota-teach check --json
    """
    store = get_store(ctx, create=False)
    with progress_bar("checking") as progress:
        report = integrity.check_database(store, progress)
    if as_json:
        print_json(report.to_dict())
    else:
        console.print(
            f"{count(report.events, 'event')}, {count(report.sessions, 'session')}, "
            f"{count(report.projections, 'memory', 'memories')} checked: "
            + ("OK" if report.ok else count(len(report.problems), "problem"))
        )
        for problem in report.problems[:20]:
            console.print(f"  - {problem}")
    if not report.ok:
        raise typer.Exit(1)


def replay(
    ctx: typer.Context,
    session: Session,
    verify: Annotated[
        bool, typer.Option("--verify", help="Compare regenerated events and memory with the "
                                            "stored ones, and fail if they differ.")
    ] = False,
    as_json: JsonFlag = False,
) -> None:
    """Re-execute a session's teaching commands in a fresh simulator, from its recorded seed.

    Example: robota-teach replay k1 --verify
    """
    store = get_store(ctx, create=False)
    with progress_bar(f"replaying {session}") as progress:
        report = replay_service.replay(store, session, verify, progress)
    render_result(report.to_dict(), as_json)
    if verify and not report.ok:
        fail(report.problem or "replay diverged")
