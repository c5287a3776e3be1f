"""The run back of a both-directions trajectory (Fig 12's corridor videos): each pose facing
exactly back made from its pair's faces reordered, beside rendering every pose, in one process
on the same poses; prints both, their ratio and whether the panoramas are the same bytes.

.venv/bin/python benchmarks/bench_half_turns.py [--world glc_f2] [--frames 120] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import worlds
from sim.render import make_renderer
from sim.render.camera import PanoramaCamera
from sim.render.jobs import render_order
from sim.render.survey import trajectory_nodes
from sim.render.workers import _panoramas


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="glc_f2")
    parser.add_argument("--frames", type=int, default=120, help="frames each way")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--gl", default="osmesa")
    args = parser.parse_args()
    world = worlds.load_world(args.world)
    path = world.trajectories[0].waypoints
    length = float(np.hypot(*np.diff(np.asarray(path, float), axis=0).T).sum())
    nodes = trajectory_nodes(
        path, camera_height=world.camera_height, speed=length / (args.frames - 1), fps=1.0, both_directions=True
    )
    none = np.full(len(nodes["x"]), np.nan)
    poses = np.column_stack([nodes["x"], nodes["y"], nodes["z"], nodes["heading"], none, none]).astype(np.float64)
    paired = poses[render_order(poses)]
    with make_renderer(world, "mujoco", camera=PanoramaCamera(), gl=args.gl) as renderer:
        renderer.faces(*poses[0, :2], poses[0, 3])  # the first render sets up GL: not timed
        reuse, every = [], []
        for _ in range(args.repeats):
            start = time.perf_counter()
            made = np.stack(list(_panoramas(renderer, paired)))
            reuse.append(time.perf_counter() - start)
            start = time.perf_counter()
            direct = np.stack(
                [renderer.panorama(x, y, h, z) for x, y, z, h, _, _ in paired]  # every pose rendered
            )
            every.append(time.perf_counter() - start)
    differ = int((made != direct).sum())
    t_reuse, t_every = statistics.median(reuse), statistics.median(every)
    print(f"{args.world}: {len(poses)} poses ({len(poses) // 2} each way), camera {PanoramaCamera()}")
    print(f"half turns reused  {t_reuse:7.2f} s  {len(poses) / t_reuse:7.1f} panoramas/s")
    print(f"every pose         {t_every:7.2f} s  {len(poses) / t_every:7.1f} panoramas/s")
    print(f"ratio              {t_every / t_reuse:7.2f}x; pixels that differ: {differ} of {direct.size:,}")


if __name__ == "__main__":
    main()
