"""The live teaching console (``robota-teach teach SESSION``), built on Textual.

Importing this package does not import Textual; :func:`run_console` does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from robota_teach.storage.store import EventStore

INSTALL_HINT = "pip install 'robota-teach[console]'"


def textual_available() -> bool:
    import importlib.util

    return importlib.util.find_spec("textual") is not None


def run_console(store: EventStore, session: str) -> None:
    """Open the console on ``session`` until the teacher quits."""
    from robota_teach.console.app import TeachApp

    TeachApp(store, session).run()
