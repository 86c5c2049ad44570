"""What every figure writer shares."""

from __future__ import annotations

from pathlib import Path


def png_unless_named(path: object) -> str | None:
    """The format to save ``path`` in: PNG when it has no suffix (so the file written is
    exactly the one named, not ``path.png``), else what its suffix says."""
    return None if Path(str(path)).suffix else "png"
