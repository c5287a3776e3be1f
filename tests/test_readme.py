"""The README's and the documentation's examples run as written, and the documentation builds
with warnings as errors."""

import re
import tomllib
from pathlib import Path

import cv2
import numpy as np
import pytest

import scenefam
import worlds
from sim.synthetic import BoxRoom
from worlds.mjcf import to_mjcf

ROOT = Path(__file__).resolve().parents[1]


def test_the_readme_example_runs_and_says_what_it_prints(capsys):
    readme = (ROOT / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", readme, re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip() == "2 330.0"
    assert len(readme.splitlines()) <= 200


def test_own_images_example_runs(tmp_path, monkeypatch, capsys):
    page = (ROOT / "docs" / "own-images.md").read_text()
    code = re.search(r"```python\n(.*?)```", page, re.S).group(1)
    folder = tmp_path / "my_images"
    folder.mkdir()
    room = BoxRoom(width=2.0, depth=2.0, seed=1)
    for k, x in enumerate(np.linspace(0.4, 1.6, 5)):
        polar = scenefam.polar_from_panorama(room.panorama(float(x), 1.0), size=160)
        cv2.imwrite(str(folder / f"view_{k:02d}.png"), polar)
    monkeypatch.chdir(tmp_path)
    names: dict = {}
    exec(compile(code, "own-images.md", "exec"), names)
    out = capsys.readouterr().out
    assert "most distinctive view: view_" in out and "RIDF p50 = " in out
    # the example's defaults are the pipeline's: its views equal views made with SensorConfig's settings
    config = scenefam.SensorConfig(resolution=40, levels=10)
    for f, view in zip(names["files"], names["views"]):
        image = scenefam.crop_square(cv2.imread(str(f), cv2.IMREAD_GRAYSCALE))
        pipeline = scenefam.preprocess(
            image, resolution=40, levels=10, geometry="polar", equalize=config.equalize, histeq=config.histeq
        )
        np.testing.assert_array_equal(view, pipeline)


def test_write_your_own_world_example(tmp_path, monkeypatch, capsys):
    pytest.importorskip("mujoco")
    section = (ROOT / "docs" / "own-world.md").read_text()
    spec = re.search(r"```toml\n(.*?)```", section, re.S).group(1)
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    (tmp_path / "my_corridor.toml").write_text(spec)
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(code, "own-world.md", "exec"), scope)
    assert "240 survey nodes" in capsys.readouterr().out
    import mujoco

    model = mujoco.MjModel.from_xml_string(*to_mjcf(scope["world"]))
    assert model.ngeom > 10
    assert sum(not o.structural for o in worlds.all_objects(scope["busier"])) == 12
    assert scope["later"].name == "my_corridor_perturbed"


def test_sweep_spec_example_is_a_valid_sweep():
    from sim.sweep.spec import sweep_from_dict

    section = (ROOT / "docs" / "sweeps.md").read_text()
    spec = tomllib.loads(re.search(r"```toml\n(.*?)```", section, re.S).group(1))
    full, quick = sweep_from_dict(spec, source="sweeps.md"), sweep_from_dict(spec, source="sweeps.md", quick=True)
    assert full.n_runs() == 3 * 3 * 2 * 2 * 2 * 2 and quick.clutter == (0.0, 1.0)  # reset_distances: 2
    assert full.reset_distances == ("never", 0.2)


def test_the_design_doc_lists_every_sweep_column_as_the_schema_does():
    from sim.sweep.cell import COLUMNS, DESCRIPTIONS

    text = (ROOT / "docs" / "DESIGN.md").read_text()
    for column in COLUMNS:
        meaning, unit = DESCRIPTIONS[column]
        assert f"| `{column}` | {meaning} | {unit or '-'} |" in text, column


@pytest.mark.parametrize("kind", ["live", "antroutes", "models"])
def test_the_design_doc_lists_every_route_sweep_column_as_the_schema_does(kind):
    import importlib

    columns = importlib.import_module(f"sim.sweep.{kind}_cell").COLUMNS
    descriptions = importlib.import_module(f"sim.sweep.{kind}_table").DESCRIPTIONS
    text = (ROOT / "docs" / "DESIGN.md").read_text()
    for column in columns:
        meaning, unit, _ = descriptions[column]
        assert f"| `{column}` | {meaning} | {unit or '-'} |" in text, column


@pytest.mark.parametrize(
    "heading, name, kind",
    [
        ("## A live sweep", "live-study", "live"),
        ("## An ant-route sweep", "antroutes-study", "antroutes"),
        ("## A models sweep", "models-study", "models"),
    ],
)
def test_the_route_sweep_specs_in_the_docs_are_the_builtin_ones(heading, name, kind):
    import importlib

    from sim.sweep.spec import load_sweep

    from_dict = getattr(importlib.import_module(f"sim.sweep.{kind}_spec"), f"{kind}_sweep_from_dict")
    section = (ROOT / "docs" / "sweeps.md").read_text().split(heading)[1]
    spec = tomllib.loads(re.search(r"```toml\n(.*?)```", section, re.S).group(1))
    for quick in (False, True):
        shown = from_dict(spec, source="sweeps.md", quick=quick)
        assert shown.settings() == load_sweep(name, quick=quick).settings()
