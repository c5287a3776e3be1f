"""Render workers: processes that each own one renderer and one GL context and render the
chunks of poses they are handed, each saved atomically as the file stores it; a worker that dies
or hangs costs only its chunk, which a fresh worker renders again, up to ``MAX_ATTEMPTS`` times.
A daemonic process (a Dask worker) renders its chunks in-process instead."""

from __future__ import annotations

import collections
import io
import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np

from scenefam.errors import ScenefamError
from sim.io.files import create_exclusive
from sim.io.survey_file import DeflatedPanoramas, deflate_panoramas
from sim.render.camera import HALF_TURN, PanoramaCamera, is_half_turn
from worlds.spec import World

CHUNK = 16  # poses a chunk: a worker's unit of work, and of a resume
MAX_ATTEMPTS = 3  # renders of one chunk (the first and two retries) before the survey fails
CHUNK_TIMEOUT_S = 600.0  # a worker silent this long on one chunk is taken for hung and killed


class RenderWorkerError(ScenefamError, RuntimeError):
    """A render worker could not start, or a chunk's workers kept dying or hanging."""


def _worker_main(conn, world: World, camera: PanoramaCamera, gl: str, renderer_name: str, partial: str) -> None:
    """A render worker: build one renderer, then render the chunks the parent sends until None."""
    os.environ["LP_NUM_THREADS"] = "0"  # rasterise in the calling thread: one core per worker, no hand-off
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    try:
        from sim.render import make_renderer

        renderer = make_renderer(world, renderer_name, camera=camera, gl=gl)
    except Exception as exc:
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    with renderer:
        conn.send(("ready", None))
        while (task := conn.recv()) is not None:
            index, poses = task
            try:
                _render_chunk(renderer, poses, Path(partial) / f"chunk_{index:06d}.npz")
            except Exception as exc:  # a full disk, a renderer error: the same again on a retry
                conn.send(("failed", f"{type(exc).__name__}: {exc}"))
                return
            conn.send(("done", index))


def _render_chunk(renderer, poses, target: Path) -> None:
    """Render one chunk's poses into ``target`` (.npz, by rename; nothing left on failure),
    compressed as the survey file stores them, so the parent only copies the bytes."""
    tmp = target.with_suffix(".tmp.npz")
    tmp.unlink(missing_ok=True)  # a killed worker's, or a link someone put there: never written through
    try:
        out = np.stack(list(_panoramas(renderer, poses)))
        deflated = deflate_panoramas(out)
        buffer = io.BytesIO()
        np.savez(
            buffer,
            shape=np.array(deflated.shape),
            sizes=np.array([len(c) for c in deflated.chunks], np.int64),
            data=np.frombuffer(b"".join(deflated.chunks), np.uint8),
        )
        with os.fdopen(create_exclusive(tmp), "wb") as fh:  # plain writes: a full disk is an OSError with its errno
            fh.write(buffer.getbuffer())
        os.replace(tmp, target)
    finally:
        tmp.unlink(missing_ok=True)


def _panoramas(renderer, poses):
    """Each pose's panorama; a pose that faces exactly back from the one before it
    (``is_half_turn``) is made from that one's faces in ``HALF_TURN`` order, not rendered."""
    camera, previous, faces = renderer.camera, None, None
    for pose in poses:
        x, y, z, h, rx, ry = pose
        if camera.reuses_half_turns and previous is not None and is_half_turn(previous, pose):
            faces = faces[list(HALF_TURN)]
        else:
            faces = renderer.faces(x, y, h, z, rig=None if np.isnan(rx) else (rx, ry))
        previous = pose
        yield camera.panorama_from_faces(faces)


def _load_chunk(path: Path) -> DeflatedPanoramas:
    # The file is opened here: np.load leaves a file it opened itself open when it is no zip.
    with open(path, "rb") as fh, np.load(fh) as saved:
        shape, sizes, data = tuple(int(v) for v in saved["shape"]), saved["sizes"], saved["data"].tobytes()
    if len(sizes) != shape[0] or int(sizes.sum()) != len(data):
        raise ValueError(f"{path}: {len(sizes)} sizes for {shape[0]} panoramas, {len(data)} bytes for {sizes.sum()}")
    ends = np.cumsum(sizes)
    return DeflatedPanoramas(shape, tuple(data[e - n : e] for e, n in zip(ends.tolist(), sizes.tolist())))


_HERE = threading.Lock()  # one in-process render at a time: a GL context per process, not per thread


def _render_here(todo: list, args: tuple, on_done) -> None:
    """Render every chunk of ``todo`` in this process, one renderer for all of them: for a
    daemonic process (a Dask worker as ``dask worker`` or a cluster manager starts it), which
    may not start render processes of its own."""
    from sim.render import make_renderer

    world, camera, gl, renderer_name, partial = args
    os.environ.setdefault("LP_NUM_THREADS", "0")  # rasterise in the calling thread
    with _HERE, make_renderer(world, renderer_name, camera=camera, gl=gl) as renderer:
        for index, poses in todo:
            try:
                _render_chunk(renderer, poses, Path(partial) / f"chunk_{index:06d}.npz")
            except Exception as exc:
                raise RenderWorkerError(
                    f"chunk {index} (poses {index * CHUNK}..{index * CHUNK + len(poses) - 1}) failed: "
                    f"{type(exc).__name__}: {exc}"
                ) from exc
            on_done(index)


def _ending(exitcode: int | None, hung: bool) -> str:
    if hung:
        return f"hung (no answer in {CHUNK_TIMEOUT_S:g} s; killed)"
    if exitcode is not None and exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exited with code {exitcode}"


def _render_chunks(todo: list, n_workers: int, args: tuple, on_done) -> None:
    """Render every (index, poses) chunk of ``todo`` on up to ``n_workers`` processes."""
    context = multiprocessing.get_context("spawn")
    queue = collections.deque(index for index, _ in todo)
    poses = dict(todo)
    attempts = collections.Counter()
    idle_deaths = [0]
    workers = {}  # connection -> [process, chunk index or None, time the chunk was sent]

    def start():
        parent, child = context.Pipe()
        proc = context.Process(target=_worker_main, args=(child, *args), daemon=True)
        proc.start()
        child.close()
        workers[parent] = [proc, None, None]

    def name(index):
        return f"chunk {index} (poses {index * CHUNK}..{index * CHUNK + len(poses[index]) - 1})"

    def give(conn):
        state = workers[conn]
        index = queue.popleft() if queue else None
        state[1:] = [index, time.monotonic() if index is not None else None]
        if index is not None:
            attempts[index] += 1
        try:
            conn.send(None if index is None else (index, poses[index]))
        except OSError:  # it died since its last message: the chunk goes back, as for any death
            lost(conn)

    def lost(conn, hung=False):
        proc, index, _ = workers.pop(conn)
        if hung:
            proc.kill()
        proc.join(5)
        conn.close()
        if index is None:  # died starting up, or between chunks
            idle_deaths[0] += 1
            if idle_deaths[0] > MAX_ATTEMPTS * n_workers:
                raise RenderWorkerError(
                    f"render workers keep dying before they render anything; the last one "
                    f"{_ending(proc.exitcode, hung)}"
                )
            if queue and len(workers) < n_workers:
                start()
            return
        if attempts[index] >= MAX_ATTEMPTS:
            raise RenderWorkerError(
                f"{name(index)} failed {attempts[index]} times; its last worker {_ending(proc.exitcode, hung)}"
            )
        queue.appendleft(index)
        start()

    try:
        for _ in range(min(n_workers, len(queue))):
            start()
        while workers:
            now = time.monotonic()
            for conn, (proc, index, since) in list(workers.items()):
                if index is not None and now - since > CHUNK_TIMEOUT_S:
                    lost(conn, hung=True)
            ready = multiprocessing.connection.wait(list(workers), timeout=1.0)
            for conn in ready:
                if conn not in workers:
                    continue
                try:
                    kind, value = conn.recv()
                except (EOFError, ConnectionError):
                    lost(conn)
                    continue
                if kind == "error":
                    raise RenderWorkerError(f"a render worker could not start: {value}")
                if kind == "failed":
                    raise RenderWorkerError(f"{name(workers[conn][1])} failed: {value}")
                if kind == "done":
                    on_done(value)
                give(conn)
                if conn in workers and workers[conn][1] is None:  # told to stop: let it exit
                    proc = workers.pop(conn)[0]
                    proc.join(5)
                    conn.close()
    finally:
        for conn, (proc, _, _) in workers.items():
            proc.kill()
            proc.join(5)
            conn.close()
