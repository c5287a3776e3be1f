"""The models sweep's table: its typed Parquet and CSV rows (one per model and resolution), the
results by model, their text and their plot."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.io.files import save_figure, write_json, write_text
from sim.sweep.models_cell import COLUMNS, CORRIDORS
from sim.sweep.typed_table import write_table

_ALIASING = {
    "aliasing_index": ("Fig 11's aliasing index of the model's nearest-25 curve along {c}", "score", "float64"),
    "false_minimum_rate": ("share of {c}'s scenes whose best match lies beyond their neighbours", "0..1", "float64"),
}
#: The data dictionary: each column's meaning, unit and Arrow type name.
DESCRIPTIONS = {
    "model": ("the familiarity model (scenefam.models)", "", "string"),
    "resolution": ("sensor side N (views are N x N)", "pixels", "int64"),
    "memory_views": ("views the model learned along Fig 7's route", "views", "int64"),
    "memory_bytes": ("the learned state's size", "bytes", "int64"),
    "fig7_successes": ("runs from Fig 7's starts reaching the route's end", "runs", "int64"),
    "fig7_starts": ("Fig 7's starts, spread over the room outside the goal", "runs", "int64"),
    "fig7_T_mean": ("mean views considered per run from Fig 7's starts", "views", "float64"),
    "fig7_D_mean_m": ("mean D per run from Fig 7's starts", "m", "float64"),
    "rearranged_successes": (
        "runs reaching the end in the lab rearranged, the route learned in the lab",
        "runs",
        "int64",
    ),
    "rearranged_D_mean_m": ("mean D per run in the lab rearranged", "m", "float64"),
    "fig10_success": ("the run along Fig 10's cart path, learned months later, reached its end", "", "bool_"),
    "fig10_T": ("views considered in that run", "views", "int64"),
    "fig10_D_m": ("D of that run", "m", "float64"),
    **{f"{c}_{k}": (text.format(c=c), unit, kind) for c in CORRIDORS for k, (text, unit, kind) in _ALIASING.items()},
}


def write_models_results(out: Path, study, rows: list[list]) -> list[str]:
    """results.parquet and results.csv (a row per model and resolution), summary.json,
    summary.txt and sweep.png."""
    write_table(out, COLUMNS, DESCRIPTIONS, rows)
    results = by_model([dict(zip(COLUMNS, r)) for r in rows])
    write_json(out / "summary.json", {"sweep": study.name, "models": results})
    write_text(out / "summary.txt", "\n".join(summary_lines(study, results)) + "\n")
    plot_models(out / "sweep.png", results, study.resolutions)
    return ["results.parquet", "results.csv", "summary.json", "summary.txt", "sweep.png"]


def by_model(table: list[dict]) -> dict:
    """The rows as ``{model: {resolution: row without those two}}``, in the table's order."""
    out: dict = {}
    for t in table:
        out.setdefault(t["model"], {})[t["resolution"]] = {
            k: v for k, v in t.items() if k not in ("model", "resolution")
        }
    return out


def summary_lines(study, results: dict) -> list[str]:
    """The study's settings, then each model and resolution's runs, memory and (where the rows
    hold them) timings."""
    starts = next(iter(next(iter(results.values())).values()))["fig7_starts"]
    lines = [
        f"Models: {', '.join(study.models)} at {', '.join(map(str, study.resolutions))} px; "
        f"{study.interval_deg:g} deg, threshold {study.divisor:g}; Fig 7's route from {starts} starts, in the lab "
        f"and in the lab rearranged (island bench 1 m north, bookshelves on other walls); Fig 10's cart path "
        f"({study.frames} frames, months later, views 1-3); {', '.join(CORRIDORS)} "
        f"({study.corridor_frames} scenes each)",
        "model              N   Fig 7   rearranged   Fig 10   memory      learn s   views/s",
    ]
    for name, by_n in results.items():
        for n, r in by_n.items():
            learn = f"{r['learn_s']:7.3f}" if "learn_s" in r else "      -"
            query = f"{r['query_views_per_s']:7.1f}" if "query_views_per_s" in r else "      -"
            lines.append(
                f"{name:17s} {n:3d}   {r['fig7_successes']:2d}/{starts:<2d}   {r['rearranged_successes']:2d}/"
                f"{starts:<2d}        {'yes' if r['fig10_success'] else 'no ':3s}      {r['memory_bytes']:>9,d}"
                f"   {learn}   {query}"
            )
    return lines


def plot_models(path, results: dict, resolutions) -> None:
    """Fig 7's route, the rearranged lab, Fig 10's cart path and the corridors' false minima,
    each against the sensor's side, a line per model."""
    from sim.plots import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.4))
    names = list(results)
    for k, name in enumerate(names):
        by_n = results[name]
        ns = np.array([int(n) for n in by_n], float)
        x = ns * (1 + 0.02 * (k - (len(names) - 1) / 2))  # dodged, so equal lines stay visible
        rows = list(by_n.values())
        kw = {"marker": "osD^v<>"[k % 7], "color": f"C{k}", "label": name}
        axes[0].plot(x, [r["fig7_successes"] / r["fig7_starts"] for r in rows], **kw)
        axes[1].plot(x, [r["rearranged_successes"] / r["fig7_starts"] for r in rows], **kw)
        axes[2].plot(x, [r["fig10_D_m"] for r in rows], **kw)
        reached = [(xi, r["fig10_D_m"]) for xi, r in zip(x, rows) if r["fig10_success"]]
        if reached:
            axes[2].plot(*zip(*reached), "o", color="k", ms=3, ls="none")
        for c, style in zip(CORRIDORS, ("-", ":")):
            axes[3].plot(x, [r[f"{c}_false_minimum_rate"] for r in rows], ls=style, **{**kw, "label": None})
    axes[0].set(title="Fig 7's route:\nshare of starts reaching the end", ylim=(-0.05, 1.05))
    axes[1].set(title="trained in the lab, run in lab_rearranged:\nshare of starts reaching the end")
    axes[1].set_ylim(-0.05, 1.05)
    axes[2].set(title="Fig 10's cart path, months later:\nD (black dot: reached the end)", ylabel="D (m)")
    axes[3].set(title=f"false-minimum rate\n{CORRIDORS[0]} solid, {CORRIDORS[1]} dotted", ylim=(-0.05, 1.05))
    for ax in axes:
        ax.set(xlabel="sensor N (px)", xscale="log", xticks=list(resolutions), xticklabels=list(map(str, resolutions)))
        ax.minorticks_off()
    axes[0].set_ylabel("share of starts")
    axes[1].set_ylabel("share of starts")
    axes[3].set_ylabel("share of scenes")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
