"""World TOML files: loading (with errors that name the field and the line), writing, built-ins."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.sim.khepera.world import FieldError, WorldSpec, format_path, parse_spec

WORLDS_DIR = Path(__file__).resolve().parent.parent / "worlds"

_HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_\-]+)\s*\]\]?")
_KEY = re.compile(r"^\s*([A-Za-z0-9_\-]+)\s*=")


def builtin_worlds() -> list[str]:
    """Names of the built-in worlds, sorted."""
    return sorted(p.stem for p in WORLDS_DIR.glob("*.toml"))


def load_world(name_or_path: str | Path) -> WorldSpec:
    """A built-in world by name, or a world TOML file by path."""
    text_name = str(name_or_path)
    path = Path(text_name)
    if not text_name.endswith(".toml") and (WORLDS_DIR / f"{text_name}.toml").is_file():
        path = WORLDS_DIR / f"{text_name}.toml"
    elif not path.is_file():
        raise NotFoundError(f"no world {text_name!r}: not a file and not a built-in world "
                            f"({', '.join(builtin_worlds())})")
    return parse_world_toml(path.read_text(encoding="utf-8"), source=path.name)


def parse_world_toml(text: str, source: str = "world.toml") -> WorldSpec:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ValidationError(f"{source}: invalid TOML: {err}") from None
    try:
        return parse_spec(data)
    except FieldError as err:
        line = locate_field(text, err.path)
        raise ValidationError(
            f"{source} line {line}: field {format_path(err.path)!r}: {err.message}"
        ) from None


def locate_field(text: str, path: tuple[str | int, ...]) -> int:
    """Best line number (1-based) for a field path in TOML text.

    The line of the key itself when it is present, else the header of its table, else 1.
    """
    table: tuple[str | int, ...] = ()
    counts: dict[str, int] = {}
    target_table = tuple(path[:-1]) if path and isinstance(path[-1], str) else tuple(path)
    key = path[-1] if path and isinstance(path[-1], str) else None
    header_line = 1
    for number, line in enumerate(text.splitlines(), start=1):
        header = _HEADER.match(line)
        if header:
            name = header.group(2)
            if header.group(1) == "[[":
                counts[name] = counts.get(name, -1) + 1
                table = (name, counts[name])
            else:
                table = (name,)
            if table == target_table:
                header_line = number
            continue
        found = _KEY.match(line)
        if found and table == target_table and key is not None and found.group(1) == key:
            return number
    return header_line


def dump_world_toml(spec: WorldSpec) -> str:
    """TOML text for a spec; ``parse_world_toml(dump_world_toml(s)) == s`` exactly."""
    d = spec.to_dict()
    out = [
        "[arena]", f"width = {d['arena']['width']!r}", f"height = {d['arena']['height']!r}", "",
        "[robot]", *(f"{k} = {v!r}" for k, v in d["robot"].items()), "",
    ]
    if "lamp" in d:
        lamp = d["lamp"]
        out += ["[lamp]", f"x = {lamp['x']!r}", f"y = {lamp['y']!r}",
                f"on = {'true' if lamp['on'] else 'false'}", ""]
    for section in ("obstacles", "objects", "containers", "contents"):
        for table in d.get(section, []):
            out.append(f"[[{section}]]")
            out += [f"{k} = {_toml_value(v)}" for k, v in table.items()]
            out.append("")
    if "carried" in d:
        out.insert(0, f"carried = {_toml_value(d['carried'])}")
    return "\n".join(out)


def _toml_value(value: object) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)
