"""Sweep specs: a study's axes (worlds x clutter x seeds x sensor x tracker settings x routes x
starts) read from TOML, checked before any work, with the file, field and value in every error
(run by ``sim.sweep.engine``; their worlds made by ``sim.sweep.worlds``)."""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import math
import tomllib
from pathlib import Path

from scenefam.errors import ScenefamError
from sim.sweep.worlds import world_problem

BUILTIN_DIR = Path(__file__).resolve().parents[1] / "sweeps"
MAX_CELLS = 100_000  # tracking runs in one sweep: beyond it a typo is likelier than a study

# axis name -> (what each value must be, default when the spec leaves the axis out)
AXES = {
    "worlds": ("a built-in world name or a .toml spec path", None),
    "clutter": ("a clutter level from 0 to 1", None),
    "dressing": ("a dressing level from 0 to 1", None),
    "seeds": ("a whole number from 0 to 2**63 - 1 (the table's int64)", (0,)),
    "resolutions": ("a sensor side in pixels, 2 to the polar image's side", (20,)),
    "levels": ("a number of gray levels, 2 to 256", (10,)),
    "intervals": ("a rotation interval in whole degrees that divides 360", (2,)),
    "divisors": ("a threshold divisor >= 2", (4,)),
    "views": ("a number of considered views, 1 to 5", (5,)),
    "heading_policies": ("one of the tracker's heading policies", ("best_bearing",)),
    "edge_policies": ("one of the tracker's edge policies", ("stop",)),
    "reset_distances": ('a distance in metres beyond which the agent is put back on the route, or "never"', ("never",)),
    "models": ("a familiarity model's name, or a table {name = NAME, option = value, ...}", ("perfect_memory",)),
    "filters": ("one of the sensor's filters (scenefam.filters.FILTERS)", ("none",)),
    "conditions": (
        'a condition of every world ("" for its base light), or a table {condition = NAME, height = METRES}',
        ({"condition": "", "height": None},),
    ),
}
TOP_KEYS = ("name", "description", "max_steps", "axes", "region", "regions", "routes", "quick")


class SweepSpecError(ScenefamError, ValueError):
    """A sweep spec problem, naming the file, the field, the value and what is allowed."""

    def __init__(self, source: str, field: str, message: str):
        super().__init__(f"{source}: {field}: {message}")
        self.source, self.field = source, field


@dataclasses.dataclass(frozen=True)
class SweepRoute:
    name: str
    waypoints: tuple[tuple[int, int], ...]  # (transect, point)
    starts: tuple[tuple[int, int], ...]
    worlds: tuple[str, ...] = ()  # the worlds it is tracked in; () for every world of the sweep

    def applies_to(self, world: str) -> bool:
        return not self.worlds or world in self.worlds


@dataclasses.dataclass(frozen=True)
class Sweep:
    """A checked sweep. ``clutter`` and ``dressing`` hold None for "the world's own level"."""

    name: str
    description: str
    source: str
    worlds: tuple[str, ...]
    clutter: tuple[float | None, ...]
    dressing: tuple[float | None, ...]
    seeds: tuple[int, ...]
    resolutions: tuple[int, ...]
    levels: tuple[int, ...]
    intervals: tuple[int, ...]
    divisors: tuple[float, ...]
    views: tuple[int, ...]
    heading_policies: tuple[str, ...]
    edge_policies: tuple[str, ...]
    routes: tuple[SweepRoute, ...]
    region: tuple[tuple[int, int], tuple[int, int]] | None  # (transects, points) cut from each world's survey
    regions: tuple[tuple[str, tuple[tuple[int, int], tuple[int, int]]], ...] = ()  # per world, overriding region
    max_steps: int = 400
    models: tuple[dict, ...] = ({"name": "perfect_memory"},)  # each a FamiliarityModel.to_dict()
    filters: tuple[str, ...] = ("none",)
    reset_distances: tuple[float | str, ...] = ("never",)  # scenefam.tracking.Resets; "never": the paper's
    # Each: the condition and camera height (None: the world's) the views are tracked in; the
    # route is always learned in the world's base light at its own camera height.
    conditions: tuple[dict, ...] = ({"condition": "", "height": None},)

    def region_of(self, world: str):
        return dict(self.regions).get(world, self.region)

    def routes_of(self, world: str) -> tuple[SweepRoute, ...]:
        return tuple(r for r in self.routes if r.applies_to(world))

    def to_dict(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    def digest(self) -> str:
        record = {k: v for k, v in self.to_dict().items() if k not in ("source", "description")}
        return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()

    def n_runs(self) -> int:
        per_world = math.prod(len(getattr(self, a)) for a in AXES if a != "worlds")
        return per_world * sum(len(r.starts) for w in self.worlds for r in self.routes_of(w))


def builtin_sweeps() -> tuple[str, ...]:
    return tuple(sorted(p.stem for p in BUILTIN_DIR.glob("*.toml")))


def load_sweep(name_or_path, *, quick: bool = False):
    """A built-in sweep by name or a spec file by path; ``quick`` applies its ``[quick]`` table.
    A spec's ``kind`` is ``"lattice"`` (the default: a ``Sweep``), ``"live"`` (a
    ``sim.sweep.live_spec.LiveSweep``), ``"antroutes"`` (a
    ``sim.sweep.antroutes_spec.AntRoutesSweep``) or ``"models"`` (a
    ``sim.sweep.models_spec.ModelsSweep``)."""
    text = str(name_or_path)
    if text in builtin_sweeps():
        path, source = BUILTIN_DIR / f"{text}.toml", f"sim/sweeps/{text}.toml"
    else:
        path, source = Path(text), text
        if not path.is_file():
            close = difflib.get_close_matches(text, builtin_sweeps(), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise SweepSpecError(
                text, "sweep", f"neither a built-in sweep ({', '.join(builtin_sweeps())}) nor a file{hint}"
            )
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise SweepSpecError(source, "file", f"not valid UTF-8 TOML: {exc}") from None
    except RecursionError:
        raise SweepSpecError(source, "file", "nests arrays or tables too deeply to be a sweep spec") from None
    kind = data.get("kind", "lattice")
    if kind == "live":
        from sim.sweep.live_spec import live_sweep_from_dict

        return live_sweep_from_dict(data, source=source, quick=quick)
    if kind == "antroutes":
        from sim.sweep.antroutes_spec import antroutes_sweep_from_dict

        return antroutes_sweep_from_dict(data, source=source, quick=quick)
    if kind == "models":
        from sim.sweep.models_spec import models_sweep_from_dict

        return models_sweep_from_dict(data, source=source, quick=quick)
    if kind != "lattice":
        raise SweepSpecError(
            source, "kind", f"{kind!r} is not a kind of sweep; allowed: lattice, live, antroutes, models"
        )
    return sweep_from_dict({k: v for k, v in data.items() if k != "kind"}, source=source, quick=quick)


def sweep_from_dict(data: dict, *, source: str = "<sweep>", quick: bool = False) -> Sweep:
    """Check a parsed sweep spec (every axis value, the routes against each world's lattice)."""
    _known(source, "", data, TOP_KEYS)
    axes = dict(_table(source, "axes", data.get("axes", {})))
    region, regions = data.get("region"), dict(_table(source, "regions", data.get("regions", {})))
    if quick and "quick" in data:
        q = _table(source, "quick", data["quick"])
        _known(source, "quick.", q, ("axes", "region", "regions", "max_steps", "routes"))
        axes.update(_table(source, "quick.axes", q.get("axes", {})))
        region = q.get("region", region)
        regions.update(_table(source, "quick.regions", q.get("regions", {})))
        data = {
            **data,
            "max_steps": q.get("max_steps", data.get("max_steps", 400)),
            "routes": q.get("routes", data.get("routes")),
        }
    _known(source, "axes.", axes, tuple(AXES))
    if "worlds" not in axes:
        raise SweepSpecError(source, "axes.worlds", "is missing; name at least one world")
    values = {name: _axis(source, name, axes.get(name, default)) for name, (_, default) in AXES.items()}
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str) or not name:
        raise SweepSpecError(source, "name", f"{name!r} must be a non-empty string")
    max_steps = data.get("max_steps", 400)
    if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
        raise SweepSpecError(source, "max_steps", f"{max_steps!r} must be a whole number >= 1")
    sweep = Sweep(
        name=name,
        description=str(data.get("description", "")),
        source=source,
        routes=_routes(source, data.get("routes"), values["worlds"]),
        region=_region(source, "region", region),
        regions=tuple((w, _region(source, f"regions.{w}", r)) for w, r in sorted(regions.items())),
        max_steps=max_steps,
        **values,
    )
    if sweep.n_runs() > MAX_CELLS:
        raise SweepSpecError(
            source,
            "axes",
            f"asks for {sweep.n_runs():,} tracking runs, above the limit "
            f"{MAX_CELLS:,} (sim.sweep.spec.MAX_CELLS); split the study",
        )
    problem = world_problem(sweep)  # the worlds first: a renamed world is reported as itself, not by its region
    if problem is not None:
        raise SweepSpecError(sweep.source, *problem)
    unknown = [w for w in regions if w not in values["worlds"]]
    if unknown:
        raise SweepSpecError(
            source, f"regions.{unknown[0]}", f"is not one of axes.worlds ({', '.join(values['worlds'])})"
        )
    return sweep


def _known(source, prefix, table: dict, allowed) -> None:
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise SweepSpecError(source, f"{prefix}{key}", f"unknown key; allowed: {', '.join(allowed)}{hint}")


def _table(source, field, value) -> dict:
    if not isinstance(value, dict):
        raise SweepSpecError(source, field, f"must be a table; got {value!r}")
    return value


def _axis(source, name, values) -> tuple:
    field = f"axes.{name}"
    if values is None:
        return (None,)
    if not isinstance(values, (list, tuple)) or not values:
        raise SweepSpecError(source, field, f"{values!r} must be a non-empty list of values, each {AXES[name][0]}")
    if len(set(map(repr, values))) != len(values):
        raise SweepSpecError(source, field, f"{list(values)!r} repeats a value")
    return tuple(_value(source, f"{field}[{k}]", name, v) for k, v in enumerate(values))


def _value(source, field, axis, v):
    from scenefam import SensorConfig
    from scenefam.tracking import EDGE_POLICIES, HEADING_POLICIES

    def bad(allowed):
        return SweepSpecError(source, field, f"{v!r} is not allowed; each value must be {allowed}")

    number = isinstance(v, (int, float)) and not isinstance(v, bool)
    whole = isinstance(v, int) and not isinstance(v, bool)
    if axis == "worlds":
        if not isinstance(v, str) or not v:
            raise bad(AXES[axis][0])
        return v
    if axis in ("clutter", "dressing"):
        if not number or not 0 <= v <= 1:
            raise bad(AXES[axis][0])
        return float(v)
    if axis == "seeds":
        if not whole or not 0 <= v < 2**63:
            raise bad(AXES[axis][0])
        return v
    if axis == "resolutions":
        if not whole or not 2 <= v <= SensorConfig.polar_size:
            raise bad(f"a whole number of pixels from 2 to {SensorConfig.polar_size}")
        return v
    if axis == "levels":
        if not whole or not 2 <= v <= 256:
            raise bad(AXES[axis][0])
        return v
    if axis == "intervals":
        if not whole or v < 1 or 360 % v:
            raise bad(AXES[axis][0] + " (1, 2, 3, 4, 5, 6, 8, 9, 10, ...)")
        return v
    if axis == "divisors":
        if not number or not v >= 2:
            raise bad(AXES[axis][0])
        return float(v)
    if axis == "views":
        if not whole or not 1 <= v <= 5:
            raise bad(AXES[axis][0])
        return v
    if axis == "reset_distances":
        if v == "never":
            return v
        if not number or not 0 < v < math.inf:
            raise bad(AXES[axis][0])
        return float(v)
    if axis == "filters":
        from scenefam.filters import FILTERS

        if v not in FILTERS:
            raise bad(f"one of {', '.join(FILTERS)}")
        return v
    if axis == "conditions":
        entry = {"condition": v} if isinstance(v, str) else v
        if not isinstance(entry, dict):
            raise bad(AXES[axis][0])
        _known(source, f"{field}.", entry, ("condition", "height"))
        condition, height = entry.get("condition", ""), entry.get("height")
        if not isinstance(condition, str):
            raise SweepSpecError(source, f"{field}.condition", f"{condition!r} must be a condition's name")
        if height is not None and (
            isinstance(height, bool) or not isinstance(height, (int, float)) or not 0 < height < math.inf
        ):
            raise SweepSpecError(source, f"{field}.height", f"{height!r} must be a camera height in metres")
        return {"condition": condition, "height": None if height is None else float(height)}
    if axis == "models":
        from scenefam.models import make_model

        options = dict(v) if isinstance(v, dict) else {"name": v}
        try:
            return make_model(str(options.pop("name", "")), **options).to_dict()
        except (TypeError, ValueError) as exc:
            raise SweepSpecError(source, field, str(exc)) from None
    allowed = HEADING_POLICIES if axis == "heading_policies" else EDGE_POLICIES
    if v not in allowed:
        raise bad(f"one of {', '.join(allowed)}")
    return v


def _node(source, field, value) -> tuple[int, int]:
    if (
        not isinstance(value, (list, tuple))
        or len(value) != 2
        or not all(isinstance(x, int) and not isinstance(x, bool) for x in value)
    ):
        raise SweepSpecError(source, field, f"{value!r} must be [transect, point], two whole numbers")
    return int(value[0]), int(value[1])


def _routes(source, routes, worlds) -> tuple[SweepRoute, ...]:
    if not isinstance(routes, list) or not routes:
        raise SweepSpecError(source, "routes", "give at least one [[routes]] entry with name, waypoints and starts")
    out, names = [], set()
    for k, r in enumerate(routes):
        field = f"routes[{k}]"
        _known(source, f"{field}.", _table(source, field, r), ("name", "waypoints", "starts", "worlds"))
        only = r.get("worlds", [])
        if not isinstance(only, list) or any(w not in worlds for w in only):
            raise SweepSpecError(
                source, f"{field}.worlds", f"{only!r} must list worlds of axes.worlds ({', '.join(worlds)})"
            )
        name = r.get("name")
        if not isinstance(name, str) or not name or name in names:
            raise SweepSpecError(source, f"{field}.name", f"{name!r} must be a non-empty name used once")
        names.add(name)
        waypoints = r.get("waypoints")
        if not isinstance(waypoints, list) or len(waypoints) < 2:
            raise SweepSpecError(
                source, f"{field}.waypoints", f"{waypoints!r} must list at least two [transect, point]"
            )
        starts = r.get("starts")
        if not isinstance(starts, list) or not starts:
            raise SweepSpecError(source, f"{field}.starts", f"{starts!r} must list at least one [transect, point]")
        out.append(
            SweepRoute(
                name,
                tuple(_node(source, f"{field}.waypoints[{j}]", w) for j, w in enumerate(waypoints)),
                tuple(_node(source, f"{field}.starts[{j}]", s) for j, s in enumerate(starts)),
                tuple(only),
            )
        )
    for world in worlds:
        if not any(r.applies_to(world) for r in out):
            raise SweepSpecError(
                source,
                "routes",
                f"no route is tracked in {world!r}: give one without `worlds` or with {world!r} in its `worlds`",
            )
    return tuple(out)


def _region(source, field, region):
    if region is None:
        return None
    _known(source, f"{field}.", _table(source, field, region), ("transects", "points"))
    spans = []
    for key in ("transects", "points"):
        span = region.get(key)
        if (
            not isinstance(span, list)
            or len(span) != 2
            or not all(isinstance(x, int) and not isinstance(x, bool) for x in span)
            or not 1 <= span[0] <= span[1]
        ):
            raise SweepSpecError(
                source, f"{field}.{key}", f"{span!r} must be [first, last], whole numbers, 1 <= first <= last"
            )
        spans.append((span[0], span[1]))
    from worlds.spec import MAX_SURVEY_NODES

    nodes = (spans[0][1] - spans[0][0] + 1) * (spans[1][1] - spans[1][0] + 1)
    if nodes > MAX_SURVEY_NODES:  # checked before any node is listed
        raise SweepSpecError(
            source,
            field,
            f"asks for {nodes:,} nodes, above the limit {MAX_SURVEY_NODES:,} (worlds.spec.MAX_SURVEY_NODES)",
        )
    return tuple(spans)
