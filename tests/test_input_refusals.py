"""Inputs that gave a traceback, hung, or were silently wrong, each now one line naming the input,
or refused, or reported; and messages that name the flag the user gave. The fourth reliability
pass (its outputs are in test_outputs_guard.py, its memory in test_budget.py)."""

from __future__ import annotations

import fcntl
import json
import logging
import os
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from hostile import fails, noise_landscape, room

from sim.cli import main
from sim.io.survey_file import COLUMNS, SurveyFileError, open_survey_file, write_survey_file

ROOM = room(1.0, 1.0)
OUTDOOR = room(1.0, 1.0, outdoor=True)
SURVEY = '[survey]\norigin = [0.3, 0.3]\n[[survey.regions]]\nname = "all"\ntransects = [1, 2]\npoints = [1, 2]\n'
TRIANGLE = "v 0.2 0.2 0\nv 0.4 0.2 0\nv 0.2 0.4 0\n"


def _mesh_world(folder: Path, mesh: str, extra: str = "") -> Path:
    spec = folder / "w.toml"
    spec.write_text(f'name = "w"\n{OUTDOOR}[[meshes]]\nname = "thing"\nfile = "{mesh}"\n{extra}')
    return spec


# tracebacks
def test_json_attributes_too_deep_or_malformed_name_the_file_and_attribute(tmp_path, capsys):
    import h5py

    noise_landscape(tmp_path / "deep.h5")
    with h5py.File(tmp_path / "deep.h5", "a") as f:
        f.attrs["world"] = "[" * 100_000 + "]" * 100_000
    with pytest.raises(SurveyFileError, match="deep.h5: its attribute 'world' nests JSON 100000 deep, above the limit"):
        open_survey_file(tmp_path / "deep.h5")
    fails(capsys, ["survey-file", "info", str(tmp_path / "deep.h5")], "its attribute 'world' nests JSON")
    noise_landscape(tmp_path / "bad.h5")
    with h5py.File(tmp_path / "bad.h5", "a") as f:
        f.attrs["camera"] = '{"face_size": 16,'
    fails(capsys, ["survey-file", "info", str(tmp_path / "bad.h5")], "bad.h5: its attribute 'camera' is not valid JSON")


@pytest.mark.parametrize("text", ["", "x,y\n", "\n\n"])
def test_an_empty_or_header_only_route_file_is_one_line(tmp_path, capsys, text):
    (tmp_path / "r.csv").write_text(text)
    fails(
        capsys,
        ["trajectory", "lab", "--route-file", str(tmp_path / "r.csv"), "-o", str(tmp_path / "t.h5")],
        "holds no points; a route needs at least two",
    )


def test_a_sweep_seed_beyond_the_tables_int64_is_refused_before_any_cell(tmp_path):
    from sim.sweep.spec import SweepSpecError, sweep_from_dict

    spec = {
        "axes": {"worlds": ["lab"], "seeds": [10**23]},
        "routes": [{"name": "r", "waypoints": [[1, 1], [2, 2]], "starts": [[1, 1]]}],
    }
    with pytest.raises(SweepSpecError, match=r"a whole number from 0 to 2\*\*63 - 1"):
        sweep_from_dict(spec)


def test_empty_and_complex_mat_meshes_are_one_line(tmp_path, capsys):
    import scipy.io

    (tmp_path / "empty.mat").write_bytes(b"")
    fails(capsys, ["world", "check", str(_mesh_world(tmp_path, "empty.mat"))], "empty.mat: is not a readable MATLAB")
    xyz = np.array([[0.2, 0.4, 0.2]])
    scipy.io.savemat(tmp_path / "c.mat", {"X": xyz + 1j, "Y": xyz, "Z": np.zeros((1, 3)), "colp": np.ones((1, 3))})
    fails(capsys, ["world", "check", str(_mesh_world(tmp_path, "c.mat"))], "X hold complex numbers")


# hangs and bad answers from world check
@pytest.mark.parametrize(
    "files",
    [
        {"m.obj": "mtllib m.mtl\n" + TRIANGLE + "f 1 2 3\n", "m.mtl": None},
        {
            "m.obj": "mtllib m.mtl\nusemtl a\n" + TRIANGLE + "f 1 2 3\n",
            "m.mtl": "newmtl a\nmap_Kd t.png\n",
            "t.png": None,
        },
        {
            "m.gltf": json.dumps(
                {
                    "asset": {"version": "2.0"},
                    "buffers": [{"uri": "b.bin", "byteLength": 36}],
                    "bufferViews": [{"buffer": 0, "byteLength": 36}],
                    "accessors": [
                        {
                            "bufferView": 0,
                            "componentType": 5126,
                            "count": 3,
                            "type": "VEC3",
                            "max": [1, 1, 0],
                            "min": [0, 0, 0],
                        }
                    ],
                    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                    "nodes": [{"mesh": 0}],
                    "scenes": [{"nodes": [0]}],
                }
            ),
            "b.bin": None,
        },
    ],
    ids=["obj-mtllib", "mtl-map_Kd", "gltf-buffer"],
)
def test_a_file_a_mesh_names_that_is_a_fifo_is_refused_without_blocking(tmp_path, capsys, no_hang, files):
    for name, text in files.items():
        if text is None:
            os.mkfifo(tmp_path / name)
        else:
            (tmp_path / name).write_text(text)
    mesh = next(iter(files))
    err = fails(capsys, ["world", "check", str(_mesh_world(tmp_path, mesh))], "is not a regular file (a FIFO")
    assert ": ok" not in capsys.readouterr().out + err


def test_world_check_says_ok_only_once_every_mesh_is_read(tmp_path, capsys):
    (tmp_path / "m.obj").write_text("v 1 2\nf 1 2 3\n")  # trimesh cannot make a triangle of it
    assert main(["world", "check", str(_mesh_world(tmp_path, "m.obj"))]) == 2
    out = capsys.readouterr()
    assert "ok" not in out.out and "m.obj" in out.err


def test_a_mesh_far_from_the_origin_fails_the_check_not_a_worker(tmp_path, capsys):
    (tmp_path / "far.obj").write_text("v 1e300 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    fails(capsys, ["world", "check", str(_mesh_world(tmp_path, "far.obj"))], "lies 1e+300 m from the world's origin")


def _serve(banner: bytes | None):
    """A TCP service that is not Dask's: silent (a web server waiting for a request) or talking first."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    held = []

    def accept():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            held.append(conn)
            if banner:
                conn.sendall(banner)

    threading.Thread(target=accept, daemon=True).start()
    return server, held


@pytest.mark.parametrize("banner", [None, b"SSH-2.0-OpenSSH_9.2p1 Debian-2\r\n"], ids=["silent", "ssh"])
def test_a_scheduler_address_that_is_not_dask_is_refused_in_seconds(tmp_path, capsys, banner):
    pytest.importorskip("distributed")
    spec = Path(__file__).resolve().parents[1] / "sim" / "sweeps" / "clutter-study.toml"
    server, held = _serve(banner)
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    begin = time.monotonic()
    try:
        fails(
            capsys,
            ["sweep", str(spec), "--quick", "-o", str(tmp_path / "o"), "--scheduler", address],
            f"--scheduler {address}: not a Dask scheduler",
        )
    finally:
        server.close()
        for conn in held:
            conn.close()
    assert time.monotonic() - begin < 15 and not (tmp_path / "o").exists()


# silent wrong results
@pytest.mark.render
def test_a_learning_walk_with_no_free_place_is_refused(tmp_path, capsys):
    argv = ["run", "lab", "--route", "1.5,1.5;1.5,3", "--start", "1.5,1.6", "--resolution", "10", "--max-steps", "3"]
    fails(capsys, [*argv, "--learning-walk", "10,16", "-o", str(tmp_path / "o")], "--learning-walk: none of its 16")
    assert main([*argv, "--learning-walk", "0.3,8", "-o", str(tmp_path / "o")]) == 0
    record = json.loads((tmp_path / "o" / "run.json").read_text())
    assert 0 < record["learning_walk_views"] <= 8


def test_a_learning_walk_off_the_survey_is_refused(tmp_path, capsys):
    noise_landscape(tmp_path / "L.h5")
    argv = ["track", str(tmp_path / "L.h5"), "--route", "1,1;3,4", "--start", "2,1", "--resolution", "10"]
    fails(capsys, [*argv, "--learning-walk", "10,16", "-o", str(tmp_path / "o")], "none of its 16 places lies")


def test_a_trajectory_its_corners_cut_short_is_reported(caplog):
    from sim.render.survey import trajectory_nodes

    with caplog.at_level(logging.WARNING, logger="sim.render.survey"):
        nodes = trajectory_nodes([(1.5, 1.5), (6.5, 1.5), (1.5, 1.5), (6.5, 1.5)], camera_height=1.0, fps=1.0)
    assert "to (6.50, 1.50) 5.00 m long, against 15.00 m through its 4 waypoints" in caplog.text
    assert len(nodes["x"]) == 11  # 5 m at 0.5 m a frame: what was said is what is rendered
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="sim.render.survey"):
        trajectory_nodes([(1.5, 1.5), (6.5, 1.5), (6.5, 6.5), (1.5, 6.5)], camera_height=1.0, fps=1.0)
    assert caplog.text == ""  # square corners shorten a 15 m route by 0.43 m: nothing to say


def test_a_wobble_that_only_scrambles_headings_is_refused(tmp_path, capsys):
    from sim.render.survey import trajectory_nodes

    argv = ["trajectory", "lab", "--waypoints", "1.5,1.5;3,1.5", "--wobble", "1e300", "-o", str(tmp_path / "t.h5")]
    fails(capsys, argv, "wobble_deg=1e+300 must be at most 180")
    with pytest.raises(ValueError, match="wobble_hz=20 must be at most half of fps=30"):
        trajectory_nodes([(1.5, 1.5), (3, 1.5)], camera_height=1.0, wobble_deg=5, wobble_hz=20, fps=30)


def test_survey_nodes_inside_a_closed_mesh_are_refused(tmp_path):
    import trimesh

    import worlds
    from sim.render.survey import survey_nodes

    box = trimesh.creation.box(extents=(0.4, 0.4, 2.0))
    box.apply_translation((0.4, 0.4, 1.0))
    box.export(tmp_path / "cube.obj")
    spec = tmp_path / "w.toml"
    spec.write_text(f'name = "w"\n{ROOM}[[meshes]]\nname = "cube"\nfile = "cube.obj"\n{SURVEY}')
    with pytest.raises(ValueError, match=r"4 survey node\(s\) of w lie inside a closed mesh body"):
        survey_nodes(worlds.load_world(str(spec)))


# messages
@pytest.mark.render
def test_a_tiny_learning_spacing_names_the_runs_own_flag(tmp_path, capsys):
    argv = ["run", "lab", "--route", "1.5,1.5;1.5,3", "--start", "1.5,1.6", "--learn-every", "1e-9"]
    err = fails(capsys, [*argv, "-o", str(tmp_path / "o")], "a view every 1e-09 m (--learn-every)")
    assert "--fps" not in err and "--speed" not in err


def test_a_negative_value_after_a_flag_is_read_as_the_value():
    from sim.cli import _negative_values_joined, build_parser

    args = build_parser().parse_args(_negative_values_joined(["survey", "lab", "-o", "x.h5", "--elevation", "-45,45"]))
    assert args.elevation == "-45,45"
    assert _negative_values_joined(["run", "lab", "--start", "-1.5,2", "-v"]) == ["run", "lab", "--start=-1.5,2", "-v"]
    assert _negative_values_joined(["--heading=-3", "-5"]) == ["--heading=-3", "-5"]


def test_a_zero_sample_names_the_flag(tmp_path, capsys):
    noise_landscape(tmp_path / "L.h5")
    fails(capsys, ["survey-file", "stats", str(tmp_path / "L.h5"), "--sample", "0"], "--sample 0 must be at least 1")


def test_a_deep_extends_chain_blames_the_spec_given_and_names_the_limit(tmp_path, capsys):
    (tmp_path / "e0.toml").write_text(f'name = "e0"\n{ROOM}')
    for k in range(1, 3001):
        (tmp_path / f"e{k}.toml").write_text(f'extends = "e{k - 1}.toml"\nname = "e{k}"\n')
    err = fails(capsys, ["world", "check", str(tmp_path / "e3000.toml")], "deeper than 32")
    assert err.startswith(f"scenefam: error: {tmp_path / 'e3000.toml'}: extends:")
    assert main(["world", "check", str(tmp_path / "e30.toml")]) == 0


def test_gui_refuses_a_file_it_cannot_map(tmp_path, capsys):
    (tmp_path / "notes.h5").write_text("not HDF5")
    fails(capsys, ["gui", str(tmp_path / "notes.h5")], "notes.h5: not a readable HDF5 file")
    nodes = {c: np.zeros(3) for c in COLUMNS}
    write_survey_file(tmp_path / "t.h5", np.zeros((3, 8, 16), np.uint8), nodes, kind="trajectory", metadata={})
    fails(capsys, ["gui", str(tmp_path / "t.h5")], "is a trajectory file; the GUI maps a survey")


def test_waiting_for_another_writer_is_said(tmp_path, caplog):
    from sim.render.jobs import _output_lock

    lock = tmp_path / "s.h5.lock"
    fd = os.open(lock, os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.write(fd, b"4242")
    waited = threading.Event()

    def take():
        with _output_lock(tmp_path / "s.h5", wait=True):
            waited.set()

    with caplog.at_level(logging.WARNING, logger="sim.render.jobs"):
        worker = threading.Thread(target=take)
        worker.start()
        time.sleep(0.5)
        assert not waited.is_set()
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)
        worker.join(10)
    assert waited.is_set() and "waiting for pid 4242, which is writing" in caplog.text
