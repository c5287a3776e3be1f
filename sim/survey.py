"""Rendering many poses into a landscape file: grid surveys and free trajectories.

Work is split into chunks rendered by worker processes (each owns one renderer and one GL
context, single-threaded rasteriser, so parallelism is by process). Every finished chunk is
saved atomically in ``FILE.partial/``; a run that is killed and started again renders only the
missing chunks, and the final file is byte-identical to an uninterrupted run.
"""

from __future__ import annotations

import atexit
import hashlib
import json
import multiprocessing
import os
import shutil
import sys
from pathlib import Path

import numpy as np

from sim.camera import PanoramaCamera
from sim.landscape import COLUMNS, write_landscape
from worlds.check import survey_lattice
from worlds.spec import World

CHUNK = 16
_worker = {}


def _init_worker(world: World, camera: PanoramaCamera, gl: str, backend: str, partial: str) -> None:
    os.environ["LP_NUM_THREADS"] = "0"  # rasterise in the calling thread: one core per worker, no hand-off
    try:
        from sim.render import make_renderer

        _worker["renderer"] = make_renderer(world, backend=backend, camera=camera, gl=gl)
    except Exception as exc:  # a failing initializer makes Pool respawn workers forever: report it instead
        _worker["error"] = f"{type(exc).__name__}: {exc}"
        return
    _worker["partial"] = Path(partial)
    atexit.register(_worker["renderer"].close)  # free the GL context before the interpreter tears down


def _render_chunk(task) -> int:
    if "error" in _worker:
        raise RuntimeError(f"a render worker could not start: {_worker['error']}")
    index, poses = task
    renderer = _worker["renderer"]
    out = np.stack([renderer.panorama(x, y, h, z) for x, y, z, h in poses])
    target = _worker["partial"] / f"chunk_{index:06d}.npy"
    tmp = target.with_suffix(".tmp.npy")
    np.save(tmp, out)
    os.replace(tmp, target)
    return index


def _versions() -> dict:
    import h5py
    import mujoco

    import scenefam

    return {"python": sys.version.split()[0], "numpy": np.__version__, "mujoco": mujoco.__version__,
            "h5py": h5py.__version__, "scenefam": scenefam.__version__}


def render_poses(world: World, nodes: dict, out_path, *, kind: str, camera: PanoramaCamera = PanoramaCamera(),
                 gl: str = "auto", backend: str = "mujoco", workers: int | None = None, progress: bool = True,
                 extra_metadata: dict | None = None) -> Path:
    """Render the panorama of every row of ``nodes`` (columns of COLUMNS) into ``out_path``."""
    from tqdm import tqdm

    from sim.gl import GL_BACKENDS

    out_path = Path(out_path)
    if gl not in ("auto", *GL_BACKENDS):
        raise ValueError(f"gl={gl!r} is not a GL backend; valid names: auto, {', '.join(GL_BACKENDS)}")
    workers = os.cpu_count() or 1 if workers is None else workers
    if workers < 1:
        raise ValueError(f"workers={workers} must be at least 1")
    poses = np.column_stack([nodes["x"], nodes["y"], nodes["z"], nodes["heading"]]).astype(np.float64)
    chunks = [(i, poses[s : s + CHUNK]) for i, s in enumerate(range(0, len(poses), CHUNK))]
    key = hashlib.sha256(json.dumps({"world": world.spec_hash(), "camera": camera.to_dict(), "gl": gl,
                                     "backend": backend, "kind": kind}, sort_keys=True).encode()
                         + poses.tobytes()).hexdigest()
    if out_path.exists() and _existing_job(out_path) == key:
        return out_path  # already rendered by the same job: nothing to do
    partial = out_path.with_name(out_path.name + ".partial")
    stamp = partial / "job.json"
    if partial.exists():
        previous = json.loads(stamp.read_text()) if stamp.exists() else {}
        if previous.get("key") != key:
            raise ValueError(f"{partial} holds partial results of a different job; remove it or choose another output")
    else:
        partial.mkdir(parents=True)
        stamp.write_text(json.dumps({"key": key, "chunks": len(chunks)}))
    todo = [c for c in chunks if not (partial / f"chunk_{c[0]:06d}.npy").exists()]
    if todo:
        context = multiprocessing.get_context("spawn")
        with context.Pool(min(workers, len(todo)), initializer=_init_worker,
                          initargs=(world, camera, gl, backend, str(partial))) as pool:
            bar = tqdm(total=len(poses), initial=len(poses) - sum(len(c[1]) for c in todo), unit="pano",
                       desc=f"{kind} {world.name}", disable=not progress)
            sizes = {i: len(p) for i, p in chunks}
            for index in pool.imap_unordered(_render_chunk, todo):
                bar.update(sizes[index])
            bar.close()
    panoramas = np.concatenate([np.load(partial / f"chunk_{i:06d}.npy") for i, _ in chunks])
    gl_name = _gl_used(gl)
    metadata = {"world": world.to_dict(), "world_hash": world.spec_hash(), "world_name": world.name,
                "renderer": backend, "gl": gl_name, "camera": camera.to_dict(), "versions": _versions(), "job": key,
                **(extra_metadata or {})}
    write_landscape(out_path, panoramas, nodes, kind=kind, metadata=metadata)
    shutil.rmtree(partial)
    return out_path


def _existing_job(path: Path) -> str | None:
    """The job key a complete landscape file was written by, or None if it is unreadable."""
    from sim.landscape import LandscapeError, open_landscape

    try:
        with open_landscape(path) as land:
            return land.metadata.get("job")
    except LandscapeError:
        return None


def _gl_used(gl: str) -> str:
    """The platform the workers used: an explicit name, or what auto resolves to here."""
    from sim.gl import usable_backends

    return gl if gl != "auto" else usable_backends()[0]


def survey_nodes(world: World, regions: list[str] | None = None) -> dict:
    """The node table of a grid survey: every lattice node at camera height, heading north."""
    lattice = survey_lattice(world, regions)
    n = len(lattice)
    return {"transect": lattice.transects, "point": lattice.points, "x": lattice.xy[:, 0], "y": lattice.xy[:, 1],
            "z": np.full(n, world.camera_height), "heading": np.zeros(n), "time": np.full(n, np.nan),
            "direction": np.zeros(n, np.int8)}


def survey(world: World, out_path, *, regions: list[str] | None = None, **kwargs) -> Path:
    """Render every survey node of ``world`` (optionally some regions) into a landscape file."""
    lattice_meta = {"lattice": {"pitch": world.survey.pitch, "origin": list(world.survey.origin)}} if world.survey else {}
    return render_poses(world, survey_nodes(world, regions), out_path, kind="survey", extra_metadata=lattice_meta,
                        **kwargs)


def path_length(waypoints) -> float:
    """Length in metres of the polyline through ``waypoints`` (x, y)."""
    return float(np.hypot(*np.diff(np.asarray(waypoints, dtype=np.float64), axis=0).T).sum())


def trajectory_nodes(waypoints, *, camera_height: float, speed: float = 0.5, fps: float = 30.0,
                     wobble_deg: float = 0.0, wobble_hz: float = 0.5, both_directions: bool = False,
                     seed: int = 0) -> dict:
    """Frames along a polyline at ``speed`` m/s and ``fps`` frames/s, facing the direction of
    travel, with an optional sinusoidal heading wobble of ``wobble_deg`` at ``wobble_hz``
    (phase from ``seed``). ``both_directions`` appends the run back from the end."""
    pts = np.asarray(waypoints, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
        raise ValueError(f"waypoints must be at least two (x, y) points; got shape {pts.shape}")
    if not speed > 0 or not fps > 0:
        raise ValueError(f"speed={speed} and fps={fps} must both be positive")
    seg = np.diff(pts, axis=0)
    if np.any(np.hypot(seg[:, 0], seg[:, 1]) == 0):
        raise ValueError("waypoints must not repeat a point (a zero-length segment has no heading)")
    columns = {c: [] for c in COLUMNS}
    for direction in (0, 1) if both_directions else (0,):
        path = pts if direction == 0 else pts[::-1]
        d = np.diff(path, axis=0)
        lengths = np.hypot(d[:, 0], d[:, 1])
        cum = np.concatenate([[0.0], np.cumsum(lengths)])
        s = np.arange(int(np.floor(cum[-1] / (speed / fps) + 1e-9)) + 1) * (speed / fps)
        k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(lengths) - 1)
        frac = (s - cum[k]) / lengths[k]
        xy = path[k] + frac[:, None] * d[k]
        t = s / speed
        phase = np.random.default_rng([seed, direction]).uniform(0, 2 * np.pi)
        heading = np.mod(np.degrees(np.arctan2(d[k, 0], d[k, 1])) + wobble_deg * np.sin(2 * np.pi * wobble_hz * t + phase),
                         360.0)
        n = len(s)
        for name, values in (("transect", np.zeros(n)), ("point", np.zeros(n)), ("x", xy[:, 0]), ("y", xy[:, 1]),
                             ("z", np.full(n, camera_height)), ("heading", heading), ("time", t),
                             ("direction", np.full(n, direction))):
            columns[name].append(values)
    return {c: np.concatenate(v).astype(COLUMNS[c]) for c, v in columns.items()}


def render_trajectory(world: World, waypoints, out_path, *, speed: float = 0.5, fps: float = 30.0,
                      wobble_deg: float = 0.0, wobble_hz: float = 0.5, both_directions: bool = False, seed: int = 0,
                      **kwargs) -> Path:
    """Render a free trajectory (the pushed-cart videos of the paper) into a landscape file."""
    nodes = trajectory_nodes(waypoints, camera_height=world.camera_height, speed=speed, fps=fps,
                             wobble_deg=wobble_deg, wobble_hz=wobble_hz, both_directions=both_directions, seed=seed)
    meta = {"trajectory": {"waypoints": np.asarray(waypoints, float).tolist(), "speed": speed, "fps": fps,
                           "wobble_deg": wobble_deg, "wobble_hz": wobble_hz, "both_directions": both_directions,
                           "seed": seed}}
    return render_poses(world, nodes, out_path, kind="trajectory", extra_metadata=meta, **kwargs)
