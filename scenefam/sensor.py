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
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.fieldview import FieldView, turned_field_views
from scenefam.fieldview import field_view as _field_view
from scenefam.filters import FILTERS, apply_filter
from scenefam.image import (  # noqa: F401  (the sensor's steps, importable from here as before)
    area_downsample,
    circular_mask,
    crop_square,
    equalize_histogram,
    equalize_histogram_matlab,
    quantize,
    to_gray,
)
from scenefam.lens import (  # noqa: F401  (lenses, importable from here as before)
    LENS_PROFILES,
    LENS_RIMS,
    LENSES,
    PANORAMA_ELEVATION_DEG,
    Lens,
    _lens,
    band_from_panorama,
    polar_elevation,
    polar_from_panorama,
)

GEOMETRIES = ("polar", "cylindrical")  # views over the whole circle, which turn by rotating the view
#: Every geometry a sensor may have: ``"field"`` is the field's ant's-eye view (``scenefam.fieldview``),
#: part of the circle, so it turns only by turning the camera.
SENSOR_GEOMETRIES = (*GEOMETRIES, "field")
ROTATION_MODES = ("paper", "sensor")
HISTEQ_MODES = ("masked", "matlab")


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
    invert : bool, default False
        Invert the raw panorama (255 - v) before the lens images it: Ardin et al.'s processing
        (BoB robotics' ``snapshot_processor_ardin.cc`` inverts the green channel before CLAHE),
        so dark parts of a scene are bright in the view. Outside the donut stays black.
    field : FieldView or None, default None
        With ``geometry="field"``, the field's view (``scenefam.fieldview.FieldView``; None gives
        BoB's Ardin et al. 2016 view, 36 x 10). Such a view is made by the field's own processing,
        so the settings above that belong to the paper's (``resolution``, ``levels``, ``lens``,
        ``equalize``, ``histeq``, ``filter``, ``filter_sigma``, ``invert``, ``polar_size``) must
        stay at their defaults, and it turns only with the camera (``rotation_mode="sensor"``).

    Examples
    --------
    >>> import scenefam
    >>> config = scenefam.SensorConfig(resolution=40, levels=10)  # the paper's sensor
    >>> config.resolution, config.levels, config.geometry, config.rotation_mode
    (40, 10, 'polar', 'paper')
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
    invert: bool = False
    field: "FieldView | None" = None

    def __post_init__(self) -> None:
        _checks.integer("polar_size", self.polar_size, minimum=2, maximum=MAX_POLAR_SIZE)
        # a view is an area average of the polar image, so it cannot have more pixels than it
        _checks.integer("resolution", self.resolution, minimum=2, maximum=self.polar_size)
        _checks.integer("levels", self.levels, minimum=2, maximum=256)
        _checks.choice("geometry", self.geometry, SENSOR_GEOMETRIES)
        _checks.choice("rotation_mode", self.rotation_mode, ROTATION_MODES)
        _checks.choice("histeq", self.histeq, HISTEQ_MODES)
        _checks.choice("filter", self.filter, FILTERS)
        if isinstance(self.filter_sigma, bool) or not isinstance(self.filter_sigma, (int, float)):
            raise TypeError(f"filter_sigma must be a number of pixels; got {self.filter_sigma!r}")
        if not isinstance(self.invert, bool):
            raise TypeError(f"invert must be True or False; got {self.invert!r}")
        if not 0.3 <= self.filter_sigma <= 200:
            raise ValueError(f"filter_sigma={self.filter_sigma!r} is not allowed; give 0.3..200 pixels")
        if isinstance(self.lens, str):
            _checks.choice("lens", self.lens, tuple(LENSES))
            object.__setattr__(self, "lens", LENSES[self.lens])
        elif not isinstance(self.lens, Lens):
            raise TypeError(f"lens must be a Lens or one of {', '.join(map(repr, LENSES))}; got {self.lens!r}")
        self._check_field()

    def _check_field(self) -> None:
        if self.geometry != "field":
            if self.field is not None:
                raise ValueError(f"field={self.field!r} applies to geometry='field', not {self.geometry!r}")
            return
        if self.field is None:
            object.__setattr__(self, "field", FieldView())
        elif not isinstance(self.field, FieldView):
            raise TypeError(f"field must be a scenefam.fieldview.FieldView; got {self.field!r}")
        if self.rotation_mode != "sensor":
            raise ValueError(
                "geometry='field' covers part of the circle, so its view cannot be rotated: it turns with "
                f"the camera (rotation_mode='sensor'), not rotation_mode={self.rotation_mode!r}"
            )
        defaults = SensorConfig()
        unused = [
            f"{name}={getattr(self, name)!r}"
            for name in _PAPERS_PROCESSING
            if getattr(self, name) != getattr(defaults, name)
        ]
        if unused:
            raise ValueError(
                f"{', '.join(unused)} do(es) not apply to geometry='field', whose view the field's own "
                "processing makes (scenefam.fieldview.FieldView): leave them at their defaults"
            )

    @property
    def view_shape(self) -> tuple[int, int]:
        """The views' (height, width): N x N, or the field view's."""
        if self.geometry == "field":
            return _field(self).shape
        return (self.resolution, self.resolution)

    def to_dict(self) -> dict:
        out = {**dataclasses.asdict(self), "lens": _lens(self.lens).to_dict()}
        out["field"] = None if self.field is None else self.field.to_dict()
        return out


def _field(config: SensorConfig) -> FieldView:
    """A field sensor's view (set in ``SensorConfig.__post_init__`` for geometry 'field')."""
    if config.field is None:
        raise ValueError(f"geometry={config.geometry!r} has no field view")
    return config.field


# The settings of the paper's processing, which a field view (made the field's way) does not use.
_PAPERS_PROCESSING = (
    "resolution",
    "levels",
    "lens",
    "equalize",
    "histeq",
    "filter",
    "filter_sigma",
    "invert",
    "polar_size",
)


MAX_POLAR_SIZE = 4096  # the full-resolution polar image's side: 16 MiB a view, above any camera's donut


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

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import preprocess
    >>> image = np.random.default_rng(0).integers(0, 256, (80, 80), dtype=np.uint8)
    >>> view = preprocess(image, resolution=10, levels=10, geometry='polar')
    >>> view.shape, int(view.max()) <= 9
    ((10, 10), True)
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

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import turn_panorama
    >>> turn_panorama(np.arange(8, dtype=np.uint8).reshape(1, 8), 90.0).tolist()  # a quarter turn right
    [[2, 3, 4, 5, 6, 7, 0, 1]]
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

    Examples
    --------
    >>> import numpy as np
    >>> import scenefam
    >>> panorama = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # brighter eastwards
    >>> view = scenefam.view_from_panorama(panorama, scenefam.SensorConfig(resolution=8, levels=10, polar_size=32))
    >>> view.shape, int(view.max())
    ((8, 8), 9)
    """
    if config.geometry == "field":
        return _field_view(panorama, _field(config), elevation_deg=elevation_deg, turn_deg=turn_deg)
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
    if config.invert:
        image = 255 - image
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

    Examples
    --------
    >>> import numpy as np
    >>> import scenefam
    >>> panorama = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # brighter eastwards
    >>> config = scenefam.SensorConfig(resolution=8, levels=10, polar_size=32)
    >>> scenefam.views_from_panoramas(np.stack([panorama, panorama[:, ::-1]]), config).shape
    (2, 8, 8)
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

    Examples
    --------
    >>> import numpy as np
    >>> import scenefam
    >>> panorama = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # brighter eastwards
    >>> config = scenefam.SensorConfig(resolution=8, levels=10, polar_size=32)
    >>> views = scenefam.views_at_resolutions(panorama[None], config, [4, 8])
    >>> {n: v.shape for n, v in views.items()}
    {4: (1, 4, 4), 8: (1, 8, 8)}
    """
    stack = _checks.views("panoramas", panoramas)
    if config.geometry == "field":
        if list(resolutions) != [config.resolution]:
            raise ValueError(
                f"resolutions={list(resolutions)!r}: a field view has one size, {config.view_shape}; "
                "make views at other sizes with their own FieldView"
            )
        field_stack = np.empty((stack.shape[0], *config.view_shape), np.uint8)
        for i, pano in enumerate(stack):
            field_stack[i] = _field_view(pano, _field(config), elevation_deg=elevation_deg)
        return {config.resolution: field_stack}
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
    reimage: bool = False,
) -> np.ndarray:
    """Views of one raw panorama after turning right by each angle, as a turning camera makes
    them (``rotation_mode="sensor"``): (len(angles), N, N) uint8. A *turn* is the camera's;
    ``rotate`` and ``rotations`` rotate a view already made, as the paper did. The camera
    image is made and equalised once (a turn changes which way the scene lies in the image,
    not its histogram);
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
    reimage : bool, default False
        Make each view afresh from the turned panorama (``view_from_panorama(turn_deg=)``): the
        exact formulation, a camera image and an equalisation per angle, where the default
        makes and equalises one and turns it.

    Returns
    -------
    numpy.ndarray, (len(angles), N, N) uint8
        The views a turning camera makes.

    Examples
    --------
    >>> import numpy as np
    >>> import scenefam
    >>> panorama = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # brighter eastwards
    >>> config = scenefam.SensorConfig(resolution=8, levels=10, polar_size=32)
    >>> turned = scenefam.turned_views(panorama, config, [0.0, 90.0])
    >>> bool((turned[0] == scenefam.view_from_panorama(panorama, config)).all())
    True
    """
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    if not np.isfinite(angles).all():
        raise ValueError("angles_deg must be finite")
    if config.geometry == "field":  # turned by whole panorama columns, exactly
        return turned_field_views(panorama, _field(config), angles, elevation_deg=elevation_deg)
    if reimage:
        return np.stack(
            [view_from_panorama(panorama, config, turn_deg=float(a), elevation_deg=elevation_deg) for a in angles]
        )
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
    """Deprecated: ``turned_views(..., reimage=True)``, its name until 0.1.

    Parameters
    ----------
    panorama : array_like, (H, W) uint8
        A raw panorama.
    config : SensorConfig
        The sensor.
    angles_deg : array_like
        The turns in degrees, right positive.
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees the raw panorama covers.

    Returns
    -------
    numpy.ndarray, (len(angles), N, N) uint8
        ``turned_views(panorama, config, angles_deg, elevation_deg=elevation_deg, reimage=True)``.
    """
    import warnings

    warnings.warn(
        "scenefam.sensor_rotations is deprecated; use scenefam.turned_views(..., reimage=True)",
        DeprecationWarning,
        stacklevel=2,
    )
    return turned_views(panorama, config, angles_deg, elevation_deg=elevation_deg, reimage=True)
