"""The ant-route sweep's engine: every (route, resolution, model, navigator, start) of an
``AntRoutesSweep`` a cell, run in this process or as Dask tasks (``sim.sweep.driven``), one table out.

The parent reads the route files (from $SCENEFAM_ANTWORLD) and hands each route's walk (its
learned places and headings) to one task that renders them, so the workers need neither the data
nor a shared folder. A cell is keyed by everything its row depends on (the study's settings, the
route file's bytes, the start, the camera, the ant world's spec and the code), so a rerun computes
only what is missing, and the table is the same, byte for byte, however it was run.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
from pathlib import Path

from sim.codedigest import code_digest
from sim.io.files import write_csv
from sim.sweep import driven, resources
from sim.sweep.antroutes_cell import COLUMNS, WORLD, drive, run_cell, run_config
from sim.sweep.antroutes_spec import AntRoutesSweep
from sim.sweep.spec import MAX_CELLS

DATA = "SCENEFAM_ANTWORLD"
#: The ants' world at an ant's scale: 1.4 degrees a panorama pixel is finer than any view here.
CAMERA = {"face_size": 64, "width": 256, "height": 64}
OUTPUTS = (
    "sweep.json",
    "cells",
    "results.parquet",
    "results.csv",
    "summary.json",
    "summary.txt",
    "sweep.png",
    "timings.csv",
)


def route_files(folder) -> list[Path]:
    """The ant routes in BoB's folder, in the order ant1_route1, ant1_route2, ..., ant4_route1."""

    def key(p: Path):
        ant, route = p.stem.split("_")
        return (int(ant[3:]), int(route[5:]))

    files = sorted(Path(folder).glob("ant*_route*.bin"), key=key)
    if not files:
        raise ValueError(f"{folder} holds no ant routes (ant*_route*.bin); set {DATA} to BoB's antworld folder")
    return files


def data_folder() -> str:
    """The folder $SCENEFAM_ANTWORLD names, refused plainly where it is unset."""
    folder = os.environ.get(DATA)
    if not folder:
        raise ValueError(f"the ant-route study reads BoB's ant-world data: set {DATA} to its folder")
    return folder


def _code_version() -> str:
    """The code an ant-route cell's row comes from: the core, the agent and its sources, the cell."""
    return code_digest(
        "scenefam/*.py", "scenefam/models/*.py", "sim/agents/*.py", "sim/io/routes.py", "sim/sweep/antroutes_cell.py"
    )


def starts_beside(xy, headings, count: int, offset_m: float, free) -> list[tuple[tuple[float, float, float], float]]:
    """The route's first learned place, then places ``offset_m`` left and right of it, facing
    the route's way (``count`` of them), each with its offset."""
    out = [((float(xy[0, 0]), float(xy[0, 1]), float(headings[0])), 0.0)]
    for side in (-90.0, 90.0):
        b = math.radians(headings[0] + side)
        p = (float(xy[0, 0] + offset_m * math.sin(b)), float(xy[0, 1] + offset_m * math.cos(b)))
        if free(p):
            out.append(((*p, float(headings[0])), offset_m))
    return out[:count]


def antroutes_cells(study: AntRoutesSweep, files: list[Path], *, camera) -> tuple[list[dict], dict]:
    """Every cell of ``study`` over the route ``files``, in the table's order (route, resolution,
    model, navigator, start), and each route's walk (its learned places and headings), by name."""
    import worlds
    from scenefam.models import make_model
    from sim.agents.live_run import route_poses
    from sim.agents.sources import standing_room
    from sim.io.routes import read_route
    from sim.render.jobs import render_code_digest

    world = worlds.load_world(WORLD)
    free = standing_room(world)
    models = {name: make_model(name) for name in study.models}
    common = {
        "settings": {k: v for k, v in study.settings().items() if k not in ("routes", "starts")},
        "camera": camera.to_dict(),
        "world": world.spec_hash(),
        "code": {"cell": _code_version(), "render": render_code_digest()},
    }
    cells, walks = [], {}
    for path in files:
        route = read_route(path)
        sha = hashlib.sha256(path.read_bytes()).hexdigest()
        xy, headings = walks[path.stem] = route_poses(world, route, run_config())
        begins = starts_beside(xy, headings, study.starts, study.offset_m, free)
        for n in study.resolutions:
            for name in study.models:
                for navigator in study.navigators:
                    for k, (pose, offset) in enumerate(begins):
                        cell = {
                            "route": path.stem,
                            "route_sha": sha,
                            "length_m": round(route.length_m, 2),
                            "resolution": n,
                            "model": models[name].to_dict(),
                            "model_label": name,
                            "navigator": navigator,
                            "start": k,
                            "start_pose": list(pose),
                            "offset_m": offset,
                        }
                        blob = json.dumps({**common, "cell": cell}, sort_keys=True)
                        cells.append({**cell, "key": hashlib.sha256(blob.encode()).hexdigest()[:20]})
    if len(cells) > MAX_CELLS:
        raise ValueError(
            f"{study.source}: {len(files)} routes make {len(cells):,} runs, above the limit {MAX_CELLS:,} "
            "(sim.sweep.spec.MAX_CELLS); give fewer routes"
        )
    return cells, walks


def run_antroutes_sweep(
    study: AntRoutesSweep,
    out_dir,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    gl: str = "auto",
    camera=None,
    progress: bool = True,
    log=print,
) -> dict:
    """Run what is missing of ``study`` into ``out_dir`` and write its table and plot.

    ``scheduler``: None for a Dask LocalCluster of ``workers`` processes, a Dask scheduler's
    address (``tcp://host:8786``), or ``"serial"`` for this process alone. ``camera`` (a
    ``PanoramaCamera``; default ``CAMERA``) renders the walks and the agents' views. Returns a
    summary: the cells, those computed, the rows (in the table's order), the routes' names and
    the files written.
    """
    from sim.render.camera import PanoramaCamera
    from sim.sweep.antroutes_table import write_antroutes_results

    out = Path(out_dir)
    camera = camera or PanoramaCamera(**CAMERA)
    files = route_files(data_folder())[: study.routes or None]
    cells, walks = antroutes_cells(study, files, camera=camera)
    records, computed = driven.run_cells(
        cells,
        out,
        study=study,
        drive=functools.partial(drive, camera=camera, gl=gl),
        drive_input=lambda cell: walks[cell["route"]],
        run=functools.partial(run_cell, settings=study.settings(), camera=camera, gl=gl),
        close=resources.close,
        scheduler=scheduler,
        workers=workers,
        progress=progress,
        log=log,
    )
    rows = [r["row"] for r in records]
    names = [p.stem for p in files]
    files_written = write_antroutes_results(out, study, rows, names)
    timings = [
        (c["route"], c["resolution"], c["model_label"], c["navigator"], c["start"], r.get("seconds"))
        for c, r in zip(cells, records)
    ]
    write_csv(out / "timings.csv", ["route", "resolution", "model", "navigator", "start", "seconds"], timings)
    return {
        "cells": len(cells),
        "computed": computed,
        "rows": [dict(zip(COLUMNS, r)) for r in rows],
        "routes": names,
        "files": [*files_written, "timings.csv"],
    }
