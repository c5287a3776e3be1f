"""Image filters a sensor may apply before equalisation, for views robust to changing light:
local mean removal, difference of Gaussians, local contrast normalisation (Stürzl & Zeil 2007),
contrast-limited adaptive histogram equalisation (CLAHE; Ardin et al. 2016) and gradient
magnitude. Each is a pure function of a gray image and an optional mask of the pixels the lens
images; each returns uint8 on the 0-255 scale, by a fixed map stated in its docstring, so the
sensor's equalisation and quantisation follow as they do for a raw image.

Smoothing is a Gaussian truncated at ``TRUNCATE`` sigma and normalised over the mask (a
normalised convolution: the black outside a polar image's circle does not darken its rim),
computed in float32 (a camera image's 8-bit levels need no more).
"""

from __future__ import annotations

import functools
import math

import cv2
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks

FILTERS = ("none", "local_mean", "dog", "lcn", "clahe", "gradient")
TRUNCATE = 3.0  # a Gaussian kernel reaches this many sigma each side
DOG_CENTRE_RATIO = 0.25  # a difference of Gaussians: centre sigma = this x the surround's
LCN_FLOOR = 4.0  # gray levels added (in quadrature) to the local standard deviation: flat areas stay flat
LCN_GAIN = 32.0  # gray levels per local standard deviation
CLAHE_TILES = 8  # tiles per side
CLAHE_CLIP = 2.0  # a tile's histogram is clipped at this multiple of its mean bin count (OpenCV's default)


def gaussian_kernel(sigma: float) -> np.ndarray:
    """The 1-D Gaussian of ``sigma`` pixels, truncated at ``TRUNCATE`` sigma, summing to 1."""
    radius = max(1, math.ceil(TRUNCATE * sigma))
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    k = np.exp(-0.5 * (x / sigma) ** 2)
    return k / k.sum()


def _mask(image: np.ndarray, mask: ArrayLike | None) -> np.ndarray:
    if mask is None:
        return np.ones(image.shape, bool)
    m = np.asarray(mask, bool)
    if m.shape != image.shape:
        raise ValueError(f"mask has shape {m.shape}; it must match image {image.shape}")
    return m


def local_mean(image: ArrayLike, *, sigma: float, mask: ArrayLike | None = None) -> np.ndarray:
    """The Gaussian-weighted mean of the masked pixels around each pixel (float32; 0 off the mask)."""
    img = np.asarray(image, np.float32)
    if img.ndim != 2:
        raise ValueError(f"image must be 2-D; got shape {img.shape}")
    sigma = _sigma(sigma)
    m = _mask(img, mask)
    k = gaussian_kernel(sigma).astype(np.float32)
    num = cv2.sepFilter2D(np.where(m, img, np.float32(0)), cv2.CV_32F, k, k, borderType=cv2.BORDER_CONSTANT)
    num *= _inverse_weight(m.tobytes(), m.shape, sigma)
    return num


@functools.lru_cache(maxsize=16)
def _inverse_weight(mask_bytes: bytes, shape: tuple[int, int], sigma: float) -> np.ndarray:
    """1 / (the mask's own Gaussian sum) on the mask, 0 off it: the same for every image a lens makes."""
    m = np.frombuffer(mask_bytes, bool).reshape(shape)
    k = gaussian_kernel(sigma).astype(np.float32)
    den = cv2.sepFilter2D(m.astype(np.float32), cv2.CV_32F, k, k, borderType=cv2.BORDER_CONSTANT)
    out = np.where(m, 1.0 / np.maximum(den, 1e-12), 0.0).astype(np.float32)
    out.flags.writeable = False
    return out


def _sigma(sigma: float) -> float:
    if isinstance(sigma, bool) or not isinstance(sigma, (int, float)) or not 0.3 <= sigma <= 200:
        raise ValueError(f"filter_sigma={sigma!r} is not allowed; give 0.3..200 pixels of the camera image")
    return float(sigma)


def _to_uint8(values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Round to the nearest level, clip to 0..255, 0 off the mask (``values`` is overwritten)."""
    np.rint(values, out=values)
    np.clip(values, 0, 255, out=values)
    out = values.astype(np.uint8)
    out[~mask] = 0
    return out


def remove_local_mean(image: ArrayLike, *, sigma: float, mask: ArrayLike | None = None) -> np.ndarray:
    """``128 + (I - mean_sigma(I)) / 2``: the image less its local mean, mapped to 0-255."""
    img = np.asarray(image, np.float32)
    m = _mask(img, mask)
    return _to_uint8(np.float32(128.0) + np.float32(0.5) * (img - local_mean(img, sigma=sigma, mask=m)), m)


def difference_of_gaussians(image: ArrayLike, *, sigma: float, mask: ArrayLike | None = None) -> np.ndarray:
    """``128 + (mean_{r sigma}(I) - mean_sigma(I)) / 2`` with ``r = DOG_CENTRE_RATIO``: a band-pass
    between the centre scale ``r sigma`` and the surround scale ``sigma``, mapped to 0-255."""
    img = np.asarray(image, np.float32)
    m = _mask(img, mask)
    centre = local_mean(img, sigma=max(0.3, DOG_CENTRE_RATIO * _sigma(sigma)), mask=m)
    return _to_uint8(np.float32(128.0) + np.float32(0.5) * (centre - local_mean(img, sigma=sigma, mask=m)), m)


def normalize_local_contrast(image: ArrayLike, *, sigma: float, mask: ArrayLike | None = None) -> np.ndarray:
    """``128 + LCN_GAIN (I - mean) / sqrt(var + LCN_FLOOR^2)``, mean and variance local at ``sigma``."""
    img = np.asarray(image, np.float32)
    m = _mask(img, mask)
    mean = local_mean(img, sigma=sigma, mask=m)
    var = local_mean(img * img, sigma=sigma, mask=m) - mean * mean
    np.clip(var, 0.0, None, out=var)
    var += np.float32(LCN_FLOOR**2)
    return _to_uint8(np.float32(128.0) + np.float32(LCN_GAIN) * (img - mean) / np.sqrt(var), m)


def gradient_magnitude(image: ArrayLike, *, mask: ArrayLike | None = None) -> np.ndarray:
    """The 3 x 3 Sobel gradient's magnitude over ``4 sqrt(2)`` (the largest a 0-255 image can
    give maps to 255); beyond the border and off the mask count as 0, as the lens records them."""
    img = np.asarray(image, np.float32)
    m = _mask(img, mask)
    src = np.where(m, img, np.float32(0))
    # integer sums below 2^24: exact in float32
    gx = cv2.Sobel(src, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_CONSTANT)
    gy = cv2.Sobel(src, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_CONSTANT)
    return _to_uint8(cv2.magnitude(gx, gy) * np.float32(1.0 / (4.0 * math.sqrt(2.0))), m)


def clahe(image: ArrayLike, *, tiles: int = CLAHE_TILES, clip: float = CLAHE_CLIP) -> np.ndarray:
    """Contrast-limited adaptive histogram equalisation of a uint8 image: each of ``tiles`` x
    ``tiles`` tiles gets the equalising map of its own histogram, clipped at ``clip`` times the
    mean bin count with the excess spread evenly over all 256 bins; each pixel takes the
    bilinear blend of the maps of the four tiles whose centres surround it (the nearest at the
    edges). An image whose sides do not divide by ``tiles`` is first extended by reflection
    (without repeating the edge) to sides that do, and cut back after."""
    img = _checks.view("image", image)
    tiles = _checks.integer("tiles", tiles, minimum=1, maximum=64)
    if not (isinstance(clip, (int, float)) and 0 < clip < math.inf):
        raise ValueError(f"clip={clip!r} must be a positive number")
    rows, cols = img.shape
    img = cv2.copyMakeBorder(img, 0, -rows % tiles, 0, -cols % tiles, cv2.BORDER_REFLECT_101)
    h, w = img.shape
    th, tw = h // tiles, w // tiles
    blocks = img.reshape(tiles, th, tiles, tw).transpose(0, 2, 1, 3).reshape(tiles * tiles, th * tw)
    offsets = (np.arange(tiles * tiles) * 256)[:, None]
    hist = np.bincount((blocks.astype(np.int64) + offsets).ravel(), minlength=256 * tiles * tiles)
    hist = hist.reshape(tiles * tiles, 256).astype(np.float64)
    limit = clip * th * tw / 256.0
    excess = np.clip(hist - limit, 0.0, None).sum(axis=1, keepdims=True)
    hist = np.minimum(hist, limit) + excess / 256.0
    lut = np.clip(np.cumsum(hist, axis=1) * (255.0 / (th * tw)), 0, 255).ravel()
    # Tile-centre coordinates of every pixel: which tiles surround it and how far between.
    fy = (np.arange(h) + 0.5) / th - 0.5
    fx = (np.arange(w) + 0.5) / tw - 0.5
    y0 = np.clip(np.floor(fy).astype(np.int32), 0, tiles - 1)
    x0 = np.clip(np.floor(fx).astype(np.int32), 0, tiles - 1)
    y1, x1 = np.minimum(y0 + 1, tiles - 1), np.minimum(x0 + 1, tiles - 1)
    ay = np.clip(fy - y0, 0.0, 1.0)[:, None]
    ax = np.clip(fx - x0, 0.0, 1.0)[None, :]
    v = img.astype(np.int32)

    def at(ty: np.ndarray, tx: np.ndarray) -> np.ndarray:  # each pixel's level through tile (ty, tx)'s map
        return np.take(lut, ((ty[:, None] * tiles + tx[None, :]) << 8) + v)

    top = (1 - ax) * at(y0, x0) + ax * at(y0, x1)
    bottom = (1 - ax) * at(y1, x0) + ax * at(y1, x1)
    return np.rint((1 - ay) * top + ay * bottom).astype(np.uint8)[:rows, :cols]


def apply_filter(image: ArrayLike, name: str, *, sigma: float, mask: ArrayLike | None = None) -> np.ndarray:
    """The filter ``name`` (one of ``FILTERS``) of a uint8 gray image; ``"none"`` returns it as is."""
    _checks.choice("filter", name, FILTERS)
    img = _checks.view("image", image)
    if name == "none":
        return img
    if name == "clahe":
        out = clahe(img)
        return out if mask is None else np.where(np.asarray(mask, bool), out, 0).astype(np.uint8)
    if name == "gradient":
        return gradient_magnitude(img, mask=mask)
    fn = {"local_mean": remove_local_mean, "dog": difference_of_gaussians, "lcn": normalize_local_contrast}[name]
    return fn(img, sigma=sigma, mask=mask)
