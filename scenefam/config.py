"""``TrackerConfig``: everything a tracking run is set to (sensor, familiarity model, the
paper's interval and divisor, the agent's policies, the training's learning walk), frozen
and checked once, recorded whole in every results file. The CLI, the GUI, live runs and
sweeps all build this one value."""

from __future__ import annotations

import dataclasses
from typing import Any

from scenefam import _checks
from scenefam.models import FamiliarityModel, PerfectMemory, model_from_dict
from scenefam.rotation import angles_for_interval
from scenefam.sensor import Lens, SensorConfig
from scenefam.tracking import (
    EDGE_POLICIES,
    HEADING_POLICIES,
    NAVIGATORS,
    OFFSETS,
    THRESHOLD_REFERENCES,
    LearningWalk,
    check_divisor,
    check_reset_m,
    check_scan_deg,
)

#: The most steps one run may take: a run stores every step, so its record grows with them.
MAX_STEPS = 100_000


@dataclasses.dataclass(frozen=True)
class TrackerConfig:
    """A tracking run's settings. ``divisor`` >= 2 sets the threshold (the reference score over
    it; higher is stricter), ``views`` is 3 or 5 considered views (any of 1..5 for studies),
    ``interval_deg`` the rotation search's step.

    Parameters
    ----------
    sensor : SensorConfig, default 20 x 20 px, 10 levels
        The agent's sensor.
    model : FamiliarityModel, default PerfectMemory()
        The familiarity model (``scenefam.models``).
    interval_deg : float, default 1.0
        The rotation search's step in degrees.
    divisor : float, default 4.0
        The threshold is the reference score over it (>= 2; higher is stricter).
    views : int, default 5
        Considered views: 3 or 5 (any of 1..5 for studies).
    max_steps : int, default 500
        The step budget.
    heading_policy : {'best_bearing', 'step_direction'}, default 'best_bearing'
        What the agent faces after a step.
    edge_policy : {'stop', 'turn_back', 'wider_views'}, default 'stop'
        What it does where no considered view leads anywhere.
    threshold_reference : {'mean_sad', 'map_mean'}, default 'mean_sad'
        The score the threshold divides.
    learning_walk : LearningWalk or None, default None
        Views learned around the route's start as well.
    navigator : {'paper', 'scan'}, default 'paper'
        How the agent moves.
    reset_m : float or None, default None
        Put the agent back on the route, and count it, when a step ends farther than this
        from the route (``scenefam.tracking.Resets``, the field's rule); None: never (the paper's).
    scan_deg : float, default 360.0
        How much of the circle the scanning navigator turns through, centred on its heading
        (Ardin et al. 2016: 120); less than 360 needs a live source with the camera turning.

    Examples
    --------
    >>> import scenefam
    >>> config = scenefam.TrackerConfig(interval_deg=2.0, divisor=4.0)
    >>> config.sensor.resolution, config.model.name
    (20, 'perfect_memory')
    >>> sorted(config.agent())[:3]
    ['edge_policy', 'heading_policy', 'max_steps']
    """

    sensor: SensorConfig = SensorConfig(resolution=20, levels=10)
    model: FamiliarityModel = PerfectMemory()
    interval_deg: float = 1.0
    divisor: float = 4.0
    views: int = 5
    max_steps: int = 500
    heading_policy: str = "best_bearing"
    edge_policy: str = "stop"
    threshold_reference: str = "mean_sad"
    learning_walk: LearningWalk | None = None
    navigator: str = "paper"  # how the agent moves (scenefam.tracking.NAVIGATORS)
    reset_m: float | None = None
    scan_deg: float = 360.0

    def __post_init__(self) -> None:
        if not isinstance(self.sensor, SensorConfig):
            raise TypeError(f"sensor must be a SensorConfig; got {self.sensor!r}")
        if not isinstance(self.model, FamiliarityModel):
            raise TypeError(f"model must be a FamiliarityModel (see scenefam.models.MODELS); got {self.model!r}")
        try:
            angles_for_interval(self.interval_deg)
        except (TypeError, ValueError):
            raise ValueError(
                f"interval_deg={self.interval_deg!r} must be a whole number of degrees that divides 360 "
                f"(1, 2, 3, 4, 5, 6, 8, 9, 10, ...), or a fraction of one that does, from "
                f"{_checks.MIN_ROTATION_STEP_DEG:g} degrees up"
            ) from None
        object.__setattr__(self, "divisor", check_divisor("divisor", self.divisor))
        _checks.integer("views", self.views, minimum=1, maximum=len(OFFSETS))
        _checks.integer("max_steps", self.max_steps, minimum=1, maximum=MAX_STEPS)
        _checks.choice("heading_policy", self.heading_policy, HEADING_POLICIES)
        _checks.choice("edge_policy", self.edge_policy, EDGE_POLICIES)
        _checks.choice("threshold_reference", self.threshold_reference, THRESHOLD_REFERENCES)
        _checks.choice("navigator", self.navigator, NAVIGATORS)
        if self.reset_m is not None:
            object.__setattr__(self, "reset_m", check_reset_m("reset_m", self.reset_m))
        object.__setattr__(self, "scan_deg", check_scan_deg("scan_deg", self.scan_deg))
        if self.scan_deg < 360.0 and self.navigator != "scan":
            raise ValueError(f"scan_deg={self.scan_deg:g} applies to navigator='scan', not {self.navigator!r}")
        if self.learning_walk is not None and not isinstance(self.learning_walk, LearningWalk):
            raise TypeError(f"learning_walk must be a LearningWalk or None; got {self.learning_walk!r}")

    def agent(self) -> dict[str, Any]:
        """The agent's keyword options (``scenefam.tracking.track``), less start, heading and threshold.

        Returns
        -------
        dict
            Keyword options for ``scenefam.tracking.track``.
        """
        return {
            "views": self.views,
            "max_steps": self.max_steps,
            "heading_policy": self.heading_policy,
            "edge_policy": self.edge_policy,
            "navigator": self.navigator,
            "reset_m": self.reset_m,
            "scan_deg": self.scan_deg,
        }

    def to_dict(self) -> dict:
        return {
            **{f.name: getattr(self, f.name) for f in dataclasses.fields(self)},
            "sensor": self.sensor.to_dict(),
            "model": self.model.to_dict(),
            "learning_walk": None if self.learning_walk is None else dataclasses.asdict(self.learning_walk),
        }

    @classmethod
    def from_dict(cls, record: dict) -> "TrackerConfig":
        """The config a results file records (``to_dict``).

        Parameters
        ----------
        record : dict
            What ``to_dict`` wrote.

        Returns
        -------
        TrackerConfig
            The config it records.
        """
        values = dict(record)
        sensor = dict(values.pop("sensor"))
        lens = sensor.get("lens")
        if isinstance(lens, dict):
            band = lens.get("elevation_deg")
            sensor["lens"] = Lens(**{**lens, "elevation_deg": None if band is None else tuple(band)})
        walk = values.pop("learning_walk", None)
        return cls(
            sensor=SensorConfig(**sensor),
            model=model_from_dict(values.pop("model")),
            learning_walk=None if walk is None else LearningWalk(**walk),
            **values,
        )
