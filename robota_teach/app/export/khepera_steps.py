"""Khepera step rows from stored records, read straight off the canonical JSON text.

Stored payloads are canonical JSON (sorted keys, no whitespace), so the fields a step row needs
sit in known places: a teaching step's ``action`` opens its payload, ``"state":[...]`` and
``"pose":[...]`` are flat number lists, and a trajectory chunk's columns are arrays in key
order. Those slices are the row's values; their numbers stay text (see ``rows.StepBatch``). A
key can only be matched where it is a key, since inside a JSON string every ``"`` is escaped.
Anything that does not have the expected shape (an older layout, an escaped string) is decoded
the ordinary way instead, upcast to its current schema, and gives the same row.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Iterator
from typing import Any

from robota_teach.app.export.rows import (
    KHEPERA_COLUMNS,
    KHEPERA_FEATURES,
    Record,
    Row,
    StepBatch,
    payload_of,
)
from robota_teach.core.khepera.competences import GOAL_LABEL
from robota_teach.core.trajectory import competence_of
from robota_teach.storage.store import SessionInfo

STEP_KINDS = {"PrimitiveMoulded": "mould", "NegativeExampleMarked": "negative",
              "GoalMarked": "goal", "CompetenceExecuted": "execute"}
Fields = tuple[str, str, str | None]  # action, features, pose


MOULD = "PrimitiveMoulded"
_MOULDS = re.compile(r'\n\{"action":"([^"\\]*)","continuous":(?:true|false),"executed":\[[^\]]*\]'
                     r'(?:,"pose":(?:null|\[([^\]]+)\]))?,"state":\[([^\]]+)\]\}(?=\n)')
"""A moulding step's canonical payload (any schema version) on a line of its own: action, pose
(if any), state. Matched over many payloads joined by newlines: as many matches as payloads
means each matched a whole line, since every match starts at a line's newline and ends at the
next one (which it leaves for the next match)."""


def khepera_batches(info: SessionInfo, chunks: Iterable[list[Row]], size: int, sources: bool
                    ) -> Iterator[StepBatch]:
    rows = _KheperaRows(info)
    for chunk in chunks:
        at = 0
        ends = [k for k, row in enumerate(chunk) if row[2] != MOULD]
        ends.append(len(chunk))
        for end in ends:
            while at < end:  # a run of moulding steps, read together
                take = chunk[at:min(end, at + size - rows.count)]
                rows.moulds(take)
                if sources:
                    rows.batch.sources.extend((Record._make(row), 1) for row in take)
                at += len(take)
                if rows.count >= size:
                    yield rows.batch
                    rows.batch.clear()
                    rows.count = 0
            if end == len(chunk):
                break
            row, before = chunk[end], rows.count
            kind = STEP_KINDS.get(row[2])
            if kind is not None:
                rows.teach(row, kind)
            else:
                rows.other(Record._make(row))
            if sources:
                rows.batch.sources.append((Record._make(row), rows.count - before))
            if rows.count >= size:
                yield rows.batch
                rows.batch.clear()
                rows.count = 0
            at = end + 1
    if rows.count or rows.batch.sources:
        yield rows.batch


class _KheperaRows:
    """Turns records into the rows of the current batch, following the episodes."""

    def __init__(self, info: SessionInfo) -> None:
        self.info = info
        trial = info.settings.get("trial")
        self.run_episode = int(trial) + 1 if trial is not None else 1
        self.episode: int | None = None  # 1-based, counting every episode the session began
        self.episodes = 0
        self.competence = ""
        self.step = 0
        self.new_batch()

    def new_batch(self) -> None:
        self.batch = b = StepBatch("khepera", self.info.name, KHEPERA_COLUMNS, KHEPERA_FEATURES)
        self.count = 0
        c = b.cols
        self._episode, self._kind, self._step = c["episode"], c["kind"], c["step"]
        self._tick, self._position, self._competence = c["tick"], c["position"], c["competence"]
        self._primitive, self._collided = c["primitive"], c["collided"]
        self._block, self._poses, self._positions = b.block, b.poses, b.positions

    def moulds(self, rows: list[Row]) -> None:
        """Consecutive moulding steps, their payloads matched all at once."""
        found = _MOULDS.findall("\n" + "\n".join([r[4] for r in rows]) + "\n")
        if len(found) != len(rows):  # some other shape: one at a time
            for row in rows:
                self.teach(row, "mould")
            return
        n = len(rows)
        positions = [r[0] for r in rows]
        self._episode.extend([self.episode] * n)
        self._kind.extend(["mould"] * n)
        self._step.extend(range(self.step, self.step + n))
        self._tick.extend([r[5] for r in rows])
        self._position.extend(positions)
        self._competence.extend([self.competence] * n)
        self._primitive.extend([f[0] for f in found])
        self._collided.extend([None] * n)
        self._block.extend([f[2] for f in found])
        self._poses.extend([f[1] or None for f in found])
        self._positions.extend(positions)
        self.step += n
        self.count += n

    def teach(self, row: Row, kind: str) -> None:
        """A teaching step (mould, negative, goal or intermediate-mode execution)."""
        position, text = row[0], row[4]
        found = _fast_step(text, kind != "goal")
        action, features, pose = found if found is not None else _decoded_step(Record._make(row))
        execute = kind == "execute"
        self._episode.append(None if execute else self.episode)
        self._kind.append(kind)
        self._step.append(self.step)
        self._tick.append(row[5])
        self._position.append(position)
        self._competence.append("" if execute else self.competence)
        self._primitive.append(GOAL_LABEL if kind == "goal" else action)
        self._collided.append(None)
        self._block.append(features)
        self._poses.append(pose)
        self._positions.append(position)
        self.step += 1
        self.count += 1

    def other(self, r: Record) -> None:
        t = r.event_type
        if t == "LearningStarted":
            self.episodes += 1
            self.episode, self.competence, self.step = self.episodes, payload_of(r)["label"], 0
        elif t == "LearningStopped":
            self.episode, self.competence, self.step = None, "", 0
        elif t == "TrajectoryRecorded":
            self._chunk(r)
        elif t == "RunStepped":
            self._run_step(r)

    def _run_step(self, r: Record) -> None:
        """One step of a run recorded in the old layout, one event per step."""
        p = payload_of(r)
        chain = tuple(p["chain"])
        self._episode.append(1)
        self._kind.append("run")
        self._step.append(p["step"])
        self._tick.append(r.tick)
        self._position.append(r.position)
        self._competence.append(competence_of(chain))
        self._primitive.append(chain[-1])
        self._collided.append(p["collided"])
        self._block.append(_numbers(p["state"]))
        self._poses.append(None)
        self._positions.append(r.position)
        self.count += 1

    def _chunk(self, r: Record) -> None:
        """A trajectory chunk is columnar already: its columns extend the batch's."""
        first, chains, states, poses, ticks, collided = chunk_columns(r)
        n = len(chains)
        self._episode.extend([self.run_episode] * n)
        self._kind.extend(["run"] * n)
        self._step.extend(range(first, first + n))
        self._tick.extend(ticks)
        self._position.extend([r.position] * n)
        self._competence.extend([competence_of(chain) for chain in chains])
        self._primitive.extend([chain[-1] for chain in chains])
        self._collided.extend(collided)
        self._block.extend(states)
        self._poses.extend(poses)
        self._positions.extend([r.position] * n)
        self.count += n


# ---- reading payload text ------------------------------------------------------------------

def _decoded_step(r: Record) -> Fields:
    """A teaching step's action, features and pose (None when it recorded none), decoded."""
    p = payload_of(r)
    pose = p.get("pose")
    return p.get("action", GOAL_LABEL), _numbers(p["state"]), (
        None if pose is None else _numbers(pose))


def _fast_step(text: str, has_action: bool) -> Fields | None:
    action = ""
    if has_action:
        if not text.startswith('{"action":"'):
            return None
        end = text.find('"', 11)
        action = text[11:end]
        if "\\" in action:
            return None
    i = text.find('"state":[')
    j = text.find("]", i)
    if i < 0 or j < 0:
        return None
    k = text.find('"pose":')
    if k < 0 or text.startswith("null", k + 7):
        return action, text[i + 9:j], None
    if text[k + 7] != "[":
        return None
    return action, text[i + 9:j], text[k + 8:text.find("]", k)]


def chunk_columns(r: Record) -> tuple[int, list[Any], list[str], list[str | None], list[int],
                                      list[bool]]:
    """A trajectory chunk's first step, chains, states, poses, ticks and collisions."""
    found = _fast_chunk(r.text)
    if found is not None:
        return found
    p = payload_of(r)
    return (int(p["first_step"]), p["chains"], [_numbers(s) for s in p["states"]],
            [_numbers(q) for q in p["poses"]], p["ticks"], p["collided"])


_CHUNK_KEYS = ('{"chains":', ',"collided":[', '],"first_step":', ',"poses":[[', ']],"states":[[',
               ']],"ticks":[', ']}')


def _fast_chunk(text: str) -> tuple[int, list[Any], list[str], list[str | None], list[int],
                                    list[bool]] | None:
    marks = []
    at = 0
    for key in _CHUNK_KEYS:
        at = text.find(key, at)
        if at < 0:
            return None
        marks.append((at, at + len(key)))
    parts = [text[marks[n][1]:marks[n + 1][0]] for n in range(len(marks) - 1)]
    if marks[-1][1] != len(text):
        return None
    chains, collided, first, poses, states, ticks = parts
    steps = states.split("],[")
    columns = (json.loads(chains), [v == "true" for v in collided.split(",")], int(first),
               poses.split("],["), steps, [int(v) for v in ticks.split(",")])
    if any(len(c) != len(steps) for c in (columns[0], columns[1], columns[3], columns[5])):
        return None
    return (columns[2], columns[0], steps, columns[3], columns[5],  # type: ignore[return-value]
            columns[1])


def _numbers(values: Iterable[Any]) -> str:
    """Numbers as the comma-separated text they are stored as (``str`` of a float is its
    shortest round-trip form, as in canonical JSON)."""
    return ",".join(map(str, values))
