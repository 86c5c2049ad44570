"""Rendering the result of a teaching act as the lines a command prints."""

from __future__ import annotations

from typing import Any

import typer

from robota_teach.core.wording import count


def say(text: str) -> None:
    """One line of output, as it is (no markup, no wrapping)."""
    typer.echo(text)


def stored_text(result: dict[str, Any]) -> str:
    """``3 events stored (positions 12-14)``, from an act's result."""
    positions = [s["position"] for s in result["stored"]]
    if not positions:
        return "nothing stored"
    span = (f"position {positions[0]}" if len(positions) == 1
            else f"positions {positions[0]}-{positions[-1]}")
    return f"{count(len(positions), 'event')} stored ({span})"


def pose_text(pose: dict[str, Any]) -> str:
    return f"({pose['x']:.1f}, {pose['y']:.1f}) cm, heading {pose['heading_deg']:+.0f} deg"


def changes_text(changed: dict[str, dict[str, float]]) -> str:
    if not changed:
        return "none"
    return ", ".join(f"{name} {c['from']:.4g} -> {c['to']:.4g}" for name, c in changed.items())


def timeline_text(item: dict[str, Any]) -> str:
    if item["kind"] == "sound":
        return f"tick {item['tick']:>7}  plays slot {item['unit'].split(':')[1]}: " \
               f"{item['value']!r}"
    return f"tick {item['tick']:>7}  {item['unit']} -> {item['value']}"


def field_text(key: str) -> str:
    """A result's field name as words: ``success_rate`` -> ``success rate``."""
    return key.replace("_", " ")


def value_text(value: Any, nested: bool = False) -> str:
    """A result's value as words, for people (``--json`` keeps the data): yes/no, ``-`` for
    nothing, ``key value`` pairs, lists joined by commas (``;`` between records), a unit at a
    tick as ``unit at tick N``."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str | int | float):
        return str(value)
    if isinstance(value, dict):
        if not value:
            return "none"
        if set(value) == {"tick", "unit"}:
            return f"{value['unit']} at tick {value['tick']}"
        text = ", ".join(f"{field_text(str(k))} {value_text(v, True)}" for k, v in value.items())
        return f"({text})" if nested else text
    if isinstance(value, list | tuple):
        if not value:
            return "none"
        records = all(isinstance(v, dict) and set(v) != {"tick", "unit"} for v in value)
        text = ("; " if records else ", ").join(value_text(v, records) if not records
                                                 else value_text(v) for v in value)
        return f"({text})" if nested else text
    return str(value)
