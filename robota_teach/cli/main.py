"""The ``robota-teach`` command: teach robots by demonstration and inspect what they learned.

Commands are named in ``COMMANDS`` and their modules imported only when one is used (see
``cli.lazy``), so ``--help`` and ``--version`` answer at once. A command module defines its
commands in ``register(app)``; a new top-level command needs its line here too.
"""

from __future__ import annotations

from typing import Annotated

import typer

from robota_teach.cli.context import DB_ENV, DEFAULT_DB
from robota_teach.cli.framework import HELP_OPTIONS, VersionFlag
from robota_teach.cli.lazy import LazyCommand, LazyGroup

_TABLE = (
    ("demo", "demo_cmds",
     "Teach both robots every built-in experiment, run and evaluate them, and summarise."),
    ("run", "teach_cmds",
     "Execute what a session learned, recording the run as its own stream of events."),
    ("evaluate", "teach_cmds", "Measure what a session learned: success rate over trials."),
    ("plot", "teach_cmds",
     "Draw a recorded run again from its stored trajectory (the figure of `run --plot`)."),
    ("report", "report_cmds",
     "Write an HTML report per session: effort, memory, evaluation, the paper beside ours."),
    ("status", "status_cmds",
     "Where a teaching session is now: pose and named state, or the doll; what it learned."),
    ("mould", "khepera_cmds",
     "Move the robot through ACTION (recorded as a moulding step while learning)."),
    ("learn", "khepera_cmds",
     "Start learning a competence (new, or more episodes of an existing one), or stop."),
    ("goal", "khepera_cmds", "Mark the current state as a goal of the task being learned."),
    ("negative", "khepera_cmds",
     "Negative example: in the current state REJECTED is wrong, do ACTION instead."),
    ("scaffold", "khepera_cmds",
     "Change the environment around the robot (every change is recorded)."),
    ("press", "robota_cmds", "Press KEY on the doll's keyboard."),
    ("touch", "robota_cmds", "Touch one of the doll's switches."),
    ("show", "robota_cmds",
     "Make a movement in front of the doll (it mirrors it through its predefined wiring)."),
    ("tilt", "robota_cmds", "Tilt the doll (upright <-> lying)."),
    ("record", "robota_cmds", "Record the sound slot of KEY (TEXT stands for the recording)."),
    ("wait", "robota_cmds",
     "Let TICKS ticks pass (the robots keep acting on what they sense and retrieve)."),
    ("radio", "wheeled_cmds",
     "Say WORD over the radio: the learner hears it; an action word also drives the teacher."),
    ("drive", "wheeled_cmds", "Drive the teacher robot without a word; the learner follows it."),
    ("rebuild", "maintenance_cmds", "Rebuild learned memories from scratch, from the event log."),
    ("retract", "maintenance_cmds",
     "Forget a bad demonstration: its events stay in the log but leave the memory."),
    ("restore", "maintenance_cmds", "Undo a retraction."),
    ("check", "maintenance_cmds",
     "Verify the database: positions, versions, payloads, memories, and replays."),
    ("replay", "maintenance_cmds",
     "Re-execute a session's teaching commands in a fresh simulator, from its recorded seed."),
    ("undo", "episodes_cmds",
     "Take back the last teaching act (a mould, goal, scaffold, key press, radio word, "
     "drive, ...); repeat to walk back further. `redo` brings it back."),
    ("redo", "episodes_cmds",
     "Bring back the last act `undo` took, until something new is taught."),
    ("init", "store_cmds", "Create the database (or upgrade an older one in place)."),
    ("export", "store_cmds",
     "Export a session: JSON Lines for `import`, or step rows for other tools."),
    ("import", "store_cmds",
     "Import an exported session: all of it, or nothing if it conflicts or is malformed."),
    ("teach", "console_cmds",
     "Teach SESSION by hand in a live terminal console; press ? in it for the keys."),
    ("session", "teach_cmds",
     "Create, list and show teaching sessions and recorded runs (`sessions` is the same group)."),
    ("lesson", "teach_cmds", "List and run built-in or user-written lessons."),
    ("drama", "robota_cmds",
     "Show, diff, erase, export and load a Robota or wheeled session's DRAMA network."),
    ("episodes", "episodes_cmds",
     "List a teaching session's episodes, and drop or restore them by number."),
    ("memory", "memory_cmds", "Show, query, diff, export, import and classify kNN memory tables."),
    ("sessions", "teach_cmds",
     "Create, list and show teaching sessions and recorded runs (`sessions` is the same group)."),
    ("events", "store_cmds", "List the event log: every stored event in position order."),
)
ALIASES = {"sessions"}  # another name of a listed command, not listed itself
COMMANDS = {name: LazyCommand(f"robota_teach.cli.{module}", text, name not in ALIASES)
            for name, module, text in _TABLE}


class RootGroup(LazyGroup):
    table = COMMANDS


app = typer.Typer(
    cls=RootGroup,
    help="Teach robots by demonstration, keep every teaching act as an event, and inspect, "
         "diff and replay what they learned.\n\n"
         "Example: robota-teach session new k1 --robot khepera && robota-teach mould k1 forward",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=True,
    rich_markup_mode=None,
    context_settings={"help_option_names": HELP_OPTIONS},
)


@app.callback()
def main(
    ctx: typer.Context,
    db: Annotated[
        str | None,
        typer.Option(
            "--db", envvar=DB_ENV, metavar="PATH|URL",
            help=f"SQLite file or SQLAlchemy URL [default: ./{DEFAULT_DB}]",
        ),
    ] = None,
    version: VersionFlag = False,
) -> None:
    ctx.obj = {"db": db}
