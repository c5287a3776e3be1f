"""Rotations: identity laws, exact quarter turns, the sign convention, and rotation search."""

import numpy as np
import pytest
from conftest import naive_sad

import scenefam


def masked_polar(rng, n, size, levels=10):
    views = rng.integers(0, levels, (n, size, size), dtype=np.uint8)
    views[:, ~scenefam.circular_mask(size)] = 0
    return views


@pytest.mark.parametrize("size", [7, 10, 31, 80])
def test_polar_full_turn_and_quarter_turns_are_identity(size, rng):
    views = masked_polar(rng, 3, size)
    np.testing.assert_array_equal(scenefam.rotations(views, [0.0, 360.0], geometry="polar")[:, 0], views)
    np.testing.assert_array_equal(scenefam.rotations(views, [360.0], geometry="polar")[:, 0], views)
    v = views[0]
    r = v
    for _ in range(4):
        r = scenefam.rotate(r, 90.0, geometry="polar")
    np.testing.assert_array_equal(r, v)


def test_polar_quarter_turn_is_the_exact_array_rotation(rng):
    v = masked_polar(rng, 1, 12)[0]
    # Turning right by 90: the content at azimuth 90 (the right edge) comes to the top.
    np.testing.assert_array_equal(scenefam.rotate(v, 90.0, geometry="polar"), np.rot90(v, k=1))
    np.testing.assert_array_equal(scenefam.rotate(v, 180.0, geometry="polar"), np.rot90(v, k=2))


@pytest.mark.parametrize("k", [1, 2, 3, 4, 5, 8, 12])
def test_cylindrical_k_steps_of_360_over_k_are_identity(k, rng):
    v = rng.integers(0, 10, (6, 120), dtype=np.uint8)  # 120 columns: 360/k is a whole shift
    r = v
    for _ in range(k):
        r = scenefam.rotate(r, 360.0 / k, geometry="cylindrical")
    np.testing.assert_array_equal(r, v)


def test_rotation_sign_matches_turning_the_panorama(rng):
    # The paper-mode rotation of a pixelated view and the sensor-mode turn of the panorama
    # must agree in sign: a bright mark east of a north-facing agent is ahead after a right turn.
    pano = np.full((30, 360), 40, np.uint8)
    pano[:, 80:100] = 250
    # The mapping before the lens model keeps the mark's contrast simple to threshold.
    cfg = scenefam.SensorConfig(
        resolution=20, levels=10, geometry="polar", polar_size=200, lens="panorama", histeq="masked"
    )
    north = scenefam.view_from_panorama(pano, cfg)
    turned_sensor = scenefam.view_from_panorama(pano, cfg, turn_deg=90.0)
    turned_paper = scenefam.rotate(north, 90.0, geometry="polar")
    assert np.abs(turned_sensor.astype(int) - turned_paper).mean() < 0.05
    assert turned_paper[2:8, 9:11].mean() > 5 > turned_paper[12:18, 9:11].mean()  # now ahead (top)
    assert north[9:11, 12:18].mean() > 5 > north[9:11, 2:8].mean()  # it was on the right (east)
    cyl = scenefam.SensorConfig(resolution=36, levels=10, geometry="cylindrical")
    v = scenefam.view_from_panorama(pano, cyl)
    np.testing.assert_array_equal(
        scenefam.rotate(v, 90.0, geometry="cylindrical"), scenefam.view_from_panorama(pano, cyl, turn_deg=90.0)
    )


def test_rotation_search_finds_the_turn_that_matches(rng):
    mem_views = masked_polar(rng, 4, 30)
    # Memory holds view 2 experienced after turning right by 40 degrees.
    memory = np.stack([mem_views[0], scenefam.rotate(mem_views[2], 40.0, geometry="polar"), mem_views[3]])
    match = scenefam.rotation_search(mem_views[2:3], memory, interval_deg=4, geometry="polar")
    assert match.bearing_deg[0] == 40.0 and match.familiarity[0] == 0 and match.memory_index[0] == 1


def test_best_rotation_equals_naive_search_with_tie_order(rng):
    views = masked_polar(rng, 5, 16, levels=3)
    memory = masked_polar(rng, 6, 16, levels=3)
    angles = scenefam.angles_for_interval(15)
    rotated = scenefam.rotations(views, angles, geometry="polar")
    match = scenefam.best_rotation(rotated, memory, angles)
    for i in range(len(views)):
        table = naive_sad(rotated[i], memory)  # (angles, memory)
        flat = int(table.argmin())
        assert match.familiarity[i] == table.min()
        assert match.bearing_deg[i] == angles[flat // len(memory)]
        assert match.memory_index[i] == flat % len(memory)
    chunked = scenefam.rotation_search(views, memory, interval_deg=15, geometry="polar", chunk=2)
    np.testing.assert_array_equal(chunked.familiarity, match.familiarity)
    np.testing.assert_array_equal(chunked.bearing_deg, match.bearing_deg)


def test_rotating_memory_by_360_changes_nothing(rng):
    views = masked_polar(rng, 4, 20)
    memory = masked_polar(rng, 5, 20)
    full = scenefam.rotations(memory, [360.0], geometry="polar")[:, 0]
    a = scenefam.rotation_search(views, memory, interval_deg=10, geometry="polar")
    b = scenefam.rotation_search(views, full, interval_deg=10, geometry="polar")
    for field in ("familiarity", "bearing_deg", "memory_index"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


def test_self_rotation_sad_equals_naive(rng):
    views = masked_polar(rng, 3, 14)
    angles = np.arange(0, 360, 7.5)
    rotated = scenefam.rotations(views, angles, geometry="polar")
    ref = np.stack([naive_sad(rotated[i], views[i : i + 1])[:, 0] for i in range(3)])
    np.testing.assert_array_equal(scenefam.self_rotation_sad(views, angles, geometry="polar"), ref)


@pytest.mark.parametrize("bad", [7, 0, -5, 400, "x"])
def test_interval_must_divide_360(bad):
    with pytest.raises((ValueError, TypeError), match="interval_deg"):
        scenefam.angles_for_interval(bad)


def test_polar_views_must_be_square():
    with pytest.raises(ValueError, match="polar views must be square"):
        scenefam.rotate(np.zeros((4, 6), np.uint8), 10.0, geometry="polar")
