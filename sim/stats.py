"""`scenefam survey-file stats`: image statistics of a survey file's panoramas and of its sensor
views, with a PNG of the spectra, so that a rendered room can be set beside a real camera
database imported with `import-bob`."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import scenefam
from sim.io.files import atomic_path

LAGS_DEG = (1, 2, 5, 10, 20, 45, 90, 180)


def _summary(values) -> dict:
    arr = np.asarray(values, dtype=np.float64)
    return {"median": float(np.median(arr)), "p10": float(np.percentile(arr, 10)), "p90": float(np.percentile(arr, 90))}


def _bands(lo: float, hi: float, step: float = 15.0) -> list[tuple[float, float]]:
    edges = list(np.arange(lo, hi, step)) + [hi]
    return [(float(a), float(b)) for a, b in zip(edges, edges[1:]) if b - a > 1e-9]


def survey_stats(
    land, *, config: scenefam.SensorConfig, sample: int = 200, fit_range: tuple[float, float] = (0.02, 0.25)
) -> dict:
    """Statistics over ``sample`` panoramas spread evenly through an open survey file, and
    over their sensor views made with ``config``."""
    band = land.elevation_deg
    if isinstance(sample, bool) or not isinstance(sample, (int, np.integer)) or sample < 1:
        raise ValueError(f"sample={sample!r} must be a whole number of panoramas >= 1")
    if not len(land):
        raise ValueError(f"{land.path} holds no panoramas to take statistics of")
    pick = np.unique(np.linspace(0, len(land) - 1, min(sample, len(land))).astype(int))
    panoramas = land.panoramas[()][pick] if len(land) <= 4 * sample else np.stack([land.panoramas[i] for i in pick])
    pano_el = scenefam.panorama_elevation(panoramas.shape[1:], band)
    lens_band = config.lens.band(band)
    views = scenefam.views_from_panoramas(panoramas, config, elevation_deg=band)
    n = config.resolution
    if config.geometry == "polar":
        view_el = scenefam.polar_elevation(n, config.lens, band)
        mask = scenefam.circular_mask(n)
    else:
        view_el = scenefam.panorama_elevation((n, n), lens_band)
        mask = np.ones((n, n), bool)
    out = {
        "file": str(land.path),
        "panoramas": int(len(pick)),
        "elevation_deg": list(band),
        "sensor": config.to_dict(),
        "fit_range_cycles_per_pixel": list(fit_range),
    }
    spectra = {}
    for name, images, elevation, image_mask in (("panorama", panoramas, pano_el, None), ("view", views, view_el, mask)):
        view_fit = fit_range if name == "panorama" else (max(fit_range[0], 2.0 / n), min(0.5, fit_range[1] * 2))
        specs = [scenefam.power_spectrum(im, fit_range=view_fit, mask=image_mask) for im in images]
        spectra[name] = (specs[0].frequency, np.median([s.power for s in specs], axis=0), view_fit)
        shares = [
            scenefam.band_shares(im, elevation, _bands(*(band if name == "panorama" else lens_band))) for im in images
        ]
        means = [scenefam.mean_and_contrast(im, mask=image_mask) for im in images]
        if name == "panorama":
            structure = np.median([scenefam.angular_structure(im, LAGS_DEG) for im in images], axis=0)
        else:
            structure = np.median(
                [
                    [
                        float(
                            (
                                (scenefam.rotate(v, float(lag), geometry=config.geometry).astype(float) - v)[mask] ** 2
                            ).mean()
                        )
                        for lag in LAGS_DEG
                    ]
                    for v in images
                ],
                axis=0,
            )
        out[name] = {
            "spectrum_slope": _summary([s.slope for s in specs]),
            "fit_range": list(view_fit),
            "bands": [
                {
                    "band_deg": b["band_deg"],
                    "pixel_share": float(np.median([s[k]["pixel_share"] for s in shares])),
                    "variance_share": float(np.median([s[k]["variance_share"] for s in shares])),
                }
                for k, b in enumerate(shares[0])
            ],
            "angular_structure": {str(lag): float(v) for lag, v in zip(LAGS_DEG, structure)},
            "mean": _summary([m for m, _ in means]),
            "rms_contrast": _summary([c for _, c in means]),
        }
    out["_spectra"] = spectra
    return out


def write_stats(stats: dict, *, json_path: Path | None, png_path: Path | None) -> None:
    spectra = stats.pop("_spectra")
    if json_path is not None:
        with atomic_path(json_path) as tmp:
            Path(tmp).write_text(json.dumps(stats, indent=2) + "\n")
    if png_path is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(10, 4))
        for ax, (name, (freq, power, fit)) in zip(axes, spectra.items()):
            ax.loglog(freq, power, label="median spectrum")
            slope = stats[name]["spectrum_slope"]["median"]
            inside = (freq >= fit[0]) & (freq <= fit[1])
            ref = power[inside][0] * (freq[inside] / freq[inside][0]) ** (-slope)
            ax.loglog(freq[inside], ref, "--", label=f"slope {slope:.2f}")
            ax.set(title=f"{name}s", xlabel="cycles / pixel", ylabel="power")
            ax.legend(fontsize=8)
        fig.tight_layout()
        with atomic_path(png_path) as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        plt.close(fig)


def format_stats(stats: dict) -> list[str]:
    lines = [f"{stats['file']}: {stats['panoramas']} panoramas over elevations {stats['elevation_deg']}"]
    for name in ("panorama", "view"):
        s = stats[name]
        lines.append(
            f"{name}s: spectrum slope {s['spectrum_slope']['median']:.2f} "
            f"(p10 {s['spectrum_slope']['p10']:.2f}, p90 {s['spectrum_slope']['p90']:.2f}) over "
            f"{s['fit_range'][0]:.3g}-{s['fit_range'][1]:.3g} cycles/pixel; mean {s['mean']['median']:.1f}, "
            f"RMS contrast {s['rms_contrast']['median']:.2f}"
        )
        for b in s["bands"]:
            lines.append(
                f"  elevation {b['band_deg'][0]:+6.1f}..{b['band_deg'][1]:+6.1f}: "
                f"{100 * b['pixel_share']:5.1f}% of pixels, {100 * b['variance_share']:5.1f}% of variance"
            )
        lines.append(
            "  structure function (mean squared difference) at "
            + ", ".join(f"{lag} deg {v:.0f}" for lag, v in s["angular_structure"].items())
        )
    return lines
