"""Commands shared by both robots; each dispatches on the session's robot kind."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from robota_teach.app.lessons import builtin_lessons, find_lesson, robot_module
from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, console, err_console, new_typer, print_json
from robota_teach.cli.render import say
from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.limits import MAX_JOBS, MAX_STEPS, MAX_TRIALS
from robota_teach.core.stats import interval_text
from robota_teach.core.wording import one_of
from robota_teach.storage.store import EventStore

session_app = new_typer("Create, list and show teaching sessions and recorded runs "
                        "(`sessions` is the same group).\n\n"
                        "Example: robota-teach session new k1 --robot khepera && robota-teach "
                        "session list")
lesson_app = new_typer("List and run built-in or user-written lessons.\n\n"
                       "Example: robota-teach lesson list && robota-teach lesson run "
                       "scared-of-light")

ProgressFn = Callable[[str, int, int], None]


def robots_text() -> str:
    from robota_teach.core.session import ROBOT_KINDS

    return one_of(ROBOT_KINDS)


def worlds_text() -> str:
    """The built-in worlds, for the help of --world (read only when that help is built)."""
    from robota_teach.sim.khepera.worldfile import builtin_worlds

    return f"a built-in world ({one_of(builtin_worlds())}) or a world .toml file"


def arenas_text() -> str:
    from robota_teach.sim.wheeled.arena import builtin_arenas

    return f"a built-in arena ({one_of(builtin_arenas())}) or an arena .toml file"


def presets_text() -> str:
    from robota_teach.core.drama import DEFAULT_PRESET, PRESETS

    return f"{one_of(PRESETS)} ({DEFAULT_PRESET} is the default)"


def lessons_text() -> str:
    return f"a built-in lesson ({one_of(h.name for h in builtin_lessons())}) or a lesson .toml " \
           "file"


def criterion_help() -> str:
    from robota_teach.core.khepera.criteria import CRITERIA

    return (f"Khepera: how success is judged: {one_of([*CRITERIA, 'no-collision:N'])} "
            "(default: the lesson's criterion for the competence it evaluates, else "
            "goal-without-collision for a task, no-collision for a behaviour).")


def trigger_help() -> str:
    from robota_teach.core.robota.units import MOVES, POSTURES, SWITCHES

    return (f"Robota: what starts the retrieval: key:K (a key number), touch:SWITCH "
            f"({one_of(SWITCHES)}), show:MOVE ({one_of(MOVES)}) or tilt:POSTURE "
            f"({one_of(POSTURES)}).")


def register(app: typer.Typer) -> None:
    from robota_teach.cli.store_cmds import sessions_list, sessions_show

    session_app.command("list")(sessions_list)
    session_app.command("show")(sessions_show)
    app.add_typer(session_app, name="session")
    # `sessions` is the same group (new, list, show), kept as an alias.
    app.add_typer(session_app, name="sessions", hidden=True)
    app.add_typer(lesson_app, name="lesson")
    app.command("run")(run)
    app.command("evaluate")(evaluate)
    app.command("plot")(plot)


@session_app.command("new")
def session_new(
    ctx: typer.Context,
    name: Annotated[str, typer.Argument(help="Name of the new session.")],
    robot: Annotated[str, typer.Option("--robot", help=f"{robots_text()}.")],
    world: Annotated[
        str | None, typer.Option(
            "--world", help=f"Khepera: {worlds_text()} (default: obstacle-room); wheeled: "
                            f"{arenas_text()} (default: hill-arena).")
    ] = None,
    keys: Annotated[int, typer.Option("--keys", min=1, help="Robota: keyboard size.")] = 8,
    seed: Annotated[int, typer.Option("--seed", help="Seed of every random draw.")] = 0,
    drama: Annotated[str | None, typer.Option(
        "--drama", metavar="PRESET",
        help=f"Robota or wheeled: the DRAMA preset: {presets_text()}: paper has "
             "equations 1-4 as printed, robust the reconstruction the lessons need.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """Start a teaching session for a robot, in a fresh simulated world.

    Example: robota-teach session new k1 --robot khepera --world obstacle-room --seed 3 (or:
    robota-teach session new d1 --robot robota --drama paper)
    """
    module = robot_module(robot)
    store = get_store(ctx, create=True)
    if robot == "khepera":
        if drama is not None:
            raise ValidationError("--drama applies to robota and wheeled sessions only")
        info = module.new_session(store, name, seed, world)
    elif robot == "wheeled":
        info = module.new_session(store, name, seed, world, drama or "robust")
    else:
        if world is not None:
            raise ValidationError("--world applies to khepera and wheeled sessions only")
        info = module.new_session(store, name, seed, keys, drama or "robust")
    if as_json:
        print_json(info.to_dict())
        return
    preset = info.settings.get("drama_preset")
    network = f", DRAMA {preset}" if preset else ""
    say(f"Session {info.name!r} ({info.robot}, seed {info.seed}{network}) created.")


@lesson_app.command("list")
def lesson_list(as_json: JsonFlag = False) -> None:
    """List the built-in lessons and the robot each one teaches.

    Example: robota-teach lesson list --json
    """
    lessons = [h.to_dict() for h in builtin_lessons()]
    if as_json:
        print_json(lessons)
        return
    table = Table("name", "robot", "description")
    for lesson in lessons:
        table.add_row(lesson["name"], lesson["robot"], lesson["description"])
    console.print(table)


@lesson_app.command("run")
def lesson_run(
    ctx: typer.Context,
    lesson: Annotated[str, typer.Argument(help=f"The lesson: {lessons_text()}.")],
    session: Annotated[
        str | None, typer.Option("--session", help="Session name (default: the lesson's).")
    ] = None,
    seed: Annotated[int | None, typer.Option("--seed", help="Override the lesson's seed.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """Teach a lesson with its scripted teacher and print the teaching effort.

    Example: robota-teach lesson run scared-of-light --session sol2 --seed 7
    """
    header = find_lesson(lesson)
    module = robot_module(header.robot)
    store = get_store(ctx, create=True)
    with progress_bar(f"teaching {header.name}") as progress:
        report = module.run_lesson(store, header.path, session, seed, progress=progress)
    if as_json:
        print_json(report)
        return
    render_effort(report)


def run(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="A teaching session.")],
    competence: Annotated[
        str | None, typer.Argument(help="Khepera: competence to run (default: top behaviour).")
    ] = None,
    world: Annotated[str | None, typer.Option(
        "--world", help=f"Khepera: the world to run in, {worlds_text()} (default: the "
                        "session's).")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the run's world.")] = 0,
    steps: Annotated[int | None, typer.Option(
        "--steps", min=1, max=MAX_STEPS,
        help=f"Khepera: step budget, at most {MAX_STEPS:,} (default: the lesson's, else 400; "
             "3 times that with --continuous).")] = None,
    criterion: Annotated[str | None, typer.Option("--criterion", help=criterion_help())] = None,
    continuous: Annotated[bool, typer.Option(
        "--continuous", help="Khepera: run the primitives continuously (no stop after each), as "
                             "after training in the paper.")] = False,
    trigger: Annotated[str | None, typer.Option("--trigger", help=trigger_help())] = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Draw the run to a PNG.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """Execute what a session learned, recording the run as its own stream of events.

    Example: robota-teach run scared-of-light --seed 4 --continuous --plot run.png (a Robota
    session: robota-teach run d1 --trigger key:2)
    """
    store, robot, module = _session_robot(ctx, session)
    if robot == "khepera":
        if trigger is not None:
            raise ValidationError("--trigger applies to a robota session only")
        result = module.run(store, session, competence, world, seed, steps, plot,
                            criterion=criterion, continuous=continuous)
    elif robot == "wheeled":
        if trigger is not None or competence is not None or world is not None \
                or steps is not None:
            raise ValidationError("a wheeled run takes only --seed and --plot")
        _khepera_only(criterion=criterion, continuous=continuous)
        result = module.run(store, session, seed, plot)
    else:
        if trigger is None:
            raise ValidationError("a robota run needs --trigger key:K, touch:SWITCH or show:MOVE")
        if competence is not None or world is not None:
            raise ValidationError("COMPETENCE and --world apply to a khepera session only")
        _khepera_only(criterion=criterion, continuous=continuous)
        result = module.run(store, session, trigger, plot)
    render_result(result, as_json)


def evaluate(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="A teaching session.")],
    competence: Annotated[
        str | None, typer.Argument(help="Khepera: competence (default: top behaviour).")
    ] = None,
    trials: Annotated[int, typer.Option(
        "--trials", min=1, max=MAX_TRIALS,
        help=f"Khepera: random worlds, at most {MAX_TRIALS:,}.")] = 50,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the random worlds.")] = 0,
    criterion: Annotated[str | None, typer.Option("--criterion", help=criterion_help())] = None,
    steps: Annotated[int | None, typer.Option(
        "--steps", min=1, max=MAX_STEPS,
        help=f"Khepera: step budget per trial, at most {MAX_STEPS:,} (default: the lesson's, "
             "else the criterion's; 3 times that with --continuous).")] = None,
    continuous: Annotated[bool, typer.Option(
        "--continuous", help="Khepera: run the primitives continuously (no stop after each).")]
    = False,
    jobs: Annotated[int, typer.Option(
        "--jobs", "-j", min=1, max=MAX_JOBS,
        help="Khepera: trials run in parallel by joblib; the results are identical to --jobs 1.")]
    = 1,
    world: Annotated[str | None, typer.Option(
        "--world", help=f"Khepera: the world the trials are random variants of, {worlds_text()} "
                        "(default: the lesson's, else the session's).")] = None,
    keep: Annotated[bool, typer.Option(
        "--keep", help="Khepera: store every trial as a run session with its trajectory.")]
    = False,
    as_json: JsonFlag = False,
) -> None:
    """Measure what a session learned: success rate over trials.

    With --keep every trial is stored as a run, which `plot` draws again.

    Example: robota-teach evaluate scared-of-light --trials 20 --seed 100 --jobs 2
    """
    store, robot, module = _session_robot(ctx, session)
    if robot == "khepera":
        with trial_bar(f"evaluating {session}") as progress:
            result = module.evaluate(store, session, competence, trials, seed, keep,
                                     criterion=criterion, steps=steps, continuous=continuous,
                                     jobs=jobs, world=world, progress=progress)
        if not as_json:
            render_mapping(readable_evaluation(result))
            return
    else:
        if keep:
            raise ValidationError("--keep applies to a khepera session; record a run with "
                                  "`run`")
        _khepera_only(criterion=criterion, steps=steps, continuous=continuous, world=world,
                      jobs=None if jobs == 1 else jobs)
        if competence is not None:
            raise ValidationError("COMPETENCE applies to a khepera session only")
        result = module.evaluate(store, session)
    render_result(result, as_json)


def readable_evaluation(result: dict[str, Any]) -> dict[str, Any]:
    """An evaluation for people: the criteria list left to --help, failures summarised."""
    out = {k: v for k, v in result.items() if k not in ("criteria", "failures")}
    interval = result.get("success_interval")
    if interval:
        out["success_interval"] = interval_text(interval)
    failures = result.get("failures", [])
    if failures:
        first = "; ".join(f"trial {f['trial']}: {f['reason']}" for f in failures[:3])
        more = f" (and {len(failures) - 3} more)" if len(failures) > 3 else ""
        out["failures"] = first + more
    return out


def _khepera_only(**options: Any) -> None:
    given = [name for name, value in options.items() if value not in (None, False)]
    if given:
        flags = ", ".join(f"--{name}" for name in given)
        raise ValidationError(f"{flags} applies to a khepera session only")


@contextmanager
def trial_bar(label: str) -> Iterator[Callable[[int, int], None]]:
    """A progress bar of trials done, on stderr (shown only on a terminal)."""
    with progress_bar(label) as update:
        yield lambda done, total: update("trials", done, total)


def plot(
    ctx: typer.Context,
    run: Annotated[str, typer.Argument(
        help="A recorded run, such as SESSION.run1 (`sessions list` shows them).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Image file to write (PNG).")],
    as_json: JsonFlag = False,
) -> None:
    """Draw a recorded run again from its stored trajectory (the figure of `run --plot`).

    Example: robota-teach plot scared-of-light.run1 -o path.png
    """
    from robota_teach.app.runs import plot_run

    result = plot_run(get_store(ctx, create=False), run, output)
    if as_json:
        print_json(result)
    else:
        console.print(f"Drew run {result['run']!r} to {result['plot']}.")


def _session_robot(ctx: typer.Context, session: str) -> tuple[EventStore, str, ModuleType]:
    """The store, the session's robot kind and the application module that drives it."""
    store = get_store(ctx, create=False)
    robot = store.get_session(session).robot
    return store, robot, robot_module(robot)


def render_result(result: dict[str, Any], as_json: bool) -> None:
    if as_json:
        print_json(result)
    else:
        render_mapping(result)


@contextmanager
def progress_bar(label: str) -> Iterator[ProgressFn]:
    """A live progress display on stderr when it is a terminal; the callback takes (stage,
    done, total). Elsewhere nothing is drawn (so an error stays one line)."""
    if not err_console.is_terminal:
        yield lambda stage, done, total: None
        return
    with Progress(
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=err_console, transient=True,
    ) as bar:
        task = bar.add_task(label, total=None)

        def update(stage: str, done: int, total: int) -> None:
            bar.update(task, description=f"{label}: {stage}", completed=done, total=total or None)

        yield update


def render_effort(report: dict[str, Any]) -> None:
    console.print(f"Lesson {report.get('lesson')!r} taught in session {report.get('session')!r}.")
    budget = report.get("budget")
    effort = report.get("effort", {})
    if budget:
        console.print(budget_table(budget))
    elif effort and all(isinstance(v, dict) for v in effort.values()):
        columns = sorted({k for v in effort.values() for k in v})
        table = Table("competence", *columns, title="teaching effort")
        for name, row in effort.items():
            table.add_row(name, *(str(row.get(c, "")) for c in columns))
        console.print(table)
    skip = ("effort", "lesson", "session", "budget") if budget else ("effort", "lesson", "session")
    rest = {k: v for k, v in report.items() if k not in skip}
    if effort and not all(isinstance(v, dict) for v in effort.values()):
        rest["effort"] = effort
    render_mapping(rest)


def budget_table(budget: dict[str, dict[str, Any]]) -> Table:
    """Per competence: episodes, scaffolds, episodes per scaffold and moulds (the paper's terms:
    its Tidy Up took 7 steps, at most 3 scaffolds per task, at most 15 episodes per scaffold)."""
    table = Table("competence", "level", "episodes", "scaffolds", "episodes per scaffold",
                  "moulds", title="teaching budget")
    for name, row in budget.items():
        per = row.get("episodes_per_scaffold", [])
        table.add_row(name, str(row.get("level", "")), str(row.get("episodes", "")),
                      str(row.get("scaffolds", "")), ", ".join(str(n) for n in per),
                      str(row.get("moulds", "")))
    return table


def render_mapping(data: dict[str, Any]) -> None:
    """A result as a two-column table of words (``--json`` gives the data itself)."""
    from robota_teach.cli.render import field_text, value_text

    table = Table("field", "value", show_header=False)
    for key, value in data.items():
        table.add_row(field_text(key), escape(value_text(value)))
    console.print(table)
