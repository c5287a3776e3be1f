"""A live sweep's spec (``kind = "live"``): the live-agent study's settings, seeded routes across
the lab driven and followed by each agent, read from TOML and checked before any work."""

from __future__ import annotations

import dataclasses
import json

from sim.sweep.flat_spec import distinct, divides_circle, number, read_table, sides, whole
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
    values = read_table(data, source=source, quick=quick, keys=KEYS, kind="live", lists=("resolutions", "agents"))
    return LiveSweep(source=source, **values)


def _check(source: str, v: dict) -> None:
    def bad(field, allowed):
        raise SweepSpecError(source, field, f"{v[field]!r} is not allowed; allowed: {allowed}")

    if not (whole(v["routes"]) and 1 <= v["routes"] <= MAX_ROUTES):
        bad("routes", f"a whole number of routes, 1 to {MAX_ROUTES}")
    if not (whole(v["starts"]) and 1 <= v["starts"] <= 3):
        bad("starts", "1, 2 or 3 starts a route (left, right, behind its start)")
    resolutions = tuple(v["resolutions"])
    if not sides(resolutions):
        bad("resolutions", "distinct sensor sides in pixels, 2 to 400")
    agents = tuple(v["agents"])
    if not distinct(agents, AGENTS):
        bad("agents", f"distinct names from {', '.join(AGENTS)}")
    if not divides_circle(v["interval_deg"]):
        bad("interval_deg", "a rotation interval in degrees that divides 360")
    if not (number(v["divisor"]) and v["divisor"] >= 2):
        bad("divisor", "a threshold divisor >= 2")
    if not (whole(v["max_steps"]) and 1 <= v["max_steps"] <= MAX_STEPS):
        bad("max_steps", f"a whole number of steps, 1 to {MAX_STEPS}")
    if not (whole(v["seed"]) and 0 <= v["seed"] < 2**63):
        bad("seed", "a whole number from 0 to 2**63 - 1")
    runs = v["routes"] * v["starts"] * len(resolutions) * len(agents)
    if runs > MAX_CELLS:
        raise SweepSpecError(
            source,
            "routes",
            f"{v['routes']} routes x {v['starts']} starts x {len(resolutions)} resolutions x {len(agents)} agents "
            f"is {runs:,} runs, above the limit {MAX_CELLS:,} (sim.sweep.spec.MAX_CELLS); split the study",
        )
