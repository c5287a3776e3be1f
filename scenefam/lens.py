"""Panoramic lenses: how a camera's donut image lays out the elevations of the scene (``Lens``,
the measured ``LENSES``), and raw panoramas resampled through one into a donut or a band."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any

import cv2
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks

PANORAMA_ELEVATION_DEG = (-45.0, 45.0)  # the band a raw panorama covers unless told otherwise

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

    Examples
    --------
    >>> from scenefam import Lens
    >>> lens = Lens(elevation_deg=(-30.0, 30.0), profile='equidistant')
    >>> lens.profile, lens.elevation_deg
    ('equidistant', (-30.0, 30.0))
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

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import polar_from_panorama
    >>> panorama = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # brighter eastwards
    >>> polar = polar_from_panorama(panorama, size=16)
    >>> polar.shape, polar.dtype.name
    ((16, 16), 'uint8')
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

    Examples
    --------
    >>> from scenefam import polar_elevation
    >>> elevation = polar_elevation(8, 'panorama', (-45.0, 45.0))
    >>> elevation.shape, bool(elevation[0, 4] != elevation[3, 4])
    ((8, 8), True)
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

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import band_from_panorama
    >>> panorama = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # brighter eastwards
    >>> band_from_panorama(panorama, lens='panorama').shape
    (16, 64)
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
