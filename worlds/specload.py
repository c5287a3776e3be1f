"""A world from a spec: the whole spec checked (``world_from_dict``), spec files read and the specs
they extend merged (``load_world_file``, ``explain_extends``), and a world rebuilt from a
survey file's record (``world_from_record``)."""

from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

from worlds.conditions import apply_condition
from worlds.spec import (
    GRAYS,
    MAX_CLUTTER_OBJECTS,
    MAX_MESHES,
    MAX_SPEC_BYTES,
    World,
    WorldSpecError,
)
from worlds.specread import (
    MAX_CONDITIONS,
    _ambient,
    _area,
    _condition,
    _daylight,
    _lights,
    _material,
    _mesh,
    _object,
    _Reader,
    _repeat,
    _space,
    _survey,
    _trajectory,
    _world_name,
    _zone,
)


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
MAX_EXTENDS_DEPTH = 32  # specs in one extends chain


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
    if len(chain) >= MAX_EXTENDS_DEPTH:
        top = chain[0] if chain else str(path)
        raise WorldSpecError(
            top,
            "extends",
            f"its chain of specs that extend one another is deeper than {MAX_EXTENDS_DEPTH} "
            f"(worlds.specload.MAX_EXTENDS_DEPTH), at {path.name}; a world extends a few specs, not thousands",
        )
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
    """The World whose ``to_dict()`` is ``record`` (as a survey file stores it), rebuilt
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
