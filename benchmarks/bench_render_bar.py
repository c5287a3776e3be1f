"""The render bar: our survey's panoramas per second per process against a bare MuJoCo room's in
the same run, the room six shadowless boxes drawn through mujoco.Renderer at our faces' size and
poses (the most a process can render here), our pipeline the default renderer on lab_corridor.

Run: .venv/bin/python benchmarks/bench_render_bar.py [--nodes 60] [--repeats 3]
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
from sim.render.survey import survey  # noqa: E402

ROOM = """<mujoco><visual><global offwidth="1024" offheight="1024"/></visual><worldbody>
<light pos="3.6 3.4 2.5" dir="0 0 -1" castshadow="false"/>
<geom type="box" size="3.6 3.5 0.05" pos="3.6 3.4 -0.05" rgba=".6 .6 .6 1"/>
<geom type="box" size="3.6 0.05 1.5" pos="3.6 -0.05 1.5" rgba=".8 .7 .6 1"/>
<geom type="box" size="3.6 0.05 1.5" pos="3.6 6.95 1.5" rgba=".7 .8 .6 1"/>
<geom type="box" size="0.05 3.5 1.5" pos="-0.05 3.4 1.5" rgba=".6 .7 .8 1"/>
<geom type="box" size="0.05 3.5 1.5" pos="7.25 3.4 1.5" rgba=".8 .6 .7 1"/>
<geom type="box" size="3.6 3.5 0.05" pos="3.6 3.4 3.05" rgba=".9 .9 .9 1"/>
<camera name="eye" pos="3 3 1.2" fovy="{fovy}"/></worldbody></mujoco>"""


def bare_room(camera: PanoramaCamera, poses) -> float:
    """Seconds for the room's faces at ``poses``: place the camera, update, render, read back."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(ROOM.format(fovy=camera.face_fovy_deg))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    with mujoco.Renderer(model, camera.face_rows, camera.face_size) as renderer:
        out = np.empty((camera.face_rows, camera.face_size, 3), np.uint8)
        start = time.perf_counter()
        for x, y, z, heading, *_ in poses:
            for forward, right, up in camera.face_axes(heading):
                data.cam_xpos[0] = (x, y, z)
                data.cam_xmat[0] = np.column_stack([right, up, -forward]).reshape(-1)
                renderer.update_scene(data, camera=0)
                renderer.render(out=out)
        return time.perf_counter() - start


def main() -> None:
    from bench_survey import poses_of, timed

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=60, help="poses per measurement")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--gl", default="osmesa")
    args = parser.parse_args()
    camera = PanoramaCamera()
    world = worlds.load_world("lab_corridor")
    poses = poses_of(world, args.nodes)
    times: dict[str, list[float]] = {"room": [], "ours": []}
    with MujocoRenderer(world, camera, gl=args.gl) as ours:
        timed(ours, poses[:5])
        for _ in range(args.repeats):  # interleaved, so drift hits both alike
            times["room"].append(bare_room(camera, poses))
            times["ours"].append(timed(ours, poses))
    room, us = (args.nodes / statistics.median(times[k]) for k in ("room", "ours"))
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        survey(world, Path(tmp) / "lab.h5", regions=["lab"], camera=camera, gl=args.gl, workers=2, progress=False)
        per_process = 1800 / (time.perf_counter() - start) / 2
    print(
        f"camera {camera.to_dict()}, {len(camera.faces)} faces of {camera.face_size}x{camera.face_rows}, gl {args.gl}"
    )
    print(f"bare MuJoCo room: {room:.1f} panoramas/s (median of {args.repeats} x {args.nodes} poses)")
    print(f"our renderer on lab_corridor: {us:.1f} panoramas/s, {us / room:.3f} of the room's")
    print(
        f"our survey of the lab (1800 nodes, 2 workers, files written): {per_process:.1f} panoramas/s a process, "
        f"{per_process / room:.3f} of the room's"
    )


if __name__ == "__main__":
    main()
