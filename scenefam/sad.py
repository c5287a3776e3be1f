"""Sum of absolute differences (SAD) between uint8 views: one pair, one-vs-many, many-vs-many,
all-vs-all, and the minimum over a memory. Views are 2-D (height, width); stacks are 3-D."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.kernels import resolve_kernel, run_sad


def _rows(stack: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(stack.reshape(stack.shape[0], stack.shape[1] * stack.shape[2]))


def sad(view_a: ArrayLike, view_b: ArrayLike) -> int:
    """SAD of two views of the same shape.

    Parameters
    ----------
    view_a : array_like
        A view.
    view_b : array_like
        Another of the same shape.

    Returns
    -------
    int
        The sum of absolute differences.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import sad
    >>> a = np.array([[0, 10], [20, 30]], np.uint8)
    >>> sad(a, a)
    0
    >>> sad(a, np.zeros((2, 2), np.uint8))
    60
    """
    a = _checks.view("view_a", view_a)
    b = _checks.view("view_b", view_b)
    _checks.same_view_shape("view_a", a, "view_b", b)
    return int(np.abs(a.astype(np.int32) - b.astype(np.int32)).sum())


def sad_matrix(views_a: ArrayLike, views_b: ArrayLike, *, kernel: str | None = None) -> np.ndarray:
    """SAD of every view of ``views_a`` (m, H, W) against every view of ``views_b`` (n, H, W).

    Returns an (m, n) int32 array. ``kernel`` names a kernel (see ``scenefam.kernels``).

    Parameters
    ----------
    views_a : array_like, (m, H, W) uint8
        The first views.
    views_b : array_like, (n, H, W) uint8
        The second views.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    numpy.ndarray, (m, n) int32
        The SAD of every pair.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import sad_matrix
    >>> views = np.stack([np.full((4, 4), v, np.uint8) for v in (0, 1, 3)])
    >>> sad_matrix(views[:2], views).tolist()
    [[0, 16, 48], [16, 0, 32]]
    """
    a = _checks.views("views_a", views_a)
    b = _checks.views("views_b", views_b)
    _checks.same_view_shape("views_a", a, "views_b", b)
    return run_sad(_rows(a), _rows(b), symmetric=False, kernel=resolve_kernel(kernel))


def sad_one_to_many(view: ArrayLike, views: ArrayLike, *, kernel: str | None = None) -> np.ndarray:
    """SAD of one view (H, W) against each of ``views`` (n, H, W): an (n,) int32 array.

    Parameters
    ----------
    view : array_like, (H, W) uint8
        One view.
    views : array_like, (n, H, W) uint8
        The views to compare it with.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    numpy.ndarray, (n,) int32
        The SAD against each.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import sad_one_to_many
    >>> views = np.stack([np.full((4, 4), v, np.uint8) for v in (0, 1, 3)])
    >>> sad_one_to_many(views[1], views).tolist()
    [16, 0, 32]
    """
    v = _checks.view("view", view)
    stack = _checks.views("views", views)
    _checks.same_view_shape("view", v, "views", stack)
    return run_sad(_rows(v[None]), _rows(stack), symmetric=False, kernel=resolve_kernel(kernel))[0]


def sad_all_pairs(views: ArrayLike, *, kernel: str | None = None) -> np.ndarray:
    """The symmetric (n, n) int32 SAD matrix of ``views`` against themselves (zero diagonal).

    Only one triangle is computed; the other is its mirror.

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        The views.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    numpy.ndarray, (n, n) int32
        The symmetric SAD matrix, zero on the diagonal.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import sad_all_pairs
    >>> views = np.stack([np.full((4, 4), v, np.uint8) for v in (0, 1, 3)])
    >>> sad_all_pairs(views).tolist()
    [[0, 16, 48], [16, 0, 32], [48, 32, 0]]
    """
    rows = _rows(_checks.views("views", views))
    return run_sad(rows, rows, symmetric=True, kernel=resolve_kernel(kernel))


def min_sad(views: ArrayLike, memory: ArrayLike, *, kernel: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """For each of ``views``, the smallest SAD against ``memory`` and the index that gives it.

    Returns ``(values, indices)``, both (m,); ties go to the lowest memory index.

    Parameters
    ----------
    views : array_like, (m, H, W) uint8
        The views to match.
    memory : array_like, (n, H, W) uint8
        The memory's views.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    values : numpy.ndarray, (m,) int32
        Each view's smallest SAD against the memory.
    indices : numpy.ndarray, (m,) int64
        The memory index that gives it (ties: the lowest).

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import min_sad
    >>> memory = np.stack([np.full((4, 4), v, np.uint8) for v in (0, 4, 8)])
    >>> values, indices = min_sad(np.full((1, 4, 4), 5, np.uint8), memory)
    >>> values.tolist(), indices.tolist()
    ([16], [1])
    """
    stack = _checks.views("views", views)
    mem = _checks.views("memory", memory)
    if mem.shape[0] == 0:
        raise ValueError("memory must hold at least one view; got 0")
    matrix = sad_matrix(stack, mem, kernel=kernel)
    indices = matrix.argmin(axis=1)
    return matrix[np.arange(matrix.shape[0]), indices], indices
