"""The ant-route study (ours): the real routes of foraging ants in the field's Seville ant world
(BoB robotics' data, read from $SCENEFAM_ANTWORLD), each learned by walking it as the ant did and
recapitulated live, from its start (as the field tests this world) and from starts beside it, by
every familiarity model, with the paper's agent and with the field's scanning agent."""

from __future__ import annotations

from pathlib import Path

from sim.experiments.base import SurveyViews, local_or
from sim.experiments.models import MODELS_COMPARED
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.render import RenderOptions
from sim.sweep.antroutes_cell import COLUMNS
from sim.sweep.antroutes_engine import DATA
from sim.sweep.antroutes_spec import NAVIGATORS, AntRoutesSweep
from sim.sweep.antroutes_table import plot_routes, summary_lines, tallies
from sim.sweep.cluster import SERIAL


def run(
    survey: SurveyViews,
    out: Path,
    *,
    routes: int | None = None,
    starts: int = 3,
    offset_m: float = 0.1,
    models=MODELS_COMPARED,
    navigators=NAVIGATORS,
    resolutions=(10, 20),
    interval: float = 2.0,
    divisor: float = 4.0,
    max_steps: int = 400,
    cache: Path | None = None,
    scheduler: str = SERIAL,
    render: RenderOptions = RenderOptions(),
    invert: bool = False,
) -> dict:
    """Every route (the first ``routes``; all by default), start (its own start, then
    ``offset_m`` left and right of it: ``starts`` of them), navigator, model and resolution
    (``invert``: views made by an inverting sensor, Ardin et al.'s processing): the ant-route
    sweep with these settings (``sim.sweep.antroutes_engine``: its cells kept in
    ``cache/sweep-antroutes-study``, resumable; ``scheduler``: ``"serial"``, ``"local"`` (a
    LocalCluster of the render's workers) or a Dask scheduler's address), then its rows as
    results.csv, antroutes.png and the tallies: the table ``scenefam sweep antroutes-study`` writes."""
    from sim.render.camera import PanoramaCamera
    from sim.sweep.antroutes_engine import CAMERA, run_antroutes_sweep

    study = AntRoutesSweep(
        routes=routes or 0,
        starts=starts,
        offset_m=offset_m,
        models=tuple(models),
        navigators=tuple(navigators),
        resolutions=tuple(resolutions),
        interval_deg=interval,
        divisor=divisor,
        max_steps=max_steps,
        invert=invert,
        source="experiment antroutes",
    )
    done = run_antroutes_sweep(
        study,
        Path(cache or out / "cache") / "sweep-antroutes-study",
        scheduler=local_or(scheduler),
        workers=render.workers if scheduler == "local" else None,
        gl=render.gl,
        camera=render.camera or PanoramaCamera(**CAMERA),
        progress=False,
        log=lambda _: None,
    )
    table = done["rows"]
    write_csv(out / "results.csv", list(COLUMNS), [[t[c] for c in COLUMNS] for t in table])
    summary = tallies(table, study)
    plot_routes(out / "antroutes.png", table, done["routes"], study)
    return {
        "navigators": summary,
        "routes": len(done["routes"]),
        "cells": {"cells": done["cells"], "computed": done["computed"]},
        "lines": summary_lines(study, summary, len(done["routes"])),
    }


SPEC = Experiment(
    name="antroutes",
    run=run,
    figure="antroutes.png",
    claim="(ours) Route recapitulation on real ant routes in the field's standard world, by every model.",
    regions=(),
    renders=True,
    cache=True,
    study=True,
    data=DATA,
    quick={"routes": 1, "starts": 1, "resolutions": (20,), "models": ("perfect_memory",), "max_steps": 200},
    rows=(
        Row(
            "ant routes from their start, scanning agent, perfect memory, 20x20: share of route covered",
            "navigators/scan/perfect_memory/20/from_start/covered",
            "-",
        ),
        Row(
            "ant routes from their start, paper's agent, perfect memory, 20x20: share of route covered",
            "navigators/paper/perfect_memory/20/from_start/covered",
            "-",
        ),
    ),
)
