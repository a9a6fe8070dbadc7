"""Procedural, tileable surface textures (numpy only; no texture data set is needed).

The paper randomises surface textures with pictures from a texture data set; none can be
downloaded here, so :func:`texture_image` draws them: value noise, stripes, checkers, dots
and grids of rectangles in :data:`~pamc_torchrl.world.scenarios.TEXTURE_PATTERNS`, plus two dressings used by
the renderer for obstacle kinds (``"windows"`` for building facades, ``"car"`` for car
bodies). Every image tiles seamlessly (the renderer repeats it every few metres), and the
same ``numpy.random.Generator`` state always gives the same image.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pamc_torchrl.world.scenarios import TEXTURE_PATTERNS

__all__ = ["TEXTURE_SIZE_PX", "DRESSING_PATTERNS", "ALL_PATTERNS", "texture_image", "value_noise"]

TEXTURE_SIZE_PX = 64
"""Default edge length of a texture image in pixels."""

DRESSING_PATTERNS: tuple[str, ...] = ("windows", "car")
"""Patterns the renderer picks for some obstacle kinds, in addition to ``TEXTURE_PATTERNS``."""

ALL_PATTERNS: tuple[str, ...] = TEXTURE_PATTERNS + DRESSING_PATTERNS

_NOISE_OCTAVES: tuple[tuple[int, float], ...] = ((4, 0.5), (8, 0.3), (16, 0.2))
"""``(cells per tile, weight)`` of the value-noise octaves."""
_NOISE_CONTRAST = 0.35
"""Relative brightness swing of ``"noise"``."""
_SHADE_NOISE = 0.08
"""Relative brightness swing of the fine noise laid over every non-plain pattern."""
_WINDOW_COLOR = (0.12, 0.16, 0.22)
_CAR_WINDOW_COLOR = (0.08, 0.1, 0.14)


def _periodic_upsample(grid: np.ndarray, size: int) -> np.ndarray:
    """Smooth, periodic interpolation of a ``(g, g)`` grid to ``(size, size)``."""
    g = grid.shape[0]
    x = np.arange(size) * g / size
    i0 = np.floor(x).astype(int)
    i1 = (i0 + 1) % g
    t = x - i0
    t = t * t * (3 - 2 * t)  # smoothstep keeps the cell borders invisible
    rows = grid[i0] * (1 - t)[:, None] + grid[i1] * t[:, None]
    return rows[:, i0] * (1 - t)[None] + rows[:, i1] * t[None]


def value_noise(rng: np.random.Generator, size: int = TEXTURE_SIZE_PX,
                octaves: Sequence[tuple[int, float]] = _NOISE_OCTAVES) -> np.ndarray:
    """Tileable fractal value noise in ``[-1, 1]``, shape ``(size, size)``.

    Examples:
        >>> n = value_noise(np.random.default_rng(0), 32)
        >>> n.shape, bool(n.min() >= -1 and n.max() <= 1)
        ((32, 32), True)
    """
    total = np.zeros((size, size))
    for cells, weight in octaves:
        total += weight * _periodic_upsample(rng.uniform(-1.0, 1.0, (cells, cells)), size)
    return total / sum(w for _, w in octaves)


def _second_color(color: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A contrasting colour: darker, pulled towards a random hue."""
    return np.clip(0.55 * color + 0.3 * rng.uniform(0.0, 1.0, 3), 0.0, 1.0)


def texture_image(pattern: str, color: Sequence[float], rng: np.random.Generator,
                  size: int = TEXTURE_SIZE_PX, second_color: Sequence[float] | None = None) -> np.ndarray:
    """One tileable RGBA texture.

    Args:
        pattern: one of :data:`ALL_PATTERNS`.
        color: base RGB in ``[0, 1]``.
        rng: draws the pattern's random parameters (stripe count, noise, second colour).
        size: edge length in pixels.
        second_color: the contrasting colour of stripes, checkers and dots (default: a darker
            shade of ``color`` pulled towards a random hue).

    Returns:
        ``(size, size, 4)`` uint8 image, alpha 255.

    Examples:
        >>> img = texture_image("checker", (0.8, 0.2, 0.2), np.random.default_rng(1), 16)
        >>> img.shape, img.dtype
        ((16, 16, 4), dtype('uint8'))
    """
    if pattern not in ALL_PATTERNS:
        raise ValueError(f"pattern={pattern!r} is not a texture pattern; valid patterns: {ALL_PATTERNS}")
    base = np.clip(np.asarray(color, dtype=np.float64), 0.0, 1.0)
    v, u = np.meshgrid(np.arange(size) / size, np.arange(size) / size, indexing="ij")  # rows, columns
    other = None if second_color is None else np.clip(np.asarray(second_color, dtype=np.float64), 0.0, 1.0)

    def contrast() -> np.ndarray:
        return _second_color(base, rng) if other is None else other
    if pattern == "plain":
        rgb = np.broadcast_to(base, (size, size, 3))
    elif pattern == "noise":
        rgb = base * (1.0 + _NOISE_CONTRAST * value_noise(rng, size))[..., None]
    elif pattern == "stripes":
        count = int(rng.integers(2, 7))
        along = u if rng.random() < 0.5 else v
        duty = rng.uniform(0.3, 0.7)
        stripe = (along * count) % 1.0 < duty
        rgb = np.where(stripe[..., None], base, contrast())
    elif pattern == "checker":
        cells = int(rng.choice([2, 4]))
        odd = (np.floor(u * cells) + np.floor(v * cells)) % 2 == 1
        rgb = np.where(odd[..., None], base, contrast())
    elif pattern == "dots":
        cells = int(rng.choice([2, 3, 4]))
        radius = rng.uniform(0.15, 0.35)
        du = (u * cells) % 1.0 - 0.5
        dv = (v * cells) % 1.0 - 0.5
        dot = du * du + dv * dv < radius * radius
        rgb = np.where(dot[..., None], contrast(), base)
    elif pattern == "grid":
        # Rectangles of random size in a regular array, darker or lighter than the surface: the
        # small, high-contrast blobs (panels, tiles, openings) a person detector must ignore.
        cols, rows = int(rng.integers(1, 5)), int(rng.integers(1, 5))
        half_u, half_v = rng.uniform(0.12, 0.4), rng.uniform(0.12, 0.4)
        cell = (np.abs((u * cols) % 1.0 - 0.5) < half_u) & (np.abs((v * rows) % 1.0 - 0.5) < half_v)
        fill = contrast() if rng.random() < 0.5 else np.clip(1.0 - 0.7 * contrast(), 0.0, 1.0)
        rgb = np.where(cell[..., None], fill, base)
    elif pattern == "windows":
        # One tile is one storey by one window bay: a window in the middle of a wall cell.
        window = (np.abs(u - 0.5) < 0.27) & (v > 0.25) & (v < 0.75)
        rgb = np.where(window[..., None], np.asarray(_WINDOW_COLOR), base)
    else:  # "car": the texture spans a whole face; the upper part holds the windows.
        window = (v > 0.08) & (v < 0.42) & (np.abs(u - 0.5) < 0.42)
        rgb = np.where(window[..., None], np.asarray(_CAR_WINDOW_COLOR), base)
    if pattern != "plain":
        rgb = rgb * (1.0 + _SHADE_NOISE * value_noise(rng, size, ((16, 1.0),)))[..., None]
    out = np.empty((size, size, 4), dtype=np.uint8)
    out[..., :3] = np.clip(np.rint(rgb * 255.0), 0, 255).astype(np.uint8)
    out[..., 3] = 255
    return out
