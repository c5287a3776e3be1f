"""Rendering for real: the rotation sign, seamless cube faces, deterministic and resumable
surveys, GL platforms that agree, survey files and their checks, BoB round trips."""

import dataclasses
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from simworlds import marker_room, textured_room

import scenefam
from sim.io.bob import export_bob, import_bob
from sim.io.survey_file import SurveyFileError, open_survey_file, write_survey_file
from sim.render.camera import PanoramaCamera
from sim.render.live import LiveWorld
from sim.render.survey import RenderWorkerError, render_trajectory, survey, trajectory_nodes

pytestmark = pytest.mark.render

pytest.importorskip("mujoco")
SMALL = PanoramaCamera(face_size=48, width=180, height=48)
ROOT = Path(__file__).resolve().parents[1]


def test_marker_due_east_is_at_azimuth_90_and_turning_east_shifts_by_90():
    camera = PanoramaCamera(face_size=96, width=360, height=90)
    with LiveWorld(marker_room(), camera=camera) as live:
        north = live.panorama(3.0, 3.0, 0.0)
        east = live.panorama(3.0, 3.0, 90.0)
        south = live.panorama(3.0, 3.0, 180.0)
    bright = north[40:50].mean(axis=0)
    assert abs(int(np.argmax(bright)) - 90) <= 2  # one column per degree
    assert bright[90] > 200 and np.median(bright) < 120
    # Facing east, the marker is straight ahead; the whole panorama is the north one turned.
    assert np.abs(east.astype(int) - np.roll(north, -90, axis=1)).mean() < 0.5
    assert np.abs(south.astype(int) - np.roll(north, -180, axis=1)).mean() < 0.5
    assert abs(int(np.argmax(east[40:50].mean(axis=0)) % 360)) <= 2


def test_sensor_rotation_of_a_render_matches_rendering_turned():
    # The core's paper-mode rotate(+90) must match the renderer turned right by 90.
    camera = PanoramaCamera(face_size=96, width=360, height=90)
    cfg = scenefam.SensorConfig(resolution=20, levels=10, geometry="polar", polar_size=200)
    with LiveWorld(marker_room(), camera=camera) as live:
        north = live.view(3.0, 3.0, 0.0, cfg)
        east = live.view(3.0, 3.0, 90.0, cfg)
    assert np.abs(scenefam.rotate(north, 90.0, geometry="polar").astype(int) - east).mean() < 0.1


def test_no_brightness_step_at_cube_face_boundaries():
    camera = PanoramaCamera(face_size=128, width=720, height=120)
    with LiveWorld(marker_room(), camera=camera) as live:
        pano = live.panorama(3.0, 3.0, 30.0).astype(float)
    rows = pano[50:70]  # around the horizon, away from the marker's columns
    steps = np.abs(np.diff(rows, axis=1, append=rows[:, :1])).mean(axis=0)
    typical = np.median(steps)
    # Face boundaries lie at 45, 135, 225 and 315 degrees from the heading (2 columns a degree);
    # a light that followed each face camera (MuJoCo's headlight) leaves steps of ~14 levels here.
    for az in (45, 135, 225, 315):
        step = steps[2 * az - 2 : 2 * az + 2].max()
        assert step <= typical + 1.5, (az, steps[2 * az - 2 : 2 * az + 2], typical)


def run_cli(*args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "sim.cli", *args], cwd=ROOT, capture_output=True, text=True, timeout=300, **kwargs
    )


def test_survey_is_deterministic_across_processes(tmp_path):
    world_file = tmp_path / "room.toml"
    world_file.write_text(
        'extends = "lab"\nname = "lab_part"\nreplace = ["survey.regions"]\n'
        '[survey]\norigin = [0.856, 1.008]\nregions = [{ name = "p", transects = [20, 21], '
        "points = [10, 14] }]\n"
    )
    outs = []
    for k in range(2):
        out = tmp_path / f"s{k}.h5"
        r = run_cli(
            "survey",
            str(world_file),
            "-o",
            str(out),
            "--face",
            "48",
            "--width",
            "180",
            "--height",
            "48",
            "--workers",
            str(k + 1),
            "--gl",
            "osmesa",
        )
        assert r.returncode == 0, r.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    with open_survey_file(tmp_path / "s0.h5") as land:
        assert land.kind == "survey" and len(land) == 10 and land.panoramas.shape == (10, 48, 180)
        assert land.metadata["world_name"] == "lab_part" and land.metadata["gl"] == "osmesa"
        lat = land.lattice()
        np.testing.assert_allclose(lat.xy[0], [0.856 + 9 * 0.127, 1.008 + 19 * 0.127])


def test_osmesa_and_egl_render_the_same_pixels(tmp_path):
    world = textured_room(2, 3)
    panos = []
    for gl in ("osmesa", "egl"):
        out = survey(world, tmp_path / f"{gl}.h5", camera=SMALL, gl=gl, workers=1, progress=False)
        with open_survey_file(out) as land:
            panos.append(land.panoramas[()])
            assert land.metadata["gl"] == gl
    assert np.abs(panos[0].astype(int) - panos[1]).mean() < 0.5


def test_killed_survey_resumes_to_the_same_file(tmp_path):
    world = textured_room(4, 8)  # 32 nodes: two chunks
    whole = survey(world, tmp_path / "whole.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    spec = tmp_path / "part.toml"
    spec.write_text(
        'extends = "lab"\nreplace = ["survey.regions"]\n'
        '[survey]\norigin = [0.856, 1.008]\nregions = [{ name = "part", transects = [18, 21], '
        "points = [10, 17] }]\n"
    )
    out = tmp_path / "resumed.h5"
    args = [
        sys.executable,
        "-m",
        "sim.cli",
        "survey",
        str(spec),
        "-o",
        str(out),
        "--face",
        "48",
        "--width",
        "180",
        "--height",
        "48",
        "--workers",
        "1",
        "--gl",
        "osmesa",
    ]
    proc = subprocess.Popen(
        args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    partial = Path(str(out) + ".partial")
    deadline = time.time() + 120
    while time.time() < deadline and not list(partial.glob("chunk_*.npz")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert list(partial.glob("chunk_*.npz")) and not out.exists()  # killed half-way
    r = run_cli(*args[3:])
    assert r.returncode == 0, r.stderr
    assert not partial.exists()
    # Same panoramas and table; the spec's name differs only by its source, so compare content.
    with open_survey_file(whole) as a, open_survey_file(out) as b:
        np.testing.assert_array_equal(a.panoramas[()], b.panoramas[()])
        for c in a.nodes:
            np.testing.assert_array_equal(a.nodes[c], b.nodes[c])


def _render_workers():
    """Live spawned worker processes of this process (Linux /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            state, ppid = stat.read_text().rsplit(")", 1)[1].split()[:2]
            cmdline = (stat.parent / "cmdline").read_bytes()
        except (OSError, IndexError, ValueError):
            continue
        if int(ppid) == os.getpid() and state != "Z" and b"spawn_main" in cmdline:
            found.append(int(stat.parent.name))
    return found


def _kill_workers(stop: threading.Event, killed: list, *, once: bool, after=None):
    while not stop.is_set() and not (once and killed):
        if after is None or list(after.glob("chunk_*.npz")):
            for pid in _render_workers():
                try:
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                except ProcessLookupError:
                    pass
                if once:
                    break
        time.sleep(0.005)


def test_a_killed_render_worker_costs_only_its_chunk(tmp_path):
    world = textured_room(6, 16)  # 96 nodes: six chunks
    whole = survey(world, tmp_path / "whole.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    out = tmp_path / "killed.h5"
    stop, killed = threading.Event(), []
    killer = threading.Thread(
        target=_kill_workers, args=(stop, killed), kwargs={"once": True, "after": Path(str(out) + ".partial")}
    )
    killer.start()
    try:
        survey(world, out, camera=SMALL, gl="osmesa", workers=2, progress=False)
    finally:
        stop.set()
        killer.join()
    assert killed  # a worker died mid-survey, and the survey still completed
    with open_survey_file(whole) as a, open_survey_file(out) as b:
        np.testing.assert_array_equal(a.panoramas[()], b.panoramas[()])


def test_render_workers_that_keep_dying_fail_the_survey_with_a_message(tmp_path):
    world = textured_room(2, 8)
    out = tmp_path / "doomed.h5"
    stop, killed = threading.Event(), []
    killer = threading.Thread(target=_kill_workers, args=(stop, killed), kwargs={"once": False})
    killer.start()
    start = time.time()
    try:
        with pytest.raises(RenderWorkerError, match="killed by SIGKILL"):
            survey(world, out, camera=SMALL, gl="osmesa", workers=2, progress=False)
    finally:
        stop.set()
        killer.join()
    assert time.time() - start < 120 and killed
    assert not out.exists() and not Path(str(out) + ".partial").exists()  # nothing rendered, nothing left


def test_rerun_after_completion_and_foreign_partials(tmp_path):
    world = textured_room(1, 2)
    out = survey(world, tmp_path / "a.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    first = out.read_bytes()
    survey(world, out, camera=SMALL, gl="osmesa", workers=1, progress=False)
    assert out.read_bytes() == first
    (tmp_path / "b.h5.partial").mkdir()
    (tmp_path / "b.h5.partial" / "job.json").write_text('{"key": "other", "job": {"gl": "egl", "kind": "survey"}}')
    with pytest.raises(ValueError, match="partial results of a different job .*gl: 'egl' then, 'osmesa' now"):
        survey(world, tmp_path / "b.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    restarted = survey(world, tmp_path / "b.h5", camera=SMALL, gl="osmesa", workers=1, progress=False, restart=True)
    assert restarted.read_bytes() != b"" and not (tmp_path / "b.h5.partial").exists()


def test_a_failed_first_attempt_leaves_nothing_to_block_the_corrected_one(tmp_path):
    world = textured_room(1, 2)
    out = tmp_path / "s.h5"
    with pytest.raises(ValueError, match="renderer='bogus' is not a renderer"):
        survey(world, out, camera=SMALL, gl="osmesa", renderer="bogus", workers=1, progress=False)
    assert not Path(str(out) + ".partial").exists() and not out.exists()
    assert survey(world, out, camera=SMALL, gl="osmesa", workers=1, progress=False).exists()


def test_a_final_write_killed_part_way_leaves_no_temporary_after_the_rerun(tmp_path):
    out = tmp_path / "s.h5"
    stale = tmp_path / ".s.h5.abc12_34.h5"  # atomic_path's name (mkstemp's 8 characters) left by a SIGKILL
    stale.write_bytes(b"half an HDF5 file")
    survey(textured_room(1, 2), out, camera=SMALL, gl="osmesa", workers=1, progress=False)
    assert out.exists() and not stale.exists()


def test_a_second_writer_of_the_same_output_is_refused(tmp_path):
    from sim.render.jobs import OutputLockedError, _output_lock

    out = tmp_path / "s.h5"
    with _output_lock(out):
        with pytest.raises(OutputLockedError, match=f"being written by another job \\(pid {os.getpid()}\\)"):
            survey(textured_room(1, 2), out, camera=SMALL, gl="osmesa", workers=1, progress=False)
    assert not Path(str(out) + ".lock").exists()
    assert survey(textured_room(1, 2), out, camera=SMALL, gl="osmesa", workers=1, progress=False).exists()


def test_trajectory_frames_face_the_direction_of_travel(tmp_path):
    nodes = trajectory_nodes(
        [(1.0, 1.0), (1.0, 3.0), (3.0, 3.0)],
        camera_height=1.28,
        speed=0.5,
        fps=2.0,
        both_directions=True,
        corner_radius=0.0,
    )
    forward = nodes["direction"] == 0
    assert forward.sum() == 17 and (~forward).sum() == 17  # 4 m at 0.25 m a frame, both ends
    rounded = trajectory_nodes([(1.0, 1.0), (1.0, 3.0), (3.0, 3.0)], camera_height=1.28, speed=0.5, fps=2.0)
    assert len(rounded["x"]) == 16 and ((rounded["heading"] > 1) & (rounded["heading"] < 89)).sum() == 3  # the turn
    np.testing.assert_allclose(nodes["heading"][forward][:4], 0.0)
    np.testing.assert_allclose(nodes["heading"][forward][-3:], 90.0)
    np.testing.assert_allclose(nodes["heading"][~forward][:4], 270.0)
    np.testing.assert_allclose(nodes["time"][forward][:3], [0.0, 0.5, 1.0])
    wobbly = trajectory_nodes([(0, 0), (0, 5)], camera_height=1.28, wobble_deg=3.0)
    assert 0 < np.abs(((wobbly["heading"] + 180) % 360) - 180).max() <= 3.0
    out = render_trajectory(
        marker_room(),
        [(1.0, 3.0), (2.0, 3.0)],
        tmp_path / "t.h5",
        speed=1.0,
        fps=4.0,
        camera=SMALL,
        gl="osmesa",
        workers=1,
        progress=False,
    )
    with open_survey_file(out) as land:
        assert land.kind == "trajectory" and len(land) == 5
        with pytest.raises(SurveyFileError, match="has no lattice"):
            land.lattice()
    with pytest.raises(ValueError, match="zero-length segment"):
        trajectory_nodes([(0, 0), (0, 0)], camera_height=1.28)


def test_bob_import_reads_only_its_own_images_and_names_bad_rows(tmp_path):
    out = survey(textured_room(1, 2), tmp_path / "s.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    with open_survey_file(out) as land:
        folder = export_bob(land, tmp_path / "bob")
    entries = folder / "database_entries.csv"
    header, first, *rest = entries.read_text().splitlines()
    outside = tmp_path / "secret.png"
    outside.write_bytes((folder / first.split(",")[4].strip()).read_bytes())
    for row, words in [
        (",".join(first.split(",")[:4] + [f" {outside}"] + first.split(",")[5:]), "is not a file inside"),
        (",".join(first.split(",")[:4] + [" ../secret.png"] + first.split(",")[5:]), "is not a file inside"),
        ("1, 2", "line 2 has 2 fields"),
        (",".join(["x"] + first.split(",")[1:]), "a position or heading is not a number"),
    ]:
        entries.write_text("\n".join([header, row, *rest]) + "\n")
        with pytest.raises(SurveyFileError, match=words):
            import_bob(folder, tmp_path / "back.h5")
    entries.write_text(header + "\n")
    with pytest.raises(SurveyFileError, match="no rows below the header"):
        import_bob(folder, tmp_path / "back.h5")
    assert not (tmp_path / "back.h5").exists()


def test_bob_export_then_import_round_trips(tmp_path):
    out = survey(textured_room(2, 3), tmp_path / "s.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    with open_survey_file(out) as land:
        folder = export_bob(land, tmp_path / "bob")
        back = import_bob(folder, tmp_path / "back.h5")
        with open_survey_file(back) as again:
            np.testing.assert_array_equal(land.panoramas[()], again.panoramas[()])
            for c in ("transect", "point", "x", "y", "z", "heading"):
                np.testing.assert_allclose(again.nodes[c], land.nodes[c], atol=1e-9)
            np.testing.assert_allclose(again.lattice().xy, land.lattice().xy, atol=1e-9)
    header = (folder / "database_entries.csv").read_text().splitlines()[0]
    assert header == "X [mm], Y [mm], Z [mm], Heading [degrees], Filename, Grid X, Grid Y, Grid Z"


def test_opening_checks_truncated_and_foreign_files(tmp_path):
    good = tmp_path / "good.h5"
    nodes = {c: np.zeros(2) for c in ("transect", "point", "x", "y", "z", "heading", "time", "direction")}
    write_survey_file(good, np.zeros((2, 4, 8), np.uint8), nodes, kind="trajectory", metadata={"world": {}})
    with open_survey_file(good) as land:
        assert len(land) == 2
    data = good.read_bytes()
    (tmp_path / "cut.h5").write_bytes(data[: len(data) // 2])
    with pytest.raises(SurveyFileError, match="not a readable HDF5 file"):
        open_survey_file(tmp_path / "cut.h5")
    import h5py

    with h5py.File(tmp_path / "foreign.h5", "w") as f:
        f["x"] = np.arange(3)
    with pytest.raises(SurveyFileError, match="not a scenefam survey file"):
        open_survey_file(tmp_path / "foreign.h5")
    with pytest.raises(SurveyFileError, match="no such file"):
        open_survey_file(tmp_path / "missing.h5")


def test_gl_choice_errors_name_the_valid_platforms():
    code = (
        "import sim.render.gl as g\n"
        "try:\n g.configure_gl('vulkan')\nexcept ValueError as e: print('A', e)\n"
        "g.configure_gl('osmesa')\n"
        "try:\n g.configure_gl('egl')\nexcept RuntimeError as e: print('B', e)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert "A gl='vulkan' is not a GL platform; valid names: auto, osmesa, egl" in r.stdout
    assert "B this process already renders with gl='osmesa'" in r.stdout


def test_live_view_equals_the_surveyed_panorama(tmp_path):
    world = textured_room(1, 2)
    out = survey(world, tmp_path / "s.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    with open_survey_file(out) as land, LiveWorld(world, camera=SMALL) as live:
        x, y = land.nodes["x"][1], land.nodes["y"][1]
        assert np.abs(live.panorama(x, y, 0.0).astype(int) - land.panoramas[1]).mean() < 0.5


def test_pyrender_renderer_marker_turn_and_shader_cache():
    pytest.importorskip("pyrender")
    from sim.render import make_renderer

    camera = PanoramaCamera(face_size=64, width=360, height=60)
    with make_renderer(marker_room(), "pyrender", camera=camera) as r:
        north = r.panorama(3.0, 3.0, 0.0)
        cache = r._renderer._renderer._program_cache._program_cache
        compiled = len(cache)
        east = r.panorama(3.0, 3.0, 90.0)
        assert len(cache) == compiled  # programs are reused, not recompiled every frame
    assert abs(int(np.argmax(north[25:35].mean(axis=0))) - 90) <= 2
    assert np.abs(east.astype(int) - np.roll(north, -90, axis=1)).mean() < 0.5
    with pytest.raises(ValueError, match="renderer='vray' is not a renderer; valid names: mujoco, pyrender"):
        make_renderer(marker_room(), "vray")
    # Closing pyrender must leave the GL display MuJoCo shares usable.
    with LiveWorld(marker_room(), camera=camera) as live:
        assert live.panorama(3.0, 3.0, 0.0).max() > 200


def test_a_worker_that_cannot_start_fails_the_survey_cleanly(tmp_path):
    world = textured_room(1, 2)
    # a material whose image is missing gets past the parent (it never builds the model) and fails
    # in the worker as it builds its renderer
    broken = world.replace(
        materials=tuple(
            (name, dataclasses.replace(m, texture="photo", image="no_such_image")) for name, m in world.materials
        )
    )
    with pytest.raises(RenderWorkerError, match="a render worker could not start"):
        survey(broken, tmp_path / "x.h5", camera=SMALL, gl="osmesa", workers=1, progress=False)
    assert not (tmp_path / "x.h5.partial").exists() and not (tmp_path / "x.h5").exists()


def test_a_full_disk_during_the_final_write_is_an_error_and_leaves_no_stray_file(small_disk):
    from sim.io.survey_file import COLUMNS

    rng = np.random.default_rng(0)
    panoramas = rng.integers(0, 255, (40, 128, 512), dtype=np.uint8)  # ~2.6 MB even compressed: noise
    nodes = {c: np.zeros(40) for c in COLUMNS}
    # in a child process, so a crash inside libhdf5 would show as a signal, not take pytest down
    code = (
        "import numpy as np, sys; from sim.io.survey_file import write_survey_file, COLUMNS\n"
        "p = np.random.default_rng(0).integers(0, 255, (40, 128, 512), dtype=np.uint8)\n"
        "try:\n"
        f"    write_survey_file({str(small_disk / 'l.h5')!r}, p, {{c: np.zeros(40) for c in COLUMNS}}, kind='survey',"
        " metadata={})\n"
        "except OSError as exc:\n"
        "    print('OSError', exc.errno); sys.exit(3)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 3 and "OSError 28" in done.stdout, (done.returncode, done.stdout, done.stderr)
    assert list(small_disk.iterdir()) == []  # neither the file nor its temporary
    with pytest.raises(OSError):
        from sim.io.survey_file import write_survey_file

        write_survey_file(small_disk / "l.h5", panoramas, nodes, kind="survey", metadata={})
    assert list(small_disk.iterdir()) == []


def test_a_full_disk_while_rendering_fails_in_one_line_and_resumes_cleanly(small_disk, tmp_path):
    spec = tmp_path / "part.toml"
    spec.write_text(
        'extends = "lab"\nreplace = ["survey.regions"]\n[survey]\norigin = [0.856, 1.008]\n'
        'regions = [{ name = "part", transects = [1, 20], points = [1, 20] }]\n'
    )
    out = small_disk / "s.h5"
    r = run_cli(
        "survey",
        str(spec),
        "-o",
        str(out),
        "--face",
        "48",
        "--width",
        "360",
        "--height",
        "96",
        "--workers",
        "1",
        "--gl",
        "osmesa",
    )
    assert r.returncode == 2 and "No space left on device" in r.stderr and "Traceback" not in r.stderr
    partial = Path(str(out) + ".partial")
    assert not list(partial.glob("*.tmp.npz"))  # no half-written chunk left
    # a chunk cut short (as a crash mid-write would leave it) is rendered again, not trusted
    chunk = sorted(partial.glob("chunk_*.npz"))[0]
    chunk.write_bytes(chunk.read_bytes()[:100])
    from sim.render.jobs import _chunk_ok

    assert not _chunk_ok(chunk, 16) and not chunk.exists()


def test_a_corrupt_landscape_is_found_by_verify_and_not_exported(tmp_path):
    from sim.io.survey_file import COLUMNS

    rng = np.random.default_rng(1)
    path = tmp_path / "l.h5"
    write_survey_file(
        path,
        rng.integers(0, 255, (30, 48, 180), dtype=np.uint8),
        {c: np.zeros(30) for c in COLUMNS},
        kind="trajectory",
        metadata={},
    )
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 4096] = bytes(4096)  # a stretch of compressed panoramas zeroed
    path.write_bytes(bytes(data))
    assert run_cli("survey-file", "info", str(path)).returncode == 0  # the structure still reads
    r = run_cli("survey-file", "info", str(path), "--verify")
    assert r.returncode == 2 and "cannot be read (the file is corrupt" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("survey-file", "export-bob", str(path), str(tmp_path / "bob"))
    assert r.returncode == 2 and not (tmp_path / "bob").exists()


def test_a_forged_survey_without_its_lattice_is_an_error_not_a_keyerror(tmp_path):
    from sim.io.survey_file import COLUMNS

    path = tmp_path / "forged.h5"
    write_survey_file(
        path, np.zeros((4, 8, 16), np.uint8), {c: np.ones(4) for c in COLUMNS}, kind="survey", metadata={}
    )
    with open_survey_file(path) as land, pytest.raises(SurveyFileError, match="its lattice metadata None"):
        land.lattice()
    r = run_cli("track", str(path), "--route", "1,1;1,2", "--start", "1,1", "-o", str(tmp_path / "o"))
    assert r.returncode == 2 and "Traceback" not in r.stderr


def test_ctrl_c_ends_a_survey_at_once_with_one_line_and_keeps_its_chunks(tmp_path):
    out = tmp_path / "s.h5"
    args = [
        sys.executable,
        "-m",
        "sim.cli",
        "survey",
        "lab",
        "-o",
        str(out),
        "--face",
        "48",
        "--width",
        "180",
        "--height",
        "48",
        "--workers",
        "2",
        "--gl",
        "osmesa",
    ]
    proc = subprocess.Popen(
        args,
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    partial = Path(str(out) + ".partial")
    deadline = time.time() + 120
    while time.time() < deadline and not list(partial.glob("chunk_*.npz")):
        time.sleep(0.05)
    sent = time.time()
    proc.send_signal(signal.SIGINT)
    err = proc.communicate(timeout=60)[1]
    assert proc.returncode == 130 and time.time() - sent < 10
    assert err.strip().splitlines()[-1].startswith("scenefam: interrupted") and "Traceback" not in err
    assert list(partial.glob("chunk_*.npz")) and not out.exists() and not Path(str(out) + ".lock").exists()


def test_more_workers_than_cores_are_capped(tmp_path, caplog):
    with caplog.at_level("WARNING", logger="sim.render.survey"):
        survey(textured_room(1, 2), tmp_path / "s.h5", camera=SMALL, gl="osmesa", workers=1000, progress=False)
    assert f"workers=1000 capped at the {os.cpu_count()} cores" in caplog.text
    caplog.clear()
    with caplog.at_level("WARNING", logger="sim.render.survey"):
        survey(
            textured_room(1, 2),
            tmp_path / "f.h5",
            camera=SMALL,
            gl="osmesa",
            workers=os.cpu_count() + 1,
            force_workers=True,
            progress=False,
        )
    assert "capped" not in caplog.text


def test_a_survey_record_leaves_mujoco_unimported():
    # A survey's parent process records mujoco's version; importing mujoco for it would bind the
    # process to GL's default platform before a study rendering in that process chooses one.
    code = (
        "import sys; from sim.render.jobs import _versions; v = _versions(); "
        "assert 'mujoco' not in sys.modules, 'mujoco imported'; print(v['mujoco'])"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().count(".") >= 1


def test_the_run_back_is_the_run_out_facing_back_and_made_from_its_faces(tmp_path):
    """A both-directions trajectory's run back stands at the run out's places facing exactly
    back; its panoramas are the run out's faces reordered, never rendered again, and agree with
    rendering each pose afresh but for GL's rounding of a camera turned in floating point."""
    from sim.render import make_renderer
    from sim.render.camera import HALF_TURN, half_turn
    from sim.render.jobs import render_order

    waypoints = [(1.0, 1.0), (1.0, 3.0), (3.0, 3.0)]
    nodes = trajectory_nodes(waypoints, camera_height=1.28, speed=0.5, fps=2.0, both_directions=True)
    out, back = nodes["direction"] == 0, nodes["direction"] == 1
    for name in ("x", "y", "z"):
        assert np.array_equal(nodes[name][back], nodes[name][out][::-1])
    assert np.array_equal(nodes["heading"][back], half_turn(nodes["heading"][out][::-1]))
    n = int(out.sum())
    poses = np.column_stack([nodes[c] for c in ("x", "y", "z", "heading")] + [np.full(2 * n, np.nan)] * 2)
    order = render_order(poses)
    assert order.tolist() == [k for i in range(n) for k in (i, 2 * n - 1 - i)]  # each pose, then its half turn
    # a wobbling run back faces its own way: nothing to pair
    wobbly = trajectory_nodes(waypoints, camera_height=1.28, speed=0.5, fps=2.0, both_directions=True, wobble_deg=2)
    wposes = np.column_stack([wobbly[c] for c in ("x", "y", "z", "heading")] + [np.full(2 * n, np.nan)] * 2)
    assert render_order(wposes).tolist() == list(range(2 * n))

    world = marker_room()
    f = render_trajectory(
        world,
        waypoints,
        tmp_path / "t.h5",
        speed=0.5,
        fps=2.0,
        both_directions=True,
        camera=SMALL,
        gl="osmesa",
        workers=2,
        progress=False,
    )
    with open_survey_file(f) as land:
        panoramas = land.panoramas[()]
    with make_renderer(world, "mujoco", camera=SMALL) as renderer:  # this process's GL, as the other tests
        differ = 0
        for i in range(n):
            faces = renderer.faces(nodes["x"][i], nodes["y"][i], nodes["heading"][i])
            assert np.array_equal(panoramas[i], SMALL.panorama_from_faces(faces))
            j = 2 * n - 1 - i
            assert np.array_equal(panoramas[j], SMALL.panorama_from_faces(faces[list(HALF_TURN)]))
            direct = renderer.panorama(nodes["x"][j], nodes["y"][j], nodes["heading"][j])
            differ += int((direct != panoramas[j]).sum())
    assert differ <= 1e-3 * panoramas[n:].size  # measured: 0.002 % on the corridors (bench_half_turns.py)
