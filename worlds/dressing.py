"""Dressing: the small things a real room carries, which give a view its fine detail at camera
height. Work surfaces get bottles, glassware, boxes, binders, instruments, monitors and papers;
shelf tops boxes and binders; doors frames with architraves, kick plates, name plates and a
light switch; walls posters, notices, clocks, switches, sockets, signs, extinguishers, pipes
and cable trays.

``dressing`` (0..1, a world level that an object's ``params.dressing`` overrides) is the share
of each surface's and wall's capacity that is used, drawn from the world seed as clutter is:
the same spec and seed give the same bytes, and 0 leaves the furniture bare. Door furniture is
the same on every door (it repeats where a corridor's doors repeat); what hangs between the
doors is drawn afresh for each stretch of wall.
"""

from __future__ import annotations

import zlib

import numpy as np

from worlds.furniture import TYPES, base_height, object_size, place_parts
from worlds.parts import BOOK_COLOURS, NEUTRAL_COLOURS, PAPER_COLOURS, Part, _Builder, _colour, _gray
from worlds.spec import Object, Space, World

# Items per square metre of work surface, and per metre of bare wall, at dressing 1.
SURFACE_DENSITY = 14.0
WALL_DENSITY = 1.6
# What stands on a surface below the camera stays this far under it (the survey rides there).
CAMERA_CLEARANCE = 0.1
GLASS = (0.62, 0.72, 0.75)

# Types that carry items on their top, and those whose work surface is lower (metres).
_SURFACES = ("countertop", "lab_bench", "cabinet_bank", "refrigerator", "card_catalog", "bookshelf", "fume_hood")
_WORK_SURFACE = {"fume_hood": 0.9}
# (kind, weight); sizes are drawn in _item_size
_SURFACE_ITEMS = (
    ("bottle", 3.0),
    ("beaker", 2.0),
    ("flask", 1.5),
    ("box", 2.5),
    ("binder", 2.0),
    ("papers", 2.0),
    ("instrument", 1.0),
    ("monitor", 0.6),
)
_WALL_ITEMS = (  # (type, weight, base height range in metres)
    ("poster", 3.0, (1.1, 1.5)),
    ("notice_board", 1.0, (1.0, 1.2)),
    ("clock", 0.4, (2.0, 2.2)),
    ("switch", 1.5, (1.0, 1.1)),
    ("socket", 2.0, (0.25, 0.35)),
    ("sign", 1.0, (1.9, 2.1)),
    ("fire_extinguisher", 0.5, (0.35, 0.45)),
)
_FACING = {"north": 180.0, "south": 0.0, "east": 270.0, "west": 90.0}


def dressing_level(world: World, obj: Object) -> float:
    return float(obj.param("dressing", world.dressing))


def _rng(world: World, name: str, salt: int) -> np.random.Generator:
    return np.random.default_rng([world.seed, salt, zlib.crc32(name.encode())])


def surface_parts(world: World, obj: Object, *, ceiling: float) -> list[Part]:
    """The items on an object's work surface or top, in the world (none for other types)."""
    level = dressing_level(world, obj)
    if obj.type == "door":
        return _door_furniture(world, obj, level)
    if obj.type not in _SURFACES or level <= 0:
        return []
    w, d, h = object_size(obj)
    base = base_height(obj, ceiling)
    top = _WORK_SURFACE.get(obj.type, h)
    z = base + top
    limit = ceiling - 0.1 - z if z >= world.camera_height else world.camera_height - CAMERA_CLEARANCE - z
    if limit < 0.03:
        return []
    builder = _Builder(obj, (w, d, h), "", world.seed)
    builder.rng = _rng(world, obj.name, 0xD5)
    y0, y1 = (-d / 2 + 0.12, d / 2 - 0.12) if obj.type == "fume_hood" else (-d / 2 + 0.03, d / 2 - 0.03)
    _fill_surface(builder, -w / 2 + 0.03, w / 2 - 0.03, y0, y1, top, level, limit)
    return place_parts(obj, builder, base, prefix="dressing_")


def _fill_surface(b: _Builder, x0, x1, y0, y1, z, level, limit) -> None:
    area = max(0.0, (x1 - x0) * (y1 - y0))
    wanted = int(round(level * SURFACE_DENSITY * area))
    kinds = [k for k, _ in _SURFACE_ITEMS]
    weights = np.array([wt for _, wt in _SURFACE_ITEMS])
    taken: list[tuple[float, float, float, float]] = []
    for _ in range(wanted):
        kind = kinds[int(b.rng.choice(len(kinds), p=weights / weights.sum()))]
        for _attempt in range(12):
            iw, idp, ih = _item_size(b.rng, kind)
            ih = min(ih, limit)
            if iw > x1 - x0 or idp > y1 - y0 or ih < 0.02:
                break
            cx = float(b.rng.uniform(x0 + iw / 2, x1 - iw / 2))
            cy = float(b.rng.uniform(y0 + idp / 2, y1 - idp / 2))
            foot = (cx - iw / 2, cx + iw / 2, cy - idp / 2, cy + idp / 2)
            if any(
                foot[0] < t[1] + 0.01 and t[0] < foot[1] + 0.01 and foot[2] < t[3] + 0.01 and t[2] < foot[3] + 0.01
                for t in taken
            ):
                continue
            taken.append(foot)
            _item(b, kind, cx, cy, z, iw, idp, ih)
            break


def _item_size(rng, kind: str) -> tuple[float, float, float]:
    u = rng.uniform
    if kind in ("bottle", "beaker", "flask"):
        dia = float(u(0.05, 0.1) if kind == "bottle" else u(0.06, 0.13))
        height = float(u(0.15, 0.32) if kind == "bottle" else u(0.08, 0.16) if kind == "beaker" else u(0.14, 0.25))
        return dia, dia, height
    if kind == "box":
        return float(u(0.1, 0.4)), float(u(0.1, 0.35)), float(u(0.05, 0.3))
    if kind == "binder":
        return float(u(0.04, 0.08)), float(u(0.25, 0.3)), float(u(0.29, 0.33))
    if kind == "papers":
        return float(u(0.21, 0.3)), float(u(0.28, 0.32)), float(u(0.005, 0.04))
    if kind == "instrument":
        return float(u(0.2, 0.45)), float(u(0.2, 0.35)), float(u(0.1, 0.25))
    return float(u(0.45, 0.6)), 0.2, float(u(0.35, 0.45))  # monitor


def _item(b: _Builder, kind, cx, cy, z, w, d, h) -> None:
    if kind == "bottle":
        rgb = _colour(b, [(0.35, 0.2, 0.1), (0.15, 0.35, 0.15), (0.9, 0.9, 0.9), (0.2, 0.3, 0.6), GLASS])
        b.cylinder(cx, cy, z, z + 0.75 * h, w, rgb=rgb)
        b.cylinder(cx, cy, z + 0.75 * h, z + h, w * 0.4, rgb=_colour(b, [(0.1, 0.1, 0.1), (0.8, 0.1, 0.1)]))
    elif kind == "beaker":
        b.cylinder(cx, cy, z, z + h, w, rgb=GLASS)
        b.cylinder(cx, cy, z, z + h * float(b.rng.uniform(0.2, 0.7)), w * 0.92, rgb=_colour(b, BOOK_COLOURS))
    elif kind == "flask":
        b.cylinder(cx, cy, z, z + 0.45 * h, w, rgb=GLASS)
        b.cylinder(cx, cy, z + 0.45 * h, z + h, w * 0.3, rgb=GLASS)
    elif kind == "box":
        b.box(cx - w / 2, cx + w / 2, cy - d / 2, cy + d / 2, z, z + h, rgb=_colour(b, NEUTRAL_COLOURS))
        b.box(
            cx - w / 4,
            cx + w / 4,
            cy + d / 2,
            cy + d / 2 + 0.002,
            z + h * 0.4,
            z + h * 0.8,
            rgb=_colour(b, PAPER_COLOURS),
        )  # its label
    elif kind == "binder":
        b.box(cx - w / 2, cx + w / 2, cy - d / 2, cy + d / 2, z, z + h, rgb=_colour(b, BOOK_COLOURS))
        b.box(
            cx - w / 2 - 0.001,
            cx + w / 2 + 0.001,
            cy + d / 2,
            cy + d / 2 + 0.002,
            z + h * 0.6,
            z + h * 0.8,
            rgb=(0.95, 0.95, 0.92),
        )
    elif kind == "papers":
        b.box(cx - w / 2, cx + w / 2, cy - d / 2, cy + d / 2, z, z + h, rgb=_colour(b, PAPER_COLOURS))
    elif kind == "instrument":
        b.box(cx - w / 2, cx + w / 2, cy - d / 2, cy + d / 2, z, z + h, rgb=_gray(b, 0.2, 0.75))
        b.box(
            cx - w / 2 + 0.02,
            cx,
            cy + d / 2,
            cy + d / 2 + 0.003,
            z + h * 0.4,
            z + h * 0.85,
            rgb=_colour(b, [(0.1, 0.3, 0.1), (0.05, 0.05, 0.05), (0.6, 0.1, 0.05)]),
        )  # display
        for k in range(int(b.rng.integers(1, 5))):  # knobs
            kx = cx + 0.03 + k * 0.04
            if kx < cx + w / 2 - 0.02:
                b.box(
                    kx - 0.012,
                    kx + 0.012,
                    cy + d / 2,
                    cy + d / 2 + 0.02,
                    z + h * 0.4,
                    z + h * 0.4 + 0.024,
                    rgb=(0.1, 0.1, 0.1),
                )
    else:  # monitor: stand, neck and screen
        b.box(cx - 0.1, cx + 0.1, cy - 0.08, cy + 0.08, z, z + 0.02, rgb=(0.1, 0.1, 0.1))
        b.box(cx - 0.02, cx + 0.02, cy - 0.02, cy + 0.02, z + 0.02, z + 0.12, rgb=(0.1, 0.1, 0.1))
        b.box(cx - w / 2, cx + w / 2, cy - 0.02, cy + 0.02, z + 0.1, z + h, rgb=(0.06, 0.06, 0.07))
        b.box(
            cx - w / 2 + 0.015,
            cx + w / 2 - 0.015,
            cy + 0.02,
            cy + 0.023,
            z + 0.115,
            z + h - 0.015,
            rgb=_colour(b, [(0.15, 0.2, 0.3), (0.8, 0.8, 0.85), (0.1, 0.1, 0.12)]),
        )


def _door_furniture(world: World, obj: Object, level: float) -> list[Part]:
    """Architrave, kick plate, name plate and a light switch: the same on every door (drawn
    from the door type, not the door), so they repeat as the doors do."""
    if level <= 0:
        return []
    w, d, h = object_size(obj)
    b = _Builder(obj, (w, d, h), "", world.seed)
    b.rng = _rng(world, "door", 0xD0)  # one draw for every door of the world
    front = d / 2 + 0.01
    trim = (0.93, 0.92, 0.88) if b.rng.random() < 0.5 else (0.35, 0.25, 0.15)
    t = 0.07  # architrave width
    b.box(-w / 2 - 0.05 - t, -w / 2 - 0.05, front, front + 0.02, 0, h + 0.05 + t, rgb=trim)
    b.box(w / 2 + 0.05, w / 2 + 0.05 + t, front, front + 0.02, 0, h + 0.05 + t, rgb=trim)
    b.box(-w / 2 - 0.05, w / 2 + 0.05, front, front + 0.02, h + 0.05, h + 0.05 + t, rgb=trim)
    if level >= 0.25:
        b.box(-w / 2 + 0.03, w / 2 - 0.03, front, front + 0.003, 0.0, 0.25, rgb=(0.72, 0.72, 0.7))  # kick plate
    if level >= 0.5:
        plate = _colour(b, [(0.1, 0.2, 0.45), (0.2, 0.2, 0.2), (0.85, 0.85, 0.8)])
        b.box(w / 2 + 0.2, w / 2 + 0.45, -d / 2 - 0.01, -d / 2, 1.45, 1.55, rgb=plate)  # name plate, wall side
        b.box(w / 2 + 0.2, w / 2 + 0.45, -d / 2 - 0.011, -d / 2 - 0.01, 1.48, 1.52, rgb=(0.95, 0.95, 0.95))
    if level >= 0.75:
        b.box(-w / 2 - 0.25, -w / 2 - 0.17, -d / 2 - 0.015, -d / 2, 1.0, 1.12, rgb=(0.92, 0.92, 0.9))  # switch
    return place_parts(obj, b, 0.0, prefix="dressing_")


def wall_objects(world: World, taken_objects: list[Object]) -> list[Object]:
    """Wall items along every indoor wall, on stretches free of openings and of objects that
    stand against the wall, ``round(dressing * WALL_DENSITY)`` per metre."""
    if world.dressing <= 0:
        return []
    out: list[Object] = []
    for space in world.spaces:
        if space.outdoor:
            continue
        for side in space.walls:
            out.extend(_dress_wall(world, space, side, taken_objects))
    return out


def _blocked_spans(space: Space, side: str, objects: list[Object]) -> list[tuple[float, float]]:
    """Intervals along the wall (metres from its start) taken by openings and by objects
    within 0.8 m of it."""
    spans = [(o.start - 0.15, o.start + o.width + 0.15) for o in space.openings if o.wall == side]
    for obj in objects:
        if obj.type not in TYPES:
            continue
        x, y = obj.position
        if not space.contains(x, y, margin=0.3):
            continue
        w, d, _ = object_size(obj)
        half = max(w, d) / 2
        if side in ("north", "south"):
            dist = space.max[1] - y if side == "north" else y - space.min[1]
            u = x - space.min[0]
        else:
            dist = space.max[0] - x if side == "east" else x - space.min[0]
            u = y - space.min[1]
        if dist < 0.8 + half:
            spans.append((u - half - 0.1, u + half + 0.1))
    return spans


def _dress_wall(world: World, space: Space, side: str, objects: list[Object]) -> list[Object]:
    rng = _rng(world, f"{space.name}/{side}", 0xD7)
    length = space.wall_length(side)
    blocked = _blocked_spans(space, side, objects)
    wanted = int(round(world.dressing * WALL_DENSITY * length))
    kinds = [k for k, _, _ in _WALL_ITEMS]
    weights = np.array([wt for _, wt, _ in _WALL_ITEMS])
    placed: list[tuple[float, float, float, float]] = []
    out = []
    for k in range(wanted):
        pick = int(rng.choice(len(kinds), p=weights / weights.sum()))
        kind, _, (zlo, zhi) = _WALL_ITEMS[pick]
        w, d, h = (float(round(v * s, 3)) for v, s in zip(TYPES[kind].size, rng.uniform(0.8, 1.2, 3)))
        if kind == "notice_board":
            w, h = w * 0.6, h * 0.7
        z = float(round(rng.uniform(zlo, zhi), 3))
        for _attempt in range(10):
            u = float(rng.uniform(w / 2 + 0.05, length - w / 2 - 0.05))
            if any(a < u + w / 2 and u - w / 2 < b for a, b in blocked):
                continue
            if any(a < u + w / 2 + 0.05 and u - w / 2 - 0.05 < b and z0 < z + h and z < z1 for a, b, z0, z1 in placed):
                continue
            placed.append((u - w / 2, u + w / 2, z, z + h))
            inset = d / 2 + 0.002
            if side in ("north", "south"):
                x = space.min[0] + u
                y = space.max[1] - inset if side == "north" else space.min[1] + inset
            else:
                y = space.min[1] + u
                x = space.max[0] - inset if side == "east" else space.min[0] + inset
            out.append(
                Object(
                    type=kind,
                    name=f"{space.name}_{side}_dressing_{k + 1}",
                    position=(round(x, 4), round(y, 4)),
                    facing=_FACING[side],
                    size=(w, d, h),
                    z=z,
                )
            )
            break
    if world.dressing >= 0.5 and length > 4.0:  # a cable tray runs along long walls near the ceiling
        z = space.height - 0.3
        u0, u1 = 0.1, length - 0.1
        d, h = 0.1, 0.05
        inset = d / 2 + 0.002
        if side in ("north", "south"):
            pos = (space.min[0] + (u0 + u1) / 2, space.max[1] - inset if side == "north" else space.min[1] + inset)
        else:
            pos = (space.max[0] - inset if side == "east" else space.min[0] + inset, space.min[1] + (u0 + u1) / 2)
        out.append(
            Object(
                type="cable_tray",
                name=f"{space.name}_{side}_cable_tray",
                position=(round(pos[0], 4), round(pos[1], 4)),
                facing=_FACING[side],
                size=(round(u1 - u0, 3), d, h),
                z=round(z, 3),
            )
        )
    return out
