"""The clutter sweep (new): one corridor from bare to densely furnished, aliasing and recapitulation against clutter."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from scenefam.aliasing import false_minimum_rate
from scenefam.tracking import familiarity_threshold, route_from_waypoints, route_memory
from sim.experiments.base import SurveyViews, save
from sim.experiments.corridors import corridor_curves
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots import pyplot
from sim.render import RenderOptions


def run(
    survey,
    out: Path,
    *,
    family: str = "glc_f2",
    levels=tuple(np.round(np.arange(0, 1.01, 0.1), 2)),
    seeds=(0, 1, 2),
    frames: int = 50,
    resolution: int = 20,
    cache: Path | None = None,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """One corridor family from bare (clutter 0) to densely furnished (1): aliasing index,
    false-minimum rate and recapitulation success along a route, against clutter."""
    import worlds
    from scenefam.tracking import track
    from sim.agents.setup import landscape_source
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey as run_survey
    from worlds.spec import Region
    from worlds.spec import Survey as SurveySpec

    cache = cache or out / "cache"
    options = render.survey_options(PanoramaCamera())
    base = worlds.load_world(family)
    rows, summary = [], {}
    for level in levels:
        idx, fmr = [], []
        for seed in seeds:
            ((matrix, curve),) = corridor_curves(
                [family], cache, frames=frames, render=render, clutter=float(level), seed=seed
            ).values()
            idx.append(curve.aliasing_index)
            fmr.append(false_minimum_rate(matrix))
        world = base.replace(
            clutter=float(level),
            seed=seeds[0],
            survey=SurveySpec(
                origin=base.survey.origin, pitch=base.survey.pitch, regions=(Region("band", (2, 4), (1, 120)),)
            ),
        )
        land = run_survey(
            world,
            cache / f"{family}-band-{world.spec_hash()[:10]}.h5",
            **options,
            progress=False,
        )
        band = SurveyViews.load(land)
        lat = band.lattice
        route = route_from_waypoints(lat, [(3, 5), (3, 115)])
        views = band.views(resolution)
        memory = route_memory(views, route, geometry="polar")
        threshold = familiarity_threshold(views, memory, divisor=4)
        source = landscape_source(lat, views, memory, route, interval_deg=1, geometry="polar")
        starts = [(t, p) for t in (2, 4) for p in (3, 15, 27, 39, 51)]
        wins = sum(
            track(source, start=lat.index(t, p), heading_deg=90.0, threshold=threshold, max_steps=400).success
            for t, p in starts
        )
        finite = [v for v in idx if np.isfinite(v)]
        summary[float(level)] = {
            "aliasing_index_mean": float(np.mean(finite)) if finite else None,
            "with_minima": len(finite),
            "false_minimum_rate": float(np.mean(fmr)),
            "success": wins,
            "starts": len(starts),
        }
        rows.append(
            (
                float(level),
                len(finite),
                round(float(np.mean(finite)), 1) if finite else "",
                round(float(np.mean(fmr)), 3),
                wins,
                len(starts),
            )
        )
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    x = [r[0] for r in rows]
    axes[0].plot(x, [r[2] if r[2] != "" else np.nan for r in rows], "o-")
    axes[0].set(title="aliasing index (seed mean)", xlabel="clutter")
    axes[1].plot(x, [r[3] for r in rows], "o-")
    axes[1].set(title="false-minimum rate", xlabel="clutter")
    axes[2].plot(x, [r[4] / r[5] for r in rows], "o-")
    axes[2].set(
        title=f"recapitulation success ({resolution}x{resolution}, threshold 4)", xlabel="clutter", ylim=(0, 1.05)
    )
    fig.tight_layout()
    save(fig, out / "clutter.png")
    write_csv(
        out / "results.csv",
        ["clutter", "paths_with_minima", "aliasing_index_mean", "false_minimum_rate", "successes", "starts"],
        rows,
    )
    fm = [r[3] for r in rows]
    su = [r[4] / r[5] for r in rows]
    trend = np.corrcoef(x, fm)[0, 1] if np.std(fm) > 0 else 0.0
    trend_s = np.corrcoef(x, su)[0, 1] if np.std(su) > 0 else 0.0
    lines = [
        f"Clutter sweep (new): {family} at clutter {', '.join(f'{v:g}' for v in x)}, seeds {list(seeds)}, "
        f"{frames} scenes per path; recapitulation along the band's centre from {rows[0][5]} starts",
        *(
            f"  clutter {r[0]:.1f}: minima on {r[1]}/{len(seeds)} paths, index {r[2] if r[2] != '' else '-'}, "
            f"false minima {r[3]:.3f}, success {r[4]}/{r[5]}"
            for r in rows
        ),
        f"what it shows: correlation with clutter of the false-minimum rate {trend:+.2f} and of recapitulation "
        f"success {trend_s:+.2f} ({'more' if trend < 0 else 'less' if trend > 0 else 'no change in'} "
        "distinct scenes as clutter rises)",
    ]
    return {"levels": summary, "lines": lines}


SPEC = Experiment(
    name="clutter",
    run=run,
    regions=(),  # it renders its own scenes and reads no survey node
    figure="clutter.png",
    claim="(New) How aliasing and recapitulation change as one corridor goes from bare to densely furnished.",
    renders=True,
    cache=True,
    study=True,
    quick={"levels": (0.0, 1.0), "seeds": (0,), "frames": 12, "resolution": 10},
    rows=(
        Row("false-minimum rate, clutter 0", "levels/0.0/false_minimum_rate", "(new)"),
        Row("false-minimum rate, clutter 1", "levels/1.0/false_minimum_rate", "(new)"),
    ),
)
