"""Small modal dialogs: a form of text fields, a list to choose from, the key legend.

Each dialog dismisses with its answer (a dict of field values, the chosen option) or ``None``
when the teacher presses Escape; the screen that opened it carries out the act.
"""

from __future__ import annotations

from collections.abc import Sequence

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label, OptionList, Static
from textual.widgets.option_list import Option

DIALOG_CSS = """
FormDialog, ChoiceDialog, HelpDialog { align: center middle; }
#dialog { width: 64; height: auto; max-height: 22; border: round $accent;
          background: $surface; padding: 0 1; }
#dialog Input { height: 1; border: none; padding: 0 1; margin: 0 0 1 0;
                background: $boost; }
#dialog OptionList { height: auto; max-height: 14; border: none; }
#dialog .hint { color: $text-muted; }
"""

Field = tuple[str, str, str]  # (key, label, default value)


class FormDialog(ModalScreen[dict[str, str] | None]):
    """Text fields; Enter moves to the next field and, on the last, submits."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, fields: Sequence[Field], hint: str = "") -> None:
        super().__init__()
        self.title_text, self.fields, self.hint = title, list(fields), hint

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog") as box:
            box.border_title = self.title_text
            for key, label, default in self.fields:
                yield Label(label)
                yield Input(value=default, id=f"field-{key}")
            yield Static(self.hint or "Enter: next / done   Esc: cancel", classes="hint")

    def on_input_submitted(self, event: Input.Submitted) -> None:
        inputs = list(self.query(Input))
        index = inputs.index(event.input)
        if index + 1 < len(inputs):
            inputs[index + 1].focus()
            return
        self.dismiss({key: self.query_one(f"#field-{key}", Input).value.strip()
                      for key, _, _ in self.fields})

    def action_cancel(self) -> None:
        self.dismiss(None)


class ChoiceDialog(ModalScreen[str | None]):
    """A list of options; Enter picks the highlighted one."""

    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, title: str, options: Sequence[tuple[str, str]], hint: str = "") -> None:
        super().__init__()
        self.title_text, self.options, self.hint = title, list(options), hint

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog") as box:
            box.border_title = self.title_text
            yield OptionList(*(Option(text, id=value) for value, text in self.options))
            yield Static(self.hint or "↑↓: choose   Enter: pick   Esc: cancel", classes="hint")

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(event.option.id)

    def action_cancel(self) -> None:
        self.dismiss(None)


class HelpDialog(ModalScreen[None]):
    """The key legend of a screen; any key closes it."""

    def __init__(self, title: str, legend: Sequence[tuple[str, str]]) -> None:
        super().__init__()
        self.title_text, self.legend = title, list(legend)

    def compose(self) -> ComposeResult:
        width = max(len(keys) for keys, _ in self.legend)
        text = "\n".join(f"{keys:>{width}}  {what}" for keys, what in self.legend)
        with Vertical(id="dialog") as box:
            box.border_title = self.title_text
            yield Static(text)
            yield Static("any key: close", classes="hint")

    def on_key(self) -> None:
        self.dismiss(None)
