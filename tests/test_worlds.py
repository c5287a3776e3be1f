"""Built-in worlds load, validate and build to MJCF that MuJoCo compiles and to trimesh; specs
are deterministic; clutter follows its level and seed; the lab's geometry answers ray tests."""

import numpy as np
import pytest
from builtin_worlds import builtin_params

import worlds
from sim.render.survey import survey_lattice
from worlds.mesh import Occluders, to_trimesh
from worlds.mjcf import to_mjcf
from worlds.model import mesh_soups
from worlds.rig import rig_parts

NAMES = worlds.builtin_names()


def test_sixteen_builtin_worlds():
    assert len(NAMES) == 16
    assert {"lab", "lab_corridor", "glc_f2", "brooks_walk", "c_d_tnl", "d_e_tnl"} <= set(NAMES)


@pytest.mark.parametrize("name", builtin_params())
def test_builtin_world_builds_everywhere(name):
    mujoco = pytest.importorskip("mujoco")
    world = worlds.load_world(name)  # runs check_world
    parts = worlds.world_parts(world)
    rig = sum(rig_parts(world), [])  # the survey rig's parts are geoms of their own
    assert bool(rig) == (name in ("lab", "lab_corridor", "lab_rearranged"))
    for merge in (False, True):
        model = mujoco.MjModel.from_xml_string(*to_mjcf(world, merge=merge))
        meshes = sum(model.geom(i).name.startswith("mesh_") for i in range(model.ngeom))
        assert bool(meshes) == bool(world.meshes)
        geoms = len(parts) + len(rig)
        if merge and geoms > 1:
            assert model.ngeom - meshes < geoms
        else:
            assert model.ngeom - meshes == geoms > 0
    assert 1 <= model.nlight <= 8
    scene = to_trimesh(world)
    assert len(scene.geometry) == len(parts) + sum(len(s) for _, s in mesh_soups(world))
    if world.trajectories:
        length = sum(
            np.hypot(*np.subtract(b, a))
            for a, b in zip(world.trajectories[0].waypoints, world.trajectories[0].waypoints[1:])
        )
        assert length >= 20.0  # long enough for the 50-scene straight-line analysis


def test_lattice_sizes_match_the_paper():
    assert len(survey_lattice(worlds.load_world("lab"))) == 1800
    lat = survey_lattice(worlds.load_world("lab_corridor"))
    assert len(lat) == 2816
    lat.index(30, 5)
    lat.index(55, 15)


def test_same_spec_and_seed_build_identical_mjcf():
    a = to_mjcf(worlds.load_world("lab"))
    b = to_mjcf(worlds.load_world("lab"))
    assert a[0] == b[0] and a[1] == b[1]
    w = worlds.load_world("sec_f2")
    assert worlds.load_world("sec_f2").spec_hash() == w.spec_hash()
    assert w.replace(seed=1).spec_hash() != w.spec_hash()


def test_seed_changes_the_clutter_layout():
    w = worlds.load_world("glc_f2").replace(clutter=0.5)
    a = [o.position for o in worlds.all_objects(w) if not o.structural]
    b = [o.position for o in worlds.all_objects(w.replace(seed=7)) if not o.structural]
    assert a and b and a != b
    assert to_mjcf(w)[0] != to_mjcf(w.replace(seed=7))[0]


@pytest.mark.parametrize("name", ["glc_f2", "cec_f4", "lab"])
def test_clutter_zero_is_bare_and_one_is_full(name):
    w = worlds.load_world(name)
    bare = [o for o in worlds.all_objects(w.replace(clutter=0.0)) if not o.structural]
    full = [o for o in worlds.all_objects(w.replace(clutter=1.0)) if not o.structural]
    assert bare == []
    assert len(full) == w.max_clutter  # round(clutter * max_objects) objects, all placed
    assert len(worlds.world_parts(w.replace(clutter=1.0))) > len(worlds.world_parts(w.replace(clutter=0.0)))
    worlds.check_world(w.replace(clutter=1.0))  # full clutter keeps the survey nodes free


def test_doorway_hides_the_corridor_end_from_the_lab():
    world = worlds.load_world("lab_corridor")
    lat = survey_lattice(world)
    z = world.camera_height
    a = (*lat.xy[lat.index(30, 5)], z)
    b = (*lat.xy[lat.index(55, 15)], z)
    occ = Occluders(world)
    assert not occ.visible(a, b)
    # ...while two nodes in the open lab see each other, and the doorway is seen through.
    assert occ.visible((*lat.xy[lat.index(30, 5)], z), (*lat.xy[lat.index(35, 10)], z))
    assert occ.visible((*lat.xy[lat.index(45, 7)], z), (*lat.xy[lat.index(52, 7)], z))


def test_every_survey_node_lies_in_free_space():
    from worlds.check import NODE_CLEARANCE

    world = worlds.load_world("lab_corridor")
    lat = survey_lattice(world)
    pts = np.column_stack([lat.xy, np.full(len(lat), world.camera_height)])
    for part in worlds.world_parts(world):
        assert not part.contains_many(pts, NODE_CLEARANCE).any(), part.name


def test_perturbation_moves_objects_and_changes_lights():
    w = worlds.load_world("lab")
    p = worlds.perturb(w, moved=4, max_shift=0.3, seed=1)
    before = {o.name: o.position for o in worlds.all_objects(w)}
    after = {o.name: o.position for o in p.objects}
    moved = [n for n in before if before[n] != after[n]]
    assert 1 <= len(moved) <= 4
    for n in moved:
        assert np.hypot(*np.subtract(before[n], after[n])) <= 0.3 + 1e-9
    assert [li.intensity for li in p.lights] != [li.intensity for li in w.lights]
    assert worlds.perturb(w, moved=4, seed=1) == p  # deterministic
    assert worlds.perturb(w, moved=4, seed=2) != p
