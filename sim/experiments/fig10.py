"""Fig 10: a free cart path rendered in the lab months later, recapitulated on the survey with views 1-3."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from scenefam.tracking import RUN_COLUMNS, familiarity_threshold, route_from_frames
from sim.experiments.base import SurveyViews, months_later, route_setup, run_agent
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.paths import CORNER_RADIUS_M
from sim.plots.maps import run_panel, save_maps
from sim.render import RenderOptions

# The pushed cart, in metres: from the fume hood, round the island, to the bookshelf.
PATH = [(6.06, 1.64), (6.06, 5.45), (1.45, 5.45), (1.45, 1.6), (2.25, 1.3)]


def cart_path(world, target: Path, *, frames: int, corner_radius: float, options: dict):
    """The pushed cart's ``frames`` frames along ``PATH`` in ``world``, rendered into ``target``
    (reused when up to date): (panoramas, (n, 2) positions, headings)."""
    from sim.io.survey_file import open_survey_file
    from sim.render.survey import path_length, render_trajectory

    render_trajectory(
        world,
        PATH,
        target,
        speed=path_length(PATH, corner_radius=corner_radius) / (frames - 1),
        fps=1.0,
        corner_radius=corner_radius,
        **options,
        progress=False,
    )
    with open_survey_file(target) as traj:
        return (
            traj.panoramas[()],
            np.column_stack([traj.nodes["x"], traj.nodes["y"]]),
            np.asarray(traj.nodes["heading"]),
        )


def run(
    survey: SurveyViews,
    out: Path,
    *,
    world_name: str = "lab",
    resolutions=(5, 10, 20, 40, 80, 100),
    interval: float = 1.0,
    divisor: float = 4.0,
    frames: int = 50,
    corner_radius: float = CORNER_RADIUS_M,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """A U-shaped route from 50 frames rendered along a free path in a perturbed copy of the
    laboratory ("months later"), the cart turning its corners on ``corner_radius`` metres,
    recapitulated on the original survey with views 1-3."""
    import worlds
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import path_length

    lat = survey.lattice
    later = months_later(worlds.load_world(world_name), seed=8)
    length = path_length(PATH, corner_radius=corner_radius)
    options = render.survey_options(PanoramaCamera(**survey.camera()))
    frame_panos, frame_xy, frame_heading = cart_path(
        later, out / "fig10_trajectory.h5", frames=frames, corner_radius=corner_radius, options=options
    )
    route = route_from_frames(lat, frame_xy, frame_heading)
    nearest = route.nodes
    rows, panels, outcome = [], [], {}
    survey.views_at(resolutions)  # all resolutions in one pass over the panoramas
    for n in resolutions:
        config = scenefam.SensorConfig(resolution=n, levels=10, geometry="polar")
        # each frame at the cart's own heading
        memory = scenefam.views_from_panoramas(frame_panos, config, elevation_deg=options["camera"].elevation_deg)
        views, memory, source = route_setup(survey, route, n, interval=interval, memory=memory, route_xy=frame_xy)
        threshold = familiarity_threshold(views, memory, divisor=divisor)
        result, (agent_path, considered) = run_agent(
            source, lat, int(nearest[0]), float(frame_heading[0]), threshold, views=3, max_steps=400
        )
        outcome[n] = result.summary()
        rows.append((n, *result.row()))
        panels.append(
            run_panel(
                lat,
                source.table,
                frame_xy,
                [(agent_path, considered, result.success)],
                f"Fig 10 {n}x{n} (views 1-3): {'success' if result.success else result.failure_mode}, "
                f"D = {result.D:.1f} m",
            )
        )
    save_maps(out / "fig10_maps.png", panels, ncols=3)
    write_csv(out / "results.csv", ["resolution", *RUN_COLUMNS], rows)
    lines = [
        f"Fig 10: U-shaped cart path ({frames} frames, {length:.1f} m, corners rounded on {corner_radius:g} m) "
        "rendered in a perturbed lab "
        "(4 objects moved up to 0.3 m, lights changed), recapitulated on the original survey, views 1-3, "
        f"{interval:g} deg, threshold {divisor:g}",
        *(
            f"{n}x{n}: {'success' if o['success'] else 'failed (' + str(o['failure_mode']) + ')'}, T = {o['T']}, "
            f"D = {o['D']:.1f} m, {o['steps']} steps"
            + ("" if o["success"] else f", ended {o['end_distance_m']:.1f} m from the end")
            for n, o in outcome.items()
        ),
        "paper: recapitulated from 10x10 up (its 5x5 could not make the first turn, S8 Video); more accurately "
        "at higher resolutions than at 10x10",
    ]
    return {"runs": outcome, "corner_radius_m": corner_radius, "lines": lines}


SPEC = Experiment(
    name="fig10",
    run=run,
    figure="fig10_maps.png",
    claim="A free cart path recorded months later is recapitulated with views 1-3.",
    renders=True,
    quick={"resolutions": (10,), "frames": 12},
    rows=(
        Row("success, 10x10 (views 1-3)", "runs/10/success", "recapitulated"),
        Row(
            "success, 40x40 (views 1-3)",
            "runs/40/success",
            "recapitulated",
            # The paper's own 5 x 5 sensor "was unable to make the first turn" (S8 Video): from 10 x 10 up.
            "recapitulated from 10x10 up",
            lambda r: all(v["success"] for n, v in r["runs"].items() if int(n) >= 10),
        ),
    ),
)
