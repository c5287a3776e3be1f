"""Survey benchmark: our panorama pipeline beside a bare MuJoCo render loop of the same cube
faces (same process, same nodes), scaling from 1 to 2 worker processes, and the wall time of
the full 2816-node lab_corridor survey.

Run: .venv/bin/python benchmarks/bench_survey.py [--nodes 240] [--skip-full]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ["LP_NUM_THREADS"] = "1"  # as in every survey worker: one core per process

import numpy as np  # noqa: E402

import worlds  # noqa: E402
from sim.camera import PanoramaCamera  # noqa: E402
from sim.render import MujocoRenderer  # noqa: E402
from sim.survey import survey, survey_nodes  # noqa: E402


def bare_loop(renderer: MujocoRenderer, poses) -> float:
    """MuJoCo alone: place the camera, update the scene, render each face into one buffer."""
    out = np.empty((renderer.camera.face_size, renderer.camera.face_size, 3), np.uint8)
    start = time.perf_counter()
    for x, y, z, h in poses:
        for forward, right, up in renderer.camera.face_axes(h):
            renderer.data.cam_xpos[renderer._cam] = (x, y, z)
            renderer.data.cam_xmat[renderer._cam] = np.column_stack([right, up, -forward]).reshape(-1)
            renderer._renderer.update_scene(renderer.data, camera=renderer._cam)
            renderer._renderer.render(out=out)
    return time.perf_counter() - start


def pipeline_loop(renderer: MujocoRenderer, poses) -> float:
    start = time.perf_counter()
    for x, y, z, h in poses:
        renderer.panorama(x, y, h, z)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=240, help="nodes for the in-process and scaling runs")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--gl", default="osmesa")
    parser.add_argument("--skip-full", action="store_true", help="skip the full lab_corridor survey")
    args = parser.parse_args()

    world = worlds.load_world("lab_corridor")
    camera = PanoramaCamera()
    nodes = survey_nodes(world)
    pick = np.linspace(0, len(nodes["x"]) - 1, args.nodes).astype(int)
    poses = np.column_stack([nodes["x"], nodes["y"], nodes["z"], nodes["heading"]])[pick]
    print(f"world lab_corridor ({len(worlds.world_parts(world))} parts), camera {camera.to_dict()}, gl {args.gl}, "
          f"LP_NUM_THREADS=1, {args.nodes} nodes")
    with MujocoRenderer(world, camera, gl=args.gl) as renderer:
        pipeline_loop(renderer, poses[:10])
        bare, ours = [], []
        for _ in range(args.repeats):  # interleaved, so drift hits both alike
            bare.append(bare_loop(renderer, poses))
            ours.append(pipeline_loop(renderer, poses))
    tb, to = statistics.median(bare), statistics.median(ours)
    print(f"bare MuJoCo faces   {args.nodes / tb:7.1f} panoramas/s  ({tb:.2f} s)")
    print(f"our pipeline        {args.nodes / to:7.1f} panoramas/s  ({to:.2f} s)   overhead {100 * (to / tb - 1):+.1f}%")

    subset = world.replace(survey=world.survey)
    with tempfile.TemporaryDirectory() as tmp:
        times = {}
        regions = ["lab"]
        n_lab = 1800
        for workers in (1, 2):
            start = time.perf_counter()
            survey(subset, Path(tmp) / f"w{workers}.h5", regions=regions, camera=camera, gl=args.gl, workers=workers,
                   progress=False)
            times[workers] = time.perf_counter() - start
            print(f"survey lab (1800 nodes), {workers} worker(s): {times[workers]:.1f} s "
                  f"({n_lab / times[workers]:.1f} panoramas/s, start-up and file included)")
        print(f"scaling 1 -> 2 workers: {times[1] / times[2]:.2f}x")
        if not args.skip_full:
            start = time.perf_counter()
            survey(world, Path(tmp) / "full.h5", camera=camera, gl=args.gl, workers=2, progress=False)
            full = time.perf_counter() - start
            size = (Path(tmp) / "full.h5").stat().st_size / 2**20
            print(f"full lab_corridor survey (2816 nodes, 2 workers): {full:.1f} s, file {size:.0f} MiB")


if __name__ == "__main__":
    main()
