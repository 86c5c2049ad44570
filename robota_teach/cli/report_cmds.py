"""``report``: a static HTML page per experiment, with its figures and the paper's beside it."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, print_json
from robota_teach.cli.render import say


def register(app: typer.Typer) -> None:
    app.command("report")(report)


def report(
    ctx: typer.Context,
    sessions: Annotated[list[str], typer.Argument(metavar="SESSION",
                                                  help="Teaching sessions to report on.")],
    output: Annotated[Path, typer.Option("-o", "--output", metavar="DIR",
                                         help="Directory to write the pages and figures to.")],
    trials: Annotated[int, typer.Option(help="Evaluation trials per Khepera session.")] = 20,
    seed: Annotated[int, typer.Option(help="Seed of the evaluation's random worlds.")] = 0,
    as_json: JsonFlag = False,
) -> None:
    """Write an HTML report per session: effort, memory, evaluation, the paper beside ours.

    Each page shows the teaching effort, the memory, the evaluation with its figures, and what
    the paper reports beside what was measured.

    Example: robota-teach report scared-of-light d1 -o report
    """
    from robota_teach.app.report import write_reports

    result = write_reports(get_store(ctx, create=False), sessions, output, trials=trials,
                           seed=seed)
    if as_json:
        print_json(result)
        return
    for page in result["pages"]:
        say(f"Wrote {page}")
    say(f"Open {result['index']} in a browser.")
