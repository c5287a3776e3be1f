"""Cells that share a drive (a route's views and panoramas, rendered once): computed in this
process or as Dask tasks, each cell's record written once and atomically, the live and the
ant-route sweeps alike (``sim.sweep.live_engine``, ``sim.sweep.antroutes_engine``)."""

from __future__ import annotations

import json
import time
from pathlib import Path

from sim.io.files import write_json


def missing(cells: list[dict], cells_dir: Path) -> list[dict]:
    """The cells of ``cells`` whose record is not in ``cells_dir`` (written whole, by rename)."""
    return [c for c in cells if not (cells_dir / f"{c['key']}.json").exists()]


def compute(todo: list[dict], cells_dir: Path, *, name: str, drive, drive_input, run, close, client, progress: bool):
    """Compute every cell of ``todo`` into ``cells_dir/KEY.json`` (its row and the seconds it took).

    The cells of one ``cell["route"]`` share one drive, ``drive(drive_input(cell))``; a cell's row
    is ``run(cell, driven)``. ``drive`` and ``run`` are top-level functions (or partials of them),
    so a Dask worker can take them; ``client`` None computes here and then calls ``close`` (this
    process's renderers)."""
    from tqdm import tqdm

    if client is None:
        done = _serial(todo, drive, drive_input, run, close)
    else:
        done = _dask(client, todo, drive, drive_input, run)
    with tqdm(total=len(todo), desc=f"sweep {name}", unit="cell", disable=not progress or not todo) as bar:
        for cell, (row, seconds) in done:
            write_json(cells_dir / f"{cell['key']}.json", {"key": cell["key"], "row": row, "seconds": seconds})
            bar.update()


def records(cells: list[dict], cells_dir: Path) -> list[dict]:
    """Each cell's record, in the order of ``cells``."""
    return [json.loads((cells_dir / f"{c['key']}.json").read_text()) for c in cells]


def timed(run, cell: dict, driven: dict) -> tuple[list, float]:
    """Task: ``run(cell, driven)`` and the seconds it took (kept beside the row, out of the table)."""
    start = time.perf_counter()
    row = run(cell, driven)
    return row, round(time.perf_counter() - start, 3)


def _by_route(todo: list[dict]) -> dict[str, list[dict]]:
    routes: dict[str, list[dict]] = {}
    for cell in todo:
        routes.setdefault(cell["route"], []).append(cell)
    return routes


def _serial(todo, drive, drive_input, run, close):
    """(cell, (row, seconds)) for each cell of ``todo``, computed here, one route's drive at a time."""
    try:
        for cells in _by_route(todo).values():
            driven = drive(drive_input(cells[0]))
            for cell in cells:
                yield cell, timed(run, cell, driven)
    finally:
        close()


def _dask(client, todo, drive, drive_input, run):
    """(cell, (row, seconds)) for each cell of ``todo`` as it finishes on the cluster."""
    from distributed import as_completed

    futures = {}
    for cells in _by_route(todo).values():
        driven = client.submit(drive, drive_input(cells[0]), key=f"drive-{cells[0]['key']}", pure=False)
        for cell in cells:
            futures[client.submit(timed, run, cell, driven, key=f"cell-{cell['key']}", pure=False)] = cell
    for future in as_completed(futures):
        yield futures[future], future.result()  # raises the task's own error, with its traceback
