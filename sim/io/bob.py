"""Import and export of the image-database layout of the BoB robotics / navbench tools: a
folder of PNGs plus ``database_entries.csv`` ("X [mm], Y [mm], Z [mm], Heading [degrees],
Filename", and "Grid X, Grid Y, Grid Z" for grid databases). Headings are written as they
are here: compass degrees, 0 along +y, clockwise."""

from __future__ import annotations

import csv
from pathlib import Path

import cv2
import numpy as np

from sim.io.files import atomic_path, write_text
from sim.io.inputs import regular_file
from sim.io.survey_file import COLUMNS, SurveyFile, SurveyFileError, write_survey_file

ENTRIES = "database_entries.csv"
MAX_ENTRIES_BYTES = 100_000_000  # a million entries
ROUTE_HEADER = ["X [mm]", "Y [mm]", "Z [mm]", "Heading [degrees]", "Filename"]
GRID_HEADER = ROUTE_HEADER + ["Grid X", "Grid Y", "Grid Z"]


def export_bob(landscape: SurveyFile, folder) -> Path:
    """Write every panorama as a PNG and the entries CSV (grid columns for surveys). A corrupt
    landscape is refused before anything is written."""
    landscape.verify()
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    nodes = landscape.nodes
    grid = landscape.kind == "survey"
    rows = []
    for i in range(len(landscape)):
        name = f"image_{i:05d}.png"
        ok, buf = cv2.imencode(".png", landscape.panoramas[i])
        if not ok:
            raise RuntimeError(f"could not encode panorama {i} as PNG")
        with atomic_path(out / name) as tmp:
            tmp.write_bytes(buf.tobytes())
        row = [
            f"{nodes['x'][i] * 1000:.3f}",
            f"{nodes['y'][i] * 1000:.3f}",
            f"{nodes['z'][i] * 1000:.3f}",
            f"{nodes['heading'][i]:.6f}",
            name,
        ]
        if grid:
            row += [str(int(nodes["point"][i]) - 1), str(int(nodes["transect"][i]) - 1), "0"]
        rows.append(", ".join(row))
    write_text(out / ENTRIES, "\n".join([", ".join(GRID_HEADER if grid else ROUTE_HEADER), *rows]) + "\n")
    return out


def import_bob(folder, out_path, *, metadata: dict | None = None) -> Path:
    """Read a BoB image database into a survey file (a survey if it has grid columns)."""
    folder = Path(folder)
    entries = folder / ENTRIES
    if not entries.exists():
        raise SurveyFileError(f"{folder}: no {ENTRIES} (not a BoB image database)")
    try:
        regular_file(entries, "BoB entries", max_bytes=MAX_ENTRIES_BYTES, inside=folder)
    except ValueError as exc:
        raise SurveyFileError(str(exc)) from None
    with open(entries, newline="") as fh:
        reader = csv.reader(fh, skipinitialspace=True)
        header = [h.strip() for h in next(reader)]
        if header[:5] != ROUTE_HEADER:
            raise SurveyFileError(f"{entries}: header {header} does not start with {ROUTE_HEADER}")
        rows = [[c.strip() for c in r] for r in reader if r]
    grid = header[5:8] == GRID_HEADER[5:]
    images, root = [], folder.resolve()
    for line, r in enumerate(rows, start=2):
        if len(r) < len(ROUTE_HEADER):
            raise SurveyFileError(
                f"{entries}: line {line} has {len(r)} fields; a row needs {len(ROUTE_HEADER)} "
                f"({', '.join(ROUTE_HEADER)})"
            )
        image = folder / r[4]
        # the database's own images only: no absolute paths, nothing outside its folder, no devices
        if (
            Path(r[4]).is_absolute()
            or not image.resolve().is_relative_to(root)
            or (image.exists() and not image.is_file())
        ):
            raise SurveyFileError(f"{entries}: line {line}: image {r[4]!r} is not a file inside {folder}")
        img = cv2.imread(str(image), cv2.IMREAD_GRAYSCALE)
        if img is None:
            raise SurveyFileError(f"{image}: missing or not an image")
        images.append(img)
    if not images:
        raise SurveyFileError(f"{entries}: no rows below the header (an empty database)")
    if len({im.shape for im in images}) > 1:
        raise SurveyFileError(f"{folder}: images differ in size; a landscape needs one size")
    try:
        num = np.array([[float(v) for v in r[:4]] for r in rows]).reshape(-1, 4)
    except ValueError as exc:
        raise SurveyFileError(f"{entries}: a position or heading is not a number ({exc})") from None
    n = len(rows)
    nodes = {
        "x": num[:, 0] / 1000,
        "y": num[:, 1] / 1000,
        "z": num[:, 2] / 1000,
        "heading": num[:, 3],
        "time": np.full(n, np.nan),
        "direction": np.zeros(n, np.int8),
        "point": np.zeros(n, np.int32),
        "transect": np.zeros(n, np.int32),
    }
    meta = {
        "world": {},
        "world_hash": "",
        "world_name": folder.name,
        "renderer": "imported",
        "gl": "",
        "camera": {},
        "source": f"BoB image database {folder.name}",
        **(metadata or {}),
    }
    if grid:
        gxy = np.array([[int(r[5]), int(r[6])] for r in rows])
        nodes["point"], nodes["transect"] = gxy[:, 0] + 1, gxy[:, 1] + 1
        pitch = _grid_pitch(nodes["x"], nodes["point"])
        first = np.argmin(nodes["point"] + nodes["transect"] * 10**6)
        origin = [
            float(nodes["x"][first] - (nodes["point"][first] - 1) * pitch),
            float(nodes["y"][first] - (nodes["transect"][first] - 1) * pitch),
        ]
        meta["lattice"] = {"pitch": pitch, "origin": origin}
    for c, dtype in COLUMNS.items():
        nodes[c] = np.asarray(nodes[c], dtype)
    write_survey_file(out_path, np.stack(images), nodes, kind="survey" if grid else "trajectory", metadata=meta)
    return Path(out_path)


def _grid_pitch(x: np.ndarray, point: np.ndarray) -> float:
    span = point.max() - point.min()
    if span == 0:
        return 0.127
    return float(round((x[np.argmax(point)] - x[np.argmin(point)]) / span, 6))
