"""Sphinx configuration of scenefam's documentation: MyST pages, the API reference from the
core's numpydoc docstrings, the PyData theme (as NumPy, SciPy and scikit-image use)."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

project = "scenefam"
author = "the scenefam developers"
copyright = "2026, the scenefam developers"
extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "figures/README.md"]
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]
autosummary_generate = True
autodoc_typehints = "none"  # the numpydoc sections carry the types
numpydoc_show_class_members = False
# Every public function of the core says what it takes and what it gives: a build with a
# missing Parameters or Returns section fails (the tests build with warnings as errors).
numpydoc_validation_checks = {"PR01", "PR02", "RT01"}
html_theme = "pydata_sphinx_theme"
html_title = "scenefam"
html_static_path: list[str] = []
