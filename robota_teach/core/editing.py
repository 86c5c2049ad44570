"""Planning drops, restores, undos and redos: the retraction events each one appends.

Pure functions of a session's stream (all its events, in order). Each validates its request
and returns the events to append, or raises ``ValidationError`` / ``NotFoundError`` with the
reason; the caller appends them in one batch at the stream's version (``app.episodes``, or a
live teaching session's own append).

- A drop retracts an episode's events that still count, as few contiguous ranges as possible.
- A restore brings back every retraction that leaves out part of the episode, provided none of
  them also leaves out part of an episode not being restored.
- An undo retracts the last act that still counts, as ONE range (marked ``undo``), so undoing
  again walks back act by act, skipping what was dropped or undone already.
- A redo restores the latest undo still in force, as long as no act was taught after it
  (teaching on after an undo forgets what could be redone, as in any editor).

Every edit must leave a valid session. Given the robot's memory fold (``adapter``), each plan
folds the session as it would be after the edit, from its start, and refuses an edit that
leaves none (``app.episodes`` lets the memory projection fold it inside the append's
transaction instead, from a checkpoint, and asks :func:`check_folds` for the message only
when that fails): an episode restored while
an earlier one is open again because its learn stop was undone, a competence dropped while a
later one moulds it as an action (or restored without it). The message names the first event
that would no longer fold, and why.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from robota_teach.core.episodes import (
    Act,
    Episode,
    acts_of,
    describe_act,
    episodes_of,
    is_act_start,
    ranges,
)
from robota_teach.core.errors import NotFoundError, RobotaTeachError, ValidationError
from robota_teach.core.events import DomainEvent, StoredEvent
from robota_teach.core.projection import FoldAdapter
from robota_teach.core.retraction import (
    EventsRetracted,
    Retraction,
    RetractionRestored,
    Retractions,
    retraction_for,
)


def chosen_episodes(found: Sequence[Episode], numbers: Iterable[int], session: str
                    ) -> list[Episode]:
    """The episodes numbered ``numbers`` (each once, in order), or NotFoundError."""
    wanted = sorted(set(numbers))
    if not wanted:
        raise ValidationError("name at least one episode number")
    known = ("it has no episodes yet" if not found else "it has only episode 1"
             if len(found) == 1 else f"it has episodes 1 to {len(found)}")
    for n in wanted:
        if not 1 <= n <= len(found):
            raise NotFoundError(f"session {session!r} has no episode {n} ({known})")
    return [found[n - 1] for n in wanted]


def plan_drop(events: Sequence[StoredEvent], numbers: Iterable[int], session: str,
              reason: str = "", adapter: FoldAdapter | None = None
              ) -> tuple[list[Episode], list[EventsRetracted]]:
    found = episodes_of(events)
    chosen = chosen_episodes(found, numbers, session)
    for episode in chosen:
        if episode.in_progress:
            raise ValidationError(
                f"episode {episode.number} is still in progress; finish it before dropping it"
                + _how_to_finish(events))
        if episode.retracted == "yes":
            raise ValidationError(f"episode {episode.number} is dropped already")
    retractions = Retractions.of(events)
    planned = [retraction_for(run, reason or f"episode {episode.number} dropped")
               for episode in chosen
               for run in ranges(events, episode.members, skip=retractions.covers)]
    check_folds(events, planned, adapter, f"dropping {episodes_named(chosen)}")
    return chosen, planned


def _how_to_finish(events: Sequence[StoredEvent]) -> str:
    robot = getattr(events[0].event, "robot", "")
    return " (learn stop)" if robot == "khepera" else " (wait past the memory span)"


def plan_restore(events: Sequence[StoredEvent], numbers: Iterable[int], session: str,
                 adapter: FoldAdapter | None = None
                 ) -> tuple[list[Episode], list[RetractionRestored]]:
    found = episodes_of(events)
    chosen = chosen_episodes(found, numbers, session)
    numbers_chosen = {e.number for e in chosen}
    for episode in chosen:
        if episode.retracted == "no":
            raise ValidationError(f"episode {episode.number} is not dropped; nothing to restore")
    active = Retractions.of(events).active.values()
    targets = sorted({r.version: r for episode in chosen for r in active
                      if any(r.covers(e) for e in episode.members)}.values(),
                     key=lambda r: r.version)
    for retraction in targets:
        others = [e.number for e in found if e.number not in numbers_chosen
                  and any(retraction.covers(m) for m in e.members)]
        if others:
            raise ValidationError(
                f"the retraction at position {retraction.position} also leaves out episode "
                f"{others[0]}; restore both together, or use `restore`")
    planned = [RetractionRestored(r.version) for r in targets]
    check_folds(events, planned, adapter, f"restoring {episodes_named(chosen)}")
    return chosen, planned


def last_act(events: Sequence[StoredEvent]) -> Act | None:
    """The latest act with an event that still counts (what ``undo`` takes back)."""
    retractions = Retractions.of(events)
    for act in reversed(acts_of(events)):
        if any(not retractions.covers(e) for e in act.members):
            return act
    return None


def plan_undo(events: Sequence[StoredEvent], session: str, adapter: FoldAdapter | None = None
              ) -> tuple[Act, EventsRetracted]:
    act = last_act(events)
    if act is None:
        raise ValidationError(
            f"nothing to undo: no act of session {session!r} counts any more (it is back at "
            "its start)")
    retractions = Retractions.of(events)
    kept = [e for e in act.members if not retractions.covers(e)]
    inside = [e for e in events if kept[0].version <= e.version <= kept[-1].version]
    planned = retraction_for(inside, f"undo {act.description}", undo=True)
    check_folds(events, [planned], adapter, f"undoing {act.description}")
    return act, planned


def redoable(events: Sequence[StoredEvent]) -> list[Retraction]:
    """The undos ``redo`` can bring back, latest last."""
    active = Retractions.of(events).active
    stack: list[int] = []
    for stored in events:
        event = stored.event
        if isinstance(event, EventsRetracted):
            if event.undo:
                stack.append(stored.version)
        elif isinstance(event, RetractionRestored):
            if event.retraction_version in stack:
                stack.remove(event.retraction_version)
        elif is_act_start(events, stored):
            stack.clear()
    return [active[v] for v in stack if v in active]


def plan_redo(events: Sequence[StoredEvent], session: str, adapter: FoldAdapter | None = None
              ) -> tuple[Retraction, RetractionRestored]:
    stack = redoable(events)
    if not stack:
        raise ValidationError(
            f"nothing to redo in session {session!r}: redo brings back what undo took, until "
            "teaching goes on")
    planned = RetractionRestored(stack[-1].version)
    check_folds(events, [planned], adapter,
                f"redoing {stack[-1].reason.removeprefix('undo ')}")
    return stack[-1], planned


# ---- the result must fold ------------------------------------------------------------------

def check_folds(events: Sequence[StoredEvent], planned: Sequence[DomainEvent],
                adapter: FoldAdapter | None, doing: str) -> None:
    """Refuse ``planned`` (retractions or restores to append to ``events``) when the session
    they leave does not fold with ``adapter`` (no adapter: nothing to check).

    The fold runs from the session's start: whether an event folds depends on all before it.
    """
    if adapter is None:
        return
    stream = [*events, *_as_stored(events[-1], planned)]
    retractions = Retractions.of(stream)
    state = adapter.start()
    for stored in stream:
        if not retractions.kept(stored):
            continue
        try:
            state = adapter.apply(state, stored)
        except (RobotaTeachError, ValueError) as exc:
            raise ValidationError(
                f"{doing} would leave no valid session: its {describe_act(stored.event)} at "
                f"position {stored.position} would fail ({exc}){_hint(planned)}") from exc


def _as_stored(last: StoredEvent, planned: Sequence[DomainEvent]) -> list[StoredEvent]:
    """``planned`` numbered after ``last``, the stream's last event."""
    return [StoredEvent(last.position + n, last.stream, last.version + n, e.event_type,
                        e.schema_version, last.tick, last.recorded_at, e)
            for n, e in enumerate(planned, start=1)]


def _hint(planned: Sequence[DomainEvent]) -> str:
    if any(isinstance(e, RetractionRestored) for e in planned):
        return "; first redo or restore what was undone or dropped before it"
    return "; drop or undo what depends on it first"


def episodes_named(chosen: Sequence[Episode]) -> str:
    numbers = [str(e.number) for e in chosen]
    if len(numbers) == 1:
        return f"episode {numbers[0]}"
    return f"episodes {', '.join(numbers[:-1])} and {numbers[-1]}"
