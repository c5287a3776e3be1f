"""One memory budget, checked before work (scenefam.budget): inputs within today's limits that
asked for gigabytes are refused in one line under an address-space cap that a regression would
hit. The fourth reliability pass."""

from __future__ import annotations

import doctest
import os
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest
from hostile import noise_landscape, room

import scenefam
from sim.io.survey_file import COLUMNS, FORMAT, VERSION

ROOT = Path(__file__).resolve().parents[1]
CAP = 3 * 2**30  # the address space a refused job runs in: far below what the inputs asked for


def _capped(argv: list[str], cwd: Path, *, cap: int = CAP, timeout: float = 120) -> subprocess.CompletedProcess:
    """``scenefam ARGV`` in a process whose address space is capped at ``cap`` bytes."""
    code = (
        "import resource, sys\n"
        f"resource.setrlimit(resource.RLIMIT_AS, ({cap}, {cap}))\n"
        "from sim.cli import main\n"
        f"sys.exit(main({argv!r}))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}  # the tree these tests are in, whatever is installed
    return subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )


def _refused(done: subprocess.CompletedProcess, words: str) -> None:
    err = done.stderr.strip()
    assert done.returncode == 2, err[-3000:]
    assert "Traceback" not in err and len(err.splitlines()) == 1 and words in err, err[-3000:]


def test_the_budget_module_examples_run():
    import scenefam.budget

    assert doctest.testmod(scenefam.budget, raise_on_error=False).failed == 0


def test_the_budget_is_read_from_the_environment_and_named_in_refusals(monkeypatch):
    from scenefam.budget import BudgetError, check_bytes, memory_budget

    monkeypatch.delenv("SCENEFAM_MEMORY_BUDGET", raising=False)
    assert memory_budget() == 4 * 2**30
    monkeypatch.setenv("SCENEFAM_MEMORY_BUDGET", "512MiB")
    assert memory_budget() == 512 * 2**20
    with pytest.raises(BudgetError, match=r"^x needs 1.0 GiB, above the memory budget of 512.0 MiB"):
        check_bytes(2**30, what="x")
    monkeypatch.setenv("SCENEFAM_MEMORY_BUDGET", "lots")
    with pytest.raises(BudgetError, match="SCENEFAM_MEMORY_BUDGET='lots' is not a size"):
        memory_budget()


def test_rotations_over_the_budget_are_refused_before_allocating(monkeypatch):
    from scenefam.budget import BudgetError

    monkeypatch.setenv("SCENEFAM_MEMORY_BUDGET", "1MiB")
    views = np.zeros((64, 40, 40), np.uint8)
    with pytest.raises(BudgetError, match="64 views of 40 x 40 turned 360 ways needs 35.2 MiB"):
        scenefam.rotations(views, scenefam.angles_for_interval(1.0), geometry="polar")
    with pytest.raises(BudgetError, match="the SAD table of 3,600 turned views against 1,000 memory views"):
        scenefam.best_rotation(np.zeros((10, 360, 4, 4), np.uint8), np.zeros((1000, 4, 4), np.uint8), np.arange(360.0))


def test_polar_index_maps_made_in_blocks_equal_one_block():
    from scenefam.rotation import _polar_indices

    angles = np.arange(0.0, 360.0, 0.5)
    blocked = scenefam.rotation_indices((21, 21), angles, geometry="polar")
    assert np.array_equal(blocked, _polar_indices(21, angles).astype(np.int32))


def test_the_finest_rotation_step_is_a_hundredth_of_a_degree():
    assert len(scenefam.angles_for_interval(0.01)) == 36_000
    with pytest.raises(ValueError, match=r"interval_deg=0.0001 is finer than the finest step, 0.01 degrees"):
        scenefam.angles_for_interval(0.0001)


# 5. a fractional interval once turned views 3.6 million ways
def test_a_tiny_interval_is_one_line_under_a_cap(tmp_path):
    noise_landscape(tmp_path / "L.h5")
    argv = ["track", "L.h5", "--route", "1,1;3,4", "--start", "2,1", "--resolution", "10", "-o", "o"]
    _refused(_capped([*argv, "--interval", "0.0001"], tmp_path), "--interval 0.0001 must be")
    assert not (tmp_path / "o").exists()


# 6. a route of a million points, about 5,000 km
def test_a_route_of_a_million_points_is_refused_at_once(tmp_path):
    rng = np.random.default_rng(0)
    xy = np.column_stack([rng.uniform(1.0, 6.0, 1_000_000), rng.uniform(1.0, 5.0, 1_000_000)])
    np.savetxt(tmp_path / "r.csv", xy, fmt="%.4f", delimiter=",")
    argv = ["run", "lab", "--route-file", "r.csv", "--start", "1.5,1.5", "-o", "o"]
    _refused(_capped(argv, tmp_path, timeout=90), "learned views, above the limit 20,000")


# 7. a mushroom body within the old ranges asked for 7.45 GiB
def test_a_huge_mushroom_body_is_refused(tmp_path):
    from scenefam.budget import BudgetError

    noise_landscape(tmp_path / "L.h5")
    argv = ["track", "L.h5", "--route", "1,1;3,4", "--start", "2,1", "--resolution", "10", "-o", "o"]
    model = ["--model", "mushroom_body", "--model-option", "kenyon_cells=1000000"]
    _refused(_capped([*argv, *model, "--model-option", "inputs_per_cell=100"], tmp_path), "allowed: 1..200000")
    _refused(_capped([*argv, *model[:2], "--model-option", "inputs_per_cell=1000"], tmp_path), "allowed: 1..100")
    with pytest.raises(BudgetError, match="a mushroom body of kenyon_cells=200,000 with inputs_per_cell=100"):
        with pytest.MonkeyPatch.context() as patch:
            patch.setenv("SCENEFAM_MEMORY_BUDGET", "1GiB")
            scenefam.models.MushroomBody(kenyon_cells=200_000, inputs_per_cell=100).learn(
                np.zeros((600, 10, 10), np.uint8), geometry="polar"
            )


# 8. a 9 KB file declaring a billion nodes
def test_a_landscape_declaring_a_billion_nodes_is_refused(tmp_path):
    import h5py

    n = 10**9
    with h5py.File(tmp_path / "forged.h5", "w") as f:
        f.create_dataset("panoramas", shape=(n, 8, 16), dtype=np.uint8, chunks=(1, 8, 16), compression="gzip")
        for c, dt in COLUMNS.items():
            f.create_dataset(f"nodes/{c}", shape=(n,), dtype=dt, chunks=(1 << 16,), compression="gzip")
        f.attrs.update({"format": FORMAT, "version": VERSION, "kind": "survey", "count": n})
    assert (tmp_path / "forged.h5").stat().st_size < 100_000
    _refused(
        _capped(["survey-file", "info", "forged.h5"], tmp_path), "node table of 1,000,000,000 nodes needs 45.6 GiB"
    )
    argv = ["track", "forged.h5", "--route", "1,1;3,4", "--start", "2,1", "-o", "o"]
    _refused(_capped(argv, tmp_path), "above the memory budget")
    with h5py.File(tmp_path / "few.h5", "w") as f:  # within the budget, but its chunks were never written
        f.create_dataset("panoramas", shape=(1000, 8, 16), dtype=np.uint8, chunks=(1, 8, 16), compression="gzip")
        for c, dt in COLUMNS.items():
            f.create_dataset(f"nodes/{c}", shape=(1000,), dtype=dt)
        f.attrs.update({"format": FORMAT, "version": VERSION, "kind": "survey", "count": 1000})
    _refused(_capped(["survey-file", "info", "few.h5"], tmp_path), "declares 1,000 panoramas but stores 0")


def _mat_bomb(path: Path, doubles: int = 1 << 27) -> Path:
    """A MATLAB v5 file of one compressed variable ``X``, a column of ``doubles`` zeros (1 GiB),
    that deflates to about a megabyte: scipy would inflate all of it to read it."""
    flags = struct.pack("<IIII", 6, 8, 6, 0)  # miUINT32 array flags: mxDOUBLE_CLASS
    dims = struct.pack("<IIii", 5, 8, doubles, 1)  # miINT32 dimensions
    name = struct.pack("<HH4s", 1, 1, b"X")  # a small miINT8 element: the name
    real = struct.pack("<II", 9, 8 * doubles)  # miDOUBLE, then the zeros
    head = flags + dims + name + real
    matrix = struct.pack("<II", 14, len(head) + 8 * doubles) + head
    pack = zlib.compressobj(9)
    body = pack.compress(matrix) + b"".join(pack.compress(bytes(1 << 20)) for _ in range((8 * doubles) >> 20))
    body += pack.flush()
    header = b"MATLAB 5.0 MAT-file".ljust(116, b" ") + bytes(8) + struct.pack("<H", 0x0100) + b"IM"
    path.write_bytes(header + struct.pack("<II", 15, len(body)) + body)
    return path


def _mesh_world(folder: Path, *files: str) -> Path:
    entries = "".join(f'[[meshes]]\nname = "m{k}"\nfile = "{f}"\n' for k, f in enumerate(files))
    (folder / "m.toml").write_text(f'name = "m"\n{room(outdoor=True)}{entries}')
    return folder / "m.toml"


# 9. a 1 MB .mat that inflates to a gigabyte
def test_a_mat_zip_bomb_is_refused_without_inflating_it(tmp_path):
    _mat_bomb(tmp_path / "bomb.mat")
    _mesh_world(tmp_path, "bomb.mat")
    done = _capped(["world", "check", "m.toml"], tmp_path, cap=1 << 30)
    _refused(done, "bomb.mat: inflates to more than 384,000,000 bytes")


# 10. no limit on a world's meshes together; a sparse file read whole before its count refused it
def test_a_worlds_meshes_together_are_limited_and_counted_before_reading(tmp_path):
    for k in range(3):  # BoB layout: 96 bytes a triangle, 1.9 million triangles each
        with open(tmp_path / f"big{k}.bin", "wb") as fh:
            fh.truncate(96 * 1_900_000)
    _mesh_world(tmp_path, "big0.bin", "big1.bin", "big2.bin")
    _refused(_capped(["world", "check", "m.toml"], tmp_path), "above the limit of 4,000,000 for a world's meshes")
    with open(tmp_path / "sparse.bin", "wb") as fh:  # 1.06 GB of nothing
        fh.truncate(96 * 11_000_000)
    _mesh_world(tmp_path, "sparse.bin")
    done = _capped(["world", "check", "m.toml"], tmp_path, cap=1 << 30)
    _refused(done, "holds 11,000,000 triangles, above the limit 2,000,000")


def test_starts_beyond_the_limit_are_refused(tmp_path):
    noise_landscape(tmp_path / "L.h5")
    (tmp_path / "many.txt").write_text("1,1\n" * 1_000_000)
    argv = ["track", "L.h5", "--route", "1,1;3,4", "--starts", "many.txt", "-o", "o"]
    _refused(_capped(argv, tmp_path), "holds 1,000,000 starts, above the limit 20,000")
    (tmp_path / "some.txt").write_text("1,1\n" * 15_000)
    _refused(_capped([*argv[:4], "--starts", "some.txt", "-o", "o"], tmp_path), "15,000 starts of up to 500 steps")
