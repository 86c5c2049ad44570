"""robota-teach: an event-sourced teaching database for robots taught by demonstration."""

__version__ = "0.1.0"
