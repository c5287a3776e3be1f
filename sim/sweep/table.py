"""A sweep's tidy table: the Parquet and CSV schema of its rows, the summary by group (success
rates with their Wilson intervals, aliasing, the RIDF), its text and its plot."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from sim.io.files import atomic_path, save_figure, write_csv, write_json, write_text
from sim.rates import wilson_interval
from sim.sweep.cell import COLUMNS, DESCRIPTIONS
from sim.sweep.spec import Sweep


def write_results(out: Path, sweep: Sweep, rows: list[dict]) -> list[str]:
    """results.parquet and results.csv (one row per run or per route measure), summary.json and plots."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(rows, schema=_schema())
    with atomic_path(out / "results.parquet") as tmp:
        pq.write_table(table, tmp)
    write_csv(out / "results.csv", list(COLUMNS), [[_csv(r[c]) for c in COLUMNS] for r in rows])
    summary = summarise(rows)
    write_json(out / "summary.json", {"sweep": sweep.name, "groups": summary})
    write_text(out / "summary.txt", _summary_text(sweep, summary))
    plot_summary(out / "sweep.png", sweep, summary)
    return ["results.parquet", "results.csv", "summary.json", "summary.txt", "sweep.png"]


INTEGER_COLUMNS = ("seed", "resolution", "levels", "interval_deg", "views", "start_transect", "start_point", "T")
INTEGER_COLUMNS += ("steps", "resets", "route_nodes")


def _schema():
    """The table's types, each column's description and unit as field metadata, and pandas
    metadata that makes ``pandas.read_parquet`` read the integer columns as nullable integers."""
    import pyarrow as pa

    types = {
        **{c: pa.int64() for c in INTEGER_COLUMNS},
        "clutter": pa.float64(),
        "dressing": pa.float64(),
        "camera_height_m": pa.float64(),
        "ridf_p50_deg": pa.float64(),
        "ridf_depth": pa.float64(),
        "divisor": pa.float64(),
        "success": pa.bool_(),
        "D_m": pa.float64(),
        "end_distance_m": pa.float64(),
        "reset_m": pa.float64(),
        "aliasing_index": pa.float64(),
        "false_minimum_rate": pa.float64(),
        "nearest_curve": pa.list_(pa.float64()),
    }
    fields = [
        pa.field(c, types.get(c, pa.string()), metadata={"description": DESCRIPTIONS[c][0], "unit": DESCRIPTIONS[c][1]})
        for c in COLUMNS
    ]
    pandas_type = {c: ("int64", "Int64") for c in INTEGER_COLUMNS} | {"success": ("bool", "boolean")}
    pandas = {
        "index_columns": [],
        "column_indexes": [],
        "columns": [
            {
                "name": c,
                "field_name": c,
                "pandas_type": pandas_type.get(c, ("object", "object"))[0],
                "numpy_type": pandas_type.get(c, ("object", "object"))[1],
                "metadata": None,
            }
            for c in COLUMNS
        ],
    }
    return pa.schema(fields, metadata={"pandas": json.dumps(pandas), "scenefam.columns": json.dumps(DESCRIPTIONS)})


def _csv(value):
    """A value as results.csv holds it: empty for null, a list as JSON text."""
    return "" if value is None else json.dumps(value) if isinstance(value, list) else value


SUMMARY_MEASURES = ("aliasing_index", "false_minimum_rate", "ridf_p50_deg", "ridf_depth")


def summarise(rows: list[dict]) -> list[dict]:
    """Per (world, resolution, clutter, condition, filter, model): the success rate with a 95%
    Wilson interval over every run (seeds, starts, settings), the mean D and the median resets;
    and, from the
    route rows of that world, resolution, clutter, condition and filter (they measure SAD along
    the route, whatever the model), the aliasing index, the false-minimum rate and the RIDF's
    half-width and depth over seeds and routes with a 95% normal interval of their mean, given
    only where there are at least 2 values. Numbers rounded to 4 decimals."""
    routes: dict = {}
    runs_by: dict = {}
    for r in rows:
        where = (r["world"], r["resolution"], r["clutter"], r["condition"], r["filter"])
        if r["kind"] == "route":
            routes.setdefault(where, []).append(r)
        else:
            runs_by.setdefault((*where, r["model"]), []).append(r)
    keys = set(runs_by) | {(*w, None) for w in routes if not any(k[:5] == w for k in runs_by)}
    out = []

    def order(k):
        return (k[0], k[1], -1 if k[2] is None else k[2], k[3] != "base", k[3], k[4], str(k[5]))

    for world, n, clutter, condition, filter_name, model in sorted(keys, key=order):
        runs = runs_by.get((world, n, clutter, condition, filter_name, model), [])
        wins = sum(r["success"] for r in runs)
        lo, hi = _wilson(wins, len(runs))
        entry = {
            "world": world,
            "resolution": n,
            "clutter": clutter,
            "condition": condition,
            "filter": filter_name,
            "model": model,
            "runs": len(runs),
            "successes": wins,
            "success_rate": _round(wins / len(runs)) if runs else None,
            "success_ci95": [_round(lo), _round(hi)] if runs else None,
            "D_mean_m": _round(np.mean([r["D_m"] for r in runs])) if runs else None,
            "resets_median": _round(np.median([r["resets"] for r in runs])) if runs else None,
        }
        for measure in SUMMARY_MEASURES:
            where = (world, n, clutter, condition, filter_name)
            values = [r[measure] for r in routes.get(where, []) if r[measure] is not None]
            mean = float(np.mean(values)) if values else None
            entry[measure] = _round(mean)
            entry[f"{measure}_ci95"] = None  # one value has no interval
            if len(values) >= 2:
                half = float(1.96 * np.std(values, ddof=1) / np.sqrt(len(values)))
                lo, hi = mean - half, mean + half
                if measure in ("false_minimum_rate", "ridf_depth"):  # a share: its interval stays within [0, 1]
                    lo, hi = max(0.0, lo), min(1.0, hi)
                entry[f"{measure}_ci95"] = [_round(lo), _round(hi)]
            entry[f"{measure}_n"] = len(values)
        out.append(entry)
    return out


def _round(value):
    return None if value is None else round(float(value), 4)


def _wilson(k: int, n: int) -> tuple[float | None, float | None]:
    return (None, None) if n == 0 else wilson_interval(k, n)


def _summary_text(sweep: Sweep, summary: list[dict]) -> str:
    lines = [
        f"sweep {sweep.name}: {sweep.description}".rstrip(": "),
        "",
        "world  resolution  clutter  condition  filter  model  success (95% CI)  aliasing index  false-minimum rate"
        "  RIDF p50 (deg)  RIDF depth",
    ]

    def interval(ci):
        return "" if ci is None else f" ({ci[0]:.2f}-{ci[1]:.2f})"

    for g in summary:
        rate = "-" if g["success_rate"] is None else f"{g['successes']}/{g['runs']}{interval(g['success_ci95'])}"
        ai = "-" if g["aliasing_index"] is None else f"{g['aliasing_index']:.0f} (n={g['aliasing_index_n']})"
        fm = "-" if g["false_minimum_rate"] is None else f"{g['false_minimum_rate']:.3f}"
        clutter = "spec" if g["clutter"] is None else f"{g['clutter']:.2f}"
        p50 = "-" if g["ridf_p50_deg"] is None else f"{g['ridf_p50_deg']:.1f}"
        depth = "-" if g["ridf_depth"] is None else f"{g['ridf_depth']:.3f}"
        lines.append(
            f"{g['world']}  {g['resolution']}  {clutter}  {g['condition']}  {g['filter']}  {g['model'] or '-'}  "
            f"{rate}  {ai}  {fm}  {p50}  {depth}"
        )
    return "\n".join(lines) + "\n"


def _series_label(g: dict) -> str:
    extra = [
        v for v in (g["condition"] if g["condition"] != "base" else "", g["filter"] if g["filter"] != "none" else "")
    ]
    return " ".join(v for v in (g["model"] or "", *extra) if v)


def plot_summary(path: Path, sweep: Sweep, summary: list[dict]) -> None:
    """Success, aliasing index and false-minimum rate against clutter: one panel row per world,
    a line per resolution and model, each marker dodged sideways and its 95% interval drawn as
    an error bar (so equal lines and single points stay visible)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    worlds = sorted({g["world"] for g in summary})
    tall = 1 + len({(g["resolution"], _series_label(g)) for g in summary}) // 20  # room for a long legend
    fig, axes = plt.subplots(len(worlds), 3, figsize=(15 * tall, 3.8 * len(worlds) * tall), squeeze=False)
    # conditions and filters beyond one are drawn as their own series (a conditions study plots its own figure)
    series = sorted({(g["resolution"], _series_label(g)) for g in summary})
    markers = "osD^v<>pP*X"
    for row, world in zip(axes, worlds):
        for k, (n, model) in enumerate(series):
            members = sorted(
                (g for g in summary if g["world"] == world and (g["resolution"], _series_label(g)) == (n, model)),
                key=lambda g: -1 if g["clutter"] is None else g["clutter"],
            )
            if not members:
                continue
            dodge = 0.012 * (k - (len(series) - 1) / 2)
            x = np.array([0.0 if g["clutter"] is None else g["clutter"] for g in members]) + dodge
            label = f"{n}x{n}" + (f" {model}" if model else "")
            for ax, key in zip(row, ("success_rate", "aliasing_index", "false_minimum_rate")):
                y = np.array([np.nan if g[key] is None else g[key] for g in members], float)
                ci = [g["success_ci95"] if key == "success_rate" else g[f"{key}_ci95"] for g in members]
                lo = np.array([np.nan if c is None else c[0] for c in ci], float)
                hi = np.array([np.nan if c is None else c[1] for c in ci], float)
                ax.errorbar(
                    x, y, yerr=[y - lo, hi - y], marker=markers[k % len(markers)], ls="-", capsize=3, label=label
                )
        row[0].set(title=f"{world}: recapitulation success (95% CI)", ylabel="share of runs that succeed")
        row[0].set_ylim(-0.02, 1.02)
        row[1].set(title=f"{world}: aliasing index along the routes", ylabel="aliasing index (SAD)")
        row[2].set(title=f"{world}: false-minimum rate along the routes", ylabel="share of route views")
        row[2].set_ylim(-0.02, 1.02)
        for ax in row:
            ax.set_xlabel("clutter level (markers dodged sideways)")
        row[0].legend(fontsize=7, ncol=max(1, len(series) // 10))
    fig.suptitle(f"sweep {sweep.name}")
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
