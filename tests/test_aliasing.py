"""Aliasing analyses on inputs whose answer is known by construction."""

import numpy as np
import pytest

import scenefam
from scenefam.aliasing import false_minimum_rate, local_minima, nearest_curve, neighbour_recall


def test_exactly_repeating_corridor_has_minima_at_its_period():
    # 60 scenes, 0.5 m apart, repeating every k = 3 m (6 scenes): a triangle-wave pattern that
    # shifts 3 columns a scene, so it comes back to itself every 6 scenes.
    ramp = np.abs(np.arange(18) - 9).astype(np.uint8) * 10
    views = np.stack([np.tile(np.roll(np.tile(ramp, 3), -3 * k)[:20], (20, 1)) for k in range(60)])
    curve = nearest_curve(scenefam.sad_all_pairs(views), nearest=25)
    assert list(curve.minima) == [6, 12, 18, 24]
    assert curve.mean[6] == 0.0 and curve.aliasing_index == pytest.approx(-curve.mean[1])
    assert false_minimum_rate(scenefam.sad_all_pairs(views)) == 1.0


def test_distinct_views_have_no_minima():
    # Views that drift steadily: SAD grows with separation, so no local minimum.
    steps = np.arange(50)
    views = np.stack([np.full((10, 10), s * 5 % 256, np.uint8) for s in steps])
    views[:, 5:] = 0
    curve = nearest_curve(scenefam.sad_all_pairs(views), nearest=25)
    assert curve.minima.size == 0 and np.isnan(curve.aliasing_index)
    assert false_minimum_rate(scenefam.sad_all_pairs(views)) == 0.0


def test_curve_and_index_by_hand():
    sad = np.array([[0, 2, 5, 3, 6], [2, 0, 2, 5, 3], [5, 2, 0, 2, 5], [3, 5, 2, 0, 2], [6, 3, 5, 2, 0]], float)
    curve = nearest_curve(sad, nearest=3)
    np.testing.assert_allclose(curve.mean, [0, 2, 5, 3])
    np.testing.assert_allclose(curve.sd, [0, 0, 0, 0])
    assert list(curve.minima) == []  # offset 3 is the last sample, not interior
    assert list(local_minima([0, 2, 5, 3, 4])) == [3]
    assert nearest_curve(np.pad(sad, 0), nearest=4).aliasing_index == pytest.approx(3 - 2)
    assert neighbour_recall([1, 2, 3, 9], [1, 2, 3, 4]) == 0.75
    with pytest.raises(ValueError, match="must be square"):
        nearest_curve(np.zeros((3, 4)))
