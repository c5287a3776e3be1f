"""Routes recorded elsewhere: BoB robotics' route ``.bin`` (the real ant routes of the Seville ant
world) and a plain CSV, read as positions in metres with compass headings, and sampled as the
poses a drive along them would learn."""

from __future__ import annotations

import csv
import dataclasses
import io
from pathlib import Path

import numpy as np

from sim.io.inputs import regular_file

MAX_ROUTE_BYTES = 64 << 20  # 64 MiB: a million points of CSV
MAX_ROUTE_POINTS = 1_000_000
ROUTE_FORMATS = ("auto", "bob", "csv")
# A learned view faces the direction of travel, the route's own heading, or BoB's segment heading
# (``RecordedRoute.poses``).
HEADING_SOURCES = ("travel", "route", "bob")


@dataclasses.dataclass(frozen=True, eq=False)
class RecordedRoute:
    """A route as recorded: ``xy`` (n, 2) metres, ``headings`` (n,) compass degrees or None,
    and the file it came from."""

    xy: np.ndarray
    headings: np.ndarray | None
    source: str

    @property
    def length_m(self) -> float:
        return float(np.hypot(*np.diff(self.xy, axis=0).T).sum())

    def poses(
        self, *, every_m: float | None = None, every_points: int | None = None, headings: str = "travel"
    ) -> tuple[np.ndarray, np.ndarray]:
        """Places every ``every_m`` metres along the route from its start (its end last), or at
        every ``every_points``-th recorded point from the first (BoB's ``RouteArdin::load`` keeps
        every 10th; the end only where it falls on one), and the compass heading a view there
        faces: ``"travel"``, the direction from ``every_m / 2`` behind to ``every_m / 2`` ahead
        (so a recorded wobble finer than the spacing does not turn the view); ``"route"``, the
        recorded heading, interpolated on the circle; ``"bob"``, as BoB robotics'
        ``RouteArdin::load`` sets a waypoint's heading (Ardin et al. 2016): the direction to the
        next place rounded to the nearest 2 degrees (halves away from zero, as
        C++'s ``round``), and the last place facing north (BoB gives it heading 0)."""
        if headings not in HEADING_SOURCES:
            raise ValueError(f"headings={headings!r} is not allowed; choose one of: {', '.join(HEADING_SOURCES)}")
        if headings == "route" and self.headings is None:
            raise ValueError(f"{self.source} records no headings; use headings='travel'")
        if (every_m is None) == (every_points is None):
            raise ValueError(f"give every_m or every_points, one of them; got {every_m!r} and {every_points!r}")
        if every_points is not None:
            if isinstance(every_points, bool) or not isinstance(every_points, int) or every_points < 1:
                raise ValueError(f"every_points={every_points!r} must be a whole number of recorded points >= 1")
            if headings != "bob":
                raise ValueError(f"every_points places face BoB's segment headings (headings='bob'), not {headings!r}")
            places = self.xy[::every_points]
            if len(places) < 2:
                raise ValueError(
                    f"every_points={every_points} keeps {len(places)} of {self.source}'s points; a route needs two"
                )
            return places, bob_headings(places)
        if not (isinstance(every_m, (int, float)) and every_m > 0):
            raise ValueError(f"every_m={every_m!r} must be a positive length in metres")
        step = np.hypot(*np.diff(self.xy, axis=0).T)
        keep = np.concatenate([[True], step > 0])  # a repeated point has no direction
        xy, s = self.xy[keep], np.concatenate([[0.0], np.cumsum(step[step > 0])])
        at = np.arange(0.0, s[-1], every_m)
        if s[-1] - at[-1] > 1e-9:
            at = np.append(at, s[-1])

        def place(arc):
            return np.column_stack([np.interp(arc, s, xy[:, 0]), np.interp(arc, s, xy[:, 1])])

        out = place(at)
        if headings == "bob":
            return out, bob_headings(out)
        if headings == "travel":
            d = place(np.minimum(at + every_m / 2, s[-1])) - place(np.maximum(at - every_m / 2, 0.0))
            bearing = np.degrees(np.arctan2(d[:, 0], d[:, 1]))
        else:
            f = np.radians(self.headings[keep])
            bearing = np.degrees(np.arctan2(np.interp(at, s, np.sin(f)), np.interp(at, s, np.cos(f))))
        return out, np.mod(bearing, 360.0)


def bob_headings(xy) -> np.ndarray:
    """Compass headings of waypoints ``xy`` (n, 2) as ``RouteArdin::load`` computes them: segment
    i's angle clockwise from east, ``atan2(y[i] - y[i+1], x[i+1] - x[i])``, rounded to 2 degrees
    and turned to a bearing (90 + it); the last waypoint faces 0."""
    xy = np.asarray(xy, np.float64)
    d = np.diff(xy, axis=0)
    clockwise_from_east = np.degrees(np.arctan2(-d[:, 1], d[:, 0]))
    half = clockwise_from_east * 0.5
    rounded = np.sign(half) * np.floor(np.abs(half) + 0.5) * 2.0
    return np.mod(np.append(90.0 + rounded, 0.0), 360.0)


def read_route(path, *, format: str = "auto") -> RecordedRoute:
    """A route file: BoB's ``.bin`` (little-endian float64, column-major [X(n), Y(n), heading(n)],
    X and Y in centimetres, heading in degrees anticlockwise from +x, the direction of travel)
    or a CSV of ``x, y[, heading]`` in metres and compass degrees (a header line is allowed).
    Every problem is a ValueError naming the file."""
    if format not in ROUTE_FORMATS:
        raise ValueError(f"route format {format!r} is not known; choose one of: {', '.join(ROUTE_FORMATS)}")
    p = regular_file(path, "route file", max_bytes=MAX_ROUTE_BYTES)
    kind = format if format != "auto" else {".bin": "bob", ".csv": "csv", ".txt": "csv"}.get(p.suffix.lower())
    if kind is None:
        raise ValueError(f"route file {p}: suffix {p.suffix!r} names no route format (.bin for BoB's, .csv)")
    xy, headings = _read_bob(p) if kind == "bob" else _read_csv(p)
    if len(xy) < 2:
        raise ValueError(f"route file {p}: {len(xy)} point(s); a route needs at least two")
    if len(xy) > MAX_ROUTE_POINTS:
        raise ValueError(f"route file {p}: {len(xy):,} points, above the limit {MAX_ROUTE_POINTS:,}")
    bad = ~np.isfinite(xy).all(axis=1) | (~np.isfinite(headings) if headings is not None else False)
    if bad.any():
        raise ValueError(f"route file {p}: point {int(np.argmax(bad)) + 1} has a NaN or infinite value")
    if not (np.hypot(*np.diff(xy, axis=0).T) > 0).any():
        raise ValueError(f"route file {p}: every point is the same place; a route must go somewhere")
    return RecordedRoute(xy, headings, str(p))


def _read_bob(p: Path) -> tuple[np.ndarray, np.ndarray]:
    size = p.stat().st_size
    if size % 24:
        raise ValueError(
            f"route file {p}: {size:,} bytes is not 3 x 8 x n (X, Y and heading as float64); it may be truncated"
        )
    data = np.fromfile(p, dtype="<f8").reshape(3, -1)
    return np.column_stack([data[0], data[1]]) / 100.0, np.mod(90.0 - data[2], 360.0)


def _read_csv(p: Path) -> tuple[np.ndarray, np.ndarray | None]:
    try:
        text = p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"route file {p}: not UTF-8 text (byte {exc.start})") from None
    rows = [r for r in csv.reader(io.StringIO(text)) if r and any(c.strip() for c in r)]
    if rows and not _numeric(rows[0][0]):
        header = [c.strip().lower() for c in rows[0]]
        if header[:2] != ["x", "y"] or header[2:] not in ([], ["heading"]):
            raise ValueError(f"route file {p}: the header {rows[0]} must be x,y or x,y,heading")
        rows = rows[1:]
    if not rows:
        raise ValueError(f"route file {p} holds no points; a route needs at least two 'x,y' lines")
    widths = {len(r) for r in rows}
    if rows and (len(widths) != 1 or widths.pop() not in (2, 3)):
        raise ValueError(f"route file {p}: every line must hold x,y or every line x,y,heading")
    try:
        values = np.array([[float(c) for c in r] for r in rows], np.float64).reshape(len(rows), -1)
    except ValueError:
        line = next(k for k, r in enumerate(rows) if not all(_numeric(c) for c in r))
        raise ValueError(
            f"route file {p}: line {line + 1} holds something that is not a number: {rows[line]}"
        ) from None
    headings = np.mod(values[:, 2], 360.0) if values.shape[1] == 3 else None
    return values[:, :2], headings


def _numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
