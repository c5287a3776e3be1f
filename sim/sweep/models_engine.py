"""The models sweep's engine: the study's inputs rendered once (the lab_corridor survey, the lab
rearranged, Fig 10's cart path months later, two corridors' centre lines) into ``DIR/landscapes``,
then every (model, resolution) of a ``ModelsSweep`` a cell, run in this process or as Dask tasks,
each written once and atomically, one table out.

A cell reads its inputs from ``DIR/landscapes``, the one folder a cluster's workers must see. It
is keyed by everything its row depends on (the study's settings, the model, the resolution, the
route, the inputs' render jobs and the code), so a rerun computes only what is missing, and the
table is the same, byte for byte, however it was run; the timings are kept beside it.
"""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path

from sim.codedigest import code_digest
from sim.io.files import write_csv
from sim.io.survey_file import survey_id
from sim.sweep import driven, resources
from sim.sweep.models_cell import COLUMNS, CORRIDORS, TIMING_COLUMNS, run_cell
from sim.sweep.models_spec import ModelsSweep

WORLD = "lab_corridor"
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
    """The code a models cell's row comes from: the core, the surveys' views, the cell."""
    return code_digest(
        "scenefam/*.py",
        "scenefam/models/*.py",
        "sim/agents/*.py",
        "sim/experiments/base.py",
        "sim/experiments/corridors.py",
        "sim/sweep/models_cell.py",
    )


def render_inputs(study: ModelsSweep, folder: Path, *, render, camera, survey_file=None, progress=False) -> dict:
    """The study's inputs in ``folder``, rendered (or reused) as ``render`` (a ``RenderOptions``)
    says: with ``camera``, the lab_corridor survey (``survey_file`` if given), the lab
    rearranged's lab nodes and Fig 10's cart path in the lab months later (``study.frames``
    frames); with ``render``'s own camera, each corridor's centre line (``study.corridor_frames``).
    ``progress``: the surveys' progress bars. Paths as text, by role."""
    import worlds
    from sim.experiments.base import months_later
    from sim.experiments.corridors import render_path
    from sim.experiments.fig10 import cart_path
    from sim.paths import CORNER_RADIUS_M
    from sim.render.survey import survey
    from sim.sweep.worlds import world_survey

    options = render.survey_options(camera)
    if survey_file is None:
        survey_file = world_survey(WORLD, folder, progress=progress, **options)
    rearranged = worlds.load_world("lab_rearranged")
    target = folder / f"lab_rearranged-{rearranged.spec_hash()[:10]}.h5"
    moved = survey(rearranged, target, regions=["lab"], progress=progress, **options)
    later = months_later(worlds.load_world("lab"), seed=8)
    cart = folder / f"models-cart-{later.spec_hash()[:10]}-f{study.frames}.h5"
    cart_path(later, cart, frames=study.frames, corner_radius=CORNER_RADIUS_M, options=options)
    corridors = {}
    for name in CORRIDORS:
        world = worlds.load_world(name)
        target = folder / f"{name}-{world.spec_hash()[:10]}-f{study.corridor_frames}.h5"
        corridors[name] = str(
            render_path(world, target, frames=study.corridor_frames, both_directions=False, render=render)
        )
    return {"survey": str(survey_file), "moved": str(moved), "cart": str(cart), "corridors": corridors}


def models_cells(study: ModelsSweep, inputs: dict) -> list[dict]:
    """Every cell of ``study``, in the table's order (resolution, then model): its model, resolution
    and key."""
    from scenefam.models import make_model
    from sim.experiments.fig7 import ROUTE

    common = {
        "settings": {k: v for k, v in study.settings().items() if k not in ("models", "resolutions")},
        "inputs": {
            "survey": survey_id(inputs["survey"]),
            "moved": survey_id(inputs["moved"]),
            "cart": survey_id(inputs["cart"]),
            "corridors": {name: survey_id(path) for name, path in inputs["corridors"].items()},
        },
        "code": _code_version(),
    }
    cells = []
    for n in study.resolutions:
        for name in study.models:
            cell = {
                "model": make_model(name).to_dict(),
                "model_label": name,
                "resolution": n,
                "route": [list(p) for p in ROUTE],
            }
            blob = json.dumps({**common, "cell": cell}, sort_keys=True)
            cells.append({**cell, "key": hashlib.sha256(blob.encode()).hexdigest()[:20]})
    return cells


def run_models_sweep(
    study: ModelsSweep,
    out_dir,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    gl: str = "auto",
    camera=None,
    survey_file=None,
    inputs_dir=None,
    render=None,
    progress: bool = True,
    log=print,
) -> dict:
    """Run what is missing of ``study`` into ``out_dir`` and write its table and plot.

    ``scheduler``: None for a Dask LocalCluster of ``workers`` processes, a Dask scheduler's
    address (``tcp://host:8786``), or ``"serial"`` for this process alone. ``camera`` (a
    ``PanoramaCamera``; default the survey file's, else the default one) renders the inputs,
    kept in ``inputs_dir`` (default ``out_dir/landscapes``); ``survey_file`` is the lab_corridor
    survey (None: one is rendered there). ``render`` (a ``RenderOptions``; default one of ``gl``
    and ``workers``) renders the corridors, with its own camera. Returns a summary: the cells, those computed, each
    cell's row and timings (in the table's order) and the files written.
    """
    from sim.render import RenderOptions
    from sim.render.camera import PanoramaCamera
    from sim.sweep.models_table import write_models_results

    out = Path(out_dir)
    render = render or RenderOptions(gl=gl, workers=workers)
    if survey_file is not None and camera is None:
        from sim.experiments.base import SurveyViews

        camera = PanoramaCamera(**SurveyViews.load(survey_file, regions=()).camera())
    camera = camera or PanoramaCamera()
    folder = Path(inputs_dir) if inputs_dir is not None else out / "landscapes"
    folder.mkdir(parents=True, exist_ok=True)
    inputs = render_inputs(study, folder, render=render, camera=camera, survey_file=survey_file, progress=progress)
    cells = models_cells(study, inputs)
    records, computed = driven.run_cells(
        cells,
        out,
        study=study,
        run=functools.partial(run_cell, inputs=inputs, settings=study.settings()),
        close=resources.close,
        scheduler=scheduler,
        workers=workers,
        progress=progress,
        log=log,
    )
    width = len(COLUMNS)
    files = write_models_results(out, study, [r["row"][:width] for r in records])
    timings = [(c["model_label"], c["resolution"], *r["row"][width:], r["seconds"]) for c, r in zip(cells, records)]
    write_csv(out / "timings.csv", ["model", "resolution", *TIMING_COLUMNS, "seconds"], timings)
    return {
        "cells": len(cells),
        "computed": computed,
        "rows": [dict(zip(COLUMNS + TIMING_COLUMNS, r["row"])) for r in records],
        "files": [*files, "timings.csv"],
    }
