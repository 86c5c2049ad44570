"""Parsing and validation of declarative Khepera lesson files (TOML text in, a Lesson out).

Pure: the caller reads the file and passes the text, a name for messages, and the scripted
teachers it can run with the options each accepts. Every error names the line and the field,
e.g. ``tidy.toml line 27: teach 3: field 'actions': unknown action 'fly'``. The format is
documented in docs/lessons-khepera.md.
"""

from __future__ import annotations

import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, NoReturn

from robota_teach.core.errors import ValidationError
from robota_teach.core.khepera.competences import PRIMITIVES, check_label, check_level
from robota_teach.core.khepera.criteria import parse_criterion

OptionSpec = Mapping[str, tuple[Any, ...] | type]
"""Per teacher: option name -> allowed values (a tuple) or the type a value must have."""

TOP_KEYS = {"name", "robot", "description", "world", "seed", "evaluation", "teach"}
TEACH_KEYS = {"competence", "level", "teacher", "episodes", "options", "actions", "continuous",
              "k"}
EVAL_KEYS = {"criterion", "template", "steps", "trials", "competence"}
MAX_EPISODES = 1000


@dataclass(frozen=True)
class TeachStep:
    """One entry of the curriculum: teach ``competence`` at ``level``."""

    index: int
    competence: str
    level: str
    teacher: str | None = None
    episodes: int = 1
    options: dict[str, Any] = field(default_factory=dict)
    actions: tuple[str, ...] = ()
    continuous: bool = False
    k: int | None = None


@dataclass(frozen=True)
class Evaluation:
    criterion: str
    template: str  # a world name or file; "" means the lesson's own world
    steps: int
    trials: int
    competence: str | None = None


@dataclass(frozen=True)
class Lesson:
    """``world`` is a built-in world name or file path, or an inline world table (a dict)."""

    name: str
    description: str
    world: str | dict[str, Any]
    seed: int
    steps: tuple[TeachStep, ...]
    evaluation: Evaluation | None


class _Locator:
    """Finds the line of a key in the TOML text (tomllib keeps no positions)."""

    def __init__(self, text: str) -> None:
        self.lines = text.splitlines()

    def _find(self, pattern: str, start: int = 0, stop: int | None = None) -> int | None:
        rx = re.compile(pattern)
        for i in range(start, len(self.lines) if stop is None else stop):
            if rx.search(self.lines[i]):
                return i
        return None

    def _next_header(self, start: int) -> int:
        found = self._find(r"^\s*\[", start)
        return len(self.lines) if found is None else found

    def block(self, table: str | None, index: int = 0) -> tuple[int, int]:
        """Line span (start, stop) of the top level, ``[table]`` or the index-th ``[[table]]``."""
        if table is None:
            return 0, self._next_header(0)
        start = -1
        for _ in range(index + 1):
            found = self._find(rf"^\s*\[\[?\s*{re.escape(table)}\s*\]\]?\s*(#.*)?$", start + 1)
            if found is None:
                return 0, len(self.lines)
            start = found
        return start, self._next_header(start + 1)

    def line(self, table: str | None, key: str | None, index: int = 0) -> int:
        start, stop = self.block(table, index)
        if key is not None:
            found = self._find(rf"^\s*\"?{re.escape(key)}\"?\s*=", start, stop)
            if found is None:
                found = self._find(rf"\b{re.escape(key)}\b", start, stop)
            if found is not None:
                return found + 1
        return start + 1


def parse_lesson(text: str, source: str, teachers: Mapping[str, OptionSpec]) -> Lesson:
    """Parse and validate lesson ``text``; ``source`` names the file in error messages."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{source}: not valid TOML: {exc}") from None
    return _Parser(data, source, _Locator(text), teachers).lesson()


class _Parser:
    def __init__(
        self, data: dict[str, Any], source: str, loc: _Locator, teachers: Mapping[str, OptionSpec]
    ) -> None:
        self.data, self.source, self.loc, self.teachers = data, source, loc, teachers
        self.known_actions: set[str] = set(PRIMITIVES)

    def fail(self, table: str | None, key: str | None, msg: str, index: int = 0) -> NoReturn:
        where = f"{table} {index + 1}: " if table == "teach" else f"{table}: " if table else ""
        field_part = f"field '{key}': " if key else ""
        line = self.loc.line(table, key, index)
        raise ValidationError(f"{self.source} line {line}: {where}{field_part}{msg}")

    def get(
        self,
        table: dict[str, Any],
        key: str,
        kind: type,
        where: tuple[str | None, int],
        required: bool = True,
        default: Any = None,
    ) -> Any:
        if key not in table:
            if required:
                self.fail(where[0], None, f"missing required field '{key}'", where[1])
            return default
        value = table[key]
        ok = isinstance(value, kind) and not (kind is int and isinstance(value, bool))
        if not ok:
            self.fail(where[0], key, f"expected {kind.__name__}, got {value!r}", where[1])
        return value

    def lesson(self) -> Lesson:
        top = (None, 0)
        self.unknown_keys(self.data, TOP_KEYS, top)
        name = self.get(self.data, "name", str, top)
        robot = self.get(self.data, "robot", str, top)
        if robot != "khepera":
            self.fail(None, "robot", f"this is a Khepera lesson format, got robot {robot!r}")
        description = self.get(self.data, "description", str, top)
        world = self.data.get("world")
        if not isinstance(world, str | dict):
            self.fail(None, "world", "give a world name, a world file, or a [world] table"
                      if world is not None else "missing required field 'world'")
        seed = self.get(self.data, "seed", int, top)
        if seed < 0:
            self.fail(None, "seed", "must be 0 or more")
        raw_steps = self.get(self.data, "teach", list, top)
        if not raw_steps:
            self.fail(None, "teach", "the curriculum is empty")
        steps = tuple(self.teach_step(raw, i) for i, raw in enumerate(raw_steps))
        evaluation = self.evaluation(world)
        return Lesson(name, description, world, seed, steps, evaluation)

    def unknown_keys(
        self, table: dict[str, Any], allowed: set[str], where: tuple[str | None, int]
    ) -> None:
        for key in table:
            if key not in allowed:
                self.fail(
                    where[0],
                    key,
                    f"unknown field; expected one of {', '.join(sorted(allowed))}",
                    where[1],
                )

    def teach_step(self, raw: Any, i: int) -> TeachStep:
        where = ("teach", i)
        if not isinstance(raw, dict):
            self.fail("teach", None, "each [[teach]] entry must be a table", i)
        self.unknown_keys(raw, TEACH_KEYS, where)
        label = self.get(raw, "competence", str, where)
        level = self.get(raw, "level", str, where)
        for key, check, value in (
            ("competence", check_label, label),
            ("level", check_level, level),
        ):
            try:
                check(value)
            except ValidationError as exc:
                self.fail("teach", key, str(exc), i)
        if level == "sequence" and "actions" in raw:
            step = self.sequence_step(raw, i, label)
        else:
            step = self.teacher_step(raw, i, label, level)
        self.known_actions.add(label)
        return step

    def sequence_step(self, raw: dict[str, Any], i: int, label: str) -> TeachStep:
        where = ("teach", i)
        for key in ("teacher", "episodes", "options"):
            if key in raw:
                self.fail("teach", key, "a sequence given by 'actions' takes no teacher", i)
        actions = self.get(raw, "actions", list, where)
        if not actions:
            self.fail("teach", "actions", "a sequence needs at least one action", i)
        for action in actions:
            if not isinstance(action, str) or action not in self.known_actions:
                self.fail(
                    "teach",
                    "actions",
                    f"unknown action {action!r}; known: {', '.join(sorted(self.known_actions))}",
                    i,
                )
            if action == label:
                self.fail("teach", "actions", f"sequence {label!r} cannot contain itself", i)
        continuous = self.get(raw, "continuous", bool, where, required=False, default=False)
        return TeachStep(i, label, "sequence", actions=tuple(actions), continuous=continuous)

    def teacher_step(self, raw: dict[str, Any], i: int, label: str, level: str) -> TeachStep:
        where = ("teach", i)
        if "actions" in raw:
            self.fail("teach", "actions", f"only a sequence takes 'actions', not a {level}", i)
        teacher = self.get(raw, "teacher", str, where)
        if teacher not in self.teachers:
            self.fail(
                "teach",
                "teacher",
                f"unknown teacher {teacher!r}; known: {', '.join(sorted(self.teachers))}",
                i,
            )
        episodes = self.get(raw, "episodes", int, where, required=False, default=1)
        if not 1 <= episodes <= MAX_EPISODES:
            self.fail("teach", "episodes", f"must be between 1 and {MAX_EPISODES}", i)
        options = self.get(raw, "options", dict, where, required=False, default={})
        self.check_options(options, self.teachers[teacher], teacher, i)
        continuous = self.get(raw, "continuous", bool, where, required=False, default=False)
        k = self.get(raw, "k", int, where, required=False)
        if k is not None and not 1 <= k <= 50:
            self.fail("teach", "k", "must be between 1 and 50", i)
        return TeachStep(i, label, level, teacher, episodes, dict(options), (), continuous, k)

    def check_options(
        self, options: dict[str, Any], spec: OptionSpec, teacher: str, i: int
    ) -> None:
        for key, value in options.items():
            if key not in spec:
                known = ", ".join(sorted(spec)) or "none"
                self.fail(
                    "teach", key, f"teacher {teacher!r} has no option {key!r}; options: {known}", i
                )
            allowed = spec[key]
            if isinstance(allowed, tuple):
                if value not in allowed:
                    valid = ", ".join(map(str, allowed))
                    self.fail("teach", key, f"must be one of {valid}, got {value!r}", i)
                continue
            if allowed is str and isinstance(value, str) and value.startswith("@"):
                continue
            bad_bool = allowed is not bool and isinstance(value, bool)
            if bad_bool or not isinstance(value, allowed):
                self.fail("teach", key, f"expected {allowed.__name__}, got {value!r}", i)
            if allowed is str and key.endswith("action") and value not in self.known_actions:
                self.fail(
                    "teach",
                    key,
                    f"unknown action {value!r}; known: {', '.join(sorted(self.known_actions))}",
                    i,
                )

    def evaluation(self, world: str | dict[str, Any]) -> Evaluation | None:
        raw = self.data.get("evaluation")
        if raw is None:
            return None
        where = ("evaluation", 0)
        if not isinstance(raw, dict):
            self.fail(None, "evaluation", "must be a table")
        self.unknown_keys(raw, EVAL_KEYS, where)
        criterion = self.get(raw, "criterion", str, where)
        try:
            parse_criterion(criterion)
        except ValidationError as exc:
            self.fail("evaluation", "criterion", str(exc))
        template = self.get(raw, "template", str, where, required=False, default="")
        steps = self.get(raw, "steps", int, where, required=False, default=600)
        trials = self.get(raw, "trials", int, where, required=False, default=30)
        for key, value in (("steps", steps), ("trials", trials)):
            if value < 1:
                self.fail("evaluation", key, "must be 1 or more")
        competence = self.get(raw, "competence", str, where, required=False)
        if competence is not None and competence not in self.known_actions - set(PRIMITIVES):
            self.fail("evaluation", "competence", f"{competence!r} is not taught by this lesson")
        return Evaluation(criterion, template, steps, trials, competence)
