"""Survey benchmark: panoramas per second per process for the unmerged scene (one primitive
per part, every geom drawn on every face), the merged one lit by GL's lamps as before (a few
meshes, geoms outside each face culled), the same with the palettes sampled nearest, and the
default, its lamps baked into the meshes (``sim.render.baked_light``), on lab_corridor and on the
densest built-in world (when that is another); then a bare MuJoCo loop over the same faces, the
Seville ant world against a bare loop over the same mesh (where its data is), the baked render
against the lit one on every built-in world, scaling from 1 to 2 worker processes, and the wall
time of the full 2816-node lab_corridor survey.

Run: .venv/bin/python benchmarks/bench_survey.py [--nodes 120] [--skip-full] [--gl osmesa]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ["LP_NUM_THREADS"] = "0"  # as in every survey worker: rasterise in the calling thread

import numpy as np  # noqa: E402

import worlds  # noqa: E402
from sim.render.camera import PanoramaCamera  # noqa: E402
from sim.render.mujoco_renderer import MujocoRenderer  # noqa: E402
from sim.render.survey import survey, survey_nodes  # noqa: E402


def poses_of(world, count: int, *, runs: int = 4) -> np.ndarray:
    """``count`` survey nodes (or trajectory frames) in ``runs`` runs of consecutive nodes spread
    over the world, as survey workers render them (the rig's track moves once a transect), at
    their headings, with where the survey rig stands (NaN: none): (x, y, z, heading, rig x, rig y)."""
    if world.survey is not None:
        nodes = survey_nodes(world)
    else:
        from sim.render.survey import trajectory_nodes

        path = world.trajectories[0]
        nodes = trajectory_nodes(path.waypoints, camera_height=world.camera_height)
    no_rig = np.full(len(nodes["x"]), np.nan)
    poses = np.column_stack(
        [nodes[k] for k in ("x", "y", "z", "heading")] + [nodes.get(k, no_rig) for k in ("rig_x", "rig_y")]
    )
    length = count // runs
    starts = np.linspace(0, len(poses) - length, runs).astype(int)
    picked = np.concatenate([np.arange(a, a + length) for a in starts] + [np.arange(count - runs * length)])
    return poses[picked]


def timed(renderer: MujocoRenderer, poses) -> float:
    start = time.perf_counter()
    for x, y, z, h, rx, ry in poses:
        renderer.panorama(x, y, h, z, rig=None if np.isnan(rx) else (rx, ry))
    return time.perf_counter() - start


def compare(world, camera, gl: str, count: int, repeats: int) -> dict[str, float]:
    """Panoramas/s of each form, measured interleaved so drift hits all alike."""
    poses = poses_of(world, count)
    forms = {
        "unmerged": dict(merge=False, cull=False, light="lamps", nearest_palettes=False),
        "merged, lit (before)": dict(light="lamps", nearest_palettes=False),
        "merged, lit, nearest": dict(light="lamps"),
        "merged, baked (default)": dict(),
    }
    renderers = {name: MujocoRenderer(world, camera, gl=gl, **kw) for name, kw in forms.items()}
    try:
        for r in renderers.values():
            timed(r, poses[:5])
        times = {name: [] for name in forms}
        for _ in range(repeats):
            for name, r in renderers.items():
                times[name].append(timed(r, poses))
        geoms = {name: r.model.ngeom for name, r in renderers.items()}
    finally:
        for r in renderers.values():
            r.close()
    rates = {name: count / statistics.median(t) for name, t in times.items()}
    for name, rate in rates.items():
        print(f"  {name:24s} {rate:7.1f} panoramas/s  ({geoms[name]} geoms)")
    print(f"  merged lit / unmerged: {rates['merged, lit (before)'] / rates['unmerged']:.2f}x")
    print(f"  baked / merged lit (before): {rates['merged, baked (default)'] / rates['merged, lit (before)']:.2f}x")
    return rates


def agreement(camera, gl: str, count: int) -> None:
    """The baked render against the lit one (as before) on every built-in world: the mean
    absolute difference over ``count`` nodes and the worst pixel, in gray levels."""
    print(f"baked against lit (before), {count} nodes a world:")
    for name in worlds.builtin_names():
        try:
            world = worlds.load_world(name)
        except worlds.WorldSpecError as exc:  # a world on third-party data that is not here
            print(f"  {name:16s} skipped ({exc})")
            continue
        poses = poses_of(world, count)
        with (
            MujocoRenderer(world, camera, gl=gl, light="lamps", nearest_palettes=False) as lit,
            MujocoRenderer(world, camera, gl=gl) as new,
        ):
            diff = []
            for x, y, z, h, rx, ry in poses:
                rig = None if np.isnan(rx) else (rx, ry)
                diff.append(np.abs(lit.panorama(x, y, h, z, rig=rig).astype(int) - new.panorama(x, y, h, z, rig=rig)))
            how = new.light
        print(f"  {name:16s} {how:6s} mean |difference| {np.mean(diff):.4f}, worst pixel {max(d.max() for d in diff)}")


def bare_loop(renderer: MujocoRenderer, poses) -> float:
    """MuJoCo alone, through mujoco.Renderer: place the camera, update the scene, render and
    read each face (no culling, no resampling)."""
    import mujoco

    cam = renderer._cam.fixedcamid
    with mujoco.Renderer(renderer.model, renderer.camera.face_rows, renderer.camera.face_size) as bare:
        out = np.empty((renderer.camera.face_rows, renderer.camera.face_size, 3), np.uint8)
        start = time.perf_counter()
        for x, y, z, h, *_ in poses:
            for forward, right, up in renderer.camera.face_axes(h):
                renderer.data.cam_xpos[cam] = (x, y, z)
                renderer.data.cam_xmat[cam] = np.column_stack([right, up, -forward]).reshape(-1)
                bare.update_scene(renderer.data, camera=cam)
                bare.render(out=out)
        return time.perf_counter() - start


def antworld(camera, args) -> None:
    """The Seville ant world (BoB's mesh, read from $SCENEFAM_ANTWORLD): our pipeline beside a
    bare MuJoCo loop over the same model, at the survey's nodes."""
    if not os.environ.get("SCENEFAM_ANTWORLD"):
        print("antworld: skipped (set SCENEFAM_ANTWORLD to BoB's antworld folder)")
        return
    ant = worlds.load_world("antworld")
    with MujocoRenderer(ant, camera, gl=args.gl) as renderer:
        poses = poses_of(ant, args.nodes)
        timed(renderer, poses[:5])
        bare = statistics.median(bare_loop(renderer, poses) for _ in range(3))
        ours = statistics.median(timed(renderer, poses) for _ in range(3))
        geoms = renderer.model.ngeom
    print(
        f"antworld (5,000 triangles in {geoms} geoms): bare mujoco.Renderer loop {args.nodes / bare:.1f} panoramas/s, "
        f"our pipeline {args.nodes / ours:.1f}/s ({bare / ours:.2f}x)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=120, help="poses per measurement")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--gl", default="osmesa")
    parser.add_argument("--skip-full", action="store_true", help="skip the survey runs")
    parser.add_argument("--agreement-nodes", type=int, default=20, help="nodes a world for the agreement check")
    args = parser.parse_args()

    camera = PanoramaCamera()
    print(
        f"camera {camera.to_dict()} ({len(camera.faces)} faces of {camera.face_size}x{camera.face_rows}), "
        f"gl {args.gl}, LP_NUM_THREADS=0, {args.nodes} poses, median of {args.repeats}"
    )
    world = worlds.load_world("lab_corridor")
    print(f"lab_corridor ({len(worlds.world_parts(world))} parts):")
    compare(world, camera, args.gl, args.nodes, args.repeats)
    parts = {}
    for name in worlds.builtin_names():
        try:
            parts[name] = len(worlds.world_parts(worlds.load_world(name)))
        except worlds.WorldSpecError:  # a world on third-party data that is not here
            continue
    densest = max(parts, key=parts.get)
    if parts[densest] > parts["lab_corridor"]:
        print(f"densest built-in, {densest} ({parts[densest]} parts):")
        compare(worlds.load_world(densest), camera, args.gl, args.nodes, args.repeats)
    else:
        others = [f"{n} {k}" for n, k in sorted(parts.items(), key=lambda x: -x[1]) if n != "lab_corridor"]
        print(f"lab_corridor is the densest built-in ({parts['lab_corridor']} parts; next: {', '.join(others[:3])})")

    with MujocoRenderer(world, camera, gl=args.gl) as renderer:
        poses = poses_of(world, args.nodes)
        bare = statistics.median(bare_loop(renderer, poses) for _ in range(3))
        ours = statistics.median(timed(renderer, poses) for _ in range(3))
    print(
        f"merged lab_corridor: bare mujoco.Renderer loop {args.nodes / bare:.1f} panoramas/s, "
        f"our pipeline {args.nodes / ours:.1f}/s ({bare / ours:.2f}x)"
    )
    antworld(camera, args)
    agreement(camera, args.gl, args.agreement_nodes)
    if args.skip_full:
        return
    with tempfile.TemporaryDirectory() as tmp:
        times = {}
        for workers in (1, 2):
            start = time.perf_counter()
            survey(
                world,
                Path(tmp) / f"w{workers}.h5",
                regions=["lab"],
                camera=camera,
                gl=args.gl,
                workers=workers,
                progress=False,
            )
            times[workers] = time.perf_counter() - start
            print(
                f"survey lab (1800 nodes), {workers} worker(s): {times[workers]:.1f} s "
                f"({1800 / times[workers]:.1f} panoramas/s, start-up and file included)"
            )
        print(f"scaling 1 -> 2 workers: {times[1] / times[2]:.2f}x")
        start = time.perf_counter()
        survey(world, Path(tmp) / "full.h5", camera=camera, gl=args.gl, workers=2, progress=False)
        full = time.perf_counter() - start
        size = (Path(tmp) / "full.h5").stat().st_size / 2**20
        print(f"full lab_corridor survey (2816 nodes, 2 workers): {full:.1f} s, file {size:.0f} MiB")


if __name__ == "__main__":
    main()
