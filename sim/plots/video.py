"""Run videos, as the paper's S1-S12: the map with the path so far, a familiarity monitor (SAD of
the current view to each memory view), the current view and its best-matching memory view."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from sim.plots import pyplot
from sim.plots.maps import draw_map

MAX_FRAMES = 600


def _writer(path, fps):
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401
    except ImportError as exc:
        raise ImportError(f"run videos need the 'video' extra: bash scripts/setup.sh video ({exc})") from None
    return imageio.get_writer(str(path), fps=fps, codec="libx264", quality=7, macro_block_size=1)


def write_run_video(
    path,
    *,
    lattice: scenefam.Lattice,
    views,
    memory,
    route_xy,
    table: scenefam.RotationMatch | None,
    result,
    geometry: str,
    fps: float = 4.0,
    threshold: float | None = None,
    max_frames: int = MAX_FRAMES,
    progress=None,
) -> int:
    """Write one frame per agent position, the first ``max_frames`` of them; the familiarity
    monitor draws ``threshold`` (the SAD a view must beat) when given; ``progress(done, total)``
    hears of each frame written. Returns the frame count."""
    xy = lattice.xy
    positions = np.asarray(result.positions, int)

    def draw(k, ax_map, ax_mon, ax_cur, ax_best):
        node, heading = positions[k], result.headings[k]
        considered = [xy[c.position] for s in result.steps[:k] for c in s.considered]
        ax_map.clear()
        draw_map(
            ax_map,
            lattice,
            table,
            route_xy=route_xy,
            arrows=False,
            runs=[(xy[positions[: k + 1]], np.asarray(considered).reshape(-1, 2), result.success)],
            title=f"step {k}: T = {sum(len(s.considered) for s in result.steps[:k])}",
            colour_bar=k == 0,  # the bar's axes outlive the map's clearing
        )
        current = scenefam.rotate(views[node], heading, geometry=geometry)
        _monitor(ax_mon, ax_cur, ax_best, current, memory, heading, threshold, vmax=int(views.max()))

    return _write_frames(path, len(positions), draw, fps=fps, max_frames=max_frames, progress=progress)


def write_live_video(
    path,
    *,
    live,
    world,
    config: scenefam.SensorConfig,
    memory,
    route_xy,
    result,
    fps: float = 4.0,
    threshold: float | None = None,
    max_frames: int = MAX_FRAMES,
) -> int:
    """The live run's video: the world's plan with the path so far, the familiarity monitor,
    and the view rendered at each position (facing the agent's heading) beside its best match."""
    from sim.plots.plan import plan_axes

    path_xy = np.asarray(result.positions, float)
    route_xy = np.asarray(route_xy)
    lines = {}

    def draw(k, ax_map, ax_mon, ax_cur, ax_best):
        heading = result.headings[k]
        if not lines:  # the plan (hundreds of parts) is drawn once; each frame moves the two lines
            plan_axes(ax_map, world, lattice_labels=False)
            ax_map.plot(route_xy[:, 0], route_xy[:, 1], "-", color="tab:blue", lw=2, label="learned route")
            (lines["considered"],) = ax_map.plot([], [], ".", ms=2, color="orange", label="considered views")
            (lines["path"],) = ax_map.plot([], [], "-", color="red", lw=1.2, label="agent path")
            ax_map.legend(loc="upper right", fontsize=6)
        considered = np.array([c.position for s in result.steps[:k] for c in s.considered]).reshape(-1, 2)
        lines["considered"].set_data(considered[:, 0], considered[:, 1])
        lines["path"].set_data(path_xy[: k + 1, 0], path_xy[: k + 1, 1])
        ax_map.set_title(f"step {k}: T = {sum(len(s.considered) for s in result.steps[:k])}")
        current = live.view(path_xy[k, 0], path_xy[k, 1], heading, config)
        _monitor(ax_mon, ax_cur, ax_best, current, memory, heading, threshold, vmax=config.levels - 1)

    return _write_frames(path, len(path_xy), draw, fps=fps, max_frames=max_frames)


def _monitor(ax_mon, ax_cur, ax_best, current, memory, heading, threshold, *, vmax: int) -> None:
    sads = scenefam.sad_one_to_many(current, memory)
    best = int(np.argmin(sads))
    ax_mon.bar(np.arange(len(sads)), sads, color="tab:blue", width=1.0)
    ax_mon.bar([best], [sads[best]], color="tab:red", width=1.0, label="best match")
    top = max(1, int(sads.max() * 1.05))
    if threshold is not None:
        ax_mon.axhline(threshold, color="tab:green", ls="--", lw=1.2, label="threshold")
        top = max(top, int(threshold * 1.1))
    ax_mon.set(title="familiarity monitor", xlabel="memory view", ylabel="SAD to the current view", ylim=(0, top))
    ax_mon.legend(loc="upper right", fontsize=7)
    ax_cur.imshow(current, cmap="gray", vmin=0, vmax=vmax)
    ax_cur.set(title=f"current view, heading {heading:.0f} deg", xticks=[], yticks=[])
    ax_best.imshow(memory[best], cmap="gray", vmin=0, vmax=vmax)
    ax_best.set(title=f"best match: memory view {best}", xticks=[], yticks=[])


def _complete_mp4(path: Path) -> bool:
    """Whether ``path`` holds whole MP4 boxes, starting with ``ftyp`` and with the ``moov``
    index that the writer puts last (a truncated file has neither the index nor whole boxes)."""
    try:
        size = path.stat().st_size
        seen, at = [], 0
        with open(path, "rb") as fh:
            while at < size:
                fh.seek(at)
                head = fh.read(16)
                if len(head) < 8:
                    return False
                length, kind = int.from_bytes(head[:4], "big"), head[4:8]
                if length == 1 and len(head) == 16:
                    length = int.from_bytes(head[8:16], "big")
                elif length == 0:
                    length = size - at
                if length < 8 or at + length > size:
                    return False
                seen.append(kind)
                at += length
    except OSError:
        return False
    return bool(seen) and seen[0] == b"ftyp" and b"moov" in seen


def _write_frames(path, count: int, draw, *, fps: float, max_frames: int, progress=None) -> int:
    """Draw ``draw(k, ax_map, ax_monitor, ax_current, ax_best)`` for the first ``max_frames`` of
    ``count`` frames into an MP4 at ``path`` (atomically); returns the frame count. The monitor
    and view axes are cleared for each frame; the map is ``draw``'s to clear or keep."""
    from sim.io.files import atomic_path

    if isinstance(max_frames, bool) or not isinstance(max_frames, int) or max_frames < 1:
        raise ValueError(f"max_frames={max_frames!r} must be a whole number >= 1")
    plt = pyplot()
    frames = min(count, max_frames)
    fig = plt.figure(figsize=(13, 5), dpi=80)
    grid = fig.add_gridspec(2, 3, width_ratios=[1.6, 1.2, 0.8])
    axes = (
        fig.add_subplot(grid[:, 0]),
        fig.add_subplot(grid[:, 1]),
        fig.add_subplot(grid[0, 2]),
        fig.add_subplot(grid[1, 2]),
    )
    with atomic_path(path) as tmp:
        writer = _writer(tmp.with_suffix(".mp4"), fps)
        try:
            for k in range(frames):
                for ax in axes[1:]:
                    ax.clear()
                draw(k, *axes)
                fig.canvas.draw()
                writer.append_data(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
                if progress is not None:
                    progress(k + 1, frames)
        finally:
            writer.close()
        made = tmp.with_suffix(".mp4")
        if not _complete_mp4(made):  # ffmpeg can end quietly on a full disk, leaving a stub
            size = made.stat().st_size if made.exists() else 0
            made.unlink(missing_ok=True)
            raise OSError(f"{path}: the MP4 writer left an incomplete video ({size} bytes); is the disk full?")
        made.replace(tmp)
    plt.close(fig)
    return frames
