"""Fig 3: the laboratory's familiarity landscape, the mean SAD of every node's view against all."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

import scenefam
from sim.experiments.base import save
from sim.experiments.registry import Experiment, Row, Why
from sim.io.files import write_csv
from sim.plots import pyplot
from sim.render import RenderOptions

PAPER = "mean SAD ~1.2e4 in the middle of the room to ~1.7e4 next to the door at t40 p1; a ridge along transects 22-23"


def run(
    survey,
    out: Path,
    *,
    resolution: int = 100,
    levels: int = 10,
    diagnose: bool = True,
    cache: Path | None = None,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """The laboratory's familiarity landscape: mean SAD of every node against all others; with
    ``diagnose``, the same landscape of the lab with one thing taken away at a time (the
    cable channel, the open doorway), rendered into ``cache``."""
    lat = survey.lattice
    land = scenefam.familiarity_landscape(survey.views(resolution, levels))
    table, t0, p0 = lat.grid()
    grid = land[table]
    middle, door, ridge = landmarks(lat, land)
    top = int(np.argmax(land))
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
    why = _factors(survey, land, middle, door, resolution, levels, cache or out / "cache", render) if diagnose else None
    result = {
        **({"why": why} if why else {}),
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
    if why:
        lines += [
            f"without {name}: ridge {f['ridge']:+.0f}, door {f['door']:.0f}, largest change of a node "
            f"{f['largest_change']:.0f} (t{f['largest_change_at'][0]} p{f['largest_change_at'][1]})"
            for name, f in why["without"].items()
        ]
    return {**result, "lines": lines}


def landmarks(lat, land: np.ndarray) -> tuple[float, float, float]:
    """The landscape's three numbers the paper names: the mean mid-room, at the door (t40 p1),
    and transects 22-23 above their flanks across the island's points."""
    table, _, _ = lat.grid()
    grid = land[table]
    middle = float(grid[15:25, 17:28].mean())
    door = float(land[lat.index(40, 1)])
    rows_mean = grid[:, 12:33].mean(axis=1)  # across the island's points
    ridge = float(rows_mean[21:23].mean() - 0.5 * (rows_mean[17:20].mean() + rows_mean[25:28].mean()))
    return middle, door, ridge


# One factor at a time: what the paper credits with the ridge (the cable channel) and with the
# door's high value (the door beside t40 p1: ours is the open doorway to the corridor).
FACTORS = ("cable_channel", "the open doorway")


def _without(world, factor: str):
    """``world`` with ``factor`` taken away, or None where it has no such thing."""
    if factor == "the open doorway":
        if not any(sp.openings for sp in world.spaces if sp.name == "corridor"):
            return None
        spaces = tuple(dataclasses.replace(sp, openings=()) if sp.name == "corridor" else sp for sp in world.spaces)
        return world.replace(spaces=spaces)
    if not any(o.name == factor for o in world.objects):
        return None
    return world.replace(objects=tuple(o for o in world.objects if o.name != factor))


def _factors(
    survey, land, middle: float, door: float, resolution: int, levels: int, cache: Path, render: RenderOptions
) -> dict:
    """The landscape's landmarks with each of ``FACTORS`` that the survey's own world holds
    taken away, rendered as the survey was."""
    from sim.experiments.base import SurveyViews
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey as run_survey
    from worlds.specload import world_from_record

    lat = survey.lattice
    options = render.survey_options(PanoramaCamera(**survey.camera()))
    base = world_from_record(survey.world, source=str(survey.path))
    out = {
        "relief": float(land.max() / middle),
        "door_rank": int((land > door).sum()) + 1,
        "nodes": len(land),
        "without": {},
    }
    for factor in FACTORS:
        world = _without(base, factor)
        if world is None:
            continue
        path = run_survey(world, cache / f"{world.name}-{world.spec_hash()[:10]}.h5", regions=["lab"], **options)
        other = scenefam.familiarity_landscape(SurveyViews.load(path, regions=("lab",)).views(resolution, levels))
        change = np.abs(land - other)
        k = int(change.argmax())
        m, d, r = landmarks(lat, other)
        out["without"][factor] = {
            "middle": m,
            "door": d,
            "ridge": r,
            "largest_change": float(change[k]),
            "largest_change_at": [int(lat.transects[k]), int(lat.points[k])],
        }
    return out


def _ridge_why(record: dict) -> str:
    f = record["why"]["without"]["cable_channel"]
    return (
        f"our cable channel, at the paper's 3.8 x 3.2 cm from the island to the ceiling, changes the landscape only "
        f"beside it: taken away, no node's mean SAD moves by more than {f['largest_change']:.0f} (at "
        f"t{f['largest_change_at'][0]} p{f['largest_change_at'][1]}, next to it), and transects 22-23 against their "
        f"flanks go from {record['ridge_t22_23_minus_flanks']:+.1f} to {f['ridge']:+.1f}. So something else made "
        "the paper's ridge (a pillar that narrow spans a pixel or two of a 100 px view from more than a few "
        "nodes away); what it was the paper does not say, and nothing is added here to make one"
    )


def _door_why(record: dict) -> str:
    w = record["why"]
    f = w["without"]["the open doorway"]
    return (
        f"holds as a sign only ({100 * (record['door_t40_p1'] / record['middle_mean'] - 1):+.1f} % against the "
        f"paper's ~+40 %): our whole landscape is flatter, its highest node only {100 * (w['relief'] - 1):.0f} % "
        f"above mid-room, and t40 p1 ranks {w['door_rank']} of {w['nodes']}. The door beside t40 p1 (ours: the "
        f"open doorway to the corridor) {'raises' if f['door'] < record['door_t40_p1'] else 'does not raise'} it: "
        f"closed, t40 p1 reads {f['door']:.0f} against {record['door_t40_p1']:.0f} open. The paper does not say "
        "what lies beyond its door or how far the room's walls are from its last transects, which set how fast "
        "the views change there"
    )


SPEC = Experiment(
    name="fig3",
    run=run,
    figure="fig3_landscape.png",
    claim="The lab holds abundant visual information: a shallow trough, lowest mid-room, highest by the door "
    "(t40 p1), a ridge along transects 22-23.",
    renders=True,
    cache=True,
    quick={"resolution": 20, "diagnose": False},
    rows=(
        Row("mean SAD, middle of the room", "middle_mean", "~1.2e4"),
        Row(
            "mean SAD, next to the door (t40 p1)",
            "door_t40_p1",
            "~1.7e4",
            "higher by the door than mid-room",
            lambda r: r["door_t40_p1"] > r["middle_mean"],
            why=Why("why/without/the open doorway", _door_why),
        ),
        Row(
            "transects 22-23 above their flanks (ridge)",
            "ridge_t22_23_minus_flanks",
            "a ridge",
            "a ridge along t22-23",
            lambda r: r["ridge_t22_23_minus_flanks"] > 0,
            why=Why("why/without/cable_channel", _ridge_why),
        ),
    ),
)
