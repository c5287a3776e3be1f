"""The ant routes under a field's protocol (``sim.protocols``; ``scenefam experiment antroutes
--protocol ardin2016``): every real route of the Seville ant world learned and followed by each
model as the field runs it, with the resets it needs, and the model's catchment as Ardin et al.
(2016, Fig 4) measure it: the heading recovered at test points beside the route."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from sim.codedigest import code_digest
from sim.experiments.antroutes_cells import (
    CATCHMENT_COLUMNS,
    READINGS,
    ROUTE_COLUMNS,
    TIMING_COLUMNS,
    route_cell,
)
from sim.experiments.base import save
from sim.experiments.models import compared
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv, write_json
from sim.plots import pyplot
from sim.render import RenderOptions
from sim.sweep.antroutes_engine import DATA, data_folder, route_files
from sim.sweep.cluster import SERIAL, connect, disconnect

PROTOCOL_MODELS = ("perfect_memory", "infomax", "mushroom_body", "sequence_memory")
OFFSETS_M = (0.0, 0.05, 0.10, 0.15, 0.20, 0.25)  # Ardin et al.'s Fig 4 reaches 25 cm off the route
WITHIN_DEG = 45.0  # a test point's heading is recovered when it lies this close to the route's


def run(
    survey,
    out: Path,
    *,
    protocol: str = "ardin2016",
    routes: int | None = None,
    models=PROTOCOL_MODELS,
    catchment_every_m: float = 1.0,
    offsets_m=OFFSETS_M,
    camera_height: float | None = None,
    scheduler: str = SERIAL,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """Every route (the first ``routes``) and model under ``protocol``; the catchment at places
    every ``catchment_every_m`` along each route, ``offsets_m`` to either side. ``camera_height``
    (metres; None: the world's 1 cm, BoB's) raises the eye, to measure what height does.

    Each route is a cell (``route_cell``), kept in ``out/cells/`` under a key of everything its
    rows depend on, so a rerun computes only what is missing; ``scheduler`` runs the missing
    cells in this process (``"serial"``), on a local Dask cluster of the cores (``"local"``) or
    on the Dask scheduler at an address (``tcp://HOST:PORT``), each worker rendering with its own
    renderer. The tables are the same, byte for byte, however the cells were run."""
    from tqdm import tqdm

    from sim.protocols import protocol as named

    preset = named(protocol)
    models = compared(models)
    if not (isinstance(catchment_every_m, (int, float)) and catchment_every_m > 0):
        raise ValueError(f"catchment_every_m={catchment_every_m!r} must be a positive length in metres")
    if camera_height is not None and not (isinstance(camera_height, (int, float)) and 0 < camera_height <= 2.0):
        raise ValueError(f"camera_height={camera_height!r} must be metres above the ground in (0, 2]")
    files = route_files(data_folder())[:routes]
    task = {
        "protocol": preset.name,
        "models": {name: model.to_dict() for name, model in models.items()},
        "catchment_every_m": float(catchment_every_m),
        "offsets_m": [float(o) for o in offsets_m],
        "camera_height": None if camera_height is None else float(camera_height),
        "gl": render.gl,
    }
    cells = out / "cells"
    cells.mkdir(parents=True, exist_ok=True)
    keyed = {path: cells / f"{path.stem}-{key}.json" for path, key in _cell_keys(task, preset, files).items()}
    missing = [path for path, cell in keyed.items() if not cell.is_file()]
    with tqdm(
        total=len(files),
        initial=len(files) - len(missing),
        desc=f"ant routes under {preset.name}",
        unit="route",
        delay=1.0,
    ) as bar:
        for path, record in _computed(missing, task, scheduler):
            write_json(keyed[path], record)
            bar.update()
    done = [json.loads(keyed[path].read_text()) for path in files]
    rows = [tuple(r) for d in done for r in d["rows"]]
    catchment = [tuple(c) for d in done for c in d["catchment"]]
    timings = [tuple(t) for d in done for t in d["timings"]]
    write_csv(out / "results.csv", list(ROUTE_COLUMNS), rows)
    write_csv(out / "catchment.csv", list(CATCHMENT_COLUMNS), catchment)
    write_csv(out / "timings.csv", list(TIMING_COLUMNS), timings)
    table = [dict(zip(ROUTE_COLUMNS + TIMING_COLUMNS[2:], r + t[2:])) for r, t in zip(rows, timings)]
    points = [dict(zip(CATCHMENT_COLUMNS, c)) for c in catchment]
    summary = {name: _summary([t for t in table if t["model"] == name]) for name in models}
    reach = {name: _reach([p for p in points if p["model"] == name], offsets_m) for name in models}
    _plot(out / "antroutes_protocol.png", points, models, offsets_m, preset.name)
    return _record(preset, models, summary, reach, offsets_m, len(files), len(missing))


def _computed(paths: list, task: dict, scheduler: str):
    """(route file, its cell's record) for each of ``paths``, as each finishes."""
    if not paths:
        return
    if scheduler == SERIAL:
        for path in paths:
            yield path, route_cell(str(path), task)
        return
    from distributed import as_completed

    client = connect(None if scheduler == "local" else scheduler, None, print)
    try:
        futures = {client.submit(route_cell, str(path), task, pure=False): path for path in paths}
        for future in as_completed(futures):
            yield futures[future], future.result()
    finally:
        disconnect(client)  # and the LocalCluster it started


def _cell_keys(task: dict, preset, files: list) -> dict:
    """Each route file's cell key: what its rows depend on, the task, the protocol's settings, the
    route file's bytes, the ant world's spec and the code of the sensor, models, agent, renderer
    and the cell (all but the route computed once)."""
    import worlds
    from sim.render.survey import render_code_digest

    common = {
        "task": {k: v for k, v in task.items() if k != "gl"},
        "protocol": preset.to_dict(),
        "world": worlds.load_world("antworld").spec_hash(),
        "code": code_digest(
            "scenefam/*.py",
            "scenefam/models/*.py",
            "sim/agents/*.py",
            "sim/io/routes.py",
            "sim/protocols.py",
            "sim/experiments/antroutes_cells.py",
        ),
        "render": render_code_digest(),
    }

    def key(path: Path) -> str:
        blob = json.dumps({**common, "route": hashlib.sha256(path.read_bytes()).hexdigest()}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    return {path: key(path) for path in files}


def _record(preset, models, summary, reach, offsets_m, routes: int, computed: int) -> dict:
    lines = [
        f"Ant routes under {preset.name} ({preset.reference}): {routes} routes ({computed} computed now); "
        f"{preset.sensor.view_shape[1]} x {preset.sensor.view_shape[0]} field view, scan {preset.scan_deg:g} deg in "
        f"{preset.interval_deg:g}, {preset.step_m * 100:g} cm steps, a snapshot at every "
        f"{preset.learn_every_points}th recorded point, "
        f"reset beyond {preset.reset_m * 100:g} cm, goal within {preset.goal_m * 100:g} cm, {preset.max_steps} steps",
        "model              completed  resets: median, max   steps median   memory   learn s   s a step",
    ]
    for name in models:
        s = summary[name]
        lines.append(
            f"{name:17s}  {s['completed']:3d}/{s['routes']:<3d}   {s['resets_median']:6.1f} {s['resets_max']:4d}"
            f"        {s['steps_median']:7.1f}   {s['memory_bytes']:8,d}  {s['learn_s']:7.3f}"
            f"   {s['seconds_per_step']:.3f}"
        )
    lines.append(
        f"catchment: share of test points whose recovered heading is within {WITHIN_DEG:g} deg of the route's, "
        "by distance off the route"
    )
    lines.append("model              reading   " + "  ".join(f"{o * 100:4.0f} cm" for o in offsets_m))
    for name in models:
        for reading in READINGS:
            key = "within" if reading == "circle" else f"within_{reading}"
            lines.append(
                f"{name:17s}  {reading:8s}  " + "  ".join(f"{reach[name][_key(o)][key]:7.2f}" for o in offsets_m)
            )
    first = reach[next(iter(models))]
    lines.append(
        "the nearest vegetation (the mesh above 5 mm), median over the test points: "
        + ", ".join(f"{o * 100:g} cm off: {first[_key(o)]['vegetation_m_median'] * 100:.1f} cm" for o in offsets_m)
    )
    chance = _chance(preset.scan_deg)
    lines.append(
        "  circle: the best of the whole circle against the route's heading; scan: the best of the protocol's "
        "scan about the route's heading; rejoin: the whole circle's best against the bearing to the route "
        f"{preset.reset_m * 100:g} cm ahead. A heading drawn at random would be within {WITHIN_DEG:g} deg at "
        + ", ".join(f"{reading} {share:.2f}" for reading, share in chance.items())
    )
    return {
        "protocol": preset.to_dict(),
        "models": summary,
        "catchment": reach,
        "chance": chance,
        "routes": routes,
        "computed": computed,
        "lines": lines,
    }


def _chance(scan_deg: float) -> dict:
    """The share within ``WITHIN_DEG`` of a heading drawn uniformly from what each reading searches."""
    circle = 2 * WITHIN_DEG / 360.0
    return {"circle": circle, "scan": min(1.0, 2 * WITHIN_DEG / scan_deg), "rejoin": circle}


def _key(offset: float) -> str:
    return f"{offset:.2f}"


def _summary(rows: list[dict]) -> dict:
    steps = sum(t["steps"] for t in rows)
    return {
        "routes": len(rows),
        "completed": sum(t["success"] for t in rows),
        "resets": [t["resets"] for t in rows],
        "resets_median": float(np.median([t["resets"] for t in rows])) if rows else math.nan,
        "resets_max": max((t["resets"] for t in rows), default=0),
        "steps_median": float(np.median([t["steps"] for t in rows])) if rows else math.nan,
        "memory_bytes": int(np.median([t["memory_bytes"] for t in rows])) if rows else 0,
        "learn_s": round(float(np.median([t["learn_s"] for t in rows])), 4) if rows else math.nan,
        "seconds_per_step": round(sum(t["run_s"] for t in rows) / steps, 4) if steps else math.nan,
    }


def _reach(points: list[dict], offsets_m) -> dict:
    """Per offset: the share within ``WITHIN_DEG`` and the median error, for the whole circle
    (``within``, ``median_error_deg``) and for each other reading (``within_scan``, ...)."""
    out = {}
    for offset in offsets_m:
        at = [p for p in points if p["offset_m"] == float(offset)]
        entry: dict = {"points": len(at)}
        for reading, column in READINGS.items():
            errors = np.array([p[column] for p in at])
            suffix = "" if reading == "circle" else f"_{reading}"
            entry[f"within{suffix}"] = round(float((errors <= WITHIN_DEG).mean()), 3) if len(errors) else math.nan
            entry[f"median_error_deg{suffix}"] = round(float(np.median(errors)), 1) if len(errors) else math.nan
        entry["vegetation_m_median"] = round(float(np.median([p["vegetation_m"] for p in at])), 3) if at else None
        tied = [p["tied_turns"] for p in at if p["tied_turns"] >= 0]
        entry["tied_turns_mean"] = round(float(np.mean(tied)), 2) if tied else None
        out[_key(offset)] = entry
    return out


def _plot(path, points, models, offsets_m, name) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    cm = [o * 100 for o in offsets_m]
    for model in models:
        reach = _reach([p for p in points if p["model"] == model], offsets_m)
        axes[0].plot(cm, [reach[_key(o)]["median_error_deg"] for o in offsets_m], "o-", label=model)
        axes[1].plot(cm, [reach[_key(o)]["within"] for o in offsets_m], "o-", label=model)
    axes[0].set(xlabel="distance off the route (cm)", ylabel="median heading error (deg)", title=f"{name}: catchment")
    axes[1].axhline(0.8, color="gray", lw=0.8, ls="--")
    axes[1].axhline(2 * WITHIN_DEG / 360.0, color="gray", lw=0.8, ls=":", label="a random heading")
    axes[1].set(
        xlabel="distance off the route (cm)",
        ylabel=f"share within {WITHIN_DEG:g} deg of the route",
        ylim=(0, 1.02),
        title="heading recovered (the whole circle, 2 deg)",
    )
    for ax in axes:
        ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, path)


SPEC = Experiment(
    name="antroutes_protocol",
    run=run,
    figure="antroutes_protocol.png",
    claim="(ours) The ant routes as Ardin et al. 2016 run them (BoB's port): routes completed, resets, catchment.",
    regions=(),
    renders=True,
    study=True,
    data=DATA,
    quick={"routes": 1, "models": ("perfect_memory",), "catchment_every_m": 2.0},
    rows=(
        Row(
            "ant routes under ardin2016, perfect memory: routes completed",
            "models/perfect_memory/completed",
            "-",
        ),
        Row(
            "ant routes under ardin2016, perfect memory: share of headings within 45 deg at 25 cm",
            "catchment/perfect_memory/0.25/within",
            "-",
        ),
    ),
)
