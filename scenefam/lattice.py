"""The survey lattice: nodes named (transect, point), 1-based, on one grid of fixed pitch.

Transects run south to north (y), points west to east (x). A lattice is any set of nodes of
that grid, so the laboratory's 40 x 45 rectangle and its extension through the doorway are
the same kind of object. Adjacency is the 8-neighbourhood restricted to nodes that exist.
"""

from __future__ import annotations

import dataclasses

import numpy as np

PITCH_M = 0.127


@dataclasses.dataclass(frozen=True)
class Lattice:
    """Nodes ``(transects[i], points[i])``; node (t, p) stands at
    x = origin_x + (p - 1) * pitch, y = origin_y + (t - 1) * pitch (metres).

    Parameters
    ----------
    transects : numpy.ndarray of int
        Each node's transect, 1-based, south to north.
    points : numpy.ndarray of int
        Each node's point, 1-based, west to east.
    pitch : float, default 0.127
        The spacing in metres.
    origin : tuple of two floats, default (0.0, 0.0)
        Where node (1, 1) stands, (x, y) in metres.

    Examples
    --------
    >>> import numpy as np
    >>> from scenefam import Lattice
    >>> lattice = Lattice(np.array([1, 1, 2, 2]), np.array([1, 2, 1, 2]), pitch=0.127)
    >>> lattice.xy.tolist()
    [[0.0, 0.0], [0.127, 0.0], [0.0, 0.127], [0.127, 0.127]]
    >>> lattice.index(2, 1)
    2
    """

    transects: np.ndarray
    points: np.ndarray
    pitch: float = PITCH_M
    origin: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        t = np.asarray(self.transects, dtype=np.int64).reshape(-1)
        p = np.asarray(self.points, dtype=np.int64).reshape(-1)
        if t.shape != p.shape:
            raise ValueError(f"transects ({t.shape[0]}) and points ({p.shape[0]}) must have equal length")
        if t.size and (t.min() < 1 or p.min() < 1):
            raise ValueError("transect and point numbers are 1-based: every one must be >= 1")
        if not self.pitch > 0:
            raise ValueError(f"pitch={self.pitch!r} must be a positive length in metres")
        keys = t * (p.max(initial=0) + 1) + p
        if np.unique(keys).size != keys.size:
            raise ValueError("a (transect, point) node appears more than once")
        t.setflags(write=False)
        p.setflags(write=False)
        object.__setattr__(self, "transects", t)
        object.__setattr__(self, "points", p)
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))

    @classmethod
    def rectangle(
        cls,
        n_transects: int,
        n_points: int,
        *,
        first_transect: int = 1,
        first_point: int = 1,
        pitch: float = PITCH_M,
        origin: tuple[float, float] = (0.0, 0.0),
    ) -> "Lattice":
        """A full block of nodes, transect-major (all points of transect 1 first).

        Parameters
        ----------
        n_transects : int
            Transects in the block.
        n_points : int
            Points on each.
        first_transect : int, default 1
            The block's first transect.
        first_point : int, default 1
            Its first point.
        pitch : float, default 0.127
            The spacing in metres.
        origin : tuple of two floats, default (0.0, 0.0)
            Where node (1, 1) stands.

        Returns
        -------
        Lattice
            The block, transect-major.
        """
        t, p = np.meshgrid(np.arange(n_transects) + first_transect, np.arange(n_points) + first_point, indexing="ij")
        return cls(t.reshape(-1), p.reshape(-1), pitch=pitch, origin=origin)

    def __len__(self) -> int:
        return int(self.transects.shape[0])

    @property
    def xy(self) -> np.ndarray:
        """(n, 2) positions in metres."""
        return np.stack(
            [self.origin[0] + (self.points - 1) * self.pitch, self.origin[1] + (self.transects - 1) * self.pitch],
            axis=1,
        )

    def grid(self) -> tuple[np.ndarray, int, int]:
        """A dense (transect, point) table of node indices, -1 where no node exists, and the
        first transect and point it starts at.

        Returns
        -------
        table : numpy.ndarray of int
            Node indices by (transect, point), -1 where none.
        first_transect : int
            The transect of the table's first row.
        first_point : int
            The point of its first column.
        """
        t0, p0 = int(self.transects.min()), int(self.points.min())
        table = -np.ones((int(self.transects.max()) - t0 + 1, int(self.points.max()) - p0 + 1), np.int64)
        table[self.transects - t0, self.points - p0] = np.arange(len(self))
        return table, t0, p0

    def index(self, transect: int, point: int) -> int:
        """The index of node (transect, point); ValueError naming it if it does not exist.

        Parameters
        ----------
        transect : int
            The node's transect.
        point : int
            The node's point.

        Returns
        -------
        int
            The node's index.
        """
        hit = np.flatnonzero((self.transects == transect) & (self.points == point))
        if hit.size == 0:
            raise ValueError(
                f"node (transect {transect}, point {point}) is not on this lattice "
                f"(transects {self.transects.min()}-{self.transects.max()}, "
                f"points {self.points.min()}-{self.points.max()}, {len(self)} nodes)"
            )
        return int(hit[0])

    def neighbours(self, i: int) -> np.ndarray:
        """Indices of the existing 8-neighbours of node ``i``.

        Parameters
        ----------
        i : int
            A node's index.

        Returns
        -------
        numpy.ndarray of int
            The indices of its existing 8-neighbours.
        """
        table, t0, p0 = self.grid()
        t, p = self.transects[i] - t0, self.points[i] - p0
        out = []
        for dt in (-1, 0, 1):
            for dp in (-1, 0, 1):
                tt, pp = t + dt, p + dp
                if (dt or dp) and 0 <= tt < table.shape[0] and 0 <= pp < table.shape[1] and table[tt, pp] >= 0:
                    out.append(table[tt, pp])
        return np.asarray(out, np.int64)
