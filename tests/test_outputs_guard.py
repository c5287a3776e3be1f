"""Outputs that must never delete, overwrite or write through what the output's own name did not
create: temporary names matched exactly, locks and chunks never through a link, and no output
that is an input of its job (a world's meshes, a route file). The fourth reliability pass."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hostile import fails, room

from sim.cli import main

ROOM = room(1.0, 1.0)
SURVEY = '[survey]\norigin = [0.3, 0.3]\n[[survey.regions]]\nname = "all"\ntransects = [1, 2]\npoints = [1, 2]\n'
SMALL = ["--face", "16", "--width", "32", "--height", "16", "--workers", "1"]


def _box_obj(path: Path) -> Path:
    path.write_text("v 0.2 0.2 0\nv 0.4 0.2 0\nv 0.2 0.4 0\nf 1 2 3\n")
    return path


def test_temporaries_are_the_writers_own_names_only(tmp_path):
    """A name holding glob characters matches itself only, never a sibling."""
    from sim.io.files import atomic_path, temporaries_of

    keep = [tmp_path / ".notes.txt", tmp_path / ".config.bak", tmp_path / ".x.h5.abcdefgh.h5x"]
    for p in keep:
        p.write_text("theirs")
    target = tmp_path / "*"
    own = tmp_path / ".*.abc_0123.tmp"
    own.write_text("a killed write's")
    assert temporaries_of(target) == [own]
    assert temporaries_of(tmp_path / "x.h5") == []  # 'abcdefgh' then 'h5x' is not mkstemp's '.h5'
    with atomic_path(tmp_path / "x.h5") as tmp:
        assert temporaries_of(tmp_path / "x.h5") == [tmp]


@pytest.mark.render
def test_a_survey_named_with_a_glob_deletes_no_sibling(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny.toml").write_text(f'name = "tiny"\n{ROOM}{SURVEY}')
    folder = tmp_path / "out" / "g"
    folder.mkdir(parents=True)
    (folder / ".notes.txt").write_text("notes")
    (folder / ".config.bak").write_text("config")
    assert main(["survey", "tiny.toml", "-o", "out/g/*", "--gl", "osmesa", *SMALL]) == 0, capsys.readouterr().err
    assert (folder / ".notes.txt").read_text() == "notes" and (folder / ".config.bak").read_text() == "config"
    assert (folder / "*").is_file()


def test_a_lock_that_is_a_link_is_refused_and_its_target_kept(tmp_path):
    from sim.render.jobs import _output_lock

    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (tmp_path / "s.h5.lock").symlink_to(victim)
    with pytest.raises(ValueError, match="s.h5.lock is a symbolic link"):
        with _output_lock(tmp_path / "s.h5"):
            pass
    assert victim.read_text() == "precious" and (tmp_path / "s.h5.lock").is_symlink()


def test_a_partial_folder_or_chunk_that_is_a_link_is_never_written_through(tmp_path):
    from sim.render.jobs import _prepare_partial
    from sim.render.workers import _render_chunk

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "s.h5.partial").symlink_to(elsewhere)
    with pytest.raises(ValueError, match="s.h5.partial is a symbolic link"):
        _prepare_partial(tmp_path / "s.h5.partial", "k", {}, restart=True)
    assert elsewhere.exists() and list(elsewhere.iterdir()) == []

    from sim.render.camera import PanoramaCamera

    class Flat:  # a renderer whose faces are one gray
        camera = PanoramaCamera(face_size=8, width=16, height=4)

        def faces(self, x, y, h, z, rig=None):
            return np.full((4, self.camera.face_rows, 8), 7, np.uint8)

    partial = tmp_path / "p"
    partial.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (partial / "chunk_000000.tmp.npz").symlink_to(victim)  # a chunk's temporary name, planted
    _render_chunk(Flat(), [(0.0, 0.0, 1.0, 0.0, np.nan, np.nan)], partial / "chunk_000000.npz")
    assert victim.read_text() == "precious" and (partial / "chunk_000000.npz").is_file()


@pytest.mark.render
def test_an_output_that_is_the_worlds_mesh_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    mesh = _box_obj(tmp_path / "box.obj")
    before = mesh.read_bytes()
    spec = room(1.0, 1.0, outdoor=True)
    (tmp_path / "w.toml").write_text(f'name = "w"\n{spec}[[meshes]]\nname = "box"\nfile = "box.obj"\n{SURVEY}')
    words = "-o box.obj is the mesh file of w's box; writing there would destroy it"
    fails(capsys, ["survey", "w.toml", "-o", "box.obj", "--gl", "osmesa", *SMALL], words)
    fails(capsys, ["world", "show", "w.toml", "-o", "box.obj"], words)
    fails(capsys, ["trajectory", "w.toml", "--waypoints", "0.3,0.3;0.7,0.7", "-o", "box.obj"], words)
    assert mesh.read_bytes() == before


def test_the_ant_worlds_data_is_never_an_output(tmp_path, capsys, monkeypatch):
    from conftest import ANTWORLD_DATA as data

    if not (data / "world5000_gray.bin").is_file():
        pytest.skip("the ant world's data is not on this machine")
    # a copy of the mesh in a folder of the test's own: the real data is never at risk
    os.symlink(data / "world5000_gray.bin", tmp_path / "world5000_gray.bin")
    monkeypatch.setenv("SCENEFAM_ANTWORLD", str(tmp_path))
    fails(
        capsys,
        ["world", "show", "antworld", "-o", str(tmp_path / "world5000_gray.bin")],
        "is the mesh file of antworld's tussocks",
    )
    assert (tmp_path / "world5000_gray.bin").is_symlink()


def test_an_output_that_is_the_route_file_is_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny.toml").write_text(f'name = "tiny"\n{ROOM}')
    (tmp_path / "r.csv").write_text("x,y\n0.3,0.3\n0.7,0.7\n")
    before = (tmp_path / "r.csv").read_bytes()
    fails(capsys, ["trajectory", "tiny.toml", "--route-file", "r.csv", "-o", "r.csv"], "is the --route-file itself")
    assert (tmp_path / "r.csv").read_bytes() == before


def test_a_views_cache_temporary_that_is_a_link_is_never_written_through(tmp_path):
    from sim.agents.caches import _store_cached

    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    target = tmp_path / "L.h5.views" / "k.npy"
    target.parent.mkdir()
    target.with_name(f"k.{os.getpid()}.tmp.npy").symlink_to(victim)  # the cache's temporary name, planted
    _store_cached(target, {"views": np.zeros((2, 3, 3), np.uint8)}, tmp_path / "L.h5")
    assert victim.read_text() == "precious" and np.load(target).shape == (2, 3, 3)
