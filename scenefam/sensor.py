"""The sensor model: raw panoramas or camera images to quantised N x N views.

Order, as in the paper: grayscale, histogram equalisation, area downsampling to N x N,
quantisation to L gray levels, mask. Two geometries: ``polar`` (a square "donut": angle about
the centre is azimuth, clockwise from 12 o'clock; radius is elevation, lowest at the centre;
outside the inscribed circle is 0) and ``cylindrical`` (rows are elevation, top row highest;
columns are azimuth, column 0 along the heading, growing clockwise).

A raw panorama is an equirectangular grayscale array (rows: elevation, top highest; column
``c`` centred on azimuth ``c * 360 / width`` degrees clockwise from the heading).
"""

from __future__ import annotations

import dataclasses
import functools

import cv2
import numpy as np

from scenefam import _checks

GEOMETRIES = ("polar", "cylindrical")
ROTATION_MODES = ("paper", "sensor")


@dataclasses.dataclass(frozen=True)
class SensorConfig:
    """Everything that turns a raw panorama into a view; recorded with every result.

    ``polar_size`` is the side of the full-resolution polar image made from a panorama
    before downsampling (400 divides evenly by the paper's 5, 10, 20, 40, 50, 80 and 100).
    """

    resolution: int = 100
    levels: int = 10
    geometry: str = "polar"
    rotation_mode: str = "paper"
    equalize: bool = True
    polar_size: int = 400

    def __post_init__(self):
        _checks.integer("resolution", self.resolution, minimum=2)
        _checks.integer("levels", self.levels, minimum=2, maximum=256)
        _checks.choice("geometry", self.geometry, GEOMETRIES)
        _checks.choice("rotation_mode", self.rotation_mode, ROTATION_MODES)
        _checks.integer("polar_size", self.polar_size, minimum=2)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def to_gray(image) -> np.ndarray:
    """A uint8 grayscale copy of an image: 2-D as it is, RGB or RGBA by ITU-R BT.601 luma."""
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] in (3, 4):
        img = cv2.cvtColor(np.ascontiguousarray(img[..., :3]), cv2.COLOR_RGB2GRAY)
    if img.ndim != 2:
        raise ValueError(f"image must be 2-D grayscale or (H, W, 3|4) colour; got shape {img.shape}")
    if img.dtype != np.uint8:
        raise TypeError(f"image must have dtype uint8; got {img.dtype}")
    return img


def crop_square(image) -> np.ndarray:
    """The centred square crop of an image (the paper's first step on its donut images)."""
    img = np.asarray(image)
    h, w = img.shape[:2]
    side = min(h, w)
    top, left = (h - side) // 2, (w - side) // 2
    return img[top : top + side, left : left + side]


def circular_mask(size: int) -> np.ndarray:
    """Boolean (size, size): True where a pixel's centre lies within the inscribed circle."""
    size = _checks.integer("size", size, minimum=1)
    centre = np.arange(size) + 0.5 - size / 2
    return centre[:, None] ** 2 + centre[None, :] ** 2 <= (size / 2) ** 2


def equalize_histogram(image, *, mask=None) -> np.ndarray:
    """Histogram equalisation of a uint8 image over the pixels in ``mask`` (all by default).

    The cumulative histogram is stretched so the darkest present level maps to 0 and the
    brightest to 255; pixels outside the mask are set to 0.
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


def area_downsample(image, *, size: int) -> np.ndarray:
    """Area-average an image to (size, size) float32 (exact block means for whole ratios)."""
    size = _checks.integer("size", size, minimum=1)
    img = np.asarray(image, dtype=np.float32)
    if img.ndim != 2:
        raise ValueError(f"image must be 2-D; got shape {img.shape}")
    return cv2.resize(img, (size, size), interpolation=cv2.INTER_AREA)


def quantize(image, *, levels: int) -> np.ndarray:
    """Quantise values on the 0-255 scale to ``levels`` gray levels 0 .. levels-1 (uint8)."""
    levels = _checks.integer("levels", levels, minimum=2, maximum=256)
    img = np.asarray(image, dtype=np.float64)
    return np.clip(np.floor(img * (levels / 256.0)), 0, levels - 1).astype(np.uint8)


def preprocess(image, *, resolution: int, levels: int, geometry: str, equalize: bool = True) -> np.ndarray:
    """A camera image already in ``geometry`` (a square donut, or an unwrapped panorama) to a view.

    Colour images are converted to gray; a polar image must be square (see ``crop_square``).
    """
    resolution = _checks.integer("resolution", resolution, minimum=2)
    levels = _checks.integer("levels", levels, minimum=2, maximum=256)
    _checks.choice("geometry", geometry, GEOMETRIES)
    img = to_gray(image)
    full_mask = None
    if geometry == "polar":
        if img.shape[0] != img.shape[1]:
            raise ValueError(f"a polar image must be square; got shape {img.shape} (use crop_square)")
        full_mask = circular_mask(img.shape[0])
    if equalize:
        img = equalize_histogram(img, mask=full_mask)
    view = quantize(area_downsample(img, size=resolution), levels=levels)
    if geometry == "polar":
        view[~circular_mask(resolution)] = 0
    return view


def polar_from_panorama(panorama, *, size: int) -> np.ndarray:
    """Resample a raw panorama into a (size, size) polar image, bilinearly (heading up).

    Pixels outside the inscribed circle are 0.
    """
    pano = _checks.view("panorama", panorama)
    size = _checks.integer("size", size, minimum=2)
    map_col, map_row, outside = _polar_map(size, pano.shape[0], pano.shape[1])
    out = cv2.remap(pano, map_col, map_row, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
    out[outside] = 0
    return out


@functools.lru_cache(maxsize=16)
def _polar_map(size: int, height: int, width: int):
    offset = np.arange(size) + 0.5 - size / 2
    dx, dy = offset[None, :], -offset[:, None]
    rho = np.sqrt(dx**2 + dy**2) / (size / 2)
    azimuth = np.degrees(np.arctan2(dx, dy))
    col = np.mod(azimuth / 360.0 * width, width).astype(np.float32)
    row = np.clip((1.0 - rho) * height - 0.5, 0, height - 1).astype(np.float32)
    return col, row, rho > 1.0


def turn_panorama(panorama, turn_deg: float) -> np.ndarray:
    """The raw panorama after the agent turns right by ``turn_deg``: a circular column shift,
    exact for whole columns and linearly interpolated between them otherwise."""
    pano = _checks.view("panorama", panorama)
    shift = turn_deg / 360.0 * pano.shape[1]
    whole = int(np.floor(shift))
    frac = shift - whole
    left = np.roll(pano, -whole, axis=1)
    if frac < 1e-9:
        return left
    right = np.roll(left, -1, axis=1)
    return np.rint((1 - frac) * left + frac * right).astype(np.uint8)


def view_from_panorama(panorama, config: SensorConfig, *, turn_deg: float = 0.0) -> np.ndarray:
    """The (N, N) view a sensor with ``config`` makes of a raw panorama after turning right by
    ``turn_deg`` (the full-resolution panorama is turned first, then preprocessed)."""
    image = turn_panorama(panorama, turn_deg) if turn_deg else _checks.view("panorama", panorama)
    if config.geometry == "polar":
        image = polar_from_panorama(image, size=config.polar_size)
    return preprocess(
        image, resolution=config.resolution, levels=config.levels, geometry=config.geometry, equalize=config.equalize
    )


def views_from_panoramas(panoramas, config: SensorConfig) -> np.ndarray:
    """A stack of views, one per raw panorama in ``panoramas`` (n, H, W)."""
    stack = _checks.views("panoramas", panoramas)
    out = np.empty((stack.shape[0], config.resolution, config.resolution), np.uint8)
    for i, pano in enumerate(stack):
        out[i] = view_from_panorama(pano, config)
    return out


def sensor_rotations(panorama, config: SensorConfig, angles_deg) -> np.ndarray:
    """Views of one raw panorama after turning right by each angle (``sensor`` rotation mode):
    (len(angles), N, N), what a turning agent really sees."""
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    return np.stack([view_from_panorama(panorama, config, turn_deg=float(a)) for a in angles])
