"""A console killed with SIGKILL mid-teaching leaves every acknowledged act stored and the
database sound (``check`` and ``replay --verify`` pass)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from robota_teach.storage.store import EventStore
from tests.console_helpers import ok, verified

pytest.importorskip("textual")

ROOT = Path(__file__).resolve().parent.parent
SETUP = {
    "khepera": [("session", "new", "s", "--robot", "khepera", "--seed", "5"),
                ("learn", "s", "start", "--level", "task", "--label", "Roam")],
    "robota": [("session", "new", "s", "--robot", "robota", "--seed", "5")],
}
ACKS = 8


@pytest.mark.slow
@pytest.mark.parametrize("robot", sorted(SETUP))
def test_a_console_killed_mid_teaching_keeps_every_acknowledged_act(robot: str,
                                                                    tmp_path: Path) -> None:
    db = tmp_path / "kill.db"
    for command in SETUP[robot]:
        ok(db, *command)
    child = subprocess.Popen(
        [sys.executable, "-m", "tests.console_kill_driver", str(db), "s", robot],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    acknowledged: list[int] = []
    try:
        assert child.stdout is not None
        for line in child.stdout:
            acknowledged.append(int(line.split()[1]))
            if len(acknowledged) == ACKS:
                os.kill(child.pid, signal.SIGKILL)  # while it goes on pressing keys
                break
    finally:
        if child.poll() is None:
            child.kill()
        child.wait(timeout=60)
    assert len(acknowledged) == ACKS, child.stderr.read() if child.stderr else ""
    assert child.returncode == -signal.SIGKILL
    with EventStore.open(str(db)) as store:
        assert store.stream_version("s") >= acknowledged[-1]
    verified(db, "s")
