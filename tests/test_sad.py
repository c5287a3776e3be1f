"""Every SAD kernel equals the naive int32 formulation exactly, on every kernel this CPU runs."""

import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import naive_sad
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import scenefam
from scenefam import kernels

KERNELS = scenefam.available_kernels()
# Widths around the 32- and 64-byte register widths exercise the masked final chunk.
EDGE_SHAPES = [(1, 1), (3, 5), (4, 8), (8, 8), (5, 13), (8, 16), (7, 19), (10, 10), (16, 16), (11, 23)]


def stacks(max_views=11):
    shape = st.sampled_from(EDGE_SHAPES)
    return shape.flatmap(
        lambda hw: st.tuples(
            hnp.arrays(np.uint8, st.tuples(st.integers(0, max_views), st.just(hw[0]), st.just(hw[1]))),
            hnp.arrays(np.uint8, st.tuples(st.integers(0, max_views), st.just(hw[0]), st.just(hw[1]))),
        )
    )


@pytest.mark.parametrize("kernel", KERNELS)
@settings(max_examples=60, deadline=None)
@given(pair=stacks())
def test_sad_matrix_equals_naive(kernel, pair):
    a, b = pair
    got = scenefam.sad_matrix(a, b, kernel=kernel)
    assert got.dtype == np.int32 and got.shape == (len(a), len(b))
    np.testing.assert_array_equal(got, naive_sad(a, b))


@pytest.mark.parametrize("kernel", KERNELS)
@settings(max_examples=40, deadline=None)
@given(pair=stacks(max_views=13))
def test_all_pairs_equals_naive_and_is_symmetric(kernel, pair):
    views = pair[0]
    got = scenefam.sad_all_pairs(views, kernel=kernel)
    np.testing.assert_array_equal(got, naive_sad(views, views))
    np.testing.assert_array_equal(got, got.T)
    assert not np.diagonal(got).any()


@pytest.mark.parametrize("kernel", KERNELS)
def test_large_views_with_blocking_and_tails(kernel, rng):
    # 37 x 41 = 1517 bytes per view: 23 full 64-byte chunks plus a 45-byte tail; 130 views
    # span several blocks of the streamed operand.
    a = rng.integers(0, 256, (9, 37, 41), dtype=np.uint8)
    b = rng.integers(0, 256, (130, 37, 41), dtype=np.uint8)
    np.testing.assert_array_equal(scenefam.sad_matrix(a, b, kernel=kernel), naive_sad(a, b))
    np.testing.assert_array_equal(scenefam.sad_all_pairs(b, kernel=kernel), naive_sad(b, b))


def test_blocked_kernel_with_many_blocks(rng, monkeypatch):
    # A tiny block size forces the whole-block task split (many blocks per thread).
    monkeypatch.setattr(kernels, "_BLOCK_BYTES", 256)
    for name in {"avx512", "avx2"} & set(KERNELS):
        a = rng.integers(0, 256, (6, 8, 9), dtype=np.uint8)
        b = rng.integers(0, 256, (75, 8, 9), dtype=np.uint8)
        np.testing.assert_array_equal(scenefam.sad_matrix(a, b, kernel=name), naive_sad(a, b))
        np.testing.assert_array_equal(scenefam.sad_all_pairs(b, kernel=name), naive_sad(b, b))


@pytest.mark.parametrize("kernel", KERNELS)
def test_extreme_values(kernel):
    a = np.zeros((3, 50, 50), np.uint8)
    b = np.full((2, 50, 50), 255, np.uint8)
    np.testing.assert_array_equal(scenefam.sad_matrix(a, b, kernel=kernel), np.full((3, 2), 255 * 2500))


def test_sad_of_a_view_with_itself_is_zero(rng):
    v = rng.integers(0, 10, (100, 100), dtype=np.uint8)
    assert scenefam.sad(v, v) == 0
    assert scenefam.sad_one_to_many(v, v[None])[0] == 0


def test_one_to_many_and_pair(rng):
    v = rng.integers(0, 10, (12, 12), dtype=np.uint8)
    stack = rng.integers(0, 10, (7, 12, 12), dtype=np.uint8)
    got = scenefam.sad_one_to_many(v, stack)
    np.testing.assert_array_equal(got, naive_sad(v[None], stack)[0])
    assert scenefam.sad(v, stack[3]) == got[3]


def test_min_sad_values_indices_and_ties(rng):
    mem = rng.integers(0, 10, (6, 9, 9), dtype=np.uint8)
    mem[4] = mem[1]  # a tie: the lower index wins
    views = np.stack([mem[1], mem[5], rng.integers(0, 10, (9, 9), dtype=np.uint8)])
    values, indices = scenefam.min_sad(views, mem)
    ref = naive_sad(views, mem)
    np.testing.assert_array_equal(values, ref.min(axis=1))
    assert indices[0] == 1 and indices[1] == 5 and values[0] == 0
    np.testing.assert_array_equal(indices, ref.argmin(axis=1))


@pytest.mark.parametrize(
    "call, exc, words",
    [
        (
            lambda: scenefam.sad_matrix(np.zeros((2, 4, 4), np.int32), np.zeros((2, 4, 4), np.uint8)),
            TypeError,
            "views_a must have dtype uint8",
        ),
        (
            lambda: scenefam.sad_matrix(np.zeros((2, 4, 4), np.uint8), np.zeros((2, 4, 5), np.uint8)),
            ValueError,
            "views_a views are (4, 4) but views_b views are (4, 5)",
        ),
        (
            lambda: scenefam.sad_matrix(np.zeros((4, 4), np.uint8), np.zeros((2, 4, 4), np.uint8)),
            ValueError,
            "views_a must be a stack of views",
        ),
        (
            lambda: scenefam.sad_one_to_many(np.zeros((2, 4, 4), np.uint8), np.zeros((2, 4, 4), np.uint8)),
            ValueError,
            "view must be one view",
        ),
        (
            lambda: scenefam.min_sad(np.zeros((2, 4, 4), np.uint8), np.zeros((0, 4, 4), np.uint8)),
            ValueError,
            "memory must hold at least one view",
        ),
        (lambda: scenefam.sad_all_pairs(np.zeros((1, 3000, 3000), np.uint8)), ValueError, "keep SAD within int32"),
    ],
)
def test_bad_inputs_name_the_parameter(call, exc, words):
    with pytest.raises(exc, match=None) as info:
        call()
    assert words in str(info.value)


def test_explicit_kernel_errors_name_the_valid_choices(monkeypatch):
    with pytest.raises(ValueError, match=r"kernel='gpu' is not a SAD kernel; valid names: auto, avx512"):
        scenefam.resolve_kernel("gpu")
    monkeypatch.setenv("SCENEFAM_SAD_KERNEL", "fast")
    with pytest.raises(ValueError, match="SCENEFAM_SAD_KERNEL='fast' is not a SAD kernel"):
        scenefam.resolve_kernel()
    monkeypatch.setattr(kernels, "cpu_features", lambda: frozenset())
    with pytest.raises(ValueError, match="'avx512' cannot run here: this CPU lacks the avx512bw"):
        scenefam.resolve_kernel("avx512")


def test_auto_choice_without_simd_is_portable(monkeypatch, caplog):
    monkeypatch.setattr(kernels, "cpu_features", lambda: frozenset())
    kernels._auto_kernel.cache_clear()
    try:
        with caplog.at_level("INFO", logger="scenefam.kernels"):
            assert scenefam.resolve_kernel("auto") == "opencv"
        assert "auto picked 'opencv'" in caplog.text
    finally:
        kernels._auto_kernel.cache_clear()


def test_auto_prefers_the_widest_instruction_set_available():
    feats = kernels.cpu_features()
    expected = "avx512" if "avx512bw" in feats else "avx2" if "avx2" in feats else "opencv"
    assert kernels.available_kernels()[0] == expected


@pytest.mark.parametrize("kernel", [b for b in ("avx512", "avx2") if b in kernels.available_kernels()])
def test_psadbw_kernel_is_loaded_from_numba_cache_by_a_second_process(kernel, tmp_path):
    # The kernel's compile is most of a `scenefam track` start-up; numba must find it on disk.
    script = (
        "import numpy as np, scenefam; from scenefam import kernels\n"
        "a = np.arange(3 * 8 * 9, dtype=np.uint8).reshape(3, 8, 9)\n"
        f"scenefam.sad_matrix(a, a[::-1].copy(), kernel={kernel!r})\n"
        f"print(sum(kernels._psadbw_kernel({kernel!r}).stats.cache_hits.values()))\n"
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    hits = [
        subprocess.run(
            [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
        ).stdout.split()[-1]
        for _ in range(2)
    ]
    assert hits == ["0", "1"]


def test_an_unknown_kernel_name_gets_the_nearest_one():
    with pytest.raises(ValueError, match="did you mean 'avx512'"):
        kernels.resolve_kernel("avx52")
