"""The tree passes ruff with the rules configured in pyproject.toml."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest


def test_ruff_finds_nothing():
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    if ruff is None:
        pytest.fail("ruff is missing: scripts/setup.sh dev installs it")
    done = subprocess.run([ruff, "check", "--no-cache", "."], cwd=Path(__file__).parents[1], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stdout + done.stderr
