"""Reading one world spec's tables: a reader that checks every key and type and names the field
of any error, and the parser of each kind of entry (materials, spaces, objects, lamps, daylight,
conditions, survey regions, meshes, trajectories, clutter)."""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import re
from pathlib import Path
from typing import Any

from worlds.spec import (
    ASSETS_DIR,
    MAX_LIGHT_INTENSITY,
    MAX_REPEAT_COUNT,
    MAX_SURVEY_NODES,
    RIGS,
    SIDES,
    TEXTURES,
    UNITS,
    ClutterArea,
    ClutterZone,
    Condition,
    Daylight,
    Light,
    Material,
    Mesh,
    Object,
    Opening,
    Region,
    Space,
    Survey,
    Trajectory,
    WorldSpecError,
)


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


def _file_sha256(path: Path) -> str:
    """A file's SHA-256, read a piece at a time (a mesh file may be a gigabyte)."""
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def _mesh(r: _Reader) -> Mesh:
    from worlds.meshfile import FORMATS

    file = r.str("file", required=True)
    path = _mesh_path(r, file)
    color = r._get("color", "file", False)[0]
    m = Mesh(
        name=r.str("name", required=True),
        file=file,
        sha256=_file_sha256(path),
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
