"""A console run headless in a child process, pressing keys until it is killed.

Usage: python -m tests.console_kill_driver DB SESSION ROBOT. After every key press that stored
an act it prints ``ack VERSION``: the stream version the console then shows as stored.
"""

from __future__ import annotations

import asyncio
import sys

from robota_teach.app.database import open_store
from robota_teach.console.app import TeachApp

KEYS = {"khepera": ["up", "left", "up", "right", "d", "w"],
        "robota": ["a", "3", "full_stop", "m", "d", "4"]}


async def press_forever(db: str, session: str, robot: str) -> None:
    store = open_store(db)
    app = TeachApp(store, session, realtime=robot == "robota")
    async with app.run_test(size=(80, 24)) as pilot:
        shown = app.screen.teaching.version  # type: ignore[attr-defined]
        n = 0
        while True:
            await pilot.press(KEYS[robot][n % len(KEYS[robot])])
            await pilot.pause()
            n += 1
            version = app.screen.teaching.version  # type: ignore[attr-defined]
            if version != shown:
                shown = version
                print(f"ack {version}", flush=True)


if __name__ == "__main__":
    asyncio.run(press_forever(*sys.argv[1:4]))
