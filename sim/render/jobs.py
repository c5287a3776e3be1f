"""Rendering many poses into a survey file: the job's key, its chunks kept for a resume, the
one-writer lock and the final write (the workers that render the chunks: ``sim.render.workers``).

Work is split into chunks rendered by worker processes (each owns one renderer and one GL
context, single-threaded rasteriser, so parallelism is by process). Every finished chunk is
saved atomically in ``FILE.partial/``, compressed as the file stores it; a run that is killed
and started again renders only the missing chunks, and the final file is byte-identical to an
uninterrupted run. The parent hands each worker one chunk at a time, so a worker that dies or
hangs costs only its own chunk: that chunk is given to a fresh worker, up to ``MAX_ATTEMPTS``
times, and then the job fails naming the chunk and how its worker ended.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import hashlib
import json
import logging
import multiprocessing
import os
import shutil
import stat
import sys
import zipfile
from pathlib import Path

import numpy as np

from scenefam.errors import ScenefamError
from sim.codedigest import code_digest
from sim.io.files import temporaries_of, write_json
from sim.io.survey_file import DeflatedPanoramas, write_survey_file
from sim.render.camera import PanoramaCamera
from sim.render.workers import CHUNK, _load_chunk, _render_chunks, _render_here
from worlds.spec import World

MAX_OUTPUT_BYTES = 16 * 2**30  # one survey's or trajectory's panoramas, before any is rendered


def _versions() -> dict:
    from importlib.metadata import version

    import scenefam

    # Read from the installed metadata: importing mujoco here would bind this process to its
    # default GL platform before a study that renders in it chooses one (sim.render.gl).
    return {
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "mujoco": version("mujoco"),
        "h5py": version("h5py"),
        "scenefam": scenefam.__version__,
    }


def render_poses(
    world: World,
    nodes: dict,
    out_path,
    *,
    kind: str,
    camera: PanoramaCamera = PanoramaCamera(),
    gl: str = "auto",
    renderer: str = "mujoco",
    workers: int | None = None,
    progress: bool = True,
    extra_metadata: dict | None = None,
    restart: bool = False,
    force_workers: bool = False,
    wait_for_writer: bool = False,
) -> Path:
    """Render the panorama of every row of ``nodes`` (columns of COLUMNS) into ``out_path``;
    optional columns ``rig_x``, ``rig_y`` place the survey rig (``worlds.rig``; NaN: none).

    Finished chunks are kept in ``OUT.partial/`` for a resume; a ``.partial/`` left by a
    different job is refused, saying what differs, unless ``restart`` discards it. One writer
    at a time: a second job on the same output is refused while the first holds its lock, or
    with ``wait_for_writer`` waits for it and takes its file where it is the same job.
    ``workers`` above the cores are capped at them unless ``force_workers``."""
    from sim.render import check_renderer
    from sim.render.gl import check_gl

    out_path = Path(out_path)
    check_gl(gl)
    check_renderer(renderer)
    cores = os.cpu_count() or 1
    workers = cores if workers is None else workers
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers={workers!r} must be a whole number >= 1")
    if workers > cores and not force_workers:  # each renders on one core: more only share them and cost memory
        logging.getLogger(__name__).warning("workers=%d capped at the %d cores", workers, cores)
        workers = cores
    size = len(nodes["x"]) * camera.width * camera.height
    if size > MAX_OUTPUT_BYTES:
        raise ValueError(
            f"{len(nodes['x']):,} panoramas of {camera.width} x {camera.height} make {size / 2**30:.1f} GiB, above "
            f"the limit {MAX_OUTPUT_BYTES / 2**30:.0f} GiB (sim.render.jobs.MAX_OUTPUT_BYTES); fewer nodes or a "
            "smaller camera"
        )
    no_rig = np.full(len(nodes["x"]), np.nan)
    poses = np.column_stack(
        [nodes["x"], nodes["y"], nodes["z"], nodes["heading"], nodes.get("rig_x", no_rig), nodes.get("rig_y", no_rig)]
    ).astype(np.float64)
    order = render_order(poses) if camera.reuses_half_turns else np.arange(len(poses))
    chunks = [(i, poses[order[s : s + CHUNK]]) for i, s in enumerate(range(0, len(poses), CHUNK))]
    job = {
        "world": world.spec_hash(),
        "camera": camera.to_dict(),
        "gl": gl,
        "backend": renderer,
        "kind": kind,
        "code": render_code_digest(),
    }
    key = hashlib.sha256(json.dumps(job, sort_keys=True).encode() + poses.tobytes()).hexdigest()
    if out_path.exists() and _existing_job(out_path) == key:
        return out_path  # already rendered by the same job: nothing to do
    partial = out_path.with_name(out_path.name + ".partial")
    with _output_lock(out_path, wait=wait_for_writer):
        if out_path.exists() and _existing_job(out_path) == key:
            return out_path  # written by the job this one waited for
        for stale in temporaries_of(out_path):  # a final write killed part-way
            stale.unlink()
        fresh = _prepare_partial(partial, key, {**job, "poses": len(poses), "chunks": len(chunks)}, restart)
        try:
            _render_missing(partial, chunks, poses, world, camera, gl, renderer, workers, kind, progress)
        except BaseException:
            if fresh and not list(partial.glob("chunk_*.npz")):
                shutil.rmtree(partial, ignore_errors=True)  # failed before rendering anything: leave nothing
            raise
        _finish(out_path, partial, chunks, order, nodes, world, renderer, gl, camera, key, kind, extra_metadata)
    return out_path


def render_order(poses: np.ndarray) -> np.ndarray:
    """The order poses are rendered in: each pose followed by the pose that stands where it
    does facing exactly back (``sim.render.camera.is_half_turn``), if any, so that a worker
    makes the second from the first's faces; the rest as they come."""
    from sim.render.camera import half_turn

    def place(row) -> bytes:
        return np.delete(np.nan_to_num(row, nan=np.inf), 3).tobytes()

    facing = {}
    for j, row in enumerate(poses):
        facing.setdefault((place(row), float(row[3])), j)
    order, taken = [], np.zeros(len(poses), bool)
    for i, row in enumerate(poses):
        if taken[i]:
            continue
        order.append(i)
        taken[i] = True
        j = facing.get((place(row), float(half_turn(row[3]))))
        if j is not None and not taken[j]:
            order.append(j)
            taken[j] = True
    return np.asarray(order, np.int64)


class OutputLockedError(ScenefamError, RuntimeError):
    """Another job is writing the same output."""


@contextlib.contextmanager
def _output_lock(out_path: Path, *, wait: bool = False):
    lock_path = out_path.with_name(out_path.name + ".lock")
    lock_path.parent.mkdir(parents=True, exist_ok=True)
    try:  # a link at the lock's name is refused, never followed: the lock would write the pid through it
        fd = os.open(lock_path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
    except OSError as exc:
        if exc.errno != errno.ELOOP:
            raise
        raise ValueError(
            f"{lock_path} is a symbolic link; the lock of {out_path.name} is never written through one "
            "(remove it, or choose another output)"
        ) from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ValueError(f"{lock_path} is not a regular file; remove it, or choose another output")
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "another process"
            if not wait:
                raise OutputLockedError(
                    f"{out_path} is being written by another job (pid {holder}); wait for it, or choose another output"
                ) from None
            logging.getLogger(__name__).warning("waiting for pid %s, which is writing %s", holder, out_path)
            fcntl.flock(fd, fcntl.LOCK_EX)
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        try:
            yield
        finally:
            os.unlink(lock_path)
    finally:
        os.close(fd)


def _prepare_partial(partial: Path, key: str, job: dict, restart: bool) -> bool:
    """Make or check ``partial``; True when this call made it."""
    stamp = partial / "job.json"
    if partial.is_symlink():
        raise ValueError(f"{partial} is a symbolic link; partial results are never written through one (remove it)")
    if partial.exists():
        try:
            previous = json.loads(stamp.read_text())
        except (OSError, ValueError):
            previous = None  # missing or unreadable (a disk that filled while it was made)
        if previous is not None and previous.get("key") == key:
            return False
        if previous is None and not restart:
            raise ValueError(
                f"{partial} holds partial results whose record {stamp.name} cannot be read; "
                "--restart discards them, or choose another output"
            )
        previous = previous or {}
        if not restart:
            differs = [
                f"{k}: {previous.get('job', {}).get(k)!r} then, {v!r} now"
                for k, v in job.items()
                if previous.get("job", {}).get(k) != v
            ] or ["the poses"]
            raise ValueError(
                f"{partial} holds partial results of a different job ({'; '.join(differs)}); "
                "--restart discards them, or choose another output"
            )
        shutil.rmtree(partial)
    partial.mkdir(parents=True)
    write_json(stamp, {"key": key, "job": job})  # by rename: a stamp is whole or absent
    return True


def _render_missing(partial, chunks, poses, world, camera, gl, renderer, workers, kind, progress) -> None:
    from tqdm import tqdm

    todo = [c for c in chunks if not _chunk_ok(partial / f"chunk_{c[0]:06d}.npz", len(c[1]))]
    if todo:
        bar = tqdm(
            total=len(poses),
            initial=len(poses) - sum(len(c[1]) for c in todo),
            unit="pano",
            desc=f"{kind} {world.name}",
            disable=not progress,
        )
        sizes = {i: len(p) for i, p in chunks}
        args = (world, camera, gl, renderer, str(partial))
        try:
            if multiprocessing.current_process().daemon:  # no children allowed: render here
                _render_here(todo, args, lambda index: bar.update(sizes[index]))
            else:
                _render_chunks(todo, workers, args, lambda index: bar.update(sizes[index]))
        finally:
            bar.close()


def _chunk_ok(path: Path, rows: int) -> bool:
    """Whether a saved chunk is whole; a truncated one (a full disk, a crash) is removed."""
    if not path.exists():
        return False
    try:
        if _load_chunk(path).shape[0] == rows:
            return True
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile):
        pass
    path.unlink()
    return False


def _finish(out_path, partial, chunks, order, nodes, world, renderer, gl, camera, key, kind, extra_metadata) -> None:
    parts = [_load_chunk(partial / f"chunk_{i:06d}.npz") for i, _ in chunks]
    shape = (sum(p.shape[0] for p in parts), camera.height, camera.width)
    rendered = [c for p in parts for c in p.chunks]  # in render order
    placed = [b""] * len(rendered)
    for k, index in enumerate(order.tolist()):
        placed[index] = rendered[k]
    panoramas = DeflatedPanoramas(shape, tuple(placed))
    gl_name = _gl_used(gl)
    metadata = {
        "world": world.to_dict(),
        "world_hash": world.spec_hash(),
        "world_name": world.name,
        "renderer": renderer,
        "gl": gl_name,
        "camera": camera.to_dict(),
        "versions": _versions(),
        "job": key,
        **(extra_metadata or {}),
    }
    write_survey_file(out_path, panoramas, nodes, kind=kind, metadata=metadata)
    shutil.rmtree(partial)


def render_code_digest() -> str:
    """The code that turns a spec into pixels (``worlds/`` and ``sim/render/``): a landscape
    rendered by other code is rendered again rather than taken for up to date."""
    return code_digest("worlds/*.py", "sim/render/*.py")


def _existing_job(path: Path) -> str | None:
    """The job key a complete survey file was written by, or None if it is unreadable."""
    from sim.io.survey_file import SurveyFileError, open_survey_file

    try:
        with open_survey_file(path) as land:
            return land.metadata.get("job")
    except SurveyFileError:
        return None


def _gl_used(gl: str) -> str:
    """The platform the workers used: an explicit name, or what auto resolves to here."""
    from sim.render.gl import usable_platforms

    return gl if gl != "auto" else usable_platforms()[0]
