"""Domain events: frozen dataclasses with a type name and a schema version.

Events are registered with :func:`event_type` when their module is imported; decoding a type not
registered yet imports every event module (``core.all_events``) first, so a command imports the
event modules of the robot it works on and not the others. Serialisation is canonical JSON
(sorted keys, no whitespace, no NaN), so the same event always encodes to the same bytes. Old
schema versions are upcast on read by functions registered with :func:`upcaster`; stored
payloads are never rewritten.

Lists in JSON come back as tuples, so decoded events stay immutable and compare equal to the
events that were encoded.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from typing import Any, ClassVar, NamedTuple, TypeVar

from robota_teach.core.errors import InvalidEventError

JSONDict = dict[str, Any]
Upcaster = Callable[[JSONDict], JSONDict]


@dataclasses.dataclass(frozen=True)
class DomainEvent:
    """Base of every event. Subclasses are frozen dataclasses registered with ``event_type``."""

    event_type: ClassVar[str] = ""
    schema_version: ClassVar[int] = 1
    robots: ClassVar[tuple[str, ...] | None] = None  # None: a stream of any robot may hold it
    kinds: ClassVar[tuple[str, ...] | None] = None  # None: teaching sessions and runs alike

    def to_payload(self) -> JSONDict:
        payload = dict(self.__dict__)
        for key, value in payload.items():
            if value.__class__ not in _SCALARS:
                payload[key] = _to_json(value)
        return payload


class NewEvent(NamedTuple):
    """An event about to be appended, with the logical tick it happened at."""

    event: DomainEvent
    tick: int = 0


class StoredEvent(NamedTuple):
    """An event as read back from a store: its envelope and the decoded (upcast) event."""

    position: int
    stream: str
    version: int
    event_type: str
    schema_version: int
    tick: int
    recorded_at: str
    event: DomainEvent


_SCALARS = frozenset({str, int, float, bool, type(None)})
_DECODER = json.JSONDecoder()
_REGISTRY: dict[str, type[DomainEvent]] = {}
_UPCASTERS: dict[tuple[str, int], Upcaster] = {}

E = TypeVar("E", bound=type[DomainEvent])


def event_type(
    name: str,
    version: int = 1,
    *,
    robots: tuple[str, ...] | None = None,
    kinds: tuple[str, ...] | None = None,
) -> Callable[[E], E]:
    """Class decorator: register ``cls`` as the event type ``name`` at schema ``version``.

    ``robots`` and ``kinds`` say which sessions' streams may hold it (by robot, and teaching
    session or recorded run); an import refuses it anywhere else. ``None`` allows any.
    """

    def register(cls: E) -> E:
        if name in _REGISTRY and _REGISTRY[name] is not cls:
            raise ValueError(f"event type {name!r} registered twice")
        cls.event_type = name
        cls.schema_version = version
        cls.robots = robots
        cls.kinds = kinds
        _REGISTRY[name] = cls
        return cls

    return register


def upcaster(name: str, from_version: int) -> Callable[[Upcaster], Upcaster]:
    """Register a function turning a ``name`` payload of ``from_version`` into the next version."""

    def register(fn: Upcaster) -> Upcaster:
        _UPCASTERS[(name, from_version)] = fn
        return fn

    return register


def registered_types() -> dict[str, type[DomainEvent]]:
    from robota_teach.core import all_events  # noqa: F401

    return dict(_REGISTRY)


def canonical_json(value: Any) -> str:
    """The one canonical JSON text of ``value``: sorted keys, compact, UTF-8, no NaN."""
    try:
        return json.dumps(
            value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
        )
    except ValueError as exc:
        raise InvalidEventError(f"value cannot be stored as JSON: {exc}") from None


def encode(event: DomainEvent) -> str:
    return canonical_json(event.to_payload())


def upcast(name: str, version: int, payload: JSONDict) -> tuple[int, JSONDict]:
    """Bring a stored payload up to the registered schema version of its type."""
    cls = _lookup(name)
    if version > cls.schema_version:
        raise InvalidEventError(
            f"event {name!r} has schema version {version}, newer than this program knows "
            f"({cls.schema_version})"
        )
    while version < cls.schema_version:
        step = _UPCASTERS.get((name, version))
        if step is None:
            raise InvalidEventError(f"no upcaster for event {name!r} from version {version}")
        payload = step(dict(payload))
        version += 1
    return version, payload


def decode(name: str, version: int, payload_json: str) -> DomainEvent:
    """Decode a stored payload of type ``name`` at schema ``version`` into its current event."""
    try:
        payload, end = _DECODER.raw_decode(payload_json)  # canonical JSON has no padding
    except (TypeError, ValueError) as exc:
        raise InvalidEventError(f"payload of {name!r} is not valid JSON: {exc}") from None
    if end != len(payload_json) or payload.__class__ is not dict:
        raise InvalidEventError(f"payload of {name!r} is not a canonical JSON object")
    cls = _REGISTRY.get(name)
    if cls is not None and version == cls.schema_version:  # fast path: flat current events
        for value in payload.values():
            if value.__class__ is list or value.__class__ is dict:
                break
        else:
            try:
                return cls(**payload)
            except TypeError:
                pass  # reported with its reason below
    return from_payload(name, version, payload)


def from_payload(name: str, version: int, payload: JSONDict) -> DomainEvent:
    cls = _REGISTRY.get(name) or _lookup(name)
    if version != cls.schema_version:
        version, payload = upcast(name, version, payload)
    for key, value in payload.items():
        if value.__class__ is list or value.__class__ is dict:
            payload[key] = _from_json(value)
    try:
        return cls(**payload)
    except TypeError:
        from robota_teach.core.validation import check_payload

        check_payload(cls, payload)  # names the field
        raise InvalidEventError(f"payload does not fit event {name!r}") from None


def _lookup(name: str) -> type[DomainEvent]:
    cls = _REGISTRY.get(name)
    if cls is None:  # not imported yet: import every module that registers event types
        from robota_teach.core import all_events  # noqa: F401

        cls = _REGISTRY.get(name)
    if cls is None:
        raise InvalidEventError(f"unknown event type {name!r}")
    return cls


def _to_json(value: Any) -> Any:
    if isinstance(value, tuple | list):
        if all(v.__class__ in _SCALARS for v in value):
            return list(value)  # the common case (state vectors, table rows), without recursion
        return [_to_json(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _to_json(v) for k, v in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if hasattr(value, "item") and callable(value.item):  # numpy scalars
        return value.item()
    return value


def _from_json(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_from_json(v) for v in value)
    if isinstance(value, dict):
        return {k: _from_json(v) for k, v in value.items()}
    return value
