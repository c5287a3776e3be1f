"""The live study as a sweep (``kind = "live"``): its spec is the live experiment's settings, bad
values are refused by name, a cell is resumable, the table is the same byte for byte serial or on
plain ``dask worker`` processes, and ``experiment live`` reads the sweep's own table."""

import inspect
import socket
import subprocess
import sys
import time

import pytest

from sim.experiments.live import SPEC
from sim.sweep.live_spec import AGENTS, LiveSweep, live_sweep_from_dict
from sim.sweep.spec import SweepSpecError, load_sweep


def test_the_builtin_live_study_is_the_live_experiments_settings_at_both_scales():
    defaults = {k: p.default for k, p in inspect.signature(SPEC.run).parameters.items()}
    full = load_sweep("live-study")
    assert isinstance(full, LiveSweep) and full.agents == AGENTS
    for field, option in (("routes", "routes"), ("starts", "starts"), ("max_steps", "max_steps"), ("seed", "seed")):
        assert getattr(full, field) == defaults[option]
    assert (full.interval_deg, full.divisor, full.resolutions) == (
        defaults["interval"],
        defaults["divisor"],
        (10, 20, 40),
    )
    quick = load_sweep("live-study", quick=True)
    assert {k: getattr(quick, k) for k in SPEC.quick} == {
        k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in SPEC.quick.items()
    }
    assert full.n_runs() == 30 * 3 * 3 * 4
    # a TOML 2 and an option's 2.0 are one setting (they key the same cells)
    assert LiveSweep(interval_deg=2).settings() == LiveSweep(interval_deg=2.0).settings()


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        ({"routes": 0}, "routes", "1 to 500"),
        ({"starts": 4}, "starts", "1, 2 or 3"),
        ({"agents": ["live", "walker"]}, "agents", "distinct names from live, lattice"),
        ({"agents": []}, "agents", "non-empty list"),
        ({"resolutions": [10, 10]}, "resolutions", "distinct sensor sides"),
        ({"interval_deg": 7}, "interval_deg", "divides 360"),
        ({"divisor": 1}, "divisor", ">= 2"),
        ({"max_steps": True}, "max_steps", "whole number"),
        ({"speed": 3}, "speed", "unknown key"),
        ({"quick": {"speed": 3}}, "quick.speed", "unknown key"),
        ({"routes": 500, "resolutions": list(range(2, 40))}, "routes", "is 228,000 runs, above the limit 100,000"),
    ],
)
def test_a_bad_live_spec_is_refused_naming_its_field_value_and_what_is_allowed(data, field, words):
    with pytest.raises(SweepSpecError, match=rf"^spec.toml: {field}: .*{words}") as err:
        live_sweep_from_dict({"kind": "live", **data}, source="spec.toml", quick=True)
    assert err.value.field == field


def test_a_sweep_of_an_unknown_kind_is_refused(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('kind = "orbit"\n')
    with pytest.raises(
        SweepSpecError, match="kind: 'orbit' is not a kind of sweep; allowed: lattice, live, antroutes, models"
    ):
        load_sweep(spec)


SMALL = dict(face_size=48, width=180, height=48)
TINY = LiveSweep(routes=1, starts=2, resolutions=(8,), agents=("live", "lattice"), max_steps=60, source="test")


@pytest.fixture(scope="module")
def lab_survey(tmp_path_factory):
    """The lab's nodes of lab_corridor, rendered at a small camera."""
    import worlds
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    path = tmp_path_factory.mktemp("live") / "lab.h5"
    survey(worlds.load_world("lab_corridor"), path, regions=["lab"], camera=PanoramaCamera(**SMALL), progress=False)
    return path


def _files(folder):
    return {name: (folder / name).read_bytes() for name in ("results.csv", "results.parquet", "summary.json")}


@pytest.mark.render
@pytest.mark.slow
def test_a_live_cell_resumes_and_the_table_is_the_same_serial_or_on_plain_dask_workers(tmp_path, lab_survey):
    pytest.importorskip("mujoco")
    from sim.render.camera import PanoramaCamera
    from sim.sweep.live_engine import run_live_sweep

    camera = PanoramaCamera(**SMALL)
    options = dict(camera=camera, survey_file=lab_survey, progress=False, log=lambda _: None)
    serial = run_live_sweep(TINY, tmp_path / "serial", scheduler="serial", **options)
    assert serial["cells"] == serial["computed"] == len(serial["rows"]) == 4  # 2 starts x 2 agents
    assert {r["agent"] for r in serial["rows"]} == {"live", "lattice"} and all(r["T"] > 0 for r in serial["rows"])
    table = _files(tmp_path / "serial")
    cells = sorted((tmp_path / "serial" / "cells").glob("*.json"))
    cells[1].unlink()  # a cell lost (or never finished): the rerun computes it alone
    again = run_live_sweep(TINY, tmp_path / "serial", scheduler="serial", **options)
    assert again["computed"] == 1 and _files(tmp_path / "serial") == table

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path)
    procs = [
        subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet)
    ]
    try:
        procs += [
            subprocess.Popen([*dask, "worker", address, "--nthreads", "1", "--no-dashboard"], **quiet) for _ in range(2)
        ]
        from distributed import Client

        deadline = time.monotonic() + 60
        with Client(address, timeout="30s") as client:
            while len(client.scheduler_info()["workers"]) < 2:
                assert time.monotonic() < deadline, "two dask workers did not join within 60 s"
                time.sleep(0.5)
        on_dask = run_live_sweep(TINY, tmp_path / "dask", scheduler=address, **options)
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(timeout=30)
    assert on_dask["computed"] == 4 and _files(tmp_path / "dask") == table


@pytest.mark.render
@pytest.mark.slow
def test_experiment_live_reads_the_sweeps_own_table(tmp_path, lab_survey):
    pytest.importorskip("mujoco")
    from sim.experiments import run_experiment
    from sim.rates import wilson_interval
    from sim.render import RenderOptions
    from sim.render.camera import PanoramaCamera
    from sim.sweep.live_engine import run_live_sweep

    camera = PanoramaCamera(**SMALL)
    swept = run_live_sweep(
        TINY, tmp_path / "cache" / "sweep-live-study", scheduler="serial", camera=camera, survey_file=lab_survey
    )
    options = {k: getattr(TINY, k) for k in ("routes", "starts", "resolutions", "agents", "max_steps")}
    record = run_experiment(
        "live", lab_survey, tmp_path / "exp", cache=tmp_path / "cache", render=RenderOptions(camera=camera), **options
    )
    assert record["cells"] == {"cells": 4, "computed": 0}  # every cell the sweep's
    csv = (tmp_path / "exp" / "results.csv").read_bytes()
    assert csv == (tmp_path / "cache" / "sweep-live-study" / "results.csv").read_bytes()
    wins = sum(r["success"] for r in swept["rows"] if r["agent"] == "live")
    low, high = wilson_interval(wins, 2)
    assert record["rates"]["live"][8] == {
        "successes": wins,
        "runs": 2,
        "rate": round(wins / 2, 3),
        "ci95": [round(low, 3), round(high, 3)],
    }
