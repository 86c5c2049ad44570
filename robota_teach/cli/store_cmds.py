"""Commands over the database itself: init, sessions, events, export and import."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from robota_teach.cli.context import db_target, get_store
from robota_teach.cli.framework import (
    IncludeRetractedFlag,
    JsonFlag,
    console,
    new_typer,
    print_json,
    shorten,
)
from robota_teach.cli.render import say
from robota_teach.core.errors import ValidationError
from robota_teach.core.events import StoredEvent, encode
from robota_teach.core.wording import count, one_of
from robota_teach.storage.database import describe
from robota_teach.storage.schema import SCHEMA_VERSION

events_app = new_typer("List the event log: every stored event in position order.\n\n"
                        "Example: robota-teach events list --session k1 --json")


def register(app: typer.Typer) -> None:
    app.command("init")(init)
    app.command("export")(export)
    app.command("import")(import_)
    app.add_typer(events_app, name="events")


def init(ctx: typer.Context, as_json: JsonFlag = False) -> None:
    """Create the database (or upgrade an older one in place).

    Example: robota-teach --db lab.db init
    """
    get_store(ctx, create=True)
    where = describe(db_target(ctx))
    if as_json:
        print_json({"database": where, "schema_version": SCHEMA_VERSION})
        return
    console.print(f"Database {where} is ready (schema version {SCHEMA_VERSION}).",
                  highlight=False)


def sessions_list(ctx: typer.Context, as_json: JsonFlag = False) -> None:
    """List every session: teaching sessions and recorded runs.

    Example: robota-teach session list --json
    """
    store = get_store(ctx, create=False)
    counts = store.event_counts()
    rows = [{**s.to_dict(), "events": counts.get(s.name, 0)} for s in store.list_sessions()]
    if as_json:
        print_json(rows)
        return
    table = Table(title=count(len(rows), "session"))
    table.add_column("name", no_wrap=True)
    for column in ("robot", "kind", "events"):
        table.add_column(column, no_wrap=True)
    table.add_column("created", no_wrap=True)
    for r in rows:
        table.add_row(r["name"], r["robot"], r["kind"], str(r["events"]),
                      iso_seconds(r["created_at"]))
    console.print(table)


def sessions_show(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="A session: a teaching session or a run.")],
    as_json: JsonFlag = False,
) -> None:
    """Show one session: its settings and a count of its events by type.

    Example: robota-teach session show k1
    """
    store = get_store(ctx, create=False)
    info = store.get_session(session)
    by_type: dict[str, int] = {}
    for stored in store.read_stream(session):
        by_type[stored.event_type] = by_type.get(stored.event_type, 0) + 1
    data = {**info.to_dict(), "events": sum(by_type.values()), "events_by_type": by_type}
    if as_json:
        print_json(data)
        return
    for key in ("name", "robot", "kind", "parent", "seed", "created_at", "events"):
        value = "-" if data[key] is None else data[key]
        console.print(f"[bold]{key}[/bold]: {escape(str(value))}", highlight=False)
    settings = shorten(json.dumps(info.settings, sort_keys=True), 300)
    console.print(f"[bold]settings[/bold]: {escape(settings)}", highlight=False)
    table = Table("event type", "count")
    for name, number in sorted(by_type.items()):
        table.add_row(name, str(number))
    console.print(table)


@events_app.command("list")
def events_list(
    ctx: typer.Context,
    session: Annotated[str | None, typer.Option("--session", help="Only this session.")] = None,
    event_type: Annotated[str | None, typer.Option("--type", help="Only this event type.")] = None,
    after: Annotated[int, typer.Option("--after", min=0, metavar="POS",
                                       help="Only after this position.")] = 0,
    limit: Annotated[int | None, typer.Option("--limit", min=1, help="At most N events.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """List stored events in position order.

    Example: robota-teach events list --session k1 --type PrimitiveMoulded --limit 5
    """
    store = get_store(ctx, create=False)
    if session is not None:
        store.get_session(session)
    events = store.read_all(after=after, limit=limit, stream=session, event_type=event_type)
    if as_json:
        print_json([_event_dict(e) for e in events])
        return
    table = Table("pos", "session", "ver", "type", "tick", "payload")
    for e in events:
        table.add_row(str(e.position), e.stream, str(e.version), e.event_type, str(e.tick),
                      shorten(encode(e.event), 80))
    console.print(table)


def export(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="Session to export (teaching or run).")],
    output: Annotated[Path, typer.Option(
        "-o", "--output", metavar="FILE|DIR", help="File to write (a directory for lerobot).")],
    fmt: Annotated[str, typer.Option(
        "--format", help=f"{export_formats_text()}; jsonl is the one `import` reads.")]
    = "jsonl",
    include_retracted: IncludeRetractedFlag = False,
    as_json: JsonFlag = False,
) -> None:
    """Export a session: JSON Lines for `import`, or step rows for other tools.

    parquet and csv: one row per step with named columns; mcap: JSON messages for Foxglove;
    lerobot: a LeRobot v2.1 dataset of a Khepera session's moulding episodes (of a run: its
    steps, one episode). A wheeled session's step is a detector or radio event, with both
    robots' poses (no lerobot). parquet, mcap and lerobot need
    `pip install 'robota-teach[export]'`. Retracted events (dropped episodes, undone acts)
    are left out unless --include-retracted is given; only a jsonl file with every event can be
    imported again.

    Example: robota-teach export scared-of-light --format parquet -o steps.parquet
    """
    from robota_teach.app.export import export_session

    store = get_store(ctx, create=False)
    result = export_session(store, session, fmt, output, include_retracted)
    if as_json:
        print_json(result)
        return
    if fmt == "jsonl":
        left_out = result.get("left_out", 0)
        note = f" ({left_out} retracted left out)" if left_out else ""
        say(f"Exported {count(result['events'], 'event')} of {session!r} to {output}{note}.")
    elif fmt == "lerobot":
        say(f"Exported {count(result['episodes'], 'episode')} "
            f"({count(result['frames'], 'frame')}) of {session!r} to {output}.")
    else:
        say(f"Exported {count(result['rows'], 'row')} of {session!r} to {output} ({fmt}).")


def import_(
    ctx: typer.Context,
    file: Annotated[Path, typer.Argument(
        help="A JSON Lines file written by `robota-teach export`.")],
    as_json: JsonFlag = False,
) -> None:
    """Import an exported session: all of it, or nothing if it conflicts or is malformed.

    Example: robota-teach --db other.db import k1.jsonl
    """
    try:
        text = file.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValidationError(f"{file} is not a robota-teach export (not UTF-8 text)") from None
    from robota_teach.app.importing import import_session

    store = get_store(ctx, create=True)
    info = import_session(store, text.splitlines(), source=str(file))
    if as_json:
        print_json(info.to_dict())
        return
    say(f"Imported session {info.name!r} ({info.robot}).")


def export_formats_text() -> str:
    from robota_teach.app.export import FORMATS

    return one_of(FORMATS)


def _event_dict(e: StoredEvent) -> dict[str, Any]:
    return {
        "position": e.position, "session": e.stream, "version": e.version,
        "type": e.event_type, "schema_version": e.schema_version, "tick": e.tick,
        "recorded_at": e.recorded_at, "payload": e.event.to_payload(),
    }


def iso_seconds(timestamp: str) -> str:
    """An ISO 8601 time to the second (``2026-05-01T09:30:12+00:00``)."""
    import datetime as dt

    try:
        return dt.datetime.fromisoformat(timestamp).isoformat(timespec="seconds")
    except ValueError:
        return timestamp
