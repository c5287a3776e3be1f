"""Image statistics that say how much a scene is like a real one: the power spectrum's slope,
where the pixels and the variance sit in elevation, the angular structure function, mean and
contrast. Computed the same way for renders and for real camera images."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks


@dataclasses.dataclass(frozen=True)
class Spectrum:
    """Radially averaged power spectrum: ``frequency`` (cycles per pixel) and ``power``, the
    fitted ``slope`` (power ~ 1 / f**slope) over ``fit_range`` and its ``intercept`` (log10).

    Parameters
    ----------
    frequency : numpy.ndarray
        Spatial frequencies, cycles per pixel.
    power : numpy.ndarray
        The radially averaged power at each.
    slope : float
        The fitted slope: power ~ 1 / f**slope.
    intercept : float
        The fit's intercept (log10).
    fit_range : tuple of two floats
        The frequencies the fit covers.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import power_spectrum
    >>> spectrum = power_spectrum(np.random.default_rng(0).integers(0, 256, (64, 64), dtype=np.uint8))
    >>> round(spectrum.slope, 1)  # white noise: a flat spectrum
    0.0
    """

    frequency: np.ndarray
    power: np.ndarray
    slope: float
    intercept: float
    fit_range: tuple[float, float]


def power_spectrum(
    image: ArrayLike, *, fit_range: tuple[float, float] = (0.02, 0.25), mask: ArrayLike | None = None
) -> Spectrum:
    """The radially averaged power spectrum of a 2-D image and the slope of its log-log fit
    over ``fit_range`` (cycles per pixel, 0 < low < high <= 0.5). The mean (or, with ``mask``,
    the mean of the masked pixels) is removed, pixels outside ``mask`` are set to it, and a
    Hann window tapers the edges so they do not add power at every frequency.

    Parameters
    ----------
    image : array_like, 2-D
        A gray image.
    fit_range : tuple of two floats, default (0.02, 0.25)
        Spatial frequencies (cycles per pixel) the log-log fit covers.
    mask : array_like of bool, optional
        The pixels that carry the image (default: all).

    Returns
    -------
    Spectrum
        The frequencies, the radially averaged power at each, and the fit's slope and intercept.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import power_spectrum
    >>> rows = np.sin(np.arange(64) * 2 * np.pi / 8) * 100 + 128
    >>> spectrum = power_spectrum(np.tile(rows, (64, 1)).astype(np.uint8))
    >>> float(spectrum.frequency[np.argmax(spectrum.power)])  # the stripes' 1/8 cycles a pixel
    0.125
    """
    img = np.asarray(image, dtype=np.float64)
    if img.ndim != 2 or min(img.shape) < 8:
        raise ValueError(f"image must be 2-D and at least 8 x 8; got shape {img.shape}")
    lo, hi = (float(v) for v in fit_range)
    if not 0 < lo < hi <= 0.5:
        raise ValueError(f"fit_range={fit_range!r} must be (low, high) with 0 < low < high <= 0.5 cycles/pixel")
    valid = np.ones(img.shape, bool) if mask is None else np.asarray(mask, bool)
    if valid.shape != img.shape:
        raise ValueError(f"mask has shape {valid.shape}; it must match image {img.shape}")
    centred = np.where(valid, img - img[valid].mean(), 0.0)
    window = np.outer(np.hanning(img.shape[0]), np.hanning(img.shape[1]))
    power2d = np.abs(np.fft.fft2(centred * window)) ** 2
    fy = np.fft.fftfreq(img.shape[0])[:, None]
    fx = np.fft.fftfreq(img.shape[1])[None, :]
    radius = np.hypot(fy, fx)
    # Rings one frequency step wide (the coarser axis's step), from that step to Nyquist.
    step = 1.0 / min(img.shape)
    ring = np.rint(radius / step).astype(int)
    n_rings = int(0.5 / step)
    sums = np.bincount(ring.ravel(), power2d.ravel(), minlength=n_rings + 1)[1 : n_rings + 1]
    counts = np.bincount(ring.ravel(), minlength=n_rings + 1)[1 : n_rings + 1]
    freq = np.arange(1, n_rings + 1) * step
    power = sums / np.maximum(counts, 1)
    fit = (freq >= lo) & (freq <= hi) & (power > 0)
    if fit.sum() < 3:
        raise ValueError(f"fit_range={fit_range!r} holds fewer than 3 frequencies of a {img.shape} image")
    slope, intercept = np.polyfit(np.log10(freq[fit]), np.log10(power[fit]), 1)
    return Spectrum(freq, power, float(-slope), float(intercept), (lo, hi))


def band_shares(image: ArrayLike, elevation: ArrayLike, bands: Sequence[tuple[float, float]]) -> list[dict]:
    """For each elevation band (low, high) in degrees: its share of the image's pixels and of
    its variance (squared deviations from the mean of all pixels with an elevation).
    ``elevation`` gives each pixel's elevation (NaN where the image sees nothing).

    Parameters
    ----------
    image : array_like, 2-D
        The image.
    elevation : array_like, same shape as image
        Each pixel's elevation in degrees (NaN where the image sees nothing).
    bands : sequence of (float, float)
        Elevation bands (low, high) in degrees.

    Returns
    -------
    list of dict
        Per band: ``band_deg`` (its bounds), ``pixel_share`` and ``variance_share``.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import band_shares
    >>> image = np.vstack([np.full((2, 4), 200, np.uint8), np.full((2, 4), 50, np.uint8)])
    >>> elevation = np.repeat([[30.0], [-30.0]], 2, axis=0) * np.ones((4, 4))
    >>> [round(b['pixel_share'], 2) for b in band_shares(image, elevation, [(0, 90), (-90, 0)])]
    [0.5, 0.5]
    """
    img = np.asarray(image, dtype=np.float64)
    el = np.asarray(elevation, dtype=np.float64)
    if el.shape != img.shape:
        raise ValueError(f"elevation has shape {el.shape}; it must match image {img.shape}")
    seen = ~np.isnan(el)
    if not seen.any():
        raise ValueError("elevation is NaN everywhere: no pixel of the image sees anything")
    dev = (img - img[seen].mean()) ** 2
    total_px, total_var = seen.sum(), dev[seen].sum()
    out = []
    for lo, hi in bands:
        if not lo < hi:
            raise ValueError(f"bands: ({lo}, {hi}) must have low < high")
        inside = seen & (el >= lo) & (el < hi)
        out.append(
            {
                "band_deg": [float(lo), float(hi)],
                "pixel_share": float(inside.sum() / total_px),
                "variance_share": float(dev[inside].sum() / total_var) if total_var > 0 else 0.0,
            }
        )
    return out


def angular_structure(panorama: ArrayLike, lags_deg: ArrayLike) -> np.ndarray:
    """The angular structure function of an equirectangular panorama: for each azimuth lag,
    the mean squared difference between pixels that far apart on the same row (the panorama
    wraps round). Lags are rounded to whole columns.

    Parameters
    ----------
    panorama : array_like, (H, W)
        An equirectangular panorama.
    lags_deg : array_like
        Azimuth lags in degrees.

    Returns
    -------
    numpy.ndarray, float64
        The mean squared difference at each lag, one value per lag.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import angular_structure
    >>> panorama = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (16, 1))  # brighter eastwards
    >>> angular_structure(panorama, [0, 90, 180]).round(1).tolist()
    [0.0, 12553.6, 16738.1]
    """
    pano = np.asarray(panorama, dtype=np.float64)
    if pano.ndim != 2:
        raise ValueError(f"panorama must be 2-D; got shape {pano.shape}")
    width = pano.shape[1]
    out = []
    for lag in np.asarray(lags_deg, dtype=np.float64).reshape(-1):
        shift = int(round(lag / 360.0 * width))
        out.append(float(((np.roll(pano, -shift, axis=1) - pano) ** 2).mean()))
    return np.array(out)


def mean_and_contrast(image: ArrayLike, *, mask: ArrayLike | None = None) -> tuple[float, float]:
    """Mean gray level and RMS contrast (standard deviation over the mean) of the pixels in
    ``mask`` (all by default).

    Parameters
    ----------
    image : array_like
        A gray image.
    mask : array_like of bool, optional
        The pixels to measure (default: all).

    Returns
    -------
    mean : float
        The mean gray level.
    contrast : float
        The RMS contrast: standard deviation over the mean.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import mean_and_contrast
    >>> mean_and_contrast(np.array([[100, 200]], np.uint8))
    (150.0, 0.3333333333333333)
    """
    img = np.asarray(image, dtype=np.float64)
    valid = np.ones(img.shape, bool) if mask is None else np.asarray(mask, bool)
    values = img[valid]
    if values.size == 0:
        raise ValueError("mask selects no pixel")
    mean = float(values.mean())
    return mean, float(values.std() / mean) if mean > 0 else 0.0


def panorama_elevation(shape: tuple[int, ...], elevation_deg: Sequence[float]) -> np.ndarray:
    """Each pixel's elevation (degrees) in an equirectangular panorama of ``shape`` covering
    ``elevation_deg`` (rows top-down, centred on their elevations).

    Parameters
    ----------
    shape : tuple of int
        The panorama's shape (H, W, ...).
    elevation_deg : sequence of two floats
        The elevations (low, high) in degrees it covers.

    Returns
    -------
    numpy.ndarray, (H, W) float64
        Each pixel's elevation in degrees.

    Examples
    --------
    >>> from scenefam import panorama_elevation
    >>> panorama_elevation((4, 8), (-45.0, 45.0))[:, 0].tolist()
    [33.75, 11.25, -11.25, -33.75]
    """
    rows, cols = (_checks.integer("shape[0]", shape[0], minimum=1), _checks.integer("shape[1]", shape[1], minimum=1))
    lo, hi = (float(v) for v in elevation_deg)
    el = hi - (np.arange(rows) + 0.5) * (hi - lo) / rows
    return np.repeat(el[:, None], cols, axis=1)


def random_field(shape: tuple[int, ...], slope: float, *, seed: int = 0) -> np.ndarray:
    """A Gaussian random field whose power spectrum falls as 1 / f**slope (zero mean, unit
    variance): a test image of known spectrum."""
    rng = np.random.default_rng(seed)
    fy = np.fft.fftfreq(shape[0])[:, None]
    fx = np.fft.fftfreq(shape[1])[None, :]
    f = np.hypot(fy, fx)
    f[0, 0] = 1.0
    amplitude = f ** (-slope / 2.0)
    amplitude[0, 0] = 0.0
    phase = np.fft.fft2(rng.standard_normal(shape))
    field = np.real(np.fft.ifft2(phase * amplitude))
    return (field - field.mean()) / field.std()
