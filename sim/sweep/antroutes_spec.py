"""An ant-route sweep's spec (``kind = "antroutes"``): the real ant routes of the Seville ant world
(read from $SCENEFAM_ANTWORLD), each walked and followed by every model and navigator, read from
TOML and checked before any work."""

from __future__ import annotations

import dataclasses
import json

from sim.sweep.flat_spec import distinct, divides_circle, number, read_table, sides, whole
from sim.sweep.spec import MAX_CELLS, SweepSpecError

NAVIGATORS = ("paper", "scan")  # the paper's agent, and the field's scanning agent
MAX_ROUTES = 1000
MAX_STEPS = 10_000
KEYS = (
    "routes",
    "starts",
    "offset_m",
    "models",
    "navigators",
    "resolutions",
    "interval_deg",
    "divisor",
    "max_steps",
    "invert",
)


@dataclasses.dataclass(frozen=True)
class AntRoutesSweep:
    """The ant-route study: the first ``routes`` of BoB's ant routes (0: every one), each from its
    start and up to ``starts - 1`` starts ``offset_m`` to its left and right, by each of
    ``models`` (``scenefam.models`` names) and ``navigators`` at each of ``resolutions``;
    ``interval_deg``, ``divisor`` and ``max_steps`` are the tracker's, ``invert`` an inverting
    sensor's views (Ardin et al.'s processing)."""

    name: str = "antroutes-study"
    description: str = ""
    source: str = "<antroutes sweep>"
    routes: int = 0
    starts: int = 3
    offset_m: float = 0.1
    models: tuple[str, ...] = ("perfect_memory", "sequence_memory", "infomax", "mushroom_body", "fourier")
    navigators: tuple[str, ...] = NAVIGATORS
    resolutions: tuple[int, ...] = (10, 20)
    interval_deg: float = 2.0
    divisor: float = 4.0
    max_steps: int = 400
    invert: bool = False

    def __post_init__(self):
        _check(self.source, dataclasses.asdict(self))
        # one spelling per setting: a TOML 2 and an option's 2.0 key the same cells
        for name in ("offset_m", "interval_deg", "divisor"):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name in ("models", "navigators", "resolutions"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def settings(self) -> dict:
        """What the cells' rows depend on (not the name, description or source)."""
        return {k: getattr(self, k) for k in KEYS}

    def to_dict(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))


def antroutes_sweep_from_dict(data: dict, *, source: str, quick: bool = False) -> AntRoutesSweep:
    """A checked ``AntRoutesSweep`` from a spec's TOML table; ``quick`` applies its ``[quick]`` table."""
    values = read_table(
        data, source=source, quick=quick, keys=KEYS, kind="antroutes", lists=("models", "navigators", "resolutions")
    )
    return AntRoutesSweep(source=source, **values)


def _check(source: str, v: dict) -> None:
    from scenefam.models import MODELS

    def bad(field, allowed):
        raise SweepSpecError(source, field, f"{v[field]!r} is not allowed; allowed: {allowed}")

    if not (whole(v["routes"]) and 0 <= v["routes"] <= MAX_ROUTES):
        bad("routes", f"a whole number of routes, 1 to {MAX_ROUTES}, or 0 for every route in the data")
    if not (whole(v["starts"]) and 1 <= v["starts"] <= 3):
        bad("starts", "1, 2 or 3 starts a route (its own, then left and right of it)")
    if not (number(v["offset_m"]) and 0 < v["offset_m"] <= 2.0):
        bad("offset_m", "the starts' distance beside the route's start, in metres, above 0 and at most 2")
    if not distinct(v["models"], MODELS):
        bad("models", f"distinct names from {', '.join(MODELS)}")
    if not distinct(v["navigators"], NAVIGATORS):
        bad("navigators", f"distinct names from {', '.join(NAVIGATORS)}")
    resolutions = tuple(v["resolutions"])
    if not sides(resolutions):
        bad("resolutions", "distinct sensor sides in pixels, 2 to 400")
    if not divides_circle(v["interval_deg"]):
        bad("interval_deg", "a rotation interval in degrees that divides 360")
    if not (number(v["divisor"]) and v["divisor"] >= 2):
        bad("divisor", "a threshold divisor >= 2")
    if not (whole(v["max_steps"]) and 1 <= v["max_steps"] <= MAX_STEPS):
        bad("max_steps", f"a whole number of steps, 1 to {MAX_STEPS}")
    if not isinstance(v["invert"], bool):
        bad("invert", "true or false")
    runs = v["routes"] * v["starts"] * len(v["models"]) * len(v["navigators"]) * len(resolutions)
    if runs > MAX_CELLS:  # every route (0) is counted when the data is listed
        raise SweepSpecError(
            source,
            "routes",
            f"{v['routes']} routes x {v['starts']} starts x {len(v['models'])} models x {len(v['navigators'])} "
            f"navigators x {len(resolutions)} resolutions is {runs:,} runs, above the limit {MAX_CELLS:,} "
            "(sim.sweep.spec.MAX_CELLS); split the study",
        )
