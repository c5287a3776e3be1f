"""The field's route-following protocols as named presets: every setting a published benchmark fixes
(view, scan, step, snapshots and their headings, resets, goal, budget), with where each comes from.

``ardin2016`` is Ardin et al. (2016, PLoS Comput Biol 12:e1004683) as BoB robotics runs it in
``projects/ardin_mb`` (``sim_params.h``, ``state_handler.cc``, ``src/antworld/route_ardin.cc``,
``src/antworld/snapshot_processor_ardin.cc``). The paper's own agent stays every command's default.
"""

from __future__ import annotations

import dataclasses

import scenefam
from scenefam.fieldview import FIELD_CAMERA, FieldView
from scenefam.models import FamiliarityModel


@dataclasses.dataclass(frozen=True)
class Protocol:
    """One published protocol: what it fixes, and the reference for each part."""

    name: str
    reference: str
    sensor: scenefam.SensorConfig
    camera: dict  # sim.render.camera.PanoramaCamera's settings
    navigator: str
    scan_deg: float
    interval_deg: float
    step_m: float
    learn_every_points: int  # a snapshot at every this-many recorded points of the route
    route_headings: str
    reset_m: float
    goal_m: float
    max_steps: int
    sources: tuple[str, ...]

    def run_config(self, model: FamiliarityModel | None = None):
        """The ``RunConfig`` of this protocol with ``model`` (default: perfect memory)."""
        from sim.agents.live_run import RunConfig

        tracker = scenefam.TrackerConfig(
            sensor=self.sensor,
            model=model if model is not None else scenefam.models.PerfectMemory(),
            interval_deg=self.interval_deg,
            navigator=self.navigator,
            scan_deg=self.scan_deg,
            reset_m=self.reset_m,
            max_steps=self.max_steps,
        )
        return RunConfig(
            tracker=tracker,
            step_m=self.step_m,
            learn_every_m=None,
            learn_every_points=self.learn_every_points,
            route_headings=self.route_headings,
            goal_m=self.goal_m,
            protocol=self.name,
        )

    def panorama_camera(self):
        from sim.render.camera import PanoramaCamera

        return PanoramaCamera(**self.camera)

    def to_dict(self) -> dict:
        return {
            **{f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in ("sensor", "sources")},
            "sensor": self.sensor.to_dict(),
            "camera": {**self.camera, "elevation_deg": list(self.camera["elevation_deg"])},
            "sources": list(self.sources),
        }


ARDIN2016 = Protocol(
    name="ardin2016",
    reference="Ardin et al. 2016, PLoS Comput Biol 12:e1004683, as BoB robotics' projects/ardin_mb runs it",
    sensor=scenefam.SensorConfig(geometry="field", rotation_mode="sensor", field=FieldView()),
    camera=dict(FIELD_CAMERA),
    navigator="scan",
    scan_deg=120.0,
    interval_deg=2.0,
    step_m=0.10,
    learn_every_points=10,
    route_headings="bob",
    reset_m=0.20,
    goal_m=0.20,
    max_steps=1000,
    sources=(
        "view: snapshot_processor_ardin.cc (74 x 19 green, inverted, CLAHE 40 / 8 x 8, bicubic to 36 x 10); "
        "renderer.h (296 x 75 degrees); mb_params_ardin.h (36 x 10)",
        "scan: sim_params.h scanAngle 120, scanStep 2; state_handler.cc (from -60, first lowest difference)",
        "step: state_handler.cc moves snapshotDistance, sim_params.h 10 cm",
        "snapshots: route_ardin.cc, every 10th recorded point (10 cm on the ant routes); heading of the "
        "segment to the next, rounded to 2 degrees; the last facing 0",
        "resets: state_handler.cc checkAntPosition, errorDistance 20 cm (nearest waypoint)",
        "goal: route_ardin.cc atDestination, within errorDistance of the last waypoint",
        "budget: sim_params.h testStepLimit 1000",
    ),
)

PROTOCOLS = {p.name: p for p in (ARDIN2016,)}


def protocol(name: str) -> Protocol:
    """The protocol called ``name``; an unknown name is refused with the known ones."""
    if name not in PROTOCOLS:
        raise ValueError(f"protocol {name!r} is not known; choose one of: {', '.join(PROTOCOLS)}")
    return PROTOCOLS[name]
