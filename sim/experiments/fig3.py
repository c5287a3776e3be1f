"""Fig 3: the laboratory's familiarity landscape, the mean SAD of every node's view against all."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from sim.experiments.base import save
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots import pyplot

PAPER = "mean SAD ~1.2e4 in the middle of the room to ~1.7e4 next to the door at t40 p1; a ridge along transects 22-23"


def run(survey, out: Path, *, resolution: int = 100, levels: int = 10) -> dict:
    """The laboratory's familiarity landscape: mean SAD of every node against all others."""
    lat = survey.lattice
    land = scenefam.familiarity_landscape(survey.views(resolution, levels))
    table, t0, p0 = lat.grid()
    grid = land[table]
    middle = grid[15:25, 17:28].mean()
    door = float(land[lat.index(40, 1)])
    top = int(np.argmax(land))
    rows_mean = grid[:, 12:33].mean(axis=1)  # across the island's points
    ridge = rows_mean[21:23].mean() - 0.5 * (rows_mean[17:20].mean() + rows_mean[25:28].mean())
    plt = pyplot()
    fig = plt.figure(figsize=(12, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    px, ty = np.meshgrid(np.arange(table.shape[1]) + p0, np.arange(table.shape[0]) + t0)
    ax.plot_surface(px, ty, grid, cmap="viridis", linewidth=0)
    ax.set(
        xlabel="point",
        ylabel="transect",
        zlabel="mean SAD",
        title=f"Fig 3: familiarity landscape ({resolution}x{resolution})",
    )
    ax2 = fig.add_subplot(1, 2, 2)
    im = ax2.imshow(
        grid,
        origin="lower",
        cmap="viridis",
        extent=(p0 - 0.5, p0 + table.shape[1] - 0.5, t0 - 0.5, t0 + table.shape[0] - 0.5),
    )
    fig.colorbar(im, ax=ax2, label="mean SAD")
    ax2.set(xlabel="point (west to east)", ylabel="transect (south to north)", title="seen from above")
    save(fig, out / "fig3_landscape.png")
    write_csv(
        out / "results.csv",
        ["transect", "point", "mean_sad"],
        [(int(t), int(p), round(float(v), 3)) for t, p, v in zip(lat.transects, lat.points, land)],
    )
    result = {
        "middle_mean": float(middle),
        "door_t40_p1": door,
        "max": float(land.max()),
        "max_at": [int(lat.transects[top]), int(lat.points[top])],
        "min": float(land.min()),
        "ridge_t22_23_minus_flanks": float(ridge),
    }
    lines = [
        f"Fig 3: familiarity landscape of the lab at {resolution}x{resolution}, {levels} levels (1800 nodes)",
        f"middle of the room {middle:.0f}; next to the door (t40 p1) {door:.0f}; "
        f"range {land.min():.0f}..{land.max():.0f} "
        f"(max at t{result['max_at'][0]} p{result['max_at'][1]}); transects 22-23 minus their flanks: {ridge:+.0f}",
        f"paper: {PAPER}",
    ]
    return {**result, "lines": lines}


SPEC = Experiment(
    name="fig3",
    run=run,
    figure="fig3_landscape.png",
    claim="The lab holds abundant visual information: a shallow trough, lowest mid-room, highest by the door "
    "(t40 p1), a ridge along transects 22-23.",
    quick={"resolution": 20},
    rows=(
        Row("mean SAD, middle of the room", "middle_mean", "~1.2e4"),
        Row(
            "mean SAD, next to the door (t40 p1)",
            "door_t40_p1",
            "~1.7e4",
            "higher by the door than mid-room",
            lambda r: r["door_t40_p1"] > r["middle_mean"],
        ),
        Row(
            "transects 22-23 above their flanks (ridge)",
            "ridge_t22_23_minus_flanks",
            "a ridge",
            "a ridge along t22-23",
            lambda r: r["ridge_t22_23_minus_flanks"] > 0,
        ),
    ),
)
