"""The live sweep's engine: every (route, start, resolution, agent) of a ``LiveSweep`` a cell, run
in this process or as Dask tasks, each written once and atomically, one table out.

A route's drive (its views and their panoramas) is one task that its cells take as input, so a
cluster needs no shared folder for it; a cell renders with its worker's own renderer. Lattice
agents step on a lab_corridor survey file: the one given, or one rendered into
``DIR/landscapes/``. A cell is keyed by everything its row depends on (the study's settings, its
route, start, resolution and agent, the camera, the world, the survey and the code), so a rerun
computes only what is missing, and the table is the same, byte for byte, however it was run.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from pathlib import Path

from sim.codedigest import code_digest
from sim.io.files import write_csv
from sim.io.survey_file import survey_id as file_id
from sim.sweep import driven, resources
from sim.sweep.live_cell import COLUMNS, WORLD, drive, random_routes, run_cell, starts_off
from sim.sweep.live_spec import LiveSweep
from sim.sweep.live_table import write_live_results

OUTPUTS = (
    "sweep.json",
    "landscapes",
    "cells",
    "results.parquet",
    "results.csv",
    "summary.json",
    "summary.txt",
    "sweep.png",
    "timings.csv",
)


def _code_version() -> str:
    """The code a live cell's row comes from: the core, the agent and its sources, the cell."""
    return code_digest("scenefam/*.py", "scenefam/models/*.py", "sim/agents/*.py", "sim/sweep/live_cell.py")


def live_cells(study: LiveSweep, *, camera, survey_id: str | None) -> list[dict]:
    """Every cell of ``study``, in the table's order (route, resolution, agent, start): its route,
    start and key. ``survey_id`` names the survey the lattice agents step on."""
    import worlds
    from sim.agents.sources import standing_room
    from sim.render.jobs import render_code_digest

    world = worlds.load_world(WORLD)
    free = standing_room(world)
    common = {
        "settings": {k: v for k, v in study.settings().items() if k not in ("routes", "starts")},
        "camera": camera.to_dict(),
        "world": world.spec_hash(),
        "code": {"cell": _code_version(), "render": render_code_digest()},
    }
    cells = []
    for r, waypoints in enumerate(random_routes(world, study.routes, seed=study.seed)):
        begins = [s for s in starts_off(waypoints, study.starts) if free(s[:2])]
        length = round(float(sum(math.dist(a, b) for a, b in zip(waypoints, waypoints[1:]))), 2)
        for n in study.resolutions:
            for agent in study.agents:
                for k, pose in enumerate(begins):
                    cell = {
                        "route": f"r{r:02d}",
                        "waypoints": [list(p) for p in waypoints],
                        "turns": len(waypoints) - 2,
                        "length_m": length,
                        "resolution": n,
                        "agent": agent,
                        "start": k,
                        "start_pose": list(pose),
                    }
                    survey = survey_id if agent.startswith("lattice") else None
                    blob = json.dumps({**common, "cell": cell, "survey": survey}, sort_keys=True)
                    cells.append({**cell, "key": hashlib.sha256(blob.encode()).hexdigest()[:20]})
    return cells


def run_live_sweep(
    study: LiveSweep,
    out_dir,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    gl: str = "auto",
    camera=None,
    survey_file=None,
    progress: bool = True,
    log=print,
) -> dict:
    """Run what is missing of ``study`` into ``out_dir`` and write its table and plot.

    ``scheduler``: None for a Dask LocalCluster of ``workers`` processes, a Dask scheduler's
    address (``tcp://host:8786``), or ``"serial"`` for this process alone. ``camera`` (a
    ``PanoramaCamera``; default the survey file's, else the default one) renders the drives and
    the live agents' views; ``survey_file`` is the lab_corridor survey the lattice agents step on
    (None: one is rendered with ``camera`` into ``out_dir/landscapes``). Returns a summary: the
    cells, those computed, the rows (in the table's order) and the files written.
    """
    from sim.experiments.base import SurveyViews
    from sim.render.camera import PanoramaCamera
    from sim.sweep.worlds import world_survey

    out = Path(out_dir)
    lattice = any(a.startswith("lattice") for a in study.agents)
    if survey_file is not None:
        survey_file = Path(survey_file)
        camera = camera or PanoramaCamera(**SurveyViews.load(survey_file, regions=()).camera())
    camera = camera or PanoramaCamera()
    if lattice and survey_file is None:
        survey_file = world_survey(WORLD, out / "landscapes", camera=camera, gl=gl, progress=progress)
    survey_id = file_id(survey_file) if lattice else None
    cells = live_cells(study, camera=camera, survey_id=survey_id)
    survey = None if survey_file is None else str(survey_file)
    records, computed = driven.run_cells(
        cells,
        out,
        study=study,
        drive=functools.partial(drive, camera=camera, gl=gl),
        drive_input=lambda cell: cell["waypoints"],
        run=functools.partial(run_cell, settings=study.settings(), camera=camera, gl=gl, survey_path=survey),
        close=resources.close,
        scheduler=scheduler,
        workers=workers,
        progress=progress,
        log=log,
    )
    rows = [r["row"] for r in records]
    files = write_live_results(out, study, rows)
    timings = [(c["route"], c["resolution"], c["agent"], c["start"], r.get("seconds")) for c, r in zip(cells, records)]
    write_csv(out / "timings.csv", ["route", "resolution", "agent", "start", "seconds"], timings)
    files.append("timings.csv")
    return {"cells": len(cells), "computed": computed, "rows": [dict(zip(COLUMNS, r)) for r in rows], "files": files}
