"""The lamps baked into the mesh normals draw what GL's lamps drew: every built-in world within a
gray level, the survey rig lit again wherever it moves, and a model that cannot be baked keeps
its lamps, or is refused by name when baking is asked for."""

import copy

import numpy as np
import pytest
from builtin_worlds import builtin_params
from test_rig import _room

import worlds
from sim.render.camera import PanoramaCamera
from sim.render.survey import survey_nodes
from worlds.specload import world_from_dict

mujoco = pytest.importorskip("mujoco")
from sim.render.mujoco_renderer import LIGHTS, MujocoRenderer  # noqa: E402

pytestmark = pytest.mark.render

CAMERA = PanoramaCamera(face_size=64, width=256, height=64)


def _survey_poses(world, picks):
    nodes = survey_nodes(world)
    for k in picks:
        rig = None if np.isnan(nodes["rig_x"][k]) else (float(nodes["rig_x"][k]), float(nodes["rig_y"][k]))
        yield float(nodes["x"][k]), float(nodes["y"][k]), float(nodes["heading"][k]) + 17.0 * k, rig


@pytest.mark.parametrize("name", builtin_params())
def test_baked_world_draws_what_its_lamps_drew(name):
    world = worlds.load_world(name)
    with (
        MujocoRenderer(world, CAMERA, light="lamps", nearest_palettes=False) as lit,
        MujocoRenderer(world, CAMERA) as baked,
    ):
        assert baked.light == ("lamps" if not world.lights else "baked")
        if world.survey is not None:
            n = len(survey_nodes(world)["x"])
            poses = list(_survey_poses(world, np.linspace(0, n - 1, 4).astype(int)))
        else:
            poses = [(*world.trajectories[0].waypoints[0][:2], 30.0, None)]
        for x, y, heading, rig in poses:
            diff = np.abs(lit.panorama(x, y, heading, rig=rig).astype(int) - baked.panorama(x, y, heading, rig=rig))
            assert diff.max() <= 1, (name, x, y, diff.max())
            assert diff.mean() < 0.01


def test_the_rig_is_lit_again_where_it_moves():
    world = world_from_dict(_room("rail"))
    picks = (0, 1, 9, 10, 18, 0)  # along a transect, to the next two, and back to the first node
    with MujocoRenderer(world, CAMERA, light="lamps") as lit, MujocoRenderer(world, CAMERA, light="baked") as baked:
        for x, y, heading, rig in _survey_poses(world, picks):
            a = lit.panorama(x, y, heading, rig=rig).astype(int)
            b = baked.panorama(x, y, heading, rig=rig).astype(int)
            assert np.abs(a - b).max() <= 1, (x, y, rig)
            assert np.abs(a - baked.panorama(x, y, heading).astype(int)).max() > 8  # the rig is in view


def test_lamps_of_two_colours_stay_lamps():
    spec = copy.deepcopy(_room("none"))
    spec["lights"] = [
        {"position": [2.0, 2.5, 2.6], "intensity": 0.6, "color": [1.0, 0.8, 0.6]},
        {"position": [6.0, 2.5, 2.6], "intensity": 0.6},
    ]
    world = world_from_dict(spec)
    with MujocoRenderer(world, CAMERA) as auto:
        assert auto.light == "lamps"
    with pytest.raises(ValueError, match="light='baked'.*the lamps differ in colour"):
        MujocoRenderer(world, CAMERA, light="baked")


def test_an_unknown_light_is_refused_with_the_valid_names():
    world = world_from_dict(_room("none"))
    with pytest.raises(ValueError, match="light='sun' .*" + ", ".join(LIGHTS)):
        MujocoRenderer(world, CAMERA, light="sun")


def test_palettes_sampled_nearest_change_no_pixel():
    world = worlds.load_world("cec_f1")
    with (
        MujocoRenderer(world, CAMERA, nearest_palettes=False) as mipmapped,
        MujocoRenderer(world, CAMERA) as nearest,
    ):
        for x, y, heading, rig in _survey_poses(world, (5, 400)):
            assert np.array_equal(mipmapped.panorama(x, y, heading, rig=rig), nearest.panorama(x, y, heading, rig=rig))
