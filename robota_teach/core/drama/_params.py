"""Parameters, presets and small value types of the DRAMA network (see docs/drama.md).

Two presets: ``paper`` computes equations 1-4 as printed (with the reading of each garbled
term given in docs/drama.md), ``robust`` is the reconstruction the lessons were built on. Each
way the reconstruction departs from the printed equations is one boolean field of
:class:`DramaParams` (:data:`DEVIATIONS`): ``False`` as printed, ``True`` as reconstructed. The
defaults are the ``robust`` preset, so ``DramaParams()`` means what it always meant.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields, replace
from typing import Any, NamedTuple

from robota_teach.core.errors import ValidationError
from robota_teach.core.wording import unknown

# The named deviations, in the order docs/drama.md and the ablation table list them.
DEVIATIONS: tuple[str, ...] = (
    "flip_ratio",
    "cf_confirming",
    "robust_tp",
    "cues_are_inputs",
    "inputs_associate",
    "cue_wta",
    "replay_episode",
    "fire_at_delay",
    "relative_e",
    "fixed_exempt",
    "quiet_learning",
)
PRESETS: tuple[str, ...] = ("paper", "robust")
DEFAULT_PRESET = "robust"
PAPER_E = 0.005  # absolute tolerance of the printed eq. 4 (docs/drama.md, section 4)
PAPER_FIXED_CF = 1000.0  # predefined connections win the printed winner-take-all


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
    """The constants of equations 1-4 and the switches of the reconstruction's deviations.

    Constants:

    a: confidence increment of eq. 2 (and the weight unit of the running mean of eq. 1).
    e: tolerance of eq. 4. With ``relative_e`` it is in ticks of delay, in (0, 0.5]: G fires
       when ``lambda**e >= y_j / tp_ij > lambda**-e``, which with e = 0.5 selects exactly one
       tick. Without, it is the printed absolute bound ``|tp_ij - y_j| < e``, in (0, 1).
    T: winner-take-all divisor of eq. 4: a learned connection fires only if its cf is greater
       than ``max(cf) / T`` of its competitors (must be > 1).
    decay: lambda, the self-connection tp_ii; activation decays as ``y = lambda**age``.
    floor: a unit is active while ``lambda**age > floor``; this fixes the memory span.
    learn_tolerance: ticks; how close a sample's delay must be to tp to confirm it
       (``cf_confirming``) or to be averaged into it (``robust_tp``).
    fixed_cf: confidence stored on fixed (predefined) connections. It matters only when they
       take part in the winner-take-all (``fixed_exempt`` off).

    Deviations (False: as printed; True: as reconstructed; docs/drama.md section 5):

    flip_ratio: eq. 1 samples ``y_j / y_i`` (source over target), not the printed ``y_i / y_j``.
    cf_confirming: eq. 2 adds ``a`` only when the sample confirms tp, not at every association.
    robust_tp: eq. 1: a sample that disagrees with tp feeds a challenger, not the mean.
    cues_are_inputs: only units with a live input trace drive learned connections; units the
       network fired drive fixed connections only (they cannot chain).
    inputs_associate: only input traces take part in association, at the age of their input;
       as printed, every active unit does, with its activation whatever set it.
    cue_wta: a second winner-take-all over the cue's own learned connections.
    replay_episode: a cue with backward winners replays its episode in the original order.
    fire_at_delay: G reads the source's activation at this tick, so a delay d fires d ticks
       after the source; as printed, G reads ``y_j(t-1)`` and fires d + 1 ticks after.
    relative_e: eq. 4's tolerance is relative (in ticks), not the printed absolute ``e``.
    fixed_exempt: fixed connections bypass the winner-take-all and are left out of its maxima.
    quiet_learning: read by robot drivers: learned connections do not fire while the network
       learns from a demonstration (only the fixed reflexes do).
    """

    a: float = 1.0
    e: float = 0.5
    T: float = 3.0
    decay: float = 0.98
    floor: float = 0.002
    learn_tolerance: float = 3.0
    robust_tp: bool = True
    fixed_cf: float = 1.0
    flip_ratio: bool = True
    cf_confirming: bool = True
    cues_are_inputs: bool = True
    inputs_associate: bool = True
    cue_wta: bool = True
    replay_episode: bool = True
    fire_at_delay: bool = True
    relative_e: bool = True
    fixed_exempt: bool = True
    quiet_learning: bool = True

    def __post_init__(self) -> None:
        for name in DEVIATIONS:
            if not isinstance(getattr(self, name), bool):
                raise ValidationError(f"DRAMA parameter error: {name} must be true or false")
        numbers = ("a", "e", "T", "decay", "floor", "learn_tolerance", "fixed_cf")
        for name in numbers:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValidationError(f"DRAMA parameter error: {name} must be a number")
        e_ok = 0 < self.e <= 0.5 if self.relative_e else 0 < self.e < 1
        checks = [
            (self.a > 0 and math.isfinite(self.a), "a must be a positive number"),
            (e_ok, "e must be in (0, 0.5] ticks" if self.relative_e
             else "e must be in (0, 1) (an absolute tolerance on the activation)"),
            (self.T > 1 and math.isfinite(self.T), "T must be greater than 1"),
            (0 < self.decay < 1, "decay must be in (0, 1)"),
            (0 < self.floor < 1, "floor must be in (0, 1)"),
            (0 <= self.learn_tolerance < math.inf, "learn_tolerance must be >= 0"),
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

    @property
    def lag(self) -> int:
        """Ticks between the activation eq. 4 reads and the tick it fires in (0 or 1)."""
        return 0 if self.fire_at_delay else 1

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> DramaParams:
        """Parameters from a dict of field values; missing fields take the defaults."""
        return cls(**_known(data))

    @classmethod
    def preset(cls, name: str, overrides: dict[str, Any] | None = None) -> DramaParams:
        """The ``paper`` or ``robust`` preset, with optional field overrides."""
        if name not in PRESETS:
            raise ValidationError(unknown("DRAMA preset", name, PRESETS))
        base = cls() if name == "robust" else cls(
            e=PAPER_E, fixed_cf=PAPER_FIXED_CF, **{d: False for d in DEVIATIONS})
        return replace(base, **_known(overrides or {}))

    @classmethod
    def from_legacy(cls, data: dict[str, Any]) -> DramaParams:
        """Parameters written before the deviations had names (no ``cf_confirming`` field).

        Then ``robust_tp=False`` meant the whole plain rule of eq. 1-2: cf counted every
        association too. Everything else missing takes the robust defaults, as it did.
        """
        values = dict(data)
        if "cf_confirming" not in values and values.get("robust_tp") is False:
            values["cf_confirming"] = False
        return cls.from_dict(values)

    def preset_name(self) -> str:
        """``paper`` or ``robust`` when these parameters are exactly that preset, else
        ``custom``."""
        for name in PRESETS:
            if self == DramaParams.preset(name):
                return name
        return "custom"

    def deviations(self) -> dict[str, bool]:
        """Each named deviation and whether it is switched on."""
        return {name: bool(getattr(self, name)) for name in DEVIATIONS}


def _known(data: dict[str, Any]) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ValidationError("DRAMA parameters must be a table of names and values")
    known = {f.name for f in fields(DramaParams)}
    unknown = sorted(str(k) for k in set(data) - known)
    if unknown:
        words = "parameter" if len(unknown) == 1 else "parameters"
        raise ValidationError(f"unknown DRAMA {words}: {', '.join(unknown)}")
    return dict(data)


class Connection(NamedTuple):
    """One connection src -> dst as shown to users.

    delay: the recorded delay in ticks, signed: positive when dst followed src in the
    demonstrations (forward), negative when dst came before src (backward). For a fixed
    connection, the ticks after src at which it fires dst.
    """

    src: str
    dst: str
    tp: float
    cf: float
    delay: float
    fixed: bool
