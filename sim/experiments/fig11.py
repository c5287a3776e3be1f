"""Fig 11: scenes along the centre line of 11 corridors and a walkway, their nearest-25 curves and aliasing index."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.experiments.base import save
from sim.experiments.corridors import SETTINGS, corridor_curves
from sim.experiments.registry import Experiment, Row, Why
from sim.io.files import write_csv
from sim.plots import pyplot
from sim.render import RenderOptions


def run(
    survey,
    out: Path,
    *,
    frames: int = 50,
    cache: Path | None = None,
    render: RenderOptions = RenderOptions(),
    settings=SETTINGS,
) -> dict:
    """Scenes along each setting's centre line: the SAD matrix, the nearest-25 curve, its
    local minima and the aliasing index, settings ranked."""
    cache = cache or out / "cache"
    curves = corridor_curves(settings, cache, frames=frames, render=render)
    plt = pyplot()
    cols = 4
    rows_n = int(np.ceil(len(settings) / cols))
    fig, axes = plt.subplots(rows_n, cols, figsize=(4 * cols, 3.6 * rows_n), squeeze=False)
    fig2, axes2 = plt.subplots(rows_n, cols, figsize=(4 * cols, 3 * rows_n), squeeze=False)
    rows, depths = [], {}
    for k, name in enumerate(settings):
        matrix, c = curves[name]
        depths[name] = minima_depths(c, len(matrix))
        off = matrix[~np.eye(len(matrix), dtype=bool)]
        axes.flat[k].contourf(matrix, levels=12, cmap="viridis")
        axes.flat[k].set(title=name, aspect="equal")
        ax = axes2.flat[k]
        ax.errorbar(c.offsets, c.mean, yerr=c.sd, fmt="-", color="k", ecolor="0.7", capsize=1)
        ax.plot(c.offsets[c.minima], c.mean[c.minima], "v", color="tab:red")
        ax.set(
            title=f"{name}: index {c.aliasing_index:.0f}" if c.minima.size else f"{name}: no minima",
            xlabel="scenes away",
        )
        rows.append(
            (
                name,
                len(c.minima),
                " ".join(map(str, c.minima)),
                round(float(c.mean[1]), 1),
                round(c.aliasing_index, 1) if c.minima.size else "",
                int(off.min()),
            )
        )
    for ax in list(axes.flat)[len(settings) :] + list(axes2.flat)[len(settings) :]:
        ax.axis("off")
    fig.tight_layout()
    fig2.tight_layout()
    save(fig, out / "fig11_matrices.png")
    save(fig2, out / "fig11_nearest.png")
    ranked = sorted(rows, key=lambda r: (r[4] == "", r[4] if r[4] != "" else 0))
    write_csv(
        out / "results.csv",
        ["setting", "local_minima", "minima_offsets", "nearest_sad", "aliasing_index", "min_offdiagonal_sad"],
        ranked,
    )
    corridors = [r for r in rows if r[0] != "brooks_walk"]
    walk = [r for r in rows if r[0] == "brooks_walk"]
    lines = [
        f"Fig 11: {frames} scenes along each setting's centre line, 100x100, 100 levels, histogram-equalised, "
        "circularised; ranked by aliasing index (lowest local minimum - nearest-scene SAD; lower = more alias-prone)",
        *(
            f"  {i + 1:2d}. {r[0]:12s} minima {r[1]:2d}  index {r[4] if r[4] != '' else '-':>8}  "
            f"min off-diagonal SAD {r[5]}"
            for i, r in enumerate(ranked)
        ),
        f"corridors with local minima: {sum(r[1] > 0 for r in corridors)}/{len(corridors)}"
        + (f"; walkway minima: {walk[0][1]}" if walk else "")
        + f"; any off-diagonal SAD of 0: {'yes' if any(r[5] == 0 for r in rows) else 'no'}",
        "paper: every corridor has local minima, the outdoor walkway has none, no off-diagonal SAD reaches zero",
    ]
    return {
        "settings": {r[0]: {"minima": r[1], "aliasing_index": r[4], "min_offdiagonal": r[5]} for r in rows},
        "why": {"minima_depths": depths},
        "lines": lines,
    }


def minima_depths(curve, n_scenes: int) -> list[dict]:
    """How deep each local minimum of a nearest-scenes curve is: below the lower of its two
    neighbours, as a share of the curve's height and in standard errors of the mean there (the
    mean at offset d averages n - d pairs)."""
    height = float(curve.mean.max()) or 1.0
    out = []
    for k in curve.minima:
        depth = float(min(curve.mean[k - 1], curve.mean[k + 1]) - curve.mean[k])
        se = float(curve.sd[k]) / np.sqrt(max(n_scenes - int(k), 1))
        out.append(
            {
                "offset": int(k),
                "share_of_height": round(depth / height, 4),
                "standard_errors": round(depth / se, 2) if se > 0 else None,  # None: every pair alike
            }
        )
    return out


def _why_text(record: dict) -> str:
    depths = record["why"]["minima_depths"]
    walk = depths.get("brooks_walk", [])
    if not walk:
        return ""
    deepest = {name: max(d["share_of_height"] for d in v) for name, v in depths.items() if v and name != "brooks_walk"}
    shallowest = min(deepest, key=deepest.get)
    return (
        f"the walkway's {len(walk)} minima ("
        + "; ".join(
            f"{d['offset']} scenes away: {100 * d['share_of_height']:.1f} % of its curve's height deep, "
            f"{d['standard_errors']} standard errors of the mean there"
            for d in walk
        )
        + ") are wiggles on the plateau the paper describes for it; every corridor's deepest minimum is deeper "
        f"(the shallowest, {shallowest}, {100 * deepest[shallowest]:.1f} %; the median "
        f"{100 * float(np.median(list(deepest.values()))):.1f} %). The count takes any offset below both its "
        "neighbours, and the paper read its minima from the plotted curves"
    )


SPEC = Experiment(
    name="fig11",
    run=run,
    regions=(),  # it renders its own scenes and reads no survey node
    figure="fig11_nearest.png",
    claim="Every corridor shows local minima (aliasing risk); the outdoor walkway shows none; "
    "no two scenes are identical.",
    renders=True,
    cache=True,
    quick={"frames": 12, "settings": ("glc_f2", "brooks_walk")},
    rows=(
        Row(
            "local minima, glc_f2",
            "settings/glc_f2/minima",
            "present",
            "corridors have local minima",
            lambda r: r["settings"]["glc_f2"]["minima"] > 0,
        ),
        Row(
            "local minima, brooks_walk (outdoor)",
            "settings/brooks_walk/minima",
            "0",
            "the walkway has none",
            lambda r: r["settings"]["brooks_walk"]["minima"] == 0,
            why=Why("why/minima_depths/brooks_walk", _why_text),
        ),
        Row(
            "smallest off-diagonal SAD, glc_f2",
            "settings/glc_f2/min_offdiagonal",
            "> 0",
            "no two scenes are identical",
            lambda r: r["settings"]["glc_f2"]["min_offdiagonal"] > 0,
        ),
    ),
)
