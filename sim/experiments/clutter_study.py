"""The clutter study (new): the built-in sweep of the lab and a corridor from bare to densely
cluttered, on a Dask LocalCluster."""

from __future__ import annotations

from pathlib import Path

from sim.experiments.base import SurveyViews, builtin_sweep
from sim.experiments.registry import Experiment, Row
from sim.render import RenderOptions


def run(
    survey: SurveyViews,
    out: Path,
    *,
    quick: bool = False,
    cache: Path | None = None,
    scheduler: str = "local",
    render: RenderOptions = RenderOptions(),
) -> dict:
    """The built-in clutter-study sweep (``sim/sweeps/clutter-study.toml``) on a LocalCluster or ``scheduler``:
    recapitulation and aliasing in the lab and a corridor from clutter 0 to 1. Its landscapes and cells are
    kept in ``cache`` (resumable); the figure and summary come here. ``survey`` is unused: the
    study renders its own lab at each clutter level and seed."""
    import shutil

    sweep, folder, done, groups = builtin_sweep(
        "clutter-study", out, quick=quick, cache=cache, render=render, scheduler=scheduler
    )
    for name in ("sweep.png", "summary.txt", "results.csv"):
        shutil.copyfile(folder / name, out / name)
    table = {}
    for g in groups:
        for measure in ("success_rate", "aliasing_index", "false_minimum_rate"):
            by_world = table.setdefault(measure, {}).setdefault(g["world"], {})
            by_world.setdefault(str(g["resolution"]), {})[str(g["clutter"])] = g[measure]
    lines = [
        f"clutter study ({'quick' if quick else 'full'}): {sweep.description}",
        f"{done['cells']} cells, {done['rows']} rows; {done['computed']} computed now",
    ]
    lines += (folder / "summary.txt").read_text().splitlines()[2:]
    return {**table, "groups": groups, "sweep_folder": str(folder), "lines": lines}


SPEC = Experiment(
    name="clutter_study",
    run=run,
    regions=(),  # it renders its own scenes and reads no survey node
    figure="sweep.png",
    claim="(New) The lab and the GLC-F2 corridor from bare to densely cluttered, over seeds: recapitulation "
    "from off-route starts, and aliasing along the routes (a sweep, `scenefam sweep clutter-study`).",
    renders=True,
    cache=True,
    study=True,
    quick={"quick": True},
    rows=(
        Row("success rate, glc_f2 corridor 10x10, clutter 0", "success_rate/glc_f2/10/0.0", "(new)"),
        Row("success rate, glc_f2 corridor 10x10, clutter 1", "success_rate/glc_f2/10/1.0", "(new)"),
        Row("false-minimum rate, glc_f2 corridor 10x10, clutter 0", "false_minimum_rate/glc_f2/10/0.0", "(new)"),
        Row("success rate, lab 10x10, clutter 0", "success_rate/lab/10/0.0", "(new)"),
        Row("success rate, lab 10x10, clutter 1", "success_rate/lab/10/1.0", "(new)"),
    ),
)
