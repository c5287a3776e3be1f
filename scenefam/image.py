"""Pixel operations of the sensor, in the paper's order: gray, square crop, the circular mask,
histogram equalisation (the masked form and MATLAB's ``histeq``), area downsampling, quantisation."""

from __future__ import annotations

import functools

import cv2
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks


def to_gray(image: ArrayLike) -> np.ndarray:
    """A uint8 grayscale copy of an image: 2-D as it is, RGB or RGBA by ITU-R BT.601 luma.

    Parameters
    ----------
    image : array_like
        A 2-D image, or RGB or RGBA.

    Returns
    -------
    numpy.ndarray, uint8
        The gray image.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import to_gray
    >>> to_gray(np.full((1, 2, 3), 200, np.uint8)).tolist()  # equal channels keep their gray
    [[200, 200]]
    """
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4):
        img = cv2.cvtColor(np.ascontiguousarray(img[..., :3]), cv2.COLOR_RGB2GRAY)
    if img.ndim != 2:
        raise ValueError(f"image must be 2-D grayscale or (H, W, 3|4) colour; got shape {img.shape}")
    if img.dtype != np.uint8:
        raise TypeError(f"image must have dtype uint8; got {img.dtype}")
    return img


def crop_square(image: ArrayLike) -> np.ndarray:
    """The centred square crop of an image (the paper's first step on its donut images).

    Parameters
    ----------
    image : array_like
        An image, 2-D or with colour channels.

    Returns
    -------
    numpy.ndarray
        Its centred square crop.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import crop_square
    >>> crop_square(np.zeros((4, 6))).shape
    (4, 4)
    """
    img = np.asarray(image)
    h, w = img.shape[:2]
    side = min(h, w)
    top, left = (h - side) // 2, (w - side) // 2
    return img[top : top + side, left : left + side]


def circular_mask(size: int) -> np.ndarray:
    """Boolean (size, size): True where a pixel's centre lies within the inscribed circle
    (read-only: one array per size is shared by every caller).

    Parameters
    ----------
    size : int
        The side in pixels.

    Returns
    -------
    numpy.ndarray, (size, size) bool
        True inside the inscribed circle (read-only).

    Examples
    --------
    >>> from scenefam import circular_mask
    >>> circular_mask(4).astype(int).tolist()
    [[0, 1, 1, 0], [1, 1, 1, 1], [1, 1, 1, 1], [0, 1, 1, 0]]
    """
    return _circular_mask(_checks.integer("size", size, minimum=1))


@functools.lru_cache(maxsize=32)
def _circular_mask(size: int) -> np.ndarray:
    centre = np.arange(size) + 0.5 - size / 2
    mask = centre[:, None] ** 2 + centre[None, :] ** 2 <= (size / 2) ** 2
    mask.flags.writeable = False
    return mask


def equalize_histogram(image: ArrayLike, *, mask: ArrayLike | None = None) -> np.ndarray:
    """Histogram equalisation of a uint8 image over the pixels in ``mask`` (all by default).

    The cumulative histogram is stretched so the darkest present level maps to 0 and the
    brightest to 255; pixels outside the mask are set to 0.

    Parameters
    ----------
    image : array_like, uint8
        The image.
    mask : array_like of bool, optional
        The pixels equalised (default: all).

    Returns
    -------
    numpy.ndarray, uint8
        The equalised image; pixels outside the mask are 0.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import equalize_histogram
    >>> equalize_histogram(np.array([[10, 20], [20, 30]], np.uint8)).tolist()
    [[0, 170], [170, 255]]
    """
    img = _checks.view("image", image)
    valid = np.ones(img.shape, bool) if mask is None else np.asarray(mask, bool)
    if valid.shape != img.shape:
        raise ValueError(f"mask has shape {valid.shape}; it must match image {img.shape}")
    cdf = np.cumsum(np.bincount(img[valid], minlength=256))
    total = int(cdf[-1])
    if total == 0:
        return np.zeros_like(img)
    below = int(cdf[cdf > 0][0])
    if total == below:  # one gray level only: nothing to stretch
        lut = np.zeros(256, np.uint8)
    else:
        lut = np.rint((cdf - below).clip(0) * 255.0 / (total - below)).astype(np.uint8)
    return np.where(valid, lut[img], 0).astype(np.uint8)


def equalize_histogram_matlab(image: ArrayLike, *, bins: int = 64) -> np.ndarray:
    """MATLAB's ``histeq(I)`` for a uint8 image: the transformation to a flat histogram of
    ``bins`` levels (64 by default) that minimises the difference between the cumulative
    histograms, as MATLAB computes it, applied to every pixel (the whole image; MATLAB has no
    mask). Output levels are ``round(255 * k / (bins - 1))``.

    Parameters
    ----------
    image : array_like, uint8
        The image, any shape.
    bins : int, default 64
        The number of output levels, as MATLAB's ``histeq(I, n)``.

    Returns
    -------
    numpy.ndarray, uint8
        The equalised image, same shape.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import equalize_histogram_matlab
    >>> out = equalize_histogram_matlab(np.arange(256, dtype=np.uint8).reshape(16, 16), bins=4)
    >>> sorted(set(out.ravel().tolist()))  # four levels, as MATLAB's histeq(I, 4)
    [0, 85, 170, 255]
    """
    img = _checks.view("image", image)
    bins = _checks.integer("bins", bins, minimum=2, maximum=256)
    counts = cv2.calcHist([np.ascontiguousarray(img)], [0], None, [256], [0, 256]).ravel().astype(np.float64)
    total = float(img.size)
    cum = np.cumsum(counts)
    target = np.cumsum(np.full(bins, total / bins))
    # Half of each level's own count is forgiven, except at the two ends (MATLAB's ``tol``).
    tol = np.concatenate([[0.0], counts[1:-1] / 2.0, [0.0]])
    err = target[:, None] - cum[None, :] + tol[None, :]
    err[err < -total * np.sqrt(np.finfo(float).eps)] = total
    levels = np.argmin(err, axis=0)
    lut = np.rint(levels * 255.0 / (bins - 1)).astype(np.uint8)
    return cv2.LUT(np.ascontiguousarray(img), lut)


def area_downsample(image: ArrayLike, *, size: int) -> np.ndarray:
    """Area-average an image to (size, size) float32 (exact block means for whole ratios).

    Parameters
    ----------
    image : array_like, 2-D
        The image.
    size : int
        The output side in pixels.

    Returns
    -------
    numpy.ndarray, (size, size) float32
        The area-averaged image.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import area_downsample
    >>> area_downsample(np.array([[0, 2], [4, 6]], np.uint8), size=1).tolist()
    [[3.0]]
    """
    size = _checks.integer("size", size, minimum=1)
    img = np.asarray(image, dtype=np.float32)
    if img.ndim != 2:
        raise ValueError(f"image must be 2-D; got shape {img.shape}")
    return cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA)


def quantize(image: ArrayLike, *, levels: int) -> np.ndarray:
    """Quantise values on the 0-255 scale to ``levels`` gray levels 0 .. levels-1 (uint8).

    Parameters
    ----------
    image : array_like
        Values on the 0-255 scale.
    levels : int
        The number of gray levels.

    Returns
    -------
    numpy.ndarray, uint8
        Levels 0 .. levels-1, same shape.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import quantize
    >>> quantize(np.array([[0, 128, 255]], np.uint8), levels=2).tolist()
    [[0, 1, 1]]
    """
    levels = _checks.integer("levels", levels, minimum=2, maximum=256)
    img = np.asarray(image, dtype=np.float64)
    return np.clip(np.floor(img * (levels / 256.0)), 0, levels - 1).astype(np.uint8)
