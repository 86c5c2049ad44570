"""Checking a written figure by reading the PNG back, not by its file size."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def assert_png_drawing(path: Path, min_width: int = 200, min_height: int = 150) -> None:
    """``path`` is a PNG of a real drawing: large enough, and not one flat colour."""
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    import matplotlib.image

    image = np.asarray(matplotlib.image.imread(path))
    height, width = image.shape[:2]
    assert width >= min_width and height >= min_height, (width, height)
    pixels = image.reshape(-1, image.shape[-1])
    colours = np.unique(np.round(pixels[:, :3] * 255).astype(int), axis=0)
    assert len(colours) >= 8, f"{path} is nearly blank ({len(colours)} colours)"
    ink = np.mean(np.any(pixels[:, :3] < 0.9, axis=1))
    assert 0.01 < ink < 0.9, f"{path}: {ink:.1%} of the pixels are drawn"
