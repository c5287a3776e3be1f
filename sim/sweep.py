"""The sweep engine: a sweep's surveys and evaluations as Dask tasks (a LocalCluster, any Dask
scheduler, or this process alone), each cell written once and atomically, one tidy table out.

Cells: a *landscape* per (world, clutter, dressing, seed, condition), rendered by one task into
``DIR/landscapes/``, whose views at every (resolution, gray levels, filter) the sweep evaluates
are then computed by one task in one pass over its panoramas (into the landscape's views cache);
an *evaluation* per (landscape, resolution, gray levels, filter), one task that loads those
views, and those of the base landscape the routes are learned in (the world's base light and
camera height), and runs every route's measures and every model, interval, threshold, policy
and start against the shared per-node tables, written to ``DIR/cells/KEY.json``. A
rerun skips every cell whose file exists and computes nothing; a cell whose inputs changed has
another key and is redone.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import logging
import math
import os
from pathlib import Path

import numpy as np

from sim.io.files import atomic_path, save_figure, write_csv, write_json, write_text
from sim.sweepcell import COLUMNS, DESCRIPTIONS, cell_sensor, evaluate_cell
from sim.sweepspec import Sweep, condition_label, condition_world, survey_world

logger = logging.getLogger(__name__)

#: What a sweep writes in its output folder (the output guard keeps inputs out of their way).
OUTPUTS = (
    "sweep.json",
    "landscapes",
    "cells",
    "results.parquet",
    "results.csv",
    "summary.json",
    "summary.txt",
    "sweep.png",
)

SERIAL = "serial"  # --scheduler value: run every task in this process, no Dask
# What an evaluation cell's rows are computed by: a change to any of them redoes every cell.
_CODE_FILES = (
    "scenefam/sensor.py",
    "scenefam/rotation.py",
    "scenefam/tracking.py",
    "scenefam/aliasing.py",
    "sim/agents/tracker.py",
    "sim/sweepcell.py",
)


def _code_version() -> str:
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for name in _CODE_FILES:
        digest.update((root / name).read_bytes())
    return digest.hexdigest()[:16]


def landscape_cells(sweep: Sweep) -> list[dict]:
    """One entry per (world, clutter, dressing, seed, condition): the world to render, its file
    name, and under ``memory`` the base entry (no condition, the world's camera height) whose
    survey the routes are learned in (itself, for the base condition)."""
    cells = []
    for base in _base_cells(sweep):
        for entry in sweep.conditions:
            world = condition_world(base["spec"], entry)
            key = world.spec_hash()[:16]
            cells.append(
                {
                    **base,
                    "condition": condition_label(entry),
                    "camera_height": world.camera_height,
                    "spec": world,
                    "file": f"{world.name}-{key}.h5",
                    "key": key,
                    "memory": base,
                }
            )
    return cells


def _base_cells(sweep: Sweep) -> list[dict]:
    import worlds

    cells = []
    for name in sweep.worlds:
        base = survey_world(worlds.load_world(name), sweep.region_of(name))
        for clutter in sweep.clutter:
            for dressing in sweep.dressing:
                for seed in sweep.seeds:
                    world = base.replace(
                        seed=seed,
                        **({} if clutter is None else {"clutter": clutter}),
                        **({} if dressing is None else {"dressing": dressing}),
                    )
                    key = world.spec_hash()[:16]
                    cells.append(
                        {
                            "world": name,
                            "clutter": world.clutter,
                            "dressing": world.dressing,
                            "seed": seed,
                            "spec": world,
                            "file": f"{world.name}-{key}.h5",
                            "key": key,
                        }
                    )
    return cells


def evaluation_cells(sweep: Sweep, *, camera=None) -> list[dict]:
    """One entry per (landscape, resolution, levels), keyed by everything its rows depend on,
    the ``camera`` that renders the landscapes (default the default one) included."""
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import render_code_digest

    inner = {
        k: getattr(sweep, k)
        for k in ("intervals", "divisors", "views", "heading_policies", "edge_policies", "max_steps")
    }
    # The camera and the renderer's code too: a landscape they render differently is rendered
    # again, and so must its cells be evaluated again.
    inner["camera"] = (camera or PanoramaCamera()).to_dict()
    code = {"evaluation": _code_version(), "render": render_code_digest()}
    cells = []
    for land in landscape_cells(sweep):
        inner["routes"] = [dataclasses.asdict(r) for r in sweep.routes_of(land["world"])]
        for n in sweep.resolutions:
            for levels in sweep.levels:
                for filter_name in sweep.filters:
                    blob = json.dumps(
                        {
                            "landscape": land["key"],
                            "memory": land["memory"]["key"],
                            "resolution": n,
                            "levels": levels,
                            "filter": filter_name,
                            "inner": inner,
                            "code": code,
                        },
                        sort_keys=True,
                    )
                    cells.append(
                        {
                            "landscape": land,
                            "resolution": n,
                            "levels": levels,
                            "filter": filter_name,
                            "key": hashlib.sha256(blob.encode()).hexdigest()[:20],
                        }
                    )
    return cells


def render_landscape(world, path: str, *, gl: str = "auto", camera=None) -> str:
    """Task: survey ``world`` into ``path`` (resumable, atomic; a finished file is reused)."""
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    # on a daemonic worker (as `dask worker` and cluster managers start them) survey renders in
    # the worker's own process; elsewhere in one render process of its own
    survey(world, path, camera=camera or PanoramaCamera(), gl=gl, workers=1, progress=False)
    return path


def prepare_views(path: str, settings: list[tuple[int, int, str]]) -> str:
    """Task: the views of one landscape at every (resolution, levels, filter) its cells
    evaluate, into the landscape's views cache: each panorama is read, imaged and equalised once
    for all of a (levels, filter)'s resolutions, where each cell would otherwise do it for its own."""
    from sim.agents.tracker import landscape_views_at
    from sim.io.landscape_file import open_landscape

    with open_landscape(path) as land:
        for levels, filter_name in sorted({(lv, f) for _, lv, f in settings}):
            resolutions = sorted({n for n, lv, f in settings if (lv, f) == (levels, filter_name)})
            landscape_views_at(land, cell_sensor(resolutions[0], levels, filter_name), resolutions)
    return path


def _settings_by_landscape(todo: list[dict]) -> dict[str, list[tuple[int, int, str]]]:
    """The (resolution, levels, filter) each landscape's views are needed at: its own cells',
    and those of the cells whose routes are learned in it."""
    settings: dict[str, list[tuple[int, int, str]]] = {}
    for cell in todo:
        setting = (cell["resolution"], cell["levels"], cell["filter"])
        settings.setdefault(cell["landscape"]["key"], []).append(setting)
        settings.setdefault(cell["landscape"]["memory"]["key"], []).append(setting)
    return settings


def run_sweep(
    sweep: Sweep,
    out_dir,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    gl: str = "auto",
    camera=None,
    progress: bool = True,
    log=print,
) -> dict:
    """Run what is missing of ``sweep`` into ``out_dir`` and write the table and plots.

    ``scheduler``: None for a Dask LocalCluster sized to the machine (``workers`` processes),
    a Dask scheduler's address (``tcp://host:8786``), or ``"serial"`` for this process alone.
    ``camera`` (a ``PanoramaCamera``, default the default one) renders the landscapes.
    Returns a summary: cells done before, cells computed, the rows and the files written.
    """
    out = Path(out_dir)
    land_dir, cells_dir = out / "landscapes", out / "cells"
    cells = evaluation_cells(sweep, camera=camera)
    todo = [c for c in cells if not (cells_dir / f"{c['key']}.json").exists()]  # written whole, by rename
    # connect before anything is written: a scheduler that does not answer leaves no folder
    client = _connect(scheduler, workers, log) if todo and scheduler != SERIAL else None
    try:
        cells_dir.mkdir(parents=True, exist_ok=True)
        land_dir.mkdir(parents=True, exist_ok=True)
        write_json(out / "sweep.json", sweep.to_dict())
        if not todo:
            log(f"sweep {sweep.name}: all {len(cells)} cells already done in {out}; nothing to compute")
        else:
            log(f"sweep {sweep.name}: {len(todo)} of {len(cells)} cells to compute ({len(cells) - len(todo)} done)")
            if client is None:
                _run_serial(todo, sweep, land_dir, cells_dir, gl, camera, progress)
            else:
                _run_dask(client, todo, sweep, land_dir, cells_dir, gl, camera, progress)
    finally:
        if client is not None:
            cluster = client.cluster
            client.close()
            if cluster is not None:
                cluster.close()
    rows = [row for c in cells for row in json.loads((cells_dir / f"{c['key']}.json").read_text())["rows"]]
    files = write_results(out, sweep, rows)
    return {"cells": len(cells), "computed": len(todo), "rows": len(rows), "files": files}


def _run_serial(todo, sweep, land_dir, cells_dir, gl, camera, progress) -> None:
    from tqdm import tqdm

    rendered, settings = {}, _settings_by_landscape(todo)
    for cell in tqdm(todo, desc=f"sweep {sweep.name}", unit="cell", disable=not progress):
        for land in (cell["landscape"]["memory"], cell["landscape"]):
            if land["key"] not in rendered:
                path = render_landscape(land["spec"], str(land_dir / land["file"]), gl=gl, camera=camera)
                rendered[land["key"]] = prepare_views(path, settings[land["key"]])
        land = cell["landscape"]
        evaluate_cell(rendered[land["key"]], rendered[land["memory"]["key"]], cell, sweep, str(cells_dir))


CONNECT_TIMEOUT_S = 5  # how long a scheduler address may take to answer before the sweep gives up


def _connect(scheduler: str | None, workers: int | None, log):
    """A Dask client: on a LocalCluster of ``workers`` processes (None), or connected to the
    scheduler at ``scheduler`` within ``CONNECT_TIMEOUT_S``; a bad address is refused naming
    ``--scheduler``."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError(
            "sweeps on Dask need the 'sweep' extra: pip install 'scenefam[sweep]' (or run with --scheduler serial)"
        ) from None
    if not logger.isEnabledFor(logging.INFO):  # Dask's INFO chatter only with -v
        logging.getLogger("distributed").setLevel(logging.WARNING)
    dashboard = _dashboard()
    if scheduler is None:
        # workers as Dask starts them (daemonic): render tasks render in the worker's process
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=dashboard,
            silence_logs=logging.WARNING,
        )
        client = Client(cluster)
        if dashboard is not None:
            log(f"Dask dashboard: {client.dashboard_link}")
        return client
    if "://" not in scheduler and ":" not in scheduler:
        near = difflib.get_close_matches(scheduler, [SERIAL], n=1, cutoff=0.6)
        hint = f"; did you mean {SERIAL!r}?" if near else ""
        raise ValueError(
            f"--scheduler {scheduler!r} is neither {SERIAL!r} nor a scheduler address (tcp://HOST:PORT){hint}"
        )
    try:
        return Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise ValueError(
            f"--scheduler {scheduler}: no Dask scheduler answered within {CONNECT_TIMEOUT_S} s ({exc}); give a "
            f"running scheduler's address, or --scheduler {SERIAL}"
        ) from None


def _run_dask(client, todo, sweep, land_dir, cells_dir, gl, camera, progress) -> None:
    from distributed import as_completed
    from tqdm import tqdm

    renders, futures, settings = {}, [], _settings_by_landscape(todo)
    for cell in todo:
        for land in (cell["landscape"]["memory"], cell["landscape"]):
            if land["key"] not in renders:
                rendered = client.submit(
                    render_landscape,
                    land["spec"],
                    str(land_dir / land["file"]),
                    gl=gl,
                    camera=camera,
                    key=f"render-{land['key']}",
                    pure=False,
                )
                renders[land["key"]] = client.submit(
                    prepare_views, rendered, settings[land["key"]], key=f"views-{land['key']}", pure=False
                )
        land = cell["landscape"]
        futures.append(
            client.submit(
                evaluate_cell,
                renders[land["key"]],
                renders[land["memory"]["key"]],
                cell,
                sweep,
                str(cells_dir),
                key=f"evaluate-{cell['key']}",
                pure=False,
            )
        )
    bar = tqdm(total=len(futures), desc=f"sweep {sweep.name}", unit="cell", disable=not progress)
    try:
        for future in as_completed(futures):
            future.result()  # raises the task's own error, with its traceback
            bar.update(1)
    finally:
        bar.close()


def _dashboard() -> str | None:
    """Where the local cluster's dashboard listens: this machine only, never every interface."""
    try:
        import bokeh  # noqa: F401  (Dask's dashboard needs it)
    except ImportError:
        return None
    return "127.0.0.1:0"  # loopback only, as the link it prints says; any free port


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
INTEGER_COLUMNS += ("steps", "route_nodes")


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
    Wilson interval over every run (seeds, starts, settings), and the mean D; and, from the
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


def _wilson(k: int, n: int, z: float = 1.96) -> tuple[float | None, float | None]:
    if n == 0:
        return None, None
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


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
