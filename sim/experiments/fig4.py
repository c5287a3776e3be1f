"""Fig 4: IDF and RIDF catchments and their p50 at eight sensor resolutions."""

from __future__ import annotations

from pathlib import Path

import scenefam
from sim.experiments.base import save
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots import pyplot

PAPER = {"idf_p50": {10: 0.86, 20: 0.56, 80: 0.36}, "ridf_p50": {10: 13.3, 20: 9.4, 80: 6.0}}


def run(survey, out: Path, *, resolutions=(10, 20, 30, 40, 50, 60, 70, 80), levels: int = 10) -> dict:
    """IDF and RIDF curves and their p50 for eight sensor resolutions."""
    lat = survey.lattice
    plt = pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    rows, idf_p50, ridf_p50 = [], {}, {}
    survey.views_at(resolutions, levels)  # all resolutions in one pass over the panoramas
    for n in resolutions:
        views = survey.views(n, levels)
        t = scenefam.idf(views, lat)
        r = scenefam.ridf(views, geometry="polar")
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
    return {"idf_p50": idf_p50, "ridf_p50": ridf_p50, "idf_falls": falling_t, "ridf_falls": falling_r, "lines": lines}


SPEC = Experiment(
    name="fig4",
    run=run,
    figure="fig4_catchments.png",
    claim="Translational and rotational catchments narrow as sensor resolution rises (p50 falls).",
    quick={"resolutions": (10, 20)},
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
        ),
    ),
)
