"""Clutter: the free-standing and wall-mounted objects a world has beyond its fixed structure.

``round(clutter * max_clutter)`` objects are placed along the world's clutter zones (strips
beside walls: wall-mounted and free-standing objects) and in its clutter areas (floor
rectangles: low objects that stay below the camera), drawn from the world seed: the same spec
and seed give the same layout, and clutter 0 leaves the bare shell. A placement that would
overlap another object is retried a few times and then skipped, so a crowded zone can hold
fewer than asked (``clutter_objects`` returns what was placed).
"""

from __future__ import annotations

import numpy as np

from worlds.furniture import TYPES, object_size
from worlds.spec import Object, World

# (type, mount, weight): what a building corridor or walkway accumulates.
_PALETTE = (
    ("poster", "wall", 3.0),
    ("notice_board", "wall", 1.5),
    ("fire_extinguisher", "wall", 1.0),
    ("pipe", "wall", 0.5),
    ("window", "wall", 0.7),
    ("bin", "floor", 1.5),
    ("bench", "floor", 1.0),
    ("cabinet_bank", "floor", 0.8),
    ("bookshelf", "floor", 0.8),
    ("locker_bank", "floor", 0.6),
    ("block", "floor", 1.0),
    ("refrigerator", "floor", 0.3),
)
# Outdoors there is no wall to hang things on, and no cabinets.
_OUTDOOR = (("bench", "floor", 1.0), ("bin", "floor", 1.5), ("block", "floor", 0.7), ("lamp_post", "floor", 0.8))
# Low enough to stand under a survey node: the camera rides at 1.28 m.
_LOW = (("bin", "floor", 1.5), ("block", "floor", 1.0), ("bench", "floor", 0.8))
_FACING = {"north": 180.0, "south": 0.0, "east": 270.0, "west": 90.0}
_ATTEMPTS = 30


def _footprint(x, y, w, d, facing):
    if facing in (90.0, 270.0):
        w, d = d, w
    return (x - w / 2, x + w / 2, y - d / 2, y + d / 2)


def _overlaps(a, b, gap=0.02) -> bool:
    return a[0] < b[1] + gap and b[0] < a[1] + gap and a[2] < b[3] + gap and b[2] < a[3] + gap


def clutter_objects(world: World) -> list[Object]:
    """The clutter objects of ``world`` at its clutter level, deterministically from its seed."""
    wanted = int(round(world.clutter * world.max_clutter))
    if wanted == 0 or not (world.clutter_zones or world.clutter_areas):
        return []
    rng = np.random.default_rng([world.seed, 0xC1])
    # Zones and areas are drawn in proportion to their length and (area / 1 m) respectively.
    sites = list(world.clutter_zones) + list(world.clutter_areas)
    sizes = np.array(
        [z.stop - z.start if hasattr(z, "side") else (z.max[0] - z.min[0]) * (z.max[1] - z.min[1]) for z in sites]
    )
    taken = []  # (footprint, z0, z1)
    for obj in world.objects:
        w, d, h = object_size(obj)
        kind = TYPES.get(obj.type)
        if kind is None:
            continue
        z0 = obj.z if obj.z is not None else kind.z
        taken.append((_footprint(obj.position[0], obj.position[1], w, d, round(obj.facing) % 360), z0, z0 + h))
    placed = []
    for k in range(wanted):
        for _ in range(_ATTEMPTS):
            zone = sites[int(rng.choice(len(sites), p=sizes / sizes.sum()))]
            space = world.space(zone.space)
            if not hasattr(zone, "side"):
                obj = _in_area(rng, zone, world.camera_height, f"clutter_{k + 1}")
                foot = _footprint(obj.position[0], obj.position[1], obj.size[0], obj.size[1], obj.facing)
                if any(_overlaps(foot, f) and t0 < obj.size[2] for f, t0, t1 in taken):
                    continue
                taken.append((foot, 0.0, obj.size[2]))
                placed.append(obj)
                break
            palette = _OUTDOOR if space.outdoor else _PALETTE
            weights = np.array([w for _, _, w in palette])
            kind_name, mount, _ = palette[int(rng.choice(len(palette), p=weights / weights.sum()))]
            base = TYPES[kind_name].size
            scale = rng.uniform(0.7, 1.3, 3)
            # Never deeper than the zone, so the clutter keeps clear of the survey band.
            w, d, h = (
                float(round(base[0] * scale[0], 3)),
                float(round(min(zone.depth, base[1] * (scale[1] if mount == "floor" else 1)), 3)),
                float(round(base[2] * scale[2], 3)),
            )
            h = min(h, (space.height if not space.outdoor else 8.0) - 0.3)
            u = float(rng.uniform(zone.start + w / 2, max(zone.start + w / 2, zone.stop - w / 2)))
            inset = d / 2 + (0.0 if mount == "wall" else float(rng.uniform(0.0, max(0.0, zone.depth - d))))
            if zone.side in ("north", "south"):
                x = space.min[0] + u
                y = space.max[1] - inset if zone.side == "north" else space.min[1] + inset
            else:
                y = space.min[1] + u
                x = space.max[0] - inset if zone.side == "east" else space.min[0] + inset
            facing = _FACING[zone.side]
            z0 = (
                0.0
                if mount == "floor"
                else float(round(rng.uniform(0.3, max(0.31, min(2.0, space.height - h - 0.2))), 3))
            )
            foot = _footprint(x, y, w, d, facing)
            if any(_overlaps(foot, f) and z0 < t1 and t0 < z0 + h for f, t0, t1 in taken):
                continue
            taken.append((foot, z0, z0 + h))
            placed.append(
                Object(
                    type=kind_name,
                    name=f"clutter_{k + 1}",
                    position=(round(x, 4), round(y, 4)),
                    facing=facing,
                    size=(w, d, h),
                    z=z0,
                    structural=False,
                )
            )
            break
    return placed


def _in_area(rng, area, camera_height: float, name: str) -> Object:
    weights = np.array([w for _, _, w in _LOW])
    kind_name = _LOW[int(rng.choice(len(_LOW), p=weights / weights.sum()))][0]
    base = TYPES[kind_name].size
    scale = rng.uniform(0.7, 1.3, 3)
    w, d = float(round(base[0] * scale[0], 3)), float(round(base[1] * scale[1], 3))
    h = float(round(min(base[2] * scale[2], camera_height - 0.2), 3))
    facing = float(rng.choice([0.0, 90.0, 180.0, 270.0]))
    reach = max(w, d) / 2
    x = float(rng.uniform(area.min[0] + reach, max(area.min[0] + reach, area.max[0] - reach)))
    y = float(rng.uniform(area.min[1] + reach, max(area.min[1] + reach, area.max[1] - reach)))
    return Object(
        type=kind_name,
        name=name,
        position=(round(x, 4), round(y, 4)),
        facing=facing,
        size=(w, d, h),
        z=0.0,
        structural=False,
    )
