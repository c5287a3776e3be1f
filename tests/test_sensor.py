"""The sensor model: equalisation, downsampling, quantisation, masks and panorama unwrapping."""

import numpy as np
import pytest

import scenefam
from scenefam import sensor


def test_quantize_levels_and_edges():
    values = np.array([[0, 25.5, 25.6, 127.9, 128, 255]])
    np.testing.assert_array_equal(scenefam.quantize(values, levels=10), [[0, 0, 1, 4, 5, 9]])
    np.testing.assert_array_equal(scenefam.quantize(np.arange(256)[None], levels=256), np.arange(256)[None])
    q = scenefam.quantize(np.linspace(0, 255, 1000)[None], levels=100)
    assert q.min() == 0 and q.max() == 99 and len(np.unique(q)) == 100


def test_area_downsample_is_the_block_mean(rng):
    img = rng.integers(0, 256, (40, 40)).astype(np.uint8)
    got = scenefam.area_downsample(img, size=10)
    ref = img.reshape(10, 4, 10, 4).astype(np.float64).mean(axis=(1, 3))
    np.testing.assert_allclose(got, ref, atol=1e-4)


def test_equalize_histogram_flattens_and_respects_mask():
    img = np.repeat(np.array([10, 10, 10, 20, 30, 30], np.uint8)[None], 2, axis=0)
    eq = scenefam.equalize_histogram(img)
    # cdf = 6, 8, 12 over levels 10, 20, 30 (per row doubled): stretched to 0, 85, 255.
    np.testing.assert_array_equal(eq[0], [0, 0, 0, 85, 255, 255])
    mask = np.zeros_like(img, bool)
    mask[:, 3:] = True
    eqm = scenefam.equalize_histogram(img, mask=mask)
    np.testing.assert_array_equal(eqm[0], [0, 0, 0, 0, 255, 255])
    assert not scenefam.equalize_histogram(np.full((3, 3), 7, np.uint8)).any()


def test_circular_mask_counts():
    m = scenefam.circular_mask(100)
    assert m.shape == (100, 100) and m[50, 50] and not m[0, 0]
    assert abs(m.sum() - np.pi * 50**2) / (np.pi * 50**2) < 0.01
    np.testing.assert_array_equal(m, m.T)
    np.testing.assert_array_equal(m, m[::-1])


def test_preprocess_polar_view_properties(rng):
    img = rng.integers(0, 256, (200, 200, 3), dtype=np.uint8)
    v = scenefam.preprocess(img, resolution=20, levels=10, geometry="polar")
    assert v.shape == (20, 20) and v.dtype == np.uint8 and v.max() <= 9
    assert not v[~scenefam.circular_mask(20)].any()
    with pytest.raises(ValueError, match="a polar image must be square"):
        scenefam.preprocess(img[:, :150], resolution=20, levels=10, geometry="polar")
    assert scenefam.crop_square(img[:, :150]).shape[:2] == (150, 150)


def test_polar_from_panorama_places_azimuths_clockwise_from_the_top():
    # A bright column at azimuth 90 (east of a north-facing agent) must land right of centre.
    pano = np.zeros((20, 360), np.uint8)
    pano[:, 85:96] = 255
    polar = scenefam.polar_from_panorama(pano, size=101)
    assert polar[50, 75:100].mean() > 200  # right of the centre: azimuth 90
    assert polar[50, 0:25].mean() < 10 and polar[0:25, 50].mean() < 10 and polar[75:100, 50].mean() < 10
    assert not polar[~scenefam.circular_mask(101)].any()


def test_polar_radius_is_elevation_lowest_at_the_centre():
    pano = np.zeros((40, 360), np.uint8)
    pano[:5] = 255  # the highest elevations
    polar = scenefam.polar_from_panorama(pano, size=100)
    assert polar[50, 95] == 255 and polar[50, 55] == 0


def test_turn_panorama_sign_and_whole_turn(rng):
    pano = rng.integers(0, 256, (8, 360), dtype=np.uint8)
    turned = scenefam.turn_panorama(pano, 90.0)
    # After turning right by 90, what was at azimuth 90 is straight ahead (column 0).
    np.testing.assert_array_equal(turned[:, 0], pano[:, 90])
    np.testing.assert_array_equal(scenefam.turn_panorama(pano, 360.0), pano)
    half = scenefam.turn_panorama(pano, 0.5)
    np.testing.assert_array_equal(half[:, 0], np.rint((pano[:, 0].astype(float) + pano[:, 1]) / 2).astype(np.uint8))


def test_sensor_config_checks_and_records():
    cfg = scenefam.SensorConfig(resolution=40, levels=10)
    assert cfg.to_dict()["geometry"] == "polar"
    with pytest.raises(ValueError, match=r"resolution=1 is out of range; allowed: 2..400"):
        scenefam.SensorConfig(resolution=1)
    with pytest.raises(ValueError, match=r"resolution=500 is out of range; allowed: 2..400"):
        scenefam.SensorConfig(resolution=500)  # more pixels than the polar image it averages
    assert scenefam.SensorConfig(resolution=500, polar_size=1000).resolution == 500
    with pytest.raises(ValueError, match=r"polar_size=10000 is out of range; allowed: 2..4096"):
        scenefam.SensorConfig(polar_size=10000)
    with pytest.raises(ValueError, match=r"levels=300 is out of range; allowed: 2..256"):
        scenefam.SensorConfig(levels=300)
    with pytest.raises(ValueError, match="geometry='fisheye' is not allowed"):
        scenefam.SensorConfig(geometry="fisheye")
    with pytest.raises(ValueError, match="rotation_mode='magic' is not allowed"):
        scenefam.SensorConfig(rotation_mode="magic")
    with pytest.raises(TypeError, match="resolution must be an integer"):
        scenefam.SensorConfig(resolution=10.5)


@pytest.mark.parametrize("geometry", sensor.GEOMETRIES)
def test_views_from_panoramas(geometry, rng):
    panos = rng.integers(0, 256, (3, 30, 120), dtype=np.uint8)
    cfg = scenefam.SensorConfig(resolution=10, levels=4, geometry=geometry, polar_size=60)
    views = scenefam.views_from_panoramas(panos, cfg)
    assert views.shape == (3, 10, 10) and views.max() <= 3
    np.testing.assert_array_equal(views[1], scenefam.view_from_panorama(panos[1], cfg))


@pytest.mark.parametrize("geometry", sensor.GEOMETRIES)
@pytest.mark.parametrize("histeq", sensor.HISTEQ_MODES)
def test_views_at_resolutions_equal_one_resolution_at_a_time(geometry, histeq, rng):
    panos = rng.integers(0, 256, (4, 30, 120), dtype=np.uint8)
    cfg = scenefam.SensorConfig(resolution=40, levels=10, geometry=geometry, polar_size=60, histeq=histeq)
    got = scenefam.views_at_resolutions(panos, cfg, [10, 20, 30])
    assert list(got) == [10, 20, 30]
    for n, views in got.items():
        cfg_n = scenefam.SensorConfig(resolution=n, levels=10, geometry=geometry, polar_size=60, histeq=histeq)
        np.testing.assert_array_equal(views, scenefam.views_from_panoramas(panos, cfg_n))
    with pytest.raises(ValueError, match=r"resolutions=80 is out of range; allowed: 2\.\.60"):
        scenefam.views_at_resolutions(panos, cfg, [10, 80])
    with pytest.raises(TypeError, match="resolutions"):
        scenefam.views_at_resolutions(panos, cfg, [10.5])


@pytest.mark.parametrize("geometry", ["polar", "cylindrical"])
def test_turned_views_are_the_view_at_turn_zero_and_the_papers_rotation_where_that_is_exact(geometry, rng):
    from scenefam.rotation import rotate

    pano = (rng.random((40, 400)) * 255).astype(np.uint8)  # 400 columns: 20 px views take 20 each
    config = scenefam.SensorConfig(resolution=20, levels=10, geometry=geometry, polar_size=200)
    view = scenefam.view_from_panorama(pano, config)
    exact = (90.0, 180.0, 270.0) if geometry == "polar" else (18.0, 54.0, 342.0)  # whole view pixels
    turned = scenefam.turned_views(pano, config, (0.0, 360.0, *exact))
    assert np.array_equal(turned[0], view) and np.array_equal(turned[1], view)
    for k, angle in enumerate(exact):
        assert np.array_equal(turned[2 + k], rotate(view, angle, geometry=geometry)), angle


def test_turned_views_follow_a_turned_panorama_closer_than_the_papers_rotation(rng):
    """A smooth scene (a bright sector, a dark one): the camera turned by a non-right angle is
    matched by turned_views far better than by rotating the pixelated view."""
    from scenefam.rotation import rotate

    azimuth = np.arange(512) * 360 / 512
    row = np.where((azimuth > 20) & (azimuth < 140), 220.0, 40.0) + 20 * np.sin(np.radians(3 * azimuth))
    pano = np.repeat(row[None, :], 128, axis=0).astype(np.uint8)
    pano[:40] = 200  # a light ceiling band
    config = scenefam.SensorConfig(resolution=20, levels=10)
    for angle in (30.0, 45.0, 137.0):
        truth = scenefam.view_from_panorama(pano, config, turn_deg=angle)
        ours = scenefam.turned_views(pano, config, [angle])[0]
        paper = rotate(scenefam.view_from_panorama(pano, config), angle, geometry="polar")
        ours_sad = np.abs(ours.astype(int) - truth).sum()
        assert ours_sad < np.abs(paper.astype(int) - truth).sum() / 2, angle


def test_evaluate_turned_is_the_naive_best_over_memory_and_turns(rng):
    from scenefam.models import PerfectMemory, SequenceMemory

    memory = rng.integers(0, 10, (6, 8, 8)).astype(np.uint8)
    turned = rng.integers(0, 10, (12, 8, 8)).astype(np.uint8)
    angles = np.arange(12) * 30.0
    sad = np.abs(turned[:, None].astype(int) - memory[None]).sum(axis=(2, 3))  # (turns, memory)
    score, bearing, _ = PerfectMemory().learn(memory, geometry="cylindrical").evaluate_turned(turned, angles)
    assert score == sad.min() and bearing in angles[np.flatnonzero(sad.min(axis=1) == sad.min())]
    seq = SequenceMemory(window=3, min_window=1).learn(memory, geometry="cylindrical")
    s_score, _, (place, _, _) = seq.evaluate_turned(turned, angles, context=(4, 3, np.inf))
    assert s_score == sad[:, 3:6].min() and 3 <= place < 6  # only the window around place 4


def test_an_inverted_sensor_images_the_inverted_panorama_and_keeps_its_outside_black(rng):
    """Ardin et al.'s processing (BoB's snapshot_processor_ardin.cc inverts the image first):
    SensorConfig(invert=True) is the sensor on 255 - panorama, the donut's outside still 0."""
    pano = (rng.random((32, 128)) * 255).astype(np.uint8)
    for geometry in ("polar", "cylindrical"):
        plain = scenefam.SensorConfig(resolution=8, geometry=geometry, polar_size=48)
        inverted = scenefam.SensorConfig(resolution=8, geometry=geometry, polar_size=48, invert=True)
        view = scenefam.view_from_panorama(pano, inverted)
        np.testing.assert_array_equal(view, scenefam.view_from_panorama(255 - pano, plain))
        np.testing.assert_array_equal(
            scenefam.turned_views(pano, inverted, [0.0, 30.0]), scenefam.turned_views(255 - pano, plain, [0.0, 30.0])
        )
        if geometry == "polar":
            assert not view[~scenefam.circular_mask(8)].any()
    with pytest.raises(TypeError, match="invert must be True or False"):
        scenefam.SensorConfig(invert=1)
