"""The Khepera screen: the arena, the state, the hierarchy, the log, and a key per act."""

from __future__ import annotations

import math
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

from robota_teach.console import khepera_view as view
from robota_teach.console.dialogs import ChoiceDialog, FormDialog, HelpDialog
from robota_teach.console.events_log import EventLog, stored_message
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
    ("m", "scaffold: objects, lamp, robot, containers"),
    ("?", "this legend"),
    ("q", "quit (every act is already stored)"),
]

SCAFFOLDS = [
    ("object-place", "place an object"),
    ("object-remove", "remove an object"),
    ("lamp-on", "switch the lamp on"),
    ("lamp-off", "switch the lamp off"),
    ("robot-move", "move the robot"),
    ("container-place", "place a container"),
    ("container-remove", "remove a container"),
]

CSS = """
KheperaScreen { layout: vertical; }
#status { height: 2; background: $boost; padding: 0 1; }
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
        Binding("u", "undo", "undo", show=False),
        Binding("question_mark", "help", "keys"),
        Binding("q", "quit", "quit"),
    ]

    def __init__(self, teaching: KheperaTeaching) -> None:
        super().__init__()
        self.teaching = teaching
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
        self.query_one("#hierarchy", Static).update(view.draw_hierarchy(t.hierarchy))
        self.query_one("#arena", ArenaView).refresh()

    def status_text(self) -> Text:
        t, h = self.teaching, self.teaching.hierarchy
        mode = "TRAIN" if h.active else "INTERMEDIATE"
        line = Text()
        line.append(f"{t.name} ", "bold")
        line.append(f"{mode} ", "bold green" if h.active else "bold cyan")
        if h.active:
            line.append(f"{h.active} ({h.active_level}) ")
        line.append(f"tick {t.sim.tick} ", "grey70")
        line.append("continuous " if self.continuous else "discrete ", "grey70")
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
        try:
            result = call()
        except RobotaTeachError as exc:
            self.message = Text(f"Error: {exc}", "bold red")
            self.changed = set()
            self.refresh_panels()
            return None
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
        return result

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
        self.message = Text("undo is not available yet", "yellow")
        self.refresh_panels()

    def action_help(self) -> None:
        self.app.push_screen(HelpDialog("Khepera keys", LEGEND))

    def action_quit(self) -> None:
        self.app.exit()


def scaffold_fields(change: str | None, teaching: KheperaTeaching
                    ) -> list[tuple[str, str, str]] | None:
    """The form of a scaffold change, prefilled from the world as it is."""
    pose = teaching.sim.pose
    spec = teaching.sim.spec
    ahead_x = pose.x + 8.0 * math.cos(pose.heading)
    ahead_y = pose.y + 8.0 * math.sin(pose.heading)
    if change == "object-place":
        return [("id", "object id", f"obj-{len(spec.objects) + 1}"),
                ("material", "material (plastic or copper)", "plastic"),
                ("x", "x (cm)", f"{ahead_x:.1f}"), ("y", "y (cm)", f"{ahead_y:.1f}")]
    if change == "object-remove":
        return [("id", "object id", spec.objects[0].id if spec.objects else "")]
    if change == "robot-move":
        return [("x", "x (cm)", f"{pose.x:.1f}"), ("y", "y (cm)", f"{pose.y:.1f}"),
                ("heading_deg", "heading (degrees)", f"{math.degrees(pose.heading):.0f}")]
    if change == "container-place":
        return [("name", "name (basket or cupboard)", "basket"),
                ("x", "x (cm)", f"{ahead_x:.1f}"), ("y", "y (cm)", f"{ahead_y:.1f}"),
                ("barcode", "bar widths, e.g. 3,1,3 (empty: the default)", "")]
    if change == "container-remove":
        return [("name", "container name",
                 spec.containers[0].name if spec.containers else "basket")]
    return None


def scaffold_details(change: str, answer: dict[str, str]) -> dict[str, Any]:
    """Event details from a scaffold form, built by the very function ``scaffold`` uses."""
    from robota_teach.cli.khepera_cmds import scaffold_details as from_arguments
    from robota_teach.core.errors import ValidationError

    def number(key: str) -> float | None:
        if key not in answer:
            return None
        try:
            return float(answer[key])
        except ValueError:
            raise ValidationError(f"{key} must be a number, got {answer[key]!r}") from None

    return from_arguments(change, None, answer.get("id"), answer.get("material"),
                          answer.get("name"), number("x"), number("y"), number("heading_deg"),
                          answer.get("barcode") or None)
