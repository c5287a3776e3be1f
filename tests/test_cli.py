"""The command line: the core demonstration runs end to end, -v goes anywhere, and an output that is one of
the inputs is refused before any work."""

import json

import pytest

from sim.cli import main


def test_demo_writes_results(tmp_path, capsys):
    out = tmp_path / "demo"
    assert (
        main(["demo", "-o", str(out), "--transects", "6", "--points", "7", "--resolution", "10", "--interval", "10"])
        == 0
    )
    for name in ("summary.txt", "results.json", "nodes.csv", "catchments.png", "quiver.png"):
        assert (out / name).stat().st_size > 0
    results = json.loads((out / "results.json").read_text())
    assert results["lattice"] == {"transects": 6, "points": 7, "pitch_m": 0.127}
    assert results["route_nodes"] == 6 and results["idf_p50_m"] > 0
    assert len((out / "nodes.csv").read_text().splitlines()) == 1 + 42
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left


def test_bad_arguments_are_reported(tmp_path, capsys):
    assert main(["demo", "-o", str(tmp_path), "--resolution", "1"]) == 2
    assert "resolution=1 is out of range" in capsys.readouterr().err


def test_kernels_lists_the_choice(capsys):
    assert main(["kernels"]) == 0
    out = capsys.readouterr().out
    assert "numpy" in out and "auto ->" in out


def test_worlds_lists_all_builtins(capsys):
    assert main(["worlds"]) == 0
    out = capsys.readouterr().out
    assert len(out.strip().splitlines()) == 16 and "lab_corridor    2816 nodes" in out


def test_verbose_works_before_and_after_the_command():
    from sim.cli import build_parser

    parser = build_parser()
    assert parser.parse_args(["-v", "worlds"]).verbose is True
    assert parser.parse_args(["worlds", "-v"]).verbose is True
    assert parser.parse_args(["worlds"]).verbose is False


def test_world_show_draws_a_plan_and_check_reports(tmp_path, capsys):
    png = tmp_path / "plan.png"
    assert main(["world", "show", "lab", "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["world", "check", "glc_f2"]) == 0
    assert "glc_f2: ok" in capsys.readouterr().out
    assert main(["world", "check", "lab_corridor"]) == 0  # each region's lattice, for writing routes
    out = capsys.readouterr().out
    assert "region lab: transects 1-40, points 1-45 (1800 nodes), pitch 0.127 m" in out
    assert "region corridor: transects 51-70, points 1-45 (900 nodes)" in out
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nspaces = 3\n')
    assert main(["world", "check", str(bad)]) == 2
    assert "spaces: must be an array of tables" in capsys.readouterr().err


@pytest.mark.parametrize(
    "make_argv",
    [
        lambda d: ["survey", str(d / "room.toml"), "-o", str(d / "room.toml")],
        lambda d: ["world", "show", str(d / "room.toml"), "-o", str(d / "room.toml")],
        lambda d: [
            "track",
            str(d / "land.h5"),
            "--route",
            "1,1;2,1",
            "--start",
            "1,1",
            "-o",
            str(d / "run"),
            "--video",
            str(d / "land.h5"),
        ],
        lambda d: ["survey-file", "import-bob", str(d / "bob"), str(d / "bob" / "database_entries.csv")],
    ],
)
def test_an_output_that_is_an_input_is_refused_and_the_input_kept(tmp_path, capsys, make_argv):
    (tmp_path / "room.toml").write_text('extends = "lab"\nname = "room"\n')
    (tmp_path / "land.h5").write_bytes(b"not really a landscape, and must stay so")
    (tmp_path / "bob").mkdir()
    (tmp_path / "bob" / "database_entries.csv").write_text("X [mm], Y [mm], Z [mm], Heading [degrees], Filename\n")
    before = {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert main(make_argv(tmp_path)) == 2
    assert "itself; writing there would destroy it" in capsys.readouterr().err
    assert {p: p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()} == before


@pytest.mark.parametrize(
    "argv, words",
    [
        (
            ["track", "L.h5", "--route", "1,1;2,1", "--start", "1,1", "--heading", "nan", "-o", "out"],
            "--heading nan must be a finite compass bearing",
        ),
        (
            ["track", "L.h5", "--route", "1,1;2,1", "--start", "1,1", "--resolution", "100000", "-o", "out"],
            "--resolution 100000 must be from 2 to 400",
        ),
        (["track", "L.h5", "--route", "1,1;2,1", "--start", "1,1", "-o", "afile"], "-o afile is a file; give a folder"),
        (
            ["trajectory", "lab", "--waypoints", "1,1;2,2", "--fps", "1000000", "-o", "t.h5"],
            "asks for 2,828,428 frames, above the limit 200,000",
        ),
        (
            ["trajectory", "lab", "--waypoints", "1,1;50,50", "-o", "t.h5"],
            "--waypoints: [[50.0, 50.0]] lie outside every space",
        ),
        (["survey", "lab", "-o", "s.h5", "--elevation", "a,b"], "--elevation 'a,b' must be 'low,high' in degrees"),
        (["survey", "lab", "-o", "."], "-o . is a folder; give a file name"),
        (["survey", "lab", "-o", "s.h5", "--regions", "lab,lab"], "'lab' given twice"),
        (["survey", "lab", "-o", "s.h5", "--regions", "band"], "'band' is not a region of lab; regions: lab"),
        (
            ["track", "L.h5", "--route", "1,1;2,1", "--start", "1,1", "--max-steps", "0", "-o", "out"],
            "--max-steps 0 is out of range; allowed: 1..100000",
        ),
        (["demo", "--interval", "7", "-o", "d"], "interval_deg=7.0 must divide 360"),
        (["survey", "lab", "-o", "/proc/x.h5"], "/proc/x.h5"),
        (["demo", "--transects", "0", "-o", "d"], "transects=0 must be a whole number of lattice rows"),
        (["world", "check", "."], "is not a regular file"),
        (["survey-file", "info", "no_such.h5"], "no_such.h5"),
    ],
)
def test_bad_arguments_get_one_line_before_any_work(tmp_path, monkeypatch, capsys, argv, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]  # nothing written


def test_user_errors_are_one_line_and_bugs_keep_their_traceback(monkeypatch, capsys):
    import sim.cli.worlds
    from scenefam import ScenefamError
    from sim.render.survey import OutputLockedError

    def locked(args):
        raise OutputLockedError("another job is writing out.h5")

    monkeypatch.setattr(sim.cli.worlds, "_cmd_kernels", locked)
    assert main(["kernels"]) == 2
    assert capsys.readouterr().err == "scenefam: error: another job is writing out.h5\n"
    assert issubclass(OutputLockedError, ScenefamError)

    def buggy(args):
        raise TypeError("kernel() takes 5 positional arguments but 6 were given")

    monkeypatch.setattr(sim.cli.worlds, "_cmd_kernels", buggy)
    with pytest.raises(TypeError, match="positional arguments"):
        main(["kernels"])
