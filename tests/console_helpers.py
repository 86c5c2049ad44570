"""Driving the teaching console with Textual's pilot, and comparing what it stored."""

from __future__ import annotations

import asyncio
import json
from collections.abc import Awaitable, Callable, Sequence
from pathlib import Path
from typing import Any

from robota_teach.app.database import open_store
from robota_teach.console.app import TeachApp
from robota_teach.storage.store import EventStore
from tests.cli_helpers import ok

Step = str | Callable[[Any], Awaitable[None] | None]
SIZE = (80, 24)


def typed(text: str) -> list[str]:
    """The key presses that replace a dialog field's text with ``text``."""
    return ["home", "ctrl+k", *[_key(ch) for ch in text]]


def _key(ch: str) -> str:
    return {" ": "space", ".": "full_stop", ",": "comma", "-": "minus", "_": "underscore",
            ">": "greater_than_sign"}.get(ch, ch)


def form(*values: str) -> list[str]:
    """Fill a form dialog's fields in order (Enter after each; the last submits)."""
    keys: list[str] = []
    for value in values:
        keys += [*typed(value), "enter"]
    return keys


def choose(index: int) -> list[str]:
    """Pick option ``index`` (from 0) of a choice dialog."""
    return ["down"] * index + ["enter"]


def drive(db: Path, session: str, steps: Sequence[Step], *, size: tuple[int, int] = SIZE,
          screenshot: Path | None = None) -> str | None:
    """Open the console on ``session``, press ``steps`` in order, and return an SVG of the
    screen when ``screenshot`` is set (also written there)."""

    async def scenario() -> str | None:
        store = open_store(str(db))
        try:
            app = TeachApp(store, session, realtime=False)
            async with app.run_test(size=size) as pilot:
                for step in steps:
                    if isinstance(step, str):
                        await pilot.press(step)
                        await pilot.pause()  # let a dialog close before the next key
                    else:
                        outcome = step(app)
                        if outcome is not None:
                            await outcome
                        await pilot.pause()
                await pilot.pause()
                svg = app.export_screenshot() if screenshot is not None else None
            return svg
        finally:
            store.close()

    return asyncio.run(scenario())


async def settled(app: Any) -> None:
    """Wait until a watched execution waits for its next step, or has ended and been shown."""
    stepper = getattr(app.screen, "stepper", None)
    if stepper is not None:
        assert await asyncio.to_thread(stepper.wait_idle, 60.0), "the execution hung"
        if stepper.finished:
            await app.workers.wait_for_complete()


def rows(db: Path, session: str) -> list[tuple[int, str, int, str, int]]:
    """The stream as stored, wall-clock times aside: (version, type, schema, payload, tick)."""
    with EventStore.open(str(db)) as store:
        return [(r.version, r.event_type, r.schema_version, r.payload, r.tick)
                for r in store.read_raw(session)]


def verified(db: Path, session: str) -> None:
    """``replay --verify`` and ``check`` both pass."""
    replay = json.loads(ok(db, "replay", session, "--verify", "--json"))
    assert replay["ok"], replay
    check = json.loads(ok(db, "check", "--json"))
    assert check["ok"], check
