"""Turning views and searching over rotations.

``rotate(view, +theta)`` is the view after the agent turns right (clockwise seen from above)
by ``theta`` degrees: what stood at azimuth ``a`` now stands at ``a - theta``. In ``paper``
mode the pixelated view itself is rotated with nearest-neighbour sampling, as MATLAB's
``imrotate`` did (polar: about the image centre; cylindrical: a circular column shift).
Rotations are precomputed as index maps and applied as one gather.
"""

from __future__ import annotations

import dataclasses
import functools

import numba
import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.budget import check_bytes
from scenefam.sad import sad_matrix
from scenefam.sensor import GEOMETRIES, circular_mask


def angles_for_interval(interval_deg: float) -> np.ndarray:
    """The rotation angles 0, step, ..., 360 - step for a step that divides 360.

    Parameters
    ----------
    interval_deg : float
        The step in degrees; it must divide 360.

    Returns
    -------
    numpy.ndarray, float64
        The angles 0, step, ..., 360 - step.

    Examples
    --------
    >>> from scenefam import angles_for_interval
    >>> angles_for_interval(90).tolist()
    [0.0, 90.0, 180.0, 270.0]
    >>> len(angles_for_interval(1.0))
    360
    """
    step = _checks.rotation_interval("interval_deg", interval_deg)
    return np.arange(round(360.0 / step)) * step


def rotation_indices(shape: tuple[int, int], angles_deg: ArrayLike, *, geometry: str) -> np.ndarray:
    """Index maps for turning a view of ``shape`` right by each angle: (len(angles), H*W) int32.

    Entry ``[k, p]`` is the flat source pixel of output pixel ``p``, or ``H*W`` where the
    output pixel takes 0 (outside the polar mask, or sourced from outside it).

    Parameters
    ----------
    shape : tuple of two int
        The views' shape (H, W).
    angles_deg : array_like
        The turns in degrees, right positive.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.

    Returns
    -------
    numpy.ndarray, (len(angles), H*W) int32
        Each output pixel's flat source pixel, ``H*W`` where it takes 0.

    Examples
    --------
    >>> from scenefam import rotation_indices
    >>> rotation_indices((2, 4), [90.0], geometry="cylindrical").tolist()  # a quarter turn: one column of four
    [[1, 2, 3, 0, 5, 6, 7, 4]]
    """
    if geometry == "field":
        raise ValueError(
            "geometry='field' views cover part of the circle and cannot be rotated: turn the camera "
            "instead (rotation_mode='sensor', scenefam.turned_views)"
        )
    _checks.choice("geometry", geometry, GEOMETRIES)
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    check_bytes(
        4.0 * len(angles) * shape[0] * shape[1],
        what=f"the index maps of {len(angles):,} turns of {shape[0]} x {shape[1]} views",
        hint="a coarser rotation step or smaller views",
    )
    key = (tuple(int(s) for s in shape), geometry, angles.tobytes())
    return _rotation_indices(*key)


_ANGLE_BLOCK = 256  # angles whose float64 temporaries are held at once while their maps are made


@functools.lru_cache(maxsize=64)
def _rotation_indices(shape: tuple[int, ...], geometry: str, angle_bytes: bytes) -> np.ndarray:
    height, width = shape
    angles = np.frombuffer(angle_bytes, dtype=np.float64)
    n_pixels = height * width
    if geometry == "cylindrical":
        shifts = np.rint(angles / 360.0 * width).astype(np.int64)
        cols = (np.arange(width)[None, :] + shifts[:, None]) % width
        idx = np.arange(height)[None, :, None] * width + cols[:, None, :]
        out = idx.reshape(len(angles), n_pixels).astype(np.int32)
    else:
        if height != width:
            raise ValueError(f"polar views must be square; got shape {shape}")
        out = np.empty((len(angles), n_pixels), np.int32)
        for start in range(0, len(angles), _ANGLE_BLOCK):
            out[start : start + _ANGLE_BLOCK] = _polar_indices(height, angles[start : start + _ANGLE_BLOCK])
    out.setflags(write=False)
    return out


def _polar_indices(size: int, angles: np.ndarray) -> np.ndarray:
    mask = circular_mask(size)
    offset = np.arange(size) + 0.5 - size / 2
    dx = np.broadcast_to(offset[None, :], (size, size))
    dy = np.broadcast_to(-offset[:, None], (size, size))
    cos, sin = _exact_cos_sin(angles)
    cos, sin = cos[:, None, None], sin[:, None, None]
    # Output azimuth phi shows source azimuth phi + theta: rotate the offset clockwise.
    src_dx = dx * cos + dy * sin
    src_dy = -dx * sin + dy * cos
    col = np.rint(src_dx + size / 2 - 0.5).astype(np.int64)
    row = np.rint(size / 2 - 0.5 - src_dy).astype(np.int64)
    inside = (row >= 0) & (row < size) & (col >= 0) & (col < size)
    row_c, col_c = row.clip(0, size - 1), col.clip(0, size - 1)
    valid = inside & mask[row_c, col_c] & mask[None]
    return np.where(valid, row_c * size + col_c, size * size).reshape(len(angles), size * size)


def _exact_cos_sin(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin in degrees, exact at multiples of 90 so quarter turns are pure permutations."""
    rad = np.radians(angles)
    cos, sin = np.cos(rad), np.sin(rad)
    quarter = np.isclose(np.mod(angles, 90.0), 0.0) | np.isclose(np.mod(angles, 90.0), 90.0)
    k = np.rint(angles / 90.0).astype(np.int64) % 4
    cos = np.where(quarter, np.array([1.0, 0.0, -1.0, 0.0])[k], cos)
    sin = np.where(quarter, np.array([0.0, 1.0, 0.0, -1.0])[k], sin)
    return cos, sin


@numba.njit(parallel=True, nogil=True, cache=True)
def _gather(padded_views: np.ndarray, indices: np.ndarray, out: np.ndarray) -> None:
    # Angle-major so each index row is read once and stays in L1 across all views; the
    # appended zero pixel of every padded view makes the gather branch-free.
    n_views = padded_views.shape[0]
    n_angles, n_pixels = indices.shape
    for k in numba.prange(n_angles):
        row = indices[k]
        for v in range(n_views):
            src = padded_views[v]
            dst = out[v, k]
            for p in range(n_pixels):
                dst[p] = src[row[p]]


def _padded(stack: np.ndarray) -> np.ndarray:
    """Flat views with one zero pixel appended: the target of the sentinel index."""
    n = stack.shape[0]
    out = np.zeros((n, stack.shape[1] * stack.shape[2] + 1), np.uint8)
    out[:, :-1] = stack.reshape(n, -1)
    return out


def rotations(views: ArrayLike, angles_deg: ArrayLike, *, geometry: str) -> np.ndarray:
    """Every view of ``views`` (n, H, W) turned right by every angle: (n, len(angles), H, W).

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        The views.
    angles_deg : array_like
        The turns in degrees, right positive.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.

    Returns
    -------
    numpy.ndarray, (n, len(angles), H, W) uint8
        Every view turned by every angle.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import rotations
    >>> view = np.arange(8, dtype=np.uint8).reshape(2, 4)
    >>> rotations(view[None], [0.0, 90.0], geometry="cylindrical")[0, 1].tolist()
    [[1, 2, 3, 0], [5, 6, 7, 4]]
    """
    stack = _checks.views("views", views)
    n, height, width = stack.shape
    n_angles = np.size(angles_deg)
    check_bytes(
        float(n) * n_angles * height * width,
        what=f"{n:,} views of {height} x {width} turned {n_angles:,} ways",
        hint="fewer views at a time, or a coarser rotation step",
    )
    indices = rotation_indices((height, width), angles_deg, geometry=geometry)
    out = np.empty((n, indices.shape[0], height * width), np.uint8)
    _gather(_padded(stack), indices, out)
    return out.reshape(n, indices.shape[0], height, width)


def rotate(view: ArrayLike, angle_deg: float, *, geometry: str) -> np.ndarray:
    """One view turned right by ``angle_deg`` (paper mode).

    Parameters
    ----------
    view : array_like, (H, W) uint8
        The view.
    angle_deg : float
        The turn in degrees, right positive.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.

    Returns
    -------
    numpy.ndarray, (H, W) uint8
        The view after the agent turns right by ``angle_deg``.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import circular_mask, rotate
    >>> view = (np.arange(64, dtype=np.uint8).reshape(8, 8) * circular_mask(8)).astype(np.uint8)
    >>> bool((rotate(view, 360.0, geometry="polar") == view).all())  # a whole turn is the identity
    True
    >>> rotate(np.arange(4, dtype=np.uint8).reshape(1, 4), 90.0, geometry="cylindrical").tolist()
    [[1, 2, 3, 0]]
    """
    v = _checks.view("view", view)
    return rotations(v[None], [angle_deg], geometry=geometry)[0, 0]


@numba.njit(parallel=True, nogil=True, cache=True)
def _self_rotation_sad(padded_views: np.ndarray, indices: np.ndarray, out: np.ndarray) -> None:
    n_views = padded_views.shape[0]
    n_angles, n_pixels = indices.shape
    for task in numba.prange(n_views * n_angles):
        v, k = task // n_angles, task % n_angles
        src = padded_views[v]
        row = indices[k]
        total = np.int32(0)
        for p in range(n_pixels):
            d = np.int32(src[row[p]]) - np.int32(src[p])
            total += d if d >= 0 else -d
        out[v, k] = total


def self_rotation_sad(views: ArrayLike, angles_deg: ArrayLike, *, geometry: str) -> np.ndarray:
    """SAD of each view against itself turned right by each angle: (n, len(angles)) int32.

    The RIDF's raw curves; gather and difference are fused so no rotated copy is stored.

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        The views.
    angles_deg : array_like
        The turns in degrees, right positive.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.

    Returns
    -------
    numpy.ndarray, (n, len(angles)) int32
        Each view's SAD against itself turned by each angle.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import self_rotation_sad
    >>> view = np.array([[0, 10, 0, 10]], np.uint8)  # the same after half a turn
    >>> self_rotation_sad(view[None], [0.0, 90.0, 180.0], geometry="cylindrical").tolist()
    [[0, 40, 0]]
    """
    stack = _checks.views("views", views)
    n, height, width = stack.shape
    indices = rotation_indices((height, width), angles_deg, geometry=geometry)
    out = np.empty((n, indices.shape[0]), np.int32)
    _self_rotation_sad(_padded(stack), indices, out)
    return out


@dataclasses.dataclass(frozen=True)
class RotationMatch:
    """Per view: the smallest SAD over rotations and memory, the turn that gives it
    (degrees, right of the view's own heading) and the memory view matched.

    Parameters
    ----------
    familiarity : numpy.ndarray, (n,) int32
        Each view's smallest SAD (lower is more familiar).
    bearing_deg : numpy.ndarray, (n,) float64
        The turn right that gives it, degrees.
    memory_index : numpy.ndarray, (n,) int64
        The memory view matched.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import RotationMatch
    >>> match = RotationMatch(np.array([0, 12]), np.array([90.0, 0.0]), np.array([3, 1]))
    >>> match.bearing_deg.tolist()
    [90.0, 0.0]
    """

    familiarity: np.ndarray
    bearing_deg: np.ndarray
    memory_index: np.ndarray


def best_rotation(
    rotated: ArrayLike, memory: ArrayLike, angles_deg: ArrayLike, *, kernel: str | None = None
) -> RotationMatch:
    """Search stacks of turned views (n, R, H, W) against ``memory`` (M, H, W).

    Ties between equal SADs are broken without a compass preference: the tied angle nearest
    the circular mean of all tied angles (the middle of a run of equal rotations, as a coarse
    view gives), then the smaller turn, right before left, then the lowest memory index.

    Parameters
    ----------
    rotated : array_like, (n, R, H, W) uint8
        Each view turned through R angles.
    memory : array_like, (M, H, W) uint8
        The memory's views.
    angles_deg : array_like, (R,)
        The angle of each turned copy, degrees right.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    RotationMatch
        Per view, the smallest SAD, the turn that gives it and the memory view matched.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import angles_for_interval, best_rotation, rotations
    >>> memory = np.array([[[0, 50, 100, 150]]], np.uint8)
    >>> seen = np.roll(memory, 1, axis=2)  # the view a quarter turn left of the memory's
    >>> angles = angles_for_interval(90)
    >>> match = best_rotation(rotations(seen, angles, geometry="cylindrical"), memory, angles)
    >>> match.familiarity.tolist(), match.bearing_deg.tolist(), match.memory_index.tolist()
    ([0], [90.0], [0])
    """
    stack = np.asarray(rotated)
    if stack.ndim != 4:
        raise ValueError(f"rotated must be (n, angles, height, width); got shape {stack.shape}")
    angles = np.asarray(angles_deg, dtype=np.float64).reshape(-1)
    if angles.shape[0] != stack.shape[1]:
        raise ValueError(f"angles_deg has {angles.shape[0]} angles but rotated has {stack.shape[1]} per view")
    mem = _checks.views("memory", memory)
    if mem.shape[0] == 0:
        raise ValueError("memory must hold at least one view; got 0")
    n, r = stack.shape[:2]
    check_bytes(  # the int32 SAD table and its tie mask
        5.0 * n * r * mem.shape[0],
        what=f"the SAD table of {n * r:,} turned views against {mem.shape[0]:,} memory views",
        hint="fewer views at a time, a coarser rotation step or fewer memory views",
    )
    matrix = sad_matrix(stack.reshape(n * r, *stack.shape[2:]), mem, kernel=kernel).reshape(n, r * mem.shape[0])
    flat = matrix.argmin(axis=1)
    best = matrix[np.arange(n), flat]
    for i in np.flatnonzero((matrix == best[:, None]).sum(axis=1) > 1):
        flat[i] = _break_tie(np.flatnonzero(matrix[i] == best[i]), angles, mem.shape[0])
    return RotationMatch(
        familiarity=best,
        bearing_deg=angles[flat // mem.shape[0]],
        memory_index=flat % mem.shape[0],
    )


def _break_tie(tied: np.ndarray, angles: np.ndarray, n_memory: int) -> int:
    tied_angles = angles[tied // n_memory]
    rad = np.radians(np.unique(tied_angles))
    c, s = np.cos(rad).sum(), np.sin(rad).sum()
    mean = np.degrees(np.arctan2(s, c)) if np.hypot(c, s) > 1e-9 * len(rad) else 0.0
    off_mean = np.abs((tied_angles - mean + 180.0) % 360.0 - 180.0)
    turn = (tied_angles + 180.0) % 360.0 - 180.0  # signed, right positive
    order = np.lexsort((tied % n_memory, turn < 0, np.abs(turn), np.round(off_mean, 9)))
    return int(tied[order[0]])


def rotation_search(
    views: ArrayLike,
    memory: ArrayLike,
    *,
    interval_deg: float = 1.0,
    geometry: str,
    kernel: str | None = None,
    chunk: int = 16,
) -> RotationMatch:
    """Paper-mode search: turn each of ``views`` through 360 degrees at ``interval_deg`` and
    find its best match in ``memory`` (in chunks of ``chunk`` views to bound memory use).

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        The views to match.
    memory : array_like, (M, H, W) uint8
        The memory's views.
    interval_deg : float, default 1.0
        The rotation step in degrees.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).
    chunk : int, default 16
        Views turned at a time (bounds the memory used).

    Returns
    -------
    RotationMatch
        Per view, the smallest SAD, the turn that gives it and the memory view matched.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import rotation_search
    >>> memory = np.array([[[0, 50, 100, 150]], [[9, 9, 9, 9]]], np.uint8)
    >>> seen = np.roll(memory[:1], -1, axis=2)  # the first memory view, the agent turned a quarter right
    >>> match = rotation_search(seen, memory, interval_deg=90, geometry="cylindrical")
    >>> match.familiarity.tolist(), match.bearing_deg.tolist(), match.memory_index.tolist()
    ([0], [270.0], [0])
    """
    stack = _checks.views("views", views)
    mem = _checks.views("memory", memory)
    _checks.same_view_shape("views", stack, "memory", mem)
    chunk = _checks.integer("chunk", chunk, minimum=1)
    angles = angles_for_interval(interval_deg)
    parts = [
        best_rotation(rotations(stack[i : i + chunk], angles, geometry=geometry), mem, angles, kernel=kernel)
        for i in range(0, stack.shape[0], chunk)
    ]
    if not parts:
        empty = np.empty(0, np.int32)
        return RotationMatch(empty, np.empty(0), np.empty(0, np.intp))
    return RotationMatch(
        *(np.concatenate([getattr(p, f.name) for p in parts]) for f in dataclasses.fields(RotationMatch))
    )
