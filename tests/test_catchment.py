"""IDF/RIDF folding, p50, the familiarity landscape and quiver maps, against hand-computed values."""

import math

import numpy as np
import pytest
from conftest import naive_sad

import scenefam


def test_p50_interpolates_between_samples():
    assert scenefam.p50([0, 1, 2, 3], [0, 2, 6, 8]) == pytest.approx(1.5)
    assert scenefam.p50([0, 10, 20], [1, 3, 5]) == pytest.approx(10.0)  # exact hit: half way from 1 to 5
    assert math.isnan(scenefam.p50([0, 1], [2, 2]))
    with pytest.raises(ValueError, match="equal length"):
        scenefam.p50([0, 1, 2], [0, 1])


def test_fold_slices_by_hand():
    grid = np.array([[1.0, 2.0, 3.0, 4.0], [5.0, 6.0, np.nan, 8.0], [9.0, 10.0, 11.0, 12.0]])
    north, south, east, west = scenefam.fold_slices(grid, 1, 1)
    np.testing.assert_array_equal(north, [6, 10])
    np.testing.assert_array_equal(south, [6, 2])
    np.testing.assert_array_equal(east, [6])  # stops at the missing cell
    np.testing.assert_array_equal(west, [6, 5])


def test_idf_from_sad_by_hand():
    lattice = scenefam.Lattice.rectangle(1, 3)
    sad = np.array([[0, 2, 4], [2, 0, 6], [4, 6, 0]])
    curve = scenefam.idf_from_sad(sad, lattice)
    np.testing.assert_allclose(curve.x, [0, 0.127, 0.254])
    np.testing.assert_allclose(curve.mean, [0, 16 / 24, 4 / 6])
    np.testing.assert_array_equal(curve.count, [12, 4, 2])
    assert curve.normaliser == 6
    assert curve.p50 == pytest.approx(0.127 * (1 / 3) / (2 / 3))


def test_idf_agrees_with_fold_slices(rng):
    lattice = scenefam.Lattice.rectangle(4, 5)
    views = rng.integers(0, 10, (20, 6, 6), dtype=np.uint8)
    sad = naive_sad(views, views)
    curve = scenefam.idf(views, lattice)
    table, _, _ = lattice.grid()
    sums, counts = {}, {}
    for i in range(20):
        t, p = lattice.transects[i] - 1, lattice.points[i] - 1
        for c in scenefam.fold_slices(sad[i][table] / sad.max(), t, p):
            for k, value in enumerate(c):
                sums[k] = sums.get(k, 0.0) + value
                counts[k] = counts.get(k, 0) + 1
    np.testing.assert_allclose(curve.mean, [sums[k] / counts[k] for k in sorted(sums)])


def test_ridf_by_hand():
    view = np.array([[0, 1, 2, 3]], np.uint8)
    curve = scenefam.ridf(view[None], geometry="cylindrical", interval_deg=90)
    np.testing.assert_allclose(curve.x, [0, 90, 180])
    np.testing.assert_allclose(curve.mean, [0, 0.75, 1.0])
    assert curve.normaliser == 8 and curve.p50 == pytest.approx(60.0)
    with pytest.raises(ValueError, match="must divide 180"):
        scenefam.ridf(view[None], geometry="cylindrical", interval_deg=120)


def test_ridf_from_a_sad_table_is_the_ridf(rng):
    views = rng.integers(0, 10, (7, 12, 12), dtype=np.uint8)
    for step in (1.0, 5.0):
        angles = np.arange(round(360 / step)) * step
        sad = scenefam.self_rotation_sad(views, angles, geometry="polar")
        direct = scenefam.ridf(views, geometry="polar", interval_deg=step)
        made = scenefam.ridf_from_sad(sad, interval_deg=step)
        for name in ("x", "mean", "count"):
            assert np.array_equal(getattr(made, name), getattr(direct, name))
        assert (made.p50, made.normaliser) == (direct.p50, direct.normaliser)
    with pytest.raises(ValueError, match="sad has 360 turns a view; interval_deg=5 needs 72"):
        scenefam.ridf_from_sad(np.zeros((2, 360)), interval_deg=5)
    with pytest.raises(ValueError, match="even number of turns"):
        scenefam.ridf_from_sad(np.zeros((2, 5)))


def test_familiarity_landscape_is_mean_over_other_views(rng):
    views = rng.integers(0, 10, (9, 7, 7), dtype=np.uint8)
    ref = naive_sad(views, views).sum(axis=1) / 8
    np.testing.assert_allclose(scenefam.familiarity_landscape(views), ref)


def test_quiver_map_on_a_synthetic_room_points_along_the_route():
    from sim.synthetic import BoxRoom

    lattice = scenefam.Lattice.rectangle(6, 7, origin=(0.5, 0.5))
    room = BoxRoom(width=2.0, depth=2.0, seed=3)
    cfg = scenefam.SensorConfig(resolution=20, levels=10, geometry="polar", polar_size=120)
    views = scenefam.views_from_panoramas(room.survey(lattice), cfg)
    route = np.flatnonzero(lattice.points == 4)
    # The route is experienced facing east: each memory view turned right by 90 degrees.
    memory = scenefam.rotations(views[route], [90.0], geometry="polar")[:, 0]
    match = scenefam.quiver_map(views, memory, interval_deg=5, geometry="polar")
    np.testing.assert_array_equal(match.bearing_deg[route], 90.0)
    assert not match.familiarity[route].any()
    east, north = scenefam.quiver_arrows(match)
    np.testing.assert_allclose(east[route], 1.0)
    np.testing.assert_allclose(north[route], 0.0, atol=1e-12)
    # Translational information: the IDF rises from zero and its p50 is positive.
    curve = scenefam.idf(views, lattice)
    assert curve.mean[0] == 0 and curve.mean[1] > 0 and curve.p50 > 0
