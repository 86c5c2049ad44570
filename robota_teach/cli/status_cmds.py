"""``status SESSION``: where a teaching session is now, what it learned, its last events."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from robota_teach.cli.context import get_store
from robota_teach.cli.framework import JsonFlag, print_json, shorten
from robota_teach.cli.render import pose_text, say
from robota_teach.core.wording import count

SUMMARY_WIDTH = 160
"""On a terminal an event's line is cut to this many characters; piped, it is whole."""


def register(app: typer.Typer) -> None:
    app.command("status")(status)


def status(
    ctx: typer.Context,
    session: Annotated[str, typer.Argument(help="A khepera, robota or wheeled teaching session.")],
    last: Annotated[int, typer.Option("--last", min=0, help="How many recent events to list.")]
    = 10,
    plot: Annotated[Path | None, typer.Option(
        "--plot", help="Draw it now to a PNG: the Khepera's world, the doll's last 20 s, or "
        "both wheeled robots' paths so far.")]
    = None,
    as_json: JsonFlag = False,
) -> None:
    """Where a teaching session is now: pose and named state, or the doll; what it learned.

    Example: robota-teach status k1 --plot now.png
    """
    from robota_teach.app.status import status as session_status

    view = session_status(get_store(ctx, create=False), session, last, plot)
    if as_json:
        print_json(view)
        return
    lines = {"khepera": khepera_lines, "wheeled": wheeled_lines}.get(view["robot"], robota_lines)
    for line in lines(view):
        say(line)
    if view["last_events"]:
        say("last events:")
        for e in view["last_events"]:
            line = f"  {e['position']:>7}  {e['type']:<22} tick {e['tick']:>6}  {e['summary']}"
            say(shorten(line.rstrip(), SUMMARY_WIDTH))
    for note in view["notes"]:
        say(f"note: {note}")
    if "plot" in view:
        say(f"figure written to {view['plot']}")


def khepera_lines(view: dict[str, Any]) -> list[str]:
    learning, gripper = view["learning"], view["gripper"]
    doing = (f"learning {learning['label']!r} ({learning['level']})" if learning["label"]
             else "not learning (moulds run in intermediate mode)")
    held = gripper["carried"] or ("an object between the fingers" if gripper["object_present"]
                                  else "nothing")
    lines = [f"{view['session']} (khepera), version {view['version']}, tick {view['tick']}: "
             f"{doing}",
             f"  pose: {pose_text(view['pose'])}",
             f"  arm {'up' if gripper['arm_up'] else 'down'}, gripper "
             f"{'open' if gripper['open'] else 'closed'}, holding {held}",
             "  state:"]
    lines += [f"    {name:<18} {value:.4g}" for name, value in view["features"].items()]
    hierarchy = view["hierarchy"]
    lines.append("competences:" if hierarchy["competences"] else "competences: none yet")
    for c in hierarchy["competences"]:
        if c["level"] == "sequence":
            detail = " ".join(c["steps"])
        else:
            weights = ", ".join(f"{w['feature']} {w['weight']:.2f}" for w in c.get(
                "top_weights", ())) or "none"
            detail = f"{count(c['rows'], 'row')}, k {c.get('k', '-')}, " \
                     f"{count(c['goals'], 'goal')}, top weights: {weights}"
        top = " (the behaviour run by default)" if c["label"] == hierarchy["top"] else ""
        lines.append(f"  {c['label']:<16} {c['level']:<9} {detail}{top}")
    return lines


def robota_lines(view: dict[str, Any]) -> list[str]:
    lines = [f"{view['session']} (robota), version {view['version']}, clock {view['clock']} "
             f"ticks ({view['clock'] * 50 / 1000:g} s), {view['keys']} keys, posture "
             f"{view['posture']}",
             f"  on: {', '.join(view['on']) or 'nothing'}",
             "  sound slots: " + (", ".join(f"{k} {v!r}" for k, v in view["slots"].items())
                                  or "none recorded")]
    lines.append("strongest learned connections:" if view["connections"]
                 else "learned connections: none yet")
    lines += [f"  {c['src']} -> {c['dst']}: cf {c['cf']:g}, tp {c['tp']:.4f}, delay "
              f"{c['delay_ticks']:.1f} ticks" for c in view["connections"]]
    return lines


def wheeled_lines(view: dict[str, Any]) -> list[str]:
    teacher, learner = view["teacher"], view["learner"]
    names = ", ".join(teacher["names"]) or "nothing by itself"
    lines = [f"{view['session']} (wheeled), version {view['version']}, clock {view['clock']} "
             f"ticks ({view['seconds']:g} s)",
             f"  teacher: {_where(teacher)}, {teacher['command']}; names {names}, "
             f"noise {teacher['noise']:g}",
             f"  learner: {_where(learner)}, {learner['command']}; "
             f"{view['distance_cm']:g} cm behind",
             f"  on: {', '.join(view['on']) or 'nothing'}"]
    for kind, words in view["heard"].items():
        lines.append(f"  heard ({kind}): " + ", ".join(f"{w} x{n}" for w, n in words.items()))
    lines.append(f"strongest of {view['learned_connections']} learned connections:"
                 if view["connections"] else "learned connections: none yet")
    lines += [f"  {c['src']} -> {c['dst']}: cf {c['cf']:g}, delay "
              f"{c['delay_ticks'] + 0.0:.1f} ticks" for c in view["connections"]]
    return lines


def _where(robot: dict[str, Any]) -> str:
    return f"({robot['x']:g}, {robot['y']:g}) cm heading {robot['heading_deg']:g} deg"
