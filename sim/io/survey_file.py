"""SurveyFile files: one HDF5 file per survey or trajectory.

HDF5 because one self-contained file is easy to move, is read by MATLAB, Python and Julia
alike, and holds chunked, compressed panoramas with their table and metadata; a survey in
progress lives beside it in per-chunk files, so the HDF5 file itself is written once, whole,
under a temporary name and renamed (no half-written file, and byte-identical reruns).

Layout: ``/panoramas`` (n, H, W) uint8, one chunk per panorama; ``/nodes/<column>`` for
transect, point (0 on trajectories), x, y, z (m), heading (compass degrees), time (s; NaN on
surveys), direction (0 forward, 1 back); attributes ``format``, ``version``, ``kind``, ``world``
(the spec as JSON), ``world_hash``, ``renderer``, ``gl``, ``camera`` (JSON), ``versions`` (JSON).

A survey at several camera heights (a 3-D lattice: transect, point, level) stores each level as
a block of rows with its ``z``; it is opened one level at a time (``open_survey_file(path, height=)``).
"""

from __future__ import annotations

import dataclasses
import io
import json
import os
import re
import zlib
from pathlib import Path

import numpy as np

from scenefam.budget import BudgetError, check_bytes
from scenefam.errors import ScenefamError
from scenefam.lattice import Lattice
from scenefam.sensor import PANORAMA_ELEVATION_DEG
from sim.io.files import atomic_path
from sim.io.inputs import regular_file

FORMAT = "scenefam-landscape"
VERSION = 1
COLUMNS = {
    "transect": np.int32,
    "point": np.int32,
    "x": np.float64,
    "y": np.float64,
    "z": np.float64,
    "heading": np.float64,
    "time": np.float64,
    "direction": np.int8,
}
KINDS = ("survey", "trajectory")


class SurveyFileError(ScenefamError, ValueError):
    """A file that is not a complete scenefam survey file, with what is wrong."""


DEFLATE_LEVEL = 4  # the file's gzip filter, as h5py applies it to each panorama (one chunk each)


@dataclasses.dataclass(frozen=True)
class DeflatedPanoramas:
    """Panoramas (n, height, width) uint8 compressed one by one as the file stores them
    (``deflate_panoramas``): render workers compress, the parent writes the bytes as they are."""

    shape: tuple[int, int, int]
    chunks: tuple[bytes, ...]


def deflate_panoramas(panoramas: np.ndarray) -> DeflatedPanoramas:
    """``panoramas`` as the file's gzip filter would compress them: the same bytes."""
    panoramas = np.ascontiguousarray(panoramas)
    return DeflatedPanoramas(panoramas.shape, tuple(zlib.compress(p.tobytes(), DEFLATE_LEVEL) for p in panoramas))


def write_survey_file(
    path, panoramas: np.ndarray | DeflatedPanoramas, nodes: dict, *, kind: str, metadata: dict
) -> None:
    """Write a survey file atomically. ``nodes`` maps every column of COLUMNS to an array;
    ``panoramas`` is an array, or ``DeflatedPanoramas`` (the same file, byte for byte)."""
    import h5py

    if kind not in KINDS:
        raise ValueError(f"kind={kind!r} is not allowed; choose one of: {', '.join(KINDS)}")
    if not isinstance(panoramas, DeflatedPanoramas):
        panoramas = np.asarray(panoramas)
        if panoramas.ndim != 3 or panoramas.dtype != np.uint8:
            raise ValueError(f"panoramas must be (n, height, width) uint8; got {panoramas.shape} {panoramas.dtype}")
        panoramas = deflate_panoramas(panoramas)
    shape = panoramas.shape
    if len(shape) != 3 or len(panoramas.chunks) != shape[0]:
        raise ValueError(f"deflated panoramas of shape {shape} hold {len(panoramas.chunks)} chunks")
    n = shape[0]
    missing = set(COLUMNS) - set(nodes)
    if missing:
        raise ValueError(f"nodes lacks columns {sorted(missing)}")
    # The file is built in memory and written with plain file I/O: a full disk then raises an
    # ordinary OSError (ENOSPC) here, where libhdf5 writing to the disk itself could crash.
    buffer = io.BytesIO()
    with h5py.File(buffer, "w", track_order=False) as f:
        # Each panorama is one chunk, written as compressed already: the bytes the gzip filter
        # would write, without a second pass in this process.
        dataset = f.create_dataset(
            "panoramas",
            shape=shape,
            dtype=np.uint8,
            chunks=(1, *shape[1:]),
            compression="gzip",
            compression_opts=DEFLATE_LEVEL,
            shuffle=False,
            track_times=False,
        )
        for i, chunk in enumerate(panoramas.chunks):
            dataset.id.write_direct_chunk((i, 0, 0), chunk)
        group = f.create_group("nodes", track_order=False)
        for name, dtype in COLUMNS.items():
            column = np.asarray(nodes[name], dtype=dtype)
            if column.shape != (n,):
                raise ValueError(f"nodes[{name!r}] has shape {column.shape}; expected ({n},)")
            group.create_dataset(name, data=column, track_times=False)
        attrs = {"format": FORMAT, "version": VERSION, "kind": kind, "count": n}
        for key, value in sorted({**metadata, **attrs}.items()):
            f.attrs[key] = value if isinstance(value, (int, float, str)) else json.dumps(value, sort_keys=True)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(buffer.getbuffer())
            fh.flush()
            os.fsync(fh.fileno())


HEIGHT_TOLERANCE_M = 1e-6


class SurveyFile:
    """An open survey file: ``panoramas`` is read lazily (an h5py dataset), ``nodes`` and
    ``metadata`` are loaded. Use as a context manager, or call ``close()``. A survey at several
    heights is opened at one of them, ``height`` (metres; ``heights`` lists them all); a file of
    one height opens at it whatever ``height`` is None."""

    def __init__(self, path, *, height: float | None = None):
        import h5py

        self.path = Path(path)
        self._height = height
        try:
            regular_file(self.path, "landscape")
        except ValueError as exc:
            raise SurveyFileError(str(exc)) from None
        try:
            self._file = h5py.File(self.path, "r")
        except OSError as exc:
            raise SurveyFileError(
                f"{self.path}: not a readable HDF5 file (truncated, or not a landscape): {exc}"
            ) from None
        try:
            self._check()
        except SurveyFileError:
            self._file.close()
            raise

    def _check(self) -> None:
        f, where = self._file, self.path
        if f.attrs.get("format") != FORMAT:
            raise SurveyFileError(
                f"{where}: not a scenefam survey file (format attribute is {f.attrs.get('format')!r})"
            )
        if int(f.attrs.get("version", -1)) != VERSION:
            raise SurveyFileError(
                f"{where}: landscape version {f.attrs.get('version')} is not supported (this is {VERSION})"
            )
        for name in ["panoramas", *(f"nodes/{c}" for c in COLUMNS)]:
            if name not in f:
                raise SurveyFileError(f"{where}: dataset {name!r} is missing")
        n = int(f.attrs["count"])
        if f["panoramas"].shape[0] != n or any(f[f"nodes/{c}"].shape != (n,) for c in COLUMNS):
            raise SurveyFileError(f"{where}: holds {f['panoramas'].shape[0]} panoramas for {n} nodes (truncated?)")
        # Declared shapes cost nothing to write: what is read is checked against what is stored.
        try:
            check_bytes(
                n * sum(np.dtype(t).itemsize for t in COLUMNS.values()),
                what=f"{where}: its node table of {n:,} nodes",
            )
        except BudgetError as exc:
            raise SurveyFileError(str(exc)) from None
        stored = f["panoramas"].id.get_num_chunks()
        if stored != n:
            raise SurveyFileError(
                f"{where}: declares {n:,} panoramas but stores {stored:,} (each is written as one chunk); "
                "the file is incomplete or not a landscape"
            )
        self.kind = str(f.attrs["kind"])
        nodes = {c: f[f"nodes/{c}"][()] for c in COLUMNS}
        self.metadata = {k: _decode(v, where, k) for k, v in f.attrs.items()}
        rows = slice(0, n)
        self.heights: tuple[float, ...] = ()
        if self.kind == "survey" and n:
            self.heights = _levels(nodes["z"])
            rows = self._level_rows(nodes["z"])
        self.nodes = {c: v[rows] for c, v in nodes.items()}
        self.panoramas = _Panoramas(f["panoramas"], self.path, rows)

    def _level_rows(self, z: np.ndarray) -> slice:
        """The rows of the level asked for: a survey of one height is that level whatever is asked."""
        if len(self.heights) == 1 and self._height is None:
            return slice(0, len(z))
        listed = ", ".join(f"{h:g}" for h in self.heights)
        if self._height is None:
            raise SurveyFileError(
                f"{self.path}: a survey at {len(self.heights)} camera heights ({listed} m): give height, one of them"
            )
        at = np.flatnonzero(np.abs(z - float(self._height)) <= HEIGHT_TOLERANCE_M)
        if not len(at):
            raise SurveyFileError(f"{self.path}: height={self._height} m is not one of its camera heights ({listed} m)")
        if at[-1] - at[0] + 1 != len(at):
            raise SurveyFileError(f"{self.path}: the nodes at height {self._height} m are not one block of rows")
        return slice(int(at[0]), int(at[-1]) + 1)

    @property
    def height(self) -> float | None:
        """The camera height of the opened level (a survey), or None (a trajectory)."""
        return float(self.nodes["z"][0]) if self.kind == "survey" and len(self.nodes["z"]) else None

    def __len__(self) -> int:
        return len(self.panoramas)

    def verify(self, *, block: int = 256) -> None:
        """Read every panorama (every compressed chunk) and raise SurveyFileError at the first one
        that cannot be read: opening a file checks only its structure."""
        for start in range(0, len(self), block):
            try:
                self.panoramas[start : start + block]
            except (OSError, ValueError, RuntimeError) as exc:
                raise SurveyFileError(
                    f"{self.path}: panoramas {start}..{min(start + block, len(self)) - 1} cannot be "
                    f"read (the file is corrupt: {exc})"
                ) from None

    @property
    def elevation_deg(self) -> tuple[float, float]:
        """The elevation band the panoramas cover (the camera's), for the sensor's lens."""
        band = (self.metadata.get("camera") or {}).get("elevation_deg", PANORAMA_ELEVATION_DEG)
        return (float(band[0]), float(band[1]))

    def lattice(self) -> Lattice:
        """The survey lattice of a survey file (its nodes in file order)."""
        if self.kind != "survey":
            raise SurveyFileError(f"{self.path}: a {self.kind} file has no lattice")
        grid = self.metadata.get("lattice")
        try:
            return Lattice(
                self.nodes["transect"],
                self.nodes["point"],
                pitch=float(grid["pitch"]),
                origin=(float(grid["origin"][0]), float(grid["origin"][1])),
            )
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            raise SurveyFileError(
                f"{self.path}: its lattice metadata {grid!r} is not a pitch and an origin, or its "
                f"nodes are not a lattice ({exc})"
            ) from None

    def close(self) -> None:
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


MAX_ATTRIBUTE_DEPTH = 64  # JSON nesting of a metadata attribute: a world spec needs a handful


def _decode(value, where: Path, name: str):
    if isinstance(value, bytes):
        value = value.decode(errors="replace")
    if isinstance(value, str) and value[:1] in ("{", "["):
        depth = _nesting(value)
        if depth > MAX_ATTRIBUTE_DEPTH:
            raise SurveyFileError(
                f"{where}: its attribute {name!r} nests JSON {depth} deep, above the limit {MAX_ATTRIBUTE_DEPTH}"
            )
        try:
            return json.loads(value)
        except ValueError as exc:
            raise SurveyFileError(f"{where}: its attribute {name!r} is not valid JSON ({exc})") from None
    if isinstance(value, np.generic):
        return value.item()
    return value


def _nesting(text: str) -> int:
    """How deep brackets nest in JSON ``text``, counting none inside strings."""
    brackets = re.sub(r'"(?:\\.|[^"\\])*"', "", text)
    steps = np.frombuffer(brackets.encode(), np.uint8)
    change = (steps == ord("[")) | (steps == ord("{"))
    change = change.astype(np.int64) - ((steps == ord("]")) | (steps == ord("}")))
    return int(np.cumsum(change).max(initial=0))


class _Panoramas:
    """The panoramas dataset, read lazily; a damaged chunk is an error naming the file."""

    def __init__(self, dataset, path: Path, rows: slice):
        self._dataset, self._path, self._start = dataset, path, rows.start
        self.shape, self.dtype = (rows.stop - rows.start, *dataset.shape[1:]), dataset.dtype

    def __len__(self) -> int:
        return self.shape[0]

    def __getitem__(self, key):
        n = self.shape[0]
        if key is Ellipsis or (isinstance(key, tuple) and not key):
            key = slice(None)
        try:
            if isinstance(key, slice):
                start, stop, step = key.indices(n)
                return self._dataset[self._start + start : self._start + max(start, stop) : step]
            if isinstance(key, (int, np.integer)):
                if not -n <= key < n:
                    raise IndexError(f"panorama {key} is out of range for {n}")
                return self._dataset[self._start + int(key) % n]
            index = np.asarray(key)
            if index.dtype == bool:
                index = np.flatnonzero(index)
            return self._dataset[self._start + index.astype(np.int64)] if len(index) else self._dataset[0:0]
        except OSError as exc:
            raise SurveyFileError(f"{self._path}: its panoramas cannot be read (a damaged file?): {exc}") from None


def _levels(z) -> tuple[float, ...]:
    """The distinct camera heights of a node table's ``z`` column, to the micrometre, lowest first."""
    return tuple(float(h) for h in np.unique(np.round(z, 6)))


def survey_heights(path) -> tuple[float, ...]:
    """The camera heights of a survey file's levels (one for most surveys; none for a trajectory)."""
    import h5py

    try:
        f = h5py.File(regular_file(Path(path), "landscape"), "r")
    except OSError as exc:
        raise SurveyFileError(f"{path}: not a readable HDF5 file: {exc}") from None
    with f:
        if f.attrs.get("kind") != "survey" or "nodes/z" not in f:
            return ()
        return _levels(f["nodes/z"][()])


def open_survey_file(path, *, height: float | None = None) -> SurveyFile:
    """Open a survey file (at camera ``height``, for a survey at several heights)."""
    return SurveyFile(path, height=height)


def survey_id(path) -> str:
    """What a survey file's panoramas are known by: the render job that wrote them, else (a file
    imported, with no job) its world's spec hash."""
    with open_survey_file(path) as land:
        return str(land.metadata.get("job") or land.metadata.get("world_hash"))
