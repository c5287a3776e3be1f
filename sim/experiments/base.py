"""What the experiments share: the survey's sensor views (``SurveyViews``, chosen by the world
spec's region names), the agent runs of the route figures, and their figures' helpers."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

import scenefam
from scenefam.tracking import Route, route_memory, track
from sim.agents.setup import landscape_source
from sim.plots import pyplot
from sim.plots.maps import run_xy


@dataclasses.dataclass
class SurveyViews:
    """Sensor views of a survey file's nodes, computed once per sensor setting. ``regions``
    maps each survey region the file's world names to its (transects, points) ranges."""

    lattice: scenefam.Lattice
    panoramas: np.ndarray
    world: dict
    elevation_deg: tuple[float, float] = scenefam.PANORAMA_ELEVATION_DEG
    regions: dict = dataclasses.field(default_factory=dict)
    path: Path | None = None
    _views: dict = dataclasses.field(default_factory=dict)

    @classmethod
    def load(cls, path, *, regions: tuple[str, ...] | None = None) -> "SurveyViews":
        """The nodes of a survey file in the named ``regions`` of its world's survey (all by
        default; none for ``()``). A file whose world names no regions (an imported camera
        database) is one region: all its nodes."""
        from sim.io.survey_file import open_survey_file

        with open_survey_file(path) as land:
            lat = land.lattice()
            world = land.metadata.get("world", {})
            known = {
                r["name"]: (tuple(r["transects"]), tuple(r["points"]))
                for r in (world.get("survey") or {}).get("regions", [])
            }
            keep = np.ones(len(lat), bool)
            if regions is not None and known:
                missing = [name for name in regions if name not in known]
                if missing:
                    raise ValueError(
                        f"{path}: its survey has no region {missing[0]!r}; it has {', '.join(map(repr, known))}"
                    )
                keep = np.zeros(len(lat), bool)
                for name in regions:
                    keep |= _inside(lat, *known[name])
            if regions == ():
                keep[:] = False
            sub = scenefam.Lattice(lat.transects[keep], lat.points[keep], pitch=lat.pitch, origin=lat.origin)
            # an experiment that reads no survey nodes does not read the panoramas either
            panoramas = land.panoramas[()][keep] if keep.any() else np.empty((0, *land.panoramas.shape[1:]), np.uint8)
            return cls(sub, panoramas, world, land.elevation_deg, known, Path(path))

    def in_region(self, name: str) -> np.ndarray:
        """Boolean per node: inside the survey region ``name``."""
        if name not in self.regions:
            raise ValueError(f"the survey has no region {name!r}; it has {', '.join(map(repr, self.regions))}")
        return _inside(self.lattice, *self.regions[name])

    def views(self, resolution: int, levels: int = 10, geometry: str = "polar", *, invert: bool = False) -> np.ndarray:
        """The nodes' views at the default sensor with these settings, computed once (read-only:
        experiments share them)."""
        return self.views_at((resolution,), levels, geometry, invert=invert)[resolution]

    def views_at(
        self, resolutions, levels: int = 10, geometry: str = "polar", *, invert: bool = False
    ) -> dict[int, np.ndarray]:
        """``views`` at each of ``resolutions``; those not yet computed are computed together,
        each panorama imaged and equalised once for all of them."""
        missing = [n for n in dict.fromkeys(resolutions) if (n, levels, geometry, invert) not in self._views]
        if missing:
            config = scenefam.SensorConfig(resolution=missing[0], levels=levels, geometry=geometry, invert=invert)
            computed = scenefam.views_at_resolutions(self.panoramas, config, missing, elevation_deg=self.elevation_deg)
            for n, views in computed.items():
                views.flags.writeable = False
                self._views[(n, levels, geometry, invert)] = views
        return {n: self._views[(n, levels, geometry, invert)] for n in resolutions}

    def camera(self) -> dict:
        """Camera settings whose panoramas match the survey's (with the default cube face)."""
        return {
            "face_size": 128,
            "width": self.panoramas.shape[2],
            "height": self.panoramas.shape[1],
            "elevation_deg": self.elevation_deg,
        }


class SurveyCache:
    """Survey views kept across experiments (``reproduce`` holds one for its run): a survey
    file's panoramas are read, and its views at each sensor setting computed, once for each
    choice of regions, rather than once per experiment. A file changed on disk is read again."""

    def __init__(self) -> None:
        self._surveys: dict[tuple, SurveyViews] = {}

    def load(self, path, *, regions: tuple[str, ...] | None = None) -> SurveyViews:
        stat = Path(path).stat()
        key = (str(Path(path).resolve()), stat.st_mtime_ns, stat.st_size, regions)
        if key not in self._surveys:
            self._surveys[key] = SurveyViews.load(path, regions=regions)
        return self._surveys[key]


def _inside(lattice: scenefam.Lattice, transects, points) -> np.ndarray:
    return (
        (lattice.transects >= transects[0])
        & (lattice.transects <= transects[1])
        & (lattice.points >= points[0])
        & (lattice.points <= points[1])
    )


def months_later(world, *, seed: int):
    """Fig 10's lab "months later": 4 movable objects shifted up to 0.3 m, the lights changed."""
    import worlds

    return worlds.perturb(world, moved=4, max_shift=0.3, seed=seed)


def route_setup(
    survey: SurveyViews,
    route: Route,
    n: int,
    *,
    interval: float,
    levels: int = 10,
    geometry: str = "polar",
    memory=None,
    route_xy=None,
):
    """The views at ``n`` px, the route's memory and the per-node table the agent reads."""
    views = survey.views(n, levels, geometry)
    memory = route_memory(views, route, geometry=geometry) if memory is None else memory
    source = landscape_source(
        survey.lattice, views, memory, route, interval_deg=interval, geometry=geometry, route_xy=route_xy
    )
    return views, memory, source


def nodes_xy(lattice, route):
    """The route's nodes in metres."""
    return lattice.xy[route.nodes]


def run_agent(source, lat, start, heading, threshold, views=5, max_steps=600):
    """One tracking run, and its path and considered views in metres for the maps."""
    result = track(source, start=start, heading_deg=heading, threshold=threshold, views=views, max_steps=max_steps)
    return result, run_xy(lat, result)


def starts_outside_goal(lat, route, starts: int) -> list[tuple[int, int]]:
    """``starts`` (transect, point) starts spread evenly over the room, 7 to a row; a start that
    falls in the goal region (within 2 points of the route's end, where a run succeeds with no
    step) moves to the nearest node outside it, keeping its row where it can."""
    cols = 7 if starts >= 7 else starts
    rows_n = max(1, int(np.ceil(starts / cols)))
    grid = [
        (int(t), int(p))
        for t in np.rint(np.linspace(3, lat.transects.max() - 2, rows_n))
        for p in np.rint(np.linspace(4, lat.points.max() - 3, cols))
    ][:starts]
    end_t, end_p = int(lat.transects[route.nodes[-1]]), int(lat.points[route.nodes[-1]])
    goal = np.maximum(np.abs(lat.transects - end_t), np.abs(lat.points - end_p)) <= 2
    out = []
    for t, p in grid:
        if goal[lat.index(t, p)]:
            free = np.flatnonzero(~goal)
            cost = np.abs(lat.transects[free] - t) * 1000 + np.abs(lat.points[free] - p)  # same row first
            k = int(free[np.argmin(cost)])
            t, p = int(lat.transects[k]), int(lat.points[k])
        out.append((t, p))
    return out


def save(fig, path) -> None:
    from sim.io.files import save_figure

    save_figure(fig, path, dpi=100)
    pyplot().close(fig)


def builtin_sweep(name: str, out: Path, *, quick: bool, cache: Path | None, render, scheduler: str = "local") -> tuple:
    """Run (or resume) the built-in sweep ``name`` at its quick or full scale, its landscapes and
    cells kept in ``cache/sweep-NAME[-quick]``: (the sweep, that folder, what ``run_sweep``
    returned, the summary's groups). ``scheduler``: ``"local"`` (a LocalCluster of the render's
    workers), ``"serial"`` or a Dask scheduler's address."""
    import json

    from sim.sweep.engine import run_sweep
    from sim.sweep.spec import load_sweep

    sweep = load_sweep(name, quick=quick)
    folder = (cache or out / "cache") / f"sweep-{sweep.name}{'-quick' if quick else ''}"
    done = run_sweep(
        sweep,
        folder,
        scheduler=local_or(scheduler),
        workers=render.workers if scheduler == "local" else None,
        gl=render.gl,
        camera=render.camera,
        log=lambda _: None,
    )
    groups = json.loads((folder / "summary.json").read_text())["groups"]
    return sweep, folder, done, groups


def local_or(scheduler: str) -> str | None:
    """An experiment's ``scheduler`` as the sweep engine takes it: ``"local"`` is None there (a
    LocalCluster of the cores)."""
    return None if scheduler == "local" else scheduler
