"""``demo``: the main job, end to end for both robots."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from robota_teach.app.demo import NEXT_COMMANDS, ExperimentResult, run_demo, write_report
from robota_teach.cli.context import db_target, get_store
from robota_teach.cli.framework import console, print_json
from robota_teach.cli.teach_cmds import progress_bar
from robota_teach.core.wording import count
from robota_teach.storage.database import describe


def register(app: typer.Typer) -> None:
    app.command("demo")(demo)


def demo(
    ctx: typer.Context,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print the summary as JSON: each experiment, the report's index and "
                       "pages, the database and the commands to try next.")] = False,
    report: Annotated[Path, typer.Option(
        "--report", metavar="DIR", help="Directory for the HTML report of every experiment.")]
    = Path("robota-teach-report"),
) -> None:
    """Teach both robots every built-in experiment, run and evaluate them, and summarise.

    A second run reuses the sessions the first one taught and evaluates them again.

    Example: robota-teach --db demo.db demo --report demo-report
    """
    store = get_store(ctx, create=True)
    with progress_bar("demo") as progress:
        results = run_demo(store, progress)
    written = write_report(store, results, report)
    database = describe(db_target(ctx))
    if as_json:
        print_json({"experiments": [r.to_dict() for r in results], "report": written["index"],
                    "pages": written["pages"], "database": database,
                    "next": list(NEXT_COMMANDS)})
        return
    console.print(summary_table(results))
    console.print(f"\nReport of every experiment: {written['index']}")
    console.print(f"The sessions are in {database}. Next, try:")
    for command in NEXT_COMMANDS:
        console.print(f"  {command}")


def summary_table(results: list[ExperimentResult]) -> Table:
    table = Table(title="robota-teach demo: taught, measured, and what the paper reports")
    table.add_column("experiment")
    table.add_column("teaching effort")
    table.add_column("success measured")
    table.add_column("paper")
    for r in results:
        title = r.experiment.title + (" (reused)" if r.reused else "")
        table.add_row(title, effort_text(r.effort), success_text(r.evaluation), r.experiment.paper)
    return table


EFFORT_WORDS = {"competences": ("competence", "competences"),
                "episodes": ("episode", "episodes"),
                "moulding_steps": ("moulding", "mouldings"),
                "scaffolds": ("scaffold", "scaffolds"), "moulds": ("mould", "moulds"),
                "max_scaffolds_per_competence": ("scaffold per competence at most",
                                                 "scaffolds per competence at most"),
                "max_episodes_per_scaffold": ("episode per scaffold at most",
                                              "episodes per scaffold at most"),
                "demonstrations": ("demonstration", "demonstrations"),
                "key_presses": ("key press", "key presses"),
                "max_trials_per_item": ("trial per item at most", "trials per item at most"),
                "rounds": ("round", "rounds"), "words": ("word said", "words said")}
"""How the summary names each figure of teaching effort, one and many."""


def effort_text(effort: dict[str, Any]) -> str:
    parts = []
    for key, value in effort.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            continue
        if key == "seconds":
            parts.append(f"{value:g} s of robot time")
        elif isinstance(value, int):
            singular, plural = EFFORT_WORDS.get(key, (key.replace("_", " "),) * 2)
            parts.append(count(value, singular, plural))
        else:
            parts.append(f"{value:g} {key.replace('_', ' ')}")
    return ", ".join(parts) if parts else "-"


def success_text(evaluation: dict[str, Any]) -> str:
    trials, successes = evaluation.get("trials"), evaluation.get("successes")
    rate = evaluation.get("success_rate")
    if trials == 0 and "travel" in evaluation:
        return travel_text(evaluation["travel"])
    text = f"{successes}/{trials} ({100 * rate:.0f}%)" if rate is not None else "-"
    if trials and "vocabularies" in evaluation:
        text += " words right both ways"
    places = evaluation.get("places")
    if places and places.get("mean_error_cm") is not None:
        text += f"; places off by {places['mean_error_cm']:g} cm on average"
    if "max_delay_error_ticks" in evaluation:
        text += f", delays off by <= {count(evaluation['max_delay_error_ticks'], 'tick')}"
    if "collisions" in evaluation:
        text += f", {count(evaluation['collisions'], 'collision')}"
    return text


def travel_text(travel: list[dict[str, Any]]) -> str:
    """How many of the landmark-to-landmark trips DRAMA recorded, and how close."""
    recorded = [t for t in travel if t.get("recorded_s") is not None
                and t.get("measured_mean_s") is not None]
    if not recorded:
        return f"{len(travel)} trips between landmarks, none recorded"
    gaps = sorted(abs(t["recorded_s"] - t["measured_mean_s"]) for t in recorded)
    return (f"{len(recorded)} of {len(travel)} trips recorded, the closest within "
            f"{gaps[0]:.1f} s of its mean measured time, the median {gaps[len(gaps) // 2]:.1f} s")
