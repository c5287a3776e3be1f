"""The tracker in a simulated room (scenefam run): a route learned by driving it through the
rendered laboratory is recapitulated live, in the lab and in a perturbed copy; a start the
camera cannot stand at is refused before any rendering; and `track --live`, rendering every
considered view on the lattice, gives the same runs as `track` on the survey's table."""

import json

import pytest

import scenefam
import worlds
from sim.agents.live_run import RunConfig, run_live
from sim.cli import main
from sim.experiments import months_later
from sim.render.camera import PanoramaCamera

pytestmark = pytest.mark.render

pytest.importorskip("mujoco")
SMALL = PanoramaCamera(face_size=48, width=180, height=48)
ROUTE = [(1.45, 1.6), (1.45, 5.45), (6.06, 5.45)]  # along the cabinets, round the corner to the fume hood side
REACH = 2 * 0.127 * 2**0.5  # within two steps of the end


@pytest.fixture(scope="module")
def lab():
    return worlds.load_world("lab")


def test_a_driven_route_is_recapitulated_live_from_a_start_off_it(lab):
    result, record = run_live(lab, ROUTE, start=(1.75, 1.6, 0.0), run_config=RunConfig(), camera=SMALL)
    assert result.success and result.end_distance <= REACH
    assert record["memory_views"] > 50 and record["seconds"]["render"] > 0 and record["steps_per_second"] > 0
    # the agent stepped at continuous poses (0.127 m towards each chosen bearing), off any lattice
    assert len({(round(x, 6), round(y, 6)) for x, y in result.positions}) > 20


def test_it_is_recapitulated_in_a_perturbed_copy_of_the_room(lab):
    later = months_later(lab, seed=8)
    result, record = run_live(lab, ROUTE, start=(1.15, 2.0, 0.0), run_world=later, run_config=RunConfig(), camera=SMALL)
    assert result.success and result.end_distance <= REACH
    assert record["run_world"] == "lab_perturbed" and record["world"] == "lab"


def test_a_start_inside_geometry_is_refused_before_rendering(lab, tmp_path, capsys):
    with pytest.raises(ValueError, match=r"start \(0.3, 2\) is outside every space of lab or inside its geometry"):
        run_live(lab, ROUTE, start=(0.3, 2.0, 0.0), camera=SMALL)  # inside the west cabinet bank
    assert main(["run", "lab", "--route", "1.45,1.6;1.45,5.45", "--start", "20,20", "-o", str(tmp_path / "o")]) == 2
    assert "outside every space" in capsys.readouterr().err and not (tmp_path / "o").exists()
    assert main(["run", "lab", "--start", "1,1", "-o", str(tmp_path / "o")]) == 2
    assert "give the route one way: --route 'x,y;...' (metres), --route-nodes" in capsys.readouterr().err


def test_run_command_writes_the_run_and_its_map(tmp_path, capsys):
    out = tmp_path / "run"
    assert (
        main(
            [
                "run",
                "lab",
                "--route",
                "1.45,1.6;1.45,4.0",
                "--start",
                "1.6,1.6",
                "--face",
                "48",
                "--width",
                "180",
                "--height",
                "48",
                "--max-steps",
                "40",
                "-o",
                str(out),
                "--video",
                str(tmp_path / "run.mp4"),
                "--video-max-frames",
                "5",
            ]
        )
        == 0
    )
    record = json.loads((out / "run.json").read_text())
    assert record["T"] == sum(len(s["considered"]) for s in record["steps_detail"])
    by_nodes = tmp_path / "nodes"
    # the lab's t5 p5 and t24 p5 are (1.364, 1.516) and (1.364, 3.929) m: the same kind of leg, by name
    assert (
        main(
            [
                "run",
                "lab",
                "--route-nodes",
                "5,5;24,5",
                "--start",
                "1.6,1.6",
                "--face",
                "48",
                "--width",
                "180",
                "--height",
                "48",
                "--max-steps",
                "5",
                "-o",
                str(by_nodes),
            ]
        )
        == 0
    )
    assert json.loads((by_nodes / "run.json").read_text())["waypoints"] == [[1.364, 1.516], [1.364, 3.929]]
    assert record["start"][2] == 0.0  # facing along the first leg (north)
    assert (out / "run_map.png").stat().st_size > 0
    import imageio.v2 as imageio

    with imageio.get_reader(str(tmp_path / "run.mp4")) as reader:
        assert reader.count_frames() == min(5, len(record["path"]))


def test_track_live_on_the_lattice_equals_track_on_the_survey(tmp_path, capsys):
    from sim.render.survey import survey

    spec = tmp_path / "room.toml"
    spec.write_text(
        'extends = "lab"\nname = "lab"\nreplace = ["survey.regions"]\n[survey]\norigin = [0.856, 1.008]\n'
        'regions = [{ name = "part", transects = [15, 24], points = [10, 21] }]\n'
    )
    land = survey(worlds.load_world(spec), tmp_path / "s.h5", camera=SMALL, workers=2, progress=False)
    common = [
        str(land),
        "--route",
        "16,12;22,16",
        "--start",
        "17,14",
        "--start",
        "16,19",
        "--resolution",
        "20",
        "--interval",
        "5",
        "--threshold",
        "3",
        "--max-steps",
        "25",
    ]
    assert main(["track", *common, "-o", str(tmp_path / "table")]) == 0
    assert main(["track", *common, "--live", str(spec), "-o", str(tmp_path / "live")]) == 0
    table, live = (json.loads((tmp_path / name / "track.json").read_text())["runs"] for name in ("table", "live"))
    assert [(r["success"], r["T"], r["path"]) for r in table] == [(r["success"], r["T"], r["path"]) for r in live]
    assert all(r["T"] > 3 for r in table)
    assert main(["track", *common, "--live", "lab", "-o", str(tmp_path / "other")]) == 2  # not the surveyed world
    assert "is not the one" in capsys.readouterr().err


def test_a_20px_live_run_round_a_right_angle_reaches_the_end_from_off_the_route(lab):
    run_config = RunConfig(
        tracker=scenefam.TrackerConfig(
            sensor=scenefam.SensorConfig(resolution=20, levels=10, rotation_mode="sensor"), max_steps=300
        )
    )
    result, _ = run_live(
        lab, ROUTE, start=(1.75, 1.6, 0.0), run_config=run_config, camera=SMALL
    )  # 0.3 m east of its start
    assert result.success and result.end_distance <= REACH and not result.budget_used


def test_the_camera_turning_matches_a_diagonal_memory_where_the_rotated_view_does_not(lab):
    """At one place, the view learned facing 45 degrees against the view there facing north: the
    camera turned 45 degrees matches it within a few gray levels; the pixelated view rotated as
    the paper's MATLAB did is nowhere near (the cause of the live agent's failures at 20 px)."""
    from scenefam.models import PerfectMemory
    from sim.render.live import LiveWorld

    sensor = scenefam.SensorConfig(resolution=20, levels=10)
    camera = PanoramaCamera()  # the survey's: 512 azimuths, so the panorama is finer than any view
    with LiveWorld(lab, camera=camera) as live:
        learned = PerfectMemory().learn(live.view(3.0, 3.0, 45.0, sensor)[None], geometry="polar")
        north = live.panorama(3.0, 3.0, 0.0)
    turned = scenefam.turned_views(north, sensor, [45.0], elevation_deg=camera.elevation_deg)
    camera_sad = learned.scores(turned)[0]
    paper = learned.search(scenefam.view_from_panorama(north, sensor, elevation_deg=camera.elevation_deg)[None])
    assert camera_sad * 3 < paper.familiarity[0]


def test_a_run_out_of_steps_says_it_used_its_budget(lab):
    run_config = RunConfig(
        tracker=scenefam.TrackerConfig(sensor=scenefam.SensorConfig(resolution=10, levels=10), max_steps=3)
    )
    result, _ = run_live(lab, ROUTE, start=(1.75, 1.6, 0.0), run_config=run_config, camera=SMALL)
    assert not result.success and result.budget_used and result.summary()["budget_used"] is True
    assert result.failure_text().startswith("used its whole budget of 3 steps")
