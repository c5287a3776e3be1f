"""Paths a pushed cart would take: a polyline's corners rounded into circular arcs, sampled by
arc length with headings that turn continuously (compass degrees, 0 = north, clockwise)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

# A lab cart pushed round a corner turns on about half a metre; the paper's Fig 10 cart
# rounds the island bench this way. 0 keeps the polyline's sharp corners.
CORNER_RADIUS_M = 0.5


@dataclasses.dataclass(frozen=True)
class _Piece:
    start: tuple[float, float]
    heading: float  # compass radians at the piece's start
    length: float
    turn: float  # +1 clockwise (right), -1 anticlockwise, 0 a straight line
    radius: float

    def at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x0, y0 = self.start
        if self.turn == 0:
            return (
                np.column_stack([x0 + s * math.sin(self.heading), y0 + s * math.cos(self.heading)]),
                np.full(s.shape, self.heading),
            )
        h = self.heading + self.turn * s / self.radius
        r = self.turn * self.radius
        return np.column_stack(
            [x0 + r * (math.cos(self.heading) - np.cos(h)), y0 + r * (np.sin(h) - math.sin(self.heading))]
        ), h


@dataclasses.dataclass(frozen=True)
class SmoothPath:
    """Straight runs joined by arcs; ``radii`` is the radius each corner got (smaller than asked
    where the runs either side are too short to fit it)."""

    pieces: tuple[_Piece, ...]
    radii: tuple[float, ...]

    @property
    def length(self) -> float:
        return float(sum(p.length for p in self.pieces))

    def sample(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Positions (n, 2) and compass headings (degrees) at arc lengths ``s`` (metres)."""
        s = np.clip(np.asarray(s, dtype=np.float64).reshape(-1), 0.0, self.length)
        ends = np.cumsum([p.length for p in self.pieces])
        which = np.minimum(np.searchsorted(ends, s, side="right"), len(self.pieces) - 1)
        xy, heading = np.empty((len(s), 2)), np.empty(len(s))
        for k, piece in enumerate(self.pieces):
            sel = which == k
            if sel.any():
                xy[sel], heading[sel] = piece.at(s[sel] - (ends[k] - piece.length))
        return xy, np.mod(np.degrees(heading), 360.0)


def smooth_path(waypoints, *, corner_radius: float = CORNER_RADIUS_M) -> SmoothPath:
    """The path through (x, y) ``waypoints`` with each corner rounded on ``corner_radius``
    metres: the arc is tangent to both runs, and its tangent points lie no further than half a
    run from the corner, so a tight corner between short runs gets a smaller radius."""
    pts = np.asarray(waypoints, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
        raise ValueError(f"waypoints must be at least two (x, y) points; got shape {pts.shape}")
    if not (isinstance(corner_radius, (int, float)) and math.isfinite(corner_radius) and corner_radius >= 0):
        raise ValueError(f"corner_radius={corner_radius!r} must be a finite number of metres >= 0")
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    if np.any(lengths == 0):
        raise ValueError("waypoints must not repeat a point (a zero-length segment has no heading)")
    unit = seg / lengths[:, None]
    headings = np.arctan2(unit[:, 0], unit[:, 1])
    pieces, radii, at = [], [], pts[0]
    for k in range(len(seg)):
        into = 0.0
        if k + 1 < len(seg):
            u, v = unit[k], unit[k + 1]
            angle = math.atan2(u[0] * v[1] - u[1] * v[0], float(u @ v))  # anticlockwise positive
            half_tan = math.tan(abs(angle) / 2)
            room = min(lengths[k], lengths[k + 1]) / 2
            radius = min(corner_radius, room / half_tan) if half_tan > 1e-12 else 0.0
            into = radius * half_tan
        run_start = at
        run = float(np.hypot(*(pts[k + 1] - unit[k] * into - run_start)))
        if run > 1e-12:
            pieces.append(_Piece(tuple(run_start), float(headings[k]), run, 0, 0.0))
        at = pts[k + 1] - unit[k] * into
        if k + 1 < len(seg):
            radii.append(float(radius))
            if radius > 1e-12:
                pieces.append(
                    _Piece(tuple(at), float(headings[k]), radius * abs(angle), -math.copysign(1, angle), float(radius))
                )
            at = pts[k + 1] + unit[k + 1] * into
    return SmoothPath(tuple(pieces), tuple(radii))
