"""Catchment analyses of the paper's Fig 4: the translational image difference function (IDF)
and the rotational one (RIDF), folded, averaged, and summarised by p50."""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.lattice import Lattice
from scenefam.rotation import rotations, self_rotation_sad
from scenefam.sad import sad_all_pairs

# North, south, east, west as (d transect, d point).
_DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1))


@dataclasses.dataclass(frozen=True)
class CatchmentCurve:
    """A mean rising curve: ``mean[k]`` at ``x[k]`` (metres for IDF, degrees for RIDF),
    averaged over ``count[k]`` folded curves, each normalised by ``normaliser``.

    Parameters
    ----------
    x : numpy.ndarray
        Distances in metres (IDF) or turns in degrees (RIDF).
    mean : numpy.ndarray
        The mean normalised curve at each ``x``.
    count : numpy.ndarray
        How many folded curves each mean averages.
    p50 : float
        Where the mean first rises half way to its maximum.
    normaliser : float
        What each curve was divided by.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import Lattice, idf_from_sad
    >>> lattice = Lattice(np.ones(5, int), np.arange(1, 6), pitch=0.127)
    >>> matrix = np.abs(np.subtract.outer(np.arange(5), np.arange(5))) * 10
    >>> curve = idf_from_sad(matrix, lattice)
    >>> curve.x.round(3).tolist()
    [0.0, 0.127, 0.254, 0.381, 0.508]
    >>> curve.mean.round(1).tolist()
    [0.0, 0.2, 0.5, 0.8, 1.0]
    """

    x: np.ndarray
    mean: np.ndarray
    count: np.ndarray
    p50: float
    normaliser: float


def p50(x: ArrayLike, curve: ArrayLike) -> float:
    """Where ``curve`` first rises half way from its start to its maximum, linearly
    interpolated between samples; NaN for a flat curve.

    Parameters
    ----------
    x : array_like
        The samples' positions (distances or angles), rising.
    curve : array_like
        The curve at those positions.

    Returns
    -------
    float
        Where the curve first rises half way to its maximum; NaN for a flat curve.

    Examples
    --------
    >>> from scenefam import p50
    >>> p50([0.0, 1.0, 2.0, 3.0], [0.0, 10.0, 20.0, 20.0])  # half the rise
    1.0
    """
    xs = np.asarray(x, dtype=np.float64)
    ys = np.asarray(curve, dtype=np.float64)
    if xs.shape != ys.shape or xs.ndim != 1 or xs.size == 0:
        raise ValueError(f"x and curve must be 1-D of equal length; got {xs.shape} and {ys.shape}")
    half = ys[0] + 0.5 * (np.nanmax(ys) - ys[0])
    if not np.nanmax(ys) > ys[0]:
        return float("nan")
    k = int(np.flatnonzero(ys >= half)[0])
    if ys[k] == half:
        return float(xs[k])
    return float(xs[k - 1] + (half - ys[k - 1]) * (xs[k] - xs[k - 1]) / (ys[k] - ys[k - 1]))


def fold_slices(values: ArrayLike, transect_index: int, point_index: int) -> list[np.ndarray]:
    """The four half-slices through a focal cell of a 2-D (transect, point) grid of values:
    north, south, east and west, each starting at the focal value and running outward until
    the grid's edge or a missing (NaN) cell.

    Parameters
    ----------
    values : array_like, 2-D
        A (transect, point) grid of values, NaN where missing.
    transect_index : int
        The focal cell's row (0-based).
    point_index : int
        The focal cell's column (0-based).

    Returns
    -------
    list of numpy.ndarray
        The north, south, east and west half-slices, each from the focal value outward.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import fold_slices
    >>> grid = np.arange(9.0).reshape(3, 3)
    >>> [s.tolist() for s in fold_slices(grid, 1, 1)]  # north, south, east, west of the centre
    [[4.0, 7.0], [4.0, 1.0], [4.0, 5.0], [4.0, 3.0]]
    """
    grid = np.asarray(values, dtype=np.float64)
    curves = []
    for dt, dp in _DIRECTIONS:
        out = []
        t, p = transect_index, point_index
        while 0 <= t < grid.shape[0] and 0 <= p < grid.shape[1] and not np.isnan(grid[t, p]):
            out.append(grid[t, p])
            t, p = t + dt, p + dp
        curves.append(np.asarray(out))
    return curves


def idf_from_sad(matrix: ArrayLike, lattice: Lattice) -> CatchmentCurve:
    """IDF from an all-pairs SAD matrix of a lattice's views (no rotation): every node's row,
    normalised by the matrix maximum, folded into 4 rising curves, averaged by distance.

    Parameters
    ----------
    matrix : array_like, (n, n)
        The all-pairs SAD matrix of the lattice's views.
    lattice : Lattice
        The survey lattice the views were taken on.

    Returns
    -------
    CatchmentCurve
        The IDF against distance in metres, with its p50.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import Lattice, idf_from_sad
    >>> lattice = Lattice(np.ones(3, int), np.arange(1, 4), pitch=0.127)
    >>> idf_from_sad(np.array([[0, 16, 48], [16, 0, 32], [48, 32, 0]]), lattice).mean.tolist()
    [0.0, 0.5, 1.0]
    """
    sad = np.asarray(matrix)
    n = len(lattice)
    if sad.shape != (n, n):
        raise ValueError(f"matrix has shape {sad.shape}; a lattice of {n} nodes needs ({n}, {n})")
    table, t0, p0 = lattice.grid()
    normaliser = float(sad.max())
    scale = 1.0 / normaliser if normaliser > 0 else 0.0
    ti, pi = lattice.transects - t0, lattice.points - p0
    longest = max(table.shape)
    total = np.zeros(longest)
    count = np.zeros(longest, np.int64)
    focal = np.arange(n)
    for dt, dp in _DIRECTIONS:
        alive = np.ones(n, bool)
        for k in range(longest):
            t, p = ti + k * dt, pi + k * dp
            alive &= (t >= 0) & (t < table.shape[0]) & (p >= 0) & (p < table.shape[1])
            other = np.where(alive, table[t.clip(0, table.shape[0] - 1), p.clip(0, table.shape[1] - 1)], -1)
            alive &= other >= 0
            if not alive.any():
                break
            total[k] += sad[focal[alive], other[alive]].sum() * scale
            count[k] += int(alive.sum())
    used = count > 0
    x = np.arange(longest)[used] * lattice.pitch
    mean = total[used] / count[used]
    return CatchmentCurve(x=x, mean=mean, count=count[used], p50=p50(x, mean), normaliser=normaliser)


def idf(views: ArrayLike, lattice: Lattice, *, kernel: str | None = None) -> CatchmentCurve:
    """IDF of the views taken at a lattice's nodes (views[i] at node i, all facing one way).

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        The views at the lattice's nodes, ``views[i]`` at node i, all facing one way.
    lattice : Lattice
        The survey lattice.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    CatchmentCurve
        The IDF against distance in metres, with its p50.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import Lattice, idf
    >>> lattice = Lattice(np.ones(5, int), np.arange(1, 6), pitch=0.127)
    >>> views = np.stack([np.full((4, 4), 10 * k, np.uint8) for k in range(5)])
    >>> curve = idf(views, lattice)
    >>> curve.x.round(3).tolist()
    [0.0, 0.127, 0.254, 0.381, 0.508]
    >>> curve.mean.round(1).tolist()
    [0.0, 0.2, 0.5, 0.8, 1.0]
    """
    stack = _checks.views("views", views)
    if stack.shape[0] != len(lattice):
        raise ValueError(f"views holds {stack.shape[0]} views but the lattice has {len(lattice)} nodes")
    return idf_from_sad(sad_all_pairs(stack, kernel=kernel), lattice)


def ridf(
    views: ArrayLike, *, geometry: str, interval_deg: float = 1.0, reference: ArrayLike | None = None
) -> CatchmentCurve:
    """RIDF: each view turned right by 0..360 degrees against itself (or against the view of
    ``reference`` at the same index: the same places seen under other conditions), normalised
    by the maximum, folded into a rightward and a leftward curve over 0..180, averaged.

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        The views.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.
    interval_deg : float, default 1.0
        The rotation step in degrees.
    reference : array_like, (n, H, W) uint8, optional
        Views of the same places under other conditions to compare against (default: the views themselves).

    Returns
    -------
    CatchmentCurve
        The RIDF against the turn in degrees (0..180), with its p50.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import ridf
    >>> views = np.tile(np.array([0, 60, 120, 180, 240, 180, 120, 60], np.uint8), (3, 2, 1))
    >>> curve = ridf(views, geometry='cylindrical', interval_deg=45)
    >>> curve.x.tolist()[:3], curve.mean.round(1).tolist()[:3]
    ([0.0, 45.0, 90.0], [0.0, 0.5, 0.8])
    """
    step = _checks.rotation_interval("interval_deg", interval_deg)
    if abs(180.0 / step - round(180.0 / step)) > 1e-9:
        raise ValueError(f"interval_deg={interval_deg!r} must divide 180 so the curves fold at 180 degrees")
    n_steps = round(360.0 / step)
    angles = np.arange(n_steps) * step
    if reference is None:
        raw = self_rotation_sad(views, angles, geometry=geometry)
    else:
        stack, ref = _checks.views("views", views), _checks.views("reference", reference)
        if ref.shape != stack.shape:
            raise ValueError(f"reference has shape {ref.shape}; it must match views {stack.shape}")
        turned = rotations(stack, angles, geometry=geometry).astype(np.int32)  # (n, angles, N, N)
        raw = np.abs(turned - ref[:, None].astype(np.int32)).sum(axis=(2, 3))
    return ridf_from_sad(raw, interval_deg=step)


def ridf_folded(sad: ArrayLike) -> tuple[np.ndarray, float]:
    """Each view's RIDF normalised by the maximum and folded: the rightward curves (turns 0..180)
    of every view, then the leftward ones, (2n, R/2 + 1); and the normaliser.

    Parameters
    ----------
    sad : array_like, (n, R)
        Each view's SAD against itself turned right by R equal steps through the circle (R even).

    Returns
    -------
    tuple of numpy.ndarray and float
        The folded curves and the maximum they were divided by.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam.catchment import ridf_folded
    >>> curves, top = ridf_folded(np.array([[0, 2, 4, 2]]))
    >>> curves.tolist(), top
    ([[0.0, 0.5, 1.0], [0.0, 0.5, 1.0]], 4.0)
    """
    raw = np.asarray(sad, dtype=np.float64)
    if raw.ndim != 2 or raw.shape[1] < 2 or raw.shape[1] % 2:
        raise ValueError(f"sad must be (views, turns) with an even number of turns; got shape {raw.shape}")
    n_steps = raw.shape[1]
    normaliser = float(raw.max())
    norm = raw / normaliser if normaliser > 0 else raw
    half = n_steps // 2
    right = norm[:, : half + 1]
    left = norm[:, (n_steps - np.arange(half + 1)) % n_steps]
    return np.concatenate([right, left]), normaliser


def ridf_from_sad(sad: ArrayLike, *, interval_deg: float = 1.0) -> CatchmentCurve:
    """RIDF from each view's SAD against itself turned (``self_rotation_sad``): normalised by
    the maximum, folded into a rightward and a leftward curve over 0..180, averaged.

    Parameters
    ----------
    sad : array_like, (n, R)
        Each view's SAD at turns 0, ``interval_deg``, ... round the circle.
    interval_deg : float, default 1.0
        The turns' step in degrees.

    Returns
    -------
    CatchmentCurve
        The RIDF against the turn in degrees (0..180), with its p50.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import ridf_from_sad
    >>> curve = ridf_from_sad(np.array([[0, 2, 4, 2]]), interval_deg=90)
    >>> curve.x.tolist(), curve.mean.tolist(), curve.p50
    ([0.0, 90.0, 180.0], [0.0, 0.5, 1.0], 90.0)
    """
    step = _checks.rotation_interval("interval_deg", interval_deg)
    folded, normaliser = ridf_folded(sad)
    if abs(folded.shape[1] - 1 - 180.0 / step) > 1e-9:
        turns = 2 * (folded.shape[1] - 1)
        raise ValueError(f"sad has {turns} turns a view; interval_deg={interval_deg!r} needs {360 / step:g}")
    mean = folded.mean(axis=0)
    x = np.arange(folded.shape[1]) * step
    return CatchmentCurve(
        x=x, mean=mean, count=np.full(len(x), folded.shape[0]), p50=p50(x, mean), normaliser=normaliser
    )
