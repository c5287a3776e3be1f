"""One meaning per name: the survey file, SAD kernels, renderers and GL platforms under their own
names; the old names kept one release, each warning and giving the new object; thin command
handlers and small modules."""

import ast
import subprocess
from pathlib import Path

import numpy as np
import pytest

import scenefam
from sim.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
SHIMS = {
    "sim/io/landscape_file.py",
    "scenefam/backends.py",
    "sim/render/mujoco_backend.py",
    "sim/render/pyrender_backend.py",
}
MAX_HANDLER_LINES = 60
MAX_SIM_MODULE_LINES = 400


@pytest.mark.parametrize(
    ("module", "old", "new_module", "new"),
    [
        ("sim.io.landscape_file", "open_landscape", "sim.io.survey_file", "open_survey_file"),
        ("sim.io.landscape_file", "Landscape", "sim.io.survey_file", "SurveyFile"),
        ("sim.io.landscape_file", "LandscapeError", "sim.io.survey_file", "SurveyFileError"),
        ("scenefam.backends", "resolve_backend", "scenefam.kernels", "resolve_kernel"),
        ("scenefam.backends", "BACKENDS", "scenefam.kernels", "KERNELS"),
        ("scenefam", "available_backends", "scenefam", "available_kernels"),
        ("sim.render.mujoco_backend", "MujocoRenderer", "sim.render.mujoco_renderer", "MujocoRenderer"),
        ("sim.render.gl", "GL_BACKENDS", "sim.render.gl", "GL_PLATFORMS"),
    ],
)
def test_an_old_name_warns_with_the_new_one_and_gives_the_same_object(module, old, new_module, new):
    import importlib

    with pytest.warns(DeprecationWarning, match=rf"{module}\.{old} is deprecated; use {new_module}\.{new}"):
        got = getattr(importlib.import_module(module), old)
    assert got is getattr(importlib.import_module(new_module), new)
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        importlib.import_module(module).no_such_name  # noqa: B018


def test_the_old_kernel_variable_is_read_with_a_warning(monkeypatch):
    monkeypatch.delenv("SCENEFAM_SAD_KERNEL", raising=False)
    monkeypatch.setenv("SCENEFAM_SAD_BACKEND", "numpy")
    with pytest.warns(DeprecationWarning, match=r"\$SCENEFAM_SAD_BACKEND is deprecated; set \$SCENEFAM_SAD_KERNEL"):
        assert scenefam.resolve_kernel() == "numpy"
    monkeypatch.setenv("SCENEFAM_SAD_BACKEND", "gpu")
    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match="SCENEFAM_SAD_BACKEND='gpu' is not a SAD"):
        scenefam.resolve_kernel()
    monkeypatch.setenv("SCENEFAM_SAD_KERNEL", "numpy")  # the new name wins, without a warning
    assert scenefam.resolve_kernel() == "numpy"


def test_old_commands_and_flags_still_work_and_say_the_new_name(tmp_path, capsys):
    from sim.io.survey_file import COLUMNS, write_survey_file

    path = tmp_path / "s.h5"
    write_survey_file(path, np.zeros((2, 4, 8), np.uint8), {c: np.ones(2) for c in COLUMNS}, kind="survey", metadata={})
    assert main(["survey-file", "info", str(path)]) == 0
    new = capsys.readouterr()
    assert main(["landscape", "info", str(path)]) == 0
    old = capsys.readouterr()
    assert old.out == new.out and "2 panoramas" in new.out and new.err == ""
    assert "'scenefam landscape' is deprecated; use 'scenefam survey-file'" in old.err
    assert main(["backends"]) == 0
    old = capsys.readouterr()
    assert main(["kernels"]) == 0
    assert capsys.readouterr().out == old.out and "use 'scenefam kernels'" in old.err
    args = build_parser().parse_args(["reproduce", "-o", "out", "--landscape", "f.h5"])
    assert args.survey_file == "f.h5" and "--landscape is deprecated; use --survey-file" in capsys.readouterr().err
    assert build_parser().parse_args(["reproduce", "-o", "out", "--survey-file", "g.h5"]).survey_file == "g.h5"


def test_turned_views_reimaged_equal_each_turned_panorama_imaged_afresh(rng):
    pano = (rng.random((32, 128)) * 255).astype(np.uint8)
    angles = [0.0, 17.0, 90.0, 211.5]
    for geometry in ("polar", "cylindrical"):
        config = scenefam.SensorConfig(resolution=8, levels=10, geometry=geometry, polar_size=48)
        naive = np.stack([scenefam.view_from_panorama(pano, config, turn_deg=a) for a in angles])
        np.testing.assert_array_equal(scenefam.turned_views(pano, config, angles, reimage=True), naive)
        with pytest.warns(DeprecationWarning, match=r"use scenefam\.turned_views\(\.\.\., reimage=True\)"):
            np.testing.assert_array_equal(scenefam.sensor_rotations(pano, config, angles), naive)
    assert "sensor_rotations" not in scenefam.__all__


def test_no_old_name_is_used_outside_its_shim():
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    # the shims, the history, the page that lists the old names, and the tests of the old names
    skip = SHIMS | {
        "CHANGELOG.md",
        "docs/conventions.md",
        "tests/test_names.py",
        "sim/render/gl.py",
        "tests/test_layers.py",
    }
    found = []
    for name in tracked:
        if name in skip or not name.endswith((".py", ".md", ".toml", ".sh", ".yml", ".txt")):
            continue
        text = (ROOT / name).read_text(errors="replace")
        found += [
            f"{name}: {old}"
            for old in ("landscape_file", "GL_BACKENDS", "scenefam/backends.py", "scenefam.backends", "_backend.py")
            if old in text
        ]
    assert not found, "\n".join(found)


def test_every_command_handler_is_thin_and_every_sim_module_small():
    long = []
    for path in sorted((ROOT / "sim" / "cli").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and node.name.startswith("_cmd_"):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_HANDLER_LINES:
                    long.append(f"{path.name}:{node.name} is {lines} lines")
    for path in sorted((ROOT / "sim").rglob("*.py")):
        lines = len(path.read_text().splitlines())
        if lines > MAX_SIM_MODULE_LINES:
            long.append(f"{path.relative_to(ROOT)} is {lines} lines")
    assert not long, "\n".join(long)


def test_the_guis_settings_are_refused_by_the_configs_own_checks():
    from sim.gui.session import GuiError, GuiSettings

    for settings, config in (
        (GuiSettings(resolution=1), lambda: scenefam.SensorConfig(resolution=1)),
        (GuiSettings(levels=300), lambda: scenefam.SensorConfig(levels=300)),
        (GuiSettings(interval=7), lambda: scenefam.TrackerConfig(interval_deg=7.0)),
        (GuiSettings(divisor=1.0), lambda: scenefam.TrackerConfig(divisor=1.0)),
    ):
        with pytest.raises(ValueError) as own:
            config()
        with pytest.raises(GuiError) as shown:
            settings.checked()
        assert str(own.value) in str(shown.value)
    with pytest.raises(GuiError, match=r"considered views: views=4 must be 3 or 5"):
        GuiSettings(views=4).checked()
    assert GuiSettings().checked().tracker() == scenefam.TrackerConfig(
        sensor=scenefam.SensorConfig(resolution=20, levels=10), interval_deg=2.0
    )
