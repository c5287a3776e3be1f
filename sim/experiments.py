"""The paper's route experiments (Figs 5, 7, 8, 9, 10) on rendered landscapes.

Each writes ``results.csv`` and ``results.json``, its maps as PNG, and ``summary.txt`` with
our numbers beside the paper's. The laboratory experiments use the ``lab`` region of the
``lab_corridor`` survey: ``lab_corridor`` extends ``lab`` without changing its geometry, so
those 1800 panoramas are the laboratory landscape, and one survey serves every figure.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

import scenefam
from scenefam.tracking import (
    LandscapeSource,
    Route,
    familiarity_threshold,
    route_from_frames,
    route_from_waypoints,
    route_memory,
    track,
)
from sim.files import write_csv, write_json, write_text
from sim.maps import run_xy, save_maps
from sim.paths import CORNER_RADIUS_M

# Routes as (transect, point) waypoints on the laboratory lattice.
FIG5_FOCAL = (20, 22)
FIG5_LINE = [(1, 20), (40, 20)]
FIG5_TURNS = [(5, 5), (15, 5), (15, 12), (25, 12), (25, 20)]
FIG7_ROUTE = [(6, 8), (10, 12), (14, 18), (17, 24), (22, 28), (28, 30), (33, 34), (37, 40)]
# The "ou" in cursive across the lab's width (points 4-42), 98 lattice steps. The paper's
# routes are long: its Fig 6 route holds about 75 views and its fastest Fig 8 success took
# T = 160. The same letters at 1/1.6 this size (60 steps) let T = 70 win.
FIG8_OU = [(27, 12), (24, 5), (17, 4), (11, 7), (9, 13), (12, 18), (19, 20), (25, 17), (28, 13), (25, 23),
           (16, 25), (11, 29), (14, 36), (20, 37), (28, 37), (32, 42)]
FIG9_ROUTE = [(30, 5), (36, 10), (42, 8), (46, 7), (50, 7), (53, 10), (55, 15)]
# Fig 10's pushed cart, in metres: from the fume hood, round the island, to the bookshelf.
FIG10_PATH = [(6.06, 1.64), (6.06, 5.45), (1.45, 5.45), (1.45, 1.6), (2.25, 1.3)]

def months_later(world, *, seed: int):
    """Fig 10's lab "months later": 4 movable objects shifted up to 0.3 m, the lights changed."""
    import worlds

    return worlds.perturb(world, moved=4, max_shift=0.3, seed=seed)


PAPER = {
    "fig7": {10: 39, 20: 40, 40: 35, 80: 34},
    "fig8_successes_per_resolution": {10: 5, 20: 6, 40: 4, 80: 6},
}


@dataclasses.dataclass
class Survey:
    """Sensor views of a survey file's nodes, computed once per sensor setting."""

    lattice: scenefam.Lattice
    panoramas: np.ndarray
    world: dict
    elevation_deg: tuple[float, float] = scenefam.PANORAMA_ELEVATION_DEG
    _views: dict = dataclasses.field(default_factory=dict)

    @classmethod
    def load(cls, path, *, max_transect: int | None = None) -> "Survey":
        from sim.landscape import open_landscape

        with open_landscape(path) as land:
            lat = land.lattice()
            keep = np.ones(len(lat), bool) if max_transect is None else lat.transects <= max_transect
            sub = scenefam.Lattice(lat.transects[keep], lat.points[keep], pitch=lat.pitch, origin=lat.origin)
            return cls(sub, land.panoramas[()][keep], land.metadata.get("world", {}), land.elevation_deg)

    def views(self, resolution: int, levels: int = 10, geometry: str = "polar") -> np.ndarray:
        key = (resolution, levels, geometry)
        if key not in self._views:
            config = scenefam.SensorConfig(resolution=resolution, levels=levels, geometry=geometry)
            self._views[key] = scenefam.views_from_panoramas(self.panoramas, config, elevation_deg=self.elevation_deg)
        return self._views[key]


def _setup(survey: Survey, route: Route, n: int, *, interval: float, levels: int = 10, geometry: str = "polar",
           memory=None, route_xy=None):
    views = survey.views(n, levels, geometry)
    memory = route_memory(views, route, geometry=geometry) if memory is None else memory
    table = scenefam.quiver_map(views, memory, interval_deg=interval, geometry=geometry)
    return views, memory, LandscapeSource(survey.lattice, table, route, route_xy=route_xy)


def _route_xy(lattice, route):
    return lattice.xy[route.nodes]


def fig5(survey: Survey, out: Path, *, resolution: int = 40, interval: float = 1.0) -> dict:
    """Familiarity maps (contour and quiver) for one focal scene, a straight line and a
    three-turn path; the share of route-adjacent arrows that point along the route."""
    lat = survey.lattice
    views = survey.views(resolution)
    panels, rows, summary = [], [], {}
    for name, memory, route in (
        ("focal", views[[lat.index(*FIG5_FOCAL)]], None),
        ("line", None, route_from_waypoints(lat, FIG5_LINE)),
        ("three_turns", None, route_from_waypoints(lat, FIG5_TURNS)),
    ):
        if memory is None:
            memory = route_memory(views, route, geometry="polar")
        table = scenefam.quiver_map(views, memory, interval_deg=interval, geometry="polar")
        route_xy = _route_xy(lat, route) if route is not None else lat.xy[[lat.index(*FIG5_FOCAL)]]
        if route is not None:
            on = route.nodes
            err = np.abs((table.bearing_deg[on] - route.bearings_deg + 180) % 360 - 180)
            summary[name] = {"route_nodes": int(len(on)), "bearing_error_median_deg": float(np.median(err)),
                             "within_45_deg": float(np.mean(err <= 45))}
        else:
            focal = lat.index(*FIG5_FOCAL)
            ranks = np.argsort(table.familiarity)
            neighbours = set(lat.neighbours(focal).tolist()) | {focal}
            summary[name] = {"best_9_are_focal_and_neighbours": int(len(neighbours & set(ranks[:9].tolist()))),
                             "min_sad": int(table.familiarity.min()), "max_sad": int(table.familiarity.max())}
        panels.append({"lattice": lat, "table": table, "route_xy": route_xy, "title": f"Fig 5 {name} ({resolution}x{resolution})"})
        rows += [(name, int(t), int(p), int(f), float(b)) for t, p, f, b in
                 zip(lat.transects, lat.points, table.familiarity, table.bearing_deg)]
    save_maps(out / "fig5_maps.png", panels, ncols=3)
    write_csv(out / "results.csv", ["map", "transect", "point", "best_sad", "bearing_deg"], rows)
    lines = [f"Fig 5: familiarity maps at {resolution}x{resolution}, 10 levels, {interval:g} deg",
             f"focal scene (t{FIG5_FOCAL[0]}, p{FIG5_FOCAL[1]}): of the 9 most familiar nodes, "
             f"{summary['focal']['best_9_are_focal_and_neighbours']} are the focal node or its 8 neighbours "
             "(paper: the minimum is at the focal scene and its neighbours; a steep volcano)"]
    for name in ("line", "three_turns"):
        s = summary[name]
        lines.append(f"{name}: on-route arrows within 45 deg of the route bearing {100 * s['within_45_deg']:.0f}% "
                     f"(median error {s['bearing_error_median_deg']:.1f} deg); paper: a trough of familiarity along the route")
    return {"summary": summary, "lines": lines}


def _run(source, lat, start, heading, threshold, views=5, max_steps=600):
    result = track(source, start=start, heading_deg=heading, threshold=threshold, views=views, max_steps=max_steps)
    return result, run_xy(lat, result)


def _starts_outside_goal(lat, route, starts: int) -> list[tuple[int, int]]:
    """``starts`` (transect, point) starts spread evenly over the room, 7 to a row; a start that
    falls in the goal region (within 2 points of the route's end, where a run succeeds with no
    step) moves to the nearest node outside it, keeping its row where it can."""
    cols = 7 if starts >= 7 else starts
    rows_n = max(1, int(np.ceil(starts / cols)))
    grid = [(int(t), int(p)) for t in np.rint(np.linspace(3, lat.transects.max() - 2, rows_n))
            for p in np.rint(np.linspace(4, lat.points.max() - 3, cols))][:starts]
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


def fig7(survey: Survey, out: Path, *, resolutions=(10, 20, 40, 80), starts: int = 56, interval: float = 1.0,
         divisor: float = 4.0) -> dict:
    """The simple two-curve route from 56 evenly spaced starts at four resolutions."""
    lat = survey.lattice
    route = route_from_waypoints(lat, FIG7_ROUTE)
    grid = _starts_outside_goal(lat, route, starts)
    rows, panels, counts = [], [], {}
    for n in resolutions:
        views, memory, source = _setup(survey, route, n, interval=interval)
        threshold = familiarity_threshold(views, memory, divisor=divisor)
        runs = []
        for t, p in grid:
            result, (path, considered) = _run(source, lat, lat.index(t, p), 0.0, threshold)
            rows.append((n, t, p, int(result.success), result.T, round(result.D, 3), len(result.steps),
                         round(result.end_distance, 3), result.failure_mode or ""))
            runs.append((path, considered[:0], result.success))
        counts[n] = sum(r[3] for r in rows if r[0] == n)
        panels.append({"lattice": lat, "table": source.table, "route_xy": _route_xy(lat, route), "runs": runs,
                       "title": f"Fig 7 {n}x{n}: {counts[n]}/{len(grid)} reach the end", "arrows": False})
    save_maps(out / "fig7_maps.png", panels)
    write_csv(out / "results.csv", ["resolution", "start_transect", "start_point", "success", "T", "D_m", "steps",
                                    "end_distance_m", "failure_mode"], rows)
    lines = [f"Fig 7: simple route, {len(grid)} starts, 10 levels, {interval:g} deg, threshold {divisor:g}",
             "resolution  ours       paper"]
    for n in resolutions:
        paper = PAPER["fig7"].get(n)
        lines.append(f"{n:4d}x{n:<4d}  {counts[n]:3d}/{len(grid)}     " + (f"{paper}/56" if paper else "-"))
    return {"successes": counts, "starts": len(grid), "lines": lines}


def fig8(survey: Survey, out: Path, *, resolutions=(10, 20, 40, 80), intervals=(1, 2, 3, 4),
         divisors=(2, 3, 4, 5, 6)) -> dict:
    """The complex "ou" route over resolution x interval x threshold: success, T and D.
    Each (resolution, interval) table is computed once and shared by every threshold."""
    lat = survey.lattice
    route = route_from_waypoints(lat, FIG8_OU)
    start, heading = int(route.nodes[0]), float(route.bearings_deg[0])
    rows, panels = [], []
    shown = (intervals[0], 4 if 4 in divisors else divisors[0])  # the setting drawn on the maps
    for n in resolutions:
        views = survey.views(n)
        memory = route_memory(views, route, geometry="polar")
        mean = familiarity_threshold(views, memory, divisor=2) * 2  # the mean SAD: the resolution alone sets it
        for interval in intervals:
            _, _, source = _setup(survey, route, n, interval=interval, memory=memory)
            for d in divisors:
                result, (path, considered) = _run(source, lat, start, heading, mean / d, max_steps=4 * len(route) + 100)
                rows.append((n, interval, d, int(result.success), result.T, round(result.D, 3), len(result.steps),
                             round(result.end_distance, 3), result.failure_mode or ""))
                if (interval, d) == shown:
                    panels.append({"lattice": lat, "table": source.table, "route_xy": _route_xy(lat, route),
                                   "runs": [(path, considered, result.success)], "arrows": False,
                                   "title": f"Fig 8 {n}x{n}, {interval} deg, threshold {d}: "
                                            f"{'success' if result.success else result.failure_mode}"})
    save_maps(out / "fig8_maps.png", panels)
    write_csv(out / "results.csv", ["resolution", "interval_deg", "threshold", "success", "T", "D_m", "steps",
                                    "end_distance_m", "failure_mode"], rows)
    per_n = {n: sum(r[3] for r in rows if r[0] == n) for n in resolutions}
    per_interval = {i: sum(r[3] for r in rows if r[1] == i) for i in intervals}
    lines = [f"Fig 8: 'ou' route, {len(rows)} runs ({len(resolutions)} resolutions x {len(intervals)} intervals x "
             f"{len(divisors)} thresholds)",
             "successes per resolution: " + ", ".join(f"{n}x{n} {per_n[n]} (paper {PAPER['fig8_successes_per_resolution'].get(n, '-')})"
                                                     for n in resolutions),
             "successes per interval: " + ", ".join(f"{i} deg {per_interval[i]}" for i in intervals)
             + " (paper: none at 4 deg)"]
    ok = [r for r in rows if r[3]]
    if ok:
        fastest = min(ok, key=lambda r: r[4])
        lines.append(f"fastest success: {fastest[0]}x{fastest[0]}, {fastest[1]} deg, threshold {fastest[2]}: T = "
                     f"{fastest[4]}, D = {fastest[5]:.1f} m (paper: 40x40, 2 deg, threshold 2: T = 160, D = 23.2 m)")
    return {"per_resolution": per_n, "per_interval": per_interval, "runs": len(rows), "lines": lines}


def fig9(survey: Survey, out: Path, *, resolutions=(10, 20, 40, 80), interval: float = 1.0, divisor: float = 4.0) -> dict:
    """The meandering route from the laboratory through the doorway into the corridor, whose
    end is hidden from its start."""
    lat = survey.lattice
    route = route_from_waypoints(lat, FIG9_ROUTE)
    rows, panels, outcome = [], [], {}
    for n in resolutions:
        views, memory, source = _setup(survey, route, n, interval=interval)
        threshold = familiarity_threshold(views, memory, divisor=divisor)
        result, (path, considered) = _run(source, lat, int(route.nodes[0]), float(route.bearings_deg[0]), threshold,
                                          max_steps=4 * len(route) + 100)
        outcome[n] = result.summary()
        rows.append((n, int(result.success), result.T, round(result.D, 3), len(result.steps),
                     round(result.end_distance, 3), result.failure_mode or ""))
        panels.append({"lattice": lat, "table": source.table, "route_xy": _route_xy(lat, route),
                       "runs": [(path, considered, result.success)], "arrows": False,
                       "title": f"Fig 9 {n}x{n}: {'success' if result.success else result.failure_mode}"})
    save_maps(out / "fig9_maps.png", panels)
    write_csv(out / "results.csv", ["resolution", "success", "T", "D_m", "steps", "end_distance_m", "failure_mode"], rows)
    lines = [f"Fig 9: lab_corridor, route t30 p5 -> doorway -> t55 p15 (end hidden by the wall), {interval:g} deg, "
             f"threshold {divisor:g}",
             *(f"{n}x{n}: {'success' if o['success'] else 'failed (' + str(o['failure_mode']) + ')'}, T = {o['T']}, "
               f"D = {o['D']:.1f} m, {o['steps']} steps"
               + ("" if o["success"] else f", ended {o['end_distance_m']:.1f} m from the end")
               for n, o in outcome.items()),
             "paper: easily recapitulated, deviating only at some sharp turns"]
    return {"runs": outcome, "lines": lines}


def fig10(survey: Survey, out: Path, *, world_name: str = "lab", resolutions=(5, 10, 20, 40, 80, 100),
          interval: float = 1.0, divisor: float = 4.0, frames: int = 50, corner_radius: float = CORNER_RADIUS_M,
          camera=None, gl: str = "auto", workers: int | None = None) -> dict:
    """A U-shaped route from 50 frames rendered along a free path in a perturbed copy of the
    laboratory ("months later"), the cart turning its corners on ``corner_radius`` metres,
    recapitulated on the original survey with views 1-3."""
    import worlds
    from sim.camera import PanoramaCamera
    from sim.landscape import open_landscape
    from sim.survey import path_length, render_trajectory

    lat = survey.lattice
    later = months_later(worlds.load_world(world_name), seed=8)
    length = path_length(FIG10_PATH, corner_radius=corner_radius)
    traj_file = out / "fig10_trajectory.h5"
    cam = camera or PanoramaCamera(**survey_camera(survey))
    render_trajectory(later, FIG10_PATH, traj_file, speed=length / (frames - 1), fps=1.0, corner_radius=corner_radius,
                      camera=cam, gl=gl, workers=workers, progress=False)
    with open_landscape(traj_file) as traj:
        frame_panos = traj.panoramas[()]
        frame_xy = np.column_stack([traj.nodes["x"], traj.nodes["y"]])
        frame_heading = traj.nodes["heading"]
    route = route_from_frames(lat, frame_xy, frame_heading)
    nearest = route.nodes
    rows, panels, outcome = [], [], {}
    for n in resolutions:
        config = scenefam.SensorConfig(resolution=n, levels=10, geometry="polar")
        memory = scenefam.views_from_panoramas(frame_panos, config, elevation_deg=cam.elevation_deg)  # own headings
        views, memory, source = _setup(survey, route, n, interval=interval, memory=memory, route_xy=frame_xy)
        threshold = familiarity_threshold(views, memory, divisor=divisor)
        result, (agent_path, considered) = _run(source, lat, int(nearest[0]), float(frame_heading[0]), threshold,
                                                views=3, max_steps=400)
        outcome[n] = result.summary()
        rows.append((n, int(result.success), result.T, round(result.D, 3), len(result.steps),
                     round(result.end_distance, 3), result.failure_mode or ""))
        panels.append({"lattice": lat, "table": source.table, "route_xy": frame_xy,
                       "runs": [(agent_path, considered, result.success)], "arrows": False,
                       "title": f"Fig 10 {n}x{n} (views 1-3): {'success' if result.success else result.failure_mode}, "
                                f"D = {result.D:.1f} m"})
    save_maps(out / "fig10_maps.png", panels, ncols=3)
    write_csv(out / "results.csv", ["resolution", "success", "T", "D_m", "steps", "end_distance_m", "failure_mode"], rows)
    lines = [f"Fig 10: U-shaped cart path ({frames} frames, {length:.1f} m, corners rounded on {corner_radius:g} m) "
             "rendered in a perturbed lab "
             "(4 objects moved up to 0.3 m, lights changed), recapitulated on the original survey, views 1-3, "
             f"{interval:g} deg, threshold {divisor:g}",
             *(f"{n}x{n}: {'success' if o['success'] else 'failed (' + str(o['failure_mode']) + ')'}, T = {o['T']}, "
               f"D = {o['D']:.1f} m, {o['steps']} steps"
               + ("" if o["success"] else f", ended {o['end_distance_m']:.1f} m from the end")
               for n, o in outcome.items()),
             "paper: recapitulated at every resolution; more accurately at higher resolutions than at 10x10"]
    return {"runs": outcome, "corner_radius_m": corner_radius, "lines": lines}


def survey_camera(survey: Survey) -> dict:
    """Camera settings whose panoramas match the survey's (with the default cube face)."""
    return {"face_size": 128, "width": survey.panoramas.shape[2], "height": survey.panoramas.shape[1],
            "elevation_deg": survey.elevation_deg}


from sim import scenes, visinfo  # noqa: E402  (they import this module's Survey lazily)


def clutter_study(survey: Survey, out: Path, *, quick: bool = False, cache: Path | None = None, camera=None,
                  gl: str = "auto", workers: int | None = None) -> dict:
    """The built-in clutter-study sweep (``sim/sweeps/clutter-study.toml``) on a LocalCluster:
    recapitulation and aliasing in the lab and a corridor from clutter 0 to 1. Its landscapes and cells are
    kept in ``cache`` (resumable); the figure and summary come here. ``survey`` is unused: the
    study renders its own lab at each clutter level and seed."""
    import shutil

    from sim.sweep import run_sweep
    from sim.sweepspec import load_sweep

    sweep = load_sweep("clutter-study", quick=quick)
    folder = (cache or out / "cache") / f"sweep-{sweep.name}{'-quick' if quick else ''}"
    done = run_sweep(sweep, folder, workers=workers, gl=gl, camera=camera, log=lambda _: None)
    for name in ("sweep.png", "summary.txt", "results.csv"):
        shutil.copyfile(folder / name, out / name)
    groups = json.loads((folder / "summary.json").read_text())["groups"]
    table = {}
    for g in groups:
        for measure in ("success_rate", "aliasing_index", "false_minimum_rate"):
            by_world = table.setdefault(measure, {}).setdefault(g["world"], {})
            by_world.setdefault(str(g["resolution"]), {})[str(g["clutter"])] = g[measure]
    lines = [f"clutter study ({'quick' if quick else 'full'}): {sweep.description}",
             f"{done['cells']} cells, {done['rows']} rows; {done['computed']} computed now"]
    lines += (folder / "summary.txt").read_text().splitlines()[2:]
    return {**table, "groups": groups, "sweep_folder": str(folder), "lines": lines}


EXPERIMENTS = {"fig3": visinfo.fig3, "fig4": visinfo.fig4, "fig5": fig5, "fig7": fig7, "fig8": fig8, "fig9": fig9,
               "fig10": fig10, "fig11": visinfo.fig11, "fig12": visinfo.fig12, "clutter": visinfo.clutter,
               "scenes": scenes.scenes, "clutter_study": clutter_study}
# Experiments that read the whole lab_corridor survey rather than its laboratory part.
_WHOLE_SURVEY = {"fig9", "fig12"}
QUICK = {
    "fig3": {"resolution": 20},
    "fig4": {"resolutions": (10, 20)},
    "fig11": {"frames": 12, "settings": ("glc_f2", "brooks_walk")},
    "fig12": {"frames_per_run": 6, "focal": 3, "settings": ("glc_f2",)},
    "clutter": {"levels": (0.0, 1.0), "seeds": (0,), "frames": 12, "resolution": 10},
    "fig5": {"resolution": 10},
    "fig7": {"resolutions": (10, 20), "starts": 8},
    "fig8": {"resolutions": (10,), "intervals": (2, 4), "divisors": (2, 4)},
    "fig9": {"resolutions": (10,)},
    "fig10": {"resolutions": (10,), "frames": 12},
    "scenes": {"lenses": ("before", "bloggie"), "resolutions": (10, 20), "surface_details": (),
               "max_transect": 12},
    "clutter_study": {"quick": True},
}


def run_experiment(name: str, landscape, out_dir, *, quick: bool = False, **kwargs) -> dict:
    """Run one experiment on a ``lab_corridor`` survey file; write its results into ``out_dir``."""
    if name not in EXPERIMENTS:
        raise ValueError(f"experiment {name!r} is not one of: {', '.join(EXPERIMENTS)}")
    out = Path(out_dir)
    made = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    try:
        survey = Survey.load(landscape, max_transect=None if name in _WHOLE_SURVEY else 40)
        options = {**(QUICK[name] if quick else {}), **kwargs}
        if name == "fig12":
            options.setdefault("landscape", Path(landscape))
        result = EXPERIMENTS[name](survey, out, **options)
    except BaseException:
        if made and not any(out.iterdir()):
            out.rmdir()  # failed before writing anything: leave no empty folder
        raise
    seconds = time.perf_counter() - start
    record = {k: v for k, v in result.items() if k != "lines"}
    record.update({"experiment": name, "landscape": str(landscape), "quick": quick, "seconds": round(seconds, 2),
                   "options": {k: list(v) if isinstance(v, tuple) else v for k, v in options.items()
                               if isinstance(v, (int, float, str, tuple))}})
    write_json(out / "results.json", _jsonable(record))
    write_text(out / "summary.txt", "\n".join(result["lines"] + [f"wall time {seconds:.1f} s", ""]))
    return record


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
