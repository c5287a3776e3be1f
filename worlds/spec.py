"""The world spec: a frozen, validated description of a world, read from TOML.

A spec holds spaces (axis-aligned rooms, corridors or outdoor strips with wall openings),
furniture of parametric types, materials, lights, survey regions on the 0.127 m lattice,
trajectories, clutter zones with a clutter level in [0, 1], and a seed. Parsing checks every
key and type; ``worlds.check.check_world`` adds the geometric checks.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import tomllib
from pathlib import Path
from typing import Any

SIDES = ("north", "south", "east", "west")
RIGS = ("none", "rail")  # what carries the camera through a survey region (worlds.rig)
TEXTURES = ("none", "noise", "wood", "books", "stripes", "brick", "concrete", "tiles", "carpet", "paper", "photo")
ASSETS_DIR = Path(__file__).resolve().parents[1] / "assets"  # photographic textures (assets/README.md)


# Limits on what one spec may ask for (worlds/README.md lists them): beyond them a typo, not a
# world, is the likelier cause, and the work would run for minutes or exhaust memory.
MAX_SPEC_BYTES = 1_000_000  # a spec file (and each file it extends)
MAX_REPEAT_COUNT = 10_000  # copies one [[repeat]] or [[lights]] entry makes
MAX_CLUTTER_OBJECTS = 5_000  # [clutter] max_objects
MAX_LIGHT_INTENSITY = 100.0  # a lamp's nominal intensity (the lab's are 0.14-0.3): above it, a typo
MAX_SURVEY_NODES = 500_000  # nodes over all survey regions (the paper's whole survey: 2,816)
MAX_MESHES = 64  # [[meshes]] entries in one world
GRAYS = ("luminance", "green")  # the camera's gray: Rec. 601 luminance, or the green channel alone
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}  # a mesh file's length unit


class WorldSpecError(ValueError):
    """A spec problem, naming the file, the field, the value and what is allowed."""

    def __init__(self, source: str, field: str, message: str):
        super().__init__(f"{source}: {field}: {message}")
        self.source, self.field = source, field


@dataclasses.dataclass(frozen=True)
class Material:
    color: tuple[float, float, float]
    texture: str = "none"
    texture_size: float = 1.0  # metres per texture repeat
    contrast: float = 0.35
    emission: float = 0.0
    slope: float = 2.0  # power-spectrum slope of the noise in procedural textures (natural scenes: ~2)
    image: str = ""  # texture = "photo": the name of a PNG in assets/


@dataclasses.dataclass(frozen=True)
class Opening:
    wall: str
    start: float  # metres along the wall from its west (north/south walls) or south end
    width: float
    top: float
    bottom: float = 0.0


@dataclasses.dataclass(frozen=True)
class Space:
    name: str
    min: tuple[float, float]
    max: tuple[float, float]
    height: float
    wall_material: str
    floor_material: str
    ceiling_material: str = ""
    wall_thickness: float = 0.2
    walls: tuple[str, ...] = SIDES
    openings: tuple[Opening, ...] = ()
    outdoor: bool = False
    apron: float = 40.0  # outdoor: metres of ground beyond the space's edges (0: the ground ends at them)

    def wall_length(self, side: str) -> float:
        """Interior length of a wall: x extent for the north and south walls, y for east and west."""
        return (self.max[0] - self.min[0]) if side in ("north", "south") else (self.max[1] - self.min[1])

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        return (self.min[0] + margin <= x <= self.max[0] - margin) and (
            self.min[1] + margin <= y <= self.max[1] - margin
        )


@dataclasses.dataclass(frozen=True)
class Object:
    type: str
    name: str
    position: tuple[float, float]
    facing: float = 0.0  # compass bearing the object's front faces
    size: tuple[float, float, float] | None = None  # width, depth, height; None: the type's default
    z: float | None = None  # base height; None: the type's default (floor, wall or ceiling mount)
    material: str = ""
    params: tuple[tuple[str, float], ...] = ()
    structural: bool = True  # False for clutter; perturbations move only non-structural objects

    def param(self, key: str, default: float) -> float:
        return dict(self.params).get(key, default)


@dataclasses.dataclass(frozen=True)
class Light:
    position: tuple[float, float, float]
    intensity: float = 0.5
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    beam: str = "down"  # "down": a ceiling luminaire, Lambertian, nothing above the horizontal; "omni": a bare lamp
    group: str = ""  # the bank it belongs to, as conditions switch and dim it ("" : none)


@dataclasses.dataclass(frozen=True)
class Daylight:
    """The sun and sky outside a world's windows (``worlds.daylight``): where the world lies,
    how it is turned, and how strong a clear sky's light is; ``apertures`` are the window or
    door objects daylight comes in through."""

    latitude: float = 35.2  # degrees north: Norman, Oklahoma, where the paper's lab is
    north: float = 0.0  # compass bearing of the world's +y axis
    day: int = 172  # day of the year (172: the June solstice)
    sun: float = 6.0  # direct normal irradiance of the sun at the zenith, in the lamps' units
    sky: float = 0.1  # diffuse sky over direct normal irradiance (ASHRAE clear sky: about 0.06-0.14)
    apertures: tuple[str, ...] = ()


@dataclasses.dataclass(frozen=True)
class Condition:
    """A named change of a world's light (``worlds.conditions``): lamp groups off or dimmed,
    the lamps' colour temperature, and daylight at an hour of the day (local solar time; None:
    no daylight, as the base world)."""

    name: str
    lamps_off: tuple[str, ...] = ()
    dim: tuple[tuple[str, float], ...] = ()  # (group, factor); group "*" is every lamp
    color_temperature: float | None = None  # kelvin; None: the lamps' own colour
    hour: float | None = None
    day: int | None = None  # overrides the daylight's day of the year


@dataclasses.dataclass(frozen=True)
class Sun:
    """The sun of an applied condition: compass azimuth and elevation (degrees) in the world's
    frame, direct normal irradiance and the diffuse sky's irradiance on a vertical aperture."""

    azimuth: float
    elevation: float
    direct: float
    sky: float


@dataclasses.dataclass(frozen=True)
class Region:
    name: str
    transects: tuple[int, int]  # first, last (inclusive, 1-based)
    points: tuple[int, int]
    rig: str = "none"  # the camera's support in view at these nodes (worlds.rig): "none" or "rail"
    track_point: int | None = None  # the point the rig's track is centred on; None: the region's middle point


@dataclasses.dataclass(frozen=True)
class Survey:
    origin: tuple[float, float]  # position of (transect 1, point 1)
    regions: tuple[Region, ...]
    pitch: float = 0.127


@dataclasses.dataclass(frozen=True)
class Mesh:
    """A triangle mesh read from a file (``worlds.meshfile``): scaled by ``units``, turned ``yaw``
    compass degrees about the origin, then moved by ``offset``; each triangle coloured by the
    file (or ``color``), times ``tint``. ``sha256`` is the file's, so a spec's hash follows its
    data; ``path`` (the file as found) is where it was read and is not part of the spec."""

    name: str
    file: str  # as the spec gives it: relative to the spec's folder, absolute, or with ${VARIABLES}
    sha256: str
    format: str = "auto"
    units: str = "m"
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    color: tuple[float, float, float] | None = None
    tint: tuple[float, float, float] = (1.0, 1.0, 1.0)
    path: str = ""

    @property
    def scale(self) -> float:
        return UNITS[self.units]


@dataclasses.dataclass(frozen=True)
class Trajectory:
    name: str
    waypoints: tuple[tuple[float, float], ...]


@dataclasses.dataclass(frozen=True)
class ClutterZone:
    space: str
    side: str
    start: float
    stop: float
    depth: float = 0.6


@dataclasses.dataclass(frozen=True)
class ClutterArea:
    """A floor rectangle for low free-standing clutter (kept below the camera)."""

    space: str
    min: tuple[float, float]
    max: tuple[float, float]


@dataclasses.dataclass(frozen=True)
class World:
    name: str
    spaces: tuple[Space, ...]
    materials: tuple[tuple[str, Material], ...]
    description: str = ""
    seed: int = 0
    clutter: float = 0.0
    max_clutter: int = 0
    dressing: float = 0.0
    surface_detail: float = 0.0  # contrast of the fine grain on plain-coloured parts; 0: flat colour
    light_falloff: float = 1.5  # metres at which a light's reach is its nominal intensity; 0: no fall-off
    shadows: bool = False
    camera_height: float = 1.28
    ambient: float | str = "room"  # uniform light; "room": the rooms' inter-reflected light (worlds.lighting)
    sky_color: tuple[float, float, float] = (0.75, 0.85, 0.95)
    sky_zenith: tuple[float, float, float] | None = None  # a sky graded from sky_color (horizon) to this
    gray: str = "luminance"  # how the camera's gray is made from colour: "luminance", or "green" (one channel)
    objects: tuple[Object, ...] = ()
    meshes: tuple[Mesh, ...] = ()
    lights: tuple[Light, ...] = ()
    survey: Survey | None = None
    trajectories: tuple[Trajectory, ...] = ()
    clutter_zones: tuple[ClutterZone, ...] = ()
    clutter_areas: tuple[ClutterArea, ...] = ()
    daylight: Daylight | None = None
    conditions: tuple[Condition, ...] = ()
    condition: str = ""  # the condition this world is under ("": its base light)
    sun: Sun | None = None  # the applied condition's sun, when it has daylight
    source: str = "<spec>"

    def material(self, name: str) -> Material:
        return dict(self.materials)[name]

    def space(self, name: str) -> Space:
        for s in self.spaces:
            if s.name == name:
                return s
        raise KeyError(name)

    def to_dict(self) -> dict:
        """A plain, JSON-ready dict of the spec (without its source path)."""
        data = _plain(dataclasses.asdict(self))
        data.pop("source")
        for mesh in data["meshes"]:
            mesh.pop("path")  # where the file lies here: the same data elsewhere is the same world
        return data

    def spec_hash(self) -> str:
        """SHA-256 of the canonical JSON of the spec: equal specs, equal hashes."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()

    def replace(self, **changes) -> "World":
        return dataclasses.replace(self, **changes)


def _plain(value):
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


# ---------------------------------------------------------------- parsing


class _Reader:
    """Typed access to one TOML table; every key must be consumed or it is reported unknown."""

    def __init__(self, source: str, path: str, table: Any):
        if not isinstance(table, dict):
            raise WorldSpecError(
                source, path or "(top level)", f"must be a table; got {type(table).__name__} {table!r}"
            )
        self.source, self.path, self.table, self.used = source, path, table, set()

    def field(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, message: str) -> WorldSpecError:
        return WorldSpecError(self.source, self.field(key), message)

    def _get(self, key, default, required):
        self.used.add(key)
        if key not in self.table:
            if required:
                raise self.error(key, "is required")
            return default, False
        return self.table[key], True

    def str(self, key, default=None, *, required=False, choices=None) -> str:
        value, present = self._get(key, default, required)
        if present:
            if not isinstance(value, str):
                raise self.error(key, f"must be a string; got {value!r}")
            if choices is not None and value not in choices:
                raise self.error(key, f"{value!r} is not allowed; choose one of: {', '.join(choices)}")
        return value

    def bool(self, key, default=False) -> bool:
        value, present = self._get(key, default, False)
        if present and not isinstance(value, bool):
            raise self.error(key, f"must be true or false; got {value!r}")
        return value

    def int(self, key, default=None, *, required=False, minimum=None, maximum=None, limit: str = "") -> int:
        value, present = self._get(key, default, required)
        if present:
            if isinstance(value, bool) or not isinstance(value, int):
                raise self.error(key, f"must be an integer; got {value!r}")
            if minimum is not None and value < minimum:
                raise self.error(key, f"{value} is below the minimum {minimum}")
            if maximum is not None and value > maximum:
                raise self.error(key, f"{value} is above the limit {maximum}" + (f" ({limit})" if limit else ""))
        return value

    def float(self, key, default=None, *, required=False, minimum=None, maximum=None, positive=False) -> float:
        value, present = self._get(key, default, required)
        if not present:
            return value
        value = self._number(key, value)
        if positive and not value > 0:
            raise self.error(key, f"{value} must be positive")
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            raise self.error(key, f"{value} is out of range; allowed: {minimum}..{maximum}")
        return value

    def _number(self, key, value) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(key, f"must be a number; got {value!r}")
        return float(value)

    def vec(self, key, n, default=None, *, required=False, positive=False, unit=False):
        value, present = self._get(key, default, required)
        if not present:
            return value
        if not isinstance(value, list) or len(value) != n:
            raise self.error(key, f"must be a list of {n} numbers; got {value!r}")
        out = tuple(self._number(key, v) for v in value)
        if positive and not all(v > 0 for v in out):
            raise self.error(key, f"{list(out)} must be positive in every component")
        if unit and not all(0 <= v <= 1 for v in out):
            raise self.error(key, f"{list(out)} must lie in [0, 1] in every component")
        return out

    def tables(self, key) -> list["_Reader"]:
        value, present = self._get(key, [], False)
        if not present:
            return []
        if not isinstance(value, list):
            raise self.error(key, f"must be an array of tables ([[{key}]]); got {value!r}")
        return [_Reader(self.source, f"{self.field(key)}[{i}]", item) for i, item in enumerate(value)]

    def table_of(self, key) -> "_Reader | None":
        value, present = self._get(key, None, False)
        return _Reader(self.source, self.field(key), value) if present else None

    def finish(self) -> None:
        unknown = sorted(set(self.table) - self.used)
        if unknown:
            raise WorldSpecError(
                self.source, self.field(unknown[0]), f"unknown key (allowed here: {', '.join(sorted(self.used))})"
            )


def _material(r: _Reader) -> Material:
    m = Material(
        color=r.vec("color", 3, required=True, unit=True),
        texture=r.str("texture", "none", choices=TEXTURES),
        texture_size=r.float("texture_size", 1.0, positive=True),
        contrast=r.float("contrast", 0.35, minimum=0.0, maximum=1.0),
        emission=r.float("emission", 0.0, minimum=0.0, maximum=1.0),
        slope=r.float("slope", 2.0, minimum=0.0, maximum=4.0),
        image=r.str("image", ""),
    )
    r.finish()
    if m.texture == "photo":
        names = sorted(p.stem for p in ASSETS_DIR.glob("*.png"))
        if m.image not in names:
            raise r.error("image", f"{m.image!r} is not a photographic texture; choose one of: {', '.join(names)}")
    elif m.image:
        raise r.error("image", 'is only for texture = "photo"')
    return m


def _opening(r: _Reader) -> Opening:
    o = Opening(
        wall=r.str("wall", required=True, choices=SIDES),
        start=r.float("start", required=True, minimum=0.0),
        width=r.float("width", required=True, positive=True),
        top=r.float("top", required=True, positive=True),
        bottom=r.float("bottom", 0.0, minimum=0.0),
    )
    r.finish()
    if o.bottom >= o.top:
        raise r.error("top", f"{o.top} must be above bottom {o.bottom}")
    return o


def _space(r: _Reader) -> Space:
    walls = r._get("walls", list(SIDES), False)[0]
    if not isinstance(walls, list) or any(w not in SIDES for w in walls):
        raise r.error("walls", f"{walls!r} must be a list of sides from: {', '.join(SIDES)}")
    s = Space(
        name=r.str("name", required=True),
        min=r.vec("min", 2, required=True),
        max=r.vec("max", 2, required=True),
        height=r.float("height", required=True, positive=True),
        wall_material=r.str("wall_material", required=True),
        floor_material=r.str("floor_material", required=True),
        ceiling_material=r.str("ceiling_material", ""),
        wall_thickness=r.float("wall_thickness", 0.2, positive=True),
        walls=tuple(walls),
        openings=tuple(_opening(o) for o in r.tables("openings")),
        outdoor=r.bool("outdoor", False),
        apron=r.float("apron", 40.0, minimum=0.0, maximum=1000.0),
    )
    r.finish()
    if "apron" in r.table and not s.outdoor:
        raise r.error("apron", "is only for an outdoor space (outdoor = true)")
    if not (s.max[0] > s.min[0] and s.max[1] > s.min[1]):
        raise r.error("max", f"{list(s.max)} must exceed min {list(s.min)} in x and y (a positive size)")
    if not s.outdoor and not s.ceiling_material:
        raise r.error("ceiling_material", "is required for an indoor space")
    return s


def _object(r: _Reader, *, name_default: str | None = None) -> Object:
    params = r.table_of("params")
    pairs = ()
    if params is not None:
        pairs = tuple(sorted((k, params.float(k, required=True)) for k in list(params.table)))
        params.finish()
    o = Object(
        type=r.str("type", required=True),
        name=r.str("name", name_default, required=name_default is None),
        position=r.vec("position", 2, required=True),
        facing=r.float("facing", 0.0, minimum=0.0, maximum=360.0),
        size=r.vec("size", 3, None, positive=True),
        z=r.float("z", None, minimum=0.0),
        material=r.str("material", ""),
        params=pairs,
    )
    r.finish()
    return o


def _repeat(r: _Reader) -> list[Object]:
    template = r.table_of("object")
    if template is None:
        raise r.error("object", "is required (the object to repeat)")
    step = r.vec("step", 2, required=True)
    count = r.int("count", required=True, minimum=1, maximum=MAX_REPEAT_COUNT, limit="worlds.spec.MAX_REPEAT_COUNT")
    r.finish()
    base = _object(template)
    return [
        dataclasses.replace(
            base, name=f"{base.name}_{k + 1}", position=(base.position[0] + k * step[0], base.position[1] + k * step[1])
        )
        for k in range(count)
    ]


def _lights(r: _Reader) -> list[Light]:
    """One light, or ``count`` of them ``step`` metres apart."""
    li = Light(
        position=r.vec("position", 3, required=True),
        intensity=r.float("intensity", 0.5, minimum=0.0, maximum=MAX_LIGHT_INTENSITY),
        color=r.vec("color", 3, (1.0, 1.0, 1.0), unit=True),
        beam=r.str("beam", "down", choices=("down", "omni")),
        group=_group_name(r, "group", r.str("group", "")),
    )
    count = r.int("count", 1, minimum=1, maximum=MAX_REPEAT_COUNT, limit="worlds.spec.MAX_REPEAT_COUNT")
    step = r.vec("step", 3, (0.0, 0.0, 0.0))
    r.finish()
    return [dataclasses.replace(li, position=tuple(p + k * d for p, d in zip(li.position, step))) for k in range(count)]


_GROUP = re.compile(r"[A-Za-z0-9_-]{0,32}")
MAX_CONDITIONS = 64


def _group_name(r: _Reader, key: str, value: str) -> str:
    if not _GROUP.fullmatch(value) or value == "*":
        raise r.error(key, f"{value!r} must be a lamp group name: up to 32 letters, digits, '_' or '-'")
    return value


def _daylight(r: _Reader) -> Daylight:
    d = Daylight(
        latitude=r.float("latitude", 35.2, minimum=-90.0, maximum=90.0),
        north=r.float("north", 0.0, minimum=-360.0, maximum=360.0),
        day=r.int("day", 172, minimum=1, maximum=366),
        sun=r.float("sun", 6.0, minimum=0.0, maximum=MAX_LIGHT_INTENSITY),
        sky=r.float("sky", 0.1, minimum=0.0, maximum=1.0),
        apertures=tuple(_names(r, "apertures")),
    )
    r.finish()
    return d


def _names(r: _Reader, key: str) -> list[str]:
    value, _ = r._get(key, [], False)
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise r.error(key, f"must be a list of names; got {value!r}")
    return value


def _condition(r: _Reader) -> Condition:
    name = r.str("name", required=True)
    if not _NAME.fullmatch(name):
        raise r.error("name", f"{name!r} must be a plain name: letters, digits, '_', '-' or '.'")
    dim_value, present = r._get("dim", {}, False)
    if isinstance(dim_value, (int, float)) and not isinstance(dim_value, bool):
        dim_value = {"*": dim_value}
    if not isinstance(dim_value, dict):
        raise r.error("dim", f"must be a factor 0..1 for every lamp, or a table of group = factor; got {dim_value!r}")
    dim_reader = _Reader(r.source, r.field("dim"), dim_value)
    dim = tuple((g, dim_reader.float(g, minimum=0.0, maximum=1.0)) for g in sorted(dim_value))
    c = Condition(
        name=name,
        lamps_off=tuple(_names(r, "lamps_off")),
        dim=dim,
        color_temperature=r.float("color_temperature", None, minimum=1000.0, maximum=40000.0),
        hour=r.float("hour", None, minimum=0.0, maximum=24.0),
        day=r.int("day", None, minimum=1, maximum=366),
    )
    r.finish()
    return c


def _ambient(r: _Reader) -> float | str:
    """``ambient``: "room" (the split-flux estimate of the rooms' inter-reflected light) or a
    uniform level 0..1 (an outdoor world's sky light, or a chosen value)."""
    value, _ = r._get("ambient", "room", False)
    if isinstance(value, str):
        if value != "room":
            raise r.error("ambient", f'{value!r} is not allowed; give "room" or a number 0..1')
        return value
    return r.float("ambient", minimum=0.0, maximum=1.0)


def _region(r: _Reader) -> Region:
    def span(key):
        value = r._get(key, None, True)[0]
        if (
            not isinstance(value, list)
            or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, int) for v in value)
            or value[0] < 1
            or value[1] < value[0]
        ):
            raise r.error(key, f"{value!r} must be [first, last]: whole numbers, 1-based, first <= last")
        return (value[0], value[1])

    g = Region(
        name=r.str("name", required=True),
        transects=span("transects"),
        points=span("points"),
        rig=r.str("rig", "none", choices=RIGS),
        track_point=r.int("track_point", None, minimum=1),
    )
    r.finish()
    return g


def _survey(r: _Reader) -> Survey:
    s = Survey(
        origin=r.vec("origin", 2, required=True),
        regions=tuple(_region(g) for g in r.tables("regions")),
        pitch=r.float("pitch", 0.127, positive=True),
    )
    r.finish()
    if not s.regions:
        raise r.error("regions", "must list at least one region ([[survey.regions]])")
    nodes = sum((g.transects[1] - g.transects[0] + 1) * (g.points[1] - g.points[0] + 1) for g in s.regions)
    if nodes > MAX_SURVEY_NODES:
        raise r.error(
            "regions", f"ask for {nodes:,} nodes, above the limit {MAX_SURVEY_NODES:,} (worlds.spec.MAX_SURVEY_NODES)"
        )
    return s


_VARIABLE = re.compile(r"\$(\w+)|\$\{([^}]*)\}")


def _mesh_path(r: _Reader, file: str) -> Path:
    """The file a mesh entry names: ${VARIABLES} from the environment, ``~``, then relative to the
    spec's folder; a regular file within the size limit."""
    from worlds.meshfile import MAX_MESH_FILE_BYTES

    for match in _VARIABLE.finditer(file):
        name = match.group(1) or match.group(2)
        if not os.environ.get(name):
            raise r.error(
                "file",
                f"{file!r} needs the environment variable {name}, which is not set: set it to the folder "
                f"that holds the data (export {name}=/path/to/data)",
            )
    text = os.path.expanduser(os.path.expandvars(file))
    path = Path(text)
    if not path.is_absolute():
        spec = Path(r.source)
        path = (spec.parent if spec.suffix == ".toml" else Path.cwd()) / path
    if not path.is_file():
        raise r.error(
            "file", f"{file!r}: {path} " + ("does not exist" if not path.exists() else "is not a regular file")
        )
    size = path.stat().st_size
    if size > MAX_MESH_FILE_BYTES:
        raise r.error("file", f"{path} is {size:,} bytes, above the limit {MAX_MESH_FILE_BYTES:,}")
    return path


def _mesh(r: _Reader) -> Mesh:
    from worlds.meshfile import FORMATS

    file = r.str("file", required=True)
    path = _mesh_path(r, file)
    color = r._get("color", "file", False)[0]
    m = Mesh(
        name=r.str("name", required=True),
        file=file,
        sha256=hashlib.sha256(path.read_bytes()).hexdigest(),
        format=r.str("format", "auto", choices=FORMATS),
        units=r.str("units", "m", choices=tuple(UNITS)),
        offset=r.vec("offset", 3, (0.0, 0.0, 0.0)),
        yaw=r.float("yaw", 0.0, minimum=-360.0, maximum=360.0),
        color=None if color == "file" else r.vec("color", 3, unit=True),
        tint=r.vec("tint", 3, (1.0, 1.0, 1.0), unit=True),
        path=str(path),
    )
    r.finish()
    return m


def _trajectory(r: _Reader) -> Trajectory:
    pts = r._get("waypoints", None, True)[0]
    if not isinstance(pts, list) or len(pts) < 2 or not all(isinstance(p, list) and len(p) == 2 for p in pts):
        raise r.error("waypoints", f"must be a list of at least two [x, y] points; got {pts!r}")
    t = Trajectory(
        name=r.str("name", required=True),
        waypoints=tuple((r._number("waypoints", p[0]), r._number("waypoints", p[1])) for p in pts),
    )
    r.finish()
    return t


def _zone(r: _Reader) -> ClutterZone:
    z = ClutterZone(
        space=r.str("space", required=True),
        side=r.str("side", required=True, choices=SIDES),
        start=r.float("start", required=True),
        stop=r.float("stop", required=True),
        depth=r.float("depth", 0.6, positive=True),
    )
    r.finish()
    if z.stop <= z.start:
        raise r.error("stop", f"{z.stop} must exceed start {z.start}")
    return z


def _area(r: _Reader) -> ClutterArea:
    a = ClutterArea(
        space=r.str("space", required=True), min=r.vec("min", 2, required=True), max=r.vec("max", 2, required=True)
    )
    r.finish()
    if not (a.max[0] > a.min[0] and a.max[1] > a.min[1]):
        raise r.error("max", f"{list(a.max)} must exceed min {list(a.min)} in x and y")
    return a


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


def _world_name(r: "_Reader") -> str:
    """A world's name becomes file names (surveys, caches, sweep landscapes): a plain token."""
    name = r.str("name", required=True)
    if not _NAME.fullmatch(name) or ".." in name:
        raise r.error(
            "name",
            f"{name!r} must be a plain name: 1 to 64 letters, digits, '_', '-' or '.', starting with a letter "
            "or digit, no '..' (it names files)",
        )
    return name


def world_from_dict(data: dict, *, source: str = "<spec>") -> World:
    """Build a World from a parsed TOML dict; WorldSpecError names any bad field."""
    r = _Reader(source, "", data)
    mats = r.table_of("materials")
    materials = ()
    if mats is not None:
        materials = tuple((k, _material(_Reader(source, f"materials.{k}", mats.table[k]))) for k in sorted(mats.table))
        mats.used.update(mats.table)
    objects = [_object(o) for o in r.tables("objects")]
    for rep in r.tables("repeat"):
        objects.extend(_repeat(rep))
    clutter = r.table_of("clutter")
    level, max_objects, zones, areas = 0.0, 0, (), ()
    if clutter is not None:
        level = clutter.float("level", 0.0, minimum=0.0, maximum=1.0)
        max_objects = clutter.int(
            "max_objects", 0, minimum=0, maximum=MAX_CLUTTER_OBJECTS, limit="worlds.spec.MAX_CLUTTER_OBJECTS"
        )
        zones = tuple(_zone(z) for z in clutter.tables("zones"))
        areas = tuple(_area(a) for a in clutter.tables("areas"))
        clutter.finish()
    dressing_table = r.table_of("dressing")
    dressing = 0.0
    if dressing_table is not None:
        dressing = dressing_table.float("level", 0.0, minimum=0.0, maximum=1.0)
        dressing_table.finish()
    survey_table = r.table_of("survey")
    world = World(
        name=_world_name(r),
        description=r.str("description", ""),
        seed=r.int("seed", 0, minimum=0),
        camera_height=r.float("camera_height", 1.28, positive=True),
        ambient=_ambient(r),
        light_falloff=r.float("light_falloff", 1.5, minimum=0.0),
        shadows=r.bool("shadows", False),
        surface_detail=r.float("surface_detail", 0.0, minimum=0.0, maximum=0.8),
        sky_color=r.vec("sky_color", 3, (0.75, 0.85, 0.95), unit=True),
        sky_zenith=r.vec("sky_zenith", 3, None, unit=True),
        gray=r.str("gray", "luminance", choices=GRAYS),
        spaces=tuple(_space(s) for s in r.tables("spaces")),
        meshes=tuple(_mesh(m) for m in r.tables("meshes")),
        materials=materials,
        objects=tuple(objects),
        lights=tuple(light for table in r.tables("lights") for light in _lights(table)),
        survey=_survey(survey_table) if survey_table is not None else None,
        trajectories=tuple(_trajectory(t) for t in r.tables("trajectories")),
        clutter=level,
        max_clutter=max_objects,
        clutter_zones=zones,
        clutter_areas=areas,
        dressing=dressing,
        daylight=_daylight(daylight_table) if (daylight_table := r.table_of("daylight")) is not None else None,
        conditions=tuple(_condition(c) for c in r.tables("conditions")),
        source=source,
    )
    chosen = r.str("condition", "")
    r.finish()
    _check_conditions(world)
    if not world.spaces:
        raise WorldSpecError(
            source, "spaces", "a world needs at least one space ([[spaces]]; an outdoor one for a mesh's ground)"
        )
    if len(world.meshes) > MAX_MESHES:
        raise WorldSpecError(source, "meshes", f"{len(world.meshes)} entries; at most {MAX_MESHES}")
    names = [m.name for m in world.meshes]
    if len(set(names)) < len(names):
        raise WorldSpecError(source, "meshes", f"names must differ; got {names}")
    if chosen:
        from worlds.conditions import apply_condition

        world = apply_condition(world, chosen)
    return world


def _check_conditions(world: World) -> None:
    """Every condition names lamp groups the world has, and daylight only where the world says
    where the sun is and which objects let it in."""
    source = world.source
    if len(world.conditions) > MAX_CONDITIONS:
        raise WorldSpecError(source, "conditions", f"{len(world.conditions)} entries; at most {MAX_CONDITIONS}")
    names = [c.name for c in world.conditions]
    if len(set(names)) < len(names):
        raise WorldSpecError(source, "conditions", f"names must differ; got {names}")
    groups = sorted({li.group for li in world.lights if li.group})
    for k, c in enumerate(world.conditions):
        field = f"conditions[{k}] ({c.name})"
        for key, named in (("lamps_off", list(c.lamps_off)), ("dim", [g for g, _ in c.dim if g != "*"])):
            for g in named:
                if g not in groups:
                    raise WorldSpecError(
                        source,
                        f"{field}.{key}",
                        f"lamp group {g!r} does not exist; this world's groups: {', '.join(groups) or 'none'}",
                    )
        if (c.hour is not None or c.day is not None) and world.daylight is None:
            raise WorldSpecError(source, f"{field}.hour", "daylight needs the world's [daylight] table")
    if world.daylight is not None:
        objects = {o.name: o for o in world.objects}
        for a in world.daylight.apertures:
            if a not in objects or objects[a].type not in ("window", "door"):
                known = ", ".join(sorted(n for n, o in objects.items() if o.type in ("window", "door"))) or "none"
                raise WorldSpecError(
                    source, "daylight.apertures", f"{a!r} is not a window or door of this world (those: {known})"
                )


BUILTIN_DIR = Path(__file__).parent / "builtin"


def _spec_text(path: Path) -> str:
    """A spec file's text: a regular file (not a folder or a device), at most MAX_SPEC_BYTES,
    UTF-8 (a leading byte-order mark is allowed)."""
    try:
        if not path.exists():
            raise WorldSpecError(str(path), "(file)", "no such file")
        if not path.is_file():
            raise WorldSpecError(str(path), "(file)", "is not a regular file (a folder or a device)")
        size = path.stat().st_size
        if size > MAX_SPEC_BYTES:
            raise WorldSpecError(
                str(path),
                "(file)",
                f"is {size:,} bytes, above the limit {MAX_SPEC_BYTES:,} (worlds.spec.MAX_SPEC_BYTES)",
            )
        raw = path.read_bytes()
    except PermissionError:
        raise WorldSpecError(str(path), "(file)", "cannot be read (permission denied)") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise WorldSpecError(str(path), "(file)", f"is not UTF-8 text (byte {exc.start})") from None


def spec_files(path) -> tuple[Path, ...]:
    """A spec file and every file it extends, the file itself first: what reading it reads."""
    files: list[Path] = []
    _read_toml(Path(path), files=files)
    return tuple(files)


def _read_toml(
    path: Path,
    chain: tuple[str, ...] = (),
    root: Path | None = None,
    changes: list[str] | None = None,
    files: list[Path] | None = None,
) -> dict:
    """Parse a spec file, resolving ``extends`` (a built-in name, or a relative path inside the
    first spec's folder): this file is merged over that spec (``merge_spec``); ``changes``, if
    given, receives what each file changed, outermost last; ``files`` the files read."""
    root = root or path.resolve().parent
    if files is not None:
        files.append(path)
    try:
        data = tomllib.loads(_spec_text(path))
    except tomllib.TOMLDecodeError as exc:
        raise WorldSpecError(str(path), "(syntax)", f"not valid TOML: {exc}") from None
    except RecursionError:
        raise WorldSpecError(str(path), "(syntax)", "nests arrays or tables too deeply to be a world spec") from None
    base_name = data.pop("extends", None)
    if base_name is None:
        return data
    if not isinstance(base_name, str):
        raise WorldSpecError(str(path), "extends", f"must be a world name or a path; got {base_name!r}")
    base_path = BUILTIN_DIR / f"{base_name}.toml"
    if not (Path(base_name).name == base_name and base_path.is_file()):
        if Path(base_name).is_absolute():
            raise WorldSpecError(
                str(path),
                "extends",
                f"{base_name!r} is an absolute path; give a built-in name "
                "or a path relative to this spec, inside its folder",
            )
        base_path = path.parent / base_name
        if not base_path.resolve().is_relative_to(root) and not base_path.resolve().is_relative_to(BUILTIN_DIR):
            raise WorldSpecError(
                str(path),
                "extends",
                f"{base_name!r} leads outside the spec's folder {root}; give "
                "a built-in name or a path inside that folder",
            )
        if not base_path.exists():
            raise WorldSpecError(
                str(path),
                "extends",
                f"{base_name!r} is neither a built-in world "
                f"({', '.join(sorted(p.stem for p in BUILTIN_DIR.glob('*.toml')))}) "
                f"nor a file next to this spec ({base_path} does not exist)",
            )
    if str(base_path) in chain:
        raise WorldSpecError(str(path), "extends", f"{base_name!r} extends itself through {' -> '.join(chain)}")
    base = _read_toml(base_path, chain + (str(base_path),), root, changes, files)
    merged, made = merge_spec(base, data, source=str(path))
    if changes is not None:
        changes.extend(f"{path.name} over {base_name}: {line}" for line in made)
    return merged


def merge_spec(base: dict, child: dict, *, source: str = "<spec>") -> tuple[dict, list[str]]:
    """``child`` over ``base``, and what it changed. Tables merge key by key; a list of tables
    whose entries have names (objects, spaces, survey regions, ...) merges entry by entry: an
    entry named as one of the base's changes only the keys it gives (so `position` alone moves
    it), or replaces it whole with ``replace = true``, or deletes it with ``remove = true``; any
    other entry is added after the base's. Any other value replaces the base's, and so does every
    field the child lists in its top-level ``replace`` (``["survey.regions"]``: its own survey only)."""
    child = dict(child)
    whole = child.pop("replace", [])
    if not isinstance(whole, list) or not all(isinstance(f, str) for f in whole):
        raise WorldSpecError(
            source,
            "replace",
            f'must list the fields this spec replaces whole (e.g. ["survey.regions", "lights"]); got {whole!r}',
        )
    for name in whole:
        if _lookup(child, name) is None:
            raise WorldSpecError(source, "replace", f"{name!r} names no field this spec sets")
    changes: list[str] = []
    return _merge(base, child, "", source, changes, set(whole)), changes


def _lookup(table: dict, field: str):
    value = table
    for part in field.split("."):
        value = value.get(part) if isinstance(value, dict) else None
    return value


def _merge(old, new, field: str, source: str, changes: list[str], whole: set = frozenset()):
    if field in whole:
        changes.append(f"{field} replaced whole")
        return new
    if isinstance(old, dict) and isinstance(new, dict):
        out = dict(old)
        for key, value in new.items():
            out[key] = _merge(old.get(key), value, f"{field}.{key}" if field else key, source, changes, whole)
        return out
    if (
        isinstance(old, list)
        and isinstance(new, list)
        and old
        and all(isinstance(e, dict) for e in old)
        and all(isinstance(e, dict) for e in new)
    ):
        return _merge_entries(old, new, field, source, changes)
    if old is None:
        changes.append(f"{field} set to {_brief(new)}")
    elif old != new:
        changes.append(f"{field}: {_brief(old)} -> {_brief(new)}")
    return new


def _merge_entries(old: list, new: list, field: str, source: str, changes: list[str]) -> list:
    out = [dict(e) for e in old]
    index = {e["name"]: k for k, e in enumerate(out) if isinstance(e.get("name"), str)}
    gone = set()
    for entry in new:
        entry = dict(entry)
        name = entry.get("name")
        flags = {f: entry.pop(f) for f in ("remove", "replace") if f in entry}
        for flag, value in flags.items():
            if value is not True:
                raise WorldSpecError(source, f"{field}[{name}].{flag}", f"must be true when given; got {value!r}")
        if flags and name not in index:
            known = ", ".join(sorted(index)) or "none"
            raise WorldSpecError(
                source,
                f"{field}[{name}]",
                f"{'/'.join(flags)} names no entry of what this spec extends (its names: {known})",
            )
        if "remove" in flags:
            gone.add(index[name])
            changes.append(f"{field}: {name} removed")
        elif "replace" in flags:
            out[index[name]] = entry
            changes.append(f"{field}: {name} replaced")
        elif isinstance(name, str) and name in index:
            out[index[name]] = _merge(out[index[name]], entry, f"{field}[{name}]", source, changes)
        else:
            out.append(entry)
            changes.append(f"{field}: {name if isinstance(name, str) else 'an unnamed entry'} added")
    return [e for k, e in enumerate(out) if k not in gone]


def _brief(value) -> str:
    text = json.dumps(value, default=str)
    return text if len(text) <= 60 else text[:57] + "..."


def explain_extends(path: str | Path) -> list[str]:
    """What a spec file, and each spec it extends, changed of the one below it."""
    changes: list[str] = []
    p = Path(path)
    _read_toml(p, (str(p),), changes=changes)
    return changes


def load_world_file(path: str | Path) -> World:
    """Read and parse a TOML world spec (the structural checks run in ``check_world``)."""
    p = Path(path)
    return world_from_dict(_read_toml(p, (str(p),)), source=str(p))


def world_from_record(record: dict, *, source: str = "<record>") -> World:
    """The World whose ``to_dict()`` is ``record`` (as a landscape file stores it), rebuilt
    field by field; its meshes carry no ``path`` (the record leaves it out), so a mesh world
    rebuilt this way can be drawn as a plan of its parts but not rendered."""
    import types
    import typing

    def build(tp, value):
        if value is None:
            return None
        origin, args = typing.get_origin(tp), typing.get_args(tp)
        if dataclasses.is_dataclass(tp) and isinstance(value, dict):
            hints = typing.get_type_hints(tp)
            names = {f.name for f in dataclasses.fields(tp)}
            return tp(**{k: build(hints[k], v) for k, v in value.items() if k in names})
        if origin in (typing.Union, types.UnionType):
            for arg in args:
                if arg is type(None):
                    continue
                if (dataclasses.is_dataclass(arg) and isinstance(value, dict)) or (
                    typing.get_origin(arg) is tuple and isinstance(value, list)
                ):
                    return build(arg, value)
            return tuple(value) if isinstance(value, list) else value
        if origin is tuple and isinstance(value, list):
            if len(args) == 2 and args[1] is Ellipsis:
                return tuple(build(args[0], v) for v in value)
            return tuple(build(a, v) for a, v in zip(args, value))
        return value

    try:
        return build(World, {**record, "source": source})
    except (TypeError, KeyError) as exc:
        raise WorldSpecError(source, "world", f"is not a world record: {exc}") from None
