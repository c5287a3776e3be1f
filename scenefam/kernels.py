"""Selection of the SAD kernel, in one place.

An explicit choice (argument or ``SCENEFAM_SAD_KERNEL``) that this machine cannot run fails
with the reason and the valid names; the automatic choice logs what it picked.
"""

from __future__ import annotations

import difflib
import functools
import logging
import os
import warnings
from collections.abc import Callable

import numpy as np

logger = logging.getLogger(__name__)

#: Every kernel name, fastest first. ``numpy`` is the naive int32 reference formulation.
KERNELS = ("avx512", "avx2", "opencv", "numpy")
_ENV = "SCENEFAM_SAD_KERNEL"
_OLD_ENV = "SCENEFAM_SAD_BACKEND"  # its name in 0.1: read one release more, with a warning
# Bytes of the streamed operand kept resident per block: well inside a 1-2 MiB L2.
_BLOCK_BYTES = 512 * 1024


@functools.cache
def cpu_features() -> frozenset[str]:
    """The host CPU's feature names as LLVM reports them (empty if llvmlite is missing)."""
    try:
        from llvmlite import binding
    except ImportError:
        return frozenset()
    return frozenset(name for name, on in binding.get_host_cpu_features().items() if on)


def _unavailable_reason(name: str) -> str | None:
    """Why kernel ``name`` cannot run here, or None if it can."""
    if name in ("avx512", "avx2"):
        feature = "avx512bw" if name == "avx512" else "avx2"
        if feature not in cpu_features():
            return f"this CPU lacks the {feature} instruction set"
        try:
            import numba  # noqa: F401
        except ImportError:
            return "numba is not installed"
    return None


def available_kernels() -> tuple[str, ...]:
    """The kernels this machine can run, fastest first.

    Returns
    -------
    tuple of str
        The SAD kernels this machine can run, fastest first.

    Examples
    --------
    >>> from scenefam import available_kernels
    >>> 'numpy' in available_kernels()
    True
    """
    return tuple(name for name in KERNELS if _unavailable_reason(name) is None)


def resolve_kernel(kernel: str | None = None) -> str:
    """The kernel to use: ``kernel`` if given, else ``$SCENEFAM_SAD_KERNEL``, else auto.

    Raises ValueError for an unknown name or one this machine cannot run.

    Parameters
    ----------
    kernel : str or None
        A SAD kernel of ``scenefam.kernels`` (None: ``$SCENEFAM_SAD_KERNEL``, else the fastest this machine runs).

    Returns
    -------
    str
        The kernel's name.

    Examples
    --------
    >>> from scenefam import resolve_kernel
    >>> resolve_kernel('numpy')
    'numpy'
    """
    env = _ENV
    if kernel is None and _ENV not in os.environ and _OLD_ENV in os.environ:
        warnings.warn(f"${_OLD_ENV} is deprecated; set ${_ENV}", DeprecationWarning, stacklevel=2)
        env = _OLD_ENV
    requested = kernel if kernel is not None else os.environ.get(env, "auto")
    if requested == "auto":
        return _auto_kernel()
    if requested not in KERNELS:
        source = "kernel" if kernel is not None else env
        close = difflib.get_close_matches(requested, ("auto", *KERNELS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"{source}={requested!r} is not a SAD kernel; valid names: auto, {', '.join(KERNELS)}{hint}")
    reason = _unavailable_reason(requested)
    if reason is not None:
        raise ValueError(
            f"SAD kernel {requested!r} cannot run here: {reason}; available: {', '.join(available_kernels())}"
        )
    return requested


@functools.cache
def _auto_kernel() -> str:
    chosen = available_kernels()[0]
    logger.info("SAD kernel: auto picked %r (available: %s)", chosen, ", ".join(available_kernels()))
    return chosen


@functools.cache
def _psadbw_kernel(name: str) -> Callable[..., None]:
    from scenefam._psadbw import make_sad_kernel

    # AVX-512 has 32 vector registers, room for a 4 x 4 accumulator tile; AVX2's 16 fit 2 x 4.
    return make_sad_kernel(64, 4) if name == "avx512" else make_sad_kernel(32, 2)


def run_sad(a: np.ndarray, b: np.ndarray, *, symmetric: bool, kernel: str) -> np.ndarray:
    """SAD of every row of ``a`` against every row of ``b``: (m, n) int32.

    ``a`` and ``b`` are C-contiguous 2-D uint8 arrays of equal width; ``symmetric`` promises
    that ``b`` is ``a``. Inputs are trusted: the public functions in ``scenefam.sad`` check them.
    """
    m, n, width = a.shape[0], b.shape[0], a.shape[1]
    out = np.empty((m, n), dtype=np.int32)
    if m == 0 or n == 0:
        return out
    if kernel in ("avx512", "avx2"):
        import numba

        lane = 64 if kernel == "avx512" else 32
        if width < lane:
            # Rows shorter than one register: zero-pad both sides (zeros add nothing to SAD).
            a = np.pad(a, ((0, 0), (0, lane - width)))
            b = a if symmetric else np.pad(b, ((0, 0), (0, lane - width)))
            width = lane
        block_rows = max(4, (_BLOCK_BYTES // width) // 4 * 4)
        _psadbw_kernel(kernel)(a, b, out, block_rows, symmetric, numba.get_num_threads())
    elif kernel == "opencv":
        _opencv_sad(a, b, out)
    else:
        _numpy_sad(a, b, out)
    return out


def _opencv_sad(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    import cv2

    # batchDistance's full-matrix mode (K=0) asserts from Python; asking for all K nearest
    # of a block returns every distance, sorted, with the indices to scatter them back.
    block = 1024
    for j in range(0, b.shape[0], block):
        part = b[j : j + block]
        dist, idx = cv2.batchDistance(a, part, cv2.CV_32S, normType=cv2.NORM_L1, K=part.shape[0])
        np.put_along_axis(out[:, j : j + part.shape[0]], np.asarray(idx, np.intp), dist, axis=1)


def _numpy_sad(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    # One row of a against a cache-sized block of b: the int32 temporary stays near 1 MiB,
    # which runs this plain broadcast about 3x faster than one large temporary.
    cols = max(1, (1 << 18) // max(1, a.shape[1]))
    for j in range(0, b.shape[0], cols):
        block = b[j : j + cols].astype(np.int32)
        for i in range(a.shape[0]):
            out[i, j : j + cols] = np.abs(a[i].astype(np.int32) - block).sum(axis=1)
