"""Procedural textures, made deterministically from the world seed and the material's name."""

from __future__ import annotations

import zlib

import cv2
import numpy as np

from worlds.spec import Material

TEXTURE_PIXELS = 128


def _fractal(rng, size: int, slope: float, *, lowest: int = 1) -> np.ndarray:
    """Tileable multi-scale noise around 0.5 with a standard deviation of 0.2: a Gaussian
    field whose power spectrum falls as 1 / f**slope from ``lowest`` cycles per tile up to the
    texel scale (natural scenes have slopes near 2). Made in the Fourier domain, so it wraps
    round exactly."""
    f = np.hypot(np.fft.fftfreq(size)[:, None], np.fft.fftfreq(size)[None, :]) * size  # cycles per tile
    amplitude = np.where(f >= lowest, np.maximum(f, 1e-9) ** (-slope / 2.0), 0.0)
    field = np.real(np.fft.ifft2(np.fft.fft2(rng.standard_normal((size, size))) * amplitude))
    return 0.5 + 0.2 * (field - field.mean()) / max(field.std(), 1e-12)


def texture_image(name: str, material: Material, seed: int) -> np.ndarray | None:
    """An RGB uint8 (128, 128, 3) image for a textured material, or None for a plain one.

    The material colour is baked in; ``contrast`` scales the pattern's swing around it.
    """
    kind = material.texture
    if kind == "none":
        return None
    n = TEXTURE_PIXELS
    rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
    u = np.arange(n)[None, :] / n
    v = np.arange(n)[:, None] / n
    slope = material.slope
    if kind == "noise":
        pattern = _fractal(rng, n, slope)
    elif kind == "concrete":
        pattern = 0.6 * _fractal(rng, n, slope) + 0.4 * _fractal(rng, n, 0.5)  # aggregate: a flatter speckle
    elif kind == "carpet":
        pattern = 0.4 * _fractal(rng, n, slope) + 0.6 * rng.random((n, n))
    elif kind == "wood":
        warp = _fractal(rng, n, slope + 1.0)
        pattern = 0.5 + 0.5 * np.sin(2 * np.pi * (8 * u + 3.0 * (warp - 0.5) + 0.0 * v))
        pattern = 0.7 * pattern + 0.3 * _fractal(rng, n, slope, lowest=4)
    elif kind == "stripes":
        k = int(rng.integers(3, 9))
        pattern = (np.floor(u * k * 2) % 2).astype(np.float64) * np.ones((n, 1))
    elif kind == "brick":
        rows = 8
        row = np.floor(v * rows)
        shifted = (u + 0.5 * (row % 2) / 4) % 1.0
        mortar = ((v * rows) % 1.0 < 0.12) | ((shifted * 4) % 1.0 < 0.06)
        pattern = np.where(
            mortar, 1.0, 0.25 + 0.35 * rng.random((rows, 4))[row.astype(int) % rows, (shifted * 4).astype(int) % 4]
        )
    elif kind == "books":
        # Vertical spines of seeded widths and shades, with dark gaps between them.
        edges = np.cumsum(rng.uniform(0.02, 0.07, 64))
        edges = edges[edges < 1.0]
        spine = np.searchsorted(edges, u[0])
        shade = rng.uniform(0.1, 1.0, edges.size + 1)[spine]
        gap = np.isin(np.floor(u[0] * n).astype(int), np.floor(edges * n).astype(int))
        pattern = np.where(gap, 0.0, shade)[None, :] * np.ones((n, 1))
    elif kind == "photo":
        from worlds.spec import ASSETS_DIR

        gray = cv2.imread(str(ASSETS_DIR / f"{material.image}.png"), cv2.IMREAD_GRAYSCALE)
        pattern = cv2.resize(gray, (n, n), interpolation=cv2.INTER_AREA).astype(np.float64) / 255.0
    elif kind == "tiles":
        pattern = np.where(((u * 4) % 1.0 < 0.04) | ((v * 4) % 1.0 < 0.04), 0.0, 0.4 + 0.6 * _fractal(rng, n, slope))
    else:  # paper
        pattern = 0.8 + 0.2 * rng.random((n, n))
    pattern = np.asarray(pattern, np.float64) * np.ones((n, n))
    swing = material.contrast * (pattern - pattern.mean())
    rgb = np.clip(np.asarray(material.color)[None, None, :] * (1.0 + 2 * swing[..., None]), 0, 1)
    return np.rint(rgb * 255).astype(np.uint8)


GRAIN_TILE = 0.5  # metres per repeat of the surface grain


def grain_image(contrast: float, seed: int) -> np.ndarray:
    """The grain laid over plain-coloured parts: a gray, tileable multi-scale field (power slope
    2) around ``1 - contrast`` swinging by ``contrast / 2`` per standard deviation, to be
    multiplied by each part's colour (brightened by 1 / (1 - contrast) to keep its mean)."""
    rng = np.random.default_rng([seed, 0x6A])
    field = (_fractal(rng, TEXTURE_PIXELS, 2.0) - 0.5) / 0.2  # zero mean, unit deviation
    gray = np.clip(1.0 - contrast + 0.5 * contrast * field, 0.0, 1.0)
    return np.rint(np.repeat(gray[..., None], 3, axis=2) * 255).astype(np.uint8)


def png_bytes(image: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError("OpenCV failed to encode a texture PNG")
    return buf.tobytes()
