"""What the Robota screen shows, drawn as Rich text: the doll and its DRAMA network.

The doll is drawn as the demonstrator sees it, facing it: the doll's right arm is on the left
of the picture. Every bit comes from the doll's event detectors, so the picture shows exactly
what the network sees and drives.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from rich.text import Text

Bit = Callable[[str], int]
ON = "bold yellow"
OFF = "grey42"
MAX_RETRIEVE_KEYS = 8


def draw_doll(bit: Bit, posture: str) -> Text:
    """The doll: arms up or down, head turned or centred, switches lit when touched."""
    right_up, left_up = bit("motor:arm_right"), bit("motor:arm_left")
    face = "(o o)"
    if bit("motor:head_left"):
        face = "( oo)"  # turned to its own left: our right
    elif bit("motor:head_right"):
        face = "(oo )"
    head = (face, "bold cyan" if face != "(o o)" else "cyan")
    mouth = ("■", ON) if bit("switch:mouth") else ("-", "")
    hand_r = ("●", ON) if bit("switch:hand_right") else ("o", "")
    hand_l = ("●", ON) if bit("switch:hand_left") else ("o", "")
    foot_r = ("▄", ON) if bit("switch:foot_right") else ("_", "")
    foot_l = ("▄", ON) if bit("switch:foot_left") else ("_", "")
    blank, arm = (" ", ""), "bold green"
    if posture == "horizontal":
        lines = [
            [("lying down", "grey70")],
            [],
            [("  ", ""), hand_r if right_up else blank, ("\\" if right_up else " ", arm)],
            [("  ", ""), hand_r if not right_up else blank, ("-" if not right_up else " ", ""),
             head, ("=[", ""), mouth, ("]=<", ""), foot_r],
            [("  ", ""), hand_l if not left_up else blank, ("-" if not left_up else " ", ""),
             ("          ", ""), foot_l],
            [("  ", ""), hand_l if left_up else blank, ("/" if left_up else " ", arm)],
        ]
    else:
        lines = [
            [(" ", ""), hand_r if right_up else blank, ("   ___   ", ""),
             hand_l if left_up else blank],
            [("  ", ""), ("\\" if right_up else " ", arm), (" ", ""), head, (" ", ""),
             ("/" if left_up else " ", arm)],
            [("   ", ""), ("\\_" if right_up else "/‾", arm if right_up else ""), ("|", ""),
             mouth, ("|", ""), ("_/" if left_up else "‾\\", arm if left_up else "")],
            [("  ", ""), hand_r if not right_up else blank, ("  |_|  ", ""),
             hand_l if not left_up else blank],
            [("     / \\", "")],
            [("    ", ""), foot_r, ("/   \\", ""), foot_l],
        ]
    out = Text()
    for n, line in enumerate(lines):
        if n:
            out.append("\n")
        for text, style in line:
            out.append(text, style)
    out.append("\n right    left", "grey50")
    return out


def draw_senses(bit: Bit, posture: str) -> Text:
    """Tilt, IR receptors and switches, each lit while its bit is on."""
    out = Text()
    out.append("tilt ", "grey70")
    out.append(posture, ON if bit(f"tilt:{posture}") else "")
    for part in ("chest", "glasses"):
        out.append(f"\n{part:<8}", "grey70")
        for side in ("left", "right"):
            out.append(f"{side[0].upper()} ", ON if bit(f"ir:{part}_{side}") else OFF)
    out.append("\nswitches", "grey70")
    for part in ("foot", "hand"):
        out.append(f"\n {part:<7}", "grey70")
        for side in ("left", "right"):
            out.append(f"{side[0].upper()} ", ON if bit(f"switch:{part}_{side}") else OFF)
    out.append("\n mouth", ON if bit("switch:mouth") else OFF)
    return out


def draw_keyboard(bit: Bit, keys: int, slots: dict[int, str]) -> Text:
    """The keyboard (a key lit while pressed, bold when its slot holds a word) and the words."""
    out = Text()
    out.append("keys ", "grey70")
    for key in range(1, keys + 1):
        style = "bold black on yellow" if bit(f"key:{key}") else ("bold" if key in slots
                                                                  else OFF)
        out.append(f"{key}", style)
        out.append(" ")
    words = " ".join(f"{k}:{w}" for k, w in sorted(slots.items()))
    out.append("\nwords ", "grey70")
    out.append(words or "none recorded", "" if words else OFF)
    return out


@dataclass
class ConnectionWatch:
    """Remembers when each learned connection last changed, to list the newest first."""

    seen: dict[tuple[str, str], tuple[float, float, float]] = field(default_factory=dict)
    changed_at: dict[tuple[str, str], int] = field(default_factory=dict)

    def update(self, connections: Sequence[Any], clock: int) -> None:
        learned = {(c.src, c.dst): (c.tp, c.cf, c.delay) for c in connections if not c.fixed}
        for key in set(self.seen) - set(learned):  # gone (an act undone, an erase)
            del self.seen[key], self.changed_at[key]
        for key, value in learned.items():
            if self.seen.get(key) != value:
                self.seen[key] = value
                self.changed_at[key] = clock

    def newest(self, count: int) -> list[tuple[str, str, float, float, float, int]]:
        order = sorted(self.changed_at.items(), key=lambda kv: (-kv[1], kv[0]))
        return [(src, dst, *self.seen[(src, dst)], at) for (src, dst), at in order[:count]]


def draw_drama(doll: Any, learned: Any, watch: ConnectionWatch, keys: int, rows: int = 4
               ) -> Text:
    """The doll's active units; the newest connections (delay, confidence) and each key's
    retrieval in the ``learned`` network."""
    out = Text(no_wrap=True, overflow="ellipsis")
    out.append("active ", "bold")
    active = [(doll.units[i], doll.activation(i)) for i in doll.active_units()]
    if active:
        out.append(" ".join(f"{unit} {y:.2f}" for unit, y in active[:6]))
    else:
        out.append("none", "grey50")
    out.append("\nnewest connections", "bold")
    newest = watch.newest(rows)
    if not newest:
        out.append("\n none learned yet", "grey50")
    for src, dst, _tp, cf, delay, _at in newest:
        out.append(f"\n {src}→{dst}")
        out.append(f" d{delay:g} cf{cf:g}", "grey70")
    out.append("\na key would retrieve now", "bold")
    shown = 0
    for key in range(1, keys + 1):
        fired = learned.retrieve([f"key:{key}"])
        if not fired:
            continue
        if shown == MAX_RETRIEVE_KEYS:
            out.append("\n …", "grey50")
            break
        shown += 1
        out.append(f"\n key {key} → ")
        out.append(" ".join(f"{learned.units[u]}+{t}" for t, u in fired[:5]), "green")
    if not shown:
        out.append("\n nothing yet", "grey50")
    return out
