"""Diagnostics behind the README's RIDF paragraph: on a lab survey file, RIDF p50 at 10/20/40/80 px
three ways: the paper's rotation of the pixelated view (all pixels), the same without the pixels
that some rotation sources from outside the circle, and the full panorama turned before the sensor.

Run: .venv/bin/python tools/ridf_diagnostics.py LANDSCAPE.h5 [--lens bloggie]
"""

from __future__ import annotations

import argparse

import numpy as np

import scenefam
from scenefam.catchment import p50
from scenefam.rotation import rotation_indices
from sim.experiments import SurveyViews

RESOLUTIONS = (10, 20, 40, 80)
SENSOR_ANGLES = np.concatenate([np.arange(0, 41), np.arange(45, 181, 5)])  # 1 degree where p50 lies


def _folded_mean(raw: np.ndarray, n_angles: int) -> np.ndarray:
    norm = raw / raw.max()
    half = n_angles // 2
    return np.concatenate([norm[:, : half + 1], norm[:, (n_angles - np.arange(half + 1)) % n_angles]]).mean(0)


def paper_mode(views: np.ndarray, n: int, *, keep_edge: bool) -> float:
    """RIDF p50 turning the pixelated views (nearest neighbour), optionally leaving out every
    pixel that some rotation sources from outside the circle."""
    angles = np.arange(360.0)
    idx = rotation_indices((n, n), angles, geometry="polar")
    flat = views.reshape(len(views), -1).astype(np.int32)
    rotated = np.concatenate([flat, np.zeros((len(flat), 1), np.int32)], axis=1)[:, idx]
    diff = np.abs(rotated - flat[:, None, :])
    if not keep_edge:
        diff = diff[:, :, scenefam.sensor.circular_mask(n).ravel() & (idx != n * n).all(axis=0)]
    return p50(np.arange(181.0), _folded_mean(diff.sum(-1).astype(float), 360))


def sensor_mode(panoramas: np.ndarray, config: scenefam.SensorConfig, elevation_deg) -> float:
    """RIDF p50 turning each full panorama before the sensor (what a turning agent sees)."""
    curves = []
    for pano in panoramas:
        base = scenefam.view_from_panorama(pano, config, elevation_deg=elevation_deg).astype(int)
        for sign in (1, -1):
            turned = scenefam.turned_views(
                pano, config, sign * SENSOR_ANGLES, elevation_deg=elevation_deg, reimage=True
            )
            curves.append(np.abs(turned.astype(int) - base[None]).sum(axis=(1, 2)))
    raw = np.asarray(curves, float)
    mean = (raw / raw.max()).mean(0)
    return p50(np.arange(181.0), np.interp(np.arange(181.0), SENSOR_ANGLES, mean))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("landscape", help="a lab survey file (e.g. the scenes experiment's lab-dressing-*.h5)")
    parser.add_argument("--lens", default="bloggie", choices=tuple(scenefam.LENSES))
    parser.add_argument("--every", type=int, default=3, help="paper mode: every this many nodes")
    parser.add_argument("--sensor-every", type=int, default=30, help="sensor mode: every this many nodes")
    args = parser.parse_args()
    lab = SurveyViews.load(args.landscape)
    print(f"{args.landscape}, lens {args.lens}: RIDF p50 (degrees) at {', '.join(map(str, RESOLUTIONS))} px")
    rows = {"paper mode, all pixels": [], "paper mode, edge pixels left out": [], "sensor mode": []}
    for n in RESOLUTIONS:
        config = scenefam.SensorConfig(resolution=n, levels=10, geometry="polar", lens=args.lens)
        views = scenefam.views_from_panoramas(lab.panoramas[:: args.every], config, elevation_deg=lab.elevation_deg)
        rows["paper mode, all pixels"].append(paper_mode(views, n, keep_edge=True))
        rows["paper mode, edge pixels left out"].append(paper_mode(views, n, keep_edge=False))
        rows["sensor mode"].append(sensor_mode(lab.panoramas[:: args.sensor_every], config, lab.elevation_deg))
    for name, values in rows.items():
        print(f"  {name:34s} {' / '.join(f'{v:.2f}' for v in values)}  (80/10: {values[-1] / values[0]:.2f})")


if __name__ == "__main__":
    main()
