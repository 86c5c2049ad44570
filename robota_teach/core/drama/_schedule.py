"""When a source fires its targets: eq. 4 in ticks (see docs/drama.md).

A *schedule* maps an age of the source (ticks since it fired) to the targets that fire at that
age. Fixed connections have one from their delays; a cue's learned connections have one built
from its row of tp and cf, rebuilt only when that row changes, so a tick costs a dictionary
lookup per active unit instead of a scan of the matrices.

Eq. 4 fires target i from source j when ``|tp_ij - y_j| < e``. A connection's *offset* is the
age of the source at which that holds exactly, ``log(tp) / log(decay)``; the tolerance then
selects the integer ages around it (relative, in ticks, or the printed absolute bound on the
activation). As printed, G reads ``y_j(t-1)``, so every age is one tick later (``lag``).
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Collection, Mapping

import numpy as np
import numpy.typing as npt

from robota_teach.core.drama._params import DramaParams

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


class Schedule:
    """What a source fires: ``fire[age]`` = targets at that age of the source; ``ages`` sorted
    (computed when first asked for: only the idle path needs it)."""

    __slots__ = ("_ages", "fire")

    def __init__(self, fire: Mapping[int, Collection[int]]) -> None:
        self.fire = fire
        self._ages: tuple[int, ...] | None = None

    @property
    def ages(self) -> tuple[int, ...]:
        if self._ages is None:
            self._ages = tuple(sorted(self.fire))
        return self._ages

    @classmethod
    def of(cls, fire: Mapping[int, Collection[int]]) -> Schedule:
        return cls(fire)


NOTHING = Schedule({})


def cue_schedule(tp_row: FloatArray, cf_row: FloatArray, fixed_row: npt.NDArray[np.bool_],
                 params: DramaParams, log_decay: float, memory: int) -> Schedule:
    """When (at which age of the cue) each candidate learned target of the cue fires.

    Candidates: the learned connections with cf > 0; with ``cue_wta``, only those whose cf
    beats the cue's strongest one divided by T (a winner-take-all over the cue's own
    connections). Without ``replay_episode`` a target fires where eq. 4 holds for its tp.
    With it, targets fire by their signed temporal delay s (s > 0: the target followed the
    cue; s < 0: it preceded it): if any candidate is backward the cue recalls its whole
    episode in its original order, from the oldest element, one tick after the cue
    (offset = s - min(s) + 1); otherwise each target fires at s.
    """
    idx = np.flatnonzero((cf_row > 0) & ~fixed_row)
    if idx.size == 0:
        return NOTHING
    win = idx
    if params.cue_wta:
        cf = cf_row[idx]
        win = idx[cf > cf.max() / params.T]
    offsets = np.log(tp_row[win]) / log_decay
    if params.replay_episode:
        s = offsets if params.flip_ratio else -offsets
        offsets = s - s.min() + 1.0 if s.min() < 0 else s
    return Schedule.of(firing_ages(win, offsets, params, log_decay, memory))


class RowCache:
    """Cue schedules kept up to date connection by connection, when that is possible.

    Without ``cue_wta`` and ``replay_episode`` (the printed eq. 4) the ages at which a target
    fires depend on its own tp only, so an association that changes a few connections of a row
    updates those few, not the whole row. That keeps the printed network, whose activity can
    spread to every unit on every tick, affordable. The schedules handed out share the cache's
    sets: a holder must drop a row's schedule when the row changes (the network does).
    """

    def __init__(self, params: DramaParams, log_decay: float, memory: int) -> None:
        self.params, self.log_decay, self.memory = params, log_decay, memory
        self.enabled = not (params.cue_wta or params.replay_episode)
        self.rising = [-math.exp(k * log_decay) for k in range(memory + 1)]
        self.ages: dict[int, dict[int, tuple[int, ...]]] = {}  # row -> target -> ages
        self.fires: dict[int, dict[int, set[int]]] = {}  # row -> age -> targets
        self.dirty: dict[int, set[int]] = {}

    def copy(self) -> RowCache:
        twin = RowCache.__new__(RowCache)
        twin.__dict__.update(self.__dict__)
        twin.ages = {r: dict(t) for r, t in self.ages.items()}
        twin.fires = {r: {a: set(t) for a, t in f.items()} for r, f in self.fires.items()}
        twin.dirty = {r: set(t) for r, t in self.dirty.items()}
        return twin

    def clear(self) -> None:
        self.ages.clear()
        self.fires.clear()
        self.dirty.clear()

    def changed(self, rows: list[int], targets: list[int]) -> None:
        for row, target in zip(rows, targets, strict=True):
            if row in self.fires:
                self.dirty.setdefault(row, set()).add(target)

    def schedule(self, cue: int, tp_row: FloatArray, cf_row: FloatArray,
                 fixed_row: npt.NDArray[np.bool_]) -> Schedule:
        fire = self.fires.get(cue)
        if fire is None:
            ages, fire = self.ages[cue], self.fires[cue] = {}, {}
            todo: set[int] = set(np.flatnonzero((cf_row > 0) & ~fixed_row).tolist())
        else:
            ages, todo = self.ages[cue], self.dirty.pop(cue, set())
        for target in todo:
            for age in ages.pop(target, ()):
                members = fire[age]
                members.discard(target)
                if not members:
                    del fire[age]
            if cf_row[target] > 0 and not fixed_row[target]:
                when = self.ages_of(math.log(float(tp_row[target])) / self.log_decay)
                if when:
                    ages[target] = when
                for age in when:
                    fire.setdefault(age, set()).add(target)
        return Schedule(fire)

    def ages_of(self, offset: float) -> tuple[int, ...]:
        """The source ages (lag included) at which a connection with this offset fires."""
        p, lag = self.params, self.params.lag
        if p.relative_e:
            k = math.ceil(offset - p.e)
            ok = k < offset + p.e and 0 <= k <= self.memory
            return (k + lag,) if ok else ()
        tp = math.exp(offset * self.log_decay)
        first = bisect_right(self.rising, -(tp + p.e))
        stop = bisect_left(self.rising, -(tp - p.e))
        return tuple(range(first + lag, stop + lag))


def fixed_schedules(tp: FloatArray, fixed: npt.NDArray[np.bool_], params: DramaParams,
                    log_decay: float, memory: int) -> dict[int, Schedule]:
    """Source -> schedule of its fixed connections (predefined knowledge)."""
    off = fixed.copy()
    np.fill_diagonal(off, False)
    out: dict[int, Schedule] = {}
    for src in np.flatnonzero(off.any(axis=1)).tolist():
        targets = np.flatnonzero(off[src])
        offsets = np.log(tp[src, targets]) / log_decay
        if params.relative_e:  # fixed delays are whole ticks: fire at the recorded one
            offsets = np.round(offsets)
        out[src] = Schedule.of(firing_ages(targets, offsets, params, log_decay, memory))
    return out


def firing_ages(targets: IntArray, offsets: FloatArray, params: DramaParams, log_decay: float,
                memory: int) -> dict[int, tuple[int, ...]]:
    """Eq. 4, first condition: the source ages at which each target fires, grouped by age.

    Relative: the integer ages k with ``-e <= k - offset < e``. Absolute (as printed): the k
    with ``|decay**offset - decay**k| < e``. Only k <= memory (the source must be active);
    the ages returned include the lag of the printed ``y_j(t-1)``.
    """
    if params.relative_e:
        ticks = np.ceil(offsets - params.e)
        hit = (ticks < offsets + params.e) & (ticks >= 0) & (ticks <= memory)
        ages, chosen = ticks[hit].astype(np.intp), targets[hit]
    else:
        ages, chosen = _absolute_ages(targets, offsets, params.e, log_decay, memory)
    return _group(ages + params.lag, chosen)


def _absolute_ages(targets: IntArray, offsets: FloatArray, e: float, log_decay: float,
                   memory: int) -> tuple[IntArray, IntArray]:
    """Every k in 0..memory with |decay**offset - decay**k| < e, for each target.

    decay**k falls with k, so the ages of one target are a run: from the first k with
    decay**k < tp + e to the last with decay**k > tp - e.
    """
    rising = -np.exp(np.arange(memory + 1) * log_decay)  # -decay**k, increasing in k
    tp = np.exp(offsets * log_decay)
    first = np.searchsorted(rising, -(tp + e), side="right")
    stop = np.searchsorted(rising, -(tp - e), side="left")
    counts = np.maximum(stop - first, 0)
    rows = np.repeat(np.arange(len(targets)), counts)
    starts = np.repeat(first - np.cumsum(counts) + counts, counts)
    ages = np.arange(rows.size) + starts
    return ages.astype(np.intp), targets[rows]


def _group(ticks: IntArray, chosen: IntArray) -> dict[int, tuple[int, ...]]:
    order = np.lexsort((chosen, ticks))
    ticks, chosen = ticks[order], chosen[order]
    ages, starts = np.unique(ticks, return_index=True)
    bounds = [*starts.tolist(), len(ticks)]
    members = chosen.tolist()
    return {
        age: tuple(members[bounds[k]:bounds[k + 1]]) for k, age in enumerate(ages.tolist())
    }


def candidates(schedules: dict[int, Schedule], stamps: dict[int, int], now: int
                ) -> tuple[list[int], list[int]]:
    """The connections (sources, targets, as two lists) whose schedule fires at ``now``."""
    src: list[int] = []
    tgt: list[int] = []
    for u, last in stamps.items():
        sched = schedules.get(u)
        if sched is not None:
            targets = sched.fire.get(now - last)
            if targets:
                src.extend([u] * len(targets))
                tgt.extend(targets)
    return src, tgt


def winners(cf: FloatArray, fixed: npt.NDArray[np.bool_], params: DramaParams, src: list[int],
            tgt: list[int], sources: dict[int, int]) -> list[int]:
    """Eq. 4, second condition: the targets of the candidate connections src -> tgt whose cf
    beats max(cf from the active sources into the target) / T.

    The sources are the cues (``cues_are_inputs``) or every active unit; fixed connections are
    left out of the maximum when ``fixed_exempt``.
    """
    if len(sources) == 1 or not tgt:
        return tgt
    rows = np.fromiter(sources, dtype=np.intp, count=len(sources))
    js, is_ = np.array(src, dtype=np.intp), np.array(tgt, dtype=np.intp)
    column = cf[np.ix_(rows, is_)]
    if params.fixed_exempt:
        column = np.where(fixed[np.ix_(rows, is_)], 0.0, column)
    wins = cf[js, is_] > column.max(axis=0) / params.T
    out: list[int] = is_[wins].tolist()
    return out
