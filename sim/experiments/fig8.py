"""Fig 8: the complex ou route over resolution x rotation interval x threshold."""

from __future__ import annotations

from pathlib import Path

from scenefam.tracking import RUN_COLUMNS, familiarity_threshold, route_from_waypoints, route_memory
from sim.experiments.base import SurveyViews, nodes_xy, route_setup, run_agent
from sim.experiments.registry import Experiment, Row, Why
from sim.io.files import write_csv
from sim.plots.maps import run_panel, save_maps

# The "ou" in cursive across the lab's width (points 4-42), 98 lattice steps. The paper's
# routes are long: its Fig 6 route holds about 75 views and its fastest Fig 8 success took
# T = 160. The same letters at 1/1.6 this size (60 steps) let T = 70 win.
OU = [
    (27, 12),
    (24, 5),
    (17, 4),
    (11, 7),
    (9, 13),
    (12, 18),
    (19, 20),
    (25, 17),
    (28, 13),
    (25, 23),
    (16, 25),
    (11, 29),
    (14, 36),
    (20, 37),
    (28, 37),
    (32, 42),
]
PAPER = {10: 5, 20: 6, 40: 4, 80: 6}  # successes per resolution


def run(
    survey: SurveyViews, out: Path, *, resolutions=(10, 20, 40, 80), intervals=(1, 2, 3, 4), divisors=(2, 3, 4, 5, 6)
) -> dict:
    """The complex "ou" route over resolution x interval x threshold: success, T and D.
    Each (resolution, interval) table is computed once and shared by every threshold."""
    lat = survey.lattice
    route = route_from_waypoints(lat, OU)
    start, heading = int(route.nodes[0]), float(route.bearings_deg[0])
    rows, panels, decisions = [], [], []
    doubled = doubled_back(lat, route)
    survey.views_at(resolutions)  # all resolutions in one pass over the panoramas
    shown = (intervals[0], 4 if 4 in divisors else divisors[0])  # the setting drawn on the maps
    for n in resolutions:
        views = survey.views(n)
        memory = route_memory(views, route, geometry="polar")
        mean = familiarity_threshold(views, memory, divisor=2) * 2  # the mean SAD: the resolution alone sets it
        for interval in intervals:
            _, _, source = route_setup(survey, route, n, interval=interval, memory=memory)
            if doubled:
                turn = doubled[-1]  # where the route turns back
                bearing = float(source.table.bearing_deg[turn["node"]])
                familiarity = float(source.table.familiarity[turn["node"]])
                decisions.append((n, interval, bearing, _faces(bearing, turn["bearings"]), familiarity))
            for d in divisors:
                result, (path, considered) = run_agent(
                    source, lat, start, heading, mean / d, max_steps=4 * len(route) + 100
                )
                furthest = max(source.route_progress(p) for p in result.positions)
                rows.append((n, interval, d, *result.row(), furthest))
                if (interval, d) == shown:
                    panels.append(
                        run_panel(
                            lat,
                            source.table,
                            nodes_xy(lat, route),
                            [(path, considered, result.success)],
                            f"Fig 8 {n}x{n}, {interval} deg, threshold {d}: "
                            f"{'success' if result.success else result.failure_mode}",
                        )
                    )
    save_maps(out / "fig8_maps.png", panels)
    write_csv(
        out / "results.csv",
        ["resolution", "interval_deg", "threshold", *RUN_COLUMNS, "furthest_route_step"],
        rows,
    )
    per_n = {n: sum(r[3] for r in rows if r[0] == n) for n in resolutions}
    per_interval = {i: sum(r[3] for r in rows if r[1] == i) for i in intervals}
    lines = [
        f"Fig 8: 'ou' route, {len(rows)} runs ({len(resolutions)} resolutions x {len(intervals)} intervals x "
        f"{len(divisors)} thresholds)",
        "successes per resolution: "
        + ", ".join(f"{n}x{n} {per_n[n]} (paper {PAPER.get(n, '-')})" for n in resolutions),
        "successes per interval: "
        + ", ".join(f"{i} deg {per_interval[i]}" for i in intervals)
        + " (paper: none at 4 deg)",
    ]
    ok = [r for r in rows if r[3]]
    if ok:
        fastest = min(ok, key=lambda r: r[4])
        lines.append(
            f"fastest success: {fastest[0]}x{fastest[0]}, {fastest[1]} deg, threshold {fastest[2]}: T = "
            f"{fastest[4]}, D = {fastest[5]:.1f} m (paper: 40x40, 2 deg, threshold 2: T = 160, D = 23.2 m)"
        )
    why = _why(lat, route, doubled, rows, decisions, intervals)
    if why:
        lines.append(
            f"where the route doubles back (t{why['at'][0]} p{why['at'][1]}, memorised facing "
            f"{' and '.join(f'{b:g}' for b in why['bearings'])} deg): {why['turned_back_there']} of "
            f"{why['failures']} failures turned back there; its best match faces onward in "
            + ", ".join(f"{i} deg {why['onward_tables'][i]}/{len(resolutions)}" for i in intervals)
            + " tables"
        )
    return {
        "per_resolution": per_n,
        "per_interval": per_interval,
        "runs": len(rows),
        **({"why": why} if why else {}),
        "lines": lines,
    }


def doubled_back(lattice, route, *, apart_deg: float = 90.0) -> list[dict]:
    """The route's places memorised facing two ways more than ``apart_deg`` apart (where it
    doubles back on itself), in route order: each node, its (transect, point), its route steps
    and the bearings it was first and last passed with."""
    out = []
    for node in dict.fromkeys(route.nodes.tolist()):
        steps = [int(i) for i in (route.nodes == node).nonzero()[0]]
        facing = [float(route.bearings_deg[i]) for i in steps]
        if len(steps) > 1 and _apart(facing[0], facing[-1]) > apart_deg:
            at = [int(lattice.transects[node]), int(lattice.points[node])]
            out.append({"node": int(node), "at": at, "steps": steps, "bearings": [facing[0], facing[-1]]})
    return out


def _apart(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _faces(bearing: float, bearings: list[float]) -> str:
    """Whether a best-match bearing faces the way the route first passed (back) or the way it
    went on (onward)."""
    return "onward" if _apart(bearing, bearings[-1]) < _apart(bearing, bearings[0]) else "back"


# A failed run "turned back there" when the furthest it got along the route lies in the doubled
# stretch or this many route steps before it (it may turn just short of the stretch).
TURN_BACK_MARGIN = 4


def _why(lattice, route, doubled, rows, decisions, intervals) -> dict | None:
    """Fig 8's measured cause: how many failures turned back where the route doubles back, and
    which way the best match there faces at each interval."""
    if not doubled:
        return None
    first, last = min(min(d["steps"]) for d in doubled), max(max(d["steps"]) for d in doubled)
    turn = doubled[-1]
    start = int(route.nodes[0])
    failed = [r for r in rows if not r[3]]
    there = [r for r in failed if first - TURN_BACK_MARGIN <= r[-1] <= last]
    return {
        "at": turn["at"],
        "steps_from_start": max(
            abs(turn["at"][0] - int(lattice.transects[start])), abs(turn["at"][1] - int(lattice.points[start]))
        ),
        "bearings": turn["bearings"],
        "route_steps": [first, last],
        "route_length": len(route),
        "failures": len(failed),
        "turned_back_there": len(there),
        "onward_tables": {i: sum(1 for d in decisions if d[1] == i and d[3] == "onward") for i in intervals},
        "exact_tables": {i: sum(1 for d in decisions if d[1] == i and d[4] == 0) for i in intervals},
        "tables": [
            {"resolution": d[0], "interval_deg": d[1], "bearing_deg": d[2], "faces": d[3], "sad": d[4]}
            for d in decisions
        ],
    }


def _why_text(record: dict) -> str:
    w = record["why"]
    t, p = w["at"]
    onward = w["onward_tables"]
    tables = len(w["tables"]) // max(1, len(onward))
    return (
        f"the 'ou' route doubles back on itself where the 'o' closes, {w['steps_from_start']} lattice "
        f"step{'' if w['steps_from_start'] == 1 else 's'} from its start: t{t} p{p} and the "
        f"nodes beside it are in the memory facing {w['bearings'][0]:g} deg and again facing {w['bearings'][1]:g} "
        f"deg (route steps {w['route_steps'][0]}-{w['route_steps'][1]} of {w['route_length']}). "
        f"{w['turned_back_there']} of the {w['failures']} failed runs turned back there, round the 'o' again. "
        "There the best match faces onward in "
        + ", ".join(f"{v} of {tables} tables at {i} deg" for i, v in onward.items())
        + ". The best match there is exact (SAD 0: the memory's own view of it, where the rotation search then "
        "settles a tie between the two facings by the smaller turn) in "
        + ", ".join(f"{v} of {tables} at {i} deg" for i, v in w["exact_tables"].items())
        + "; elsewhere no turn matches exactly and pixel rounding decides. The count per interval records one decision "
        "at one place of this route (every threshold of a table shares it), not a property of the interval"
    )


def _runs_per_resolution(record: dict) -> int:
    return record["runs"] // len(record["per_resolution"])


SPEC = Experiment(
    name="fig8",
    run=run,
    figure="fig8_maps.png",
    claim="A complex 'ou' route is recapitulated in some settings; none succeed at a 4 degree interval.",
    # no reduced scale: a quick run runs it at the paper's (about 20 s alone) and judges its claims
    rows=(
        Row("successes, 10x10", "per_resolution/10", "5", of=_runs_per_resolution, paper_of=20),
        Row("successes, 20x20", "per_resolution/20", "6", of=_runs_per_resolution, paper_of=20),
        Row("successes, 40x40", "per_resolution/40", "4", of=_runs_per_resolution, paper_of=20),
        Row("successes, 80x80", "per_resolution/80", "6", of=_runs_per_resolution, paper_of=20),
        Row(
            "successes at a 4 degree interval",
            "per_interval/4",
            "0",
            "no success at 4 degrees",
            lambda r: r["per_interval"].get("4", 0) == 0,
            why=Why("why/onward_tables", _why_text),
        ),
    ),
)
