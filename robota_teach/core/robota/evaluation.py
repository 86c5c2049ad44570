"""What a session should retrieve (its goals), and how well its network does.

A lesson records its ground truth as ``ItemDemonstrated`` events; the latest one per item is
the goal. A session taught by hand has none, so its goals are read off its log instead: every
key pressed is checked against the movements the doll made (motor bits rising) within the
network's memory span before the key's last press, the experiment-1 protocol. The movements are
read from the demonstrator's side (IR receptors lit) and mapped to the motor each one drives by
the predefined wiring, so the doll's own spontaneous recalls are not taken for the lesson.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from robota_teach.core.events import DomainEvent
from robota_teach.core.robota import network
from robota_teach.core.robota.events import ItemDemonstrated, KeyPressed, SensorChanged
from robota_teach.core.robota.retrieval import retrieve, score
from robota_teach.core.robota.units import IMITATION, trigger_units

WIRED = dict(IMITATION)


@dataclass(frozen=True)
class Goal:
    item: str
    trigger: str
    targets: tuple[str, ...]
    delays: tuple[int, ...]
    kind: str


Timed = tuple[DomainEvent, int]  # an event and its tick


def goals(stream: list[Timed], memory_ticks: int) -> list[Goal]:
    """The goals of a session's ``(event, tick)`` log."""
    found: dict[str, Goal] = {}
    for ev, _tick in stream:
        if isinstance(ev, ItemDemonstrated):
            found[ev.item] = Goal(ev.item, ev.trigger, ev.targets, ev.delays, ev.kind)
    return list(found.values()) if found else _goals_by_hand(stream, memory_ticks)


def _goals_by_hand(stream: list[Timed], memory_ticks: int) -> list[Goal]:
    last_press: dict[int, int] = {}
    rises: list[tuple[int, str]] = []
    for ev, tick in stream:
        if isinstance(ev, KeyPressed):
            last_press[ev.key] = tick
        elif isinstance(ev, SensorChanged) and ev.value == 1 and ev.unit in WIRED:
            rises.append((ev.tick, WIRED[ev.unit]))
    out = []
    for key, tick in sorted(last_press.items()):
        moves = [(t, u) for t, u in rises if tick - memory_ticks < t < tick]
        if moves:
            ticks = [t for t, _u in moves]
            delays = tuple(b - a for a, b in zip(ticks, ticks[1:], strict=False))
            out.append(Goal(f"key {key}", f"key:{key}", tuple(u for _t, u in moves), delays,
                            "sequence"))
    return out


def evaluate(net: Any, keys: int, session_goals: list[Goal]) -> dict[str, Any]:
    """Retrieve every goal's trigger on a quiet copy of ``net`` and score it."""
    quiet = network.quiet_copy(net)
    items: list[dict[str, Any]] = []
    for goal in session_goals:
        retrieved = retrieve(quiet, trigger_units(goal.trigger, keys))
        result = score(goal.targets, goal.delays, retrieved, goal.kind)
        items.append({
            "item": goal.item, "trigger": goal.trigger, "kind": goal.kind,
            "correct": result.correct, "order_ok": result.order_ok,
            "delay_error_ticks": result.delay_error, "expected": list(goal.targets),
            "retrieved": [{"tick": t, "unit": u} for t, u in retrieved],
        })
    successes = sum(1 for item in items if item["correct"])
    errors = [int(item["delay_error_ticks"]) for item in items if item["order_ok"]]
    return {
        "trials": len(items),
        "successes": successes,
        "success_rate": successes / len(items) if items else 0.0,
        "max_delay_error_ticks": max(errors, default=0),
        "items": items,
    }
