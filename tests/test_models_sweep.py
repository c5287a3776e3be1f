"""The model-comparison study as a sweep (``kind = "models"``): its spec is the models experiment's
settings, bad values are refused by name, a cell is resumable, the table is the same byte for byte
serial or on a LocalCluster, and ``experiment models`` reads the sweep's own table."""

import inspect

import pytest

from sim.experiments.models import SPEC
from sim.sweep.models_spec import ModelsSweep, models_sweep_from_dict
from sim.sweep.spec import SweepSpecError, load_sweep


def test_the_builtin_models_study_is_the_experiments_settings_at_both_scales():
    defaults = {k: p.default for k, p in inspect.signature(SPEC.run).parameters.items()}
    full = load_sweep("models-study")
    assert isinstance(full, ModelsSweep)
    for field, option in (
        ("models", "models"),
        ("resolutions", "resolutions"),
        ("starts", "starts"),
        ("interval_deg", "interval"),
        ("divisor", "divisor"),
        ("frames", "frames"),
        ("corridor_frames", "corridor_frames"),
        ("max_steps", "max_steps"),
        ("invert", "invert"),
    ):
        assert getattr(full, field) == defaults[option], field
    quick = load_sweep("models-study", quick=True)
    assert {k: getattr(quick, k) for k in SPEC.quick} == {
        k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in SPEC.quick.items()
    }
    # the lattice sweep of the models in each room keeps its own name
    assert load_sweep("models-rooms").name == "models-rooms"


@pytest.mark.parametrize(
    ("data", "field", "words"),
    [
        ({"models": ["perfect_memory", "oracle"]}, "models", "distinct names from perfect_memory"),
        ({"models": []}, "models", "non-empty list"),
        ({"resolutions": [10, 10]}, "resolutions", "distinct sensor sides"),
        ({"starts": 0}, "starts", "1 to 500"),
        ({"interval_deg": 7}, "interval_deg", "divides 360"),
        ({"divisor": 1}, "divisor", ">= 2"),
        ({"frames": 1}, "frames", "2 to 5000"),
        ({"corridor_frames": 10**6}, "corridor_frames", "2 to 5000"),
        ({"max_steps": 0}, "max_steps", "1 to 10000"),
        ({"invert": 1}, "invert", "true or false"),
        ({"speed": 3}, "speed", "unknown key"),
        ({"quick": {"speed": 3}}, "quick.speed", "unknown key"),
    ],
)
def test_a_bad_models_spec_is_refused_naming_its_field_value_and_what_is_allowed(data, field, words):
    with pytest.raises(SweepSpecError, match=rf"^spec.toml: {field}: .*{words}") as err:
        models_sweep_from_dict({"kind": "models", **data}, source="spec.toml", quick=True)
    assert err.value.field == field


SMALL = dict(face_size=48, width=180, height=48)
TINY = ModelsSweep(
    models=("perfect_memory", "fourier"),
    resolutions=(8,),
    starts=2,
    frames=8,
    corridor_frames=6,
    max_steps=60,
    source="test",
)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """The study's inputs at a small camera: the lab's nodes of lab_corridor, and a folder for the rest."""
    import worlds
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    folder = tmp_path_factory.mktemp("models")
    path = folder / "lab.h5"
    survey(worlds.load_world("lab_corridor"), path, regions=["lab"], camera=PanoramaCamera(**SMALL), progress=False)
    return path, folder


def _files(folder):
    return {name: (folder / name).read_bytes() for name in ("results.csv", "results.parquet", "summary.json")}


@pytest.mark.render
@pytest.mark.slow
def test_a_models_cell_resumes_and_the_table_is_the_same_serial_or_on_a_local_cluster(tmp_path, inputs):
    pytest.importorskip("mujoco")
    from sim.render import RenderOptions
    from sim.render.camera import PanoramaCamera
    from sim.sweep.models_engine import run_models_sweep

    survey_file, folder = inputs
    render = RenderOptions(camera=PanoramaCamera(**SMALL))
    options = dict(survey_file=survey_file, inputs_dir=folder, render=render, progress=False, log=lambda _: None)
    serial = run_models_sweep(TINY, tmp_path / "serial", scheduler="serial", **options)
    assert serial["cells"] == serial["computed"] == len(serial["rows"]) == 2
    assert [r["model"] for r in serial["rows"]] == ["perfect_memory", "fourier"]
    assert all(r["fig7_starts"] == 2 and r["memory_views"] > 0 for r in serial["rows"])
    assert {"learn_s", "query_views_per_s"} <= set(serial["rows"][0])  # beside the table, not in it
    table = _files(tmp_path / "serial")
    assert b"learn_s" not in table["results.csv"]
    next(iter(sorted((tmp_path / "serial" / "cells").glob("*.json")))).unlink()
    again = run_models_sweep(TINY, tmp_path / "serial", scheduler="serial", **options)
    assert again["computed"] == 1 and _files(tmp_path / "serial") == table
    on_dask = run_models_sweep(TINY, tmp_path / "dask", scheduler=None, workers=2, **options)
    assert on_dask["computed"] == 2 and _files(tmp_path / "dask") == table


@pytest.mark.render
@pytest.mark.slow
def test_experiment_models_reads_the_sweeps_own_table(tmp_path, inputs):
    pytest.importorskip("mujoco")
    from sim.experiments import run_experiment
    from sim.render import RenderOptions
    from sim.render.camera import PanoramaCamera
    from sim.sweep.models_engine import run_models_sweep

    survey_file, folder = inputs
    render = RenderOptions(camera=PanoramaCamera(**SMALL))
    sweep_dir = folder / "sweep-models-study"
    study = ModelsSweep(**{**TINY.settings(), "source": "experiment models"})
    done = run_models_sweep(
        study, sweep_dir, scheduler="serial", survey_file=survey_file, inputs_dir=folder, render=render, progress=False
    )
    options = {k: v for k, v in TINY.settings().items() if k not in ("interval_deg", "divisor")}
    record = run_experiment("models", survey_file, tmp_path, cache=folder, render=render, **options)
    assert record["cells"]["computed"] == 0 and record["starts"] == 2
    for row in done["rows"]:
        assert record["models"][row["model"]][8]["fig7_successes"] == row["fig7_successes"]
        assert record["models"][row["model"]][8]["learn_s"] == row["learn_s"]  # the cell's own timing
    header = (tmp_path / "results.csv").read_text().splitlines()[0]
    assert header.startswith("model,resolution,memory_views,memory_bytes,learn_s,query_views_per_s,fig7_successes")
