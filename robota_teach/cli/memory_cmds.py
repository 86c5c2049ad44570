"""``memory``: look inside a Khepera's kNN tables, at any point of its teaching."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from robota_teach.app import memory as memory_service
from robota_teach.cli import framework
from robota_teach.cli.context import get_reader, get_store
from robota_teach.cli.framework import IncludeRetractedFlag, JsonFlag, new_typer, print_json
from robota_teach.cli.render import say
from robota_teach.core.errors import ValidationError
from robota_teach.core.wording import count, one_of, unknown

if TYPE_CHECKING:
    from rich.table import Table

memory_app = new_typer("Show, query, diff, export, import and classify kNN memory tables.\n\n"
                        "Example: robota-teach memory show k1 Avoid (or: robota-teach memory "
                        "query k1 Avoid --state 'light_distance=20' --fill typical)")

SHOW_ROWS = 20
At = Annotated[int | None, typer.Option(
    "--at", min=0, metavar="POS", help="As it was at this position of the event log.")]
KOption = Annotated[int | None, typer.Option(
    "--k", min=1, help="k to use instead of the table's k rule.")]
SessionArg = Annotated[str, typer.Argument(help="A Khepera teaching session.")]
CompetenceArg = Annotated[str, typer.Argument(help="A task or behaviour label.")]
FormatOption = Annotated[str, typer.Option(
    "--format", help="c45, the only format there is (C4.5, as TiMBL reads it).")]


def features_text() -> str:
    from robota_teach.core.khepera.competences import STATE_FEATURES

    return one_of(STATE_FEATURES, "and")


def fills_text() -> str:
    return one_of(memory_service.FILLS)



def _print(*objects: Any) -> None:
    """Print with the CLI's console (rich is loaded only when a command prints with it)."""
    framework.console.print(*objects)

def register(app: typer.Typer) -> None:
    app.add_typer(memory_app, name="memory")


@memory_app.command("show")
def show(
    ctx: typer.Context,
    session: SessionArg,
    competence: CompetenceArg,
    at: At = None,
    include_retracted: IncludeRetractedFlag = False,
    as_json: JsonFlag = False,
) -> None:
    """Show a memory table: its rows, feature weights, k and size.

    Retracted events (dropped episodes, undone acts) are left out unless --include-retracted.

    Example: robota-teach memory show k1 Avoid --at 12 --include-retracted
    """
    data = memory_service.show(get_reader(ctx), session, competence, at,
                               include_retracted)
    if as_json:
        print_json(data)
        return
    _print(f"[bold]{competence}[/bold] in {session} at position {data['at']}: "
           f"{count(data['size'], 'row')}, k = {data['k']}"
           + (" (k rule)" if data["k_rule"] else "")
           + (", retracted events included" if include_retracted else ""))
    _print(weights_table(data["weights"]))
    shown = data["rows"][:SHOW_ROWS]
    from rich.table import Table

    rows = Table("#", "label", *data["weights"], title="rows"
                 + (f" (first {SHOW_ROWS} of {data['size']}; --json for all)"
                    if data["size"] > SHOW_ROWS else ""))
    for n, row in enumerate(shown):
        rows.add_row(str(n), row["label"], *(_num(v) for v in row["features"].values()))
    _print(rows)


@memory_app.command("query")
def query(
    ctx: typer.Context,
    session: SessionArg,
    competence: CompetenceArg,
    state: Annotated[str, typer.Option(
        "--state", metavar="NAME=VALUE,...",
        help=f"A value for every feature of the table (a Khepera table's: {features_text()}).")],
    fill: Annotated[str | None, typer.Option(
        "--fill", metavar="HOW",
        help=f"{fills_text()}: features left out of --state take the table's median.")]
    = None,
    k: KOption = None,
    at: At = None,
    as_json: JsonFlag = False,
) -> None:
    """Which action would this memory choose in a state, and why.

    Example: robota-teach memory query k1 Avoid --state repulsive_force=800,repulsive_angle=0
    --fill typical
    """
    data = memory_service.query(get_reader(ctx), session, competence, state, k, at,
                                fill)
    if as_json:
        print_json(data)
        return
    votes = ", ".join(f"{label} {n}" for label, n in data["votes"].items())
    _print(f"chosen: [bold]{data['label']}[/bold] (k = {data['k']}, votes: {votes}"
           + (f"; tie broken by {data['tie_break']}" if data["tie_break"] else "") + ")")
    if data["filled"]:
        _print("features left out, taken as the table's median: " + ", ".join(
            f"{name}={_num(value)}" for name, value in data["filled"].items()))
    for level in data["levels"]:
        _print(level_table(level, data["state"], data["weights"]))
    _print(weights_table(data["weights"]))


def level_table(level: dict[str, Any], state: dict[str, float],
                weights: dict[str, float]) -> Table:
    """One distance level: per feature, the query value and each row's value (contribution)."""
    rows = level["rows"][:4]
    from rich.table import Table

    table = Table("feature", "weight", "query",
                  *(f"row {r['index']}: {r['label']}" for r in rows),
                  title=f"level {level['level']}: distance {level['distance']:.6g}"
                  + (f" ({len(level['rows'])} rows, the first 4 shown)" if len(level["rows"]) > 4
                     else ""))
    for i, (name, value) in enumerate(state.items()):
        cells = [f"{_num(r['features'][i])} ({_num(r['contributions'][i])})" for r in rows]
        table.add_row(name, _num(weights[name]), _num(value), *cells)
    return table


@memory_app.command("diff")
def diff(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="A session (or the first of two).")],
    other: Annotated[str | None, typer.Argument(
        help="COMPETENCE with --from/--to; or a second SESSION [COMPETENCE].")] = None,
    competence: Annotated[str | None, typer.Argument(help="Competence, for two sessions.")] = None,
    from_position: Annotated[int | None, typer.Option(
        "--from", min=0, metavar="POS", help="The earlier position of one session.")] = None,
    to_position: Annotated[int | None, typer.Option(
        "--to", min=0, metavar="POS", help="The later position of one session.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """What changed: rows added and removed, weights, k, predictions flipped on a probe set.

    Forms: `memory diff SESSION COMPETENCE --from POS --to POS`, or
    `memory diff SESSION_A SESSION_B [COMPETENCE]`.

    Example: robota-teach memory diff k1 Avoid --from 3 --to 7 (or: robota-teach memory diff
    demo-tidy-up demo-tidy-up-copper TidyUp)
    """
    store = get_reader(ctx)
    if from_position is not None or to_position is not None:
        if other is None or competence is not None or None in (from_position, to_position):
            raise ValidationError("use: memory diff SESSION COMPETENCE --from POS --to POS")
        assert from_position is not None and to_position is not None
        data = memory_service.diff_positions(store, session, other, from_position, to_position)
        diffs = {other: data}
    else:
        if other is None:
            raise ValidationError("give a second session, or a competence with --from and --to")
        data = memory_service.diff_sessions(store, session, other, competence)
        diffs = data["competences"]
    if as_json:
        print_json(data)
        return
    for name, d in diffs.items():
        render_diff(name, d)


@memory_app.command("export")
def export(
    ctx: typer.Context,
    session: SessionArg,
    competence: CompetenceArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="C4.5 data file to write.")],
    fmt: FormatOption = "c45",
    as_json: JsonFlag = False,
) -> None:
    """Export a table as C4.5 data, with its feature names in a .names file beside it.

    Example: robota-teach memory export k1 Avoid -o avoid.data (writes avoid.names too)
    """
    _c45_only(fmt)
    data = memory_service.export_c45(get_reader(ctx), session, competence, output)
    if as_json:
        print_json(data)
        return
    say(f"Wrote {count(data['rows'], 'row')} to {data['data']} and the feature names to "
        f"{data['names']}.")


@memory_app.command("import")
def import_(
    ctx: typer.Context,
    file: Annotated[Path, typer.Argument(help="C4.5 data (features..., class per line).")],
    session: Annotated[str, typer.Option("--session", help="Session (created if missing).")],
    competence: Annotated[str, typer.Option("--competence", help="Table label.")],
    fmt: FormatOption = "c45",
    as_json: JsonFlag = False,
) -> None:
    """Import a C4.5 table (a .names file beside it names the features) as events.

    Example: robota-teach memory import avoid.data --session lab --competence Avoid
    """
    _c45_only(fmt)
    data = memory_service.import_c45(get_store(ctx, create=True), file, session, competence)
    if as_json:
        print_json(data)
        return
    say(f"Imported {count(data['rows'], 'row')} into {competence!r} of session {session!r}.")


@memory_app.command("classify")
def classify(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="A session with a memory table.")],
    competence: Annotated[str, typer.Argument(help="The table's label.")],
    input_file: Annotated[Path, typer.Option(
        "--input", help="C4.5 rows to classify (a class column, if there, is ignored).")],
    k: KOption = None,
    as_json: JsonFlag = False,
) -> None:
    """Print one predicted label per input line, in order.

    Example: robota-teach memory classify lab Avoid --input probes.data
    """
    labels = memory_service.classify(get_reader(ctx), session, competence,
                                     input_file, k)
    if as_json:
        print_json(labels)
        return
    typer.echo("\n".join(labels))


def weights_table(weights: dict[str, float]) -> Table:
    from rich.table import Table

    table = Table("feature", "information gain", title="weights")
    for name, w in weights.items():
        table.add_row(name, f"{w:.6f}")
    return table


def render_diff(name: str, d: dict[str, Any]) -> None:
    if memory_service.is_empty_diff(d):
        _print(f"[bold]{name}[/bold]: no difference ({count(d['size']['from'], 'row')})")
        return
    _print(f"[bold]{name}[/bold]: {d['size']['from']} -> "
           f"{count(d['size']['to'], 'row')}, {len(d['rows_added'])} added, "
           f"{len(d['rows_removed'])} removed")
    for key, sign in (("rows_added", "+"), ("rows_removed", "-")):
        for row in d[key]:
            _print(f"  {sign} {row['label']}: " + ", ".join(
                f"{k}={_num(v)}" for k, v in row["features"].items()))
    for feature, change in d["weights_changed"].items():
        _print(f"  weight {feature}: {change['from']:.6f} -> {change['to']:.6f}")
    if d["k_changed"]:
        _print(f"  k: {d['k_changed']['from']} -> {d['k_changed']['to']}")
    for flip in d["predictions_flipped"]:
        _print(f"  prediction {flip['from']} -> {flip['to']} at " + ", ".join(
            f"{k}={_num(v)}" for k, v in flip["state"].items()))


def _c45_only(fmt: str) -> None:
    if fmt != "c45":
        raise ValidationError(unknown("format", fmt, ("c45",)))


def _num(value: float) -> str:
    return f"{value:.6g}"
