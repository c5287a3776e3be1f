"""Sweeps: the same table from this process, a LocalCluster and a real Dask scheduler with two
workers (one of them killed mid-sweep), a rerun that computes nothing, and bad specs refused
before any work with the file, the field and the value."""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from sim.cli import main
from sim.sweep.cluster import SERIAL
from sim.sweep.engine import evaluation_cells, run_sweep
from sim.sweep.spec import SweepSpecError, load_sweep, sweep_from_dict

pytestmark = [pytest.mark.render, pytest.mark.slow]

TINY = """
name = "tiny"
[axes]
worlds = ["lab"]
clutter = [0.0, 0.5, 1.0]
seeds = [0, 1]
resolutions = [10]
divisors = [3, 4]
[region]
transects = [18, 23]
points = [10, 19]
[[routes]]
name = "bend"
waypoints = [[18, 10], [23, 15], [20, 19]]
starts = [[19, 12], [22, 11]]
"""


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweep") / "tiny.toml"
    path.write_text(TINY)
    return path


@pytest.fixture(scope="module")
def serial(spec_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    run_sweep(load_sweep(spec_file), out, scheduler=SERIAL, progress=False, log=lambda _: None)
    return out


def test_serial_table_holds_every_run_and_route_measure(serial, spec_file):
    sweep = load_sweep(spec_file)
    rows = (serial / "results.csv").read_text().splitlines()
    landscapes = 3 * 2
    assert len(rows) - 1 == landscapes * (1 + 2 * 2)  # per landscape: one route row, 2 divisors x 2 starts
    assert len(list((serial / "cells").glob("*.json"))) == len(evaluation_cells(sweep)) == landscapes
    import pyarrow.parquet as pq

    table = pq.read_table(serial / "results.parquet")
    assert table.num_rows == len(rows) - 1
    assert set(table.column("clutter").to_pylist()) == {0.0, 0.5, 1.0}
    assert (serial / "sweep.png").stat().st_size > 0


def test_the_table_is_typed_and_explains_itself(serial):
    import pandas as pd
    import pyarrow.parquet as pq

    frame = pd.read_parquet(serial / "results.parquet")
    for column in ("T", "steps", "resets", "views", "start_transect", "start_point", "route_nodes", "resolution"):
        assert str(frame[column].dtype) == "Int64", column  # nullable integers, not floats
    routes, runs = frame[frame.kind == "route"], frame[frame.kind == "run"]
    assert (runs["resets"] == 0).all() and runs["reset_m"].isna().all()  # the default: never reset
    assert routes["T"].isna().all() and runs["T"].notna().all()
    assert runs.loc[runs.success.astype(bool), "failure_mode"].isna().all()  # null, not ''
    assert routes["failure_mode"].isna().all() and routes["model"].isna().all()
    assert all(isinstance(c, (list, np.ndarray)) and len(c) > 1 for c in routes["nearest_curve"])
    assert (routes["aliasing_index"].isna() == routes["missing"].fillna("").str.contains("aliasing_index")).all()
    schema = pq.read_schema(serial / "results.parquet")
    assert schema.field("T").metadata[b"unit"] == b"views"
    assert b"the paper's time proxy" in schema.field("T").metadata[b"description"]
    assert b"T" in schema.metadata[b"scenefam.columns"]
    summary = json.loads((serial / "summary.json").read_text())["groups"]
    for g in summary:
        assert g["aliasing_index_ci95"] is None or g["aliasing_index_n"] >= 2  # no interval from one value
        lo, hi = g["success_ci95"]
        assert lo <= g["success_rate"] <= hi and hi <= 1 and round(hi, 4) == hi
        assert g["resets_median"] == 0


def test_a_scheduler_that_does_not_answer_fails_fast_and_writes_nothing(spec_file, tmp_path, capsys):
    from sim.cli import main

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]  # closed again: nothing listens there
    out = tmp_path / "out"
    begin = time.monotonic()
    assert main(["sweep", str(spec_file), "-o", str(out), "--scheduler", f"tcp://127.0.0.1:{port}"]) == 2
    assert time.monotonic() - begin < 10
    err = capsys.readouterr().err
    assert f"--scheduler tcp://127.0.0.1:{port}: no Dask scheduler answered within 5 s" in err
    assert "--scheduler serial" in err and not out.exists()
    assert main(["sweep", str(spec_file), "-o", str(out), "--scheduler", "seriall"]) == 2
    assert "did you mean 'serial'?" in capsys.readouterr().err and not out.exists()


def test_cells_read_the_views_the_views_task_cached(serial, spec_file):
    # One entry per (resolution, levels) beside each landscape: a cell whose sensor differed from
    # the views task's would have computed and cached views of its own.
    sweep = load_sweep(spec_file)
    folders = sorted((serial / "landscapes").glob("*.h5.views"))
    assert len(folders) == 3 * 2
    for folder in folders:
        assert len(list(folder.glob("*.npy"))) == len(sweep.resolutions) * len(sweep.levels)


def test_rerun_computes_nothing_and_says_so(serial, spec_file, capsys):
    stamps = {p: p.stat().st_mtime_ns for p in (serial / "cells").glob("*.json")}
    assert main(["sweep", str(spec_file), "-o", str(serial), "--scheduler", SERIAL]) == 0
    out = capsys.readouterr().out
    assert "nothing to compute" in out and "0 cells computed" in out
    assert {p: p.stat().st_mtime_ns for p in (serial / "cells").glob("*.json")} == stamps


def test_changed_inputs_redo_only_their_cells(serial, spec_file, tmp_path):
    import shutil

    out = tmp_path / "grown"
    shutil.copytree(serial, out)
    grown = tmp_path / "grown.toml"
    grown.write_text(spec_file.read_text().replace("clutter = [0.0, 0.5, 1.0]", "clutter = [0.0, 0.5, 0.75, 1.0]"))
    done = run_sweep(load_sweep(grown), out, scheduler=SERIAL, progress=False, log=lambda _: None)
    assert (done["cells"], done["computed"]) == (8, 2)  # the new level's two seeds only
    stricter = tmp_path / "stricter.toml"
    stricter.write_text(grown.read_text().replace("divisors = [3, 4]", "divisors = [3, 6]"))
    done = run_sweep(load_sweep(stricter), out, scheduler=SERIAL, progress=False, log=lambda _: None)
    assert done["computed"] == 8  # every cell's runs depend on the thresholds
    assert len(list((out / "landscapes").glob("*.h5"))) == 8  # but no landscape is rendered again


def test_local_cluster_gives_the_serial_table(serial, spec_file, tmp_path, capfd):
    run_sweep(load_sweep(spec_file), tmp_path, workers=2, progress=False, log=lambda _: None)
    assert (tmp_path / "results.csv").read_bytes() == (serial / "results.csv").read_bytes()
    # the cluster closes quietly: no worker's heartbeat complaint is the last thing a user reads
    err = capfd.readouterr().err
    assert "ERROR" not in err and "Traceback" not in err, err[-2000:]


def _dask(*args, env, cwd):
    dask = Path(sys.executable).with_name("dask")
    return subprocess.Popen(
        [str(dask), *args],
        env=env,
        cwd=cwd,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def test_scheduler_with_two_workers_survives_a_killed_worker(serial, spec_file, tmp_path):
    # workers exactly as `dask worker ADDRESS` starts them: daemonic, no setting of ours
    env = {k: v for k, v in os.environ.items() if not k.startswith("DASK_")}
    address_file = tmp_path / "scheduler.json"
    procs = [
        _dask(
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(address_file),
            env=env,
            cwd=tmp_path,
        )
    ]
    try:
        deadline = time.monotonic() + 60
        while not address_file.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(address_file.read_text())["address"]
        for k in range(2):
            procs.append(
                _dask(
                    "worker",
                    address,
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--name",
                    f"w{k}",
                    "--local-directory",
                    str(tmp_path / f"w{k}"),
                    env=env,
                    cwd=tmp_path,
                )
            )
        out = tmp_path / "out"
        done = {}
        runner = threading.Thread(
            target=lambda: done.update(
                run_sweep(load_sweep(spec_file), out, scheduler=address, progress=False, log=lambda _: None)
            )
        )
        runner.start()
        while not list((out / "cells").glob("*.json")) and runner.is_alive():
            time.sleep(0.1)
        os.killpg(procs[1].pid, signal.SIGKILL)  # a worker and its render process, mid-sweep
        runner.join(300)
        assert not runner.is_alive() and done, "the sweep did not finish on the remaining worker"
        assert done["computed"] == done["cells"] == 6
        assert (out / "results.csv").read_bytes() == (serial / "results.csv").read_bytes()
        assert len(list((out / "cells").glob("*.json"))) == 6
    finally:
        for proc in procs:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()


BAD = [
    ({"axes": {"worlds": ["lab"], "clutterr": [0.5]}}, "axes.clutterr", "did you mean 'clutter'"),
    ({"axes": {"worlds": ["lab"], "seeds": []}}, "axes.seeds", "non-empty list"),
    ({"axes": {"worlds": ["no_such_world"]}}, "axes.worlds[0]", "'no_such_world'"),
    (  # a renamed world is reported as itself, before the region that still names its old name
        {"axes": {"worlds": ["labb"]}, "regions": {"lab": {"transects": [1, 2], "points": [1, 2]}}},
        "axes.worlds[0]",
        "'labb'",
    ),
    ({"axes": {"worlds": ["lab"], "clutter": [0.5, 1.5]}}, "axes.clutter[1]", "1.5 is not allowed"),
    ({"axes": {"worlds": ["lab"], "intervals": [7]}}, "axes.intervals[0]", "divides 360"),
    ({"axes": {"worlds": ["lab"], "edge_policies": ["jump"]}}, "axes.edge_policies[0]", "turn_back"),
    ({"axes": {"worlds": ["lab"], "reset_distances": [0]}}, "axes.reset_distances[0]", 'or "never"'),
    (
        {
            "axes": {"worlds": ["lab"]},
            "routes": [{"name": "r", "waypoints": [[18, 10], [30, 15]], "starts": [[19, 12]]}],
        },
        "routes[0].waypoints",
        "transect 30",
    ),
    (
        {"axes": {"worlds": ["lab"]}, "routes": [{"name": "r", "waypoints": [[18, 10], [20, 15]], "starts": [[2, 2]]}]},
        "routes[0].starts[0]",
        "[2, 2]",
    ),
    ({"axes": {"worlds": ["lab"], "filters": ["sharpen"]}}, "axes.filters[0]", "one of none, local_mean"),
    (
        {"axes": {"worlds": ["lab"], "conditions": ["dusk"]}},
        "axes.conditions[0]",
        "condition='dusk' is not a condition",
    ),
    ({"axes": {"worlds": ["lab"], "conditions": [{"height": 3.5}]}}, "axes.conditions[0]", "above the ceiling"),
    ({"axes": {"worlds": ["lab"], "conditions": [{"height": -1}]}}, "axes.conditions[0].height", "camera height"),
    ({"axes": {"worlds": ["lab"], "conditions": [{"hour": 9}]}}, "axes.conditions[0].hour", "unknown key"),
    ({"regions": {"glc_f2": {"transects": [2, 4], "points": [1, 50]}}}, "regions.glc_f2", "not one of axes.worlds"),
    ({"axes": {"worlds": ["lab", "glc_f2"]}}, "axes.worlds[1]", "nodes outside glc_f2's own survey"),
    (
        {
            "axes": {"worlds": ["lab", "glc_f2"]},
            "routes": [{"name": "r", "worlds": ["lab"], "waypoints": [[18, 10], [20, 15]], "starts": [[19, 12]]}],
        },
        "routes",
        "no route is tracked in 'glc_f2'",
    ),
]


@pytest.mark.parametrize("change, field, words", BAD, ids=[b[1] for b in BAD])
def test_bad_specs_name_the_file_field_and_value(change, field, words):
    import tomllib

    data = tomllib.loads(TINY)
    data.update(change)
    with pytest.raises(SweepSpecError) as err:
        sweep_from_dict(data, source="study.toml")
    assert err.value.field == field and str(err.value).startswith(f"study.toml: {field}: ") and words in str(err.value)


def test_bad_spec_fails_before_any_work(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text(TINY.replace("clutter = [0.0, 0.5, 1.0]", "clutter = [0.0, 2.0]"))
    out = tmp_path / "out"
    assert main(["sweep", str(spec), "-o", str(out), "--scheduler", SERIAL]) == 2
    assert "axes.clutter[1]: 2.0 is not allowed" in capsys.readouterr().err and not out.exists()


def test_routes_and_regions_per_world():
    import tomllib

    data = tomllib.loads(TINY)
    data["axes"]["worlds"] = ["lab", "glc_f2"]
    data["regions"] = {"glc_f2": {"transects": [2, 4], "points": [1, 30]}}
    data["routes"][0]["worlds"] = ["lab"]
    data["routes"].append({"name": "line", "worlds": ["glc_f2"], "waypoints": [[3, 2], [3, 25]], "starts": [[2, 3]]})
    sweep = sweep_from_dict(data, source="study.toml")
    assert [r.name for r in sweep.routes_of("glc_f2")] == ["line"] and sweep.region_of("glc_f2") == ((2, 4), (1, 30))
    assert sweep.region_of("lab") == ((18, 23), (10, 19))
    assert sweep.n_runs() == 3 * 2 * 2 * (2 + 1)  # clutter x seeds x divisors x (lab's starts + the corridor's)
    cells = evaluation_cells(sweep)
    assert len(cells) == 12 and len({c["key"] for c in cells}) == 12
    # Landscapes rendered by another camera are other cells; the default camera is the default.
    from sim.render.camera import PanoramaCamera

    assert [c["key"] for c in evaluation_cells(sweep, camera=PanoramaCamera())] == [c["key"] for c in cells]
    other = evaluation_cells(sweep, camera=PanoramaCamera(face_size=64, width=256, height=64))
    assert not {c["key"] for c in other} & {c["key"] for c in cells}


def test_builtin_clutter_study_is_a_valid_sweep_in_both_scales():
    full, quick = load_sweep("clutter-study"), load_sweep("clutter-study", quick=True)
    assert len(full.clutter) >= 6 and len(full.seeds) >= 2 and len(full.resolutions) >= 2
    assert quick.n_runs() < full.n_runs()
    assert all(len(r.waypoints) >= 4 and r.starts for r in full.routes_of("lab"))
    assert set(full.worlds) == {"lab", "glc_f2"} and all(full.routes_of(w) for w in full.worlds)


def test_conditions_are_tracked_against_routes_learned_in_the_base_survey(tmp_path):
    import tomllib

    data = tomllib.loads(TINY)
    data["axes"] = {
        "worlds": ["lab"],
        "resolutions": [10],
        "filters": ["none", "dog"],
        "conditions": ["", "north_off", {"height": 1.18}],
    }
    sweep = sweep_from_dict(data, source="study.toml")
    cells = evaluation_cells(sweep)
    assert len(cells) == 3 * 2 and len({c["key"] for c in cells}) == 6
    memory = {c["landscape"]["memory"]["key"] for c in cells}
    base = [c for c in cells if c["landscape"]["condition"] == "base"]
    assert len(memory) == 1 and all(c["landscape"]["key"] in memory for c in base)  # all learn in the base survey
    assert {c["landscape"]["condition"] for c in cells} == {"base", "north_off", "base @ 1.18 m"}
    run_sweep(sweep, tmp_path, scheduler=SERIAL, progress=False, log=lambda _: None)
    import csv

    with (tmp_path / "results.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    routes = {(r["condition"], r["filter"]): r for r in rows if r["kind"] == "route"}
    assert set(routes) == {(c, f) for c in ("base", "north_off", "base @ 1.18 m") for f in ("none", "dog")}
    assert float(routes[("base", "none")]["ridf_depth"]) == 1.0  # the same views: the whole dip
    assert float(routes[("base @ 1.18 m", "none")]["ridf_depth"]) < 1.0
    assert {r["camera_height_m"] for r in rows} == {"1.28", "1.18"}
    summary = (tmp_path / "summary.txt").read_text()
    assert "north_off" in summary and "RIDF depth" in summary


def test_builtin_conditions_study_is_a_valid_sweep_in_both_scales():
    from scenefam.filters import FILTERS
    from scenefam.models import MODELS

    full, quick = load_sweep("conditions-study"), load_sweep("conditions-study", quick=True)
    assert set(full.filters) == set(FILTERS) and {m["name"] for m in full.models} == set(MODELS)
    heights = {c["height"] for c in full.conditions} - {None}
    assert min(heights) == pytest.approx(1.08) and max(heights) == pytest.approx(1.48)
    assert quick.n_runs() < full.n_runs() and quick.region is not None
