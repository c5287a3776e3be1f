"""Rates of successes out of runs with their Wilson score intervals, as the sweeps' summaries and
the report's rows give them."""

from __future__ import annotations

import math


def wilson_interval(successes: int, total: int, *, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of ``successes`` out of ``total`` (95 % at the default ``z``),
    as shares: it stays inside 0..1 and is honest at the small samples a study's cell holds."""
    if isinstance(total, bool) or not isinstance(total, int) or total < 1:
        raise ValueError(f"total={total!r} must be a whole number >= 1")
    if isinstance(successes, bool) or not isinstance(successes, int) or not 0 <= successes <= total:
        raise ValueError(f"successes={successes!r} must be a whole number from 0 to total={total}")
    p = successes / total
    centre = (p + z * z / (2 * total)) / (1 + z * z / total)
    half = z * math.sqrt(p * (1 - p) / total + z * z / (4 * total * total)) / (1 + z * z / total)
    return max(0.0, centre - half), min(1.0, centre + half)
