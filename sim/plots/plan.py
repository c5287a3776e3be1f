"""A world's top-down plan drawn with matplotlib: walls, furniture footprints, meshes seen from
above, and the survey lattice labelled by transect and point (every fifth, and each region's
first and last)."""

from __future__ import annotations

import numpy as np

from worlds.check import survey_grid
from worlds.model import mesh_soups, world_parts
from worlds.plan import MAX_PLAN_TRIANGLES, plan_footprints
from worlds.spec import World


def plan_axes(ax, world: World, *, lattice_labels: bool = True) -> None:
    """Draw the plan of ``world`` (parts from above, spaces, survey nodes, trajectories) on ``ax``."""
    from matplotlib.patches import Polygon

    parts = world_parts(world)
    for corners, colour, _ in plan_footprints(world, parts):
        ax.add_patch(Polygon(corners, closed=True, facecolor=colour, edgecolor="k", linewidth=0.2))
    triangles = _mesh_plan(ax, world)
    for space in world.spaces:
        (x0, y0), (x1, y1) = space.min, space.max
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], "k:", lw=0.6)
        ax.text(x0 + 0.1, y1 - 0.25, space.name, fontsize=8, style="italic")
    if world.survey is not None:
        lattice = survey_grid(world)
        xy = lattice.xy
        ax.plot(xy[:, 0], xy[:, 1], ".", ms=1.5, color="tab:blue")
        for region in world.survey.regions if lattice_labels else ():
            sub = survey_grid(world, [region.name])
            t_lo, t_hi = region.transects
            p_lo, p_hi = region.points
            for t, p, (x, y) in zip(sub.transects, sub.points, sub.xy):
                if p == p_lo and (t % 5 == 0 or t in (t_lo, t_hi)):
                    ax.text(x - 0.08, y, f"t{t}", fontsize=5, ha="right", va="center", color="tab:blue")
                if t == t_lo and (p % 5 == 0 or p in (p_lo, p_hi)):
                    ax.text(x, y - 0.08, f"p{p}", fontsize=5, ha="center", va="top", color="tab:blue", rotation=90)
    for traj in world.trajectories:
        pts = np.asarray(traj.waypoints)
        ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:red", lw=1, label=f"trajectory {traj.name}")
    if world.trajectories:
        ax.legend(loc="upper right", fontsize=7)
    ax.set(
        aspect="equal",
        xlabel="x east (m)",
        ylabel="y north (m)",
        title=f"{world.name}: {len(parts)} parts"
        + (f", {triangles:,} mesh triangles" if triangles else "")
        + (f", {len(survey_grid(world))} survey nodes" if world.survey else ""),
    )
    ax.autoscale_view()


def _mesh_plan(ax, world: World) -> int:
    """The meshes' triangles from above in their colours, the highest drawn last; how many the
    meshes hold."""
    from matplotlib.collections import PolyCollection

    soups = [soup for _, group in mesh_soups(world) for soup in group]
    if not soups:
        return 0
    tris = np.concatenate([s.triangles for s in soups])
    colours = np.concatenate([s.colours for s in soups])
    order = np.argsort(tris[:, :, 2].max(axis=1), kind="stable")[-MAX_PLAN_TRIANGLES:]
    ax.add_collection(
        PolyCollection(tris[order, :, :2], facecolors=colours[order], edgecolors="none", linewidths=0, zorder=1)
    )
    return len(tris)
