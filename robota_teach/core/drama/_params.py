"""Parameters and small value types of the DRAMA network (see ``drama.py`` and docs/drama.md)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any, NamedTuple

from robota_teach.core.errors import ValidationError


def check_units(units: Sequence[str]) -> tuple[str, ...]:
    names = tuple(units)
    if not names:
        raise ValidationError("a DRAMA network needs at least one unit")
    for name in names:
        if not isinstance(name, str) or not name or name != name.strip():
            raise ValidationError(f"invalid DRAMA unit name {name!r}")
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise ValidationError(f"duplicate DRAMA unit name {name!r}")
        seen.add(name)
    return names


def modality(name: str) -> str:
    """The modality of a unit name: the part before the first ':' (the whole name if none)."""
    return name.split(":", 1)[0]


@dataclass(frozen=True)
class DramaParams:
    """The constants of equations 1-4 as settled in docs/drama.md.

    a: confidence increment of eq. 2 (and the weight unit of the running mean of eq. 1).
    e: tolerance of eq. 4, in ticks of delay. It is a *relative* tolerance on the activation:
       G fires when ``lambda**e >= y_j / tp_ij > lambda**-e`` (half-open), which with e = 0.5
       selects exactly one tick, the recorded delay rounded to the nearest tick.
    T: winner-take-all divisor of eq. 4: a learned connection fires only if its cf is greater
       than ``max(cf) / T`` of its competitors (must be > 1).
    decay: lambda, the self-connection tp_ii; activation decays as ``y = lambda**age``.
    floor: a unit is active while ``lambda**age > floor``; this fixes the memory span.
    learn_tolerance: ticks; a sample whose delay differs from tp by more than this is not
       averaged into tp (eq. 1) but into a challenger delay (see _learning.py).
    robust_tp: False gives the plain paper rule (eq. 1 averages every sample).
    fixed_cf: default confidence stored on fixed (predefined) connections; informative only.
    """

    a: float = 1.0
    e: float = 0.5
    T: float = 3.0
    decay: float = 0.98
    floor: float = 0.002
    learn_tolerance: float = 3.0
    robust_tp: bool = True
    fixed_cf: float = 1.0

    def __post_init__(self) -> None:
        checks = [
            (self.a > 0 and math.isfinite(self.a), "a must be a positive number"),
            (0 < self.e <= 0.5, "e must be in (0, 0.5] ticks"),
            (self.T > 1 and math.isfinite(self.T), "T must be greater than 1"),
            (0 < self.decay < 1, "decay must be in (0, 1)"),
            (0 < self.floor < 1, "floor must be in (0, 1)"),
            (self.learn_tolerance >= 0, "learn_tolerance must be >= 0"),
            (self.fixed_cf > 0 and math.isfinite(self.fixed_cf), "fixed_cf must be positive"),
        ]
        for ok, message in checks:
            if not ok:
                raise ValidationError(f"DRAMA parameter error: {message}")

    @property
    def memory_ticks(self) -> int:
        """The largest age (in ticks) at which a unit is still active."""
        age = int(math.log(self.floor) / math.log(self.decay))
        while self.decay ** (age + 1) > self.floor:
            age += 1
        while age > 0 and self.decay**age <= self.floor:
            age -= 1
        return age

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> DramaParams:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValidationError(f"unknown DRAMA parameter(s): {', '.join(unknown)}")
        return cls(**data)


class Connection(NamedTuple):
    """One connection src -> dst as shown to users.

    delay: the recorded delay in ticks, signed: positive when dst followed src in the
    demonstrations (forward), negative when dst came before src (backward, tp > 1).
    """

    src: str
    dst: str
    tp: float
    cf: float
    delay: float
    fixed: bool
