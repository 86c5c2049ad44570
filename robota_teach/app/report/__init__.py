"""``robota-teach report``: a static HTML page per experiment, with its figures beside it.

Each page shows the teaching effort, the memory summary, the evaluation with its figures (the
latest recorded run drawn again; the learned hierarchy or the DRAMA network), and what the
paper reports beside what we measured (``paper.py``: the paper's facts, re-drawn). Pages and
figures go into one directory with an ``index.html``; nothing is written to the database
except by the evaluation a page runs when none is handed in (an evaluation stores nothing).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from robota_teach.app.report import page
from robota_teach.app.report.paper import PaperFacts, facts_for
from robota_teach.core.errors import ValidationError
from robota_teach.storage.store import EventStore, SessionInfo

DEFAULT_TRIALS = 20


def write_reports(store: EventStore, sessions: list[str], out: Path, *,
                  evaluations: dict[str, dict[str, Any]] | None = None,
                  trials: int = DEFAULT_TRIALS, seed: int = 0) -> dict[str, Any]:
    """Write one page per teaching session (and the index) into ``out``; returns the paths.

    ``evaluations`` hands in evaluations already made (the demo's), by session name; the
    others are evaluated here (Khepera: ``trials`` trials with ``seed``)."""
    if not sessions:
        raise ValidationError("name at least one session to report on")
    infos = [teaching_session(store, name) for name in sessions]
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValidationError(f"cannot write the report to {out}: {exc}") from None
    if not out.is_dir():
        raise ValidationError(f"{out} is not a directory")
    pages, entries = [], []
    for info in infos:
        given = (evaluations or {}).get(info.name)
        html, title, summary = experiment_page(store, info, out, given, trials, seed)
        target = out / f"{slug(info.name)}.html"
        target.write_text(html, encoding="utf-8")
        pages.append(str(target))
        entries.append((target.name, title, summary))
    index = out / "index.html"
    index.write_text(page.index(entries), encoding="utf-8")
    return {"index": str(index), "pages": pages}


def teaching_session(store: EventStore, name: str) -> SessionInfo:
    info = store.get_session(name)
    if info.kind != "teaching":
        raise ValidationError(f"session {name!r} is a recorded {info.kind}; report on its "
                              f"teaching session {info.parent!r}")
    return info


def slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def experiment_page(store: EventStore, info: SessionInfo, out: Path,
                    evaluation: dict[str, Any] | None, trials: int, seed: int
                    ) -> tuple[str, str, str]:
    """(HTML, title, one-line summary) of one session's page; its figures are written."""
    if info.robot == "khepera":
        from robota_teach.app.report import khepera as robot
    else:
        from robota_teach.app.report import robota as robot  # type: ignore[no-redef]
    lesson = robot.lesson_of(store, info)
    facts = facts_for(lesson)
    if evaluation is None:
        evaluation = robot.evaluate(store, info, trials, seed)
    sections = [robot.effort_section(store, info), robot.memory_section(store, info, out),
                robot.evaluation_section(store, info, evaluation, out),
                paper_section(facts, robot.measured(store, info, evaluation),
                              robot.paper_figure(facts, info, out))]
    title = f"{info.name}: " + (f"lesson {lesson}" if lesson else f"{info.robot} session")
    about = (f"{info.robot} teaching session, seed {info.seed}, "
             f"{store.stream_version(info.name)} events")
    return page.document(title, about, sections), title, success_line(evaluation)


def success_line(evaluation: dict[str, Any]) -> str:
    rate = evaluation.get("success_rate")
    if rate is None:
        return "not evaluated"
    return f"{evaluation.get('successes')}/{evaluation.get('trials')} successes " \
        f"({100 * float(rate):.0f}%)"


def paper_section(facts: PaperFacts | None, ours: list[tuple[str, Any]],
                  paper_figure: str | None) -> page.Section:
    section = page.Section("The paper beside ours")
    mine = page.heading(3, "What we measured") + page.table(("", "ours"), ours)
    if facts is None:
        return section.text("This session follows no built-in lesson, so there is no "
                            "paper figure to compare with.").side_by_side("", mine)
    theirs = page.heading(3, f"What {facts.source} reports") + \
        f"<p>{page.escape(facts.figure)}</p>" + page.table(("", "paper"), facts.reports)
    if paper_figure is not None:
        theirs += page.figure(paper_figure, "the paper's hierarchy, re-drawn from its text")
    return section.side_by_side(theirs, mine)
