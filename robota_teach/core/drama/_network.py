"""DRAMA, the dynamical recurrent associative memory of Billard (1999).

Pure numpy, no I/O, no clock, no randomness. docs/drama.md gives the printed equations, how we
read them (the ``paper`` preset) and each deviation of the reconstruction (``robust``).

Public interface::

    net = Drama(units=("ir:chest_left", "arm:right_up", "key:1", ...), params=DramaParams())
    net.units / net.index(name) / net.modality(name) / net.clock (index of the next tick)
    net.tick(inputs, learn=True, recall=True) -> list[int]   # one tick; outputs sorted
    net.tick_named(names, ...) -> list[str]
    net.echo(units, learn=True)   # units fired last tick, reported back as inputs of that tick
    net.advance_idle(n, recall=True) -> list[(tick, unit)]  # == n x tick([]), jumps when quiet
    net.retrieve(trigger, max_ticks=None) -> list[(offset, unit)]  # side-effect free query
    net.set_fixed(src, dst, delay=1, cf=None); net.is_fixed(src, dst)
    net.erase(modality_a, modality_b, keep_fixed=False); net.allow(a, b); net.erased_pairs
    net.export_params() -> dict; net.load_params(d, replace=True, strict=True)
    net.to_state() -> dict; Drama.from_state(d); net.matrices_bytes(); net.matrices_digest()
    net.connections(min_cf=0.0, limit=None) -> list[Connection]; net.matrices(); net.copy()

Units are addressed by index (int) or name (str) wherever a unit is expected; ``tick`` is
typed for indices and returns indices (``tick_named`` takes and returns names).

The state of a tick: each unit has an *input trace* (the tick of its last external input), an
*echo* (the tick its own firing was last reported back as an input, e.g. an actuator the
network moved) and an *excitation* (the tick it was last activated by the network). Its
activation is ``y = decay ** age`` of the newest of the three while ``y > floor``. With the
``robust`` defaults only input traces and echoes take part in association, only input-traced
units (cues) drive learned connections, and any active unit drives fixed connections (why: see
docs/drama.md, section 5). With ``cues_are_inputs`` / ``inputs_associate`` off, as
printed, every active unit does both, with its activation.
"""

from __future__ import annotations

import copy as _copy
import hashlib
import math
from bisect import bisect_left
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from robota_teach.core.drama import _bias
from robota_teach.core.drama import _io as drama_io
from robota_teach.core.drama._learning import Slots, associate
from robota_teach.core.drama._params import Connection, DramaParams, check_units, modality
from robota_teach.core.drama._schedule import (
    RowCache,
    Schedule,
    candidates,
    cue_schedule,
    fixed_schedules,
    winners,
)
from robota_teach.core.errors import NotFoundError, ValidationError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]

__all__ = ["Connection", "Drama", "DramaParams", "modality"]


class Drama:
    """A fully connected DRAMA network over named units (one unit per detector bit)."""

    def __init__(self, units: Sequence[str], params: DramaParams | None = None) -> None:
        self.params = params if params is not None else DramaParams()
        self.units: tuple[str, ...] = check_units(units)
        self._index = {name: k for k, name in enumerate(self.units)}
        self._modalities = tuple(sorted({modality(u) for u in self.units}))
        mod_pos = {m: k for k, m in enumerate(self._modalities)}
        self._mod = np.array([mod_pos[modality(u)] for u in self.units], dtype=np.intp)
        n = len(self.units)
        self._slots: FloatArray = np.zeros((4, n, n))  # tp, cf, tp_alt, cf_alt (Slots order)
        self._tp, self._cf, self._tp_alt, self._cf_alt = self._slots
        self._fixed = np.zeros((n, n), dtype=bool)
        self._blocked = np.zeros((len(self._modalities),) * 2, dtype=bool)
        self._reset_diagonal()
        self._mem = self.params.memory_ticks
        self._log_decay = math.log(self.params.decay)
        self._pow = np.array([self.params.decay**k for k in range(self._mem + 1)])
        self.clock = 0
        self._lag = self.params.lag
        self._input_tick: dict[int, int] = {}
        self._echo_tick: dict[int, int] = {}
        self._excite_tick: dict[int, int] = {}
        self._sched: dict[int, Schedule] = {}
        self._rows = RowCache(self.params, self._log_decay, self._mem)
        self._fixed_out: dict[int, Schedule] = {}
        self._busy = False  # the last tick fired something (a cache for ``advance_idle``)

    # ----------------------------------------------------------------- names and indices
    def index(self, name: str) -> int:
        try:
            return self._index[name]
        except KeyError:
            raise NotFoundError(f"unknown DRAMA unit {name!r}") from None

    def modality(self, unit: int | str) -> str:
        return modality(self.units[self._unit(unit)])

    @property
    def modalities(self) -> tuple[str, ...]:
        return self._modalities

    @property
    def memory_ticks(self) -> int:
        return self._mem

    def _unit(self, unit: int | str) -> int:
        if isinstance(unit, str):
            return self.index(unit)
        if isinstance(unit, bool) or not isinstance(unit, int | np.integer):
            raise ValidationError(f"a DRAMA unit is an index or a name, not {unit!r}")
        if not 0 <= unit < len(self.units):
            raise NotFoundError(f"DRAMA unit index {unit} out of range 0..{len(self.units) - 1}")
        return int(unit)

    # ----------------------------------------------------------------------- dynamics
    def tick(
        self, inputs: Iterable[int] = (), learn: bool = True, recall: bool = True
    ) -> list[int]:
        """Advance one tick; ``inputs`` are the units whose bit turned on (eq. 3's x_i > 0).

        Order within a tick: expire decayed units; inputs set y = 1; excitation (eq. 3-4) is
        computed from the state before this tick's excitations (as printed, without
        ``fire_at_delay``: from the state of the previous tick, before this tick's inputs);
        then, if ``learn``, every new input is associated with the units that take part in
        association (eq. 1-2). ``recall=False`` leaves only fixed connections firing (e.g.
        while a demonstrator is teaching). Returns the units activated this tick by input or
        excitation, sorted.
        """
        now = self.clock
        new = sorted({self._unit(i) for i in inputs})
        self._prune(now)
        if self._lag:
            excited = self._excite(now, recall)
            _stamp(self._input_tick, new, now)
        else:
            _stamp(self._input_tick, new, now)
            excited = self._excite(now, recall)
        _stamp(self._excite_tick, sorted(excited), now)
        self._busy = bool(excited)
        if learn and new:
            self._associate(now, new)
        self.clock = now + 1
        return sorted(excited.union(new))

    def tick_named(
        self, names: Iterable[str] = (), learn: bool = True, recall: bool = True
    ) -> list[str]:
        """``tick`` with unit names in and out."""
        out = self.tick([self.index(n) for n in names], learn=learn, recall=recall)
        return [self.units[k] for k in out]

    def echo(self, units: Iterable[int | str], learn: bool = True) -> None:
        """Units reported back as inputs of the last computed tick, after it was computed.

        An actuator the network moved at tick t is seen by its event detector at tick t; the
        detector's input reaches the network after the network computed t. The echoed units
        are associated (if ``learn``) as inputs of t, with the units that take part in
        association, this tick's inputs and earlier echoes included. Being the network's own
        activity, an echo is not a cue (``cues_are_inputs``) and changes no firing of tick t.
        Units that were inputs of t already are skipped.
        """
        if self.clock == 0:
            raise ValidationError("no tick computed yet: nothing to echo")
        now = self.clock - 1
        done = {u for trace in (self._input_tick, self._echo_tick)
                for u, t in trace.items() if t == now}
        new = sorted({self._unit(u) for u in units} - done)
        _stamp(self._echo_tick, new, now)
        if learn and new:
            self._associate(now, new)

    def advance_idle(self, ticks: int, recall: bool = True, until_firing: bool = False
                     ) -> list[tuple[int, int]]:
        """Run ``ticks`` input-free ticks; exactly ``ticks`` calls of ``tick([])``.

        Ticks where nothing can fire are skipped in one step (cost independent of ``ticks``).
        Returns the (absolute tick, unit) firings that happened on the way, usually none. With
        ``until_firing`` it stops just after the first tick at which something fired (so an
        echo can follow it); ``clock`` tells how far it got.
        """
        if ticks < 0:
            raise ValidationError(f"cannot advance by a negative number of ticks ({ticks})")
        end = self.clock + ticks
        fired: list[tuple[int, int]] = []
        while self.clock < end:
            if not self._busy:  # after a tick that fired, the next is just as likely to
                nxt = self._next_firing(recall)
                if nxt is None or nxt >= end:
                    self._prune(end - 1)
                    self.clock = end
                    break
                self.clock = max(self.clock, nxt)
            now = self.clock
            fired.extend((now, u) for u in self.tick((), learn=False, recall=recall))
            if until_firing and fired:
                break
        return fired

    def retrieve(
        self, trigger: Iterable[int | str], max_ticks: int | None = None
    ) -> list[tuple[int, int]]:
        """Present ``trigger`` to a quiet copy of the dynamic state and let the network run.

        Returns the (tick offset, unit) firings by excitation, offset 0 being the trigger tick
        (the trigger units themselves are not listed at offset 0). Learning is off and the
        network's own clock and traces are left untouched. ``max_ticks`` defaults to twice the
        memory span.
        """
        horizon = 2 * self._mem if max_ticks is None else max_ticks
        if horizon < 1:
            raise ValidationError(f"max_ticks must be at least 1, got {horizon}")
        trig = sorted({self._unit(u) for u in trigger})
        saved = (self.clock, self._input_tick, self._echo_tick, self._excite_tick)
        self._input_tick, self._echo_tick, self._excite_tick = {}, {}, {}
        try:
            start = self.clock
            fired = [(0, u) for u in self.tick(trig, learn=False) if u not in trig]
            fired += [(t - start, u) for t, u in self.advance_idle(horizon - 1)]
        finally:
            self.clock, self._input_tick, self._echo_tick, self._excite_tick = saved
        return fired

    def activation(self, unit: int | str) -> float:
        """y of ``unit`` after the last computed tick (0.0 when not active)."""
        last = self._last(self._unit(unit))
        age = self.clock - 1 - last
        return float(self._pow[age]) if last >= 0 and 0 <= age <= self._mem else 0.0

    def active_units(self) -> list[int]:
        """Units with y > floor after the last computed tick, sorted."""
        both = set(self._input_tick) | set(self._echo_tick) | set(self._excite_tick)
        return sorted(k for k in both if self.activation(k) > 0.0)

    def _last(self, unit: int) -> int:
        """The tick ``unit`` was last activated (input, echo or excitation); -1 if never."""
        return max(self._input_tick.get(unit, -1), self._echo_tick.get(unit, -1),
                   self._excite_tick.get(unit, -1))

    def _newest(self) -> dict[int, int]:
        """Every unit with a stamp -> the tick of its newest activation."""
        newest = dict(self._excite_tick)
        for trace in (self._echo_tick, self._input_tick):
            for u, t in trace.items():
                if t > newest.get(u, -1):
                    newest[u] = t
        return newest

    def _prune(self, now: int) -> None:
        """Drop expired units. The traces are kept in firing order (see ``_stamp``), so only
        the expired front of each is visited: O(expired), not O(active). As printed, eq. 4
        reads y(t-1), so a source stays one tick longer."""
        oldest = now - self._mem - self._lag
        for trace in (self._input_tick, self._echo_tick, self._excite_tick):
            while trace:
                unit = next(iter(trace))
                if trace[unit] >= oldest:
                    break
                del trace[unit]

    def _excite(self, now: int, recall: bool) -> set[int]:
        out: set[int] = set()
        p = self.params
        newest = None
        if self._fixed_out or not p.cues_are_inputs:
            newest = self._newest()
        if self._fixed_out:
            assert newest is not None
            src, tgt = candidates(self._fixed_out, newest, now)
            if not p.fixed_exempt:
                tgt = winners(self._cf, self._fixed, p, src, tgt, newest)
            out.update(tgt)
        if recall:
            cues = self._input_tick if p.cues_are_inputs else newest
            assert cues is not None
            src, tgt = candidates({c: self._schedule(c) for c in cues}, cues, now)
            if tgt:
                out.update(winners(self._cf, self._fixed, p, src, tgt, cues))
        return out

    def _schedule(self, cue: int) -> Schedule:
        sched = self._sched.get(cue)
        if sched is None:
            sched = self._sched[cue] = self._build_schedule(cue)
        return sched

    def _build_schedule(self, cue: int) -> Schedule:
        if self._rows.enabled:
            return self._rows.schedule(cue, self._tp[cue], self._cf[cue], self._fixed[cue])
        return cue_schedule(self._tp[cue], self._cf[cue], self._fixed[cue], self.params,
                            self._log_decay, self._mem)

    def _next_firing(self, recall: bool) -> int | None:
        """The earliest tick >= clock at which some connection could fire, if any."""
        best: int | None = None
        sources: list[tuple[int, Schedule]] = []
        newest = self._newest() if self._fixed_out or not self.params.cues_are_inputs else {}
        for u, last in newest.items():
            if u in self._fixed_out:
                sources.append((last, self._fixed_out[u]))
        if recall:
            cues = self._input_tick if self.params.cues_are_inputs else newest
            sources += [(t, self._schedule(c)) for c, t in cues.items()]
        for last, sched in sources:
            k = bisect_left(sched.ages, self.clock - last)
            if k < len(sched.ages):
                when = last + sched.ages[k]
                if best is None or when < best:
                    best = when
        return best

    # ----------------------------------------------------------------------- learning
    def _partners(self, now: int) -> dict[int, int]:
        """The units a new input associates with, and the tick each was activated."""
        if self.params.inputs_associate:
            traced = dict(self._input_tick)
            for u, t in self._echo_tick.items():
                if t > traced.get(u, -1):
                    traced[u] = t
        else:
            traced = self._newest()
        if self._lag:  # kept one tick longer for eq. 4; association needs y(t) > floor
            traced = {u: t for u, t in traced.items() if now - t <= self._mem}
        return traced

    def _associate(self, now: int, new: list[int]) -> None:
        """Eq. 1-2 for every pair (new input, partner), in both directions."""
        fresh = set(new)
        partners = self._partners(now)
        traced = sorted(partners)
        src: list[int] = []
        dst: list[int] = []
        ages: list[int] = []
        for i in new:
            pairs = [j for j in traced if j != i and (j not in fresh or j > i)]
            src += pairs
            dst += [i] * len(pairs)
            ages += [now - partners[j] for j in pairs]
        if not src:
            return
        ratio = self._pow[np.array(ages, dtype=np.intp)]  # y_j / y_i (y_i = 1)
        forward, backward = (ratio, 1.0 / ratio) if self.params.flip_ratio else (
            1.0 / ratio, ratio)
        js, is_ = np.array(src, dtype=np.intp), np.array(dst, dtype=np.intp)
        self._learn(np.concatenate((js, is_)), np.concatenate((is_, js)),
                    np.concatenate((forward, backward)))
        for k in fresh.union(src):
            self._sched.pop(k, None)

    def _learn(self, src: IntArray, dst: IntArray, sample: FloatArray) -> None:
        ok = ~(self._fixed[src, dst] | self._blocked[self._mod[src], self._mod[dst]])
        if not ok.all():
            src, dst, sample = src[ok], dst[ok], sample[ok]
        if src.size:
            slots = self._slots
            slots[:, src, dst] = associate(slots[:, src, dst], sample, self.params,
                                           self._log_decay)
            if self._rows.enabled:
                self._rows.changed(src.tolist(), dst.tolist())

    def _slot_matrices(self) -> Slots:
        """The four per-connection matrices (views, not copies)."""
        return Slots(self._tp, self._cf, self._tp_alt, self._cf_alt)

    # -------------------------------------------------------- predefined knowledge, bias
    def set_fixed(
        self, src: int | str, dst: int | str, delay: int = 1, cf: float | None = None
    ) -> None:
        """Wire a predefined connection: ``dst`` fires ``delay`` ticks after ``src`` does.

        Fixed connections are never changed by learning and are driven by any active source
        (input, echo or excitation); with ``fixed_exempt`` they bypass the winner-take-all.
        tp = decay ** delay (as printed, decay ** (delay - 1): eq. 4 reads y(t-1)).
        """
        s, d = self._unit(src), self._unit(dst)
        if s == d:
            raise ValidationError("a fixed connection needs two different units")
        delays = range(self._lag, self._mem + self._lag + 1)
        value = _bias.fixed_cf(delay, cf, delays, self.params.fixed_cf)
        for m in self._slot_matrices():
            m[s, d] = 0.0
        self._tp[s, d] = self.params.decay ** (delay - self._lag)
        self._cf[s, d] = value
        self._fixed[s, d] = True
        self._derived_changed()

    def is_fixed(self, src: int | str, dst: int | str) -> bool:
        s, d = self._unit(src), self._unit(dst)
        return s != d and bool(self._fixed[s, d])

    def erase(self, modality_a: str, modality_b: str, keep_fixed: bool = False) -> int:
        """Remove all connections between two modalities (both directions) and block their
        relearning; fixed ones too unless ``keep_fixed``. Returns how many were removed."""
        ma, mb = self._modality_pos(modality_a), self._modality_pos(modality_b)
        pair = _bias.erase_mask(self._mod, ma, mb, self._fixed, keep_fixed)
        removed = int(np.count_nonzero(pair & ((self._cf > 0) | self._fixed)))
        for m in self._slot_matrices():
            m[pair] = 0.0
        self._fixed[pair] = False
        self._blocked[ma, mb] = self._blocked[mb, ma] = True
        self._derived_changed()
        return removed

    def allow(self, modality_a: str, modality_b: str) -> None:
        """Lift an ``erase`` block: the two modalities may associate again."""
        ma, mb = self._modality_pos(modality_a), self._modality_pos(modality_b)
        self._blocked[ma, mb] = self._blocked[mb, ma] = False

    @property
    def erased_pairs(self) -> tuple[tuple[str, str], ...]:
        return _bias.blocked_pairs(self._blocked, self._modalities)

    def _modality_pos(self, name: str) -> int:
        if name not in self._modalities:
            raise NotFoundError(f"unknown modality {name!r} (known: {', '.join(self._modalities)})")
        return self._modalities.index(name)

    def _reset_diagonal(self) -> None:
        for m in self._slot_matrices():
            np.fill_diagonal(m, 0.0)
        np.fill_diagonal(self._tp, self.params.decay)
        np.fill_diagonal(self._fixed, True)

    def _derived_changed(self) -> None:
        self._sched.clear()
        self._rows.clear()
        self._fixed_out = fixed_schedules(self._tp, self._fixed, self.params, self._log_decay,
                                          self._mem)

    # ------------------------------------------------------- export, state, inspection
    def export_params(self) -> dict[str, Any]:
        """The network's knowledge (all connections by unit name, and erased modality pairs),
        JSON-able with tuples, for download into another session or robot."""
        return drama_io.export_knowledge(self)

    def load_params(self, data: dict[str, Any], replace: bool = True, strict: bool = True) -> None:
        """Load knowledge from ``export_params``. ``replace`` clears this network's connections
        first (a transfer); otherwise the loaded connections are merged in (a download).
        ``strict`` rejects unknown unit or modality names; otherwise they are skipped."""
        drama_io.load_knowledge(self, data, replace=replace, strict=strict)
        self._derived_changed()

    def to_state(self) -> dict[str, Any]:
        """Everything needed to continue exactly: params, knowledge, clock and traces."""
        return drama_io.state_of(self)

    @classmethod
    def from_state(cls, data: dict[str, Any]) -> Drama:
        return drama_io.network_from_state(cls, data)

    def matrices(self) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
        """Copies of (tp, cf, fixed); row = source j, column = target i."""
        return self._tp.copy(), self._cf.copy(), self._fixed.copy()

    def matrices_bytes(self) -> bytes:
        """tp, cf, tp_alt, cf_alt (little-endian float64) and fixed (uint8),
        each row-major: a deterministic dump of everything learned."""
        parts = [m.astype("<f8").tobytes() for m in self._slot_matrices()]
        return b"".join([*parts, self._fixed.astype(np.uint8).tobytes()])

    def matrices_digest(self) -> str:
        return hashlib.sha256(self.matrices_bytes()).hexdigest()

    def connections(self, min_cf: float = 0.0, limit: int | None = None) -> list[Connection]:
        """Off-diagonal connections (learned with cf > min_cf, and all fixed), strongest first."""
        return drama_io.list_connections(self, min_cf, limit)

    def copy(self) -> Drama:
        """An independent copy (matrices, traces and clock)."""
        twin = _copy.copy(self)
        twin._slots = self._slots.copy()
        twin._tp, twin._cf, twin._tp_alt, twin._cf_alt = twin._slots
        twin._fixed, twin._blocked = self._fixed.copy(), self._blocked.copy()
        twin._input_tick, twin._excite_tick = dict(self._input_tick), dict(self._excite_tick)
        twin._echo_tick = dict(self._echo_tick)
        twin._sched, twin._fixed_out = dict(self._sched), dict(self._fixed_out)
        twin._rows = self._rows.copy()
        if twin._rows.enabled:  # those schedules share the original's row cache
            twin._sched = {}
        return twin

    def __deepcopy__(self, memo: dict[int, Any]) -> Drama:
        return self.copy()


def _stamp(trace: dict[int, int], units: Iterable[int], now: int) -> None:
    """Record that ``units`` fired at ``now``, moving them to the end (firing order)."""
    for unit in units:
        trace.pop(unit, None)
        trace[unit] = now

