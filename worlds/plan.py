"""A top-down plan of a world as geometry: each wall's and part's footprint, its colour, and
whether it is structural (``sim.plots.plan`` draws it; the GUI lays it under its map)."""

from __future__ import annotations

import numpy as np

from worlds.spec import World

MAX_PLAN_TRIANGLES = 200_000  # a scan's triangles beyond this are drawn as the highest ones


WALL_RGB = (0.25, 0.25, 0.25)


def plan_footprints(world: World, parts) -> list[tuple[np.ndarray, tuple[float, float, float], bool]]:
    """Each of ``parts`` (the world's, floors and ceilings left out) seen from above, tallest first
    so low ones (the bench, rugs of clutter) lie on top: (corners (4, 2), colour, whether a wall)."""
    out = []
    for part in sorted(parts, key=lambda p: -(p.center[2] + p.size[2] / 2)):
        if part.name.endswith(("/floor", "/ceiling")):
            continue
        wall = "/wall_" in part.name
        colour = WALL_RGB if wall else part.rgb if part.rgb is not None else world.material(part.material).color
        out.append((part.corners_xy(), colour, wall))
    return out
