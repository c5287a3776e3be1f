"""Input checks shared by the core: each error names the parameter, the value and what is allowed."""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

# SAD totals are int32: a view may hold at most this many pixels at 255 levels apart.
MAX_VIEW_PIXELS = (2**31 - 1) // 255


def view(name: str, value: Any) -> np.ndarray:
    """A single view: a 2-D uint8 array."""
    arr = np.asarray(value)
    if arr.ndim != 2:
        raise ValueError(f"{name} must be one view, a 2-D array (height, width); got shape {arr.shape}")
    return _uint8(name, arr)


def views(name: str, value: Any) -> np.ndarray:
    """A stack of views: a 3-D uint8 array (n, height, width)."""
    arr = np.asarray(value)
    if arr.ndim != 3:
        raise ValueError(f"{name} must be a stack of views, a 3-D array (n, height, width); got shape {arr.shape}")
    return _uint8(name, arr)


def _uint8(name: str, arr: np.ndarray) -> np.ndarray:
    if arr.dtype != np.uint8:
        raise TypeError(f"{name} must have dtype uint8 (quantised views); got {arr.dtype}")
    pixels = arr.shape[-1] * arr.shape[-2]
    if pixels > MAX_VIEW_PIXELS:
        raise ValueError(f"{name} views have {pixels} pixels; at most {MAX_VIEW_PIXELS} keep SAD within int32")
    return arr


def same_view_shape(name_a: str, a: np.ndarray, name_b: str, b: np.ndarray) -> None:
    if a.shape[-2:] != b.shape[-2:]:
        raise ValueError(f"{name_a} views are {a.shape[-2:]} but {name_b} views are {b.shape[-2:]}; they must agree")


def integer(name: str, value: Any, *, minimum: int | None = None, maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer; got {value!r}")
    value = int(value)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        lo = "-inf" if minimum is None else minimum
        hi = "inf" if maximum is None else maximum
        raise ValueError(f"{name}={value} is out of range; allowed: {lo}..{hi}")
    return value


def choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name}={value!r} is not allowed; choose one of: {', '.join(map(repr, allowed))}")
    return value


# The finest rotation step: 36,000 turns a circle, 0.1 of the finest 0.1-degree-per-pixel
# view's pixel; a finer step turns no view differently and only multiplies the work.
MIN_ROTATION_STEP_DEG = 0.01


def rotation_interval(name: str, value: Any) -> float:
    """A rotation step in degrees, from ``MIN_ROTATION_STEP_DEG`` to 360, that divides 360 into
    whole steps."""
    try:
        step = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a number of degrees; got {value!r}") from None
    steps = 360.0 / step if step > 0 else 0.0
    if not (0 < step <= 360) or abs(steps - round(steps)) > 1e-9:
        raise ValueError(f"{name}={value!r} must divide 360 degrees into whole steps (e.g. 1, 2, 3, 4, 5, 90)")
    if step < MIN_ROTATION_STEP_DEG - 1e-12:
        raise ValueError(
            f"{name}={value!r} is finer than the finest step, {MIN_ROTATION_STEP_DEG:g} degrees "
            f"({round(360 / MIN_ROTATION_STEP_DEG):,} turns a circle)"
        )
    return step
