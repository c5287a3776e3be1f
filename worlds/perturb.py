"""Perturbations: "the same room, months later" -- a changed copy of a world."""

from __future__ import annotations

import dataclasses

import numpy as np

from worlds.model import all_objects
from worlds.spec import World


def perturb(
    world: World,
    *,
    moved: int = 3,
    max_shift: float = 0.3,
    light_scale: tuple[float, float] = (0.8, 1.2),
    light_tint: float = 0.05,
    seed: int = 0,
) -> World:
    """A copy of ``world`` with ``moved`` movable objects shifted by up to ``max_shift`` metres
    and every light's intensity scaled within ``light_scale`` and its colour tinted by up to
    ``light_tint``. Movable objects are the clutter and the spec's non-wall-mounted objects
    other than doors, pillars and lights; the copy's clutter is frozen into its objects (clutter
    level 0), so moving it does not reshuffle the rest. Deterministic in ``seed``.
    """
    if moved < 0:
        raise ValueError(f"moved={moved} must be >= 0")
    if not max_shift >= 0:
        raise ValueError(f"max_shift={max_shift} must be >= 0 metres")
    lo, hi = light_scale
    if not 0 <= lo <= hi:
        raise ValueError(f"light_scale={light_scale} must be (low, high) with 0 <= low <= high")
    rng = np.random.default_rng([seed, world.seed, 0x9E7])
    objects = all_objects(world)
    fixed_types = {"door", "pillar", "ceiling_light", "chalkboard", "window", "glass_wall", "building_facade"}
    movable = [i for i, o in enumerate(objects) if o.type not in fixed_types]
    chosen = rng.choice(movable, size=min(moved, len(movable)), replace=False) if movable else []
    objects = list(objects)
    for i in sorted(int(c) for c in chosen):
        obj = objects[i]
        space = next((s for s in world.spaces if s.contains(*obj.position)), None)
        for _ in range(20):
            angle = rng.uniform(0, 2 * np.pi)
            r = rng.uniform(0, max_shift)
            x, y = obj.position[0] + r * np.sin(angle), obj.position[1] + r * np.cos(angle)
            if space is None or space.contains(x, y, 0.05):
                objects[i] = dataclasses.replace(obj, position=(round(float(x), 4), round(float(y), 4)))
                break
    lights = tuple(
        dataclasses.replace(
            li,
            intensity=round(float(li.intensity * rng.uniform(lo, hi)), 6),
            color=tuple(round(float(np.clip(c + rng.uniform(-light_tint, light_tint), 0, 1)), 6) for c in li.color),
        )
        for li in world.lights
    )
    return world.replace(
        name=f"{world.name}_perturbed",
        objects=tuple(objects),
        lights=lights,
        clutter=0.0,
        max_clutter=0,
        clutter_zones=(),
    )
