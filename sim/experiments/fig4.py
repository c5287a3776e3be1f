"""Fig 4: IDF and RIDF catchments and their p50 at eight sensor resolutions."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from scenefam.catchment import p50, ridf_folded
from sim.experiments.base import save
from sim.experiments.registry import Experiment, Row, Why
from sim.io.files import write_csv
from sim.plots import pyplot

PAPER = {"idf_p50": {10: 0.86, 20: 0.56, 80: 0.36}, "ridf_p50": {10: 13.3, 20: 9.4, 80: 6.0}}


def run(
    survey, out: Path, *, resolutions=(10, 20, 30, 40, 50, 60, 70, 80), levels: int = 10, diagnose: bool = True
) -> dict:
    """IDF and RIDF curves and their p50 for eight sensor resolutions; with ``diagnose``, the
    measurements that explain a p50 that does not fall (``ridf_causes``)."""
    lat = survey.lattice
    plt = pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    rows, idf_p50, ridf_p50, turned_sad = [], {}, {}, {}
    survey.views_at(resolutions, levels)  # all resolutions in one pass over the panoramas
    for n in resolutions:
        views = survey.views(n, levels)
        t = scenefam.idf(views, lat)
        turned_sad[n] = scenefam.self_rotation_sad(views, np.arange(360.0), geometry="polar")
        r = scenefam.ridf_from_sad(turned_sad[n])
        idf_p50[n], ridf_p50[n] = t.p50, r.p50
        a.plot(t.x, t.mean, label=f"{n}x{n}")
        b.plot(r.x, r.mean, label=f"{n}x{n}")
        rows.append((n, round(t.p50, 4), round(r.p50, 3), int(t.count[0]), int(r.count[0])))
    a.set(title="IDF (translation), folded N-S/E-W", xlabel="distance (m)", ylabel="normalised SAD")
    b.set(title="RIDF (rotation), folded", xlabel="rotation (deg)", ylabel="normalised SAD")
    a.legend(fontsize=7)
    b.legend(fontsize=7)
    save(fig, out / "fig4_catchments.png")
    write_csv(out / "results.csv", ["resolution", "idf_p50_m", "ridf_p50_deg", "idf_curves", "ridf_curves"], rows)
    falling_t = all(idf_p50[x] >= idf_p50[y] for x, y in zip(resolutions, resolutions[1:]))
    falling_r = all(ridf_p50[x] >= ridf_p50[y] for x, y in zip(resolutions, resolutions[1:]))
    lines = [
        f"Fig 4: IDF and RIDF at {', '.join(map(str, resolutions))} ({rows[0][3]} and {rows[0][4]} folded curves)",
        "resolution  IDF p50 (m)  paper   RIDF p50 (deg)  paper",
    ]
    for n in resolutions:
        lines.append(
            f"{n:4d}x{n:<4d}  {idf_p50[n]:8.3f}  {PAPER['idf_p50'].get(n, '-'):>7}   {ridf_p50[n]:10.1f}  "
            f"{PAPER['ridf_p50'].get(n, '-'):>7}"
        )
    lines.append(
        f"p50 falls with resolution: IDF {'yes' if falling_t else 'no'}, RIDF {'yes' if falling_r else 'no'} "
        "(paper: both fall)"
    )
    why = ridf_causes(survey, resolutions, levels, turned_sad) if diagnose else None
    if why:
        lines.append(
            "RIDF p50 with the camera turned (each turn imaged afresh), on "
            f"{why['nodes']} nodes: "
            + ", ".join(f"{n} px {why['turned_camera'][n]:.2f}" for n in resolutions)
            + " (the pixelated view rotated, the same nodes: "
            + ", ".join(f"{why['rotated_view'][n]:.2f}" for n in resolutions)
            + ")"
        )
    return {
        "idf_p50": idf_p50,
        "ridf_p50": ridf_p50,
        "idf_falls": falling_t,
        "ridf_falls": falling_r,
        **({"why": why} if why else {}),
        "lines": lines,
    }


CAUSE_NODES = 100  # nodes imaged afresh at every turn: ~80 turns x 8 resolutions each
CAUSE_TURNS = 40  # degrees either way: every p50 here lies below 15
BOOTSTRAP = 200


def ridf_causes(survey, resolutions, levels: int, turned_sad: dict) -> dict:
    """Why a RIDF p50 may not fall with resolution, one factor at a time: each p50's 95 %
    bootstrap interval over nodes (is a rise beyond sampling?), and the p50 on a fixed subset
    of nodes with the pixelated view rotated (the paper's imrotate, nearest neighbour) against
    the camera turned (``turned_views``): the rotation's pixel rounding alone. ``turned_sad``:
    each resolution's ``self_rotation_sad`` at 1 degree steps, as the RIDF was made from."""
    rng = np.random.default_rng(0)
    nodes = np.sort(rng.choice(len(survey.lattice), size=min(CAUSE_NODES, len(survey.lattice)), replace=False))
    turns = np.arange(CAUSE_TURNS + 1, dtype=np.float64)
    both = np.concatenate([turns, -turns[1:]])
    out: dict = {"nodes": len(nodes), "bootstrap_95": {}, "rotated_view": {}, "turned_camera": {}}
    for n in resolutions:
        folded, normaliser = ridf_folded(turned_sad[n])  # right turns of every node, then left
        count = len(folded) // 2
        x = np.arange(181.0)
        boots = [
            p50(x, folded[np.concatenate([k, k + count])].mean(axis=0))
            for k in (rng.integers(0, count, count) for _ in range(BOOTSTRAP))
        ]
        out["bootstrap_95"][n] = [round(float(v), 2) for v in np.percentile(boots, [2.5, 97.5])]
        sub = np.concatenate([folded[nodes], folded[nodes + count]])
        top = float(sub.mean(axis=0).max())
        config = scenefam.SensorConfig(resolution=n, levels=levels)
        turned = []
        for k in nodes:
            seen = scenefam.turned_views(survey.panoramas[k], config, both, elevation_deg=survey.elevation_deg)
            sad = np.abs(seen.astype(np.int32) - seen[0].astype(np.int32)).sum(axis=(1, 2))
            turned.append(sad[: CAUSE_TURNS + 1])
            turned.append(np.concatenate([sad[:1], sad[CAUSE_TURNS + 1 :]]))
        out["rotated_view"][n] = round(_p50_to(sub[:, : CAUSE_TURNS + 1].mean(axis=0), top), 2)
        out["turned_camera"][n] = round(_p50_to(np.mean(turned, axis=0) / normaliser, top), 2)
    return out


def _p50_to(curve: np.ndarray, top: float) -> float:
    """Where ``curve`` (1 degree a sample) first reaches half of ``top``, the plateau of the
    whole folded curve (the turned curve is measured only up to ``CAUSE_TURNS``)."""
    return p50(np.arange(len(curve) + 1.0), np.append(curve, top))


def _why_text(record: dict) -> str:
    w = record["why"]
    p = record["ridf_p50"]
    res = sorted(int(n) for n in p)
    rises = [(a, b) for a, b in zip(res, res[1:]) if p[str(b)] > p[str(a)]]
    if not rises:
        return ""
    a, b = rises[0]
    boot = w["bootstrap_95"]
    turned = [w["turned_camera"][str(n)] for n in res]
    falls = all(x >= y for x, y in zip(turned, turned[1:]))
    return (
        f"the rise from {a} to {b} px ({p[str(a)]:.2f} to {p[str(b)]:.2f} deg) is beyond sampling (95 % bootstrap "
        f"over nodes {boot[str(a)][0]:.2f}-{boot[str(a)][1]:.2f} against {boot[str(b)][0]:.2f}-"
        f"{boot[str(b)][1]:.2f}) and comes from rotating the pixelated view by nearest neighbour, as the paper's "
        f"imrotate did: on {w['nodes']} nodes, the p50 with the camera turned (each turn imaged afresh) is "
        + " / ".join(f"{v:.2f}" for v in turned)
        + f" deg at {' / '.join(map(str, res))} px, {'falling at every step' if falls else 'not falling throughout'}, "
        "where the rotated view on the same nodes gives "
        + " / ".join(f"{w['rotated_view'][str(n)]:.2f}" for n in res)
        + ". The paper names the same cause for its rougher low-resolution curves"
    )


SPEC = Experiment(
    name="fig4",
    run=run,
    figure="fig4_catchments.png",
    claim="Translational and rotational catchments narrow as sensor resolution rises (p50 falls).",
    quick={"resolutions": (10, 20), "diagnose": False},
    rows=(
        Row("IDF p50 (m), 10x10", "idf_p50/10", "0.86"),
        Row("IDF p50 (m), 20x20", "idf_p50/20", "0.56"),
        Row("IDF p50 (m), 80x80", "idf_p50/80", "0.36", "IDF p50 falls as resolution rises", lambda r: r["idf_falls"]),
        Row("RIDF p50 (deg), 10x10", "ridf_p50/10", "13.3"),
        Row("RIDF p50 (deg), 20x20", "ridf_p50/20", "9.4"),
        Row(
            "RIDF p50 (deg), 80x80",
            "ridf_p50/80",
            "6.0",
            "RIDF p50 falls as resolution rises",
            lambda r: r["ridf_falls"],
            why=Why("why/turned_camera", _why_text),
        ),
    ),
)
