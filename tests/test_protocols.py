"""The field's view, scan, headings and protocol presets, each against its reference written out:
BoB robotics' ``snapshot_processor_ardin.cc``, ``state_handler.cc`` and ``route_ardin.cc``."""

from __future__ import annotations

import math
import os

import cv2
import numpy as np
import pytest

import scenefam
from scenefam.fieldview import FIELD_CAMERA, FieldView, display_image, field_view, process_display
from scenefam.models import best_turns
from sim.io.routes import RecordedRoute, bob_headings
from sim.protocols import ARDIN2016, PROTOCOLS, protocol

ELEVATION = FIELD_CAMERA["elevation_deg"]


def _bobs_processing(display: np.ndarray) -> np.ndarray:
    """``SnapshotProcessorArdin::process`` line by line on a gray display (its green channel),
    displayScale 8, 74 x 19 -> 36 x 10, top row highest (``RenderTargetInput`` flips the frame)."""
    scale, iw, ih = 8, 74, 19
    kernel_start, kernel_end = scale // 4, scale - scale // 4
    kernel_pixels = kernel_start * scale
    intermediate = np.zeros((ih, iw), np.uint8)
    for y in range(ih):
        for x in range(iw):
            total = 0
            for i in range(y * scale + kernel_start, y * scale + kernel_end):
                for j in range(x * scale + kernel_start, x * scale + kernel_end):
                    total += int(display[i, j])
            intermediate[y, x] = total // kernel_pixels
    intermediate = cv2.subtract(np.full_like(intermediate, 255), intermediate)
    intermediate = cv2.createCLAHE(40.0, (8, 8)).apply(intermediate)
    return cv2.resize(intermediate, (36, 10), interpolation=cv2.INTER_CUBIC)


def test_the_field_view_is_bobs_processing_written_out():
    rng = np.random.default_rng(3)
    display = rng.integers(0, 256, (152, 592), dtype=np.uint8)
    display[-40:] //= 3  # a darker ground, so that CLAHE has a histogram to work on
    ours = process_display(display, FieldView())
    assert ours.shape == (10, 36) and ours.dtype == np.uint8
    assert np.array_equal(ours, _bobs_processing(display))
    # the rows' order matters: CLAHE pads the 19 rows to its tiles at the bottom
    assert not np.array_equal(process_display(display[::-1].copy(), FieldView())[::-1], ours)


def test_the_field_cameras_pixels_are_bobs_display_pixels_exactly():
    """On ``FIELD_CAMERA``'s grid each display centre (azimuth -148 + 0.5 (c + 0.5), elevation
    60 - 75 (r + 0.5) / 152, top row first) is one panorama pixel: row r, column
    (2 c + 1 - 592) mod 1440."""
    rng = np.random.default_rng(4)
    pano = rng.integers(0, 256, (FIELD_CAMERA["height"], FIELD_CAMERA["width"]), dtype=np.uint8)
    display = display_image(pano, FieldView(), elevation_deg=ELEVATION)
    rows = np.arange(152)
    cols = (2 * np.arange(592) + 1 - 592) % 1440
    assert np.array_equal(display, pano[np.ix_(rows, cols)])
    assert np.array_equal(field_view(pano, FieldView(), elevation_deg=ELEVATION), _bobs_processing(display))


@pytest.mark.parametrize("turn", [0.0, 2.0, -34.0, 0.3, 181.7])
@pytest.mark.parametrize("shape,elevation", [((152, 1440), (-15.0, 60.0)), ((100, 720), (-20.0, 62.0))])
def test_the_fast_field_view_equals_the_display_then_bobs_steps(turn, shape, elevation):
    pano = np.random.default_rng(5).integers(0, 256, shape, dtype=np.uint8)
    field = FieldView()
    fast = field_view(pano, field, elevation_deg=elevation, turn_deg=turn)
    slow = process_display(display_image(pano, field, elevation_deg=elevation, turn_deg=turn), field)
    assert np.array_equal(fast, slow)


def test_a_field_view_turns_exactly_by_whole_panorama_columns_and_a_whole_turn_is_identity():
    pano = np.random.default_rng(6).integers(0, 256, (152, 1440), dtype=np.uint8)
    config = scenefam.SensorConfig(geometry="field", rotation_mode="sensor")
    turned = scenefam.turned_views(pano, config, [0.0, 2.0, 90.0, 360.0], elevation_deg=ELEVATION)
    for k, columns in ((1, 8), (2, 360)):
        assert np.array_equal(
            turned[k], scenefam.view_from_panorama(np.roll(pano, -columns, axis=1), config, elevation_deg=ELEVATION)
        )
    assert np.array_equal(turned[3], turned[0])


def test_a_field_sensor_refuses_the_papers_settings_and_rotation():
    with pytest.raises(ValueError, match="rotation_mode='sensor'"):
        scenefam.SensorConfig(geometry="field")
    with pytest.raises(ValueError, match="resolution=20.*do not apply|resolution=20 do"):
        scenefam.SensorConfig(geometry="field", rotation_mode="sensor", resolution=20)
    with pytest.raises(ValueError, match="applies to geometry='field'"):
        scenefam.SensorConfig(field=FieldView())
    config = scenefam.SensorConfig(geometry="field", rotation_mode="sensor")
    assert config.view_shape == (10, 36) and config.to_dict()["field"]["width"] == 36
    views = np.zeros((2, 10, 36), np.uint8)
    with pytest.raises(ValueError, match="cannot be rotated"):
        scenefam.rotations(views, [90.0], geometry="field")
    with pytest.raises(ValueError, match="whole circle"):
        scenefam.models.make_model("fourier").learn(views, geometry="field")
    with pytest.raises(ValueError, match="render a taller panorama"):
        field_view(np.zeros((64, 256), np.uint8), FieldView(), elevation_deg=(-45.0, 45.0))
    with pytest.raises(ValueError, match="display_scale=6 must be a multiple of 4"):
        FieldView(display_scale=6)


def test_first_tie_rule_keeps_the_first_lowest_in_the_order_given():
    scores = np.array([[3.0, 1.0, 2.0, 1.0], [5.0, 5.0, 5.0, 5.0]])
    angles = np.array([300.0, 302.0, 304.0, 306.0])  # a scan from 60 left of 0
    best, bearing = best_turns(scores, angles, ties="first")
    assert best.tolist() == [1.0, 5.0] and bearing.tolist() == [302.0, 300.0]
    with pytest.raises(ValueError, match="ties='last'"):
        best_turns(scores, angles, ties="last")


def test_bob_headings_are_route_ardins_rounded_segment_headings():
    """``atan2(y0 - y1, x1 - x0)`` (clockwise from east), rounded to 2 degrees with halves away from
    zero, then 90 + it; the last waypoint faces 0."""

    def place(bearing_deg):
        b = math.radians(bearing_deg)
        return np.array([math.sin(b), math.cos(b)])

    bearings = [90.0, 0.0, 31.2, 33.5, 28.9, 200.3, 271.4]
    xy = np.cumsum([np.zeros(2)] + [0.1 * place(b) for b in bearings], axis=0)
    # clockwise from east: 0, -90, -58.8, -56.5, -61.1, 110.3, -178.6; halved, rounded, doubled
    expected = [90.0, 0.0, 32.0, 34.0, 28.0, 200.0, 272.0, 0.0]
    assert np.allclose(bob_headings(xy), expected)
    # exact halves go away from zero, as C++'s round: north-east is -45 -> -46 (44), south-west 135 -> 136 (226)
    assert np.allclose(bob_headings([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]), [44.0, 226.0, 0.0])
    route = RecordedRoute(xy, None, "hand-made")
    places, headings = route.poses(every_m=0.1, headings="bob")
    assert np.allclose(places, xy) and np.allclose(headings, expected)
    # BoB's own places: every 10th recorded point from the first, the end only where it falls on one
    fine = RecordedRoute(np.column_stack([np.zeros(25), np.arange(25) * 0.01]), None, "1 cm")
    places, headings = fine.poses(every_points=10, headings="bob")
    assert np.array_equal(places, fine.xy[[0, 10, 20]]) and headings.tolist() == [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="give every_m or every_points"):
        fine.poses(every_m=0.1, every_points=10, headings="bob")
    with pytest.raises(ValueError, match="headings='bob'"):
        fine.poses(every_points=10, headings="travel")


def test_the_ardin2016_preset_holds_bobs_settings():
    p = protocol("ardin2016")
    assert p is ARDIN2016 and set(PROTOCOLS) == {"ardin2016"}
    field = p.sensor.field
    assert (field.width, field.height, field.intermediate_width, field.intermediate_height) == (36, 10, 74, 19)
    assert (field.display_scale, field.azimuth_fov_deg, field.elevation_deg) == (8, 296.0, (-15.0, 60.0))
    assert (field.invert, field.clahe_clip, field.clahe_tiles) == (True, 40.0, 8)
    assert (p.navigator, p.scan_deg, p.interval_deg) == ("scan", 120.0, 2.0)
    assert (p.step_m, p.learn_every_points, p.route_headings) == (0.10, 10, "bob")
    assert (p.reset_m, p.goal_m, p.max_steps) == (0.20, 0.20, 1000)
    config = p.run_config(scenefam.models.make_model("infomax"))
    assert config.protocol == "ardin2016" and config.goal_m == 0.2 and config.tracker.model.name == "infomax"
    assert config.tracker.reset_m == 0.2 and config.tracker.scan_deg == 120.0 and config.tracker.max_steps == 1000
    assert p.panorama_camera().width == 1440 and p.to_dict()["sensor"]["geometry"] == "field"
    with pytest.raises(ValueError, match="protocol 'ardin2015' is not known"):
        protocol("ardin2015")


class _Recorder(scenefam.models.base.Learned):
    """A model whose every view scores the same: what it is asked shows the scan's turns."""

    sequential = False
    nbytes = 0

    def __init__(self):
        super().__init__(None, np.zeros((1, 10, 36), np.uint8), "field")
        self.asked = []

    def scores(self, views):
        return np.zeros(len(views))

    def evaluate_turned(self, turned, angles_deg, *, context=None, ties="spread"):
        self.asked.append((np.asarray(angles_deg).copy(), ties))
        return super().evaluate_turned(turned, angles_deg, context=context, ties=ties)


class _Still:
    """A world whose every panorama is one fixed image (the scan's order is what is tested)."""

    def __init__(self, world):
        from sim.render.camera import PanoramaCamera

        self.world = world
        self.camera = PanoramaCamera(**FIELD_CAMERA)
        self.pano = np.random.default_rng(7).integers(0, 256, (152, 1440), dtype=np.uint8)

    def panorama(self, x, y, heading):
        return self.pano


def test_the_scan_runs_from_60_left_rightwards_in_2_and_a_tie_goes_to_its_first_turn():
    import worlds
    from sim.agents.sources import LiveSource

    learned = _Recorder()
    config = scenefam.SensorConfig(geometry="field", rotation_mode="sensor")
    live = _Still(worlds.load_world("lab"))
    route = np.array([[2.0, 2.0], [2.0, 3.0]])
    source = LiveSource(live, learned, route, config=config, interval_deg=2.0, step_m=0.1, goal_m=0.2)
    score, bearing, _ = source.evaluate_scan((2.0, 2.0), None, 10.0, 120.0)
    angles, ties = learned.asked[-1]
    assert ties == "first" and len(angles) == 60
    assert (
        angles[0] == 310.0
        and angles[-1] == 68.0
        and np.allclose(np.diff(np.unwrap(np.radians(angles))), math.radians(2))
    )
    assert bearing == 310.0  # every turn ties: the first of the scan, 60 left of the heading
    with pytest.raises(ValueError, match="not a whole number of 2-degree turns"):
        source.evaluate_scan((2.0, 2.0), None, 10.0, 121.0)
    assert source.at_goal((2.0, 2.81)) and not source.at_goal((2.0, 2.8))
    with pytest.raises(ValueError, match="goal_m=0 must be a positive distance"):
        LiveSource(live, learned, route, config=config, interval_deg=2.0, goal_m=0)


def test_run_refuses_a_flag_its_protocol_sets(tmp_path, capsys):
    from sim.cli import main

    route = tmp_path / "route.csv"
    route.write_text("x,y\n2.0,2.0\n2.0,3.0\n")
    code = main(
        [
            "run",
            "lab",
            "--route-file",
            str(route),
            "--protocol",
            "ardin2016",
            "--step",
            "0.05",
            "-o",
            str(tmp_path / "o"),
        ]
    )
    assert code == 2 and "--protocol ardin2016 sets --step itself" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.render
def test_a_live_run_under_ardin2016_follows_a_straight_route_in_the_lab_without_resets(tmp_path):
    """The whole protocol live: the field view rendered through the field camera, BoB's headings,
    the 120-degree scan, 10 cm steps, the goal within 20 cm; a straight 1.2 m route is followed from
    its start without a reset."""
    import worlds
    from sim.agents.live_run import run_live

    world = worlds.load_world("lab")
    xy = np.column_stack([np.full(121, 2.0), np.linspace(1.5, 2.7, 121)])
    route = RecordedRoute(xy, None, "straight")
    places, headings = route.poses(every_points=10, headings="bob")
    result, record = run_live(
        world,
        route,
        start=(places[0, 0], places[0, 1], headings[0]),
        run_config=ARDIN2016.run_config(),
        camera=ARDIN2016.panorama_camera(),
    )
    assert result.success and result.resets == 0 and len(result.steps) <= 13
    assert record["config"]["protocol"] == "ardin2016" and record["config"]["goal_m"] == 0.2


def test_the_studys_scan_reading_scans_as_the_agent_does():
    from sim.experiments.antroutes_cells import _scan_turns
    from sim.experiments.antroutes_protocol import _chance

    turns = np.arange(0.0, 360.0, 2.0)
    order = _scan_turns(turns, 10.0, 120.0)
    assert len(order) == 60 and turns[order[0]] == 310.0 and turns[order[-1]] == 68.0
    assert np.allclose(np.diff(np.unwrap(np.radians(turns[order]))), math.radians(2))
    assert _chance(120.0) == {"circle": 0.25, "scan": 0.75, "rejoin": 0.25}


ANTWORLD = os.environ.get("SCENEFAM_ANTWORLD", "")


@pytest.mark.render
@pytest.mark.skipif(
    not (ANTWORLD and os.path.isfile(os.path.join(ANTWORLD, "ant1_route1.bin"))),
    reason="BoB's ant-world data is not here (set SCENEFAM_ANTWORLD to its folder)",
)
def test_the_ardin2016_study_follows_the_first_ant_route_and_measures_its_catchment(tmp_path):
    """The study's quick scale: ant1_route1 learned and followed under ardin2016 by perfect memory
    (it reaches the end, with the resets counted), and its catchment read three ways, exact on
    the route itself."""
    from sim.experiments import run_experiment

    record = run_experiment("antroutes_protocol", None, tmp_path, quick=True)
    row = record["models"]["perfect_memory"]
    assert record["routes"] == 1 and row["completed"] == 1 and row["resets_max"] <= 2
    on_route = record["catchment"]["perfect_memory"]["0.00"]
    assert on_route["within"] == on_route["within_scan"] == 1.0 and on_route["median_error_deg"] == 0.0
    assert record["protocol"]["name"] == "ardin2016" and (tmp_path / "antroutes_protocol.png").is_file()
    assert {"circle", "scan", "rejoin"} == set(record["chance"])


@pytest.mark.slow
@pytest.mark.skipif(
    not (ANTWORLD and os.path.isfile(os.path.join(ANTWORLD, "ant1_route1.bin"))),
    reason="BoB's ant-world data is not here (set SCENEFAM_ANTWORLD to its folder)",
)
def test_the_protocol_studys_cells_resume_and_give_one_table_serial_or_on_dask(tmp_path):
    """A route is a cell: on a local Dask cluster the tables are the serial run's byte for byte,
    and a rerun computes nothing."""
    from sim.experiments import run_experiment

    options = {"routes": 1, "models": ("perfect_memory", "infomax"), "catchment_every_m": 4.0}
    serial = run_experiment("antroutes_protocol", None, tmp_path / "serial", **options)
    dask = run_experiment("antroutes_protocol", None, tmp_path / "dask", scheduler="local", **options)
    for name in ("results.csv", "catchment.csv"):
        assert (tmp_path / "serial" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()
    assert serial["computed"] == dask["computed"] == 1
    again = run_experiment("antroutes_protocol", None, tmp_path / "dask", **options)
    assert again["computed"] == 0 and again["models"]["infomax"]["completed"] == dask["models"]["infomax"]["completed"]
