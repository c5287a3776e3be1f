"""What the flat sweep specs (``kind`` live, antroutes, models) share: a table of settings with a
``[quick]`` table of the same keys, read alike, and the tests of a value each kind checks with."""

from __future__ import annotations

import math

from sim.sweep.spec import SweepSpecError


def read_table(data: dict, *, source: str, quick: bool, keys, kind: str, lists) -> dict:
    """The settings of a spec's TOML table that are among ``keys`` (its ``[quick]`` table applied
    with ``quick``), each of ``lists`` a tuple, with its ``name`` and ``description`` where given;
    an unknown key, a ``[quick]`` that is no table or text that is not text is refused, naming it
    and what is allowed."""
    top = ("name", "kind", "description", *keys, "quick")
    unknown = sorted(set(data) - set(top))
    if unknown:
        raise SweepSpecError(source, unknown[0], f"unknown key in a {kind} sweep; allowed: {', '.join(top)}")
    values = {k: data[k] for k in keys if k in data}
    if quick and "quick" in data:
        q = data["quick"]
        if not isinstance(q, dict):
            raise SweepSpecError(source, "quick", f"must be a table, not {type(q).__name__}")
        bad = sorted(set(q) - set(keys))
        if bad:
            raise SweepSpecError(source, f"quick.{bad[0]}", f"unknown key; allowed: {', '.join(keys)}")
        values.update(q)
    for name in ("name", "description"):
        if name in data:
            if not isinstance(data[name], str):
                raise SweepSpecError(source, name, f"must be text, not {data[name]!r}")
            values[name] = data[name]
    for name in lists:
        if name in values:
            if not isinstance(values[name], list) or not values[name]:
                raise SweepSpecError(source, name, f"must be a non-empty list, not {values[name]!r}")
            values[name] = tuple(values[name])
    return values


def whole(v) -> bool:
    """Whether ``v`` is a whole number (not a bool)."""
    return isinstance(v, int) and not isinstance(v, bool)


def number(v) -> bool:
    """Whether ``v`` is a finite number (not a bool)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def distinct(values, allowed) -> bool:
    """Whether ``values`` are one or more distinct names, each among ``allowed``."""
    values = tuple(values)
    return bool(values) and all(isinstance(v, str) and v in allowed for v in values) and len(set(values)) == len(values)


def sides(values) -> bool:
    """Whether ``values`` are one or more distinct sensor sides, 2 to 400 pixels."""
    values = tuple(values)
    return bool(values) and all(whole(n) and 2 <= n <= 400 for n in values) and len(set(values)) == len(values)


def divides_circle(v) -> bool:
    """Whether ``v`` is a rotation interval in degrees that divides 360."""
    return number(v) and v > 0 and (360 / v).is_integer()
