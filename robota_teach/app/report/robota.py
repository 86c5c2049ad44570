"""The sections of a Robota session's report page."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from robota_teach.app.report.khepera import latest_run
from robota_teach.app.report.page import Section
from robota_teach.app.report.paper import PaperFacts
from robota_teach.core.robota.events import DemonstratorMoved, KeyPressed, LessonCompleted
from robota_teach.core.robota.units import TICK_MS
from robota_teach.storage.store import EventStore, SessionInfo


def _completed(store: EventStore, info: SessionInfo) -> LessonCompleted | None:
    found = [e.event for e in store.read_all(stream=info.name, event_type="LessonCompleted")]
    last = found[-1] if found else None
    return last if isinstance(last, LessonCompleted) else None


def lesson_of(store: EventStore, info: SessionInfo) -> str | None:
    completed = _completed(store, info)
    return completed.lesson if completed is not None else None


def evaluate(store: EventStore, info: SessionInfo, trials: int, seed: int) -> dict[str, Any]:
    from robota_teach.app.robota import evaluate as evaluate_session

    result: dict[str, Any] = evaluate_session(store, info.name)
    return result


def effort_section(store: EventStore, info: SessionInfo) -> Section:
    completed = _completed(store, info)
    section = Section("Teaching effort")
    if completed is not None:
        effort = dict(completed.effort)
        rows = [(k.replace("_", " "), effort[k]) for k in
                ("demonstrations", "key_presses", "max_trials_per_item", "rounds", "seconds")
                if k in effort]
        section.table(("measure", "value"), rows)
        per_item = effort.get("trials_per_item") or {}
        return section.table(("item", "trials"), sorted(per_item.items()))
    events = [e.event for e in store.read_stream(info.name)]
    return section.text("Taught by hand, without a lesson.").table(("measure", "value"), [
        ("movements shown", sum(isinstance(e, DemonstratorMoved) for e in events)),
        ("key presses", sum(isinstance(e, KeyPressed) for e in events))])


def memory_section(store: EventStore, info: SessionInfo, out: Path) -> Section:
    from robota_teach.app.drama_memory import draw_network_at, network_at

    net, position = network_at(store, info.name)
    connections = net.connections()
    learned = sorted((c for c in connections if not c.fixed), key=lambda c: (-c.cf, c.src, c.dst))
    section = Section("Memory").text(
        f"The DRAMA network: {len(net.units)} units, {len(learned)} learned connections, "
        f"{len(connections) - len(learned)} predefined ones (imitation and head phototaxis).")
    section.table(("source", "target", "cf", "delay (s)"),
                  [(c.src, c.dst, c.cf, round(c.delay * TICK_MS / 1000, 3))
                   for c in learned[:12]])
    name = f"{info.name}-network.png"
    draw_network_at(store, info.name, net, position, out / name)
    return section.figure(name, "confidence factors (cf) beside the delays the time "
                          "parameters (tp) record, units grouped by modality")


def evaluation_section(store: EventStore, info: SessionInfo, evaluation: dict[str, Any],
                       out: Path) -> Section:
    from robota_teach.app.runs import plot_run

    rows = [(i["item"], i["trigger"], i["kind"], "yes" if i["correct"] else "no",
             i["delay_error_ticks"]) for i in evaluation.get("items", ())]
    section = Section("Evaluation").text(
        f"{evaluation.get('successes')} of {evaluation.get('trials')} items retrieved in "
        f"order with their delays (worst delay error {evaluation.get('max_delay_error_ticks')} "
        "tick).").table(("item", "trigger", "kind", "retrieved", "delay error (ticks)"), rows)
    run = latest_run(store, info, evaluation.get("run_session"))
    if run is None:
        return section.text("No recorded run to draw: `robota-teach run` records one.")
    name = f"{run}.png"
    plot_run(store, run, out / name)
    return section.figure(name, f"recorded run {run}: what the doll did after the trigger, "
                          "beside the demonstration (bars last as long as each bit was on)")


def measured(store: EventStore, info: SessionInfo, evaluation: dict[str, Any]
             ) -> list[tuple[str, Any]]:
    completed = _completed(store, info)
    effort = dict(completed.effort) if completed is not None else {}
    return [("items", evaluation.get("trials")),
            ("trials to learn one", f"at most {effort.get('max_trials_per_item', '-')}"),
            ("teaching time", f"{effort['seconds']:.0f} s of robot time" if "seconds" in effort
             else "-"),
            ("retrieved correctly", f"{evaluation.get('successes')} of "
                                    f"{evaluation.get('trials')}"),
            ("worst delay error", f"{evaluation.get('max_delay_error_ticks')} tick")]


def paper_figure(facts: PaperFacts | None, info: SessionInfo, out: Path) -> str | None:
    return None
