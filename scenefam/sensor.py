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
from collections.abc import Sequence
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.filters import FILTERS, apply_filter

GEOMETRIES = ("polar", "cylindrical")
ROTATION_MODES = ("paper", "sensor")
HISTEQ_MODES = ("masked", "matlab")
PANORAMA_ELEVATION_DEG = (-45.0, 45.0)  # the band a raw panorama covers unless told otherwise


@dataclasses.dataclass(frozen=True)
class SensorConfig:
    """Everything that turns a raw panorama into a view; recorded with every result.

    ``polar_size`` is the side of the full-resolution polar image made from a panorama
    before downsampling (400 divides evenly by the paper's 5, 10, 20, 40, 50, 80 and 100).
    ``lens`` is how the elevations reach the image (see ``Lens``; a name from ``LENSES`` or a
    ``Lens``). ``histeq`` is ``"masked"`` (equalise the pixels inside the donut, stretched
    to 0..255) or ``"matlab"`` (MATLAB's ``histeq`` with its default 64-bin flat target, over
    the whole square crop as the paper ran it, black corners included). ``filter`` (one of
    ``scenefam.filters.FILTERS``; ``"none"``, the paper's) is applied to the camera image before
    the equalisation, at the scale ``filter_sigma`` in pixels of that image (``polar_size``
    across: 8 px of 400 is about 2 degrees of elevation through the paper's lens).

    Parameters
    ----------
    resolution : int, default 100
        The view's side N in pixels.
    levels : int, default 10
        The number of gray levels L.
    geometry : {'polar', 'cylindrical'}, default 'polar'
        A donut image, or the lens's band unwrapped.
    rotation_mode : {'paper', 'sensor'}, default 'paper'
        Turn the N x N view itself (the paper's), or the camera before the view is made.
    equalize : bool, default True
        Equalise the camera image's histogram.
    polar_size : int, default 400
        The side of the full-resolution donut image.
    lens : Lens or str, default 'bloggie'
        The lens, or a name from ``LENSES``.
    histeq : {'matlab', 'masked'}, default 'matlab'
        The equalisation.
    filter : str, default 'none'
        A filter of ``scenefam.filters.FILTERS``.
    filter_sigma : float, default 8.0
        The filter's scale in pixels of the camera image.
    """

    resolution: int = 100
    levels: int = 10
    geometry: str = "polar"
    rotation_mode: str = "paper"
    equalize: bool = True
    polar_size: int = 400
    lens: "Lens | str" = "bloggie"
    histeq: str = "matlab"
    filter: str = "none"
    filter_sigma: float = 8.0

    def __post_init__(self) -> None:
        _checks.integer("polar_size", self.polar_size, minimum=2, maximum=MAX_POLAR_SIZE)
        # a view is an area average of the polar image, so it cannot have more pixels than it
        _checks.integer("resolution", self.resolution, minimum=2, maximum=self.polar_size)
        _checks.integer("levels", self.levels, minimum=2, maximum=256)
        _checks.choice("geometry", self.geometry, GEOMETRIES)
        _checks.choice("rotation_mode", self.rotation_mode, ROTATION_MODES)
        _checks.choice("histeq", self.histeq, HISTEQ_MODES)
        _checks.choice("filter", self.filter, FILTERS)
        if isinstance(self.filter_sigma, bool) or not isinstance(self.filter_sigma, (int, float)):
            raise TypeError(f"filter_sigma must be a number of pixels; got {self.filter_sigma!r}")
        if not 0.3 <= self.filter_sigma <= 200:
            raise ValueError(f"filter_sigma={self.filter_sigma!r} is not allowed; give 0.3..200 pixels")
        if isinstance(self.lens, str):
            _checks.choice("lens", self.lens, tuple(LENSES))
            object.__setattr__(self, "lens", LENSES[self.lens])
        elif not isinstance(self.lens, Lens):
            raise TypeError(f"lens must be a Lens or one of {', '.join(map(repr, LENSES))}; got {self.lens!r}")

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self), "lens": _lens(self.lens).to_dict()}


MAX_POLAR_SIZE = 4096  # the full-resolution polar image's side: 16 MiB a view, above any camera's donut

LENS_PROFILES = ("equidistant", "equal_area", "spherical_mirror", "bloggie")
LENS_RIMS = ("high", "low")
# G. Levin's radius share r = A y^2 + B y + C at a share y of the band from the inner end, for
# the Bloggie MHS-PM5K's 360-degree lens (BloggieUnwarper, 2010).
_BLOGGIE_CURVE = (0.1850, 0.8184, -0.0028)


@dataclasses.dataclass(frozen=True)
class Lens:
    """A panoramic mirror lens as the sensor sees it: the donut image it makes.

    ``elevation_deg`` (low, high) is the band it images (``None``: the whole band of the
    panorama it is given). ``rim`` says which end of the band the donut's rim images:
    ``high`` (elevation grows outwards, as a single convex mirror seen from below makes it) or
    ``low`` (the top of the band at the inner edge and the bottom at the rim, as the Bloggie's
    lens does). ``profile`` is how radius maps to elevation, from the inner edge outwards:
    ``equidistant`` (radius linear in elevation), ``equal_area`` (pixel area proportional to
    solid angle), ``spherical_mirror`` (the reflection in a convex spherical mirror seen by a
    pinhole on its axis, ``mirror_distance`` mirror radii from the mirror's centre) or
    ``bloggie`` (the curve measured for the Bloggie's 360-degree lens by G. Levin's
    BloggieUnwarper, 2010: radius share ``0.1850 y^2 + 0.8184 y - 0.0028`` at a share ``y`` of
    the band from its inner end). ``blind_radius`` is the
    inner part of the donut, as a fraction of its radius, where the lens images its own mount
    (black). ``donut_radius`` is the donut's outer radius as a fraction of the square crop's
    half side (the rest of the crop is black).

    Parameters
    ----------
    elevation_deg : tuple of two floats or None, default (-30.0, 30.0)
        The band imaged (None: the panorama's whole band).
    profile : {'equidistant', 'equal_area', 'spherical_mirror', 'bloggie'}, default 'equidistant'
        How radius maps to elevation.
    blind_radius : float, default 0.0
        The blind centre, as a fraction of the donut's radius.
    donut_radius : float, default 1.0
        The donut's outer radius, as a fraction of the crop's half side.
    mirror_distance : float, default 4.0
        For ``spherical_mirror``: the pinhole's distance from the mirror's centre, in mirror radii.
    rim : {'high', 'low'}, default 'high'
        Which end of the band the rim images.
    """

    elevation_deg: tuple[float, float] | None = (-30.0, 30.0)
    profile: str = "equidistant"
    blind_radius: float = 0.0
    donut_radius: float = 1.0
    mirror_distance: float = 4.0
    rim: str = "high"

    def __post_init__(self) -> None:
        _checks.choice("lens.profile", self.profile, LENS_PROFILES)
        _checks.choice("lens.rim", self.rim, LENS_RIMS)
        if self.elevation_deg is not None:
            try:
                lo, hi = (float(v) for v in self.elevation_deg)
            except (TypeError, ValueError):
                raise ValueError(f"lens.elevation_deg={self.elevation_deg!r} must be (low, high) in degrees") from None
            if not -90.0 <= lo < hi <= 90.0:
                raise ValueError(
                    f"lens.elevation_deg={self.elevation_deg!r} must be (low, high) within -90..90 with low < high"
                )
            object.__setattr__(self, "elevation_deg", (lo, hi))
        _fraction("lens.blind_radius", self.blind_radius, upper_open=True)
        _fraction("lens.donut_radius", self.donut_radius, lower_open=True)
        if not isinstance(self.mirror_distance, (int, float)) or not self.mirror_distance > 1.0:
            raise ValueError(f"lens.mirror_distance={self.mirror_distance!r} must be a number > 1 (mirror radii)")

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["elevation_deg"] = None if self.elevation_deg is None else list(self.elevation_deg)
        return d

    def band(self, panorama_elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG) -> tuple[float, float]:
        """The band imaged, within a panorama covering ``panorama_elevation_deg``.

        Parameters
        ----------
        panorama_elevation_deg : sequence of two floats, default (-45.0, 45.0)
            The elevations the panorama covers.

        Returns
        -------
        tuple of two floats
            The band imaged, (low, high) degrees.
        """
        plo, phi = (float(v) for v in panorama_elevation_deg)
        if self.elevation_deg is None:
            return plo, phi
        lo, hi = self.elevation_deg
        if lo < plo - 1e-9 or hi > phi + 1e-9:
            raise ValueError(
                f"lens.elevation_deg={list(self.elevation_deg)} reaches outside the panorama's band "
                f"{[plo, phi]}; render with a wider camera band or narrow the lens"
            )
        return lo, hi

    def elevation_at(
        self, rho: ArrayLike, panorama_elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG
    ) -> np.ndarray:
        """Elevation (degrees) seen at donut radius ``rho`` (fraction of the donut radius, from
        ``blind_radius`` to 1); NaN outside the imaged ring.

        Parameters
        ----------
        rho : array_like
            Donut radii as fractions of its radius.
        panorama_elevation_deg : sequence of two floats, default (-45.0, 45.0)
            The elevations the panorama covers.

        Returns
        -------
        numpy.ndarray
            The elevation seen at each radius, degrees; NaN outside the ring.
        """
        lo, hi = self.band(panorama_elevation_deg)
        inner, outer = (lo, hi) if self.rim == "high" else (hi, lo)
        rho = np.asarray(rho, np.float64)
        t = (rho - self.blind_radius) / (1.0 - self.blind_radius)
        inside = (t >= 0) & (t <= 1)
        t = np.clip(t, 0.0, 1.0)
        if self.profile == "equidistant":
            el = inner + t * (outer - inner)
        elif self.profile == "equal_area":
            # Ring area from the inner edge, as a share of the whole ring, equals solid angle.
            b = self.blind_radius
            share = (np.clip(rho, b, 1.0) ** 2 - b**2) / (1.0 - b**2)
            s_in, s_out = np.sin(np.radians(inner)), np.sin(np.radians(outer))
            el = np.degrees(np.arcsin(s_in + share * (s_out - s_in)))
        elif self.profile == "bloggie":
            a, b, c = _BLOGGIE_CURVE
            y = np.clip((-b + np.sqrt(b * b + 4.0 * a * (t - c))) / (2.0 * a), 0.0, 1.0)
            el = inner + y * (outer - inner)
        else:
            u = _mirror_profile(float(self.mirror_distance))
            el = inner + np.interp(t, u[0], u[1]) * (outer - inner)
        return np.where(inside, el, np.nan)


def _fraction(name: str, value: Any, *, lower_open: bool = False, upper_open: bool = False) -> float:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if ok:
        ok = (value > 0 if lower_open else value >= 0) and (value < 1 if upper_open else value <= 1)
    if not ok:
        lo, hi = ("(0" if lower_open else "[0"), ("1)" if upper_open else "1]")
        raise ValueError(f"{name}={value!r} must be a fraction in {lo}, {hi}")
    return float(value)


@functools.lru_cache(maxsize=8)
def _mirror_profile(distance: float) -> tuple[np.ndarray, np.ndarray]:
    """The shape of a convex spherical mirror's mapping: for a mirror of radius 1 seen by a
    pinhole on its axis ``distance`` from its centre, image radius (0 on the axis, 1 at the
    mirror's silhouette) against elevation of the reflected ray, rescaled to 0..1. Rays near
    the axis come back towards the camera (lowest), rays grazing the silhouette leave highest."""
    a_max = np.arcsin(1.0 / distance) * 0.999
    a = np.linspace(0.0, a_max, 2001)  # ray angle off the axis at the pinhole
    d = np.stack([np.sin(a), np.cos(a)])  # camera at the origin, the mirror's centre at (0, distance)
    t = distance * np.cos(a) - np.sqrt(np.maximum(1.0 - (distance * np.sin(a)) ** 2, 0.0))
    n = np.stack([t * np.sin(a), t * np.cos(a) - distance])  # unit normal at the hit point
    r = d - 2 * (d * n).sum(axis=0) * n
    elevation = np.arctan2(r[1], np.abs(r[0]))
    radius = np.tan(a) / np.tan(a_max)
    return radius, (elevation - elevation[0]) / (elevation[-1] - elevation[0])


LENSES: dict[str, Lens] = {
    # The mapping before the lens model: the panorama's whole band, radius linear, no mount.
    "panorama": Lens(elevation_deg=None),
    # The paper's Sony Bloggie MHS-PM5K with its 360-degree lens, as G. Levin measured it for
    # his BloggieUnwarper (2010): a 60-degree band, the donut from 0.22 to 0.97 of the 720-pixel
    # frame's half height (so 0.97 of a square crop of that height, its mount inside 0.227 of
    # the donut), the top of the band at the inner edge, and his measured radius curve.
    "bloggie": Lens(elevation_deg=(-30.0, 30.0), profile="bloggie", blind_radius=0.227, donut_radius=0.97, rim="low"),
    # A single convex spherical mirror seen from below (the default before the Bloggie's
    # measured geometry was found): the rim images the top of the band.
    "convex_mirror": Lens(elevation_deg=(-30.0, 30.0), profile="spherical_mirror", blind_radius=0.3),
}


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
    """
    levels = _checks.integer("levels", levels, minimum=2, maximum=256)
    img = np.asarray(image, dtype=np.float64)
    return np.clip(np.floor(img * (levels / 256.0)), 0, levels - 1).astype(np.uint8)


def preprocess(
    image: ArrayLike,
    *,
    resolution: int,
    levels: int,
    geometry: str,
    equalize: bool = True,
    histeq: str = "matlab",
    filter: str = "none",
    filter_sigma: float = 8.0,
) -> np.ndarray:
    """A camera image already in ``geometry`` (a square donut, or an unwrapped panorama) to a view.

    Colour images are converted to gray; a polar image must be square (see ``crop_square``).
    ``histeq`` is the equalisation (``SensorConfig.histeq``, whose default it shares, so an
    image of one's own is equalised as the pipeline equalises a render): ``matlab`` the whole
    image as MATLAB's ``histeq`` does (the paper's), ``masked`` the pixels inside the inscribed
    circle of a polar image. ``filter`` and ``filter_sigma`` are ``SensorConfig``'s: a filter
    of ``scenefam.filters`` applied before the equalisation.

    Parameters
    ----------
    image : array_like
        A camera image already in ``geometry``: a square donut, or an unwrapped panorama; colour is converted to gray.
    resolution : int
        The view's side N in pixels.
    levels : int
        The number of gray levels L.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.
    equalize : bool, default True
        Equalise the histogram before pixelation.
    histeq : {'matlab', 'masked'}, default 'matlab'
        How: MATLAB's ``histeq`` over the whole image (the paper's), or the pixels inside the inscribed circle.
    filter : str, default 'none'
        A filter of ``scenefam.filters`` applied before the equalisation.
    filter_sigma : float, default 8.0
        The filter's scale in pixels of the camera image.

    Returns
    -------
    numpy.ndarray, (N, N) uint8
        The view, gray levels 0 .. L-1 (0 outside the mask of a polar view).
    """
    resolution = _checks.integer("resolution", resolution, minimum=2)
    levels = _checks.integer("levels", levels, minimum=2, maximum=256)
    return _pixelate(_equalized(image, geometry, equalize, histeq, filter, filter_sigma), resolution, levels, geometry)


def _equalized(
    image: ArrayLike, geometry: str, equalize: bool, histeq: str, filter: str = "none", filter_sigma: float = 8.0
) -> np.ndarray:
    """The gray camera image, filtered and equalised: the part of ``preprocess`` that does not depend on N."""
    _checks.choice("geometry", geometry, GEOMETRIES)
    _checks.choice("histeq", histeq, HISTEQ_MODES)
    img = to_gray(image)
    full_mask = None
    if geometry == "polar":
        if img.shape[0] != img.shape[1]:
            raise ValueError(f"a polar image must be square; got shape {img.shape} (use crop_square)")
        full_mask = circular_mask(img.shape[0])
    img = apply_filter(img, filter, sigma=filter_sigma, mask=full_mask)
    if equalize:
        img = equalize_histogram_matlab(img) if histeq == "matlab" else equalize_histogram(img, mask=full_mask)
    return img


def _pixelate(img: np.ndarray, resolution: int, levels: int, geometry: str) -> np.ndarray:
    view = quantize(area_downsample(img, size=resolution), levels=levels)
    if geometry == "polar":
        view[~circular_mask(resolution)] = 0
    return view


def polar_from_panorama(
    panorama: ArrayLike,
    *,
    size: int,
    lens: "Lens | str" = "panorama",
    elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG,
) -> np.ndarray:
    """Resample a raw panorama covering ``elevation_deg`` into the (size, size) donut image the
    ``lens`` makes of it, bilinearly, heading up. Pixels the lens does not image (its blind
    centre, outside its donut) are 0. The default lens lays the panorama's whole band linearly
    from the centre to the inscribed circle.

    Parameters
    ----------
    panorama : array_like, (H, W) uint8
        A raw panorama, column 0 along the heading.
    size : int
        The side of the donut image in pixels.
    lens : Lens or str, default 'panorama'
        The lens, or the name of one of ``LENSES``.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, (size, size) uint8
        The donut image, heading up; 0 where the lens images nothing.
    """
    pano = _checks.view("panorama", panorama)
    size = _checks.integer("size", size, minimum=2)
    lens = _lens(lens)
    band = tuple(float(v) for v in elevation_deg)
    map_col, map_row, outside = _polar_map(size, pano.shape[0], pano.shape[1], lens, band)
    out = cv2.remap(pano, map_col, map_row, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
    out[outside] = 0
    return out


def _lens(lens: Lens | str) -> "Lens":
    if isinstance(lens, Lens):
        return lens
    _checks.choice("lens", lens, tuple(LENSES))
    return LENSES[lens]


def polar_elevation(
    size: int, lens: "Lens | str", elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG
) -> np.ndarray:
    """Each pixel's elevation (degrees; NaN where the lens images nothing) in a (size, size)
    donut image made through ``lens`` of a panorama covering ``elevation_deg``.

    Parameters
    ----------
    size : int
        The side of the donut image in pixels.
    lens : Lens or str
        The lens, or the name of one of ``LENSES``.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, (size, size) float64
        Each pixel's elevation in degrees, NaN where the lens images nothing.
    """
    size = _checks.integer("size", size, minimum=2)
    offset = np.arange(size) + 0.5 - size / 2
    rho = np.hypot(offset[None, :], offset[:, None]) / (size / 2) / _lens(lens).donut_radius
    return _lens(lens).elevation_at(rho, elevation_deg)


@functools.lru_cache(maxsize=32)
def _polar_map(
    size: int, height: int, width: int, lens: "Lens", band: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    offset = np.arange(size) + 0.5 - size / 2
    azimuth = np.degrees(np.arctan2(offset[None, :], -offset[:, None]))
    elevation = polar_elevation(size, lens, band)
    col = np.mod(azimuth / 360.0 * width, width).astype(np.float32)
    outside = np.isnan(elevation)
    row = (band[1] - np.nan_to_num(elevation, nan=band[0])) / (band[1] - band[0]) * height - 0.5
    return col, np.clip(row, 0, height - 1).astype(np.float32), outside


def band_from_panorama(
    panorama: ArrayLike, *, lens: "Lens | str", elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG
) -> np.ndarray:
    """The rows of a raw panorama covering ``elevation_deg`` that fall in the lens's band, as
    a cylindrical image (rows linear in elevation, the panorama's own row spacing).

    Parameters
    ----------
    panorama : array_like, (H, W) uint8
        A raw panorama.
    lens : Lens or str
        The lens, or the name of one of ``LENSES``.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, uint8
        The rows inside the lens's band, top row first.
    """
    pano = _checks.view("panorama", panorama)
    plo, phi = (float(v) for v in elevation_deg)
    lo, hi = _lens(lens).band((plo, phi))
    if (lo, hi) == (plo, phi):
        return pano
    per_row = (phi - plo) / pano.shape[0]
    rows = max(1, int(round((hi - lo) / per_row)))
    centres = phi - (hi - (np.arange(rows) + 0.5) * (hi - lo) / rows)  # degrees below the top
    map_row = np.repeat((centres / per_row - 0.5).astype(np.float32)[:, None], pano.shape[1], axis=1)
    map_col = np.repeat(np.arange(pano.shape[1], dtype=np.float32)[None, :], rows, axis=0)
    return cv2.remap(pano, map_col, map_row, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def turn_panorama(panorama: ArrayLike, turn_deg: float) -> np.ndarray:
    """The raw panorama after the agent turns right by ``turn_deg``: a circular column shift,
    exact for whole columns and linearly interpolated between them otherwise.

    Parameters
    ----------
    panorama : array_like, (H, W)
        A raw panorama.
    turn_deg : float
        The turn in degrees, right positive.

    Returns
    -------
    numpy.ndarray
        The panorama the agent sees after the turn.
    """
    pano = _checks.view("panorama", panorama)
    shift = turn_deg / 360.0 * pano.shape[1]
    whole = int(np.floor(shift))
    frac = shift - whole
    left = np.roll(pano, -whole, axis=1)
    if frac < 1e-9:
        return left
    right = np.roll(left, -1, axis=1)
    return np.rint((1 - frac) * left + frac * right).astype(np.uint8)


def view_from_panorama(
    panorama: ArrayLike,
    config: SensorConfig,
    *,
    turn_deg: float = 0.0,
    elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG,
) -> np.ndarray:
    """The (N, N) view a sensor with ``config`` makes of a raw panorama covering
    ``elevation_deg`` after turning right by ``turn_deg`` (the full-resolution panorama is
    turned first, then imaged through the lens and preprocessed).

    Parameters
    ----------
    panorama : array_like, (H, W) uint8
        A raw panorama.
    config : SensorConfig
        The sensor: resolution, gray levels, geometry, lens, equalisation and filter.
    turn_deg : float, default 0.0
        The agent's turn before the view is made, degrees right.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, (N, N) uint8
        The view.
    """
    image = _camera_image(panorama, config, turn_deg, elevation_deg)
    return preprocess(
        image,
        resolution=config.resolution,
        levels=config.levels,
        geometry=config.geometry,
        equalize=config.equalize,
        histeq=config.histeq,
        filter=config.filter,
        filter_sigma=config.filter_sigma,
    )


def _camera_image(
    panorama: ArrayLike, config: SensorConfig, turn_deg: float, elevation_deg: Sequence[float]
) -> np.ndarray:
    """The image the camera records of a raw panorama: the donut through the lens, or the band."""
    image = turn_panorama(panorama, turn_deg) if turn_deg else _checks.view("panorama", panorama)
    if config.geometry == "polar":
        return polar_from_panorama(image, size=config.polar_size, lens=config.lens, elevation_deg=elevation_deg)
    return band_from_panorama(image, lens=config.lens, elevation_deg=elevation_deg)


def views_from_panoramas(
    panoramas: ArrayLike, config: SensorConfig, *, elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG
) -> np.ndarray:
    """A stack of views, one per raw panorama in ``panoramas`` (n, H, W) covering ``elevation_deg``.

    Parameters
    ----------
    panoramas : array_like, (n, H, W) uint8
        Raw panoramas.
    config : SensorConfig
        The sensor: resolution, gray levels, geometry, lens, equalisation and filter.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, (n, N, N) uint8
        One view per panorama.
    """
    return views_at_resolutions(panoramas, config, [config.resolution], elevation_deg=elevation_deg)[config.resolution]


def views_at_resolutions(
    panoramas: ArrayLike,
    config: SensorConfig,
    resolutions: Sequence[int],
    *,
    elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG,
) -> dict[int, np.ndarray]:
    """``views_from_panoramas`` at each of ``resolutions`` (``config``'s own resolution aside),
    as a dict N -> (n, N, N). The same views, for less: each panorama is imaged through the
    lens and equalised once, since equalisation comes before pixelation and does not depend on N.

    Parameters
    ----------
    panoramas : array_like, (n, H, W) uint8
        Raw panoramas.
    config : SensorConfig
        The sensor: resolution, gray levels, geometry, lens, equalisation and filter.
    resolutions : sequence of int
        The sides N to make views at.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    dict of int to numpy.ndarray
        For each N, the (n, N, N) uint8 views.
    """
    stack = _checks.views("panoramas", panoramas)
    configs = {}
    for n in resolutions:
        n = _checks.integer("resolutions", n, minimum=2, maximum=config.polar_size)
        configs[n] = dataclasses.replace(config, resolution=n)
    out = {n: np.empty((stack.shape[0], n, n), np.uint8) for n in configs}
    for i, pano in enumerate(stack):
        image = _equalized(
            _camera_image(pano, config, 0.0, elevation_deg),
            config.geometry,
            config.equalize,
            config.histeq,
            config.filter,
            config.filter_sigma,
        )
        for n in configs:
            out[n][i] = _pixelate(image, n, config.levels, config.geometry)
    return out


def _intermediate_size(size: int, resolution: int) -> int:
    """The side at which a polar image is turned: the smallest multiple of ``resolution`` that
    divides ``size`` and is at least 4x it (so a turn resamples sub-pixels, not view pixels),
    else ``size`` itself."""
    for m in range(4 * resolution, size, resolution):
        if size % m == 0:
            return m
    return size


def turned_views(
    panorama: ArrayLike,
    config: SensorConfig,
    angles_deg: ArrayLike,
    *,
    elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG,
) -> np.ndarray:
    """Views of one raw panorama after turning right by each angle, as a turning camera makes
    them (``rotation_mode="sensor"``): (len(angles), N, N) uint8. The camera image is made and
    equalised once (a turn changes which way the scene lies in the image, not its histogram);
    a polar image is area-averaged to an intermediate side (``_intermediate_size``: at least
    4 N) and turned there, bilinearly about its centre; a cylindrical one is shifted by the
    turn's fraction of its full width, linearly between columns; then each is area-averaged
    to N and quantised. Turn 0 is ``view_from_panorama`` exactly, and a turn by a multiple of
    90 degrees (polar) or of 360 / width (cylindrical) is the paper's rotation of that view.

    Parameters
    ----------
    panorama : array_like, (H, W) uint8
        A raw panorama.
    config : SensorConfig
        The sensor: resolution, gray levels, geometry, lens, equalisation and filter.
    angles_deg : array_like
        The turns in degrees, right positive.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, (len(angles), N, N) uint8
        The views a turning camera makes.
    """
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    if not np.isfinite(angles).all():
        raise ValueError("angles_deg must be finite")
    image = _equalized(
        _camera_image(panorama, config, 0.0, elevation_deg),
        config.geometry,
        config.equalize,
        config.histeq,
        config.filter,
        config.filter_sigma,
    ).astype(np.float32)
    n, levels = config.resolution, config.levels
    out = np.empty((len(angles), n, n), np.uint8)
    if config.geometry == "cylindrical":
        width = image.shape[1]
        for k, a in enumerate(angles):
            shift = a / 360.0 * width
            whole = int(np.floor(shift))
            frac = np.float32(shift - whole)
            left = np.roll(image, -whole, axis=1)
            turned = left if frac < 1e-9 else (1 - frac) * left + frac * np.roll(left, -1, axis=1)
            out[k] = quantize(area_downsample(turned, size=n), levels=levels)
        return out
    m = _intermediate_size(image.shape[0], n)
    small = area_downsample(image, size=m) if m != image.shape[0] else image
    centre = ((m - 1) / 2.0, (m - 1) / 2.0)
    mask = ~circular_mask(n)
    for k, a in enumerate(angles):
        if a % 360.0 == 0.0:
            turned = small
        else:
            # Turning right moves what stood at azimuth a to a - angle: the image turns anticlockwise.
            matrix = cv2.getRotationMatrix2D(centre, float(a), 1.0)
            turned = cv2.warpAffine(small, matrix, (m, m), flags=cv2.INTER_LINEAR, borderValue=0.0)
        view = quantize(area_downsample(turned, size=n), levels=levels)
        view[mask] = 0
        out[k] = view
    return out


def sensor_rotations(
    panorama: ArrayLike,
    config: SensorConfig,
    angles_deg: ArrayLike,
    *,
    elevation_deg: Sequence[float] = PANORAMA_ELEVATION_DEG,
) -> np.ndarray:
    """Views of one raw panorama after turning right by each angle (``sensor`` rotation mode):
    (len(angles), N, N), what a turning agent really sees.

    Parameters
    ----------
    panorama : array_like, (H, W) uint8
        A raw panorama.
    config : SensorConfig
        The sensor: resolution, gray levels, geometry, lens, equalisation and filter.
    angles_deg : array_like
        The turns in degrees, right positive.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, (len(angles), N, N) uint8
        The views after each turn.
    """
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    return np.stack(
        [view_from_panorama(panorama, config, turn_deg=float(a), elevation_deg=elevation_deg) for a in angles]
    )
