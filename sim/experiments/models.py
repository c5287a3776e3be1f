"""The model-comparison study (ours): every familiarity model on the same worlds and routes:
Fig 7's route from its starts, the same route trained in the lab and run in the lab
rearranged, Fig 10's cart path recorded months later, and two of Fig 11's corridors."""

from __future__ import annotations

from pathlib import Path

from scenefam.models import make_model
from sim.experiments.base import SurveyViews, local_or
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.render import RenderOptions
from sim.sweep.cluster import SERIAL
from sim.sweep.models_cell import COLUMNS as TABLE_COLUMNS
from sim.sweep.models_cell import CORRIDORS, TIMING_COLUMNS
from sim.sweep.models_spec import ModelsSweep
from sim.sweep.models_table import by_model, plot_models, summary_lines

MODELS_COMPARED = ("perfect_memory", "sequence_memory", "infomax", "mushroom_body", "fourier")
COLUMNS = (*TABLE_COLUMNS[:4], *TIMING_COLUMNS, *TABLE_COLUMNS[4:])
__all__ = ["CORRIDORS", "COLUMNS", "MODELS_COMPARED", "compared", "run"]


def compared(models) -> dict:
    """The models to compare, by the name their rows carry: a registry name (its defaults), or a
    ``FamiliarityModel`` with options (named by its ``label()``, e.g. ``infomax(rate_scaling='inputs')``).
    An unknown name is refused before anything runs."""
    out = {}
    for entry in models:
        model = make_model(entry) if isinstance(entry, str) else entry
        out[entry if isinstance(entry, str) else model.label()] = model
    return out


def run(
    survey: SurveyViews,
    out: Path,
    *,
    models=MODELS_COMPARED,
    resolutions=(10, 20, 40),
    starts: int = 56,
    interval: float = 2.0,
    divisor: float = 4.0,
    frames: int = 50,
    corridor_frames: int = 50,
    max_steps: int = 400,
    cache: Path | None = None,
    scheduler: str = SERIAL,
    render: RenderOptions = RenderOptions(),
    invert: bool = False,
) -> dict:
    """Each model at each resolution, trained on the same views, run by the same agent
    (``invert``: every view made by an inverting sensor, Ardin et al.'s processing): the models
    sweep with these settings (``sim.sweep.models_engine``: its inputs rendered into ``cache``,
    its cells kept in ``cache/sweep-models-study``, resumable; ``scheduler``: ``"serial"``,
    ``"local"`` (a LocalCluster of the render's workers) or a Dask scheduler's address), then its
    rows, with their timings, as results.csv and models.png: the table ``scenefam sweep
    models-study`` writes."""
    from sim.render.camera import PanoramaCamera
    from sim.sweep.models_engine import run_models_sweep
    from sim.sweep.resources import use_survey

    study = ModelsSweep(
        models=tuple(models),
        resolutions=tuple(resolutions),
        starts=starts,
        interval_deg=interval,
        divisor=divisor,
        frames=frames,
        corridor_frames=corridor_frames,
        max_steps=max_steps,
        invert=invert,
        source="experiment models",
    )
    cache = Path(cache or out / "cache")
    if scheduler == SERIAL:  # this process's cells read the survey already loaded
        use_survey(survey, str(survey.path))
    done = run_models_sweep(
        study,
        cache / "sweep-models-study",
        scheduler=local_or(scheduler),
        workers=render.workers if scheduler == "local" else None,
        gl=render.gl,
        camera=PanoramaCamera(**survey.camera()),
        survey_file=survey.path,
        inputs_dir=cache,
        render=render,
        progress=False,
        log=lambda _: None,
    )
    table = done["rows"]
    write_csv(out / "results.csv", list(COLUMNS), [[t[c] for c in COLUMNS] for t in table])
    results = by_model(table)
    plot_models(out / "models.png", results, study.resolutions)
    return {
        "models": results,
        "starts": table[0]["fig7_starts"],
        "cells": {"cells": done["cells"], "computed": done["computed"]},
        "lines": summary_lines(study, results),
    }


SPEC = Experiment(
    name="models",
    run=run,
    figure="models.png",
    claim="(ours) Which familiarity model survives aliasing, rearrangement and change; the paper tests perfect "
    "memory alone.",
    renders=True,
    cache=True,
    study=True,
    quick={"resolutions": (20,), "starts": 4, "corridor_frames": 12, "max_steps": 300},
    rows=(
        Row(
            "Fig 7 route, perfect memory, 20x20: successes", "models/perfect_memory/20/fig7_successes", "-", of="starts"
        ),
        Row("Fig 7 route, InfoMax, 20x20: successes", "models/infomax/20/fig7_successes", "-", of="starts"),
        Row("Fig 7 route, mushroom body, 20x20: successes", "models/mushroom_body/20/fig7_successes", "-", of="starts"),
        Row(
            "rearranged lab, perfect memory, 20x20: successes",
            "models/perfect_memory/20/rearranged_successes",
            "-",
            of="starts",
        ),
        Row(
            "rearranged lab, sequence memory, 20x20: successes",
            "models/sequence_memory/20/rearranged_successes",
            "-",
            of="starts",
        ),
    ),
)
