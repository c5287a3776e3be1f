"""The field's ant's-eye view: a W x H view over part of the circle, made from a raw panorama as
BoB robotics' ``SnapshotProcessorArdin`` makes it from its render (Ardin et al. 2016's input).

BoB renders a 296 x 75 degree spherical strip (``RenderMeshSpherical``: azimuth -148..+148 about
the heading, elevation -15..+60) at ``display_scale`` times the intermediate size (592 x 152 for
74 x 19), then (``src/antworld/snapshot_processor_ardin.cc``): each intermediate pixel is the
integer mean of the green channel over the central half of its display block (4 x 4 of 8 x 8),
the image is inverted, equalised by OpenCV's CLAHE (clip 40, 8 x 8 tiles) and resized to the
output (36 x 10) by bicubic interpolation. Here the display pixels are sampled from the raw
panorama at the display grid's centres (an exact pick when the panorama's grid holds them, as a
1440 x 152 panorama over -15..+60 degrees does: ``FIELD_CAMERA``), the rest is done as BoB does.
BoB flips the frame it reads off the GPU (``RenderTargetInput::readFrame``), so it processes the
strip top row highest, as every view here is (the order matters to CLAHE, which pads the 19 rows
to its tiles at the bottom).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks

#: The raw panorama whose pixels are exactly BoB's display pixels for ``FieldView()``: 0.25
#: degrees a column (the display's 0.5-degree centres fall on odd columns), 152 rows over -15..+60.
FIELD_CAMERA = {"width": 1440, "height": 152, "elevation_deg": (-15.0, 60.0), "face_size": 256}


@dataclasses.dataclass(frozen=True)
class FieldView:
    """A view as BoB's ``SnapshotProcessorArdin`` makes it (defaults: Ardin et al. 2016 as BoB's
    ``projects/ardin_mb`` runs it: ``sim_params.h`` and ``mb_params_ardin.h``).

    Parameters
    ----------
    width, height : int, default 36, 10
        The view's size in pixels (BoB's ``MBParams::inputWidth`` / ``inputHeight``).
    intermediate_width, intermediate_height : int, default 74, 19
        The size CLAHE works at (``SimParams::intermediateSnapshotWidth`` / ``Height``).
    display_scale : int, default 8
        The render is this many times the intermediate size; a multiple of 4 (BoB asserts it).
    azimuth_fov_deg : float, default 296.0
        The strip's width, centred on the heading (``Renderer``'s ``horizontalFOV``).
    elevation_deg : (float, float), default (-15.0, 60.0)
        The strip's lowest and highest elevation (``verticalFOV`` 75 from 15 below the horizon).
    invert : bool, default True
        255 - v before CLAHE, as BoB does.
    clahe_clip : float, default 40.0
        CLAHE's clip limit (``cv::createCLAHE(40.0, ...)``).
    clahe_tiles : int, default 8
        CLAHE's tile grid, tiles a side.

    Examples
    --------
    >>> from scenefam import FieldView
    >>> field = FieldView()  # Ardin et al. 2016's input, as BoB makes it
    >>> field.shape, field.azimuth_fov_deg, field.elevation_deg
    ((10, 36), 296.0, (-15.0, 60.0))
    """

    width: int = 36
    height: int = 10
    intermediate_width: int = 74
    intermediate_height: int = 19
    display_scale: int = 8
    azimuth_fov_deg: float = 296.0
    elevation_deg: tuple[float, float] = (-15.0, 60.0)
    invert: bool = True
    clahe_clip: float = 40.0
    clahe_tiles: int = 8

    def __post_init__(self) -> None:
        for name in ("width", "height", "intermediate_width", "intermediate_height"):
            _checks.integer(name, getattr(self, name), minimum=2, maximum=1024)
        scale = _checks.integer("display_scale", self.display_scale, minimum=4, maximum=64)
        if scale % 4:
            raise ValueError(f"display_scale={scale} must be a multiple of 4 (BoB's kernel is its central half)")
        fov = self.azimuth_fov_deg
        if isinstance(fov, bool) or not isinstance(fov, (int, float)) or not 0 < fov <= 360:
            raise ValueError(f"azimuth_fov_deg={fov!r} must be degrees in (0, 360]")
        lo, hi = (float(v) for v in self.elevation_deg)
        if not -90.0 <= lo < hi <= 90.0:
            raise ValueError(f"elevation_deg={self.elevation_deg!r} must be (low, high) within -90..90 with low < high")
        object.__setattr__(self, "elevation_deg", (lo, hi))
        if not isinstance(self.invert, bool):
            raise TypeError(f"invert must be True or False; got {self.invert!r}")
        clip = self.clahe_clip
        if isinstance(clip, bool) or not isinstance(clip, (int, float)) or not 0 < clip <= 1000:
            raise ValueError(f"clahe_clip={clip!r} must be a clip limit in (0, 1000]")
        _checks.integer("clahe_tiles", self.clahe_tiles, minimum=1, maximum=64)

    @property
    def shape(self) -> tuple[int, int]:
        """The view's (height, width)."""
        return (self.height, self.width)

    def to_dict(self) -> dict:
        return {**dataclasses.asdict(self), "elevation_deg": list(self.elevation_deg)}

    def display_grid(self) -> tuple[np.ndarray, np.ndarray]:
        """The display pixels' centres.

        Returns
        -------
        azimuth : numpy.ndarray
            Degrees right of the heading, left column first.
        elevation : numpy.ndarray
            Degrees, top row first (the highest).
        """
        cols = self.intermediate_width * self.display_scale
        rows = self.intermediate_height * self.display_scale
        azimuth = -self.azimuth_fov_deg / 2 + self.azimuth_fov_deg * (np.arange(cols) + 0.5) / cols
        lo, hi = self.elevation_deg
        elevation = hi - (hi - lo) * (np.arange(rows) + 0.5) / rows
        return azimuth, elevation


def field_view(
    panorama: ArrayLike,
    field: FieldView = FieldView(),
    *,
    elevation_deg: Sequence[float],
    turn_deg: float = 0.0,
) -> np.ndarray:
    """The (height, width) uint8 view ``field`` makes of a raw panorama covering ``elevation_deg``
    after the agent turns right by ``turn_deg``.

    Parameters
    ----------
    panorama : array_like, (H, W) uint8
        A raw panorama (column 0 along the heading, azimuth clockwise; top row highest); for
        BoB's processing, its gray is the green channel (a world with ``gray = "green"``).
    field : FieldView
        The view's settings.
    elevation_deg : sequence of two floats
        The elevations (low, high) the panorama covers; they must hold the field's strip.
    turn_deg : float, default 0.0
        The turn, degrees right. A turn by whole panorama columns is exact.

    Returns
    -------
    numpy.ndarray, (field.height, field.width) uint8
        The view, top row highest.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam.fieldview import FieldView, field_view
    >>> panorama = np.tile(np.linspace(0, 255, 1440).astype(np.uint8), (152, 1))
    >>> field_view(panorama, FieldView(), elevation_deg=(-15, 60)).shape
    (10, 36)
    """
    pano = _checks.view("panorama", panorama)
    rows, cols = _kernel_samples(field, pano.shape, tuple(float(v) for v in elevation_deg))
    # a turn moves the columns only; on the camera's own grid and by whole columns it stays a pick
    picked = _bilinear(pano, rows, np.mod(cols + float(turn_deg) / (360.0 / pano.shape[1]), pano.shape[1]))
    half = field.display_scale // 2
    sums = picked.reshape(field.intermediate_height, half, field.intermediate_width, half).sum(
        axis=(1, 3), dtype=np.int64
    )
    return _finish((sums // (half * half)).astype(np.uint8), field)


def display_image(
    panorama: ArrayLike, field: FieldView, *, elevation_deg: Sequence[float], turn_deg: float = 0.0
) -> np.ndarray:
    """BoB's render of the field's strip, top row highest, sampled from the raw panorama:
    bilinear between its pixels, an exact pick where a display centre falls on one."""
    pano = _checks.view("panorama", panorama)
    lo, hi = (float(v) for v in elevation_deg)
    _check_covers(field, lo, hi)
    azimuth, elevation = field.display_grid()
    row, col = _panorama_coordinates(azimuth, elevation, pano.shape, lo, hi)
    return _bilinear(pano, row, np.mod(col + float(turn_deg) / (360.0 / pano.shape[1]), pano.shape[1]))


def _panorama_coordinates(
    azimuth: np.ndarray, elevation: np.ndarray, shape: tuple[int, int], lo: float, hi: float
) -> tuple[np.ndarray, np.ndarray]:
    """Fractional (row, column) of a panorama ``shape`` covering ``lo..hi`` at each elevation and
    azimuth (unturned), rows held inside the panorama."""
    height, width = shape
    col = np.mod(azimuth / (360.0 / width), width)
    row = np.clip((hi - elevation) / ((hi - lo) / height) - 0.5, 0.0, height - 1)
    return row, col


def _check_covers(field: FieldView, lo: float, hi: float) -> None:
    _, elevation = field.display_grid()
    if elevation.min() < lo - 1e-9 or elevation.max() > hi + 1e-9:
        raise ValueError(
            f"the panorama covers elevations {lo:g}..{hi:g} degrees but the field's view reaches "
            f"{field.elevation_deg[0]:g}..{field.elevation_deg[1]:g}: render a taller panorama (FIELD_CAMERA)"
        )


@functools.lru_cache(maxsize=16)
def _kernel_samples(
    field: FieldView, shape: tuple[int, int], elevation_deg: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The panorama (row, column) coordinates, unturned, of the display pixels BoB's kernel sums:
    the central half of each block, rows and columns apart."""
    lo, hi = elevation_deg
    _check_covers(field, lo, hi)
    scale = field.display_scale
    keep = slice(scale // 4, scale - scale // 4)
    azimuth, elevation = field.display_grid()
    az = azimuth.reshape(field.intermediate_width, scale)[:, keep].ravel()
    el = elevation.reshape(field.intermediate_height, scale)[:, keep].ravel()
    return _panorama_coordinates(az, el, shape, lo, hi)


def _bilinear(pano: np.ndarray, row: np.ndarray, col: np.ndarray) -> np.ndarray:
    """Samples at (row[i], col[j]), columns wrapping round the circle; whole coordinates are
    picked exactly (rounded to 1e-6 of a pixel first, so that float noise does not blur them)."""
    height, width = pano.shape
    row, col = np.round(row, 6), np.round(col, 6)
    r0 = np.floor(row).astype(np.intp)
    c0 = np.floor(col).astype(np.intp)
    fr, fc = row - r0, col - c0
    r1, c1 = np.minimum(r0 + 1, height - 1), (c0 + 1) % width
    c0 = c0 % width
    if not fr.any() and not fc.any():
        return np.ascontiguousarray(pano[np.ix_(r0, c0)])
    p = pano.astype(np.float64)
    top = p[np.ix_(r0, c0)] * (1 - fc) + p[np.ix_(r0, c1)] * fc
    bottom = p[np.ix_(r1, c0)] * (1 - fc) + p[np.ix_(r1, c1)] * fc
    return np.rint(top * (1 - fr)[:, None] + bottom * fr[:, None]).astype(np.uint8)


def process_display(display: ArrayLike, field: FieldView) -> np.ndarray:
    """BoB's ``SnapshotProcessorArdin::process`` on a gray display image (top row highest)."""
    img = _checks.view("display", display)
    scale, ih, iw = field.display_scale, field.intermediate_height, field.intermediate_width
    if img.shape != (ih * scale, iw * scale):
        raise ValueError(f"display must be {(ih * scale, iw * scale)} for this field view; got {img.shape}")
    start, end = scale // 4, scale - scale // 4
    blocks = img.reshape(ih, scale, iw, scale)[:, start:end, :, start:end].astype(np.int64)
    return _finish((blocks.sum(axis=(1, 3)) // ((end - start) ** 2)).astype(np.uint8), field)


def _finish(intermediate: np.ndarray, field: FieldView) -> np.ndarray:
    """BoB's steps after the kernel: invert, CLAHE, bicubic resize."""
    if field.invert:
        intermediate = 255 - intermediate
    clahe = cv2.createCLAHE(clipLimit=float(field.clahe_clip), tileGridSize=(field.clahe_tiles, field.clahe_tiles))
    equalised = clahe.apply(np.ascontiguousarray(intermediate))
    return cv2.resize(equalised, (field.width, field.height), interpolation=cv2.INTER_CUBIC)


def turned_field_views(
    panorama: ArrayLike, field: FieldView, angles_deg: ArrayLike, *, elevation_deg: Sequence[float]
) -> np.ndarray:
    """``field_view`` after each turn: (len(angles), height, width) uint8."""
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    if not np.isfinite(angles).all():
        raise ValueError("angles_deg must be finite")
    out = np.empty((len(angles), *field.shape), np.uint8)
    for k, a in enumerate(angles):
        out[k] = field_view(panorama, field, elevation_deg=elevation_deg, turn_deg=float(a))
    return out
