"""The live-agent study (ours): seeded routes of 1 to 3 turns across the lab, each learned by
driving it; the live agent (rendered at continuous poses, its camera turning) beside the lattice
agent with memory from the same drive (Fig 10's arrangement: driven views, the survey's nodes),
from starts off the route, at each resolution. Also the live agent turning its views as the
paper's MATLAB rotated them, the factor that separated it from the lattice agent."""

from __future__ import annotations

from pathlib import Path

from sim.experiments.base import SurveyViews, local_or
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.render import RenderOptions
from sim.sweep.cluster import SERIAL
from sim.sweep.live_cell import COLUMNS
from sim.sweep.live_spec import AGENTS, LiveSweep
from sim.sweep.live_table import failure_modes, plot_rates, rates, summary_lines


def run(
    survey: SurveyViews,
    out: Path,
    *,
    routes: int = 30,
    starts: int = 3,
    resolutions=(10, 20, 40),
    interval: float = 2.0,
    divisor: float = 4.0,
    max_steps: int = 300,
    seed: int = 0,
    agents=AGENTS,
    cache: Path | None = None,
    scheduler: str = SERIAL,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """The live sweep with these settings (``sim.sweep.live_engine``: its cells kept in
    ``cache/sweep-live-study``, resumable; ``scheduler``: ``"serial"``, ``"local"`` (a LocalCluster
    of the render's workers) or a Dask scheduler's address), then its
    rows as results.csv, live.png and the rates: the table ``scenefam sweep live-study`` writes."""
    from sim.render.camera import PanoramaCamera
    from sim.sweep.live_engine import run_live_sweep
    from sim.sweep.resources import use_survey

    study = LiveSweep(
        routes=routes,
        starts=starts,
        resolutions=tuple(resolutions),
        agents=tuple(agents),
        interval_deg=interval,
        divisor=divisor,
        max_steps=max_steps,
        seed=seed,
        source="experiment live",
    )
    if scheduler == SERIAL:  # this process's lattice cells step on the survey already loaded
        use_survey(survey, str(survey.path))
    done = run_live_sweep(
        study,
        Path(cache or out / "cache") / "sweep-live-study",
        scheduler=local_or(scheduler),
        workers=render.workers if scheduler == "local" else None,
        gl=render.gl,
        camera=render.camera or PanoramaCamera(**survey.camera()),
        survey_file=survey.path,
        progress=False,
        log=lambda _: None,
    )
    table = done["rows"]
    write_csv(out / "results.csv", list(COLUMNS), [[t[c] for c in COLUMNS] for t in table])
    by_agent = rates(table, study.agents, study.resolutions)
    modes = failure_modes(table, study.agents)
    plot_rates(out / "live.png", by_agent, study.resolutions, study.routes, study.starts)
    return {
        "rates": by_agent,
        "failure_modes": modes,
        "routes": study.routes,
        "cells": {"cells": done["cells"], "computed": done["computed"]},
        "lines": summary_lines(study, by_agent, modes),
    }


SPEC = Experiment(
    name="live",
    run=run,
    figure="live.png",
    claim="(ours) The live agent, at continuous poses with its camera turning, recapitulates routes as well as "
    "the lattice agent with the same driven memory.",
    regions=("lab",),
    renders=True,
    cache=True,
    study=True,
    quick={"routes": 2, "starts": 1, "resolutions": (20,), "max_steps": 150, "agents": ("live", "lattice")},
    rows=(
        Row("live agent, 20x20: share of runs reaching the end", "rates/live/20/rate", "-"),
        Row("lattice agent, driven memory, 20x20: share", "rates/lattice/20/rate", "-"),
    ),
)
