"""The built-in worlds as test parameters: the ant world's is skipped, saying why, where BoB's
data it reads is not here (tests/conftest.py points SCENEFAM_ANTWORLD at it when it is)."""

import os
from pathlib import Path

import pytest

import worlds


def builtin_params() -> list:
    data = Path(os.environ.get("SCENEFAM_ANTWORLD", "")) / "world5000_gray.bin"
    absent = pytest.mark.skip(reason="BoB's ant-world data is not here (set SCENEFAM_ANTWORLD to its folder)")
    return [
        pytest.param(name, marks=absent) if name == "antworld" and not data.is_file() else name
        for name in worlds.builtin_names()
    ]
