"""Aliasing analyses of scenes along a path (the paper's Figs 11 and 12): the mean SAD against
scenes 1..k steps away, its local minima, the aliasing index, and false minima."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks


@dataclasses.dataclass(frozen=True)
class NearestCurve:
    """Mean and SD of SAD between scenes ``offset`` steps apart along a path (offset 0 is 0),
    with the local minima of the mean (interior offsets lower than both neighbours), and the
    aliasing index: the lowest local minimum minus the nearest-scene SAD (NaN without minima).

    Parameters
    ----------
    offsets : numpy.ndarray
        Steps apart along the path, 0..nearest.
    mean : numpy.ndarray
        The mean SAD at each offset.
    sd : numpy.ndarray
        Its standard deviation.
    minima : numpy.ndarray
        The offsets of the mean's local minima.
    aliasing_index : float
        The lowest local minimum minus the nearest-scene SAD (NaN without minima).

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import nearest_curve
    >>> matrix = np.abs(np.subtract.outer(np.arange(6), np.arange(6))) * 10
    >>> curve = nearest_curve(matrix, nearest=3)
    >>> curve.offsets.tolist(), curve.mean.round(1).tolist()
    ([0, 1, 2, 3], [0.0, 10.0, 20.0, 30.0])
    """

    offsets: np.ndarray
    mean: np.ndarray
    sd: np.ndarray
    minima: np.ndarray
    aliasing_index: float


def nearest_curve(matrix: ArrayLike, *, nearest: int = 25) -> NearestCurve:
    """From a path's (n, n) SAD matrix, the curve over offsets 0..``nearest``.

    Parameters
    ----------
    matrix : array_like, (n, n)
        A path's SAD matrix, scenes in path order.
    nearest : int, default 25
        The largest offset.

    Returns
    -------
    NearestCurve
        The mean and SD of SAD at each offset 0..``nearest``, its local minima and the aliasing index.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import nearest_curve
    >>> matrix = np.abs(np.subtract.outer(np.arange(6), np.arange(6))) * 10
    >>> nearest_curve(matrix, nearest=3).minima.tolist()
    []
    """
    sad = np.asarray(matrix, dtype=np.float64)
    n = sad.shape[0]
    if sad.ndim != 2 or sad.shape[1] != n:
        raise ValueError(f"matrix must be square (n, n); got {sad.shape}")
    nearest = _checks.integer("nearest", nearest, minimum=1, maximum=max(1, n - 1))
    offsets = np.arange(nearest + 1)
    mean, sd = np.zeros(nearest + 1), np.zeros(nearest + 1)
    for d in offsets[1:]:
        values = np.concatenate([np.diagonal(sad, d), np.diagonal(sad, -d)])
        mean[d], sd[d] = values.mean(), values.std()
    minima = local_minima(mean)
    index = float(mean[minima].min() - mean[1]) if minima.size else float("nan")
    return NearestCurve(offsets, mean, sd, minima, index)


def local_minima(curve: ArrayLike) -> np.ndarray:
    """Indices of interior samples strictly below both neighbours (offset 0 excluded).

    Parameters
    ----------
    curve : array_like
        A curve over offsets 0, 1, ...

    Returns
    -------
    numpy.ndarray of int
        The offsets of its interior local minima.

    Examples
    --------
    >>> from scenefam import local_minima
    >>> local_minima([5, 3, 4, 1, 2]).tolist()
    [1, 3]
    """
    c = np.asarray(curve, dtype=np.float64)
    if c.size < 3:
        return np.empty(0, np.int64)
    inner = np.arange(1, c.size - 1)
    return inner[(c[inner] < c[inner - 1]) & (c[inner] < c[inner + 1])]


def false_minimum_rate(matrix: ArrayLike, *, neighbourhood: int = 1) -> float:
    """Share of scenes whose best match beyond ``neighbourhood`` steps beats their best true
    neighbour (a scene at most ``neighbourhood`` steps away).

    Parameters
    ----------
    matrix : array_like, (n, n)
        A path's SAD matrix.
    neighbourhood : int, default 1
        Scenes at most this many steps away count as true neighbours.

    Returns
    -------
    float
        The share of scenes whose best match lies beyond the neighbourhood.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import false_minimum_rate
    >>> smooth = np.abs(np.subtract.outer(np.arange(6), np.arange(6))) * 10.0
    >>> false_minimum_rate(smooth)  # SAD rising steadily away from every node: no false minima
    0.0
    """
    sad = np.asarray(matrix, dtype=np.float64)
    n = sad.shape[0]
    if n < 2 * neighbourhood + 2:
        raise ValueError(f"a path of {n} scenes is too short for neighbourhood={neighbourhood}")
    idx = np.arange(n)
    gap = np.abs(idx[:, None] - idx[None, :])
    near = np.where((gap >= 1) & (gap <= neighbourhood), sad, np.inf).min(axis=1)
    far = np.where(gap > neighbourhood, sad, np.inf).min(axis=1)
    return float(np.mean(far < near))


def neighbour_recall(ranked_nodes: Sequence[int], neighbours: Sequence[int]) -> float:
    """Share of a focal scene's most similar scenes that are its lattice neighbours.

    Parameters
    ----------
    ranked_nodes : sequence of int
        The most similar scenes' nodes, best first.
    neighbours : sequence of int
        The focal scene's lattice neighbours.

    Returns
    -------
    float
        The share of the ranked nodes that are neighbours.

    Examples
    --------
    >>> from scenefam import neighbour_recall
    >>> neighbour_recall([4, 7, 9, 2], [4, 9, 5, 2])
    0.75
    """
    ranked = list(ranked_nodes)
    if not ranked:
        return float("nan")
    return float(len(set(ranked) & set(neighbours)) / len(ranked))
