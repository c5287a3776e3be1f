"""Procedural textures, made deterministically from the world seed and the material's name."""

from __future__ import annotations

import zlib

import cv2
import numpy as np

from worlds.spec import Material

TEXTURE_PIXELS = 128


def _value_noise(rng, size, cells) -> np.ndarray:
    """Smooth tileable noise in [0, 1]: a random lattice, upsampled with wrap-around."""
    grid = rng.random((cells, cells)).astype(np.float32)
    tiled = np.tile(grid, (3, 3))
    up = cv2.resize(tiled, (3 * size, 3 * size), interpolation=cv2.INTER_CUBIC)
    return np.clip(up[size : 2 * size, size : 2 * size], 0, 1)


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
    if kind == "noise":
        pattern = 0.6 * _value_noise(rng, n, 8) + 0.4 * _value_noise(rng, n, 32)
    elif kind == "concrete":
        pattern = 0.5 * _value_noise(rng, n, 16) + 0.5 * rng.random((n, n))
        pattern = cv2.GaussianBlur(pattern.astype(np.float32), (3, 3), 0)
    elif kind == "carpet":
        pattern = 0.3 * _value_noise(rng, n, 8) + 0.7 * rng.random((n, n))
    elif kind == "wood":
        warp = _value_noise(rng, n, 4)
        pattern = 0.5 + 0.5 * np.sin(2 * np.pi * (8 * u + 1.5 * warp + 0.0 * v))
        pattern = 0.7 * pattern + 0.3 * _value_noise(rng, n, 32)
    elif kind == "stripes":
        k = int(rng.integers(3, 9))
        pattern = (np.floor(u * k * 2) % 2).astype(np.float64) * np.ones((n, 1))
    elif kind == "brick":
        rows = 8
        row = np.floor(v * rows)
        shifted = (u + 0.5 * (row % 2) / 4) % 1.0
        mortar = ((v * rows) % 1.0 < 0.12) | ((shifted * 4) % 1.0 < 0.06)
        pattern = np.where(mortar, 1.0, 0.25 + 0.35 * rng.random((rows, 4))[row.astype(int) % rows,
                                                                           (shifted * 4).astype(int) % 4])
    elif kind == "books":
        # Vertical spines of seeded widths and shades, with dark gaps between them.
        edges = np.cumsum(rng.uniform(0.02, 0.07, 64))
        edges = edges[edges < 1.0]
        spine = np.searchsorted(edges, u[0])
        shade = rng.uniform(0.1, 1.0, edges.size + 1)[spine]
        gap = np.isin(np.floor(u[0] * n).astype(int), np.floor(edges * n).astype(int))
        pattern = np.where(gap, 0.0, shade)[None, :] * np.ones((n, 1))
    elif kind == "tiles":
        pattern = np.where(((u * 4) % 1.0 < 0.04) | ((v * 4) % 1.0 < 0.04), 0.0, 0.6 + 0.2 * _value_noise(rng, n, 16))
    else:  # paper
        pattern = 0.8 + 0.2 * rng.random((n, n))
    pattern = np.asarray(pattern, np.float64) * np.ones((n, n))
    swing = material.contrast * (pattern - pattern.mean())
    rgb = np.clip(np.asarray(material.color)[None, None, :] * (1.0 + 2 * swing[..., None]), 0, 1)
    return np.rint(rgb * 255).astype(np.uint8)


def png_bytes(image: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    if not ok:
        raise RuntimeError("OpenCV failed to encode a texture PNG")
    return buf.tobytes()
