"""``check_world``: every structural check of a world spec, reported together."""

from __future__ import annotations

import dataclasses

import numpy as np

from worlds.furniture import TYPES, base_height, object_size
from worlds.model import world_parts
from worlds.spec import World, WorldSpecError

NODE_CLEARANCE = 0.03  # metres between a survey node's camera and any surface


def node_clearance(world: World) -> float:
    """The clearance a camera keeps from every surface: ``NODE_CLEARANCE``, or half the camera's
    height where that is less (an ant's eye 1 cm above the ground is not in the ground)."""
    return min(NODE_CLEARANCE, world.camera_height / 2)


OUTSIDE_TOLERANCE = 0.02
MAX_LIGHTS = 8
# Lengths outside these are typos (a room of 1e300 m renders black; 1e-300 m textures break the
# texture coordinates), not worlds.
MIN_LENGTH_M, MAX_LENGTH_M = 0.001, 1000.0
# Two pieces of one type sharing more than this share of the smaller one's volume are one placed twice.
MAX_OVERLAP = 0.5
# Closed, solid pieces: two of these (of any types) sharing that much volume are in each other.
SOLID = frozenset(
    ("bookshelf", "cabinet_bank", "card_catalog", "countertop", "fume_hood", "lab_bench", "locker_bank", "refrigerator")
)
CEILING_TOLERANCE = 0.01  # metres an indoor object may reach above its space's ceiling (rounding)
SHOWN = 3  # problems of one kind listed one by one; the rest are counted


@dataclasses.dataclass(frozen=True)
class SurveyGrid:
    """A world's survey nodes ``(transects[i], points[i])`` (1-based) on its lattice: node
    (t, p) stands at x = origin_x + (p - 1) * pitch, y = origin_y + (t - 1) * pitch, the
    convention of ``scenefam.Lattice`` (``sim.render.survey.survey_lattice`` makes one of these)."""

    transects: np.ndarray
    points: np.ndarray
    pitch: float
    origin: tuple[float, float]

    def __len__(self) -> int:
        return int(self.transects.shape[0])

    @property
    def xy(self) -> np.ndarray:
        """(n, 2) positions in metres."""
        return np.stack(
            [self.origin[0] + (self.points - 1) * self.pitch, self.origin[1] + (self.transects - 1) * self.pitch],
            axis=1,
        )


def survey_grid(world: World, regions: list[str] | None = None) -> SurveyGrid:
    """The world's survey nodes, region by region in spec order, each region transect-major.
    ``regions`` selects some by name."""
    if world.survey is None:
        raise WorldSpecError(world.source, "survey", f"world {world.name!r} has no survey lattice")
    ts, ps = [], []
    names = [g.name for g in world.survey.regions]
    if regions is not None:
        unknown = [r for r in regions if r not in names]
        if unknown:
            raise WorldSpecError(
                world.source,
                "survey.regions",
                f"{', '.join(map(repr, unknown))} "
                f"{'is not a region' if len(unknown) == 1 else 'are not regions'} of {world.name}; "
                f"regions: {', '.join(names)}",
            )
        twice = sorted({r for r in regions if regions.count(r) > 1})
        if twice:
            raise WorldSpecError(world.source, "survey.regions", f"{', '.join(map(repr, twice))} given twice")
    chosen = world.survey.regions if regions is None else [g for g in world.survey.regions if g.name in regions]
    for g in chosen:
        t, p = np.meshgrid(
            np.arange(g.transects[0], g.transects[1] + 1), np.arange(g.points[0], g.points[1] + 1), indexing="ij"
        )
        ts.append(t.reshape(-1))
        ps.append(p.reshape(-1))
    return SurveyGrid(
        np.concatenate(ts),
        np.concatenate(ps),
        float(world.survey.pitch),
        (float(world.survey.origin[0]), float(world.survey.origin[1])),
    )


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


def in_world_many(world: World, xy: np.ndarray) -> np.ndarray:
    """``in_world`` for (n, 2) positions at once: a boolean per position."""
    x, y = np.asarray(xy, float)[:, 0], np.asarray(xy, float)[:, 1]
    out = np.zeros(len(x), bool)
    for s in world.spaces:
        out |= (x >= s.min[0]) & (x <= s.max[0]) & (y >= s.min[1]) & (y <= s.max[1])
        t = s.wall_thickness
        for o in s.openings:
            if o.wall in ("north", "south"):
                y0 = s.max[1] if o.wall == "north" else s.min[1] - t
                out |= (x >= s.min[0] + o.start) & (x <= s.min[0] + o.start + o.width) & (y >= y0) & (y <= y0 + t)
            else:
                x0 = s.max[0] if o.wall == "east" else s.min[0] - t
                out |= (y >= s.min[1] + o.start) & (y <= s.min[1] + o.start + o.width) & (x >= x0) & (x <= x0 + t)
    return out


def check_world(world: World) -> None:
    """Run every check; raise one WorldSpecError listing each problem (file, field, value)."""
    problems: list[tuple[str, str]] = []
    names = dict(world.materials)

    def need_material(field, name):
        if name and name not in names:
            problems.append(
                (field, f"material {name!r} is not defined (materials: {', '.join(sorted(names)) or 'none'})")
            )

    if len(world.lights) > MAX_LIGHTS:
        problems.append(
            ("lights", f"{len(world.lights)} lights; at most {MAX_LIGHTS} (MuJoCo's renderer drops the rest)")
        )
    _check_lengths(world, problems)
    for i, light in enumerate(world.lights):
        x, y, z = light.position
        if not any(sp.contains(x, y) and (sp.outdoor or 0.0 <= z <= sp.height) for sp in world.spaces):
            problems.append(
                (
                    f"lights[{i}].position",
                    f"{list(light.position)} is outside every space (a light must "
                    "hang inside a room, between its floor and ceiling)",
                )
            )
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
            problems.append(
                ("camera_height", f"{world.camera_height} m is not below space {s.name!r}'s ceiling at {s.height} m")
            )
        for k, o in enumerate(s.openings):
            length = s.wall_length(o.wall)
            if o.start + o.width > length + 1e-9:
                problems.append(
                    (
                        f"{f}.openings[{k}]",
                        f"spans {o.start}..{o.start + o.width} m but the {o.wall} wall is {length:.3f} m long",
                    )
                )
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
        if not any(
            all(sp.contains(x, y, -(sp.apron if sp.outdoor else OUTSIDE_TOLERANCE)) for x, y in corners)
            for sp in world.spaces
        ):
            problems.append(
                (
                    f"{f}.position",
                    f"{list(obj.position)} puts its {w:g} x {d:g} m footprint outside every "
                    f"space ({', '.join(sp.name for sp in world.spaces)})",
                )
            )
    for i, z in enumerate(world.clutter_zones):
        f = f"clutter.zones[{i}]"
        try:
            s = world.space(z.space)
        except KeyError:
            problems.append((f"{f}.space", f"{z.space!r} is not a space ({', '.join(sp.name for sp in world.spaces)})"))
            continue
        length = s.wall_length(z.side)
        if z.start < 0 or z.stop > length + 1e-9:
            problems.append(
                (f"{f}", f"{z.start}..{z.stop} m leaves the {z.side} side of {s.name!r} (0..{length:.3f} m)")
            )
    for i, a in enumerate(world.clutter_areas):
        if a.space not in {sp.name for sp in world.spaces}:
            problems.append(
                (
                    f"clutter.areas[{i}].space",
                    f"{a.space!r} is not a space ({', '.join(sp.name for sp in world.spaces)})",
                )
            )
    _check_overlaps(world, problems)
    for i, tr in enumerate(world.trajectories):
        for k, (x, y) in enumerate(tr.waypoints):
            if not in_world(world, x, y):
                problems.append((f"trajectories[{i}].waypoints[{k}]", f"[{x}, {y}] is outside every space"))
            if k and (x, y) == tuple(tr.waypoints[k - 1]):
                problems.append(
                    (
                        f"trajectories[{i}].waypoints[{k}]",
                        f"[{x}, {y}] repeats the waypoint before it (a zero-length segment has no heading)",
                    )
                )
    if world.survey is not None and not problems:
        _check_survey(world, problems)
    if problems:
        lines = [f"{world.source}: {field}: {msg}" for field, msg in problems]
        err = WorldSpecError(world.source, problems[0][0], problems[0][1])
        err.args = ("\n".join(lines),)
        err.problems = lines
        raise err


def _check_lengths(world: World, problems: list) -> None:
    def length(field, value):
        if not MIN_LENGTH_M <= value <= MAX_LENGTH_M:
            problems.append(
                (field, f"{value:g} m is not a plausible length (allowed {MIN_LENGTH_M:g}..{MAX_LENGTH_M:g} m)")
            )

    for i, s in enumerate(world.spaces):
        length(f"spaces[{i}] ({s.name}).size x", s.max[0] - s.min[0])
        length(f"spaces[{i}] ({s.name}).size y", s.max[1] - s.min[1])
        length(f"spaces[{i}] ({s.name}).height", s.height)
    for name, m in world.materials:
        if m.texture != "none":
            length(f"materials.{name}.texture_size", m.texture_size)
    for i, obj in enumerate(world.objects):
        if obj.type in TYPES:
            for axis, v in zip("wdh", object_size(obj)):
                length(f"objects[{i}] ({obj.name}).size {axis}", v)
            if obj.z is not None and not -MAX_LENGTH_M <= obj.z <= MAX_LENGTH_M:
                length(f"objects[{i}] ({obj.name}).z", obj.z)
    if world.survey is not None:
        length("survey.pitch", world.survey.pitch)


def _check_overlaps(world: World, problems: list) -> None:
    """Spec objects placed twice: identical, or of one type and sharing most of the smaller
    one's volume; and objects based at or above their space's ceiling."""
    boxes = []
    for i, obj in enumerate(world.objects):
        if obj.type not in TYPES:
            continue
        space = next((sp for sp in world.spaces if sp.contains(*obj.position)), None)
        ceiling = space.height if space is not None else max(sp.height for sp in world.spaces)
        w, d, h = object_size(obj)
        c, s_ = abs(np.cos(np.radians(obj.facing))), abs(np.sin(np.radians(obj.facing)))
        hx, hy = (w * c + d * s_) / 2, (w * s_ + d * c) / 2
        z0 = base_height(obj, ceiling)
        if space is not None and not space.outdoor and z0 >= ceiling:
            problems.append(
                (
                    f"objects[{i}] ({obj.name}).z",
                    f"{z0:g} m puts it at or above the ceiling of {space.name!r} ({ceiling:g} m)",
                )
            )
        elif space is not None and not space.outdoor and z0 + h > ceiling + CEILING_TOLERANCE:
            problems.append(
                (
                    f"objects[{i}] ({obj.name}).size",
                    f"its top at {z0 + h:g} m is above the ceiling of {space.name!r} ({ceiling:g} m)",
                )
            )
        lo = np.array([obj.position[0] - hx, obj.position[1] - hy, z0])
        boxes.append((i, obj, lo, lo + np.array([2 * hx, 2 * hy, h])))
    found = 0
    for a in range(len(boxes)):
        i, oi, lo_i, hi_i = boxes[a]
        for j, oj, lo_j, hi_j in boxes[a + 1 :]:
            inter = np.clip(np.minimum(hi_i, hi_j) - np.maximum(lo_i, lo_j), 0.0, None).prod()
            if inter <= 0:
                continue
            smaller = min((hi_i - lo_i).prod(), (hi_j - lo_j).prod())
            same = (oi.type, oi.position, oi.facing, object_size(oi)) == (
                oj.type,
                oj.position,
                oj.facing,
                object_size(oj),
            )
            # a bench under a tree's canopy or a box on a bench overlaps by design; two pieces of one
            # type, or two solid pieces, in one place do not
            alike = oi.type == oj.type or (oi.type in SOLID and oj.type in SOLID)
            if same or (alike and inter > MAX_OVERLAP * smaller):
                found += 1
                if found <= SHOWN:
                    what = "is identical to" if same else f"shares {inter / smaller:.0%} of its volume with"
                    problems.append(
                        (f"objects[{j}] ({oj.name})", f"{what} objects[{i}] ({oi.name}): one object placed twice?")
                    )
    if found > SHOWN:
        problems.append(("objects", f"... and {found - SHOWN} more overlapping pairs"))
    for a, sa in enumerate(world.spaces):
        for sb in world.spaces[:a]:
            w = min(sa.max[0], sb.max[0]) - max(sa.min[0], sb.min[0])
            d = min(sa.max[1], sb.max[1]) - max(sa.min[1], sb.min[1])
            if w > 1e-6 and d > 1e-6:
                problems.append((f"spaces[{a}] ({sa.name})", f"overlaps space {sb.name!r} by {w:g} x {d:g} m"))


def _check_rigs(world: World, problems: list) -> None:
    """A rail rig must reach every node of its region and stand on carts under the camera."""
    from worlds import rig

    survey = world.survey
    for i, g in enumerate(survey.regions):
        if g.rig != "rail":
            continue
        field = f"survey.regions[{i}] ({g.name}).rig"
        centre = rig.track_centre(survey, g)
        reach = max(abs(survey.origin[0] + (p - 1) * survey.pitch - centre) for p in g.points)
        if reach > rig.half_reach() + 1e-9:
            problems.append(
                (
                    field,
                    f"'rail': points {g.points[0]}-{g.points[1]} reach {reach:.3f} m from the track's centre; "
                    f"the {rig.BEAM_LENGTH_M} m track carries the camera at most {rig.half_reach():.3f} m either side",
                )
            )
        try:
            rig.rail_parts(world.camera_height, survey.pitch)
        except rig.RigError as exc:
            problems.append((field, f"'rail': {exc}"))


def _check_survey(world: World, problems: list) -> None:
    regions = world.survey.regions
    # pairs of rectangles, not node by node: a region of 490,000 nodes is checked at once
    for i, g in enumerate(regions):
        for h in regions[:i]:
            t, p = max(g.transects[0], h.transects[0]), max(g.points[0], h.points[0])
            if t <= min(g.transects[1], h.transects[1]) and p <= min(g.points[1], h.points[1]):
                where = f"overlaps region {h.name!r} at transect {t}, point {p}"
                problems.append((f"survey.regions[{i}] ({g.name})", where))
                return
    _check_rigs(world, problems)
    lattice = survey_grid(world)
    xy = lattice.xy
    inside = in_world_many(world, xy)
    outside = np.flatnonzero(~inside)
    for k in outside[:SHOWN]:
        problems.append(
            (
                "survey",
                f"node (transect {lattice.transects[k]}, point {lattice.points[k]}) at "
                f"[{xy[k, 0]:.3f}, {xy[k, 1]:.3f}] is outside every space",
            )
        )
    if len(outside) > SHOWN:
        problems.append(
            (
                "survey",
                f"... and {len(outside) - SHOWN} more nodes outside every space ({len(outside)} of {len(lattice)})",
            )
        )
    z = world.camera_height
    clearance = node_clearance(world)
    points = np.column_stack([xy, np.full(len(xy), z)])
    by_x = np.argsort(xy[:, 0], kind="stable")
    xs = xy[by_x, 0]
    for part in world_parts(world):
        # only the nodes within the part's reach are tested, found in the nodes sorted by x
        reach = float(np.hypot(*part.size[:2])) / 2 + max(part.size) + clearance
        near = by_x[np.searchsorted(xs, part.center[0] - reach) : np.searchsorted(xs, part.center[0] + reach, "right")]
        near = near[np.abs(xy[near, 1] - part.center[1]) <= reach]
        hits = np.sort(near[part.contains_many(points[near], clearance) & inside[near]])
        for k in hits[:3]:
            problems.append(
                (
                    "survey",
                    f"node (transect {lattice.transects[k]}, point {lattice.points[k]}) at "
                    f"[{xy[k, 0]:.3f}, {xy[k, 1]:.3f}, {z}] collides with {part.name} "
                    f"(within {clearance:g} m)",
                )
            )
