"""The Khepera screen: the arena, the state, the hierarchy, the log, and a key per act."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rich.align import Align
from rich.console import RenderableType
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.screen import Screen
from textual.widget import Widget
from textual.widgets import Footer, Static
from textual.worker import Worker, WorkerState

from robota_teach.app.live import ExecutionStep
from robota_teach.app.live_khepera import hierarchy_summary
from robota_teach.console import khepera_view as view
from robota_teach.console.dialogs import ChoiceDialog, FormDialog, HelpDialog
from robota_teach.console.events_log import EventLog, stored_message
from robota_teach.console.khepera_forms import SCAFFOLDS, scaffold_details, scaffold_fields
from robota_teach.console.stepper import Stepper
from robota_teach.console.teaching import ActResult, KheperaTeaching
from robota_teach.core.errors import RobotaTeachError
from robota_teach.core.khepera.competences import PRIMITIVES
from robota_teach.sim.khepera import Pose

MOTION_KEYS = {"up": "forward", "w": "forward", "down": "backward", "s": "backward",
               "left": "turn_left", "a": "turn_left", "right": "turn_right", "d": "turn_right",
               "r": "raise_arm", "f": "lower_arm", "o": "open_gripper", "c": "close_gripper"}

LEGEND = [
    ("↑ w / ↓ s", "mould forward / backward"),
    ("← a / → d", "mould turn_left / turn_right"),
    ("r / f", "raise_arm / lower_arm"),
    ("o / c", "open_gripper / close_gripper"),
    ("t", "toggle continuous moulding"),
    ("l", "learn start (level, label)"),
    ("e", "learn stop (end the episode)"),
    ("g", "goal: this state is the task's goal"),
    ("n", "negative example: wrong action, correction"),
    ("k", "mould a learned competence"),
    ("x", "execute a competence, step by step"),
    ("space / . / Esc", "execution: pause or run / one step / stop"),
    ("m", "scaffold: objects, lamp, robot, containers"),
    ("u", "undo the last act (a retraction)"),
    ("?", "this legend"),
    ("q", "quit (every act is already stored)"),
]

EXECUTION_PACE = 0.05
"""Seconds between two primitives of a watched execution (one Khepera tick)."""


CSS = """
KheperaScreen { layout: vertical; }
#status { height: 2; background: $boost; padding: 0 1; text-wrap: nowrap;
          text-overflow: ellipsis; }
#top { height: 14; }
#arena { width: 1fr; }
#state { width: 30; border: round $secondary; padding: 0 1; }
#bottom { height: 1fr; min-height: 5; }
#hierarchy { width: 1fr; border: round $secondary; padding: 0 1; text-wrap: nowrap;
             text-overflow: ellipsis; }
#log { width: 1fr; border: round $secondary; overflow-x: hidden;
       scrollbar-size-vertical: 1; }
"""


class ArenaView(Widget):
    """The arena, redrawn to whatever size the layout gives it."""

    def __init__(self, teaching: KheperaTeaching, trace: list[Pose], **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.teaching, self.trace = teaching, trace

    def render(self) -> RenderableType:
        width, height = self.size.width, self.size.height
        if width < 4 or height < 3:
            return Text("")
        arena = view.draw_arena(self.teaching.sim.spec, self.trace, width, height)
        return Align.center(arena, vertical="middle")


class KheperaScreen(Screen[None]):
    DEFAULT_CSS = CSS
    BINDINGS = [
        *(Binding(key, f"mould('{action}')", action, show=False)
          for key, action in MOTION_KEYS.items()),
        Binding("t", "toggle_continuous", "continuous", show=False),
        Binding("l", "learn_start", "learn"),
        Binding("e", "learn_stop", "stop"),
        Binding("g", "goal", "goal"),
        Binding("n", "negative", "negative", show=False),
        Binding("k", "mould_competence", "competence", show=False),
        Binding("m", "scaffold", "scaffold"),
        Binding("x", "execute", "execute"),
        Binding("space", "pause", "pause", show=False),
        Binding("full_stop", "step", "step", show=False),
        Binding("escape", "stop", "stop", show=False),
        Binding("u", "undo", "undo"),
        Binding("question_mark", "help", "keys"),
        Binding("q", "quit", "quit"),
    ]

    def __init__(self, teaching: KheperaTeaching, realtime: bool = True) -> None:
        super().__init__()
        self.teaching = teaching
        self.realtime = realtime
        self.stepper: Stepper | None = None  # while a competence executes
        self.executing = ""
        self.executed = 0  # primitives it has run
        self.trace: list[Pose] = [teaching.sim.pose]
        self.continuous = False
        self.changed: set[str] = set()
        self.message = Text("Press ? for the keys.", "grey70")

    # ---- layout ----------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        yield Static(id="status")
        with Horizontal(id="top"):
            yield ArenaView(self.teaching, self.trace, id="arena")
            yield Static(id="state")
        with Horizontal(id="bottom"):
            yield Static(id="hierarchy")
            yield EventLog(id="log")
        yield Footer()

    def on_mount(self) -> None:
        self.query_one("#state").border_title = "state"
        self.query_one("#hierarchy").border_title = "competences"
        log = self.query_one("#log", EventLog)
        log.border_title = "events stored"
        for stored in self.teaching.recent(8):
            log.add(stored)
        self.refresh_panels()

    def refresh_panels(self) -> None:
        t = self.teaching
        self.query_one("#status", Static).update(self.status_text())
        readings = t.sim.sensors()
        self.query_one("#state", Static).update(
            view.draw_state(t.state, self.changed, readings["ir_proximity"]))
        self.query_one("#hierarchy", Static).update(
            view.draw_hierarchy(hierarchy_summary(t.hierarchy, weights=2)))
        self.query_one("#arena", ArenaView).refresh()

    def status_text(self) -> Text:
        t, h = self.teaching, self.teaching.hierarchy
        mode = "TRAIN" if h.active else "INTERMEDIATE"
        if self.stepper is not None:
            mode = "EXECUTE PAUSED" if self.stepper.paused else "EXECUTE"
        line = Text(no_wrap=True, overflow="ellipsis")
        line.append(f"{t.name} ", "bold")
        line.append(f"{mode} ", "bold magenta" if self.stepper else
                    "bold green" if h.active else "bold cyan")
        if self.stepper is not None:
            line.append(f"{self.executing} step {self.executed} ")
        elif h.active:
            line.append(f"{h.active} ({h.active_level}) ")
        line.append(f"tick {t.sim.tick} ", "grey70")
        if self.continuous:
            line.append("continuous ", "bold yellow")
        line.append(view.pose_line(t.sim.pose), "grey70")
        line.append("\n")
        sensors = t.sim.sensors()
        line.append(view.gripper_line(t.sim.spec, sensors["arm_up"], sensors["gripper_open"]),
                    "grey70")
        line.append("  ")
        line.append_text(self.message)
        return line

    # ---- carrying out acts ------------------------------------------------------------------
    def act(self, call: Callable[[], ActResult]) -> ActResult | None:
        """Run one act; show what it stored, or the error (nothing stored then)."""
        if self.stepper is not None:
            self.message = Text(f"executing {self.executing}: Esc stops it first", "yellow")
            self.refresh_panels()
            return None
        try:
            result = call()
        except RobotaTeachError as exc:
            self.show_error(exc)
            return None
        self.show_result(result)
        return result

    def show_error(self, exc: BaseException) -> None:
        self.message = Text(f"Error: {exc}", "bold red")
        self.changed = set()
        self.refresh_panels()

    def show_result(self, result: ActResult) -> None:
        log = self.query_one("#log", EventLog)
        for stored in result.stored:
            log.add(stored)
        self.trace.append(self.teaching.sim.pose)
        self.changed = set(result.changed)
        if result.warnings:
            self.message = Text("; ".join(result.warnings), "bold red")
        else:
            self.message = stored_message(result)
        self.refresh_panels()

    def action_mould(self, action: str) -> None:
        self.act(lambda: self.teaching.mould(action, self.continuous))

    def action_toggle_continuous(self) -> None:
        self.continuous = not self.continuous
        self.message = Text(f"moulding {'continuous' if self.continuous else 'discrete'}",
                            "grey70")
        self.refresh_panels()

    def action_learn_start(self) -> None:
        def start(answer: dict[str, str] | None) -> None:
            if answer:
                self.act(lambda: self.teaching.learn_start(answer["level"], answer["label"]))

        self.app.push_screen(FormDialog("learn start", [
            ("level", "level (sequence, task or behaviour)", "task"),
            ("label", "label of the competence", ""),
        ]), start)

    def action_learn_stop(self) -> None:
        self.act(self.teaching.learn_stop)

    def action_goal(self) -> None:
        self.act(self.teaching.goal)

    def action_negative(self) -> None:
        actions = ", ".join(self.teaching.hierarchy.actions())

        def mark(answer: dict[str, str] | None) -> None:
            if answer:
                self.act(lambda: self.teaching.negative(answer["rejected"], answer["action"],
                                                        self.continuous))

        self.app.push_screen(FormDialog("negative example", [
            ("rejected", "the action that is wrong here", ""),
            ("action", "what to do instead", ""),
        ], hint=f"actions: {actions}"), mark)

    def action_mould_competence(self) -> None:
        learned = [a for a in self.teaching.hierarchy.actions() if a not in PRIMITIVES]
        if not learned:
            self.message = Text("nothing learned yet", "yellow")
            self.refresh_panels()
            return

        def run(choice: str | None) -> None:
            if choice:
                self.action_mould(choice)

        self.app.push_screen(ChoiceDialog("mould a competence", [(a, a) for a in learned]),
                             run)

    def action_scaffold(self) -> None:
        self.app.push_screen(ChoiceDialog("scaffold", SCAFFOLDS), self._scaffold_form)

    def _scaffold_form(self, change: str | None) -> None:
        if change in ("lamp-on", "lamp-off"):
            on = change == "lamp-on"
            self.act(lambda: self.teaching.scaffold("lamp", {"on": on}))
            return
        fields = scaffold_fields(change, self.teaching)
        if change is None or fields is None:
            return

        def apply(answer: dict[str, str] | None) -> None:
            if answer is not None:
                self.act(lambda: self.teaching.scaffold(change, scaffold_details(change,
                                                                                 answer)))

        self.app.push_screen(FormDialog(f"scaffold {change}", fields), apply)

    def action_undo(self) -> None:
        self.act(self.teaching.undo)

    # ---- executing a competence step by step ------------------------------------------------
    def action_execute(self) -> None:
        learned = [a for a in self.teaching.hierarchy.actions() if a not in PRIMITIVES]
        if self.stepper is not None:
            return
        if not learned:
            self.message = Text("nothing learned yet to execute", "yellow")
            self.refresh_panels()
            return

        def start(choice: str | None) -> None:
            if choice:
                self.start_execution(choice)

        self.app.push_screen(ChoiceDialog("execute, step by step", [(a, a) for a in learned],
                                          hint="space: pause/run  .: one step  Esc: stop"),
                             start)

    def start_execution(self, action: str) -> None:
        """Run ``action`` in a worker thread, one primitive at a time (paused in tests)."""
        self.stepper = Stepper(paused=not self.realtime,
                               pace=EXECUTION_PACE if self.realtime else 0.0)
        self.executing, self.executed = action, 0
        self.message = Text("space: pause/run  .: one step  Esc: stop", "grey70")
        self.refresh_panels()
        continuous, stepper = self.continuous, self.stepper

        def execute() -> ActResult:
            try:
                return self.teaching.execute(action, continuous, self._watch)
            finally:
                stepper.finish()

        self.run_worker(execute, thread=True, exclusive=True, group="execute")

    def _watch(self, step: ExecutionStep) -> bool:
        """After each primitive (in the worker thread): show it, then wait for the stepper."""
        stepper = self.stepper
        assert stepper is not None
        self.app.call_from_thread(self._show_step, step)
        return stepper.proceed()

    def _show_step(self, step: ExecutionStep) -> None:
        self.executed = step.index
        self.trace.append(Pose(step.pose.x, step.pose.y, step.pose.heading))
        chain = " > ".join(step.chain)
        self.message = Text(f"{chain}" + ("  blocked" if step.collided else ""),
                            "bold red" if step.collided else "magenta")
        self.changed = set()
        self.refresh_panels()

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        if event.worker.group != "execute" or event.state not in (
                WorkerState.SUCCESS, WorkerState.ERROR):
            return
        self.stepper = None
        result = event.worker.result
        if event.state == WorkerState.SUCCESS and isinstance(result, ActResult):
            self.show_result(result)
        else:
            self.show_error(event.worker.error or RuntimeError("the execution failed"))

    def action_pause(self) -> None:
        if self.stepper is not None:
            self.stepper.toggle_pause()
            self.refresh_panels()

    def action_step(self) -> None:
        if self.stepper is not None:
            self.stepper.step()

    def action_stop(self) -> None:
        if self.stepper is not None:
            self.stepper.stop()

    def action_help(self) -> None:
        self.app.push_screen(HelpDialog("Khepera keys", LEGEND))

    def action_quit(self) -> None:
        self.stop_execution()
        self.app.exit()

    def on_unmount(self) -> None:
        self.stop_execution()

    def stop_execution(self) -> None:
        """An execution cut short by quitting is stored with the steps it ran (stopped)."""
        if self.stepper is not None:
            self.stepper.stop()
