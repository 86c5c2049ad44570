"""The ``robota-teach`` command: teach robots by demonstration and inspect what they learned."""

from __future__ import annotations

from typing import Annotated

import typer

from robota_teach.cli import (
    console_cmds,
    demo_cmds,
    episodes_cmds,
    khepera_cmds,
    maintenance_cmds,
    memory_cmds,
    robota_cmds,
    store_cmds,
    teach_cmds,
)
from robota_teach.cli.context import DB_ENV, DEFAULT_DB
from robota_teach.cli.framework import VersionFlag, new_typer

app = new_typer(
    "Teach robots by demonstration, keep every teaching act as an event, and inspect, diff "
    "and replay what they learned."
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


for module in (demo_cmds, teach_cmds, khepera_cmds, robota_cmds, memory_cmds,
               maintenance_cmds, episodes_cmds, store_cmds, console_cmds):
    module.register(app)
