"""The core demonstration on a synthetic landscape: a ray-cast box room surveyed on the
lattice, then its familiarity landscape, IDF/RIDF catchments and a route's quiver map."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import scenefam
from sim.io.files import save_figure, write_csv, write_json, write_text
from sim.synthetic import BoxRoom


def run_demo(
    out_dir: str | Path,
    *,
    transects: int = 40,
    points: int = 45,
    resolution: int = 40,
    levels: int = 10,
    geometry: str = "polar",
    interval_deg: float = 2.0,
    seed: int = 0,
) -> dict:
    """Survey a panelled box of the laboratory's size (7.3 m x 6.9 m x 2.8 m, grown if the
    lattice needs more room) on a centred ``transects`` x ``points`` lattice, and write the
    core analyses."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for name, value in (("transects", transects), ("points", points)):
        if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= 200:
            raise ValueError(f"{name}={value!r} must be a whole number of lattice rows from 2 to 200")
    scenefam.angles_for_interval(interval_deg)
    out = Path(out_dir)
    start = time.perf_counter()
    config = scenefam.SensorConfig(resolution=resolution, levels=levels, geometry=geometry)
    pitch = scenefam.PITCH_M
    room = BoxRoom(width=max(7.3, (points + 1) * pitch), depth=max(6.9, (transects + 1) * pitch), seed=seed)
    origin = ((room.width - (points - 1) * pitch) / 2, (room.depth - (transects - 1) * pitch) / 2)
    lattice = scenefam.Lattice.rectangle(transects, points, origin=origin)
    views = scenefam.views_from_panoramas(room.survey(lattice), config)

    landscape = scenefam.familiarity_landscape(views)
    catch_t = scenefam.idf(views, lattice)
    catch_r = scenefam.ridf(views, geometry=geometry)
    # Memory: a straight route up the middle point, facing north (bearing 0).
    mid = points // 2 + 1
    route = np.flatnonzero(lattice.points == mid)
    match = scenefam.quiver_map(views, views[route], interval_deg=interval_deg, geometry=geometry)

    table, _, _ = lattice.grid()
    xy = lattice.xy
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    image = axes[0].imshow(
        landscape[table],
        origin="lower",
        cmap="viridis",
        extent=(xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(), xy[:, 1].max()),
    )
    fig.colorbar(image, ax=axes[0], label="mean SAD")
    axes[0].set(
        title=f"Familiarity landscape ({resolution}x{resolution}, {levels} levels)",
        xlabel="x east (m)",
        ylabel="y north (m)",
    )
    axes[1].plot(catch_t.x, catch_t.mean, "k-")
    axes[1].axvline(catch_t.p50, color="r", ls="--", label=f"p50 = {catch_t.p50:.2f} m")
    axes[1].set(title="IDF (translational catchment)", xlabel="distance (m)", ylabel="normalised SAD")
    axes[1].legend()
    axes[2].plot(catch_r.x, catch_r.mean, "k-")
    axes[2].axvline(catch_r.p50, color="r", ls="--", label=f"p50 = {catch_r.p50:.1f} deg")
    axes[2].set(title="RIDF (rotational catchment)", xlabel="rotation (deg)", ylabel="normalised SAD")
    axes[2].legend()
    fig.tight_layout()
    save_figure(fig, out / "catchments.png", dpi=110)
    plt.close(fig)

    east, north = scenefam.quiver_arrows(match)
    fig, ax = plt.subplots(figsize=(7, 6.5))
    shade = ax.tricontourf(xy[:, 0], xy[:, 1], match.familiarity, levels=12, cmap="Greys")
    fig.colorbar(shade, ax=ax, label="best SAD against the route")
    ax.quiver(xy[:, 0], xy[:, 1], east, north, color="red", scale=30)
    ax.plot(xy[route, 0], xy[route, 1], "b-", lw=2, label="route (memory, facing north)")
    ax.set(title="Quiver map", xlabel="x east (m)", ylabel="y north (m)", aspect="equal")
    ax.legend(loc="lower right")
    save_figure(fig, out / "quiver.png", dpi=110)
    plt.close(fig)

    write_csv(
        out / "nodes.csv",
        ["transect", "point", "x_m", "y_m", "mean_sad", "best_sad", "bearing_deg"],
        [
            (int(t), int(p), f"{x:.4f}", f"{y:.4f}", f"{m:.2f}", int(f), f"{b:g}")
            for t, p, (x, y), m, f, b in zip(
                lattice.transects, lattice.points, xy, landscape, match.familiarity, match.bearing_deg
            )
        ],
    )
    on_route_bearings = match.bearing_deg[route]
    results = {
        "sensor": config.to_dict(),
        "lattice": {"transects": transects, "points": points, "pitch_m": pitch},
        "sad_kernel": scenefam.resolve_kernel(),
        "landscape_mean_sad": {"min": float(landscape.min()), "max": float(landscape.max())},
        "idf_p50_m": catch_t.p50,
        "ridf_p50_deg": catch_r.p50,
        "route_nodes_facing_north": int(np.sum(np.isclose(on_route_bearings, 0.0))),
        "route_nodes": int(route.size),
        "seconds": round(time.perf_counter() - start, 2),
    }
    write_json(out / "results.json", results)
    write_text(
        out / "summary.txt",
        "\n".join(
            [
                "scenefam core demonstration: a synthetic ray-cast box room (no renderer)",
                f"lattice {transects} x {points} at {pitch} m, sensor {geometry} {resolution}x{resolution}, "
                f"{levels} levels",
                f"familiarity landscape: mean SAD {landscape.min():.0f} .. {landscape.max():.0f}",
                f"IDF p50 = {catch_t.p50:.3f} m, RIDF p50 = {catch_r.p50:.1f} deg",
                f"route views whose best match faces north: {results['route_nodes_facing_north']}/{route.size}",
                f"wall time {results['seconds']} s",
                "",
            ]
        ),
    )
    return results
