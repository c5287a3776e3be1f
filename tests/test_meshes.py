"""Worlds from elsewhere: triangle meshes in BoB's ant-world .bin, MATLAB .mat and trimesh's
formats, and recorded routes (BoB's route .bin, CSV). Small files made here whose renders are
known by construction; the real Seville ant world and an ant's route where the data is present
(``../shared/data/antworld``, read in place, never copied)."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

import worlds
from sim.io.routes import read_route
from worlds.meshfile import MeshFileError, read_mesh
from worlds.spec import WorldSpecError
from worlds.specload import world_from_dict

ANTWORLD = Path(os.environ.get("SCENEFAM_ANTWORLD", "/nonexistent"))
needs_data = pytest.mark.skipif(
    not (ANTWORLD / "world5000_gray.bin").is_file(),
    reason="BoB's ant-world data is not here (set SCENEFAM_ANTWORLD to its folder)",
)

# A wall 2 m due east of the origin, x = 2, y -5..5, z -1..3: two triangles, grey 0.5.
WALL = np.array(
    [
        [[2.0, -5.0, -1.0], [2.0, 5.0, -1.0], [2.0, 5.0, 3.0]],
        [[2.0, -5.0, -1.0], [2.0, 5.0, 3.0], [2.0, -5.0, 3.0]],
    ]
)


def write_bob(path, triangles, grey):
    """BoB's layout: float64, column-major; X, Y, Z of each vertex, triangle order; 3 colour columns."""
    t = np.asarray(triangles, np.float64)
    cols = [t[:, v, c] for c in range(3) for v in range(3)] + [np.asarray(grey, np.float64)] * 3
    np.concatenate(cols).astype("<f8").tofile(path)


def mesh_world(path, **mesh):
    return world_from_dict(
        {
            "name": "wall",
            "ambient": 1.0,
            "sky_color": [0.0, 0.0, 0.0],
            "camera_height": 1.0,
            "materials": {"ground": {"color": [0.0, 0.0, 0.0]}},
            "spaces": [
                {
                    "name": "field",
                    "min": [-1.5, -1.5],
                    "max": [1.5, 1.5],
                    "height": 3.0,
                    "wall_material": "ground",
                    "floor_material": "ground",
                    "outdoor": True,
                    "apron": 0.0,
                }
            ],
            "meshes": [{"name": "wall", "file": str(path), **mesh}],
        },
        source=str(Path(path).parent / "spec.toml"),
    )


def test_bob_layout_reads_back_exactly(tmp_path):
    write_bob(tmp_path / "w.bin", WALL, [0.5, 0.25])
    (soup,) = read_mesh(tmp_path / "w.bin")
    assert np.array_equal(soup.triangles, WALL)
    assert np.array_equal(soup.colours, [[0.5] * 3, [0.25] * 3])


def test_mat_and_obj_give_the_bob_files_triangles(tmp_path):
    import scipy.io
    import trimesh

    scipy.io.savemat(
        tmp_path / "w.mat", {"X": WALL[:, :, 0], "Y": WALL[:, :, 1], "Z": WALL[:, :, 2], "colp": [[0.5] * 3] * 2}
    )
    (mat,) = read_mesh(tmp_path / "w.mat")
    assert np.array_equal(mat.triangles, WALL) and np.array_equal(mat.colours, [[0.5] * 3] * 2)
    mesh = trimesh.Trimesh(WALL.reshape(-1, 3), np.arange(6).reshape(2, 3), process=False)
    mesh.visual.face_colors = [[255, 0, 0, 255], [0, 0, 255, 255]]
    mesh.export(tmp_path / "w.ply")
    (ply,) = read_mesh(tmp_path / "w.ply")
    assert np.allclose(ply.triangles, WALL)
    assert np.array_equal(ply.colours, [[1, 0, 0], [0, 0, 1]])  # per face, not blended across faces


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda p: p.write_bytes(b"\0" * (96 * 3 - 5)), "not a whole number of triangles"),
        (lambda p: p.write_bytes(b""), "holds no triangles"),
        (lambda p: write_bob(p, np.where(WALL == 5.0, np.nan, WALL), [0.5, 0.5]), "NaN or infinite"),
        (lambda p: write_bob(p, np.where(WALL == 5.0, np.inf, WALL), [0.5, 0.5]), "NaN or infinite"),
        (lambda p: write_bob(p, WALL, [0.5, 1.5]), "colours must be finite and lie in [0, 1]"),
    ],
)
def test_bad_bob_files_get_one_line_naming_the_file(tmp_path, make, words):
    path = tmp_path / "bad.bin"
    make(path)
    with pytest.raises(MeshFileError, match=r"bad\.bin") as err:
        read_mesh(path)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_a_mesh_over_the_limit_and_a_mat_without_its_variables_are_refused(tmp_path, monkeypatch):
    import scipy.io

    import worlds.meshfile as meshfile

    write_bob(tmp_path / "w.bin", WALL, [0.5, 0.5])
    monkeypatch.setattr(meshfile, "MAX_MESH_TRIANGLES", 1)
    with pytest.raises(MeshFileError, match="2 triangles, above the limit 1"):
        read_mesh(tmp_path / "w.bin")
    scipy.io.savemat(tmp_path / "x.mat", {"X": WALL[:, :, 0], "Y": WALL[:, :, 1]})
    with pytest.raises(MeshFileError, match="lacks the variables Z, colp"):
        read_mesh(tmp_path / "x.mat")


def test_a_spec_names_a_missing_mesh_file_or_unset_variable(tmp_path, monkeypatch):
    with pytest.raises(WorldSpecError, match=r"meshes\[0\]\.file.*does not exist"):
        mesh_world(tmp_path / "none.bin")
    monkeypatch.delenv("SCENEFAM_NO_SUCH", raising=False)
    with pytest.raises(WorldSpecError, match="environment variable SCENEFAM_NO_SUCH, which is not set"):
        mesh_world("${SCENEFAM_NO_SUCH}/w.bin")


def test_the_spec_hash_follows_the_file_not_its_place(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    write_bob(tmp_path / "a" / "w.bin", WALL, [0.5, 0.5])
    write_bob(tmp_path / "b" / "w.bin", WALL, [0.5, 0.5])
    a, b = mesh_world(tmp_path / "a" / "w.bin", file="w.bin"), mesh_world(tmp_path / "b" / "w.bin", file="w.bin")
    assert a.meshes[0].path != b.meshes[0].path and a.spec_hash() == b.spec_hash()
    write_bob(tmp_path / "b" / "w.bin", WALL, [0.5, 0.75])
    assert mesh_world(tmp_path / "b" / "w.bin", file="w.bin").spec_hash() != a.spec_hash()


@pytest.mark.render
@pytest.mark.parametrize("reverse", [False, True])
def test_a_grey_wall_due_east_fills_the_expected_pixels_in_either_winding(tmp_path, reverse):
    pytest.importorskip("mujoco")
    from sim.render import make_renderer
    from sim.render.camera import PanoramaCamera

    write_bob(tmp_path / "w.bin", WALL[:, ::-1] if reverse else WALL, [0.5, 0.5])
    world = mesh_world(tmp_path / "w.bin")
    worlds.check_world(world)
    camera = PanoramaCamera(face_size=64, width=360, height=90, elevation_deg=(-45.0, 45.0))
    with make_renderer(world, camera=camera) as r:
        pano = r.panorama(0.0, 0.0, 0.0)  # column k looks k degrees clockwise of north
    horizon = pano[45]
    # the wall spans bearings 90 -+ atan(5 / 2) = 21.8..158.2 degrees; elsewhere the black sky
    assert (horizon[25:155] == 128).all()
    assert (horizon[165:] == 0).all() and (horizon[:18] == 0).all()
    # up the wall to z = 3 (2 m above the camera): 45 degrees up at 2 m, due east
    assert (pano[:45, 90] == 128).all()


@pytest.mark.render
def test_a_graded_sky_is_its_colour_at_each_elevation(tmp_path):
    pytest.importorskip("mujoco")
    from sim.render import make_renderer
    from sim.render.camera import PanoramaCamera
    from worlds.mjcf import sky_colour

    write_bob(tmp_path / "w.bin", WALL - [4.0, 0.0, 0.0], [0.5, 0.5])  # behind the camera, out of the way
    world = mesh_world(tmp_path / "w.bin").replace(sky_color=(0.2, 0.2, 0.2), sky_zenith=(1.0, 1.0, 1.0))
    camera = PanoramaCamera(face_size=64, width=360, height=160, elevation_deg=(-80.0, 80.0))
    with make_renderer(world, camera=camera) as r:
        pano = r.panorama(0.0, 0.0, 0.0)
    rows = np.arange(160)
    elevation = 80.0 - (rows + 0.5) * 160.0 / 160
    expected = sky_colour(world, elevation)[:, 0] * 255
    up = elevation > 5
    assert np.abs(pano[up, 90].astype(float) - expected[up]).max() <= 4


def test_routes_from_bob_and_csv_files(tmp_path):
    x, y = np.array([500.0, 500.0, 600.0]), np.array([100.0, 200.0, 200.0])  # cm: north, then east
    heading = np.array([90.0, 90.0, 0.0])  # BoB: anticlockwise from +x
    np.concatenate([x, y, heading]).astype("<f8").tofile(tmp_path / "r.bin")
    route = read_route(tmp_path / "r.bin")
    assert np.array_equal(route.xy, [[5, 1], [5, 2], [6, 2]]) and np.array_equal(route.headings, [0, 0, 90])
    (tmp_path / "r.csv").write_text("x,y,heading\n5,1,0\n5,2,0\n6,2,90\n")
    same = read_route(tmp_path / "r.csv")
    assert np.array_equal(same.xy, route.xy) and np.array_equal(same.headings, route.headings)
    xy, bearings = route.poses(every_m=0.5)
    assert np.allclose(xy, [[5, 1], [5, 1.5], [5, 2], [5.5, 2], [6, 2]])
    assert np.allclose(bearings, [0, 0, 45, 90, 90])  # travel: the chord either side of each place
    assert np.allclose(route.poses(every_m=0.5, headings="route")[1], [0, 0, 0, 45, 90])


@pytest.mark.parametrize(
    "name, content, words",
    [
        ("r.bin", b"\0" * 25, "not 3 x 8 x n"),
        ("r.bin", np.array([1.0, 2.0, 3.0]).astype("<f8").tobytes(), "1 point(s); a route needs at least two"),
        ("r.csv", b"x,y\n1,2\n", "1 point(s)"),
        ("r.csv", b"1,2\n1,nan\n", "point 2 has a NaN"),
        ("r.csv", b"1,2\n1,east\n", "line 2 holds something that is not a number"),
        ("r.csv", b"1,2\n1,2\n", "every point is the same place"),
        ("r.txt2", b"1,2\n", "names no route format"),
    ],
)
def test_bad_route_files_are_refused_naming_the_file(tmp_path, name, content, words):
    (tmp_path / name).write_bytes(content)
    with pytest.raises(ValueError, match=name.replace(".", r"\.")) as err:
        read_route(tmp_path / name)
    assert words in str(err.value)


def test_a_route_through_furniture_is_refused_naming_the_places():
    from sim.agents.live_run import RunConfig, route_poses

    world = worlds.load_world("lab_corridor")
    with pytest.raises(ValueError, match=r"learned views lie outside lab_corridor or inside its geometry, first at \("):
        route_poses(world, [(0.3, 1.0), (0.3, 3.0)], RunConfig())  # through the west cabinet bank


@needs_data
def test_the_ant_world_reads_its_data_in_place_and_checks():
    world = worlds.load_world("antworld")
    assert Path(world.meshes[0].path).resolve() == (ANTWORLD / "world5000_gray.bin").resolve()
    assert "path" not in json.dumps(world.to_dict()["meshes"])
    from worlds.model import mesh_soups

    ((_, (soup,)),) = mesh_soups(world)
    assert soup.triangles.shape == (5000, 3, 3)
    assert np.allclose(soup.colours[:, [0, 2]], 0) and soup.colours[:, 1].max() <= 0.98  # BoB's green times grey


@needs_data
@pytest.mark.render
def test_the_ant_world_surveys_a_square_metre_and_an_ant_route_is_learned_live(tmp_path):
    pytest.importorskip("mujoco")
    import h5py

    import scenefam
    from sim.agents.live_run import RunConfig, run_live
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    camera = PanoramaCamera(face_size=32, width=128, height=32)
    base = worlds.load_world("antworld")
    square = base.replace(
        survey=base.survey.__class__(
            origin=(5.5, 4.0), regions=(base.survey.regions[0].__class__("m2", (1, 8), (1, 8)),)
        )
    )
    path = survey(square, tmp_path / "ant.h5", camera=camera, workers=1)
    with h5py.File(path) as f:
        pano = f["panoramas"][...]
    assert pano.shape == (64, 32, 128)
    assert len(np.unique(pano)) > 20  # sky, ground and tussocks of many greys
    route = read_route(ANTWORLD / "ant1_route1.bin")
    # The field's test of this world: released at the route's start, the scanning agent with
    # views learned every 5 cm as the ant walked (1 cm eye, 20 px, the camera turning).
    run_config = RunConfig(
        tracker=scenefam.TrackerConfig(
            sensor=scenefam.SensorConfig(resolution=20, levels=10, rotation_mode="sensor"),
            interval_deg=2.0,
            max_steps=250,
            navigator="scan",
        ),
        learn_every_m=0.05,
        step_m=0.05,
    )
    xy, headings = route.poses(every_m=0.05)
    start = (*xy[0], headings[0])
    result, record = run_live(
        base, route, start=start, run_config=run_config, camera=PanoramaCamera(face_size=64, width=256, height=64)
    )
    assert record["route_file"].endswith("ant1_route1.bin") and record["memory_views"] == len(xy) == 164
    assert result.success and result.end_distance < 0.3  # 8.1 m of the ant's route, to its end
    assert result.D / len(result.steps) < 0.05  # within 5 cm of the route on average
