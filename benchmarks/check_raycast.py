"""The rendered ant world against panoramas computed without OpenGL (``sim.render.raycast``):
per pose, the mean absolute difference in gray levels, the worst pixel, and the share of pixels
more than 10 levels apart (edges, where a face's bilinear resampling blends two surfaces).

Run: SCENEFAM_ANTWORLD=/path/to/antworld .venv/bin/python benchmarks/check_raycast.py [--poses 8]
"""

from __future__ import annotations

import argparse
import os
import statistics

import numpy as np

import worlds
from sim.io.routes import read_route
from sim.render import make_renderer
from sim.render.camera import PanoramaCamera
from sim.render.raycast import raycast_panorama


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=8, help="places along ant1_route1")
    parser.add_argument("--width", type=int, default=360)
    parser.add_argument("--height", type=int, default=90)
    parser.add_argument("--face", type=int, default=256, help="cube face size of the render")
    args = parser.parse_args()
    world = worlds.load_world("antworld")
    route = read_route(os.path.join(os.environ["SCENEFAM_ANTWORLD"], "ant1_route1.bin"))
    xy, headings = route.poses(every_m=route.length_m / (args.poses - 1))
    camera = PanoramaCamera(face_size=args.face, width=args.width, height=args.height)
    means, worsts, edges = [], [], []
    with make_renderer(world, camera=camera) as renderer:
        for (x, y), h in zip(xy, headings):
            ours = renderer.panorama(x, y, h).astype(int)
            ref = raycast_panorama(world, x, y, h, width=args.width, height=args.height).astype(int)
            diff = np.abs(ours - ref)
            means.append(diff.mean())
            worsts.append(diff.max())
            edges.append((diff > 10).mean())
            print(
                f"({x:.2f}, {y:.2f}) heading {h:5.1f}: mean {diff.mean():.2f} levels, worst {diff.max()}, "
                f"{100 * edges[-1]:.2f}% of pixels > 10 levels apart"
            )
    print(
        f"{len(means)} poses, {args.width} x {args.height}, faces {args.face} px: mean |difference| "
        f"median {statistics.median(means):.2f} (max {max(means):.2f}) gray levels, worst pixel {max(worsts)}, "
        f"pixels > 10 levels apart median {100 * statistics.median(edges):.2f}%"
    )


if __name__ == "__main__":
    main()
