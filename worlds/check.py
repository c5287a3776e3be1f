"""``check_world``: every structural check of a world spec, reported together."""

from __future__ import annotations

import numpy as np

from scenefam.lattice import Lattice
from worlds.furniture import TYPES, object_size
from worlds.model import OUTDOOR_APRON, world_parts
from worlds.spec import World, WorldSpecError

NODE_CLEARANCE = 0.03  # metres between a survey node's camera and any surface
OUTSIDE_TOLERANCE = 0.02
MAX_LIGHTS = 8


def survey_lattice(world: World, regions: list[str] | None = None) -> Lattice:
    """The world's survey nodes as a Lattice, region by region in spec order, each region
    transect-major. ``regions`` selects some by name."""
    if world.survey is None:
        raise WorldSpecError(world.source, "survey", f"world {world.name!r} has no survey lattice")
    ts, ps = [], []
    chosen = world.survey.regions if regions is None else [g for g in world.survey.regions if g.name in regions]
    if regions is not None and len(chosen) != len(regions):
        names = [g.name for g in world.survey.regions]
        raise WorldSpecError(world.source, "survey.regions", f"unknown region in {regions}; regions: {', '.join(names)}")
    for g in chosen:
        t, p = np.meshgrid(np.arange(g.transects[0], g.transects[1] + 1), np.arange(g.points[0], g.points[1] + 1),
                           indexing="ij")
        ts.append(t.reshape(-1))
        ps.append(p.reshape(-1))
    return Lattice(np.concatenate(ts), np.concatenate(ps), pitch=world.survey.pitch, origin=world.survey.origin)


def in_world(world: World, x: float, y: float) -> bool:
    """Inside a space, or inside an opening's passage through a wall."""
    for s in world.spaces:
        if s.contains(x, y):
            return True
        t = s.wall_thickness
        for o in s.openings:
            if o.wall in ("north", "south"):
                y0 = s.max[1] if o.wall == "north" else s.min[1] - t
                if s.min[0] + o.start <= x <= s.min[0] + o.start + o.width and y0 <= y <= y0 + t:
                    return True
            else:
                x0 = s.max[0] if o.wall == "east" else s.min[0] - t
                if s.min[1] + o.start <= y <= s.min[1] + o.start + o.width and x0 <= x <= x0 + t:
                    return True
    return False


def check_world(world: World) -> None:
    """Run every check; raise one WorldSpecError listing each problem (file, field, value)."""
    problems: list[tuple[str, str]] = []
    names = dict(world.materials)

    def need_material(field, name):
        if name and name not in names:
            problems.append((field, f"material {name!r} is not defined (materials: {', '.join(sorted(names)) or 'none'})"))

    if len(world.lights) > MAX_LIGHTS:
        problems.append(("lights", f"{len(world.lights)} lights; at most {MAX_LIGHTS} (MuJoCo's renderer drops the rest)"))
    seen = set()
    for i, s in enumerate(world.spaces):
        f = f"spaces[{i}]"
        if s.name in seen:
            problems.append((f"{f}.name", f"space name {s.name!r} is used twice"))
        seen.add(s.name)
        need_material(f"{f}.wall_material", s.wall_material)
        need_material(f"{f}.floor_material", s.floor_material)
        need_material(f"{f}.ceiling_material", s.ceiling_material)
        if not s.outdoor and world.camera_height >= s.height:
            problems.append(("camera_height", f"{world.camera_height} m is not below space {s.name!r}'s ceiling at {s.height} m"))
        for k, o in enumerate(s.openings):
            length = s.wall_length(o.wall)
            if o.start + o.width > length + 1e-9:
                problems.append((f"{f}.openings[{k}]", f"spans {o.start}..{o.start + o.width} m but the {o.wall} wall is "
                                 f"{length:.3f} m long"))
            if o.top > s.height:
                problems.append((f"{f}.openings[{k}].top", f"{o.top} m is above the ceiling at {s.height} m"))
    obj_names = set()
    for i, obj in enumerate(world.objects):
        f = f"objects[{i}] ({obj.name})"
        if obj.name in obj_names:
            problems.append((f"{f}.name", f"object name {obj.name!r} is used twice"))
        obj_names.add(obj.name)
        kind = TYPES.get(obj.type)
        if kind is None:
            problems.append((f"{f}.type", f"{obj.type!r} is not a furniture type; types: {', '.join(sorted(TYPES))}"))
            continue
        need_material(f"{f}.material", obj.material)
        for key, value in obj.params:
            if key == "dressing":
                if not 0.0 <= value <= 1.0:
                    problems.append((f"{f}.params.dressing", f"{value} is out of range; allowed: 0..1"))
            elif key not in kind.params:
                allowed = ", ".join([*kind.params, "dressing"])
                problems.append((f"{f}.params.{key}", f"unknown parameter for {obj.type} (allowed: {allowed})"))
            elif not kind.params[key][0] <= value <= kind.params[key][1]:
                lo, hi = kind.params[key]
                problems.append((f"{f}.params.{key}", f"{value} is out of range; allowed: {lo}..{hi}"))
        w, d, _ = object_size(obj)
        f_rad = np.radians(obj.facing)
        c, s_ = abs(np.cos(f_rad)), abs(np.sin(f_rad))
        hx, hy = (w * c + d * s_) / 2, (w * s_ + d * c) / 2
        corners = [(obj.position[0] + a * hx, obj.position[1] + b * hy) for a in (-1, 1) for b in (-1, 1)]
        # Outdoor ground runs on beyond the walkway strip itself.
        if not any(all(sp.contains(x, y, -(OUTDOOR_APRON if sp.outdoor else OUTSIDE_TOLERANCE)) for x, y in corners)
                   for sp in world.spaces):
            problems.append((f"{f}.position", f"{list(obj.position)} puts its {w:g} x {d:g} m footprint outside every "
                             f"space ({', '.join(sp.name for sp in world.spaces)})"))
    for i, z in enumerate(world.clutter_zones):
        f = f"clutter.zones[{i}]"
        try:
            s = world.space(z.space)
        except KeyError:
            problems.append((f"{f}.space", f"{z.space!r} is not a space ({', '.join(sp.name for sp in world.spaces)})"))
            continue
        length = s.wall_length(z.side)
        if z.start < 0 or z.stop > length + 1e-9:
            problems.append((f"{f}", f"{z.start}..{z.stop} m leaves the {z.side} side of {s.name!r} (0..{length:.3f} m)"))
    for i, a in enumerate(world.clutter_areas):
        if a.space not in {sp.name for sp in world.spaces}:
            problems.append((f"clutter.areas[{i}].space", f"{a.space!r} is not a space ({', '.join(sp.name for sp in world.spaces)})"))
    for i, tr in enumerate(world.trajectories):
        for k, (x, y) in enumerate(tr.waypoints):
            if not in_world(world, x, y):
                problems.append((f"trajectories[{i}].waypoints[{k}]", f"[{x}, {y}] is outside every space"))
    if world.survey is not None and not problems:
        _check_survey(world, problems)
    if problems:
        lines = [f"{world.source}: {field}: {msg}" for field, msg in problems]
        err = WorldSpecError(world.source, problems[0][0], problems[0][1])
        err.args = ("\n".join(lines),)
        err.problems = lines
        raise err


def _check_survey(world: World, problems: list) -> None:
    regions = world.survey.regions
    owner = {}
    for i, g in enumerate(regions):
        for t in range(g.transects[0], g.transects[1] + 1):
            for p in range(g.points[0], g.points[1] + 1):
                if (t, p) in owner:
                    problems.append((f"survey.regions[{i}] ({g.name})",
                                     f"overlaps region {owner[(t, p)]!r} at transect {t}, point {p}"))
                    return
                owner[(t, p)] = g.name
    lattice = survey_lattice(world)
    xy = lattice.xy
    inside = np.array([in_world(world, x, y) for x, y in xy])
    for k in np.flatnonzero(~inside):
        problems.append(("survey", f"node (transect {lattice.transects[k]}, point {lattice.points[k]}) at "
                         f"[{xy[k, 0]:.3f}, {xy[k, 1]:.3f}] is outside every space"))
    z = world.camera_height
    points = np.column_stack([xy, np.full(len(xy), z)])
    for part in world_parts(world):
        hits = np.flatnonzero(part.contains_many(points, NODE_CLEARANCE) & inside)
        for k in hits[:3]:
            problems.append(("survey", f"node (transect {lattice.transects[k]}, point {lattice.points[k]}) at "
                             f"[{xy[k, 0]:.3f}, {xy[k, 1]:.3f}, {z}] collides with {part.name} "
                             f"(within {NODE_CLEARANCE} m)"))
