"""The survey rig (worlds.rig): its geometry as the paper gives it, where each node's rig stands,
bad rig values named, and renders in which the track shows where it must and nowhere else."""

import numpy as np
import pytest

import worlds
from sim.render.camera import PanoramaCamera
from sim.render.survey import survey_lattice, survey_nodes
from worlds import rig
from worlds.check import check_world
from worlds.spec import WorldSpecError
from worlds.specload import world_from_dict


def _room(rig_name: str = "rail", *, points=(1, 9), camera_height: float = 1.28) -> dict:
    """A bare 8 x 5 m room with one survey region of 3 transects along the middle."""
    return {
        "name": "rig_room",
        "seed": 1,
        "camera_height": camera_height,
        "ambient": 0.3,
        "materials": {"paint": {"color": [0.5, 0.5, 0.5]}},
        "spaces": [
            {
                "name": "room",
                "min": [0.0, 0.0],
                "max": [8.0, 5.0],
                "height": 2.8,
                "wall_material": "paint",
                "floor_material": "paint",
                "ceiling_material": "paint",
            }
        ],
        "lights": [{"position": [4.0, 2.5, 2.6], "intensity": 0.6}],
        "survey": {
            "origin": [3.492, 2.246],
            "pitch": 0.127,
            "regions": [{"name": "grid", "transects": [1, 3], "points": list(points), "rig": rig_name}],
        },
    }


def test_rail_rig_is_the_papers():
    track, car = rig.rail_parts(1.28, 0.127)
    by_name = {p.name: p for p in track + car}
    beam = by_name["rig/beam"]
    assert beam.size[0] == pytest.approx(6.1)  # two 6.1 m C-channels ...
    assert beam.size[1:] == pytest.approx((0.05, 0.051))  # ... 2.5 cm wide each, 5.1 cm tall
    rail_top = max(p.center[2] + p.size[2] / 2 for p in track if p.name.startswith("rig/rail_"))
    assert rail_top == pytest.approx(1.15)  # the track at 115 cm, the lens at 128 cm
    ties = sorted(p.center[0] for p in track if p.name.startswith("rig/tie_"))
    assert np.allclose(np.diff(ties), 0.127) and min(abs(t) for t in ties) == pytest.approx(0.0)  # a tie per node
    for side, sign in (("west", -1), ("east", 1)):
        block = by_name[f"rig/block_{side}"]
        assert block.center[0] == pytest.approx(sign * (3.05 - 1.5))  # 1.5 m in from the track's ends
        assert block.center[2] + block.size[2] / 2 == pytest.approx(
            beam.center[2] - beam.size[2] / 2
        )  # it carries the beam
        top = by_name[f"rig/cart_{side}_top"]
        assert top.center[2] + top.size[2] / 2 == pytest.approx(block.center[2] - block.size[2] / 2)  # on the cart
    assert all(p.rgb is not None for p in track + car)
    assert rig.rail_parts(1.28, 0.127) == (track, car)  # no randomness


def test_each_node_gets_its_transect_track_centred_on_its_region():
    world = worlds.load_world("lab_corridor")
    nodes = survey_nodes(world)
    lattice = survey_lattice(world)
    region = {name: np.zeros(len(lattice), bool) for name in ("lab", "entry", "threshold", "corridor")}
    for g in world.survey.regions:
        region[g.name] = (
            (lattice.transects >= g.transects[0])
            & (lattice.transects <= g.transects[1])
            & (lattice.points >= g.points[0])
            & (lattice.points <= g.points[1])
        )
    railed = region["lab"] | region["corridor"]
    assert np.isnan(nodes["rig_x"][~railed]).all() and np.isnan(nodes["rig_y"][~railed]).all()
    point_23_x = 0.856 + 22 * 0.127  # the middle of points 1-45
    assert np.allclose(nodes["rig_x"][railed], point_23_x)
    assert np.array_equal(nodes["rig_y"][railed], nodes["y"][railed])
    reach = np.abs(nodes["x"][railed] - nodes["rig_x"][railed]).max()
    assert reach <= rig.half_reach()


def test_bad_rig_values_are_named():
    with pytest.raises(WorldSpecError, match=r"rig: 'rails' is not allowed; choose one of: none, rail"):
        world_from_dict(_room("rails"))
    with pytest.raises(WorldSpecError, match=r"survey\.regions\[0\] \(grid\)\.rig: 'rail': points 1-60 reach"):
        check_world(world_from_dict(_room(points=(1, 60))))
    with pytest.raises(WorldSpecError, match=r"camera_height=0\.5: the rail rig .* at least 0\.645 m high"):
        check_world(world_from_dict(_room(camera_height=0.5)))
    check_world(world_from_dict(_room()))


@pytest.mark.render
def test_the_track_shows_east_and_west_below_the_horizon_only():
    from sim.render.mujoco_renderer import MujocoRenderer

    camera = PanoramaCamera(face_size=96, width=360, height=90)
    with_rig, without = world_from_dict(_room("rail")), world_from_dict(_room("none"))
    nodes = survey_nodes(with_rig)
    k = 4  # transect 1, point 5: the track's centre
    x, y, z = (float(nodes[c][k]) for c in ("x", "y", "z"))
    origin = (float(nodes["rig_x"][k]), float(nodes["rig_y"][k]))
    assert origin == pytest.approx((x, y))
    with MujocoRenderer(with_rig, camera) as r, MujocoRenderer(without, camera) as bare:
        shown = r.panorama(x, y, 0.0, z, rig=origin).astype(int)
        hidden = r.panorama(x, y, 0.0, z)
        plain = bare.panorama(x, y, 0.0, z)
        turned = r.panorama(x, y, 90.0, z, rig=origin).astype(int)
    assert np.array_equal(hidden, plain)  # a pose without a rig sees the room alone
    changed = np.abs(shown - plain) > 8
    rows, cols = np.nonzero(changed)
    assert len(rows) > 100
    assert (rows >= 45).all()  # below the horizon (row 45 of 90 over -45..45)
    azimuth = cols * 360.0 / camera.width  # clockwise from north
    off_axis = np.minimum(np.abs(azimuth - 90.0), np.abs(azimuth - 270.0))
    assert np.mean(off_axis < 30.0) > 0.95  # the track runs east and west
    # Turning the camera to face east turns the panorama, the rig staying on its line.
    assert np.mean(np.abs(np.roll(turned, 90, axis=1) - shown)) < 1.0


@pytest.mark.render
def test_merged_and_unmerged_rigs_agree():
    from sim.render.mujoco_renderer import MujocoRenderer

    camera = PanoramaCamera(face_size=96, width=360, height=90)
    world = world_from_dict(_room("rail"))
    nodes = survey_nodes(world)
    with MujocoRenderer(world, camera) as merged, MujocoRenderer(world, camera, merge=False) as plain:
        for k in (0, 8, 13):
            pose = (float(nodes["x"][k]), float(nodes["y"][k]), 0.0, float(nodes["z"][k]))
            origin = (float(nodes["rig_x"][k]), float(nodes["rig_y"][k]))
            a = merged.panorama(*pose, rig=origin).astype(int)
            b = plain.panorama(*pose, rig=origin).astype(int)
            assert np.abs(a - b).mean() < 0.5


@pytest.mark.render
def test_pyrender_draws_the_rig_where_mujoco_does():
    pytest.importorskip("pyrender")
    from sim.render.mujoco_renderer import MujocoRenderer
    from sim.render.pyrender_renderer import PyrenderRenderer

    camera = PanoramaCamera(face_size=96, width=360, height=90)
    world = world_from_dict(_room("rail"))
    nodes = survey_nodes(world)
    pose = (float(nodes["x"][2]), float(nodes["y"][2]), 0.0, float(nodes["z"][2]))
    origin = (float(nodes["rig_x"][2]), float(nodes["rig_y"][2]))
    masks = []
    for cls in (MujocoRenderer, PyrenderRenderer):
        with cls(world, camera) as r:
            masks.append(np.abs(r.panorama(*pose, rig=origin).astype(int) - r.panorama(*pose)) > 8)
    overlap = (masks[0] & masks[1]).sum() / max(masks[0].sum(), masks[1].sum())
    assert overlap > 0.7  # the same track in the same place; the renderers differ in light, not geometry


def test_a_cut_survey_keeps_each_nodes_rig_where_it_stood():
    from sim.sweep.worlds import survey_world

    whole = worlds.load_world("lab_corridor")
    cut = survey_world(whole, ((38, 52), (5, 10)))
    assert [(g.name, g.transects, g.points, g.rig) for g in cut.survey.regions] == [
        ("sweep_lab", (38, 40), (5, 10), "rail"),
        ("sweep_entry", (41, 47), (5, 10), "none"),
        ("sweep_threshold", (48, 50), (5, 10), "none"),
        ("sweep_corridor", (51, 52), (5, 10), "rail"),
    ]
    check_world(cut)
    before, after = survey_nodes(whole), survey_nodes(cut)
    where = {(t, p): k for k, (t, p) in enumerate(zip(before["transect"], before["point"]))}
    same = [where[(t, p)] for t, p in zip(after["transect"], after["point"])]
    for column in ("rig_x", "rig_y"):  # the track did not move because fewer nodes were shot
        assert np.array_equal(after[column], before[column][same], equal_nan=True)


def test_track_point_centres_the_track():
    spec = _room()
    spec["survey"]["regions"][0]["track_point"] = 2
    nodes = survey_nodes(world_from_dict(spec))
    assert np.allclose(nodes["rig_x"], 3.492 + 0.127)
    spec["survey"]["regions"][0]["track_point"] = 0
    with pytest.raises(WorldSpecError, match=r"track_point: 0 is below the minimum 1"):
        world_from_dict(spec)
