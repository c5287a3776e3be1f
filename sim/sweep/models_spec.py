"""A models sweep's spec (``kind = "models"``): the model-comparison study's settings, every
familiarity model at each resolution on the same worlds and routes, read from TOML and checked
before any work."""

from __future__ import annotations

import dataclasses
import json
import math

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
TOP_KEYS = ("name", "kind", "description", *KEYS, "quick")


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
    unknown = sorted(set(data) - set(TOP_KEYS))
    if unknown:
        raise SweepSpecError(source, unknown[0], f"unknown key in a models sweep; allowed: {', '.join(TOP_KEYS)}")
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
    for name in ("models", "resolutions"):
        if name in values:
            if not isinstance(values[name], list) or not values[name]:
                raise SweepSpecError(source, name, f"must be a non-empty list, not {values[name]!r}")
            values[name] = tuple(values[name])
    return ModelsSweep(
        name=data.get("name", "models-study"), description=data.get("description", ""), source=source, **values
    )


def _whole(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check(source: str, v: dict) -> None:
    from scenefam.models import MODELS

    def bad(field, allowed):
        raise SweepSpecError(source, field, f"{v[field]!r} is not allowed; allowed: {allowed}")

    models = tuple(v["models"])
    if not models or not all(isinstance(m, str) and m in MODELS for m in models) or len(set(models)) != len(models):
        bad("models", f"distinct names from {', '.join(MODELS)}")
    resolutions = tuple(v["resolutions"])
    if (
        not resolutions
        or not all(_whole(n) and 2 <= n <= 400 for n in resolutions)
        or len(set(resolutions)) != len(resolutions)
    ):
        bad("resolutions", "distinct sensor sides in pixels, 2 to 400")
    if not (_whole(v["starts"]) and 1 <= v["starts"] <= MAX_STARTS):
        bad("starts", f"a whole number of starts spread over the room, 1 to {MAX_STARTS}")
    if not (_number(v["interval_deg"]) and v["interval_deg"] > 0 and (360 / v["interval_deg"]).is_integer()):
        bad("interval_deg", "a rotation interval in degrees that divides 360")
    if not (_number(v["divisor"]) and v["divisor"] >= 2):
        bad("divisor", "a threshold divisor >= 2")
    for name in ("frames", "corridor_frames"):
        if not (_whole(v[name]) and 2 <= v[name] <= MAX_FRAMES):
            bad(name, f"a whole number of frames, 2 to {MAX_FRAMES}")
    if not (_whole(v["max_steps"]) and 1 <= v["max_steps"] <= MAX_STEPS):
        bad("max_steps", f"a whole number of steps, 1 to {MAX_STEPS}")
    if not isinstance(v["invert"], bool):
        bad("invert", "true or false")
