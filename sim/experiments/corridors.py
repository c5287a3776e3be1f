"""The corridors and walkway of Figs 11 and 12: rendering a setting's centre line, and its
sensor views read from a file block by block."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from scenefam.aliasing import nearest_curve
from sim.render import RenderOptions
from sim.render.camera import PanoramaCamera

SETTINGS = (
    "glc_f2",
    "cec_f4",
    "cec_f1",
    "sec_f1",
    "sec_f2",
    "sec_f2a",
    "rh_f1",
    "dh_bsmt",
    "em_bsmt",
    "c_d_tnl",
    "d_e_tnl",
    "brooks_walk",
)
CORRIDOR_SENSOR = dict(resolution=100, levels=100, geometry="polar")


def render_path(world, out_file, *, frames: int, both_directions: bool, render: RenderOptions):
    from sim.render.survey import path_length, render_trajectory

    path = world.trajectories[0].waypoints
    return render_trajectory(
        world,
        path,
        out_file,
        speed=path_length(path) / (frames - 1),
        fps=1.0,
        both_directions=both_directions,
        **render.survey_options(PanoramaCamera()),
        progress=False,
    )


def file_views(path, config: scenefam.SensorConfig) -> np.ndarray:
    """Sensor views of every panorama of a survey file (``sim.agents.caches.survey_views``,
    which reads the panoramas block by block; not cached beside the file)."""
    from sim.agents.caches import survey_views
    from sim.io.survey_file import open_survey_file

    with open_survey_file(path) as land:
        return survey_views(land, config, cache=False)


def corridor_curves(names, cache: Path, *, frames, render: RenderOptions, clutter=None, seed=None):
    import worlds

    config = scenefam.SensorConfig(**CORRIDOR_SENSOR)
    out = {}
    for name in names:
        world = worlds.load_world(name)
        if clutter is not None:
            world = world.replace(clutter=clutter, seed=seed)
        tag = f"{world.name}-{world.spec_hash()[:10]}-f{frames}"
        f = render_path(world, cache / f"{tag}.h5", frames=frames, both_directions=False, render=render)
        views = file_views(f, config)
        matrix = scenefam.sad_all_pairs(views)
        out[name] = (matrix, nearest_curve(matrix, nearest=min(25, frames - 1)))
    return out
