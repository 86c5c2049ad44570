"""Error types shared by every layer.

Anything raised as a :class:`RobotaTeachError` is a problem with the user's input or data; the CLI
prints it as one ``Error: ...`` line and exits 1. Any other exception is a bug.
"""


class RobotaTeachError(Exception):
    """Base class of all errors that are reported to the user, not as a traceback."""


class InvalidEventError(RobotaTeachError):
    """An event type, schema version or payload could not be decoded."""


class ConcurrencyConflictError(RobotaTeachError):
    """An append was made against a stale expected stream version."""

    def __init__(self, stream: str, expected: int, actual: int) -> None:
        super().__init__(
            f"stream {stream!r} is at version {actual}, but the append expected {expected}"
        )
        self.stream = stream
        self.expected = expected
        self.actual = actual


class NotFoundError(RobotaTeachError):
    """A named session, competence, lesson or other object does not exist."""


class ValidationError(RobotaTeachError):
    """User-supplied input (a lesson, a world, a state, a file) is malformed."""


DATA_ERRORS: tuple[type[BaseException], ...] = (
    RobotaTeachError, KeyError, TypeError, ValueError, IndexError, AttributeError,
    ArithmeticError, RecursionError,
)
"""What decoding, folding or simulating data it was never meant to see raises. Code that reads
stored or imported data it cannot trust (a damaged checkpoint, an imported file) catches these
and reports the data as bad; everywhere else they stay bugs."""
