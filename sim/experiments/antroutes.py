"""The ant-route study (ours): the real routes of foraging ants in the field's Seville ant world
(BoB robotics' data, read from $SCENEFAM_ANTWORLD), each learned by walking it as the ant did and
recapitulated live from starts beside its beginning, by every familiarity model."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

import scenefam
from scenefam.models import make_model
from scenefam.tracking import familiarity_threshold, track
from sim.experiments.base import SurveyViews, save
from sim.experiments.models import MODELS_COMPARED
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots.maps import _plt
from sim.render import RenderOptions

DATA = "SCENEFAM_ANTWORLD"
# An ant's eye 1 cm above the ground sees grass blades a few centimetres away change whole
# within a step of the lab's 12.7 cm: views are learned every 5 cm and the agent steps 5 cm.
LEARN_EVERY_M = 0.05
STEP_M = 0.05
COLUMNS = (
    "route",
    "length_m",
    "model",
    "resolution",
    "start",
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
    starts: int = 2,
    offset_m: float = 0.1,
    models=MODELS_COMPARED,
    resolutions=(10, 20),
    interval: float = 2.0,
    divisor: float = 4.0,
    max_steps: int = 400,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """Every route (the first ``routes``; all by default), start, model and resolution."""
    import worlds
    from sim.agents.live_run import THRESHOLD_SAMPLES, RunConfig, free_places, route_poses
    from sim.agents.tracker import LiveSource, standing_room
    from sim.io.routes import read_route
    from sim.render.camera import PanoramaCamera
    from sim.render.gl import in_process_gl
    from sim.render.live import LiveWorld

    for name in models:
        make_model(name)
    folder = os.environ.get(DATA)
    if not folder:
        raise ValueError(f"the ant-route study reads BoB's ant-world data: set {DATA} to its folder")
    world = worlds.load_world("antworld")
    files = route_files(folder)[:routes]
    # The ants' world at an ant's scale: 1.4 degrees a panorama pixel is finer than any view here.
    camera = render.camera or PanoramaCamera(face_size=64, width=256, height=64)
    config = RunConfig(learn_every_m=LEARN_EVERY_M, step_m=STEP_M)
    free = standing_room(world)
    rows = []
    with LiveWorld(world, camera=camera, gl=in_process_gl(render.gl)) as live:
        places = free_places(world, free, THRESHOLD_SAMPLES, seed=0)
        sampled = np.stack([live.panorama(x, y, 0.0) for x, y in places])
        for path in files:
            route = read_route(path)
            xy, headings = route_poses(world, route, config)
            panoramas = np.stack([live.panorama(x, y, h) for (x, y), h in zip(xy, headings)])
            begins = _starts(xy, headings, starts, offset_m, free)
            for n in resolutions:
                sensor = scenefam.SensorConfig(resolution=n, levels=10, rotation_mode="sensor")
                memory = scenefam.views_from_panoramas(panoramas, sensor, elevation_deg=camera.elevation_deg)
                reference = scenefam.views_from_panoramas(sampled, sensor, elevation_deg=camera.elevation_deg)
                for name in models:
                    tracker = scenefam.TrackerConfig(
                        sensor=sensor,
                        model=make_model(name),
                        interval_deg=interval,
                        divisor=divisor,
                        max_steps=max_steps,
                    )
                    learned = tracker.model.learn(memory, geometry=sensor.geometry)
                    threshold = familiarity_threshold(reference, learned, divisor=divisor)
                    source = LiveSource(live, learned, xy, config=sensor, interval_deg=interval, step_m=STEP_M)
                    for k, s in enumerate(begins):
                        result = track(source, start=s[:2], heading_deg=s[2], threshold=threshold, **tracker.agent())
                        reached = max(source.route_progress(p) for p in result.positions)
                        rows.append(
                            (
                                path.stem,
                                round(route.length_m, 2),
                                name,
                                n,
                                k,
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
        name: {
            n: {
                "successes": sum(t["success"] for t in table if t["model"] == name and t["resolution"] == n),
                "runs": sum(1 for t in table if t["model"] == name and t["resolution"] == n),
                "completed_mean": round(
                    float(np.mean([t["completed"] for t in table if t["model"] == name and t["resolution"] == n])), 3
                ),
            }
            for n in resolutions
        }
        for name in models
    }
    _plot(out / "antroutes.png", table, summary, [p.stem for p in files], models, resolutions)
    lines = [
        f"Ant routes: {len(files)} real routes in the Seville ant world, learned every {LEARN_EVERY_M * 100:g} cm as "
        f"walked, {starts} starts {offset_m:g} m beside each start, {STEP_M * 100:g} cm steps, the camera turning; "
        f"{interval:g} deg, threshold {divisor:g}, {max_steps} steps at most",
        "model              N   reached the end   mean share of the route covered",
    ]
    for name in models:
        for n in resolutions:
            s = summary[name][n]
            lines.append(f"{name:17s} {n:3d}   {s['successes']:3d}/{s['runs']:<3d}           {s['completed_mean']:.2f}")
    return {"models": summary, "routes": len(files), "lines": lines}


def _starts(xy, headings, count: int, offset_m: float, free) -> list[tuple[float, float, float]]:
    """Starts ``offset_m`` left and right of the route's first learned place, facing its way."""
    out = []
    for side in (-90.0, 90.0)[:count]:
        b = math.radians(headings[0] + side)
        p = (float(xy[0, 0] + offset_m * math.sin(b)), float(xy[0, 1] + offset_m * math.cos(b)))
        if free(p):
            out.append((*p, float(headings[0])))
    return out


def _plot(path, table, summary, names, models, resolutions) -> None:
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(14, 4.6), gridspec_kw={"width_ratios": [3, 1]})
    width = 0.8 / (len(models) * len(resolutions))
    for j, (name, n) in enumerate((m, n) for m in models for n in resolutions):
        share = [
            np.mean([t["completed"] for t in table if t["route"] == r and t["model"] == name and t["resolution"] == n])
            for r in names
        ]
        axes[0].bar(np.arange(len(names)) + (j + 0.5) * width - 0.4, share, width, label=f"{name} {n} px")
    axes[0].set(
        xticks=range(len(names)),
        ylim=(0, 1.05),
        ylabel="share of the route covered (1: reached the end)",
        title="each ant route, mean over starts",
    )
    axes[0].set_xticklabels(names, rotation=60, fontsize=7)
    axes[0].legend(fontsize=6, ncol=2)
    for k, name in enumerate(models):
        axes[1].plot(
            list(resolutions),
            [summary[name][n]["successes"] / max(1, summary[name][n]["runs"]) for n in resolutions],
            marker="osD^v"[k % 5],
            label=name,
        )
    axes[1].set(
        xticks=list(resolutions), ylim=(-0.05, 1.05), xlabel="sensor N (px)", ylabel="share of runs reaching the end"
    )
    axes[1].legend(fontsize=7)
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
    quick={"routes": 2, "starts": 1, "resolutions": (10,), "models": ("perfect_memory",), "max_steps": 200},
    rows=(
        Row(
            "ant routes, perfect memory, 10x10: mean share of route covered",
            "models/perfect_memory/10/completed_mean",
            "-",
        ),
    ),
)
