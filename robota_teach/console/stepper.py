"""Pause, step and stop for a competence executing in a worker thread.

The execution calls :meth:`Stepper.proceed` after every primitive (from its thread); the screen
calls :meth:`toggle_pause`, :meth:`step` and :meth:`stop` (from the UI thread). While running,
``pace`` seconds pass between primitives so the teacher can watch (none in tests); while
paused, each :meth:`step` lets exactly one more primitive run.
"""

from __future__ import annotations

import threading


class Stepper:
    def __init__(self, paused: bool, pace: float) -> None:
        self._cond = threading.Condition()
        self.paused = paused
        self.pace = pace
        self.stopping = False
        self.steps = 0  # primitives executed so far
        self._permits = 0
        self._waiting = False
        self.finished = False

    def proceed(self) -> bool:
        """Called after each primitive: block while paused; False once asked to stop."""
        with self._cond:
            self.steps += 1
            if not self.paused and self.pace > 0 and not self.stopping:
                self._cond.wait(timeout=self.pace)  # a pause, step or stop cuts it short
            while self.paused and not self._permits and not self.stopping:
                self._waiting = True
                self._cond.notify_all()
                self._cond.wait()
            self._waiting = False
            if self._permits:
                self._permits -= 1
            return not self.stopping

    def toggle_pause(self) -> None:
        with self._cond:
            self.paused = not self.paused
            self._cond.notify_all()

    def step(self) -> None:
        """Let one more primitive run (when paused)."""
        with self._cond:
            if self.paused:
                self._permits += 1
                self._cond.notify_all()

    def stop(self) -> None:
        with self._cond:
            self.stopping = True
            self._cond.notify_all()

    def finish(self) -> None:
        """Called by the execution's thread when it has ended (however it ended)."""
        with self._cond:
            self.finished = True
            self._cond.notify_all()

    def wait_idle(self, timeout: float) -> bool:
        """Block until the execution waits for a step or has ended (for tests driving it)."""
        with self._cond:
            return self._cond.wait_for(
                lambda: self.finished or (self._waiting and not self._permits), timeout)
