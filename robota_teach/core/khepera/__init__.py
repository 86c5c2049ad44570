"""The Khepera teaching model: events, competences, the hierarchy fold and action selection."""

from robota_teach.core.khepera import events  # noqa: F401  (registers the event types)
