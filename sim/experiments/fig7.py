"""Fig 7: the simple two-curve route from 56 starts at four resolutions."""

from __future__ import annotations

from pathlib import Path

from scenefam.tracking import RUN_COLUMNS, familiarity_threshold, route_from_waypoints
from sim.experiments.base import SurveyViews, nodes_xy, route_setup, run_agent, starts_outside_goal
from sim.experiments.registry import Experiment, Row, Why
from sim.io.files import write_csv
from sim.plots.maps import run_panel, save_maps

# (transect, point) waypoints on the laboratory lattice.
ROUTE = [(6, 8), (10, 12), (14, 18), (17, 24), (22, 28), (28, 30), (33, 34), (37, 40)]
PAPER = {10: 39, 20: 40, 40: 35, 80: 34}  # successes of PAPER_STARTS
PAPER_STARTS = 56


def run(
    survey: SurveyViews,
    out: Path,
    *,
    resolutions=(10, 20, 40, 80),
    starts: int = 56,
    interval: float = 1.0,
    divisor: float = 4.0,
) -> dict:
    """The simple two-curve route from 56 evenly spaced starts at four resolutions."""
    lat = survey.lattice
    route = route_from_waypoints(lat, ROUTE)
    grid = starts_outside_goal(lat, route, starts)
    rows, panels, counts, far = [], [], {}, {}
    survey.views_at(resolutions)  # all resolutions in one pass over the panoramas
    for n in resolutions:
        views, memory, source = route_setup(survey, route, n, interval=interval)
        threshold = familiarity_threshold(views, memory, divisor=divisor)
        runs = []
        for t, p in grid:
            result, (path, considered) = run_agent(source, lat, lat.index(t, p), 0.0, threshold)
            rows.append((n, t, p, *result.row()))
            runs.append((path, considered[:0], result.success))
        counts[n] = sum(r[3] for r in rows if r[0] == n)
        distant = [r for r in rows if r[0] == n and source.route_distance(lat.index(r[1], r[2])) > FAR_M]
        far[n] = [sum(r[3] for r in distant), len(distant)]
        panels.append(
            run_panel(
                lat, source.table, nodes_xy(lat, route), runs, f"Fig 7 {n}x{n}: {counts[n]}/{len(grid)} reach the end"
            )
        )
    save_maps(out / "fig7_maps.png", panels)
    write_csv(
        out / "results.csv",
        ["resolution", "start_transect", "start_point", *RUN_COLUMNS],
        rows,
    )
    lines = [
        f"Fig 7: simple route, {len(grid)} starts, 10 levels, {interval:g} deg, threshold {divisor:g}",
        "resolution  ours       paper",
    ]
    for n in resolutions:
        paper = PAPER.get(n)
        lines.append(f"{n:4d}x{n:<4d}  {counts[n]:3d}/{len(grid)}     " + (f"{paper}/{PAPER_STARTS}" if paper else "-"))
    why = _pooled(counts, len(grid), far)
    if why:
        lines.append(
            f"successes at {'+'.join(map(str, LOW))} px {why['ours']['low']} against "
            f"{'+'.join(map(str, HIGH))} px {why['ours']['high']} (Fisher p {why['ours']['p']:.2f}; paper "
            f"{why['paper']['low']} against {why['paper']['high']}, p {why['paper']['p']:.2f}); from starts over "
            f"{FAR_M:g} m off the route: " + ", ".join(f"{n} px {a}/{b}" for n, (a, b) in far.items())
        )
    return {
        "successes": counts,
        "starts": len(grid),
        **({"pooled": f"{why['ours']['high']}, against {why['ours']['low']}", "why": why} if why else {}),
        "lines": lines,
    }


LOW, HIGH = (10, 20), (40, 80)  # the paper's comparison: "lower density sensors" against higher
FAR_M = 1.0  # a start this far from the route needs a wide catchment (the paper's reading)


def _fisher(a: int, b: int, total: int) -> float:
    """Two-sided Fisher exact p of a successes against b, each out of ``total``."""
    from scipy.stats import fisher_exact

    return float(fisher_exact([[a, total - a], [b, total - b]]).pvalue)


def _pooled(counts: dict, starts: int, far: dict) -> dict | None:
    """The paper's comparison of low against high resolutions, ours and the paper's, each with
    its Fisher exact p; and the successes from far starts, which the paper's reading (wider
    catchments at low resolution) predicts fall with resolution."""
    if not all(n in counts for n in LOW + HIGH):
        return None
    total, paper_total = starts * len(LOW), PAPER_STARTS * len(LOW)
    ours = {"low": sum(counts[n] for n in LOW), "high": sum(counts[n] for n in HIGH)}
    paper = {"low": sum(PAPER[n] for n in LOW), "high": sum(PAPER[n] for n in HIGH)}
    return {
        "of": total,
        "ours": {**ours, "p": _fisher(ours["low"], ours["high"], total)},
        "starts": starts,
        "paper": {**paper, "of": paper_total, "p": _fisher(paper["low"], paper["high"], paper_total)},
        "far_m": FAR_M,
        "far_successes": {n: far[n] for n in LOW + HIGH},
    }


def _why_text(record: dict) -> str:
    w = record["why"]
    far = ", ".join(f"{n} px {a} of {b}" for n, (a, b) in w["far_successes"].items())
    low, high = (" and ".join(map(str, group)) for group in (LOW, HIGH))
    return (
        f"{w['starts']} starts"
        + ("" if w["starts"] == PAPER_STARTS else f" (the paper's {PAPER_STARTS})")
        + " cannot tell these apart, in the paper or here: the paper's "
        f"{w['paper']['low']} of {w['paper']['of']} successes at {low} px against {w['paper']['high']} at {high} px "
        "has a Fisher "
        f"exact p of {w['paper']['p']:.2f}, ours ({w['ours']['low']} against {w['ours']['high']}) "
        f"{w['ours']['p']:.2f}. The paper's reading, that wide low-resolution catchments bring the agent back from "
        f"farther, is tested directly by the starts more than {w['far_m']:g} m from the route: {far} succeed"
    )


SPEC = Experiment(
    name="fig7",
    run=run,
    figure="fig7_maps.png",
    claim="A simple route is recovered from most of 56 start points at every resolution.",
    # no reduced scale: a quick run runs it at the paper's (about 13 s alone) and judges its claims
    rows=(
        Row("successes, 10x10", "successes/10", "39", of="starts", paper_of=PAPER_STARTS),
        Row("successes, 20x20", "successes/20", "40", of="starts", paper_of=PAPER_STARTS),
        Row("successes, 40x40", "successes/40", "35", of="starts", paper_of=PAPER_STARTS),
        Row(
            "successes, 80x80",
            "successes/80",
            "34",
            "most starts succeed at every resolution",
            lambda r: all(v > r["starts"] / 2 for v in r["successes"].values()),
            of="starts",
            paper_of=PAPER_STARTS,
        ),
        Row(
            "successes at 40 and 80 px (of 112), against 10 and 20 px",
            "pooled",
            "69, against 79",
            "fewer succeed at 40 and 80 px than at 10 and 20 px",
            lambda r: r["why"]["ours"]["high"] < r["why"]["ours"]["low"],
            why=Why("why/ours", _why_text),
        ),
    ),
)
