"""Shared test helpers: the naive int32 SAD that every kernel must equal exactly, and the one
GL platform of the test process (chosen before anything imports mujoco; without one, only the
tests marked ``render`` fail, and the fast tier runs)."""

import os
import signal
import subprocess
from pathlib import Path

import numpy as np
import pytest

from sim.render.gl import configure_gl

try:
    GL_PROBLEM = None
    configure_gl(os.environ.get("SCENEFAM_TEST_GL", "auto"))
except ValueError as exc:  # no GL libraries: the fast tier (the core, worlds, specs) still runs
    GL_PROBLEM = str(exc)


# BoB robotics' ant-world data (third-party, GPL-2.0) lies beside the repository for developers and
# CI; it is read from there, never copied. The built-in antworld finds it through this variable.
ANTWORLD_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "antworld"
if not os.environ.get("SCENEFAM_ANTWORLD") and ANTWORLD_DATA.is_dir():
    os.environ["SCENEFAM_ANTWORLD"] = str(ANTWORLD_DATA)


def pytest_runtest_setup(item):
    if GL_PROBLEM and item.get_closest_marker("render"):
        pytest.fail(f"this test renders and no GL platform works here: {GL_PROBLEM}", pytrace=False)


def naive_sad(a, b):
    """SAD of every view of a (m, ...) against every view of b (n, ...), by int32 broadcasting."""
    a, b = np.asarray(a), np.asarray(b)
    a2 = a.reshape(len(a), int(np.prod(a.shape[1:]))).astype(np.int32)
    b2 = b.reshape(len(b), int(np.prod(b.shape[1:]))).astype(np.int32)
    return np.abs(a2[:, None, :] - b2[None, :, :]).sum(axis=2)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def small_disk(tmp_path):
    """A 1 MiB tmpfs (needs root and the right to mount)."""
    mount = tmp_path / "small"
    mount.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mount)], capture_output=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
    yield mount
    subprocess.run(["umount", str(mount)], check=True)


@pytest.fixture
def no_hang():
    """Fail, instead of hanging, a test whose input blocks (a FIFO opened for reading)."""

    def alarm(*_):
        raise TimeoutError("blocked reading an input")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(20)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)
