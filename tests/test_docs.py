"""The documentation site: every public function and class of the core documents its
parameters and what it returns (numpydoc), and the site builds with warnings as errors."""

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import scenefam

ROOT = Path(__file__).resolve().parents[1]


def _public():
    for name in scenefam.__all__:
        obj = getattr(scenefam, name)
        if inspect.isfunction(obj) or (inspect.isclass(obj) and not issubclass(obj, BaseException)):
            yield name, obj


def test_every_public_function_has_parameters_and_returns_sections():
    numpydoc = pytest.importorskip("numpydoc.docscrape")
    missing = []
    for name, obj in _public():
        if inspect.isclass(obj):
            doc = numpydoc.ClassDoc(obj, config={"show_class_members": False})
            if inspect.signature(obj).parameters and not doc["Parameters"]:
                missing.append(f"{name}: Parameters")
            continue
        doc = numpydoc.FunctionDoc(obj)
        if inspect.signature(obj).parameters and not doc["Parameters"]:
            missing.append(f"{name}: Parameters")
        if not doc["Returns"]:
            missing.append(f"{name}: Returns")
    assert not missing


def test_every_public_function_and_class_has_examples():
    """Each has a numpydoc Examples section (run by test_every_example_in_the_core_runs)."""
    numpydoc = pytest.importorskip("numpydoc.docscrape")
    missing = []
    for name, obj in _public():
        doc = numpydoc.ClassDoc(obj, config={"show_class_members": False}) if inspect.isclass(obj) else None
        doc = doc or numpydoc.FunctionDoc(obj)
        if not doc["Examples"]:
            missing.append(name)
    assert missing == []


def test_the_api_page_lists_every_public_function_and_class():
    page = (ROOT / "docs" / "api.md").read_text()
    assert [name for name, _ in _public() if f"   {name}\n" not in page] == []


@pytest.mark.slow
def test_the_documentation_builds_with_warnings_as_errors(tmp_path):
    pytest.importorskip("sphinx")
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-W",
            "--keep-going",
            "-q",
            "-b",
            "html",
            "-d",
            str(tmp_path / "doctrees"),
            str(ROOT / "docs"),
            str(tmp_path / "html"),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-4000:]
    html = tmp_path / "html"
    for page in ("index", "getting-started", "api", "paper", "gallery", "own-images", "sweeps", "DESIGN"):
        assert (html / f"{page}.html").is_file(), page
    assert (html / "generated" / "scenefam.rotation_search.html").is_file()
    assert "Parameters" in (html / "generated" / "scenefam.preprocess.html").read_text()


def test_the_adding_a_model_page_runs_as_it_says(capsys):
    """The page's example is run as written, and prints what the page says it prints."""
    import re

    page = (ROOT / "docs" / "adding-a-model.md").read_text()
    (code,) = re.findall(r"```python\n(.*?)```", page, flags=re.S)
    exec(compile(code, "adding-a-model.md", "exec"), {"__name__": "adding_a_model"})
    assert capsys.readouterr().out.split("\n")[:2] == ["[0. 0.]", "[0.] [-1]"]


def test_every_example_in_the_core_runs():
    """The numpydoc Examples of the core, run as doctests (module by module, models included)."""
    import doctest
    import importlib

    failed, attempted = 0, 0
    for path in sorted((ROOT / "scenefam").rglob("*.py")):
        name = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        result = doctest.testmod(importlib.import_module(name), optionflags=doctest.NORMALIZE_WHITESPACE)
        failed, attempted = failed + result.failed, attempted + result.attempted
    assert failed == 0 and attempted > 50
