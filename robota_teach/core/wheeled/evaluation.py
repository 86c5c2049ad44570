"""What the learner learned: each vocabulary in both directions, landmark places, travel delays.

Every check retrieves from a quiet copy of the learner's network with learning off
(``Drama.retrieve``: the trigger's units are presented and everything the network fires is
listed):

- **word -> percept**: hearing the word (its radio unit) must recall the word's percept and no
  other percept of that vocabulary (a box is sensed by either bumper half: one or both count);
- **percept -> word**: sensing the percept (its units) must make the learner say that word and
  no other word of the vocabulary;
- **landmark places**: the ``dist`` and ``bearing`` units a landmark's word recalls are decoded
  into a point (see :mod:`.place`); its error is the distance to the landmark's centre;
- **travel delays**: the delay DRAMA recorded on the connection from one landmark's feature to
  another's, against the learner's own travel times between them, measured from its log.

Units of other vocabularies recalled alongside are listed but do not count.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from robota_teach.core.drama import Drama
from robota_teach.core.events import DomainEvent
from robota_teach.core.wheeled.events import LearnerSensed, RadioSent
from robota_teach.core.wheeled.place import PlaceCode
from robota_teach.core.wheeled.units import FEATURES, TICK_MS, radio_unit
from robota_teach.core.wheeled.vocabulary import Vocabulary, Word

PLACE_BOUND_CM = 40.0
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
            w.word: [u for u in w.percepts if u in recalled] for w in words})
        said = [u for u in recall(net, word.percepts) if u in word_units]
        spoken = _strongest(strength, list(word.percepts), {
            w.word: [w.unit] for w in words if w.unit in said})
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


def _confidences(net: Drama) -> dict[tuple[str, str], float]:
    return {(c.src, c.dst): c.cf for c in net.connections() if not c.fixed}


def _strongest(strength: dict[tuple[str, str], float], cues: list[str],
               candidates: dict[str, list[str]]) -> str | None:
    """Of the candidate words (each with the recalled units that stand for it), the one the
    cue is most confident of: the paper's winner-take-all on cf. None when nothing was
    recalled or two tie."""
    scored = sorted(((max(strength.get((c, u), 0.0) for c in cues for u in units), word)
                     for word, units in candidates.items() if units), reverse=True)
    if not scored or (len(scored) > 1 and scored[0][0] == scored[1][0]):
        return None
    return scored[0][1]


def evaluate_places(net: Drama, vocabulary: Vocabulary, place: PlaceCode,
                    home: tuple[float, float],
                    landmarks: dict[str, tuple[float, float]]) -> dict[str, Any]:
    """Where each landmark word's recall puts the landmark, against where it is."""
    rows = []
    for word in vocabulary.of("landmarks"):
        kind = word.means.split(":", 1)[1]
        if kind not in landmarks:
            continue
        units = [u for u in recall(net, [word.unit]) if u.startswith(("dist:", "bearing:"))]
        point = place.decode(units)
        true_x, true_y = landmarks[kind]
        row: dict[str, Any] = {"word": word.word, "landmark": kind, "true": [true_x, true_y],
                               "units": units, "recalled": None, "error_cm": None}
        if point is not None:
            x, y = home[0] + point[0], home[1] + point[1]
            row["recalled"] = [round(x, 1), round(y, 1)]
            row["error_cm"] = round(math.hypot(x - true_x, y - true_y), 1)
        rows.append(row)
    errors = [r["error_cm"] for r in rows if r["error_cm"] is not None]
    mean = round(sum(errors) / len(errors), 1) if errors else None
    return {
        "landmarks": len(rows), "located": len(errors), "mean_error_cm": mean,
        "bound_cm": PLACE_BOUND_CM,
        "within_bound": bool(rows) and len(errors) == len(rows) and mean is not None
        and mean <= PLACE_BOUND_CM,
        "items": rows,
    }


def travel_delays(net: Drama, stream: Iterable[Timed],
                  kinds: Iterable[str]) -> list[dict[str, Any]]:
    """For each ordered pair of landmarks the learner went between: DRAMA's recorded delay and
    the measured travel times (first feature rise at one to the first at the next). Only trips
    within the memory span can be recorded (``within_memory``)."""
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
    connections = {(c.src, c.dst): c for c in net.connections() if not c.fixed}
    for (a, b), ticks in sorted(gaps.items()):
        best = max((connections[(s, d)] for s in FEATURES[a] for d in FEATURES[b]
                    if (s, d) in connections), key=lambda c: c.cf, default=None)
        mean = sum(ticks) / len(ticks)
        within = [t for t in ticks if t <= net.memory_ticks]
        rows.append({
            "from": a, "to": b, "trips": len(ticks), "within_memory": len(within),
            "measured_mean_s": _s(mean),
            "measured_min_s": _s(min(ticks)), "measured_max_s": _s(max(ticks)),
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
