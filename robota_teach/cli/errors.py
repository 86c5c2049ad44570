"""Which exceptions are the user's to see, and the one line each becomes.

Every message passes through :func:`~robota_teach.storage.database.mask_credentials`, so no
password of the database URL is ever printed, whatever produced the message.
"""

from __future__ import annotations

import sys
from typing import Any

from typer._click.exceptions import ClickException, UsageError

from robota_teach.core.errors import NotFoundError, RobotaTeachError
from robota_teach.storage.messages import damaged_message, first_line, mask_credentials


def describe_error(exc: BaseException, ctx: Any) -> tuple[str, int] | None:
    """(message, exit code) for an exception the user should see; None for a bug."""
    from robota_teach.cli.context import db_target

    target = _safe_target(ctx, db_target)
    described = _describe(exc, target)
    if described is None:
        return None
    message, code = described
    if isinstance(exc, NotFoundError):
        message += _close_sessions(message, ctx)
    return mask_credentials(message, target), code


def _close_sessions(message: str, ctx: Any) -> str:
    """`` (did you mean 'k1'?)`` after ``no session named 'k'`` when the database the command
    opened has sessions named like it; empty otherwise."""
    import re
    from difflib import get_close_matches

    from robota_teach.core.wording import one_of

    missing = re.fullmatch(r"no session named '(.+)'", message)
    root = ctx.find_root() if ctx is not None else None
    opened = root.obj if root is not None and isinstance(root.obj, dict) else {}
    store = opened.get("store") or opened.get("reader")
    if missing is None or store is None:
        return ""
    try:
        names = [info.name for info in store.list_sessions()]
    except Exception:  # noqa: BLE001  (a suggestion must never hide the error itself)
        return ""
    close = get_close_matches(missing.group(1), names, n=3)
    return f" (did you mean {one_of([repr(name) for name in close])}?)" if close else ""


def _describe(exc: BaseException, target: str | None) -> tuple[str, int] | None:
    if isinstance(exc, UsageError):
        return exc.format_message(), 2
    if isinstance(exc, ClickException):
        return exc.format_message(), exc.exit_code
    if isinstance(exc, RobotaTeachError):
        return str(exc), 1
    sa_exc = sys.modules.get("sqlalchemy.exc")  # looked up only if SQLAlchemy was loaded
    if sa_exc is not None and isinstance(exc, sa_exc.DBAPIError):
        damaged = damaged_message(exc, target)
        return damaged or f"database error: {first_line(exc)}", 1
    if sa_exc is not None and isinstance(exc, sa_exc.SQLAlchemyError):
        return f"database error: {first_line(exc)}", 1
    sqlite = sys.modules.get("sqlite3")  # the plain reader's driver (storage.reading)
    if sqlite is not None and isinstance(exc, sqlite.DatabaseError):
        damaged = damaged_message(exc, target)
        return damaged or f"database error: {first_line(exc)}", 1
    if isinstance(exc, UnicodeDecodeError):
        return "a file given is not UTF-8 text", 1
    if isinstance(exc, OSError):
        name = f": {exc.filename}" if getattr(exc, "filename", None) else ""
        return f"{exc.strerror or exc}{name}", 1
    if isinstance(exc, RecursionError):
        return "the input is nested too deeply to read", 1
    return None


def _safe_target(ctx: Any, db_target: Any) -> str | None:
    try:
        return str(db_target(ctx))
    except Exception:  # noqa: BLE001  (an unusable --db must not hide the original error)
        return None
