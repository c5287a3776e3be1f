"""The survey lattice: naming, positions, adjacency and its errors."""

import numpy as np
import pytest

import scenefam


def test_rectangle_lab_lattice():
    lab = scenefam.Lattice.rectangle(40, 45)
    assert len(lab) == 1800
    i = lab.index(20, 22)
    assert lab.transects[i] == 20 and lab.points[i] == 22
    np.testing.assert_allclose(lab.xy[i], [21 * 0.127, 19 * 0.127])
    assert len(lab.neighbours(lab.index(1, 1))) == 3
    assert len(lab.neighbours(lab.index(20, 22))) == 8
    table, t0, p0 = lab.grid()
    assert table.shape == (40, 45) and (t0, p0) == (1, 1) and table[19, 21] == i


def test_irregular_lattice_adjacency_skips_missing_nodes():
    lat = scenefam.Lattice(transects=[1, 1, 2, 3], points=[1, 2, 1, 1])
    assert sorted(lat.neighbours(lat.index(2, 1)).tolist()) == [0, 1, 3]
    table, _, _ = lat.grid()
    assert table[2, 1] == -1


def test_lattice_errors_name_the_node():
    lab = scenefam.Lattice.rectangle(40, 45)
    with pytest.raises(ValueError, match=r"node \(transect 41, point 3\) is not on this lattice \(transects 1-40"):
        lab.index(41, 3)
    with pytest.raises(ValueError, match="appears more than once"):
        scenefam.Lattice([1, 1], [2, 2])
    with pytest.raises(ValueError, match="1-based"):
        scenefam.Lattice([0], [1])
    with pytest.raises(ValueError, match="pitch=-1"):
        scenefam.Lattice([1], [1], pitch=-1)
