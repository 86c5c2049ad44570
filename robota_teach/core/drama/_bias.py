"""Predefined knowledge and learning bias of ``drama.Drama``: fixed connections checked, and the
pairs of units an ``erase`` of two modalities reaches."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from robota_teach.core.errors import ValidationError

BoolArray = npt.NDArray[np.bool_]


def fixed_cf(delay: int, cf: float | None, delays: range, default_cf: float) -> float:
    """The confidence of a fixed connection after checking its delay (one of ``delays``)."""
    if isinstance(delay, bool) or not isinstance(delay, int) or delay not in delays:
        raise ValidationError(f"fixed delay must be an int in {delays.start}..{delays.stop - 1}, "
                              f"got {delay!r}")
    value = default_cf if cf is None else float(cf)
    if not (value > 0 and math.isfinite(value)):
        raise ValidationError(f"fixed cf must be positive, got {cf!r}")
    return value


def erase_mask(unit_modality: npt.NDArray[np.intp], a: int, b: int, fixed: BoolArray,
               keep_fixed: bool) -> BoolArray:
    """Every connection between modalities ``a`` and ``b``, both ways; fixed ones too unless
    ``keep_fixed``."""
    pair = np.outer(unit_modality == a, unit_modality == b)
    pair |= pair.T
    np.fill_diagonal(pair, False)
    if keep_fixed:
        pair &= ~fixed
    return pair


def blocked_pairs(blocked: BoolArray, modalities: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    rows, cols = np.nonzero(np.triu(blocked))
    return tuple((modalities[r], modalities[c]) for r, c in zip(rows, cols, strict=True))
