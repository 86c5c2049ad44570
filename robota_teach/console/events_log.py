"""The console's scrolling log: one line per stored event."""

from __future__ import annotations

from typing import Any

from rich.text import Text
from textual.widgets import RichLog

from robota_teach.console.teaching import ActResult
from robota_teach.core.events import StoredEvent

_HIDDEN = {"state", "tick", "pose"}  # the state panel shows the vector, the arena the pose;
# the line starts with the tick
_BARE = {"action", "key", "move", "switch", "posture", "change", "label", "level", "unit",
         "value", "text"}  # shown without their names


class EventLog(RichLog, can_focus=False):
    """The events just stored. It never takes focus: every key is a teaching act."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(wrap=False, markup=False, auto_scroll=True, **kwargs)

    def add(self, stored: StoredEvent) -> None:
        self.write(event_line(stored))


def stored_message(result: ActResult) -> Text:
    """``what -> #first..#last``: the act and the positions it was stored at."""
    if not result.stored:
        return Text(f"{result.what}: nothing to store", "yellow")
    first, last = result.stored[0].position, result.stored[-1].position
    where = f"#{first}" if first == last else f"#{first}-#{last}"
    return Text(f"{result.what} → {where}", "green")


def event_line(stored: StoredEvent) -> Text:
    """``#position type details`` with the event's tick."""
    line = Text(no_wrap=True, overflow="ellipsis")
    line.append(f"#{stored.position} ", "bold cyan")
    line.append(f"t{stored.tick} ", "grey50")
    line.append(stored.event_type, "bold")
    details = _details(stored.event.to_payload())
    if details:
        line.append(" " + details)
    return line


def _details(payload: dict[str, Any]) -> str:
    parts = []
    for key, value in payload.items():
        if key in _HIDDEN or value in ((), [], {}, None, "") or value is False:
            continue
        if value is True:
            parts.append(key)
            continue
        if key == "executed" and isinstance(value, list | tuple):
            parts.append(f"ran {len(value)}")
        elif key == "settings":
            continue
        elif isinstance(value, dict):
            parts.append(" ".join(f"{k}={_short(v)}" for k, v in value.items()))
        elif key in _BARE:
            parts.append(_short(value))
        else:
            parts.append(f"{key}={_short(value)}")
    return " ".join(parts)


def _short(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    text = str(value)
    return text if len(text) <= 24 else text[:23] + "…"
