"""A models sweep's spec (``kind = "models"``): the model-comparison study's settings, every
familiarity model at each resolution on the same worlds and routes, read from TOML and checked
before any work."""

from __future__ import annotations

import dataclasses
import json

from sim.sweep.flat_spec import distinct, divides_circle, number, read_table, sides, whole
from sim.sweep.spec import SweepSpecError

MAX_STARTS = 500
MAX_FRAMES = 5000
MAX_STEPS = 10_000
KEYS = (
    "models",
    "resolutions",
    "starts",
    "interval_deg",
    "divisor",
    "frames",
    "corridor_frames",
    "max_steps",
    "invert",
)


@dataclasses.dataclass(frozen=True)
class ModelsSweep:
    """The model-comparison study: each of ``models`` (``scenefam.models`` names) at each of
    ``resolutions``, trained on Fig 7's route in the lab survey and followed from ``starts``
    starts there and in the lab rearranged; trained on Fig 10's cart path of ``frames`` frames
    months later; and scoring ``corridor_frames`` scenes of two corridors for aliasing.
    ``interval_deg``, ``divisor`` and ``max_steps`` are the tracker's, ``invert`` an inverting
    sensor's views (Ardin et al.'s processing)."""

    name: str = "models-study"
    description: str = ""
    source: str = "<models sweep>"
    models: tuple[str, ...] = ("perfect_memory", "sequence_memory", "infomax", "mushroom_body", "fourier")
    resolutions: tuple[int, ...] = (10, 20, 40)
    starts: int = 56
    interval_deg: float = 2.0
    divisor: float = 4.0
    frames: int = 50
    corridor_frames: int = 50
    max_steps: int = 400
    invert: bool = False

    def __post_init__(self):
        _check(self.source, dataclasses.asdict(self))
        # one spelling per setting: a TOML 2 and an option's 2.0 key the same cells
        for name in ("interval_deg", "divisor"):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name in ("models", "resolutions"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    def settings(self) -> dict:
        """What the cells' rows depend on (not the name, description or source)."""
        return {k: getattr(self, k) for k in KEYS}

    def to_dict(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))


def models_sweep_from_dict(data: dict, *, source: str, quick: bool = False) -> ModelsSweep:
    """A checked ``ModelsSweep`` from a spec's TOML table; ``quick`` applies its ``[quick]`` table."""
    values = read_table(data, source=source, quick=quick, keys=KEYS, kind="models", lists=("models", "resolutions"))
    return ModelsSweep(source=source, **values)


def _check(source: str, v: dict) -> None:
    from scenefam.models import MODELS

    def bad(field, allowed):
        raise SweepSpecError(source, field, f"{v[field]!r} is not allowed; allowed: {allowed}")

    if not distinct(v["models"], MODELS):
        bad("models", f"distinct names from {', '.join(MODELS)}")
    resolutions = tuple(v["resolutions"])
    if not sides(resolutions):
        bad("resolutions", "distinct sensor sides in pixels, 2 to 400")
    if not (whole(v["starts"]) and 1 <= v["starts"] <= MAX_STARTS):
        bad("starts", f"a whole number of starts spread over the room, 1 to {MAX_STARTS}")
    if not divides_circle(v["interval_deg"]):
        bad("interval_deg", "a rotation interval in degrees that divides 360")
    if not (number(v["divisor"]) and v["divisor"] >= 2):
        bad("divisor", "a threshold divisor >= 2")
    for name in ("frames", "corridor_frames"):
        if not (whole(v[name]) and 2 <= v[name] <= MAX_FRAMES):
            bad(name, f"a whole number of frames, 2 to {MAX_FRAMES}")
    if not (whole(v["max_steps"]) and 1 <= v["max_steps"] <= MAX_STEPS):
        bad("max_steps", f"a whole number of steps, 1 to {MAX_STEPS}")
    if not isinstance(v["invert"], bool):
        bad("invert", "true or false")
