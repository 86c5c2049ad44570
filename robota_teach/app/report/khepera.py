"""The sections of a Khepera session's report page."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robota_teach.app.database import projections_of
from robota_teach.app.report.page import Section
from robota_teach.app.report.paper import PaperFacts
from robota_teach.core.khepera.hierarchy import Hierarchy
from robota_teach.core.stats import interval_text
from robota_teach.storage.store import EventStore, SessionInfo


def lesson_of(store: EventStore, info: SessionInfo) -> str | None:
    lesson = info.settings.get("lesson")
    return str(lesson) if lesson else None


def hierarchy_of(store: EventStore, info: SessionInfo) -> Hierarchy:
    state, _ = projections_of(store).state_at(info.name)
    hierarchy: Hierarchy = state.hierarchy
    return hierarchy


def evaluate(store: EventStore, info: SessionInfo, trials: int, seed: int) -> dict[str, Any]:
    from robota_teach.app.khepera import evaluate as evaluate_session

    result: dict[str, Any] = evaluate_session(store, info.name, None, trials, seed)
    return result


def effort_section(store: EventStore, info: SessionInfo) -> Section:
    effort = hierarchy_of(store, info).effort_dict()
    rows: list[tuple[Any, ...]] = [(label, e["episodes"], e["moulding_steps"], e["scaffolds"])
                                   for label, e in effort.items()]
    rows.append(("all", *(sum(e[k] for e in effort.values())
                          for k in ("episodes", "moulding_steps", "scaffolds"))))
    return Section("Teaching effort").table(
        ("competence", "episodes", "moulding steps", "scaffolds"), rows)


def memory_section(store: EventStore, info: SessionInfo, out: Path) -> Section:
    from robota_teach.app.live_khepera import hierarchy_summary

    h = hierarchy_of(store, info)
    summary = hierarchy_summary(h)
    rows = [(c["label"], c["level"], c["rows"], c["goals"], c.get("k", ""),
             ", ".join(f"{w['feature']} {w['weight']:.2f}" for w in c.get("top_weights", ())),
             ", ".join(actions_of(h, c["label"])))
            for c in summary["competences"]]
    section = Section("Memory").text(
        f"Top behaviour: {h.top or 'none'}. Each task and behaviour is a kNN memory table "
        "over the 11 state features, weighted by information gain.")
    section.table(("competence", "level", "rows", "goals", "k", "strongest features",
                   "actions"), rows)
    name = f"{info.name}-hierarchy.png"
    draw_hierarchy_of(h, out / name, f"{info.name}: the learned hierarchy")
    return section.figure(name, "the hierarchy as taught: each competence points at the "
                          "actions it was taught with")


def draw_hierarchy_of(h: Hierarchy, out: Path, title: str) -> None:
    levels = {label: c.level for label, c in h.competences.items()}
    uses = {label: actions_of(h, label) for label in h.competences}
    save(draw_levels(levels, uses, title), out)


def actions_of(h: Hierarchy, label: str) -> tuple[str, ...]:
    """What a competence runs: a sequence's steps, or the actions in a table's records."""
    from robota_teach.core.khepera.competences import GOAL_LABEL

    comp = h.competences[label]
    table = h.tables.get(label)
    found = set(comp.steps) | set(comp.uses) | (set(table.labels) if table is not None
                                                 else set())
    return tuple(sorted(found - {GOAL_LABEL}))


def draw_levels(levels: dict[str, str], uses: dict[str, tuple[str, ...]], title: str) -> Any:
    from robota_teach.sim.khepera.plot import draw_hierarchy

    return draw_hierarchy(levels, uses, title)


def save(fig: Any, out: Path) -> None:
    import matplotlib.pyplot as plt

    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)


def latest_run(store: EventStore, info: SessionInfo, named: str | None = None) -> str | None:
    if named:
        return named
    runs = [s.name for s in store.list_sessions(kind="run") if s.parent == info.name]
    return runs[-1] if runs else None


def evaluation_section(store: EventStore, info: SessionInfo, evaluation: dict[str, Any],
                       out: Path) -> Section:
    from robota_teach.app.runs import plot_run

    keys = ("competence", "criterion", "trials", "successes", "success_rate", "collisions",
            "trials_with_collisions", "blocked_steps", "capped_tasks", "stalled", "steps",
            "seed")
    rows = [(k, evaluation[k]) for k in keys if k in evaluation]
    interval = evaluation.get("success_interval")
    if interval:
        rows.insert(next(i for i, (k, _) in enumerate(rows) if k == "success_rate") + 1,
                    ("success_interval", interval_text(interval)))
    section = Section("Evaluation").table(("measure", "value"), rows)
    run = latest_run(store, info, evaluation.get("run_session"))
    if run is None:
        return section.text("No recorded run to draw: `robota-teach run` records one.")
    name = f"{run}.png"
    drawn = plot_run(store, run, out / name)
    return section.figure(name, f"recorded run {run} ({drawn['steps']} steps): the path "
                          "coloured by time, collisions marked, objects where they started "
                          "(dashed) and ended")


def measured(store: EventStore, info: SessionInfo, evaluation: dict[str, Any]
             ) -> list[tuple[str, Any]]:
    h = hierarchy_of(store, info)
    effort = h.effort_dict()
    levels = [c.level for c in h.competences.values()]
    negatives = sum(len(c.negatives) for c in h.competences.values())
    return [("competences", f"{len(levels)} ({levels.count('behaviour')} behaviours, "
                            f"{levels.count('task')} tasks, {levels.count('sequence')} "
                            "sequences)"),
            ("episodes", sum(e["episodes"] for e in effort.values())),
            ("moulding steps", sum(e["moulding_steps"] for e in effort.values())),
            ("scaffolds", sum(e["scaffolds"] for e in effort.values())),
            ("negative examples", negatives),
            ("success", f"{evaluation.get('successes')}/{evaluation.get('trials')} trials "
                        f"({evaluation.get('criterion')})")]


def paper_figure(facts: PaperFacts | None, info: SessionInfo, out: Path) -> str | None:
    if facts is None or not facts.levels:
        return None
    name = f"{info.name}-paper-hierarchy.png"
    save(draw_levels(facts.levels, facts.uses, f"{facts.source}, {facts.figure.split(':')[0]}"),
         out / name)
    return name
