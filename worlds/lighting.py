"""How a world's light reaches its surfaces: the luminaires' direct light, as MuJoCo's renderer
draws it, and the indirect light (inter-reflection), estimated from the room by the
split-flux method of lighting design and drawn as a uniform ambient term.

A ceiling luminaire (``beam = "down"``) emits downwards as a Lambertian panel: intensity falls
as the cosine of the angle from straight down and is zero above the horizontal, so the ceiling
around it gets no direct light. A bare lamp (``beam = "omni"``) shines equally every way.
Beyond about a metre the luminaire's light falls as the inverse square of distance (``light_falloff``).
Light that reaches a surface is partly reflected, again and again; in a closed room this
inter-reflected light is nearly uniform, so it is rendered as one ambient level that no
distance attenuates. The split-flux estimate of it: the flux the surfaces reflect at the first
bounce, spread over the room's whole surface and multiplied by 1 / (1 - mean reflectance) for
the bounces after (e.g. the CIBSE/IES "lumen method" of interior lighting design).
"""

from __future__ import annotations

import numpy as np

from worlds.daylight import daylight_flux
from worlds.spec import Light, Space, World

BEAMS = ("down", "omni")
SAMPLE_M = 0.1  # spacing of the points each room surface is integrated over
MAX_SAMPLES = 400  # per side of a surface: a hall of hundreds of metres is sampled more coarsely


def attenuation(distance, falloff: float) -> np.ndarray:
    """MuJoCo's attenuation 1 / (a0 + a1 d + a2 d^2) for a luminaire: inverse-square far away,
    capped near the lamp (an extended panel, not a point), 1 at ``falloff`` metres; no fall-off
    when ``falloff`` is 0."""
    d = np.asarray(distance, np.float64)
    if falloff <= 0:
        return np.ones_like(d)
    return 1.0 / (0.5 + 0.5 * (d / falloff) ** 2)


def attenuation_coefficients(falloff: float) -> tuple[float, float, float]:
    """The (a0, a1, a2) of ``attenuation`` for MuJoCo's ``light/@attenuation``."""
    return (1.0, 0.0, 0.0) if falloff <= 0 else (0.5, 0.0, 0.5 / falloff**2)


def luma(rgb) -> float:
    """ITU-R BT.601 luma of an RGB triple in 0..1: a surface's reflectance as the camera sees it."""
    r, g, b = rgb
    return 0.299 * r + 0.587 * g + 0.114 * b


def direct_irradiance(light: Light, falloff: float, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """The light's direct irradiance (gray, MuJoCo's units) at each point with its unit normal,
    as MuJoCo's fixed-function lighting computes it: intensity x cos(incidence) x beam x fall-off."""
    incidence, beam, fall = _geometry(light, falloff, points, normals, either_side=False)
    return luma(light.color) * light.intensity * incidence * beam * fall


def lit_bound(world: World, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """An upper bound, at each point with its unit normal, of the direct light MuJoCo's
    fixed-function lighting gives a white surface in its brightest colour channel (the world's
    lights; emission and the uniform ambient not included). Either side of a surface may face a
    lamp, so the incidence is taken as |cos|."""
    total = np.zeros(len(points))
    for light in world.lights:
        incidence, beam, fall = _geometry(light, world.light_falloff, points, normals, either_side=True)
        total += max(light.color) * light.intensity * incidence * beam * fall
    return total


def _geometry(light: Light, falloff: float, points: np.ndarray, normals: np.ndarray, *, either_side: bool):
    """cos(incidence) (its magnitude with ``either_side``, else clipped at 0), the beam factor
    (cos of the angle from straight down for a luminaire) and the fall-off of a light at each point."""
    to_light = np.asarray(light.position, np.float64) - points
    distance = np.linalg.norm(to_light, axis=1)
    unit = to_light / np.maximum(distance, 1e-9)[:, None]
    cos = (unit * normals).sum(axis=1)
    incidence = np.abs(cos) if either_side else np.clip(cos, 0.0, None)
    beam = np.clip(unit[:, 2], 0.0, None) if light.beam == "down" else 1.0
    return incidence, beam, attenuation(distance, falloff)


def _surfaces(space: Space, world: World):
    """The room's floor, ceiling and four walls as (points, inward normals, reflectance, area per point)."""
    (x0, y0), (x1, y1), h = space.min, space.max, space.height

    def grid(a0, a1, b0, b1):
        na = min(MAX_SAMPLES, max(1, round((a1 - a0) / SAMPLE_M)))
        nb = min(MAX_SAMPLES, max(1, round((b1 - b0) / SAMPLE_M)))
        a = a0 + (np.arange(na) + 0.5) * (a1 - a0) / na
        b = b0 + (np.arange(nb) + 0.5) * (b1 - b0) / nb
        aa, bb = np.meshgrid(a, b, indexing="ij")
        return aa.ravel(), bb.ravel(), (a1 - a0) * (b1 - b0) / (na * nb)

    walls = luma(world.material(space.wall_material).color)
    out = []
    for z, nz, mat in ((0.0, 1.0, space.floor_material), (h, -1.0, space.ceiling_material or space.wall_material)):
        x, y, da = grid(x0, x1, y0, y1)
        out.append(
            (
                np.column_stack([x, y, np.full_like(x, z)]),
                np.tile([0.0, 0.0, nz], (x.size, 1)),
                luma(world.material(mat).color),
                da,
            )
        )
    for fixed, normal, along in (
        (y0, (0, 1, 0), "x"),
        (y1, (0, -1, 0), "x"),
        (x0, (1, 0, 0), "y"),
        (x1, (-1, 0, 0), "y"),
    ):
        a, z, da = grid(*((x0, x1) if along == "x" else (y0, y1)), 0.0, h)
        xyz = (
            np.column_stack([a, np.full_like(a, fixed), z])
            if along == "x"
            else np.column_stack([np.full_like(a, fixed), a, z])
        )
        out.append((xyz, np.tile(np.asarray(normal, np.float64), (a.size, 1)), walls, da))
    return out


def indirect_light(world: World) -> float:
    """The split-flux estimate of the uniform inter-reflected light in the world's rooms (gray,
    MuJoCo's units): first-bounce reflected flux / (surface area x (1 - mean reflectance)),
    over every indoor space with the lights that hang in it, and the daylight that comes in
    through the windows (``worlds.daylight``). 0 if no room holds a light."""
    reflected, area, weighted, floor_rho = 0.0, 0.0, 0.0, []
    for space in world.spaces:
        if space.outdoor:
            continue
        inside = [
            li
            for li in world.lights
            if space.contains(li.position[0], li.position[1]) and 0.0 < li.position[2] <= space.height
        ]
        for points, normals, rho, da in _surfaces(space, world):
            if inside:
                irradiance = sum(direct_irradiance(li, world.light_falloff, points, normals) for li in inside)
                reflected += rho * float(np.sum(irradiance)) * da
            area += points.shape[0] * da
            weighted += rho * points.shape[0] * da
        floor_rho.append(luma(world.material(space.floor_material).color))
    if area == 0.0:
        return 0.0
    mean_rho = weighted / area
    direct, diffuse = daylight_flux(world)
    # The sun lands mostly on the floor; the sky's light on every surface alike.
    reflected += float(np.mean(floor_rho)) * direct + mean_rho * diffuse
    if reflected == 0.0:
        return 0.0
    return reflected / (area * (1.0 - mean_rho))


def ambient_level(world: World) -> float:
    """The uniform ambient light the renderer draws: the spec's number, or for ``"room"`` the
    split-flux estimate of the room's inter-reflected light."""
    return indirect_light(world) if world.ambient == "room" else float(world.ambient)
