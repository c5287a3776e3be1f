"""Conditions: a world under changed light, named in its spec (``[[conditions]]``): lamp groups
switched off or dimmed, the lamps' colour temperature, and daylight at an hour of the day.

``apply_condition(world, name)`` is the world under that condition: a frozen world like any
other (its own spec hash, so surveys of it are cached apart), with ``condition`` set to the name.
The inter-reflected light of ``ambient = "room"`` follows the lamps that remain and the daylight
(``worlds.lighting``), as a room's does.
"""

from __future__ import annotations

import dataclasses
import difflib
import functools

import numpy as np

from worlds.daylight import world_sun
from worlds.lighting import luma
from worlds.spec import Condition, World

# CIE 1931 colour matching functions, Wyman, Sloan & Shirley's (2013) multi-lobe Gaussian fit:
# (amplitude, centre nm, width below, width above) per lobe.
_CMF = {
    "x": ((1.056, 599.8, 37.9, 31.0), (0.362, 442.0, 16.0, 26.7), (-0.065, 501.1, 20.4, 26.2)),
    "y": ((0.821, 568.8, 46.9, 40.5), (0.286, 530.9, 16.3, 31.1)),
    "z": ((1.217, 437.0, 11.8, 36.0), (0.681, 459.0, 26.0, 13.8)),
}
# XYZ to linear sRGB (IEC 61966-2-1), white point D65.
_XYZ_TO_RGB = np.array([[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]])


def _cmf(which: str, wavelength: np.ndarray) -> np.ndarray:
    out = np.zeros_like(wavelength)
    for a, mu, below, above in _CMF[which]:
        width = np.where(wavelength < mu, below, above)
        out += a * np.exp(-0.5 * ((wavelength - mu) / width) ** 2)
    return out


@functools.lru_cache(maxsize=64)
def colour_temperature_rgb(kelvin: float) -> tuple[float, float, float]:
    """The linear RGB colour (brightest channel 1) of a black body at ``kelvin``: Planck's law
    integrated against the CIE 1931 observer, 380-780 nm, then XYZ to sRGB's primaries. About
    6500 K is white; lower is warmer (redder)."""
    if not 1000.0 <= kelvin <= 40000.0:
        raise ValueError(f"color_temperature={kelvin} is not allowed; give 1000..40000 kelvin")
    nm = np.arange(380.0, 781.0, 1.0)
    metres = nm * 1e-9
    radiance = 1.0 / (metres**5 * (np.exp(1.4387769e-2 / (metres * kelvin)) - 1.0))
    xyz = np.array([np.sum(radiance * _cmf(c, nm)) for c in "xyz"])
    rgb = np.clip(_XYZ_TO_RGB @ (xyz / xyz[1]), 0.0, None)
    rgb = rgb / rgb.max()
    return tuple(round(float(c), 6) for c in rgb)


def condition_of(world: World, name: str) -> Condition:
    """The condition ``name`` of ``world``; an unknown name is refused with the world's names."""
    for c in world.conditions:
        if c.name == name:
            return c
    names = [c.name for c in world.conditions]
    close = difflib.get_close_matches(name, names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ValueError(
        f"condition={name!r} is not a condition of world {world.name!r} "
        f"(its conditions: {', '.join(names) or 'none'}){hint}"
    )


def apply_condition(world: World, condition: str | Condition) -> World:
    """``world`` under ``condition`` (a name from its spec, or a ``Condition``): lamps of the
    groups in ``lamps_off`` removed, the others' intensity times their ``dim`` factor (group
    ``"*"``: every lamp), their colour that of a black body at ``color_temperature`` at the same
    luma, and the sun of ``hour`` (``worlds.daylight``). A world already under a condition is
    refused: conditions apply to a base world."""
    if world.condition:
        raise ValueError(f"world {world.name!r} is already under condition {world.condition!r}")
    c = condition_of(world, condition) if isinstance(condition, str) else condition
    dim = dict(c.dim)
    lights = []
    for li in world.lights:
        if li.group and li.group in c.lamps_off:
            continue
        intensity = li.intensity * dim.get(li.group, dim.get("*", 1.0))
        colour = li.color
        if c.color_temperature is not None:
            colour = colour_temperature_rgb(c.color_temperature)
            intensity *= luma(li.color) / luma(colour)
        lights.append(dataclasses.replace(li, intensity=round(intensity, 6), color=colour))
    sun = world_sun(world, hour=c.hour, day=c.day) if c.hour is not None else None
    return world.replace(name=f"{world.name}.{c.name}", lights=tuple(lights), condition=c.name, sun=sun)
