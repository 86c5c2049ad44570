"""The Robota screen: the doll, its senses, the DRAMA panel, the log, and a key per act.

Time runs at the doll's real tick (50 ms) while the screen is open and not paused. Passing
time is stored the way ``robota-teach wait N`` stores it: the ticks gone by are recorded as one
``TicksWaited`` before the next act, on pause and on quit, and tick by tick while the doll is
busy (an arm up, a receptor lit, a sound playing) so the picture follows it. The ticks are
counted from the wall clock, so the doll keeps to real time however late the timer fires.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer, Static

from robota_teach.console import robota_view as view
from robota_teach.console.dialogs import FormDialog, HelpDialog
from robota_teach.console.events_log import EventLog, stored_message
from robota_teach.console.teaching import ActResult, RobotaTeaching
from robota_teach.core.errors import RobotaTeachError, ValidationError
from robota_teach.core.robota.units import TICK_MS

TICK_SECONDS = TICK_MS / 1000.0
SECOND_TICKS = 1000 // TICK_MS
SHOW_KEYS = {"a": "hand-left", "d": "hand-right", "z": "look-left", "c": "look-right"}
TOUCH_KEYS = {"f": "foot_left", "g": "foot_right", "h": "hand_left", "j": "hand_right",
              "m": "mouth"}
DIGITS = {str(n % 10): n for n in range(1, 11)}

LEGEND = [
    ("1 … 9, 0", "press key 1 … 10 of the doll's keyboard"),
    ("k", "press a key by its number"),
    ("a / d", "show your left / right hand"),
    ("z / c", "look left / right"),
    ("f / g", "touch the left / right foot"),
    ("h / j", "touch the left / right hand"),
    ("m", "touch the mouth"),
    ("t", "tilt the doll (upright ⇄ lying)"),
    ("r", "record a word in a key's sound slot"),
    ("space", "pause / run the doll's clock"),
    (". / >", "let one tick / one second pass"),
    ("u", "undo the last act (a retraction)"),
    ("?", "this legend"),
    ("q", "quit (every act is already stored)"),
]

CSS = """
RobotaScreen { layout: vertical; }
#status { height: 1; background: $boost; padding: 0 1; text-wrap: nowrap;
          text-overflow: ellipsis; }
#top { height: 14; }
#doll-panel { width: 36; border: round $secondary; padding: 0 1; }
#body { height: 7; }
#doll { width: 16; }
#senses { width: 1fr; }
#keyboard { height: auto; }
#drama { width: 1fr; border: round $secondary; padding: 0 1; text-wrap: nowrap;
         text-overflow: ellipsis; }
#log { height: 1fr; min-height: 3; border: round $secondary; overflow-x: hidden;
       scrollbar-size-vertical: 1; }
"""


class RobotaScreen(Screen[None]):
    DEFAULT_CSS = CSS
    BINDINGS = [
        *(Binding(key, f"press({n})", f"key {n}", show=False) for key, n in DIGITS.items()),
        Binding("k", "press_number", "key…", show=False),
        *(Binding(key, f"show('{move}')", move, show=False) for key, move in SHOW_KEYS.items()),
        *(Binding(key, f"touch('{switch}')", switch, show=False)
          for key, switch in TOUCH_KEYS.items()),
        Binding("t", "tilt", "tilt"),
        Binding("r", "record", "record"),
        Binding("space", "pause", "pause"),
        Binding("full_stop", "step(1)", "tick"),
        Binding("greater_than_sign", "step(20)", "second", show=False),
        Binding("u", "undo", "undo"),
        Binding("question_mark", "help", "keys"),
        Binding("q", "quit", "quit"),
    ]

    def __init__(self, teaching: RobotaTeaching, realtime: bool = True) -> None:
        super().__init__()
        self.teaching = teaching
        self.realtime = realtime
        self.running = realtime
        self.pending = 0
        self.wall_clock: Callable[[], float] = time.monotonic
        self.counted_until = 0.0  # the wall-clock time up to which ticks have been counted
        self.connection_watch = view.ConnectionWatch()
        self.message = Text("Press ? for the keys.", "grey70")

    def compose(self) -> ComposeResult:
        yield Static(id="status")
        with Horizontal(id="top"):
            with Vertical(id="doll-panel"):
                with Horizontal(id="body"):
                    yield Static(id="doll")
                    yield Static(id="senses")
                yield Static(id="keyboard")
            yield Static(id="drama")
        yield EventLog(id="log")
        yield Footer()

    def on_mount(self) -> None:
        self.query_one("#doll-panel").border_title = "doll"
        self.query_one("#drama").border_title = "DRAMA"
        log = self.query_one("#log", EventLog)
        log.border_title = "events stored"
        for stored in self.teaching.recent(6):
            log.add(stored)
        if self.realtime:
            self.counted_until = self.wall_clock()
            self.set_interval(TICK_SECONDS, self.on_tick)
        self.refresh_panels()

    def refresh_panels(self) -> None:
        t = self.teaching
        bit = t.world.detectors.value
        posture = t.world.body.posture
        self.query_one("#status", Static).update(self.status_text())
        self.query_one("#doll", Static).update(view.draw_doll(bit, posture))
        self.query_one("#senses", Static).update(view.draw_senses(bit, posture))
        self.query_one("#keyboard", Static).update(
            view.draw_keyboard(bit, t.keys, t.world.body.slots))
        learned = t.learned_network()
        self.connection_watch.update(learned.connections(), t.clock)
        self.query_one("#drama", Static).update(
            view.draw_drama(t.world.net, learned, self.connection_watch, t.keys))

    def status_text(self) -> Text:
        t = self.teaching
        clock = t.clock + self.pending
        line = Text()
        line.append(f"{t.name} ", "bold")
        line.append("RUNNING " if self.running else "PAUSED ",
                    "bold green" if self.running else "bold yellow")
        line.append(f"tick {clock} ({clock * TICK_SECONDS:.2f} s) ", "grey70")
        line.append_text(self.message)
        return line

    # ---- time --------------------------------------------------------------------------------
    def on_tick(self) -> None:
        """The timer: count the ticks the wall clock says have passed since the last count
        (however late the timer fires), so the doll's time keeps to real time."""
        now = self.wall_clock()
        due = int((now - self.counted_until) / TICK_SECONDS)
        if due > 0:
            self.counted_until += due * TICK_SECONDS
            self.pass_ticks(due)

    def pass_ticks(self, ticks: int) -> None:
        """``ticks`` of the running clock have passed (tests call this to drive time)."""
        if not self.running:
            return
        self.pending += ticks
        if self.busy():
            self.flush()
        else:
            self.query_one("#status", Static).update(self.status_text())

    def busy(self) -> bool:
        """Whether the doll is doing something the picture must follow tick by tick."""
        body = self.teaching.world.body
        return bool(body.off_at) or body.speaker_free_at > self.teaching.clock

    def flush(self) -> None:
        """Store the ticks gone by since the last act as one wait."""
        if self.pending:
            ticks, self.pending = self.pending, 0
            self.act(lambda: self.teaching.wait(ticks), flush=False)

    # ---- acts --------------------------------------------------------------------------------
    def act(self, call: Callable[[], ActResult], flush: bool = True) -> ActResult | None:
        if flush:
            self.flush()
        try:
            result = call()
        except RobotaTeachError as exc:
            self.message = Text(f"Error: {exc}", "bold red")
            self.refresh_panels()
            return None
        log = self.query_one("#log", EventLog)
        for stored in result.stored:
            log.add(stored)
        if not result.what.startswith("wait"):
            self.message = stored_message(result)
        self.refresh_panels()
        return result

    def action_press(self, key: int) -> None:
        self.act(lambda: self.teaching.press(key))

    def action_press_number(self) -> None:
        def press(answer: dict[str, str] | None) -> None:
            if answer:
                self.act(lambda: self.teaching.press(_whole(answer["key"], "key")))

        self.app.push_screen(FormDialog("press a key", [
            ("key", f"key number (1 to {self.teaching.keys})", "")]), press)

    def action_show(self, move: str) -> None:
        self.act(lambda: self.teaching.show(move))

    def action_touch(self, switch: str) -> None:
        self.act(lambda: self.teaching.touch(switch))

    def action_tilt(self) -> None:
        self.act(self.teaching.tilt)

    def action_record(self) -> None:
        def record(answer: dict[str, str] | None) -> None:
            if answer:
                self.act(lambda: self.teaching.record(_whole(answer["key"], "key"),
                                                      answer["text"]))

        self.app.push_screen(FormDialog("record a word", [
            ("key", f"key number (1 to {self.teaching.keys})", ""),
            ("text", "what the recording says", ""),
        ]), record)

    def action_pause(self) -> None:
        self.flush()
        self.running = not self.running
        self.counted_until = self.wall_clock()  # a pause is no time for the doll
        self.refresh_panels()

    def action_step(self, ticks: int) -> None:
        self.act(lambda: self.teaching.wait(ticks))

    def action_undo(self) -> None:
        self.act(self.teaching.undo)

    def action_help(self) -> None:
        self.app.push_screen(HelpDialog("Robota keys", LEGEND))

    def action_quit(self) -> None:
        self.flush()
        self.app.exit()


def _whole(text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ValidationError(f"{what} must be a whole number, got {text!r}") from None
