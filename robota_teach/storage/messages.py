"""Messages about databases that never show a password (no SQLAlchemy needed to build them)."""

from __future__ import annotations

import re
from urllib.parse import quote, quote_plus

_URL_CREDENTIALS = re.compile(r"(\b[A-Za-z][A-Za-z0-9+.\-]*://[^:/@\s'\"]*):[^\s'\"]*@")


def password_of(target: str | None) -> str | None:
    """The password part of a URL's ``user:password@`` (everything up to its last ``@``)."""
    if not target or "://" not in target:
        return None
    rest = target.split("://", 1)[1]
    userinfo, at, _host = rest.rpartition("@")
    if not at or ":" not in userinfo:
        return None
    return userinfo.split(":", 1)[1] or None


def mask_credentials(text: str, target: str | None = None) -> str:
    """``text`` with the password of ``target`` and of any URL in it replaced by ``***``."""
    text = _URL_CREDENTIALS.sub(r"\1:***@", text)
    password = password_of(target)
    if password:
        for form in {password, quote(password, safe=""), quote_plus(password)}:
            # the password as a whole token: "postgres" as a password leaves "postgresql" be
            text = re.sub(rf"(?<![A-Za-z0-9]){re.escape(form)}(?![A-Za-z0-9])", "***", text)
    return text


DAMAGE_SIGNS = ("malformed", "not a database", "disk image", "file is encrypted")


def damaged_message(exc: BaseException, target: str | None) -> str | None:
    """The message for a SQLite file that is damaged, or None if ``exc`` is something else."""
    text = first_line(exc)
    if not any(sign in text for sign in DAMAGE_SIGNS):
        return None
    name = target or "the database file"
    return (f"the database {name} is damaged ({text}); check it with "
            f"`sqlite3 {name} 'PRAGMA integrity_check'`, and restore it from a backup or from "
            "sessions exported with `robota-teach export`")


def first_line(exc: BaseException) -> str:
    """The first line of a (database driver's) error message, for a one-line report."""
    text = str(getattr(exc, "orig", None) or exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__
