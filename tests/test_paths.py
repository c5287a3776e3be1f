"""Rounded cart paths: continuous positions and headings, the arc geometry of a known corner,
sharp corners when the radius is 0, and trajectories that turn no faster than the radius allows."""

import math

import numpy as np
import pytest

from sim.paths import smooth_path
from sim.render.survey import trajectory_nodes


def _steps(path, ds):
    s = np.arange(0.0, path.length, ds)
    xy, heading = path.sample(s)
    turn = np.abs((np.diff(heading) + 180.0) % 360.0 - 180.0)
    return np.hypot(*np.diff(xy, axis=0).T), turn


def test_a_square_corner_becomes_a_quarter_circle():
    path = smooth_path([(0.0, 0.0), (0.0, 2.0), (2.0, 2.0)], corner_radius=0.5)
    assert path.radii == (0.5,)
    assert math.isclose(path.length, 4.0 - 2 * 0.5 + 0.5 * math.pi / 2, rel_tol=1e-12)
    xy, heading = path.sample([0.0, 1.5, 1.5 + 0.25 * math.pi / 2, path.length])
    np.testing.assert_allclose(xy[[0, 1, 3]], [(0.0, 0.0), (0.0, 1.5), (2.0, 2.0)], atol=1e-12)
    # half-way round the arc: 45 degrees, r (sqrt 2 - 1) from the corner towards the inside
    np.testing.assert_allclose(heading[[0, 2, 3]], [0.0, 45.0, 90.0], atol=1e-9)
    assert math.isclose(np.hypot(*(xy[2] - (0.0, 2.0))), 0.5 * (math.sqrt(2) - 1), rel_tol=1e-9)
    assert xy[2][0] > 0 and xy[2][1] < 2


@pytest.mark.parametrize(
    "waypoints",
    [
        [(0.0, 0.0), (0.0, 2.0), (2.0, 2.0), (2.0, 0.0), (0.5, 0.3)],  # a U with a hook, like Fig 10's cart
        [(0.0, 0.0), (0.3, 0.2), (0.0, 0.4), (0.3, 0.6)],  # tight zig-zag: radii shrink to fit
        [(0.0, 0.0), (1.0, 0.0), (-1.0, 0.1)],  # nearly reverses
    ],
)
def test_positions_and_headings_are_continuous(waypoints):
    radius, ds = 0.5, 0.002
    path = smooth_path(waypoints, corner_radius=radius)
    step, turn = _steps(path, ds)
    assert step.max() <= ds + 1e-9
    # no turn faster than the tightest corner's radius allows
    assert turn.max() <= math.degrees(ds / min(r for r in path.radii if r > 0)) + 1e-6
    assert all(r <= radius + 1e-12 for r in path.radii)
    np.testing.assert_allclose(path.sample([path.length])[0][0], waypoints[-1], atol=1e-9)


def test_radius_zero_keeps_the_polyline_and_its_segment_headings():
    pts = [(0.0, 0.0), (3.0, 4.0), (3.0, 1.0)]
    xy, heading = smooth_path(pts, corner_radius=0.0).sample([0.0, 2.5, 5.0, 6.0])
    np.testing.assert_allclose(xy, [(0, 0), (1.5, 2.0), (3.0, 4.0), (3.0, 3.0)], atol=1e-12)
    np.testing.assert_allclose(heading, [math.degrees(math.atan2(3, 4))] * 2 + [180.0, 180.0], atol=1e-9)


def test_trajectory_frames_turn_no_faster_than_the_radius_allows():
    nodes = trajectory_nodes(
        [(0.0, 0.0), (0.0, 3.0), (3.0, 3.0), (3.0, 0.0)], camera_height=1.28, speed=0.5, fps=30.0, corner_radius=0.5
    )
    turn = np.abs((np.diff(nodes["heading"]) + 180.0) % 360.0 - 180.0)
    assert turn.max() <= math.degrees((0.5 / 30.0) / 0.5) + 1e-6
    sharp = trajectory_nodes([(0.0, 0.0), (0.0, 3.0), (3.0, 3.0)], camera_height=1.28, corner_radius=0.0)
    assert set(np.round(sharp["heading"], 9)) == {0.0, 90.0}


def test_bad_paths_are_refused_naming_the_parameter():
    with pytest.raises(ValueError, match="corner_radius=-1"):
        smooth_path([(0, 0), (1, 1)], corner_radius=-1)
    with pytest.raises(ValueError, match="repeat a point"):
        smooth_path([(0, 0), (0, 0), (1, 1)])
    with pytest.raises(ValueError, match="at least two"):
        smooth_path([(0, 0)])
