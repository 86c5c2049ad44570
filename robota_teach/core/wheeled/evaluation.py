"""What the learner learned: each vocabulary in both directions, landmark places, travel delays.

Every check retrieves from a quiet copy of the learner's network with learning off
(``Drama.retrieve``: the trigger's units are presented and everything the network fires is
listed):

- **word -> percept**: of the percepts of the word's vocabulary that hearing the word (its radio
  unit) recalls, the one the word is most confident of (highest cf, the paper's winner-take-all)
  among those its time parameter puts *after* the word must be the word's own (a box is sensed
  by either bumper half: either counts);
- **percept -> word**: likewise, of the vocabulary's words that sensing the percept makes the
  learner say, the most confident one its time parameter puts *before* the percept must be the
  percept's own word: the learner hears a word and then, following, senses what it labels, so
  a label precedes its percept, and what came after it is what followed it (the learner stops
  after every turn and hears "stop" after it). ``exact`` also reports the stricter reading,
  that nothing else of the vocabulary was recalled at all;
- **landmark places**: the ``dist`` and ``bearing`` units a landmark's word recalls are decoded
  into a point (see :mod:`.place`); its error is the distance to where the learner senses the
  landmark, and, as a second figure, to the landmark's centre;
- **travel delays**: the delay DRAMA recorded on the connection from one landmark's feature to
  another's, against the learner's own travel times between them, measured from its log.

Units of other vocabularies recalled alongside are listed but do not count.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any

from robota_teach.core.drama import Drama
from robota_teach.core.events import DomainEvent
from robota_teach.core.wheeled.events import LearnerSensed, RadioSent
from robota_teach.core.wheeled.place import PlaceCode
from robota_teach.core.wheeled.units import FEATURES, TICK_MS, radio_unit
from robota_teach.core.wheeled.vocabulary import Vocabulary, Word

PLACE_BOUND_CM = 25.0
Timed = tuple[DomainEvent, int]


def quiet_copy(net: Drama) -> Drama:
    twin = net.copy()
    twin.advance_idle(twin.memory_ticks + 1)
    return twin


def recall(net: Drama, units: Iterable[str]) -> list[str]:
    """The units the network fires when ``units`` are presented, in firing order, once each."""
    seen: list[str] = []
    for _offset, unit in net.retrieve([net.index(u) for u in units]):
        name = net.units[unit]
        if name not in seen:
            seen.append(name)
    return seen


def taught_vocabularies(vocabulary: Vocabulary, stream: Iterable[Timed]) -> tuple[str, ...]:
    """The vocabularies at least one of whose words the learner heard."""
    heard = {e.word for e, _t in stream if isinstance(e, RadioSent) and e.sender != "learner"
             and e.fault != "dropped"}
    return tuple(k for k in vocabulary.kinds() if any(w.word in heard for w in vocabulary.of(k)))


def evaluate_vocabulary(net: Drama, vocabulary: Vocabulary, kind: str) -> dict[str, Any]:
    words = vocabulary.of(kind)
    percepts = {u for w in words for u in w.percepts}
    word_units = {w.unit for w in words}
    strength = _confidences(net)
    rows = []
    for word in words:
        recalled = [u for u in recall(net, [word.unit]) if u in percepts]
        meant = _strongest(strength, [word.unit], {
            w.word: [u for u in w.percepts if u in recalled] for w in words}, after=True)
        said = [u for u in recall(net, word.percepts) if u in word_units]
        spoken = _strongest(strength, list(word.percepts), {
            w.word: [w.unit] for w in words if w.unit in said}, after=False)
        rows.append({
            "word": word.word, "bits": word.bits, "means": word.means,
            "percepts": list(word.percepts),
            "recalls": recalled, "strongest": meant,
            "word_to_percept": meant == word.word,
            "says": [u.split(":", 1)[1] for u in said],
            "strongest_word": spoken, "percept_to_word": spoken == word.word,
            "exact": bool(recalled) and set(recalled) <= set(word.percepts)
            and said == [word.unit],
        })
    forward = sum(1 for r in rows if r["word_to_percept"])
    backward = sum(1 for r in rows if r["percept_to_word"])
    return {
        "vocabulary": kind, "words": len(rows),
        "word_to_percept": forward / len(rows), "percept_to_word": backward / len(rows),
        "accuracy": (forward + backward) / (2 * len(rows)),
        "correct": forward + backward, "checks": 2 * len(rows),
        "exact": sum(1 for r in rows if r["exact"]) / len(rows), "items": rows,
    }


def _confidences(net: Drama) -> dict[tuple[str, str], tuple[float, float]]:
    """(cf, signed delay) of every learned connection."""
    return {(c.src, c.dst): (c.cf, c.delay) for c in net.connections() if not c.fixed}


def _strongest(strength: dict[tuple[str, str], tuple[float, float]], cues: list[str],
               candidates: dict[str, list[str]], after: bool) -> str | None:
    """Of the candidate words (each with the recalled units that stand for it), the one the
    cue is most confident of (the paper's winner-take-all on cf), counting only connections
    whose time parameter puts the unit ``after`` the cue (a percept follows the word that
    labels it) or before it. None when nothing qualifies or two tie."""
    def score(units: list[str]) -> float:
        found = [strength.get((c, u), (0.0, 0.0)) for c in cues for u in units]
        return max((cf for cf, delay in found if (delay > 0) == after and delay != 0),
                   default=0.0)

    scored = sorted(((score(units), word) for word, units in candidates.items() if units),
                    reverse=True)
    scored = [item for item in scored if item[0] > 0]
    if not scored or (len(scored) > 1 and scored[0][0] == scored[1][0]):
        return None
    return scored[0][1]


Landmark = tuple[tuple[float, float], Callable[[float, float], float]]
"""A landmark's centre, and the distance from a point to where the learner senses it."""


def evaluate_places(net: Drama, vocabulary: Vocabulary, place: PlaceCode,
                    home: tuple[float, float], landmarks: dict[str, Landmark]) -> dict[str, Any]:
    """Where each landmark word's recall puts the landmark, against where it is.

    The recalled ``dist`` and ``bearing`` units are decoded weighted by the word's confidence
    in each. ``error_cm`` is the distance to where the learner senses the landmark (the place
    its centre is in when it touches the box, or is on the foil or in the lamp's light: 0 inside
    it), ``centre_error_cm`` the distance to the landmark's centre."""
    strength = _confidences(net)
    rows = []
    for word in vocabulary.of("landmarks"):
        kind = word.means.split(":", 1)[1]
        if kind not in landmarks:
            continue
        units = [u for u in recall(net, [word.unit]) if u.startswith(("dist:", "bearing:"))]
        weights = [max(strength.get((word.unit, u), (0.0, 0.0))[0], 1e-9) for u in units]
        point = place.decode(units, weights)
        (true_x, true_y), distance_to = landmarks[kind]
        row: dict[str, Any] = {"word": word.word, "landmark": kind, "true": [true_x, true_y],
                               "units": units, "recalled": None, "error_cm": None,
                               "centre_error_cm": None}
        if point is not None:
            x, y = home[0] + point[0], home[1] + point[1]
            row["recalled"] = [round(x, 1), round(y, 1)]
            row["error_cm"] = round(distance_to(x, y), 1)
            row["centre_error_cm"] = round(math.hypot(x - true_x, y - true_y), 1)
        rows.append(row)
    located = [r for r in rows if r["error_cm"] is not None]
    mean = _mean([r["error_cm"] for r in located])
    return {
        "landmarks": len(rows), "located": len(located), "mean_error_cm": mean,
        "mean_centre_error_cm": _mean([r["centre_error_cm"] for r in located]),
        "bound_cm": PLACE_BOUND_CM,
        "within_bound": bool(rows) and len(located) == len(rows) and mean is not None
        and mean <= PLACE_BOUND_CM,
        "items": rows,
    }


def _mean(values: list[float]) -> float | None:
    return round(sum(values) / len(values), 1) if values else None


def travel_delays(net: Drama, stream: Iterable[Timed],
                  kinds: Iterable[str]) -> list[dict[str, Any]]:
    """For each ordered pair of landmarks the learner went between: DRAMA's recorded delay (on
    the strongest forward connection from one's feature to the other's) and the travel times
    measured from the log (first feature rise at one to the first at the next), over the trips
    short enough to be recorded (``within_memory`` of ``trips``: DRAMA can only associate what
    happens within its memory span)."""
    feature_kind = {u: k for k in kinds for u in FEATURES[k]}
    visits: list[tuple[int, str]] = []
    for event, _tick in stream:
        if isinstance(event, LearnerSensed) and event.value == 1 and event.unit in feature_kind:
            kind = feature_kind[event.unit]
            if not visits or visits[-1][1] != kind:
                visits.append((event.tick, kind))
    gaps: dict[tuple[str, str], list[int]] = {}
    for (t0, a), (t1, b) in zip(visits, visits[1:], strict=False):
        gaps.setdefault((a, b), []).append(t1 - t0)
    rows = []
    connections = {(c.src, c.dst): c for c in net.connections() if not c.fixed and c.delay > 0}
    for (a, b), ticks in sorted(gaps.items()):
        best = max((connections[(s, d)] for s in FEATURES[a] for d in FEATURES[b]
                    if (s, d) in connections), key=lambda c: c.cf, default=None)
        within = [t for t in ticks if t <= net.memory_ticks]
        rows.append({
            "from": a, "to": b, "trips": len(ticks), "within_memory": len(within),
            "measured_mean_s": _s(sum(within) / len(within)) if within else None,
            "measured_min_s": _s(min(within)) if within else None,
            "measured_max_s": _s(max(within)) if within else None,
            "recorded_s": None if best is None else _s(best.delay),
            "cf": None if best is None else best.cf,
        })
    return rows


def word_of(vocabulary: Vocabulary, unit: str) -> Word | None:
    for word in vocabulary.words:
        if radio_unit(word.word) == unit:
            return word
    return None


def _s(ticks: float) -> float:
    return round(ticks * TICK_MS / 1000, 2)
