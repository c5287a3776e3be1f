"""The live-agent study (ours): seeded routes of 1 to 3 turns across the lab, each learned by
driving it; the live agent (rendered at continuous poses, its camera turning) beside the lattice
agent with memory from the same drive (Fig 10's arrangement: driven views, the survey's nodes),
from starts off the route, at each resolution. Also the live agent turning its views as the
paper's MATLAB rotated them, the factor that separated it from the lattice agent."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import scenefam
from scenefam.models.base import TurnedTable
from scenefam.tracking import LandscapeSource, familiarity_threshold, route_from_frames, track
from sim.experiments.base import SurveyViews, save
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots import pyplot
from sim.render import RenderOptions

WORLD = "lab_corridor"  # the survey's world: the lab and the corridor beside it
ROOM = ((0.9, 1.0), (7.0, 6.2))  # where the routes run: the lab's floor clear of its casework, (x, y) min, max
# live: the camera turns (the default of scenefam run); *_paper_rotation: the pixelated view is
# rotated as the paper's MATLAB did; lattice: the survey's nodes, memory from the same drive.
AGENTS = ("live", "lattice", "live_paper_rotation", "lattice_paper_rotation")
COLUMNS = (
    "route",
    "turns",
    "length_m",
    "resolution",
    "agent",
    "start",
    "success",
    "T",
    "D_m",
    "steps",
    "end_distance_m",
    "failure_mode",
    "budget_used",
)


def random_routes(world, count: int, *, seed: int, min_turns: int = 1, max_turns: int = 3) -> list[list[tuple]]:
    """``count`` seeded routes of ``min_turns`` to ``max_turns`` turns inside ``ROOM``: legs of
    1 to 3 m turning 45 to 135 degrees either way, every 5 cm of each leg where the camera can
    stand (clear of furniture by its clearance)."""
    from sim.agents.sources import standing_room

    free = standing_room(world)
    rng = np.random.default_rng(seed)
    (x0, y0), (x1, y1) = ROOM
    routes: list[list[tuple]] = []
    for _ in range(2000 * count):
        if len(routes) == count:
            break
        turns = int(rng.integers(min_turns, max_turns + 1))
        point = (float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
        heading = float(rng.uniform(0, 360))
        points, ok = [point], free(point)
        for leg in range(turns + 1):
            if leg:
                heading += float(rng.choice([-1, 1]) * rng.uniform(45, 135))
            length = float(rng.uniform(1.0, 3.0))
            b = math.radians(heading)
            end = (points[-1][0] + length * math.sin(b), points[-1][1] + length * math.cos(b))
            along = np.linspace(0, 1, max(2, int(length / 0.05)))
            ok = ok and x0 <= end[0] <= x1 and y0 <= end[1] <= y1
            ok = ok and all(
                free((points[-1][0] + t * (end[0] - points[-1][0]), points[-1][1] + t * (end[1] - points[-1][1])))
                for t in along
            )
            if not ok:
                break
            points.append((round(end[0], 3), round(end[1], 3)))
        if ok:
            routes.append([(round(x, 3), round(y, 3)) for x, y in points])
    if len(routes) < count:
        raise RuntimeError(f"found only {len(routes)} of {count} routes clear of the lab's furniture")
    return routes


def starts_off(route, count: int, *, offset_m: float = 0.3) -> list[tuple[float, float, float]]:
    """Starts ``offset_m`` off the route's first leg, left, right and behind its start, facing
    along that leg."""
    (xa, ya), (xb, yb) = route[:2]
    bearing = math.degrees(math.atan2(xb - xa, yb - ya)) % 360.0
    out = []
    for turn in (-90.0, 90.0, 180.0)[:count]:
        b = math.radians(bearing + turn)
        out.append((xa + offset_m * math.sin(b), ya + offset_m * math.cos(b), bearing))
    return out


def run(
    survey: SurveyViews,
    out: Path,
    *,
    routes: int = 30,
    starts: int = 3,
    resolutions=(10, 20, 40),
    interval: float = 2.0,
    divisor: float = 4.0,
    max_steps: int = 300,
    seed: int = 0,
    agents=AGENTS,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """Every route, start, resolution and agent; results.csv, live.png and the rates."""
    import worlds
    from sim.agents.live_run import RunConfig, reference_panoramas, route_poses
    from sim.agents.sources import LiveSource, standing_room
    from sim.render.camera import PanoramaCamera
    from sim.render.gl import in_process_gl
    from sim.render.live import LiveWorld

    world = worlds.load_world(WORLD)
    camera = render.camera or PanoramaCamera(**survey.camera())
    plans = random_routes(world, routes, seed=seed)
    lat = survey.lattice
    survey.views_at(resolutions)
    free = standing_room(world)
    rows = []
    with LiveWorld(world, camera=camera, gl=in_process_gl(render.gl)) as live:
        _, sampled = reference_panoramas(live, free, seed=seed)
        reference = {n: _views(sampled, n, camera) for n in resolutions}
        for r, waypoints in enumerate(plans):
            run_config = RunConfig()
            xy, headings = route_poses(world, waypoints, run_config)
            panoramas = np.stack([live.panorama(x, y, h) for (x, y), h in zip(xy, headings)])
            route = route_from_frames(lat, xy, headings)
            begins = [s for s in starts_off(waypoints, starts) if free(s[:2])]
            length = float(sum(math.dist(a, b) for a, b in zip(waypoints, waypoints[1:])))
            for n in resolutions:
                memory = _views(panoramas, n, camera)  # the rotation mode does not change a view
                for agent in agents:
                    mode = "paper" if agent.endswith("paper_rotation") else "sensor"
                    sensor = scenefam.SensorConfig(resolution=n, levels=10, rotation_mode=mode)
                    tracker = scenefam.TrackerConfig(
                        sensor=sensor, interval_deg=interval, divisor=divisor, max_steps=max_steps
                    )
                    learned = tracker.model.learn(memory, geometry=sensor.geometry)
                    if agent.startswith("lattice"):
                        views = survey.views(n)
                        if mode == "sensor":
                            table = TurnedTable(learned, survey.panoramas, sensor, interval, survey.elevation_deg)
                        else:
                            table = learned.table(views, interval_deg=interval)
                        source = LandscapeSource(lat, table, route, route_xy=xy)
                        threshold = familiarity_threshold(views, learned, divisor=divisor)
                        runs = [
                            (
                                s,
                                track(
                                    source,
                                    start=_nearest(lat, s),
                                    heading_deg=s[2],
                                    threshold=threshold,
                                    **tracker.agent(),
                                ),
                            )
                            for s in begins
                        ]
                    else:
                        source = LiveSource(
                            live, learned, xy, config=sensor, interval_deg=interval, step_m=run_config.step_m
                        )
                        threshold = familiarity_threshold(reference[n], learned, divisor=divisor)
                        runs = [
                            (s, track(source, start=s[:2], heading_deg=s[2], threshold=threshold, **tracker.agent()))
                            for s in begins
                        ]
                    for k, (s, result) in enumerate(runs):
                        rows.append(
                            (
                                f"r{r:02d}",
                                len(waypoints) - 2,
                                round(length, 2),
                                n,
                                agent,
                                k,
                                bool(result.success),
                                result.T,
                                round(result.D, 3),
                                len(result.steps),
                                round(result.end_distance, 3),
                                result.failure_mode,
                                result.budget_used,
                            )
                        )
    write_csv(out / "results.csv", list(COLUMNS), rows)
    table = [dict(zip(COLUMNS, row)) for row in rows]
    rates = {
        agent: {
            n: _rate([t["success"] for t in table if t["agent"] == agent and t["resolution"] == n]) for n in resolutions
        }
        for agent in agents
    }
    modes = {
        agent: {
            m: sum(1 for t in table if t["agent"] == agent and t["failure_mode"] == m)
            for m in scenefam.tracking.FAILURE_MODES
        }
        for agent in agents
    }
    _plot(out / "live.png", rates, resolutions, len(plans), starts)
    lines = [
        f"Live study: {len(plans)} seeded routes of 1-3 turns in {WORLD}'s lab (seed {seed}), up to {starts} starts "
        f"0.3 m off each, {interval:g} deg, threshold {divisor:g}, {max_steps} steps at most",
        "agent                  " + "".join(f"{n:>8d} px" for n in resolutions),
    ]
    for agent in agents:
        lines.append(f"{agent:22s} " + "".join(f"{_fmt(rates[agent][n]):>11s}" for n in resolutions))
    lines.append("failures by mode: " + "; ".join(f"{a}: {modes[a]}" for a in agents))
    return {"rates": rates, "failure_modes": modes, "routes": len(plans), "lines": lines}


def _views(panoramas, n: int, camera) -> np.ndarray:
    sensor = scenefam.SensorConfig(resolution=n, levels=10)
    return scenefam.views_from_panoramas(panoramas, sensor, elevation_deg=camera.elevation_deg)


def _nearest(lat, start) -> int:
    return int(np.argmin(np.hypot(lat.xy[:, 0] - start[0], lat.xy[:, 1] - start[1])))


def _rate(successes: list) -> dict:
    return {
        "successes": int(sum(successes)),
        "runs": len(successes),
        "rate": round(sum(successes) / len(successes), 3) if successes else None,
    }


def _fmt(rate: dict) -> str:
    return f"{rate['successes']}/{rate['runs']}"


def _plot(path, rates: dict, resolutions, n_routes: int, starts: int) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    labels = {
        "live": "live agent (camera turns)",
        "lattice": "lattice agent, driven memory (Fig 10's), camera turns",
        "live_paper_rotation": "live agent, views rotated as the paper's",
        "lattice_paper_rotation": "lattice agent, views rotated as the paper's",
    }
    for k, (agent, by_n) in enumerate(rates.items()):
        ax.plot(
            list(resolutions),
            [by_n[n]["rate"] for n in resolutions],
            marker="osD^"[k % 4],
            ls="-" if k < 2 else ":",
            label=labels.get(agent, agent),
        )
    ax.set(
        xscale="log",
        xticks=list(resolutions),
        xticklabels=list(map(str, resolutions)),
        ylim=(-0.05, 1.05),
        xlabel="sensor N (px)",
        ylabel="share of runs reaching the route's end",
        title=f"{n_routes} routes of 1-3 turns, up to {starts} starts each",
    )
    ax.minorticks_off()
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


SPEC = Experiment(
    name="live",
    run=run,
    figure="live.png",
    claim="(ours) The live agent, at continuous poses with its camera turning, recapitulates routes as well as "
    "the lattice agent with the same driven memory.",
    regions=("lab",),
    renders=True,
    study=True,
    quick={"routes": 2, "starts": 1, "resolutions": (20,), "max_steps": 150, "agents": ("live", "lattice")},
    rows=(
        Row("live agent, 20x20: share of runs reaching the end", "rates/live/20/rate", "-"),
        Row("lattice agent, driven memory, 20x20: share", "rates/lattice/20/rate", "-"),
    ),
)
