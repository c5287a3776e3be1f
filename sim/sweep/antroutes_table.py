"""The ant-route sweep's table: its typed Parquet and CSV rows, the tallies by navigator, model,
resolution and start (from the route's start, or beside it), their text and their plot."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.io.files import save_figure, write_json, write_text
from sim.sweep.antroutes_cell import COLUMNS, LEARN_EVERY_M, STEP_M
from sim.sweep.typed_table import write_table

#: The data dictionary: each column's meaning, unit and Arrow type name.
DESCRIPTIONS = {
    "route": ("the ant route's file name (BoB's antworld data), ant1_route1 onwards", "", "string"),
    "length_m": ("the route's length as the ant walked it", "m", "float64"),
    "navigator": ("the agent: 'paper' (Gaffin & Brayfield's) or 'scan' (the field's scanning agent)", "", "string"),
    "model": ("the familiarity model (scenefam.models)", "", "string"),
    "resolution": ("sensor side N (views are N x N)", "pixels", "int64"),
    "start": ("which start: 0 the route's own, then those beside it that are clear", "", "int64"),
    "offset_m": ("the start's distance beside the route's start (0: its own)", "m", "float64"),
    "success": ("the run ended within 2 lattice pitches of the route's end", "", "bool_"),
    "completed": ("share of the route's learned places reached (1: its end)", "0..1", "float64"),
    "T": ("views considered in the run: the paper's time proxy", "views", "int64"),
    "D_m": ("sum over the chosen views of the distance to the nearest route place", "m", "float64"),
    "steps": ("steps taken", "steps", "int64"),
    "end_distance_m": ("distance from where the run ended to the route's end", "m", "float64"),
    "failure_mode": ("how a failed run ended (null for a success)", "", "string"),
}


def write_antroutes_results(out: Path, study, rows: list[list], routes: list[str]) -> list[str]:
    """results.parquet and results.csv (one row per run), summary.json, summary.txt and sweep.png."""
    write_table(out, COLUMNS, DESCRIPTIONS, rows)
    table = [dict(zip(COLUMNS, r)) for r in rows]
    summary = tallies(table, study)
    write_json(out / "summary.json", {"sweep": study.name, "routes": routes, "navigators": summary})
    write_text(out / "summary.txt", "\n".join(summary_lines(study, summary, len(routes))) + "\n")
    plot_routes(out / "sweep.png", table, routes, study)
    return ["results.parquet", "results.csv", "summary.json", "summary.txt", "sweep.png"]


def tallies(table: list[dict], study) -> dict:
    """Per navigator, model and resolution, from the route's start and beside it: successes, runs
    and the mean share of the route covered."""
    return {
        navigator: {
            name: {
                n: {
                    where: _tally(
                        [
                            t
                            for t in table
                            if (t["navigator"], t["model"], t["resolution"]) == (navigator, name, n)
                            and (t["offset_m"] == 0) == (where == "from_start")
                        ]
                    )
                    for where in ("from_start", "beside_start")
                }
                for n in study.resolutions
            }
            for name in study.models
        }
        for navigator in study.navigators
    }


def _tally(rows: list[dict]) -> dict:
    return {
        "successes": sum(t["success"] for t in rows),
        "runs": len(rows),
        "covered": round(float(np.mean([t["completed"] for t in rows])), 3) if rows else None,
    }


def _share(tally: dict) -> str:
    return "-" if tally["covered"] is None else f"{tally['covered']:.2f}"


def summary_lines(study, summary: dict, routes: int) -> list[str]:
    """The study's settings, then each navigator, model and resolution's tallies."""
    lines = [
        f"Ant routes: {routes} real routes in the Seville ant world, learned every {LEARN_EVERY_M * 100:g} cm as "
        f"walked, from each route's start and up to {max(0, study.starts - 1)} starts {study.offset_m:g} m beside "
        f"it, {STEP_M * 100:g} cm steps, the camera turning; {study.interval_deg:g} deg, threshold "
        f"{study.divisor:g}, {study.max_steps} steps",
        "navigator  model              N   from the start: reached, covered   beside it: reached, covered",
    ]
    for navigator in study.navigators:
        for name in study.models:
            for n in study.resolutions:
                a, b = (summary[navigator][name][n][w] for w in ("from_start", "beside_start"))
                lines.append(
                    f"{navigator:9s}  {name:17s} {n:3d}   {a['successes']:3d}/{a['runs']:<3d} {_share(a)}"
                    f"                    {b['successes']:3d}/{b['runs']:<3d} {_share(b)}"
                )
    return lines


def plot_routes(path, table: list[dict], names: list[str], study) -> None:
    """Per navigator: each route's share covered, one bar per model and resolution."""
    from sim.plots import pyplot

    plt = pyplot()
    navigators = study.navigators
    fig, axes = plt.subplots(1, len(navigators), figsize=(7 * len(navigators), 4.6), squeeze=False)
    groups = [(m, n) for m in study.models for n in study.resolutions]
    width = 0.8 / len(groups)
    for ax, navigator in zip(axes[0], navigators):
        for j, (name, n) in enumerate(groups):
            share = [
                np.mean(
                    [
                        t["completed"]
                        for t in table
                        if (t["route"], t["navigator"], t["model"], t["resolution"]) == (r, navigator, name, n)
                    ]
                    or [np.nan]
                )
                for r in names
            ]
            ax.bar(np.arange(len(names)) + (j + 0.5) * width - 0.4, share, width, label=f"{name} {n} px")
        ax.set(
            xticks=range(len(names)),
            ylim=(0, 1.05),
            ylabel="share of the route covered (1: reached the end)",
            title=f"{navigator} agent: each ant route, mean over its starts",
        )
        ax.set_xticklabels(names, rotation=60, fontsize=7)
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
