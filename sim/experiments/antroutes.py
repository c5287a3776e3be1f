"""The ant-route study (ours): the real routes of foraging ants in the field's Seville ant world
(BoB robotics' data, read from $SCENEFAM_ANTWORLD), each learned by walking it as the ant did and
recapitulated live, from its start (as the field tests this world) and from starts beside it, by
every familiarity model, with the paper's agent and with the field's scanning agent."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

import scenefam
from scenefam.tracking import familiarity_threshold, track
from sim.experiments.base import SurveyViews, save
from sim.experiments.models import MODELS_COMPARED, compared
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots import pyplot
from sim.render import RenderOptions

DATA = "SCENEFAM_ANTWORLD"
# An ant's eye 1 cm above the ground sees grass blades a few centimetres away change whole
# within a step of the lab's 12.7 cm: views are learned every 5 cm and the agent steps 5 cm.
LEARN_EVERY_M = 0.05
STEP_M = 0.05
NAVIGATORS = ("paper", "scan")
COLUMNS = (
    "route",
    "length_m",
    "navigator",
    "model",
    "resolution",
    "start",
    "offset_m",
    "success",
    "completed",
    "T",
    "D_m",
    "steps",
    "end_distance_m",
    "failure_mode",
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
    render: RenderOptions = RenderOptions(),
    invert: bool = False,
) -> dict:
    """Every route (the first ``routes``; all by default), start (its own start, then
    ``offset_m`` left and right of it: ``starts`` of them), navigator, model and resolution
    (``invert``: views made by an inverting sensor, Ardin et al.'s processing)."""
    import worlds
    from sim.agents.live_run import RunConfig, reference_panoramas, route_poses
    from sim.agents.sources import LiveSource, standing_room
    from sim.io.routes import read_route
    from sim.render.camera import PanoramaCamera
    from sim.render.gl import in_process_gl
    from sim.render.live import LiveWorld

    models = compared(models)
    folder = os.environ.get(DATA)
    if not folder:
        raise ValueError(f"the ant-route study reads BoB's ant-world data: set {DATA} to its folder")
    world = worlds.load_world("antworld")
    files = route_files(folder)[:routes]
    # The ants' world at an ant's scale: 1.4 degrees a panorama pixel is finer than any view here.
    camera = render.camera or PanoramaCamera(face_size=64, width=256, height=64)
    run_config = RunConfig(learn_every_m=LEARN_EVERY_M, step_m=STEP_M)
    free = standing_room(world)
    rows = []
    with LiveWorld(world, camera=camera, gl=in_process_gl(render.gl)) as live:
        _, sampled = reference_panoramas(live, free, seed=0)
        reference = {
            n: scenefam.views_from_panoramas(
                sampled,
                scenefam.SensorConfig(resolution=n, levels=10, invert=invert),
                elevation_deg=camera.elevation_deg,
            )
            for n in resolutions
        }
        for path in files:
            route = read_route(path)
            xy, headings = route_poses(world, route, run_config)
            panoramas = np.stack([live.panorama(x, y, h) for (x, y), h in zip(xy, headings)])
            begins = _starts(xy, headings, starts, offset_m, free)
            for n in resolutions:
                sensor = scenefam.SensorConfig(resolution=n, levels=10, rotation_mode="sensor", invert=invert)
                memory = scenefam.views_from_panoramas(panoramas, sensor, elevation_deg=camera.elevation_deg)
                for (name, model), navigator in ((m, v) for m in models.items() for v in navigators):
                    tracker = scenefam.TrackerConfig(
                        sensor=sensor,
                        model=model,
                        interval_deg=interval,
                        divisor=divisor,
                        max_steps=max_steps,
                        navigator=navigator,
                    )
                    learned = tracker.model.learn(memory, geometry=sensor.geometry)
                    threshold = familiarity_threshold(reference[n], learned, divisor=divisor)
                    source = LiveSource(live, learned, xy, config=sensor, interval_deg=interval, step_m=STEP_M)
                    for k, (s, offset) in enumerate(begins):
                        result = track(source, start=s[:2], heading_deg=s[2], threshold=threshold, **tracker.agent())
                        reached = max(source.route_progress(p) for p in result.positions)
                        rows.append(
                            (
                                path.stem,
                                round(route.length_m, 2),
                                navigator,
                                name,
                                n,
                                k,
                                offset,
                                bool(result.success),
                                round((reached + 1) / len(xy), 3),
                                result.T,
                                round(result.D, 3),
                                len(result.steps),
                                round(result.end_distance, 3),
                                result.failure_mode,
                            )
                        )
    write_csv(out / "results.csv", list(COLUMNS), rows)
    table = [dict(zip(COLUMNS, r)) for r in rows]
    summary = {
        navigator: {
            name: {
                n: {
                    where: _tally(
                        [
                            t
                            for t in table
                            if (t["navigator"], t["model"], t["resolution"]) == (navigator, name, n)
                            and (t["offset_m"] == 0) == (where == "from_start")
                        ]
                    )
                    for where in ("from_start", "beside_start")
                }
                for n in resolutions
            }
            for name in models
        }
        for navigator in navigators
    }
    _plot(out / "antroutes.png", table, [p.stem for p in files], models, navigators, resolutions)
    lines = [
        f"Ant routes: {len(files)} real routes in the Seville ant world, learned every {LEARN_EVERY_M * 100:g} cm as "
        f"walked, from each route's start and up to {max(0, starts - 1)} starts {offset_m:g} m beside it, "
        f"{STEP_M * 100:g} cm steps, the camera turning; {interval:g} deg, threshold {divisor:g}, {max_steps} steps",
        "navigator  model              N   from the start: reached, covered   beside it: reached, covered",
    ]
    for navigator in navigators:
        for name in models:
            for n in resolutions:
                a, b = (summary[navigator][name][n][w] for w in ("from_start", "beside_start"))
                lines.append(
                    f"{navigator:9s}  {name:17s} {n:3d}   {a['successes']:3d}/{a['runs']:<3d} {_share(a)}"
                    f"                    {b['successes']:3d}/{b['runs']:<3d} {_share(b)}"
                )
    return {"navigators": summary, "routes": len(files), "lines": lines}


def _share(tally: dict) -> str:
    return "-" if tally["covered"] is None else f"{tally['covered']:.2f}"


def _tally(rows: list[dict]) -> dict:
    return {
        "successes": sum(t["success"] for t in rows),
        "runs": len(rows),
        "covered": round(float(np.mean([t["completed"] for t in rows])), 3) if rows else None,
    }


def _starts(xy, headings, count: int, offset_m: float, free) -> list[tuple[tuple[float, float, float], float]]:
    """The route's first learned place, then places ``offset_m`` left and right of it, facing
    the route's way (``count`` of them), each with its offset."""
    out = [((float(xy[0, 0]), float(xy[0, 1]), float(headings[0])), 0.0)]
    for side in (-90.0, 90.0):
        b = math.radians(headings[0] + side)
        p = (float(xy[0, 0] + offset_m * math.sin(b)), float(xy[0, 1] + offset_m * math.cos(b)))
        if free(p):
            out.append(((*p, float(headings[0])), offset_m))
    return out[:count]


def _plot(path, table, names, models, navigators, resolutions) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, len(navigators), figsize=(7 * len(navigators), 4.6), squeeze=False)
    groups = [(m, n) for m in models for n in resolutions]
    width = 0.8 / len(groups)
    for ax, navigator in zip(axes[0], navigators):
        for j, (name, n) in enumerate(groups):
            share = [
                np.mean(
                    [
                        t["completed"]
                        for t in table
                        if (t["route"], t["navigator"], t["model"], t["resolution"]) == (r, navigator, name, n)
                    ]
                    or [np.nan]
                )
                for r in names
            ]
            ax.bar(np.arange(len(names)) + (j + 0.5) * width - 0.4, share, width, label=f"{name} {n} px")
        ax.set(
            xticks=range(len(names)),
            ylim=(0, 1.05),
            ylabel="share of the route covered (1: reached the end)",
            title=f"{navigator} agent: each ant route, mean over its starts",
        )
        ax.set_xticklabels(names, rotation=60, fontsize=7)
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    save(fig, path)


SPEC = Experiment(
    name="antroutes",
    run=run,
    figure="antroutes.png",
    claim="(ours) Route recapitulation on real ant routes in the field's standard world, by every model.",
    regions=(),
    renders=True,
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
