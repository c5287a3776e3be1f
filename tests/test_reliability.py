"""What a hostile but fair user found, one test per finding (the GUI's script injection is in
test_gui.py): memory, paths that leave their folder, inputs overwritten, listening addresses,
reruns, limits, silent loss, hangs, tracebacks, nonsense accepted, and unclear messages."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hostile import fails, noise_landscape, room

from sim.cli import main
from sim.io.survey_file import COLUMNS, SurveyFileError, open_survey_file, write_survey_file

ROOT = Path(__file__).resolve().parents[1]
ROOM = room()


# 1. a sweep region is checked before any node is listed (a memory limit makes a regression fail)
def test_a_huge_sweep_region_is_refused_before_anything_is_listed():
    code = (
        "import resource, sys\n"
        "resource.setrlimit(resource.RLIMIT_AS, (3 * 2**30, 3 * 2**30))\n"
        "from sim.sweep.spec import SweepSpecError, sweep_from_dict\n"
        "spec = {'axes': {'worlds': ['lab']}, 'region': {'transects': [1, 1000000000], 'points': [1, 1000000000]},\n"
        "        'routes': [{'name': 'r', 'waypoints': [[1, 1], [2, 2]], 'starts': [[1, 1]]}]}\n"
        "try:\n"
        "    sweep_from_dict(spec)\n"
        "except SweepSpecError as exc:\n"
        "    print(exc); sys.exit(3)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 3, done.stderr[-2000:]
    assert "region" in done.stdout and "above the limit 500,000" in done.stdout


# 2. a world's name names files: it must be a plain token
@pytest.mark.parametrize("name", ["/abs/path/x", "../../../x", "a b", "..", "x/y"])
def test_a_world_name_that_is_a_path_is_refused(tmp_path, capsys, name):
    spec = tmp_path / "w.toml"
    spec.write_text(f"name = {json.dumps(name)}\n{ROOM}")
    err = fails(capsys, ["world", "check", str(spec)], "name: ")
    assert "must be a plain name" in err


# 3. an output may not replace an input, a spec it extends, or a built-in spec
def test_outputs_never_replace_their_inputs(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "parent.toml").write_text(f'name = "parent"\n{ROOM}')
    (tmp_path / "child.toml").write_text('extends = "parent.toml"\nname = "child"\n')
    before = (tmp_path / "parent.toml").read_bytes()
    fails(capsys, ["world", "show", "child.toml", "-o", "parent.toml"], "is the spec child.toml extends")
    assert (tmp_path / "parent.toml").read_bytes() == before
    builtin = ROOT / "worlds" / "builtin" / "lab.toml"
    kept = builtin.read_bytes()
    fails(capsys, ["world", "show", "lab", "-o", str(builtin)], "is the built-in spec lab.toml")
    assert builtin.read_bytes() == kept
    noise_landscape(tmp_path / "L.png")
    fails(capsys, ["survey-file", "stats", "L.png", "--json", "L.json"], "its L.png is the survey file itself")
    assert open_survey_file(tmp_path / "L.png").close() is None  # still a landscape
    sweep = tmp_path / "sweep.json"
    sweep.write_text((ROOT / "sim" / "sweeps" / "clutter-study.toml").read_text())
    fails(capsys, ["sweep", "sweep.json", "-o", "."], "its sweep.json is the sweep spec itself")
    assert sweep.read_text() == (ROOT / "sim" / "sweeps" / "clutter-study.toml").read_text()


# 4. the local cluster's dashboard listens on the loopback address it prints
def test_the_sweep_dashboard_listens_on_loopback_only():
    pytest.importorskip("bokeh", reason="without bokeh a sweep starts no dashboard at all")
    from sim.sweep.cluster import dashboard_address

    assert dashboard_address() == "127.0.0.1:0"  # any free port, on the loopback address only


# 5. a finished file may be written again; an unreadable stamp is discarded by --restart
def test_an_existing_output_file_may_be_written_again(tmp_path):
    from sim.outputs import guard_output

    done = tmp_path / "s.h5"
    done.write_bytes(b"x")
    guard_output("-o", done, folder=False)  # the folder holding it is what must be writable
    with pytest.raises(ValueError, match="is a file, so nothing can be written below it"):
        guard_output("-o", done / "x.h5", folder=False)


def test_a_finished_video_is_written_again_to_the_same_path(tmp_path, capsys):
    noise_landscape(tmp_path / "L.h5")
    argv = ["track", str(tmp_path / "L.h5"), "--route", "1,1;3,4", "--start", "2,1", "--resolution", "10"]
    video = tmp_path / "v.mp4"
    for k in range(2):  # the second run used to stop at "v.mp4 is a file, so nothing can be written below it"
        assert main([*argv, "-o", str(tmp_path / f"o{k}"), "--video", str(video)]) == 0, capsys.readouterr().err
    assert video.read_bytes()[4:8] == b"ftyp"


def test_an_unreadable_stamp_is_named_and_discarded_by_restart(tmp_path):
    pytest.importorskip("mujoco")
    from simworlds import textured_room

    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    small = PanoramaCamera(face_size=16, width=32, height=16)
    (tmp_path / "s.h5.partial").mkdir()
    (tmp_path / "s.h5.partial" / "job.json").write_text("")  # what a full disk left
    world = textured_room(1, 2)
    with pytest.raises(ValueError, match="job.json cannot be read; --restart discards them"):
        survey(world, tmp_path / "s.h5", camera=small, gl="osmesa", workers=1, progress=False)
    out = survey(world, tmp_path / "s.h5", camera=small, gl="osmesa", workers=1, progress=False, restart=True)
    assert len(open_survey_file(out)) == 2 and not (tmp_path / "s.h5.partial").exists()
    again = survey(world, out, camera=small, gl="osmesa", workers=1, progress=False)  # a rerun: no error
    assert again == out


# 6. limits are checked before anything is allocated
def test_limits_are_checked_before_any_work(tmp_path, capsys):
    noise_landscape(tmp_path / "L.h5")
    argv = ["track", str(tmp_path / "L.h5"), "--route", "1,1;1,3", "--start", "1,2", "-o", str(tmp_path / "o")]
    fails(capsys, [*argv, "--max-steps", "500000"], "--max-steps 500000 is out of range; allowed: 1..100000")
    fails(capsys, ["survey", "lab", "-o", str(tmp_path / "s.h5"), "--width", "100000"], "--width: width=100000")
    fails(capsys, ["survey", "lab", "-o", str(tmp_path / "s.h5"), "--face", "9000"], "above the limit 4096")
    assert not any(tmp_path.glob("s.h5*"))


def test_world_check_finds_a_collision_in_a_490000_node_region(tmp_path, capsys):
    spec = tmp_path / "hall.toml"
    spec.write_text(
        'name = "hall"\n'
        + ROOM.replace("max = [4.0, 3.0]", "max = [90.0, 90.0]")
        + '[[objects]]\ntype = "bookshelf"\nname = "shelf"\nposition = [45.0, 45.0]\nsize = [1.0, 0.35, 2.0]\n'
        + '[survey]\norigin = [0.5, 0.5]\n[[survey.regions]]\nname = "all"\ntransects = [1, 700]\npoints = [1, 700]\n'
    )
    assert main(["world", "check", str(spec)]) == 2
    err = capsys.readouterr().err
    assert "node (transect 351, point 355) at [45.458, 44.950, 1.28] collides with shelf" in err


# 7. a video that could not be written is an error, not "wrote v.mp4"
def test_a_video_on_a_full_disk_is_an_error_and_leaves_nothing(small_disk):
    from sim.plots.video import _write_frames

    rng = np.random.default_rng(0)

    def noise(k, ax_map, *axes):  # incompressible frames overflow the 1 MiB disk
        for ax in (ax_map, *axes):
            ax.imshow(rng.integers(0, 255, (400, 400, 3), dtype=np.uint8))

    with pytest.raises(OSError):
        _write_frames(small_disk / "v.mp4", 40, noise, fps=10, max_frames=40)
    assert list(small_disk.iterdir()) == []


# 8. a FIFO or a device given as an input is refused at once, never read
def test_fifos_and_devices_are_refused_without_blocking(tmp_path, capsys, no_hang):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(SurveyFileError, match="is a FIFO, not a regular file"):
        open_survey_file(fifo)
    fails(capsys, ["survey-file", "info", str(fifo)], "is a FIFO, not a regular file")
    noise_landscape(tmp_path / "L.h5")
    argv = ["track", str(tmp_path / "L.h5"), "--route", "1,1;1,3", "-o", str(tmp_path / "o")]
    fails(capsys, [*argv, "--starts", str(fifo)], "--starts")
    fails(capsys, [*argv, "--starts", "/dev/zero"], "--starts /dev/zero is a device, not a regular file")
    bob = tmp_path / "bob"
    bob.mkdir()
    os.mkfifo(bob / "database_entries.csv")
    fails(capsys, ["survey-file", "import-bob", str(bob), str(tmp_path / "b.h5")], "is a FIFO")


# 9. inputs that used to raise a traceback
def test_deep_nesting_and_infinite_rates_are_one_line(tmp_path, capsys):
    spec = tmp_path / "deep.toml"
    spec.write_text('name = "deep"\nx = ' + "[" * 3000 + "]" * 3000 + "\n")
    fails(capsys, ["world", "check", str(spec)], "nests arrays or tables too deeply")
    sweep = tmp_path / "deep_sweep.toml"
    sweep.write_text("[axes]\nworlds = " + "[" * 3000 + "]" * 3000 + "\n")
    fails(capsys, ["sweep", str(sweep), "-o", str(tmp_path / "o")], "nests arrays or tables too deeply")
    out = str(tmp_path / "t.h5")
    fails(capsys, ["trajectory", "lab", "--waypoints", "1.5,1.5;3,1.5", "-o", out, "--fps", "inf"], "fps=inf")


# 10. nonsense accepted before
@pytest.mark.parametrize(
    "argv, words",
    [
        (["run", "lab", "--route", "nan,1;2,2", "--start", "1.5,1.5"], "every coordinate must be a finite number"),
        (["run", "lab", "--route", "1.5,1.5;100,100", "--start", "1.5,1.5"], "[[100.0, 100.0]] lie outside"),
        (["run", "lab", "--route-nodes", "1,1;1000,1000", "--start", "1.5,1.5"], "transect 1000, point 1000"),
        (["run", "lab", "--route", "1.5,1.5;1.5,3", "--start", "1.5,1.6", "--step", "inf"], "--step: step_m=inf"),
        (["trajectory", "lab", "--waypoints", "1.5,1.5;3,1.5", "--speed", "inf"], "speed=inf"),
        (["trajectory", "lab", "--waypoints", "1.5,1.5;3,1.5", "--wobble", "nan"], "wobble_deg=nan"),
        (["run", "lab", "--route", "1.5,1.5;1.5,3", "--start", "1.5,1.6", "--perturb", "-1"], "--perturb -1"),
    ],
)
def test_nonsense_runs_are_refused(tmp_path, capsys, argv, words):
    argv = [*argv, "-o", str(tmp_path / ("o.h5" if argv[0] == "trajectory" else "o"))]
    fails(capsys, argv, words)
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize(
    "extra, words",
    [
        (
            '[[objects]]\ntype = "bookshelf"\nname = "a"\nposition = [1.0, 0.2]\n'
            '[[objects]]\ntype = "refrigerator"\nname = "b"\nposition = [1.0, 0.25]\n',
            "shares",
        ),
        (
            '[[objects]]\ntype = "block"\nname = "tall"\nposition = [2.0, 1.5]\nsize = [1.0, 1.0, 5.0]\n',
            "above the ceiling",
        ),
        (
            '[[spaces]]\nname = "other"\nmin = [3.0, 2.0]\nmax = [6.0, 5.0]\nheight = 2.8\nwall_material = "paint"\n'
            'floor_material = "paint"\nceiling_material = "paint"\n',
            "overlaps space 'room'",
        ),
        ("[[lights]]\nposition = [2.0, 1.5, 2.7]\nintensity = 1e300\n", "intensity: 1e+300 is out of range"),
    ],
)
def test_world_check_refuses_impossible_rooms(tmp_path, capsys, extra, words):
    spec = tmp_path / "w.toml"
    spec.write_text(f'name = "w"\n{ROOM}{extra}')
    assert main(["world", "check", str(spec)]) == 2
    assert words in capsys.readouterr().err


# 11. messages that did not say enough
def test_messages_name_the_file_and_the_flag(tmp_path, capsys):
    import h5py

    damaged = noise_landscape(tmp_path / "damaged.h5", n=40)
    with h5py.File(damaged, "r") as f:  # one compressed chunk overwritten with junk
        start = f["panoramas"].id.get_chunk_info(3).byte_offset
    with open(damaged, "r+b") as fh:
        fh.seek(start)
        fh.write(b"\xff" * 64)
    with open_survey_file(damaged) as land, pytest.raises(SurveyFileError, match="damaged.h5: its panoramas cannot be"):
        land.panoramas[()]
    (tmp_path / "folder").mkdir()
    err = fails(capsys, ["world", "show", "lab", "-o", str(tmp_path / "folder")], "-o ")
    assert "folder is a folder; give a file name" in err
    bob = tmp_path / "bob"
    bob.mkdir()
    outside = tmp_path / "elsewhere.csv"
    outside.write_text("X [mm], Y [mm], Z [mm], Heading [degrees], Filename\n")
    (bob / "database_entries.csv").symlink_to(outside)
    fails(capsys, ["survey-file", "import-bob", str(bob), str(tmp_path / "b.h5")], "leads outside")


def test_a_failed_cache_write_leaves_no_half_written_entry(tmp_path, monkeypatch):
    from sim.agents import caches

    def full(file, *args, **kwargs):
        file.write(b"")  # what a full disk leaves
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(caches.np, "save", full)
    target = tmp_path / "L.h5.views" / "k.npy"
    caches._store_cached(target, {"views": np.zeros((2, 3, 3), np.uint8)}, tmp_path / "L.h5")
    assert list((tmp_path / "L.h5.views").iterdir()) == []


def test_deflated_panoramas_write_the_same_file_byte_for_byte(tmp_path):
    from sim.io.survey_file import deflate_panoramas

    rng = np.random.default_rng(3)
    # smooth with noise, as a panorama is: the deflate stream has both runs and literals
    panoramas = (np.linspace(0, 200, 48 * 180).reshape(1, 48, 180) + rng.integers(0, 40, (12, 48, 180))).astype(
        np.uint8
    )
    nodes = {c: np.arange(12) for c in COLUMNS}
    write_survey_file(tmp_path / "a.h5", panoramas, nodes, kind="trajectory", metadata={"m": 1})
    write_survey_file(tmp_path / "b.h5", deflate_panoramas(panoramas), nodes, kind="trajectory", metadata={"m": 1})
    assert (tmp_path / "a.h5").read_bytes() == (tmp_path / "b.h5").read_bytes()
    with open_survey_file(tmp_path / "b.h5") as land:
        assert np.array_equal(land.panoramas[:], panoramas)
    # each stored chunk is what HDF5's own gzip filter writes for that panorama
    import h5py

    with h5py.File(tmp_path / "filter.h5", "w") as f:
        f.create_dataset("p", data=panoramas, chunks=(1, 48, 180), compression="gzip", compression_opts=4)
    with h5py.File(tmp_path / "filter.h5") as f, h5py.File(tmp_path / "b.h5") as ours:
        for i in range(len(panoramas)):
            theirs = f["p"].id.read_direct_chunk((i, 0, 0))[1]
            assert ours["panoramas"].id.read_direct_chunk((i, 0, 0))[1] == theirs
