"""The merged scene renders as the per-part primitives do: its meshes copy MuJoCo's own
tessellation and texture coordinates, each built-in world agrees with its unmerged form within
a gray level, culling changes no pixel, and the merged MJCF is deterministic."""

import numpy as np
import pytest
from builtin_worlds import builtin_params

import worlds
from sim.render.camera import PanoramaCamera
from worlds.mjcf import to_mjcf
from worlds.parts import Part
from worlds.specload import world_from_dict
from worlds.tessellate import part_triangles

mujoco = pytest.importorskip("mujoco")
from sim.render.mujoco_renderer import MujocoRenderer  # noqa: E402
from sim.render.survey import survey_nodes, trajectory_nodes  # noqa: E402
from worlds.rig import rig_parts  # noqa: E402

pytestmark = pytest.mark.render

CAMERA = PanoramaCamera(face_size=64, width=256, height=64)


def _poses(world, count=3):
    if world.survey is not None:
        nodes = survey_nodes(world)
    else:
        nodes = trajectory_nodes(world.trajectories[0].waypoints, camera_height=world.camera_height)
    pick = np.linspace(0, len(nodes["x"]) - 1, count + 2).astype(int)[1:-1]
    rigs = [
        None if "rig_x" not in nodes or np.isnan(nodes["rig_x"][i]) else (nodes["rig_x"][i], nodes["rig_y"][i])
        for i in pick
    ]
    return [
        (nodes["x"][i], nodes["y"][i], nodes["heading"][i] + 23.0 * k, rig)
        for k, (i, rig) in enumerate(zip(pick, rigs))
    ]


@pytest.mark.parametrize("name", builtin_params())
def test_merged_world_agrees_with_its_primitives(name):
    world = worlds.load_world(name)
    with MujocoRenderer(world, CAMERA, merge=False) as plain, MujocoRenderer(world, CAMERA) as merged:
        meshes = sum(plain.model.geom(i).name.startswith("mesh_") for i in range(plain.model.ngeom))
        primitives = len(worlds.world_parts(world)) + len(sum(rig_parts(world), []))
        assert plain.model.ngeom == primitives + meshes  # a mesh world's meshes are meshes in either form
        assert merged.model.ngeom < plain.model.ngeom or (world.meshes and primitives == 1)
        for x, y, heading, rig in _poses(world):
            a = plain.panorama(x, y, heading, rig=rig).astype(int)
            b = merged.panorama(x, y, heading, rig=rig).astype(int)
            diff = np.abs(a - b)
            assert diff.mean() < 1.0, (name, x, y, diff.mean(), diff.max())
            assert (diff > 16).mean() < 0.01  # what differs is a few edge pixels, not a surface


def _single_part_world(part_spec: dict) -> dict:
    return {
        "name": "one_part",
        "seed": 2,
        "camera_height": 1.0,
        "ambient": 0.3,
        "materials": {
            "paint": {"color": [0.8, 0.8, 0.8]},
            "brick": {"color": [0.7, 0.4, 0.3], "texture": "brick", "texture_size": 0.4},
            "wood": {"color": [0.6, 0.4, 0.2], "texture": "wood", "texture_size": 0.7},
        },
        "spaces": [
            {
                "name": "room",
                "min": [0.0, 0.0],
                "max": [6.0, 6.0],
                "height": 3.0,
                "wall_material": "paint",
                "floor_material": "paint",
                "ceiling_material": "paint",
            }
        ],
        "lights": [{"position": [1.5, 2.0, 2.6]}, {"position": [4.5, 4.0, 2.6], "intensity": 0.5}],
        "objects": [part_spec],
    }


@pytest.mark.parametrize(
    "obj",
    [
        {
            "type": "block",
            "name": "crate",
            "position": [3.0, 4.2],
            "facing": 30,
            "size": [1.2, 0.8, 1.5],
            "material": "brick",
        },
        {
            "type": "block",
            "name": "slab",
            "position": [2.2, 4.0],
            "facing": 200,
            "size": [2.0, 0.3, 0.9],
            "material": "wood",
        },
        {"type": "bin", "name": "drum", "position": [3.6, 4.4], "size": [0.8, 0.8, 1.6], "material": "brick"},
        {
            "type": "pipe",
            "name": "duct",
            "position": [2.6, 4.6],
            "facing": 60,
            "size": [1.6, 0.6, 0.6],
            "z": 1.0,
            "material": "wood",
        },
    ],
)
def test_mesh_copies_mujoco_primitive_with_its_texture(obj):
    # Parts with no edge short enough to be coarsened: the mesh must draw the pixels of
    # MuJoCo's primitive, texture coordinates and per-vertex lighting included.
    world = world_from_dict(_single_part_world(obj))
    assert any(p.material in ("brick", "wood") for p in worlds.world_parts(world))
    camera = PanoramaCamera(face_size=128, width=512, height=128)
    with MujocoRenderer(world, camera, merge=False) as plain, MujocoRenderer(world, camera) as merged:
        a = plain.panorama(3.0, 2.0, 0.0).astype(int)
        b = merged.panorama(3.0, 2.0, 0.0).astype(int)
    diff = np.abs(a - b)
    assert diff.max() <= 1 and diff.mean() < 0.01, (diff.mean(), diff.max())


def test_part_triangles_follow_mujoco_box_layout():
    part = Part(name="b", shape="box", center=(1.0, 2.0, 0.5), size=(0.4, 0.6, 1.0), yaw=90.0)
    tris = part_triangles(part)
    corners = tris.vertices.reshape(-1, 3)
    # A compass yaw of 90 turns the part's x (0.4 m) onto world -y and its y (0.6 m) onto x.
    assert np.allclose(corners.min(0), [0.7, 1.8, 0.0]) and np.allclose(corners.max(0), [1.3, 2.2, 1.0])
    # Every normal is a unit vector pointing out of the box.
    assert np.allclose(np.linalg.norm(tris.normals, axis=-1), 1.0)
    outward = np.einsum("tvk,tvk->tv", tris.vertices - np.array(part.center), tris.normals)
    assert (outward > 0).all()
    coarse = part_triangles(part, coarse_below=0.5)
    assert len(coarse) < len(tris)
    assert np.allclose(coarse.vertices.reshape(-1, 3).min(0), corners.min(0))


def test_culling_changes_no_pixel():
    world = worlds.load_world("lab")
    with MujocoRenderer(world, CAMERA, cull=False) as every, MujocoRenderer(world, CAMERA) as culled:
        for x, y, heading, rig in _poses(world, 4):  # the rig's geoms culled where they are moved
            assert np.array_equal(every.panorama(x, y, heading, rig=rig), culled.panorama(x, y, heading, rig=rig))


def test_merged_mjcf_is_deterministic():
    world = worlds.load_world("lab_corridor")
    xml, assets = to_mjcf(world)
    again = to_mjcf(worlds.load_world("lab_corridor"))
    assert (xml, assets) == again
    assert any(name.endswith(".msh") for name in assets)
    assert to_mjcf(world.replace(seed=world.seed + 1)) != (xml, assets)


def test_surface_grain_agrees_merged_and_unmerged():
    world = worlds.load_world("sec_f2a").replace(surface_detail=0.3)
    with MujocoRenderer(world, CAMERA, merge=False) as plain, MujocoRenderer(world, CAMERA) as merged:
        flat = MujocoRenderer(world.replace(surface_detail=0.0), CAMERA)
        for x, y, heading, _ in _poses(world):
            a = plain.panorama(x, y, heading).astype(int)
            b = merged.panorama(x, y, heading).astype(int)
            assert np.abs(a - b).mean() < 1.0
            # The grain adds detail: neighbouring pixels differ more than on flat colours.
            assert (
                np.abs(np.diff(b, axis=1)).mean()
                > np.abs(np.diff(flat.panorama(x, y, heading).astype(int), axis=1)).mean()
            )
        flat.close()


def test_plain_colours_share_a_palette_and_keep_their_pixels():
    # Six boxes of six colours and a slab whose middle vertex lies right under a lamp: lit above
    # LIT_LIMIT, the slab must keep its own coloured material (a palette texel would darken it),
    # the boxes share one palette mesh per floor cell. Each part's pixels must be its primitive's.
    spec = _single_part_world({"type": "block", "name": "b0", "position": [3.0, 4.2], "size": [0.4, 0.4, 0.4]})
    colours = [[0.9, 0.1, 0.1], [0.1, 0.8, 0.2], [0.2, 0.3, 0.9], [0.9, 0.9, 0.2], [0.6, 0.2, 0.7], [0.3, 0.3, 0.3]]
    spec["materials"].update({f"c{k}": {"color": c} for k, c in enumerate(colours)})
    spec["materials"]["hot"] = {"color": [0.95, 0.95, 0.95]}
    spec["objects"] = [
        {
            "type": "block",
            "name": f"b{k}",
            "position": [1.0 + 0.7 * k, 4.5],
            "size": [0.4, 0.4, 0.4],
            "material": f"c{k}",
        }
        for k in range(len(colours))
    ] + [
        {"type": "block", "name": "slab", "position": [1.5, 2.0], "size": [0.8, 0.8, 0.1], "z": 2.45, "material": "hot"}
    ]
    world = world_from_dict(spec)
    xml, _ = to_mjcf(world)
    assert 'texture="tex_palette"' in xml
    assert 'name="_colour_0"' in xml  # the slab under the lamp
    camera = PanoramaCamera(face_size=128, width=512, height=128)
    with MujocoRenderer(world, camera, merge=False) as plain, MujocoRenderer(world, camera) as merged:
        assert merged.model.ngeom < plain.model.ngeom
        for x, y, heading in [(3.0, 2.0, 0.0), (1.5, 3.0, 30.0)]:
            a = plain.panorama(x, y, heading).astype(int)
            b = merged.panorama(x, y, heading).astype(int)
            diff = np.abs(a - b)
            assert diff.max() <= 2 and diff.mean() < 0.05, (diff.mean(), diff.max())


def test_small_cylinders_stay_within_their_sag():
    from worlds.tessellate import MIN_SLICES, NUMSLICES, SAG_M, slices_within_sag

    for radius in (0.002, 0.01, 0.015, 0.03, 0.06, 0.2):
        n = slices_within_sag(radius)
        assert MIN_SLICES <= n <= NUMSLICES
        if n < NUMSLICES and n > MIN_SLICES:  # the fewest sides that keep the outline within SAG_M
            assert radius * (1 - np.cos(np.pi / n)) <= SAG_M < radius * (1 - np.cos(np.pi / (n - 1)))
    bottle = Part(name="bottle", shape="cylinder", center=(0.0, 0.0, 1.0), size=(0.03, 0.03, 0.25))
    assert len(part_triangles(bottle, coarse_below=0.5)) < len(part_triangles(bottle))


def test_dressed_lab_survey_is_byte_identical_across_worker_counts(tmp_path):
    # The merged, palette-textured model rendered by one process or by two gives the same file.
    from sim.render.survey import survey
    from worlds.spec import Region
    from worlds.spec import Survey as SurveySpec

    base = worlds.load_world("lab")
    block = SurveySpec(origin=base.survey.origin, pitch=base.survey.pitch, regions=(Region("lab", (18, 19), (1, 45)),))
    world = base.replace(survey=block)
    one = survey(world, tmp_path / "one.h5", camera=CAMERA, gl="osmesa", workers=1, progress=False)
    two = survey(world, tmp_path / "two.h5", camera=CAMERA, gl="osmesa", workers=2, progress=False)
    assert one.read_bytes() == two.read_bytes()
