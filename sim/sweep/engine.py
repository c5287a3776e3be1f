"""The sweep engine: a sweep's surveys and evaluations as Dask tasks (a LocalCluster, any Dask
scheduler, or this process alone), each cell written once and atomically, one tidy table out.

Cells: a *landscape* per (world, clutter, dressing, seed, condition), rendered by one task into
``DIR/landscapes/``, whose views at every (resolution, gray levels, filter) the sweep evaluates
are then computed by one task in one pass over its panoramas (into the survey file's views cache);
an *evaluation* per (landscape, resolution, gray levels, filter), one task that loads those
views, and those of the base landscape the routes are learned in (the world's base light and
camera height), and runs every route's measures and every model, interval, threshold, policy
and start against the shared per-node tables, written to ``DIR/cells/KEY.json``. A
rerun skips every cell whose file exists and computes nothing; a cell whose inputs changed has
another key and is redone.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

from sim.codedigest import code_digest
from sim.io.files import write_json
from sim.sweep.cell import cell_sensor, evaluate_cell
from sim.sweep.cluster import SERIAL, connect, disconnect
from sim.sweep.spec import Sweep
from sim.sweep.table import write_results
from sim.sweep.worlds import condition_label, condition_world, survey_world

#: What a sweep writes in its output folder (the output guard keeps inputs out of their way).
OUTPUTS = (
    "sweep.json",
    "landscapes",
    "cells",
    "results.parquet",
    "results.csv",
    "summary.json",
    "summary.txt",
    "sweep.png",
    "timings.csv",  # a live sweep's
)


# What an evaluation cell's rows are computed by: a change to any of them redoes every cell.
def _code_version() -> str:
    """The code a cell's numbers come from: the sensor, rotation search, routes, agent, aliasing
    measures, the view sources and the cell itself."""
    return code_digest(
        *(
            f"scenefam/{m}.py"
            for m in ("sensor", "lens", "image", "filters", "rotation", "routes", "tracking", "aliasing")
        ),
        "scenefam/models/*.py",
        "sim/agents/caches.py",
        "sim/agents/setup.py",
        "sim/agents/sources.py",
        "sim/sweep/cell.py",
    )


def landscape_cells(sweep: Sweep) -> list[dict]:
    """One entry per (world, clutter, dressing, seed, condition): the world to render, its file
    name, and under ``memory`` the base entry (no condition, the world's camera height) whose
    survey the routes are learned in (itself, for the base condition)."""
    cells = []
    for base in _base_cells(sweep):
        for entry in sweep.conditions:
            world = condition_world(base["spec"], entry)
            key = world.spec_hash()[:16]
            cells.append(
                {
                    **base,
                    "condition": condition_label(entry),
                    "camera_height": world.camera_height,
                    "spec": world,
                    "file": f"{world.name}-{key}.h5",
                    "key": key,
                    "memory": base,
                }
            )
    return cells


def _base_cells(sweep: Sweep) -> list[dict]:
    import worlds

    cells = []
    for name in sweep.worlds:
        base = survey_world(worlds.load_world(name), sweep.region_of(name))
        for clutter in sweep.clutter:
            for dressing in sweep.dressing:
                for seed in sweep.seeds:
                    world = base.replace(
                        seed=seed,
                        **({} if clutter is None else {"clutter": clutter}),
                        **({} if dressing is None else {"dressing": dressing}),
                    )
                    key = world.spec_hash()[:16]
                    cells.append(
                        {
                            "world": name,
                            "clutter": world.clutter,
                            "dressing": world.dressing,
                            "seed": seed,
                            "spec": world,
                            "file": f"{world.name}-{key}.h5",
                            "key": key,
                        }
                    )
    return cells


def evaluation_cells(sweep: Sweep, *, camera=None) -> list[dict]:
    """One entry per (landscape, resolution, levels), keyed by everything its rows depend on,
    the ``camera`` that renders the landscapes (default the default one) included."""
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import render_code_digest

    inner = {
        k: getattr(sweep, k)
        for k in ("intervals", "divisors", "views", "heading_policies", "edge_policies", "reset_distances", "max_steps")
    }
    # The camera and the renderer's code too: a landscape they render differently is rendered
    # again, and so must its cells be evaluated again.
    inner["camera"] = (camera or PanoramaCamera()).to_dict()
    code = {"evaluation": _code_version(), "render": render_code_digest()}
    cells = []
    for land in landscape_cells(sweep):
        inner["routes"] = [dataclasses.asdict(r) for r in sweep.routes_of(land["world"])]
        for n in sweep.resolutions:
            for levels in sweep.levels:
                for filter_name in sweep.filters:
                    blob = json.dumps(
                        {
                            "landscape": land["key"],
                            "memory": land["memory"]["key"],
                            "resolution": n,
                            "levels": levels,
                            "filter": filter_name,
                            "inner": inner,
                            "code": code,
                        },
                        sort_keys=True,
                    )
                    cells.append(
                        {
                            "landscape": land,
                            "resolution": n,
                            "levels": levels,
                            "filter": filter_name,
                            "key": hashlib.sha256(blob.encode()).hexdigest()[:20],
                        }
                    )
    return cells


def render_landscape(world, path: str, *, gl: str = "auto", camera=None) -> str:
    """Task: survey ``world`` into ``path`` (resumable, atomic; a finished file is reused)."""
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    # on a daemonic worker (as `dask worker` and cluster managers start them) survey renders in
    # the worker's own process; elsewhere in one render process of its own
    survey(world, path, camera=camera or PanoramaCamera(), gl=gl, workers=1, progress=False)
    return path


def prepare_views(path: str, settings: list[tuple[int, int, str]]) -> str:
    """Task: the views of one landscape at every (resolution, levels, filter) its cells
    evaluate, into the survey file's views cache: each panorama is read, imaged and equalised once
    for all of a (levels, filter)'s resolutions, where each cell would otherwise do it for its own."""
    from sim.agents.caches import survey_views_at
    from sim.io.survey_file import open_survey_file

    with open_survey_file(path) as land:
        for levels, filter_name in sorted({(lv, f) for _, lv, f in settings}):
            resolutions = sorted({n for n, lv, f in settings if (lv, f) == (levels, filter_name)})
            survey_views_at(land, cell_sensor(resolutions[0], levels, filter_name), resolutions)
    return path


def _settings_by_landscape(todo: list[dict]) -> dict[str, list[tuple[int, int, str]]]:
    """The (resolution, levels, filter) each survey file's views are needed at: its own cells',
    and those of the cells whose routes are learned in it."""
    settings: dict[str, list[tuple[int, int, str]]] = {}
    for cell in todo:
        setting = (cell["resolution"], cell["levels"], cell["filter"])
        settings.setdefault(cell["landscape"]["key"], []).append(setting)
        settings.setdefault(cell["landscape"]["memory"]["key"], []).append(setting)
    return settings


def run_sweep(
    sweep: Sweep,
    out_dir,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    gl: str = "auto",
    camera=None,
    progress: bool = True,
    log=print,
) -> dict:
    """Run what is missing of ``sweep`` into ``out_dir`` and write the table and plots.

    ``scheduler``: None for a Dask LocalCluster sized to the machine (``workers`` processes),
    a Dask scheduler's address (``tcp://host:8786``), or ``"serial"`` for this process alone.
    ``camera`` (a ``PanoramaCamera``, default the default one) renders the landscapes. A
    ``LiveSweep`` runs on ``sim.sweep.live_engine``, an ``AntRoutesSweep`` on
    ``sim.sweep.antroutes_engine``, a ``ModelsSweep`` on ``sim.sweep.models_engine``.
    Returns a summary: cells done before, cells computed, the rows and the files written.
    """
    from sim.sweep.antroutes_spec import AntRoutesSweep
    from sim.sweep.live_spec import LiveSweep
    from sim.sweep.models_spec import ModelsSweep

    if isinstance(sweep, ModelsSweep):
        from sim.sweep.models_engine import run_models_sweep

        done = run_models_sweep(
            sweep, out_dir, scheduler=scheduler, workers=workers, gl=gl, camera=camera, progress=progress, log=log
        )
        return {**done, "rows": len(done["rows"])}
    if isinstance(sweep, AntRoutesSweep):
        from sim.sweep.antroutes_engine import run_antroutes_sweep

        done = run_antroutes_sweep(
            sweep, out_dir, scheduler=scheduler, workers=workers, gl=gl, camera=camera, progress=progress, log=log
        )
        return {**done, "rows": len(done["rows"])}
    if isinstance(sweep, LiveSweep):
        from sim.sweep.live_engine import run_live_sweep

        done = run_live_sweep(
            sweep, out_dir, scheduler=scheduler, workers=workers, gl=gl, camera=camera, progress=progress, log=log
        )
        return {**done, "rows": len(done["rows"])}
    out = Path(out_dir)
    land_dir, cells_dir = out / "landscapes", out / "cells"
    cells = evaluation_cells(sweep, camera=camera)
    todo = [c for c in cells if not (cells_dir / f"{c['key']}.json").exists()]  # written whole, by rename
    # connect before anything is written: a scheduler that does not answer leaves no folder
    client = connect(scheduler, workers, log) if todo and scheduler != SERIAL else None
    try:
        cells_dir.mkdir(parents=True, exist_ok=True)
        land_dir.mkdir(parents=True, exist_ok=True)
        write_json(out / "sweep.json", sweep.to_dict())
        if not todo:
            log(f"sweep {sweep.name}: all {len(cells)} cells already done in {out}; nothing to compute")
        else:
            log(f"sweep {sweep.name}: {len(todo)} of {len(cells)} cells to compute ({len(cells) - len(todo)} done)")
            if client is None:
                _run_serial(todo, sweep, land_dir, cells_dir, gl, camera, progress)
            else:
                _run_dask(client, todo, sweep, land_dir, cells_dir, gl, camera, progress)
    finally:
        if client is not None:
            disconnect(client)
    rows = [row for c in cells for row in json.loads((cells_dir / f"{c['key']}.json").read_text())["rows"]]
    files = write_results(out, sweep, rows)
    return {"cells": len(cells), "computed": len(todo), "rows": len(rows), "files": files}


def _run_serial(todo, sweep, land_dir, cells_dir, gl, camera, progress) -> None:
    from tqdm import tqdm

    rendered, settings = {}, _settings_by_landscape(todo)
    for cell in tqdm(todo, desc=f"sweep {sweep.name}", unit="cell", disable=not progress):
        for land in (cell["landscape"]["memory"], cell["landscape"]):
            if land["key"] not in rendered:
                path = render_landscape(land["spec"], str(land_dir / land["file"]), gl=gl, camera=camera)
                rendered[land["key"]] = prepare_views(path, settings[land["key"]])
        land = cell["landscape"]
        evaluate_cell(rendered[land["key"]], rendered[land["memory"]["key"]], cell, sweep, str(cells_dir))


def _run_dask(client, todo, sweep, land_dir, cells_dir, gl, camera, progress) -> None:
    from distributed import as_completed
    from tqdm import tqdm

    renders, futures, settings = {}, [], _settings_by_landscape(todo)
    for cell in todo:
        for land in (cell["landscape"]["memory"], cell["landscape"]):
            if land["key"] not in renders:
                rendered = client.submit(
                    render_landscape,
                    land["spec"],
                    str(land_dir / land["file"]),
                    gl=gl,
                    camera=camera,
                    key=f"render-{land['key']}",
                    pure=False,
                )
                renders[land["key"]] = client.submit(
                    prepare_views, rendered, settings[land["key"]], key=f"views-{land['key']}", pure=False
                )
        land = cell["landscape"]
        futures.append(
            client.submit(
                evaluate_cell,
                renders[land["key"]],
                renders[land["memory"]["key"]],
                cell,
                sweep,
                str(cells_dir),
                key=f"evaluate-{cell['key']}",
                pure=False,
            )
        )
    bar = tqdm(total=len(futures), desc=f"sweep {sweep.name}", unit="cell", disable=not progress)
    try:
        for future in as_completed(futures):
            future.result()  # raises the task's own error, with its traceback
            bar.update(1)
    finally:
        bar.close()
