"""A live sweep's spec (``kind = "live"``): the live-agent study's settings, seeded routes across
the lab driven and followed by each agent, read from TOML and checked before any work."""

from __future__ import annotations

import dataclasses
import json
import math

from sim.sweep.spec import MAX_CELLS, SweepSpecError

#: live: the camera turns (the default of scenefam run); *_paper_rotation: the pixelated view is
#: rotated as the paper's MATLAB did; lattice: the survey's nodes, memory from the same drive.
AGENTS = ("live", "lattice", "live_paper_rotation", "lattice_paper_rotation")
MAX_ROUTES = 500  # seeded routes in one study: beyond it a typo is likelier than a study
MAX_STEPS = 10_000
KEYS = (
    "routes",
    "starts",
    "resolutions",
    "agents",
    "interval_deg",
    "divisor",
    "max_steps",
    "seed",
)
TOP_KEYS = ("name", "kind", "description", *KEYS, "quick")


@dataclasses.dataclass(frozen=True)
class LiveSweep:
    """The live-agent study: ``routes`` seeded routes of 1 to 3 turns in lab_corridor's lab, up to
    ``starts`` starts 0.3 m off each (left, right, behind), at each of ``resolutions``, for each of
    ``agents``; ``interval_deg``, ``divisor`` and ``max_steps`` are the tracker's."""

    name: str = "live-study"
    description: str = ""
    source: str = "<live sweep>"
    routes: int = 30
    starts: int = 3
    resolutions: tuple[int, ...] = (10, 20, 40)
    agents: tuple[str, ...] = AGENTS
    interval_deg: float = 2.0
    divisor: float = 4.0
    max_steps: int = 300
    seed: int = 0

    def __post_init__(self):
        _check(self.source, dataclasses.asdict(self))
        # one spelling per setting: a TOML 2 and an option's 2.0 key the same cells
        for name, kind in (("interval_deg", float), ("divisor", float), ("resolutions", tuple), ("agents", tuple)):
            object.__setattr__(self, name, kind(getattr(self, name)))

    def settings(self) -> dict:
        """What the cells' rows depend on (not the name, description or source)."""
        return {k: getattr(self, k) for k in KEYS}

    def to_dict(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    def n_runs(self) -> int:
        """Runs at most (a start inside furniture is left out)."""
        return self.routes * self.starts * len(self.resolutions) * len(self.agents)


def live_sweep_from_dict(data: dict, *, source: str, quick: bool = False) -> LiveSweep:
    """A checked ``LiveSweep`` from a spec's TOML table; ``quick`` applies its ``[quick]`` table."""
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise SweepSpecError(source, unknown[0], f"unknown key in a live sweep; allowed: {', '.join(TOP_KEYS)}")
    values = {k: data[k] for k in KEYS if k in data}
    if quick and "quick" in data:
        q = data["quick"]
        if not isinstance(q, dict):
            raise SweepSpecError(source, "quick", f"must be a table, not {type(q).__name__}")
        bad = sorted(set(q) - set(KEYS))
        if bad:
            raise SweepSpecError(source, f"quick.{bad[0]}", f"unknown key; allowed: {', '.join(KEYS)}")
        values.update(q)
    for name in ("name", "description"):
        if name in data and not isinstance(data[name], str):
            raise SweepSpecError(source, name, f"must be text, not {data[name]!r}")
    for name in ("resolutions", "agents"):
        if name in values:
            if not isinstance(values[name], list) or not values[name]:
                raise SweepSpecError(source, name, f"must be a non-empty list, not {values[name]!r}")
            values[name] = tuple(values[name])
    return LiveSweep(
        name=data.get("name", "live-study"), description=data.get("description", ""), source=source, **values
    )


def _whole(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check(source: str, v: dict) -> None:
    def bad(field, allowed):
        raise SweepSpecError(source, field, f"{v[field]!r} is not allowed; allowed: {allowed}")

    if not (_whole(v["routes"]) and 1 <= v["routes"] <= MAX_ROUTES):
        bad("routes", f"a whole number of routes, 1 to {MAX_ROUTES}")
    if not (_whole(v["starts"]) and 1 <= v["starts"] <= 3):
        bad("starts", "1, 2 or 3 starts a route (left, right, behind its start)")
    resolutions = tuple(v["resolutions"])
    if (
        not resolutions
        or not all(_whole(n) and 2 <= n <= 400 for n in resolutions)
        or len(set(resolutions)) != len(resolutions)
    ):
        bad("resolutions", "distinct sensor sides in pixels, 2 to 400")
    agents = tuple(v["agents"])
    if not agents or not all(isinstance(a, str) and a in AGENTS for a in agents) or len(set(agents)) != len(agents):
        bad("agents", f"distinct names from {', '.join(AGENTS)}")
    if not (_number(v["interval_deg"]) and v["interval_deg"] > 0 and (360 / v["interval_deg"]).is_integer()):
        bad("interval_deg", "a rotation interval in degrees that divides 360")
    if not (_number(v["divisor"]) and v["divisor"] >= 2):
        bad("divisor", "a threshold divisor >= 2")
    if not (_whole(v["max_steps"]) and 1 <= v["max_steps"] <= MAX_STEPS):
        bad("max_steps", f"a whole number of steps, 1 to {MAX_STEPS}")
    if not (_whole(v["seed"]) and 0 <= v["seed"] < 2**63):
        bad("seed", "a whole number from 0 to 2**63 - 1")
    runs = v["routes"] * v["starts"] * len(resolutions) * len(agents)
    if runs > MAX_CELLS:
        raise SweepSpecError(
            source,
            "routes",
            f"{v['routes']} routes x {v['starts']} starts x {len(resolutions)} resolutions x {len(agents)} agents "
            f"is {runs:,} runs, above the limit {MAX_CELLS:,} (sim.sweep.spec.MAX_CELLS); split the study",
        )
