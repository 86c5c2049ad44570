"""Where a value comes from a fixed table, the help lists exactly that table, the command accepts
every value listed, and refuses any other naming the same values.

Each case names the command, the parameter, the table in the code, a way to use one value for
real (through the CLI where that is quick, else the function the CLI calls) and the refusal a
value outside the table gets.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from robota_teach.core.wording import one_of
from tests.bad_inputs import assert_ok, assert_refused
from tests.test_cli_help import LEAVES

Use = Callable[[Path, str], Any]  # (database, value) -> runs the command with that value


def tables() -> dict[str, Sequence[str]]:
    from robota_teach.app.export import FORMATS
    from robota_teach.app.lessons import builtin_lessons
    from robota_teach.app.live_khepera import SCAFFOLD_ALIASES
    from robota_teach.app.memory import FILLS
    from robota_teach.core.drama import PRESETS
    from robota_teach.core.khepera.competences import PRIMITIVES, STATE_FEATURES
    from robota_teach.core.khepera.criteria import CRITERIA
    from robota_teach.core.khepera.events import LEVELS
    from robota_teach.core.robota.units import MODALITIES, MOVES, POSTURES, SWITCHES
    from robota_teach.core.session import ROBOT_KINDS
    from robota_teach.core.wheeled.units import MOTORS
    from robota_teach.sim.khepera.world import CONTAINER_NAMES, MATERIALS
    from robota_teach.sim.khepera.worldfile import builtin_worlds
    from robota_teach.sim.wheeled.arena import builtin_arenas

    return {"robots": ROBOT_KINDS, "worlds": builtin_worlds(), "presets": PRESETS,
            "lessons": [h.name for h in builtin_lessons()], "primitives": PRIMITIVES,
            "levels": LEVELS, "scaffolds": tuple(SCAFFOLD_ALIASES), "materials": MATERIALS,
            "containers": CONTAINER_NAMES, "switches": SWITCHES, "moves": MOVES,
            "postures": POSTURES, "modalities": MODALITIES, "formats": FORMATS,
            "criteria": tuple(CRITERIA), "features": STATE_FEATURES, "fills": FILLS,
            "arenas": builtin_arenas(), "drives": MOTORS}


TABLES = tables()


def khepera(db: Path, name: str = "k", world: str = "empty") -> str:
    assert_ok(db, "session", "new", name, "--robot", "khepera", "--world", world)
    return name


def robota(db: Path, name: str = "r") -> str:
    assert_ok(db, "session", "new", name, "--robot", "robota")
    return name


def wheeled(db: Path, arena: str | None = None) -> str:
    assert_ok(db, "session", "new", "w", "--robot", "wheeled", *(["--world", arena] if arena
                                                                   else []))
    return "w"


def learning(db: Path) -> str:
    session = khepera(db)
    assert_ok(db, "learn", session, "start", "--level", "task", "--label", "T")
    return session


def taught(db: Path) -> str:
    session = learning(db)
    assert_ok(db, "mould", session, "forward", "--times", "2")
    assert_ok(db, "goal", session)
    assert_ok(db, "learn", session, "stop")
    return session


def scaffold(db: Path, change: str) -> Any:
    session = khepera(db, world="light-room")
    details = {"object-place": ["--id", "o", "--material", "plastic", "--x", "20", "--y", "20"],
               "object-remove": ["--id", "o"], "lamp": ["on"],
               "robot-move": ["--x", "30", "--y", "30", "--heading-deg", "90"],
               "container-place": ["--name", "basket", "--x", "60", "--y", "50"],
               "container-remove": ["--name", "basket"]}
    if change == "object-remove":
        assert_ok(db, "scaffold", session, "object-place", *details["object-place"])
    if change == "container-remove":
        assert_ok(db, "scaffold", session, "container-place", *details["container-place"])
    return assert_ok(db, "scaffold", session, change, *details[change])


def criterion(db: Path, name: str) -> Any:
    from robota_teach.core.khepera.criteria import parse_criterion

    return parse_criterion(name)


def lesson(db: Path, name: str) -> Any:
    from robota_teach.app.lessons import find_lesson

    assert find_lesson(name).name == name


@dataclass(frozen=True)
class Case:
    command: str
    param: str
    table: str
    use: Use
    refused: Callable[[Path], str]  # the error a value outside the table gets
    extra: tuple[str, ...] = ()  # values listed beside the table's (e.g. no-collision:N)

    @property
    def values(self) -> list[str]:
        return [*TABLES[self.table], *self.extra]

    def __str__(self) -> str:
        return f"{self.command} {self.param} ({self.table})"


def _error(db: Path, *args: str) -> str:
    if not db.exists():
        assert_ok(db, "init")
    return assert_refused(db, *args)


CASES = [
    Case("session new", "robot", "robots",
         lambda db, v: assert_ok(db, "session", "new", "s", "--robot", v),
         lambda db: _error(db, "session", "new", "s", "--robot", "dog")),
    Case("session new", "world", "worlds", lambda db, v: khepera(db, world=v),
         lambda db: _error(db, "session", "new", "s", "--robot", "khepera", "--world", "moon")),
    Case("run", "world", "worlds",
         lambda db, v: assert_ok(db, "run", taught(db), "T", "--world", v, "--steps", "3"),
         lambda db: _error(db, "run", taught(db), "T", "--world", "moon", "--steps", "3")),
    Case("evaluate", "world", "worlds",
         lambda db, v: assert_ok(db, "evaluate", taught(db), "T", "--world", v, "--trials", "1",
                                 "--steps", "3"),
         lambda db: _error(db, "evaluate", taught(db), "T", "--world", "moon", "--trials", "1")),
    Case("session new", "world", "arenas", lambda db, v: wheeled(db, v),
         lambda db: _error(db, "session", "new", "s", "--robot", "wheeled", "--world", "moon")),
    Case("drive", "command", "drives", lambda db, v: assert_ok(db, "drive", wheeled(db), v),
         lambda db: _error(db, "drive", wheeled(db), "fly")),
    Case("session new", "drama", "presets",
         lambda db, v: assert_ok(db, "session", "new", "s", "--robot", "robota", "--drama", v),
         lambda db: _error(db, "session", "new", "s", "--robot", "robota", "--drama", "x")),
    Case("lesson run", "lesson", "lessons", lesson,
         lambda db: _error(db, "lesson", "run", "no-such-lesson")),
    Case("mould", "action", "primitives", lambda db, v: assert_ok(db, "mould", khepera(db), v),
         lambda db: _error(db, "mould", khepera(db), "fly")),
    Case("negative", "action", "primitives",
         lambda db, v: assert_ok(db, "negative", learning(db),
                                 "turn_left" if v == "forward" else "forward", v),
         lambda db: _error(db, "negative", learning(db), "backward", "fly")),
    Case("learn", "level", "levels",
         lambda db, v: assert_ok(db, "learn", khepera(db), "start", "--level", v, "--label", "L"),
         lambda db: _error(db, "learn", khepera(db), "start", "--level", "plan", "--label", "L")),
    Case("scaffold", "change", "scaffolds", scaffold,
         lambda db: _error(db, "scaffold", khepera(db), "teleport")),
    Case("scaffold", "material", "materials",
         lambda db, v: assert_ok(db, "scaffold", khepera(db), "object-place", "--id", "o",
                                 "--material", v, "--x", "20", "--y", "20"),
         lambda db: _error(db, "scaffold", khepera(db), "object-place", "--id", "o",
                           "--material", "wood", "--x", "20", "--y", "20")),
    Case("scaffold", "name", "containers",
         lambda db, v: assert_ok(db, "scaffold", khepera(db), "container-place", "--name", v,
                                 "--x", "60", "--y", "50"),
         lambda db: _error(db, "scaffold", khepera(db), "container-place", "--name", "box",
                           "--x", "60", "--y", "50")),
    Case("run", "criterion", "criteria", criterion,
         lambda db: _error(db, "run", taught(db), "T", "--criterion", "tidy", "--steps", "3"),
         extra=("no-collision:N",)),
    Case("evaluate", "criterion", "criteria", criterion,
         lambda db: _error(db, "evaluate", taught(db), "T", "--criterion", "tidy"),
         extra=("no-collision:N",)),
    Case("touch", "switch", "switches", lambda db, v: assert_ok(db, "touch", robota(db), v),
         lambda db: _error(db, "touch", robota(db), "elbow")),
    Case("show", "move", "moves", lambda db, v: assert_ok(db, "show", robota(db), v),
         lambda db: _error(db, "show", robota(db), "wave")),
    Case("tilt", "posture", "postures", lambda db, v: assert_ok(db, "tilt", robota(db), "--to", v),
         lambda db: _error(db, "tilt", robota(db), "--to", "upside-down")),
    Case("drama erase", "modality_a", "modalities",
         lambda db, v: assert_ok(db, "drama", "erase", robota(db), v, "motor"),
         lambda db: _error(db, "drama", "erase", robota(db), "smell", "motor")),
    Case("export", "fmt", "formats",
         lambda db, v: assert_ok(db, "export", taught(db), "--format", v, "-o",
                                 str(db.parent / f"out-{v}")),
         lambda db: _error(db, "export", taught(db), "--format", "xlsx", "-o",
                           str(db.parent / "out.xlsx"))),
    Case("memory query", "fill", "fills",
         lambda db, v: assert_ok(db, "memory", "query", taught(db), "T", "--state",
                                 "light_distance=3", "--fill", v),
         lambda db: _error(db, "memory", "query", taught(db), "T", "--state",
                           "light_distance=3", "--fill", "mean")),
    Case("memory query", "state", "features",
         lambda db, v: assert_ok(db, "memory", "query", taught(db), "T", "--state", f"{v}=1",
                                 "--fill", "typical"),
         lambda db: _error(db, "memory", "query", taught(db), "T", "--state", "speed=1")),
]


def param_help(command: str, name: str) -> str:
    param = next(p for p in LEAVES[command].params if p.name == name)
    return " ".join((param.help or "").split())


@pytest.mark.parametrize("case", CASES, ids=str)
def test_help_lists_exactly_the_values_the_code_accepts(case: Case, tmp_path: Path) -> None:
    help_text = param_help(case.command, case.param)
    conjunction = "and" if case.table == "features" else "or"
    listed = one_of(case.values, conjunction)
    start = help_text.find(listed)
    assert start >= 0, (listed, help_text)
    before, after = help_text[:start], help_text[start + len(listed):]
    assert not before.endswith(", ") and not after[:1].isalnum() and after[:1] not in "-_", \
        help_text  # the list is whole: nothing listed before or after it
    for n, value in enumerate(case.values):
        if value == "no-collision:N":
            value = "no-collision:5"
        db = tmp_path / f"{n}.db"
        case.use(db, value)
    refusal = case.refused(tmp_path / "refused.db")
    assert ", ".join(TABLES[case.table]) in refusal, refusal


def test_the_defaults_named_in_help_are_the_code_s() -> None:
    from robota_teach.app.khepera import DEFAULT_WORLD
    from robota_teach.core.drama import DEFAULT_PRESET

    assert f"(default: {DEFAULT_WORLD})" in param_help("session new", "world")
    assert f"({DEFAULT_PRESET} is the default)" in param_help("session new", "drama")
