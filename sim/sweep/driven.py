"""The cells of the live, ant-route and models sweeps (``sim.sweep.live_engine``,
``antroutes_engine``, ``models_engine``): those still missing computed in this process or as Dask
tasks, each cell's record written once and atomically. Cells may share a drive (a route's views
and panoramas, rendered once) that a task makes and their tasks take as input."""

from __future__ import annotations

import json
import time
from pathlib import Path

from sim.io.files import write_json
from sim.sweep.cluster import SERIAL, connect, disconnect


def run_cells(
    cells: list[dict],
    out: Path,
    *,
    study,
    run,
    close,
    drive=None,
    drive_input=None,
    scheduler: str | None,
    workers: int | None,
    progress: bool,
    log,
) -> tuple[list[dict], int]:
    """Compute what is missing of ``cells`` into ``out/cells/KEY.json`` and return every cell's
    record (its ``row`` and the ``seconds`` it took), in the order of ``cells``, and how many were
    computed.

    A cell's row is ``run(cell)``, or ``run(cell, driven)`` where the cells of one
    ``cell["route"]`` share the drive ``drive(drive_input(cell))``. ``run`` and ``drive`` are
    top-level functions (or partials of them), so a Dask worker can take them. ``scheduler``:
    None for a Dask LocalCluster of ``workers`` processes, a Dask scheduler's address, or
    ``"serial"`` for this process, which then calls ``close`` (its renderers) at the end. ``study``
    is written as ``out/sweep.json``."""
    cells_dir = out / "cells"
    todo = [c for c in cells if not (cells_dir / f"{c['key']}.json").exists()]  # written whole, by rename
    # connect before anything is written: a scheduler that does not answer leaves no folder
    client = connect(scheduler, workers, log) if todo and scheduler != SERIAL else None
    try:
        cells_dir.mkdir(parents=True, exist_ok=True)
        write_json(out / "sweep.json", study.to_dict())
        log(f"sweep {study.name}: {len(todo)} of {len(cells)} cells to compute ({len(cells) - len(todo)} done)")
        if client is None:
            done = _serial(todo, run, close, drive, drive_input)
        else:
            done = _dask(client, todo, run, drive, drive_input)
        _write(done, cells_dir, study.name, len(todo), progress)
    finally:
        if client is not None:
            disconnect(client)
    return [json.loads((cells_dir / f"{c['key']}.json").read_text()) for c in cells], len(todo)


def timed(run, cell: dict, *driven) -> tuple[list, float]:
    """Task: ``run(cell, *driven)`` and the seconds it took (kept beside the row, out of the table)."""
    start = time.perf_counter()
    row = run(cell, *driven)
    return row, round(time.perf_counter() - start, 3)


def _write(done, cells_dir: Path, name: str, total: int, progress: bool) -> None:
    from tqdm import tqdm

    with tqdm(total=total, desc=f"sweep {name}", unit="cell", disable=not progress or not total) as bar:
        for cell, (row, seconds) in done:
            write_json(cells_dir / f"{cell['key']}.json", {"key": cell["key"], "row": row, "seconds": seconds})
            bar.update()


def _groups(todo: list[dict], drive) -> list[list[dict]]:
    """The cells that share a drive (one route's), or each cell alone where there is none."""
    if drive is None:
        return [[cell] for cell in todo]
    routes: dict[str, list[dict]] = {}
    for cell in todo:
        routes.setdefault(cell["route"], []).append(cell)
    return list(routes.values())


def _serial(todo, run, close, drive, drive_input):
    """(cell, (row, seconds)) for each cell of ``todo``, computed here, one route's drive at a time."""
    try:
        for cells in _groups(todo, drive):
            driven = () if drive is None else (drive(drive_input(cells[0])),)
            for cell in cells:
                yield cell, timed(run, cell, *driven)
    finally:
        close()


def _dask(client, todo, run, drive, drive_input):
    """(cell, (row, seconds)) for each cell of ``todo`` as it finishes on the cluster."""
    from distributed import as_completed

    futures = {}
    for cells in _groups(todo, drive):
        driven = ()
        if drive is not None:
            driven = (client.submit(drive, drive_input(cells[0]), key=f"drive-{cells[0]['key']}", pure=False),)
        for cell in cells:
            futures[client.submit(timed, run, cell, *driven, key=f"cell-{cell['key']}", pure=False)] = cell
    for future in as_completed(futures):
        yield futures[future], future.result()  # raises the task's own error, with its traceback
