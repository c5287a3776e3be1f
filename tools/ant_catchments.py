"""Catchments in the manner of Ardin et al. 2016's Fig 4, on the ant routes of BoB's Seville ant
world ($SCENEFAM_ANTWORLD): at places along each route and at test points up to 25 cm to
either side of it, the heading each model recovers (its best turn over the whole circle, the
camera turning) against the route's heading there. Writes catchments.csv (one row a point and
model), catchments.json (per model and offset: the share within 45 degrees, the median error)
and catchments.png.

This is scenefam's sensor (an N x N polar view of a grayscale render), not the field's 36 x 10
view of the green channel; the sequence model is left out, its place in the route being the
agent's, not the point's.

Run: SCENEFAM_ANTWORLD=... .venv/bin/python tools/ant_catchments.py -o runs/ant_catchments \
    [--routes 3] [--every 2.0] [--resolution 20] [--invert] [--camera-height 0.05]
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import numpy as np

import scenefam
from scenefam.models import InfoMax, MushroomBody, PerfectMemory

OFFSETS_M = (0.0, 0.1, 0.2, 0.25)
WITHIN_DEG = 45.0  # Ardin et al.'s bar: a heading that still leads back to the route
MODELS = (PerfectMemory(), InfoMax(), MushroomBody())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--routes", type=int, default=3, help="the first ROUTES ant routes")
    parser.add_argument("--every", type=float, default=2.0, help="metres between test places along a route")
    parser.add_argument("--resolution", type=int, default=20)
    parser.add_argument("--interval", type=float, default=2.0, help="degrees between the turns searched")
    parser.add_argument("--invert", action="store_true", help="Ardin et al.'s inverting sensor")
    parser.add_argument("--camera-height", type=float, default=None, help="metres (default: the world's, 1 cm)")
    args = parser.parse_args()

    import worlds
    from sim.agents.live_run import RunConfig, route_poses
    from sim.agents.sources import standing_room
    from sim.experiments.antroutes import DATA, LEARN_EVERY_M, route_files
    from sim.io.files import write_csv, write_json
    from sim.io.routes import read_route
    from sim.plots import pyplot
    from sim.render.camera import PanoramaCamera
    from sim.render.live import LiveWorld

    if not os.environ.get(DATA):
        raise SystemExit(f"set {DATA} to BoB's antworld folder")
    out = Path(args.output)
    world = worlds.load_world("antworld")
    if args.camera_height is not None:
        world = world.replace(camera_height=args.camera_height)
    camera = PanoramaCamera(face_size=64, width=256, height=64)  # the ant-route study's camera
    sensor = scenefam.SensorConfig(resolution=args.resolution, levels=10, rotation_mode="sensor", invert=args.invert)
    angles = scenefam.angles_for_interval(args.interval)
    free = standing_room(world)
    rows = []
    with LiveWorld(world, camera=camera) as live:
        for path in route_files(os.environ[DATA])[: args.routes]:
            xy, headings = route_poses(world, read_route(path), RunConfig(learn_every_m=LEARN_EVERY_M))
            memory = scenefam.views_from_panoramas(
                np.stack([live.panorama(x, y, h) for (x, y), h in zip(xy, headings)]),
                sensor,
                elevation_deg=camera.elevation_deg,
            )
            learned = [model.learn(memory, geometry=sensor.geometry) for model in MODELS]
            step = max(1, int(round(args.every / LEARN_EVERY_M)))
            for k in range(step // 2, len(xy), step):
                for offset in sorted({d * side for d in OFFSETS_M for side in (-1, 1)}):
                    b = math.radians(headings[k] + 90.0)  # positive offsets to the right of the route
                    p = (float(xy[k, 0] + offset * math.sin(b)), float(xy[k, 1] + offset * math.cos(b)))
                    if not free(p):
                        continue
                    turned = scenefam.turned_views(
                        live.panorama(p[0], p[1], 0.0), sensor, angles, elevation_deg=camera.elevation_deg
                    )
                    for model, memory_of in zip(MODELS, learned):
                        _, bearing, _ = memory_of.evaluate_turned(turned, angles)
                        error = abs((bearing - headings[k] + 180.0) % 360.0 - 180.0)
                        rows.append((path.stem, k, round(offset, 3), model.name, round(bearing, 2), round(error, 2)))
    columns = ("route", "place", "offset_m", "model", "bearing_deg", "error_deg")
    write_csv(out / "catchments.csv", list(columns), rows)
    summary = {}
    for model in MODELS:
        summary[model.name] = {}
        for d in OFFSETS_M:
            errors = [r[5] for r in rows if r[3] == model.name and abs(abs(r[2]) - d) < 1e-9]
            summary[model.name][f"{d:g}"] = {
                "points": len(errors),
                "within_45_deg": round(float(np.mean(np.array(errors) <= WITHIN_DEG)), 3) if errors else None,
                "median_error_deg": round(float(np.median(errors)), 1) if errors else None,
            }
    record = {"sensor": sensor.to_dict(), "interval_deg": args.interval, "camera_height_m": world.camera_height}
    write_json(out / "catchments.json", {**record, "models": summary})
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for model in MODELS:
        shares = [summary[model.name][f"{d:g}"]["within_45_deg"] for d in OFFSETS_M]
        ax.plot([100 * d for d in OFFSETS_M], shares, marker="o", label=model.name)
    ax.axhline(0.8, color="0.6", lw=0.8, ls="--")
    ax.set(xlabel="distance off the route (cm)", ylabel=f"share within {WITHIN_DEG:g} deg of the route", ylim=(0, 1.02))
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "catchments.png", dpi=120)
    for name, by in summary.items():
        print(name, "  ".join(f"{d} m: {v['within_45_deg']} ({v['points']})" for d, v in by.items()))


if __name__ == "__main__":
    main()
