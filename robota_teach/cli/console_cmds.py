"""``teach SESSION``: the live teaching console. Textual is imported only when it runs."""

from __future__ import annotations

from typing import Annotated

import typer

from robota_teach.cli.context import get_store
from robota_teach.core.errors import ValidationError


def register(app: typer.Typer) -> None:
    app.command("teach")(teach)


def teach(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="A khepera or robota teaching session.")],
) -> None:
    """Teach SESSION by hand in a live terminal console; press ? in it for the keys.

    Every key press is one teaching act, stored as it happens, with the same events as the
    matching command (mould, learn, goal, scaffold, press, touch, wait, ...).

    Example: robota-teach session new k1 --robot khepera && robota-teach teach k1
    """
    from robota_teach.console import INSTALL_HINT, run_console, textual_available

    if not textual_available():
        raise ValidationError(f"the console needs Textual, which is not installed: "
                              f"{INSTALL_HINT}")
    run_console(get_store(ctx, create=False), session)
