"""Finding lesson files and handing each to the application module of its robot."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

from robota_teach.app.robots import robot_support
from robota_teach.core.errors import NotFoundError, ValidationError
from robota_teach.core.session import ROBOT_KINDS
from robota_teach.core.wording import unknown

LESSON_DIR = Path(__file__).resolve().parent.parent / "lessons"


@dataclass(frozen=True)
class LessonHeader:
    name: str
    robot: str
    description: str
    path: Path

    def to_dict(self) -> dict[str, str]:
        return {"name": self.name, "robot": self.robot, "description": self.description,
                "file": self.path.name}


def robot_module(robot: str) -> ModuleType:
    """The application module (``robota_teach.app.<robot>``) that teaches ``robot``."""
    return robot_support(robot).app()


def builtin_lessons() -> list[LessonHeader]:
    return sorted((read_header(p) for p in LESSON_DIR.glob("*.toml")), key=lambda h: h.name)


def find_lesson(name_or_file: str) -> LessonHeader:
    """A built-in lesson by name, or a lesson file by path."""
    for header in builtin_lessons():
        if header.name == name_or_file:
            return header
    path = Path(name_or_file)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise NotFoundError(f"no lesson file {path}")
        return read_header(path)
    raise NotFoundError(unknown("lesson", name_or_file, (h.name for h in builtin_lessons()))
                        + " (or give a lesson .toml file)")


def read_lesson_text(path: Path) -> str:
    """A lesson file's text, or a ValidationError naming the file."""
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValidationError(f"cannot read lesson {path}: {exc}") from None


def read_header(path: Path) -> LessonHeader:
    try:
        data: dict[str, Any] = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ValidationError(f"{path.name}: not a text file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{path.name}: {exc}") from None
    for key in ("name", "robot"):
        if not isinstance(data.get(key), str):
            raise ValidationError(f"{path.name}: field {key!r} is missing or not a string")
    if data["robot"] not in ROBOT_KINDS:
        raise ValidationError(
            f"{path.name}: field 'robot': {unknown('robot', data['robot'], ROBOT_KINDS)}"
        )
    return LessonHeader(data["name"], data["robot"], str(data.get("description", "")), path)
