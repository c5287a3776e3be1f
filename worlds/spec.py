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
from pathlib import Path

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
