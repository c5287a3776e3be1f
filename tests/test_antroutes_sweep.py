"""The ant-route study as a sweep (``kind = "antroutes"``): its spec is the antroutes experiment's
settings, bad values are refused by name, a cell is resumable, and ``experiment antroutes`` reads
the sweep's own table."""

import inspect
import os

import pytest

from sim.experiments.antroutes import SPEC
from sim.sweep.antroutes_spec import NAVIGATORS, AntRoutesSweep, antroutes_sweep_from_dict
from sim.sweep.spec import SweepSpecError, load_sweep

ANTWORLD = os.environ.get("SCENEFAM_ANTWORLD", "")
needs_data = pytest.mark.skipif(
    not (ANTWORLD and os.path.isfile(os.path.join(ANTWORLD, "ant1_route1.bin"))),
    reason="BoB's ant-world data is not here (set SCENEFAM_ANTWORLD to its folder)",
)


def test_the_builtin_antroutes_study_is_the_experiments_settings_at_both_scales():
    defaults = {k: p.default for k, p in inspect.signature(SPEC.run).parameters.items()}
    full = load_sweep("antroutes-study")
    assert isinstance(full, AntRoutesSweep) and full.navigators == NAVIGATORS
    assert full.routes == 0 and defaults["routes"] is None  # every route in the data
    for field, option in (
        ("starts", "starts"),
        ("offset_m", "offset_m"),
        ("models", "models"),
        ("resolutions", "resolutions"),
        ("interval_deg", "interval"),
        ("divisor", "divisor"),
        ("max_steps", "max_steps"),
        ("invert", "invert"),
    ):
        assert getattr(full, field) == defaults[option], field
    quick = load_sweep("antroutes-study", quick=True)
    assert {k: getattr(quick, k) for k in SPEC.quick} == {
        k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in SPEC.quick.items()
    }
    # a TOML 2 and an option's 2.0 are one setting (they key the same cells)
    assert AntRoutesSweep(interval_deg=2).settings() == AntRoutesSweep(interval_deg=2.0).settings()


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        ({"routes": -1}, "routes", "0 for every route"),
        ({"starts": 4}, "starts", "1, 2 or 3"),
        ({"offset_m": 0}, "offset_m", "above 0"),
        ({"models": ["perfect_memory", "oracle"]}, "models", "distinct names from perfect_memory"),
        ({"navigators": ["paper", "paper"]}, "navigators", "distinct names from paper, scan"),
        ({"models": []}, "models", "non-empty list"),
        ({"resolutions": [10, 1]}, "resolutions", "distinct sensor sides"),
        ({"interval_deg": 7}, "interval_deg", "divides 360"),
        ({"divisor": 1}, "divisor", ">= 2"),
        ({"max_steps": 2.5}, "max_steps", "whole number"),
        ({"invert": "yes"}, "invert", "true or false"),
        ({"speed": 3}, "speed", "unknown key"),
        ({"quick": {"speed": 3}}, "quick.speed", "unknown key"),
        ({"routes": 1000, "resolutions": list(range(2, 40))}, "routes", "above the limit 100,000"),
    ],
)
def test_a_bad_antroutes_spec_is_refused_naming_its_field_value_and_what_is_allowed(data, field, words):
    with pytest.raises(SweepSpecError, match=rf"^spec.toml: {field}: .*{words}") as err:
        antroutes_sweep_from_dict({"kind": "antroutes", **data}, source="spec.toml", quick=True)
    assert err.value.field == field


def test_the_study_refuses_to_start_without_the_data(tmp_path, monkeypatch):
    from sim.sweep.antroutes_engine import run_antroutes_sweep

    monkeypatch.delenv("SCENEFAM_ANTWORLD", raising=False)
    with pytest.raises(ValueError, match="set SCENEFAM_ANTWORLD to its folder"):
        run_antroutes_sweep(AntRoutesSweep(routes=1), tmp_path / "out", scheduler="serial")
    assert not (tmp_path / "out").exists()


SMALL = {"routes": 1, "starts": 2, "resolutions": (10,), "models": ("perfect_memory", "infomax"), "max_steps": 40}


@pytest.mark.render
@needs_data
def test_a_deleted_cell_is_computed_again_alone_and_the_table_is_the_same(tmp_path):
    from sim.sweep.antroutes_engine import run_antroutes_sweep

    study = AntRoutesSweep(**SMALL, source="test")
    first = run_antroutes_sweep(study, tmp_path, scheduler="serial", progress=False, log=lambda _: None)
    # 1 route x 1 resolution x 2 models x 2 navigators x 2 starts (the one beside it that is clear)
    assert first["computed"] == first["cells"] == len(first["rows"]) and first["cells"] in (8, 12)
    table = (tmp_path / "results.parquet").read_bytes()
    cells = sorted((tmp_path / "cells").glob("*.json"))
    cells[3].unlink()
    again = run_antroutes_sweep(study, tmp_path, scheduler="serial", progress=False, log=lambda _: None)
    assert again["computed"] == 1 and (tmp_path / "results.parquet").read_bytes() == table
    assert {r["model"] for r in again["rows"]} == {"perfect_memory", "infomax"}
    assert {r["offset_m"] for r in again["rows"]} == {0.0, 0.1}
    # the rows are in the study's order: route, resolution, model, navigator, start
    keys = [(r["model"] != "perfect_memory", r["navigator"] != "paper", r["start"]) for r in again["rows"]]
    assert keys == sorted(keys)


@pytest.mark.render
@needs_data
def test_experiment_antroutes_reads_the_sweeps_cells_and_writes_its_results_csv(tmp_path):
    from sim.experiments import run_experiment
    from sim.sweep.antroutes_engine import run_antroutes_sweep

    sweep_dir = tmp_path / "cache" / "sweep-antroutes-study"
    study = AntRoutesSweep(**SMALL, source="experiment antroutes")
    run_antroutes_sweep(study, sweep_dir, scheduler="serial", progress=False, log=lambda _: None)
    record = run_experiment("antroutes", None, tmp_path / "out", cache=tmp_path / "cache", **SMALL)
    assert record["cells"]["computed"] == 0 and record["routes"] == 1
    assert (tmp_path / "out" / "results.csv").read_bytes() == (sweep_dir / "results.csv").read_bytes()
    tally = record["navigators"]["scan"]["perfect_memory"][10]["from_start"]
    assert tally["runs"] == 1 and 0 < tally["covered"] <= 1
