"""Familiarity landscapes (Fig 3) and quiver maps (Figs 5, 7, 9, 10)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from scenefam import _checks
from scenefam.rotation import RotationMatch, rotation_search
from scenefam.sad import sad_all_pairs


def familiarity_landscape_from_sad(matrix: ArrayLike) -> np.ndarray:
    """Mean SAD of each view against every other view, from an all-pairs matrix.

    Parameters
    ----------
    matrix : array_like, (n, n)
        An all-pairs SAD matrix with a zero diagonal.

    Returns
    -------
    numpy.ndarray, (n,) float64
        Each view's mean SAD against every other view.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import familiarity_landscape_from_sad
    >>> familiarity_landscape_from_sad(np.array([[0, 16, 48], [16, 0, 32], [48, 32, 0]])).tolist()
    [32.0, 24.0, 40.0]
    """
    sad = np.asarray(matrix)
    if sad.ndim != 2 or sad.shape[0] != sad.shape[1] or sad.shape[0] < 2:
        raise ValueError(f"matrix must be a square all-pairs SAD matrix of at least 2 views; got {sad.shape}")
    return (sad.sum(axis=1, dtype=np.float64) - np.diagonal(sad)) / (sad.shape[0] - 1)


def familiarity_landscape(views: ArrayLike, *, kernel: str | None = None) -> np.ndarray:
    """Fig 3: mean SAD of each view (n, H, W) against all the others, (n,) float64.

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        The views, all facing one way.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    numpy.ndarray, (n,) float64
        Each view's mean SAD against all the others.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import familiarity_landscape
    >>> views = np.stack([np.full((4, 4), v, np.uint8) for v in (0, 1, 3)])
    >>> familiarity_landscape(views).tolist()
    [32.0, 24.0, 40.0]
    """
    return familiarity_landscape_from_sad(sad_all_pairs(_checks.views("views", views), kernel=kernel))


def quiver_map(
    views: ArrayLike, memory: ArrayLike, *, interval_deg: float = 1.0, geometry: str, kernel: str | None = None
) -> RotationMatch:
    """Per node view (all facing north): the best match against the memory over all turns.

    ``bearing_deg`` is then the compass bearing the node's view suggests, ``familiarity``
    its SAD (lower is more familiar).

    Parameters
    ----------
    views : array_like, (n, H, W) uint8
        Each node's view, facing north.
    memory : array_like, (M, H, W) uint8
        The memory's views.
    interval_deg : float, default 1.0
        The rotation step in degrees.
    geometry : {'polar', 'cylindrical'}
        The views' geometry.
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    RotationMatch
        Per node, the compass bearing its view suggests and its SAD (lower is more familiar).

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import quiver_map
    >>> memory = np.array([[[0, 50, 100, 150]]], np.uint8)
    >>> views = np.stack([memory[0], np.roll(memory[0], 1, axis=1)])
    >>> match = quiver_map(views, memory, interval_deg=90, geometry='cylindrical')
    >>> match.familiarity.tolist(), match.bearing_deg.tolist()
    ([0, 0], [0.0, 90.0])
    """
    return rotation_search(views, memory, interval_deg=interval_deg, geometry=geometry, kernel=kernel)


def quiver_arrows(match: RotationMatch) -> tuple[np.ndarray, np.ndarray]:
    """East and north arrow components: unit bearing, length 1 for the most familiar node
    falling to 0 for the least.

    Parameters
    ----------
    match : RotationMatch
        The quiver map's matches, one per node.

    Returns
    -------
    east : numpy.ndarray
        Each arrow's east component.
    north : numpy.ndarray
        Each arrow's north component.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import RotationMatch, quiver_arrows
    >>> match = RotationMatch(np.array([0, 10]), np.array([90.0, 0.0]), np.array([0, 0]))
    >>> east, north = quiver_arrows(match)
    >>> east.round(3).tolist(), north.round(3).tolist()
    ([1.0, 0.0], [0.0, 0.0])
    """
    fam = np.asarray(match.familiarity, dtype=np.float64)
    span = fam.max() - fam.min() if fam.size else 0.0
    length = (fam.max() - fam) / span if span > 0 else np.ones_like(fam)
    rad = np.radians(match.bearing_deg)
    return length * np.sin(rad), length * np.cos(rad)
