"""Run maps in the paper's style: lattice nodes, the training path in blue, agent paths in red,
considered views as dots, over contour shading of familiarity (dark: familiar, as the paper
draws it, with a colour bar in SAD) with quiver arrows."""

from __future__ import annotations

import numpy as np

import scenefam
from sim.plots import pyplot

FAMILIARITY_LABEL = "familiarity: least SAD over memory and turns (dark: familiar)"


def draw_map(
    ax,
    lattice: scenefam.Lattice,
    table: scenefam.RotationMatch | None,
    *,
    route_xy=None,
    runs=(),
    title: str = "",
    arrows: bool = True,
    legend: bool = True,
    colour_bar: bool = True,
    bar_label: str = FAMILIARITY_LABEL,
    arrow_colour: str = "tab:red",
) -> None:
    """One map panel. ``runs`` holds (positions_xy, considered_xy, success) per agent run;
    ``table`` (None: the bare lattice) shades the nodes, low SAD dark, with a colour bar
    titled ``bar_label`` (another layer than familiarity, a volcano, says what it shades)."""
    xy = lattice.xy
    if table is not None:
        fam = np.asarray(table.familiarity, float)
        shading = ax.tricontourf(xy[:, 0], xy[:, 1], fam, levels=14, cmap="Greys_r")
        if colour_bar:
            bar = ax.figure.colorbar(shading, ax=ax, shrink=0.8, pad=0.02)
            bar.set_label(bar_label, fontsize=7)
            bar.ax.tick_params(labelsize=6)
    ax.plot(xy[:, 0], xy[:, 1], ".", ms=1.0, color="0.6")
    if arrows and table is not None:
        east, north = scenefam.quiver_arrows(table)
        ax.quiver(xy[:, 0], xy[:, 1], east, north, color=arrow_colour, scale=45, width=0.002, alpha=0.6)
    if route_xy is not None:
        r = np.asarray(route_xy)
        ax.plot(r[:, 0], r[:, 1], "-", color="tab:blue", lw=2.5, label="training path")
        ax.plot(*r[-1], "o", color="tab:blue", ms=6, label="route end")
    labelled = set()

    def once(label):  # one legend entry per kind of mark, however many runs
        if label in labelled:
            return None
        labelled.add(label)
        return label

    for path, considered, success in runs:
        p = np.asarray(path)
        if len(considered):
            c = np.asarray(considered)
            ax.plot(c[:, 0], c[:, 1], ".", ms=1.5, color="orange", label=once("considered views"))
        ax.plot(
            p[:, 0],
            p[:, 1],
            "-",
            color="red" if success else "darkred",
            lw=1.0,
            alpha=0.9,
            label=once("agent path (reached the end)" if success else "agent path (failed)"),
        )
        ax.plot(*p[0], "^", color="red" if success else "black", ms=4, label=once("start"))
    ax.set(aspect="equal", title=title, xlabel="x east (m)", ylabel="y north (m)")
    if legend and (route_xy is not None or len(runs)):
        ax.legend(loc="upper right", fontsize=7, framealpha=0.8)


def run_xy(lattice: scenefam.Lattice, result) -> tuple[np.ndarray, np.ndarray]:
    """The agent's path and every considered view, as (x, y) for a landscape run."""
    xy = lattice.xy
    path = xy[np.asarray(result.positions, int)]
    considered = [xy[c.position] for s in result.steps for c in s.considered]
    return path, np.asarray(considered).reshape(-1, 2)


def run_panel(lattice, table, route_xy, runs, title: str, *, arrows: bool = False) -> dict:
    """One map of runs, as ``save_maps`` takes it: ``table`` the per-node familiarity shading,
    ``route_xy`` the training path, ``runs`` as (path, considered views, success) in metres."""
    return {"lattice": lattice, "table": table, "route_xy": route_xy, "runs": runs, "title": title, "arrows": arrows}


def save_maps(path, panels, *, ncols: int = 2, size: float = 5.5) -> None:
    """Draw ``panels`` (dicts of draw_map keywords) in a grid and save the PNG atomically."""
    from sim.io.files import save_figure

    plt = pyplot()
    n = len(panels)
    rows = (n + ncols - 1) // ncols
    fig, axes = plt.subplots(rows, min(ncols, n), figsize=(size * min(ncols, n), size * rows), squeeze=False)
    for ax, panel in zip(axes.flat, panels):
        draw_map(ax, **panel)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.tight_layout()
    save_figure(fig, path, dpi=100, bbox_inches="tight")  # a long title is kept whole
    plt.close(fig)


def save_world_plan(world, path, *, dpi: int = 130) -> None:
    """Write the top-down plan of ``world`` (``sim.plots.plan.plan_axes``) as a PNG, atomically."""
    from sim.io.files import save_figure
    from sim.plots.plan import plan_axes

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 8))
    plan_axes(ax, world)
    save_figure(fig, path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
