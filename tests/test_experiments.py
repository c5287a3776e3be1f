"""The route experiments and the track command run end to end (at their quick scale) and
refuse bad input before any work. The laboratory landscape here is a ray-cast box room at
the lab_corridor lattice's nodes (no renderer); Fig 10 renders its cart path for real."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

import scenefam
import worlds
from sim.cli import main
from sim.experiments import run_experiment
from sim.io.survey_file import open_survey_file, write_survey_file
from sim.render import RenderOptions
from sim.render.survey import survey_nodes
from sim.synthetic import BoxRoom

pytestmark = pytest.mark.render


@pytest.fixture(scope="module")
def landscape(tmp_path_factory):
    world = worlds.load_world("lab_corridor")
    nodes = survey_nodes(world)
    room = BoxRoom(width=7.3, depth=10.5, seed=2)
    panoramas = np.stack([room.panorama(x, y) for x, y in zip(nodes["x"], nodes["y"])])
    path = tmp_path_factory.mktemp("exp") / "lab_corridor.h5"
    write_survey_file(
        path,
        panoramas,
        nodes,
        kind="survey",
        metadata={"world": world.to_dict(), "lattice": {"pitch": 0.127, "origin": [0.856, 1.008]}},
    )
    return path


@pytest.fixture
def landscape_copy(landscape, tmp_path):
    """A copy of the survey file of one's own, and the folder its views cache goes to."""
    import shutil

    copy = tmp_path / "copy.h5"
    shutil.copy(landscape, copy)
    return copy, tmp_path / "copy.h5.views"


@pytest.mark.parametrize("name", ["fig5", "fig7", "fig8", "fig9"])
def test_experiment_runs_and_reports(name, landscape, tmp_path):
    record = run_experiment(name, landscape, tmp_path, quick=True)
    summary = (tmp_path / "summary.txt").read_text()
    assert "wall time" in summary and (tmp_path / f"{name}_maps.png").stat().st_size > 0
    assert json.loads((tmp_path / "results.json").read_text())["experiment"] == name
    assert len((tmp_path / "results.csv").read_text().splitlines()) > 1
    if name == "fig7":
        assert "39/56" in summary and set(record["successes"]) == {10, 20, 40, 80}  # no reduced scale
    if name == "fig8":
        assert record["runs"] == 80 and "paper: none at 4 deg" in summary  # 4 resolutions x 4 intervals x 5 divisors


def test_fig10_renders_its_cart_path_in_a_perturbed_lab(landscape, tmp_path):
    pytest.importorskip("mujoco")
    record = run_experiment("fig10", landscape, tmp_path, quick=True, render=RenderOptions(gl="osmesa", workers=1))
    assert set(record["runs"]) == {10}
    assert "perturbed lab" in (tmp_path / "summary.txt").read_text()
    assert (tmp_path / "fig10_trajectory.h5").exists()


def test_track_command_writes_a_run_and_its_video(landscape, tmp_path, capsys):
    out = tmp_path / "run"
    video = tmp_path / "run.mp4"
    assert (
        main(
            [
                "track",
                str(landscape),
                "--route",
                "5,10;20,10",
                "--start",
                "5,12",
                "--resolution",
                "10",
                "--interval",
                "4",
                "-o",
                str(out),
                "--video",
                str(video),
            ]
        )
        == 0
    )
    record = json.loads((out / "track.json").read_text())
    assert record["T"] == sum(len(s) for s in record["steps_detail"]) and record["path"][0] == [5, 12]
    assert (out / "track_map.png").stat().st_size > 0
    import imageio.v2 as imageio

    with imageio.get_reader(str(video)) as reader:
        assert reader.count_frames() == len(record["path"])
    capped = tmp_path / "capped.mp4"
    assert (
        main(
            [
                "track",
                str(landscape),
                "--route",
                "5,10;20,10",
                "--start",
                "5,12",
                "--resolution",
                "10",
                "--interval",
                "4",
                "-o",
                str(tmp_path / "run2"),
                "--video",
                str(capped),
                "--video-max-frames",
                "3",
            ]
        )
        == 0
    )
    with imageio.get_reader(str(capped)) as reader:
        assert reader.count_frames() == 3 < len(record["path"])


@pytest.mark.parametrize(
    "args, words",
    [
        (["--threshold", "1.5"], "--threshold 1.5 must be at least 2"),
        (["--interval", "7"], "--interval 7 must be a whole number of degrees that divides 360"),
        (["--start", "90,3"], "node (transect 90, point 3) is not on this lattice"),
        (["--route", "5,10;5,99"], "node (transect 5, point 99) is not on this lattice"),
        (["--starts", "/nonexistent/starts.txt"], "--starts /nonexistent/starts.txt: cannot read it"),
        (["--video-max-frames", "0"], "--video-max-frames 0 must be at least 1"),
        (["--route", "5,10"], "waypoints must hold at least two"),
    ],
)
def test_track_refuses_bad_input_before_work(landscape, tmp_path, capsys, args, words):
    base = {"--route": "5,10;20,10", "--start": "5,12", "--threshold": "4", "--interval": "1"}
    for k, v in zip(args[::2], args[1::2]):
        base[k] = v
    argv = ["track", str(landscape), "-o", str(tmp_path / "x"), "--resolution", "10"]
    for k, v in base.items():
        argv += [k, v]
    assert main(argv) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def _track(landscape, out, *extra):
    argv = [
        "track",
        str(landscape),
        "--route",
        "5,10;20,10",
        "--resolution",
        "10",
        "--interval",
        "4",
        "-o",
        str(out),
        *extra,
    ]
    assert main(argv) == 0
    return json.loads((out / "track.json").read_text())


def test_several_starts_share_one_table_and_equal_separate_runs(landscape, tmp_path, capsys):
    starts_file = tmp_path / "starts.txt"
    starts_file.write_text("# start nodes\n9,3\n\n14,20  # beside the route\n")
    both = _track(landscape, tmp_path / "both", "--start", "5,12", "--starts", str(starts_file))
    assert [r["start"] for r in both["runs"]] == [[5, 12], [9, 3], [14, 20]]
    for run in both["runs"]:
        alone = _track(landscape, tmp_path / f"alone{run['start'][0]}", "--start", ",".join(map(str, run["start"])))
        assert {k: alone[k] for k in ("success", "T", "D", "path", "end_distance_m")} == {
            k: run[k] for k in ("success", "T", "D", "path", "end_distance_m")
        }
    rows = (tmp_path / "both" / "runs.csv").read_text().splitlines()
    assert rows[0].startswith("start_transect,start_point,success,T,D_m") and len(rows) == 4


def test_track_takes_a_model_and_a_learning_walk_and_records_them(landscape, tmp_path, capsys):
    plain = _track(landscape, tmp_path / "pm", "--start", "5,12")
    explicit = _track(landscape, tmp_path / "pm2", "--start", "5,12", "--model", "perfect_memory")
    assert explicit["runs"] == plain["runs"] and plain["tracker"]["model"] == {"name": "perfect_memory"}
    record = _track(
        landscape,
        tmp_path / "seq",
        "--start",
        "5,12",
        "--model",
        "sequence_memory",
        "--model-option",
        "window=9",
        "--model-option",
        "min_window=5",
        "--learning-walk",
        "0.4,8",
    )
    assert record["tracker"]["model"]["name"] == "sequence_memory" and record["tracker"]["model"]["window"] == 9
    assert record["tracker"]["learning_walk"] == {"radius_m": 0.4, "views": 8}
    assert record["memory_views"] == plain["memory_views"] + 8  # the route's views, then the walk's
    assert scenefam.TrackerConfig.from_dict(record["tracker"]).model.window == 9
    for extra, words in (
        (["--model-option", "rate=1"], "--model infomax --model-option: infomax has no option 'rate'"),
        (["--model-option", "rate"], "--model-option 'rate' must be KEY=VALUE"),
    ):
        argv = ["track", str(landscape), "--route", "5,10;20,10", "--start", "5,12", "--model", "infomax"]
        assert main([*argv, "-o", str(tmp_path / "bad"), *extra]) == 2
        assert words in capsys.readouterr().err


def test_memory_from_another_landscape(landscape, tmp_path, capsys):
    same = _track(landscape, tmp_path / "same", "--start", "5,12", "--memory", str(landscape))
    plain = _track(landscape, tmp_path / "plain", "--start", "5,12")
    assert same["path"] == plain["path"] and same["memory"] == str(landscape)
    with open_survey_file(landscape) as land:
        keep = land.nodes["transect"] <= 30
        other = tmp_path / "other.h5"
        write_survey_file(
            other,
            land.panoramas[()][keep],
            {k: v[keep] for k, v in land.nodes.items()},
            kind="survey",
            metadata={"lattice": {"pitch": 0.127, "origin": [0.856, 1.008]}},
        )
    argv = [
        "track",
        str(landscape),
        "--route",
        "5,10;20,10",
        "--start",
        "5,12",
        "--resolution",
        "10",
        "-o",
        str(tmp_path / "bad"),
        "--memory",
        str(other),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert str(other) in err and str(landscape) in err and "different lattices" in err


def test_views_are_cached_beside_the_landscape_and_recomputed_only_when_needed(landscape_copy):
    from sim.agents.caches import survey_views

    copy, folder = landscape_copy
    c10, c12 = (scenefam.SensorConfig(resolution=n, levels=10) for n in (10, 12))
    with open_survey_file(copy) as land:
        first = survey_views(land, c10)
        (cached,) = folder.glob("*.npy")
        stamp = cached.stat().st_mtime_ns
        np.testing.assert_array_equal(survey_views(land, c10), first)
        assert cached.stat().st_mtime_ns == stamp and len(list(folder.glob("*.npy"))) == 1  # reused, not redone
        survey_views(land, c12)
        assert len(list(folder.glob("*.npy"))) == 2  # a new sensor setting, a new entry
        panoramas, nodes = land.panoramas[()], {k: v[()] for k, v in land.nodes.items()}
    write_survey_file(
        copy, 255 - panoramas, nodes, kind="survey", metadata={"lattice": {"pitch": 0.127, "origin": [0.856, 1.008]}}
    )  # the file changed
    with open_survey_file(copy) as land:
        again = survey_views(land, c10)
    assert len(list(folder.glob("*.npy"))) == 3 and not np.array_equal(again, first)


def test_views_at_several_resolutions_fill_the_same_cache_entries(landscape_copy):
    from sim.agents.caches import survey_views, survey_views_at

    copy, folder = landscape_copy
    config = scenefam.SensorConfig(resolution=10, levels=10)
    with open_survey_file(copy) as land:
        both = survey_views_at(land, config, [10, 20])
        assert len(list(folder.glob("*.npy"))) == 2
        stamps = {p: p.stat().st_mtime_ns for p in folder.glob("*.npy")}
        for n in (10, 20):  # one resolution at a time finds the entry written for it
            np.testing.assert_array_equal(survey_views(land, scenefam.SensorConfig(resolution=n, levels=10)), both[n])
        assert {p: p.stat().st_mtime_ns for p in folder.glob("*.npy")} == stamps
        for n in (10, 20):  # and equals the views computed with no cache at all
            fresh = survey_views(land, scenefam.SensorConfig(resolution=n, levels=10), cache=False)
            np.testing.assert_array_equal(fresh, both[n])


def test_per_node_table_is_cached_and_redone_only_for_another_memory_or_interval(landscape_copy):
    from sim.agents.caches import survey_table, survey_views

    copy, folder = landscape_copy
    config = scenefam.SensorConfig(resolution=10, levels=10)
    with open_survey_file(copy) as land:
        views = survey_views(land, config)
        memory = views[[3, 9, 27]]
        first = survey_table(land, views, memory, config=config, interval_deg=5)
        fresh = scenefam.quiver_map(views, memory, interval_deg=5, geometry=config.geometry)
        for name in ("familiarity", "bearing_deg", "memory_index"):
            np.testing.assert_array_equal(getattr(first, name), getattr(fresh, name))
        (entry,) = folder.glob("*-table-*.npz")
        stamp = entry.stat().st_mtime_ns
        again = survey_table(land, views, memory, config=config, interval_deg=5)
        np.testing.assert_array_equal(again.bearing_deg, first.bearing_deg)
        assert entry.stat().st_mtime_ns == stamp  # read, not recomputed
        survey_table(land, views, memory, config=config, interval_deg=10)
        survey_table(land, views, views[[3, 9, 28]], config=config, interval_deg=5)
        assert len(list(folder.glob("*-table-*.npz"))) == 3
        entry.write_bytes(entry.read_bytes()[:100])  # a truncated zip
        mended = survey_table(land, views, memory, config=config, interval_deg=5)
        np.testing.assert_array_equal(mended.familiarity, first.familiarity)


def test_track_cli_names_every_segment_off_the_lattice_and_its_regions(landscape, tmp_path, capsys):
    # both crossings of transects 41-50 east of the doorway leave the lattice
    argv = [
        "track",
        str(landscape),
        "--route",
        "40,30;52,30;52,40;40,40",
        "--start",
        "5,12",
        "--resolution",
        "10",
        "-o",
        str(tmp_path / "x"),
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "(transect 40, point 30) to (transect 52, point 30) crosses (transect 41, point 30)" in err
    assert "(transect 52, point 40) to (transect 40, point 40)" in err and "lab: transects 1-40" in err
    with pytest.raises(SystemExit):
        main(["track", str(landscape), "--route", "5,10;20,10", "--start", "5,12", "--views", "6", "-o", "x"])
    assert "invalid choice: 6" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["fig3", "fig4"])
def test_visual_information_experiments(name, landscape, tmp_path):
    record = run_experiment(name, landscape, tmp_path, quick=True)
    summary = (tmp_path / "summary.txt").read_text()
    assert "paper" in summary and len((tmp_path / "results.csv").read_text().splitlines()) > 1
    if name == "fig4":
        assert "7200 and 3600 folded curves" in summary and set(record["idf_p50"]) == {10, 20}


@pytest.mark.parametrize("name", ["fig11", "fig12", "clutter"])
def test_aliasing_experiments_render_their_corridors(name, landscape, tmp_path):
    pytest.importorskip("mujoco")
    from sim.render.camera import PanoramaCamera

    camera = PanoramaCamera(face_size=48, width=180, height=48)
    record = run_experiment(
        name,
        landscape,
        tmp_path / "out",
        quick=True,
        render=RenderOptions(camera=camera, gl="osmesa", workers=1),
        cache=tmp_path / "cache",
    )
    summary = (tmp_path / "out" / "summary.txt").read_text()
    if name == "fig11":
        assert set(record["settings"]) == {"glc_f2", "brooks_walk"} and "ranked by aliasing index" in summary
    if name == "fig12":
        assert record["scenes"] == 2816 + 12 and "lattice neighbours" in summary
    if name == "clutter":
        assert set(record["levels"]) == {0.0, 1.0} and "what it shows" in summary


def test_reproduce_quick_writes_the_report_and_reuses_everything(landscape, tmp_path):
    pytest.importorskip("mujoco")
    import html
    import re

    from sim.experiments import experiments
    from sim.render.camera import PanoramaCamera
    from sim.report import QUICK_NOTE
    from sim.reproduce import reproduce

    render = RenderOptions(camera=PanoramaCamera(face_size=48, width=180, height=48), gl="osmesa", workers=1)
    logs = []
    first = reproduce(tmp_path, quick=True, survey_file=landscape, render=render, log=logs.append)
    assert all(v.startswith("computed") for v in first["status"].values())
    report = (tmp_path / "report.md").read_text()

    def here(spec):  # a study on third-party data that is not here is left out first, and said so
        return not spec.data or Path(os.environ.get(spec.data) or "/nonexistent").is_dir()

    studies = [name for name, spec in experiments().items() if spec.study and here(spec)]
    assert f"our own studies are left to the full run (scenefam reproduce -o DIR): {', '.join(studies)}" in logs
    scaled = {name for name, spec in experiments().items() if spec.quick and not spec.study}
    for name, spec in experiments().items():
        if spec.study:  # a quick run is the paper's figures
            assert f"## {name}" not in report and not (tmp_path / name).exists()
            continue
        assert f"## {name}" in report and (tmp_path / name / "results.json").exists()
        # a figure with a reduced scale ran at it; one without ran at the paper's
        assert json.loads((tmp_path / name / "results.json").read_text())["quick"] == (name in scaled)
    assert (tmp_path / "report.html").read_text().startswith("<!doctype html>")
    claims = [r for r in first["rows"] if r["claim"]]
    held = sum(r["holds"] is True for r in claims)
    failed = sum(r["holds"] is False for r in claims)
    # A figure run at quick scale judges no claim; one at the paper's scale judges its claims.
    unjudged = [r for r in claims if not r["judged"]]
    assert unjudged and all(r["holds"] is None and r["experiment"] in scaled for r in unjudged)
    judged = [r for r in claims if r["experiment"] not in scaled]
    assert judged and all(r["judged"] and r["holds"] is not None for r in judged)
    assert f"Of the paper's {len(claims)} qualitative claims tabled here, {held} hold, {failed} do not hold, " in report
    assert f"{len(unjudged)} are not judged at this scale" in report
    assert QUICK_NOTE in report and html.escape(QUICK_NOTE) in (tmp_path / "report.html").read_text()
    # The scale is said in the cell of the number; rates stand beside rates.
    assert "(ours at quick scale: 20x20)" in report
    assert "| successes, 10x10 | 39 of 56 = 70% (95 % CI 57%-80%) | " in report
    # Every number in the table comes from the result file its row cites.
    cited = re.findall(
        r"^\| (\w+) \| [^|]+ \| [^|]+ \| ([^|]+) \| [^|]+ \| `(\w+)/results\.json:([\w./]+)` \|$", report, re.M
    )
    assert len(cited) == len(first["rows"]) > 20
    for name, ours, src, path in cited:
        record = json.loads((tmp_path / src / "results.json").read_text())
        value = record
        for part in path.split("/"):
            value = value.get(part) if isinstance(value, dict) else None
        # the number, then its scale where that is not the paper's (a quick run's figures)
        ours, scale = re.fullmatch(r"(.*?)( \(ours at quick scale[^)]*\))?", ours.strip()).groups()
        assert (scale is not None) == (value is not None and src in scaled), (src, path, ours)
        if value is None:
            assert ours == "not run at this scale"
        elif isinstance(value, bool):
            assert ours == ("yes" if value else "no")
        elif isinstance(value, float):
            assert ours == f"{value:.3g}"
        elif " of " in ours:  # a count, as a rate of what it is out of
            assert re.fullmatch(rf"{value} of \d+ = \d+% \(95 % CI \d+%-\d+%\)", ours), ours
        else:
            assert ours == str(value)
    again = reproduce(tmp_path, quick=True, survey_file=landscape, render=render, log=logs.append)
    assert set(again["status"].values()) == {"reused"}


def test_a_failed_experiment_leaves_no_empty_folder(tmp_path):
    with pytest.raises(Exception):
        run_experiment("fig7", tmp_path / "no_such.h5", tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_experiments_sharing_a_survey_cache_give_the_same_results(landscape, tmp_path):
    import shutil

    from sim.experiments.base import SurveyCache, SurveyViews

    cache = SurveyCache()
    lab = cache.load(landscape, regions=("lab",))
    assert cache.load(landscape, regions=("lab",)) is lab  # read once
    assert cache.load(landscape, regions=None) is not lab  # another choice of regions
    views = lab.views(10)
    assert not views.flags.writeable  # shared, so no experiment may change them
    assert lab.views_at([10, 20])[10] is views
    np.testing.assert_array_equal(lab.views(20), SurveyViews.load(landscape, regions=("lab",)).views(20))
    for name in ("fig4", "fig7"):
        alone = run_experiment(name, landscape, tmp_path / name / "alone", quick=True)
        shared = run_experiment(name, landscape, tmp_path / name / "shared", quick=True, surveys=cache)
        strip = lambda r: {k: v for k, v in r.items() if k != "seconds"}  # noqa: E731
        assert strip(alone) == strip(shared)
    copy = tmp_path / "copy.h5"
    shutil.copy(landscape, copy)
    first = cache.load(copy)
    copy.write_bytes(landscape.read_bytes())  # the file written again: read again
    assert cache.load(copy) is not first
