"""Robota's pure domain: events, unit naming, the DRAMA weights fold, the lesson format."""

from robota_teach.core.robota import events as events  # noqa: F401  (registers event types)
