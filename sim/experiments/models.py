"""The model-comparison study (ours): every familiarity model on the same worlds and routes:
Fig 7's route from its starts, the same route trained in the lab and run in the lab
rearranged, Fig 10's cart path recorded months later, and two of Fig 11's corridors."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import scenefam
from scenefam.models import make_model
from scenefam.tracking import LandscapeSource, familiarity_threshold, route_from_frames, route_memory, track
from sim.experiments.base import SurveyViews, months_later, save, starts_outside_goal
from sim.experiments.fig7 import ROUTE
from sim.experiments.fig10 import cart_path
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.paths import CORNER_RADIUS_M
from sim.plots import pyplot
from sim.render import RenderOptions

MODELS_COMPARED = ("perfect_memory", "sequence_memory", "infomax", "mushroom_body", "fourier")
CORRIDORS = ("glc_f2", "brooks_walk")  # the paper's most alias-prone corridor, and its outdoor walkway
COLUMNS = (
    "model",
    "resolution",
    "memory_views",
    "memory_bytes",
    "learn_s",
    "query_views_per_s",
    "fig7_successes",
    "fig7_starts",
    "fig7_T_mean",
    "fig7_D_mean_m",
    "rearranged_successes",
    "rearranged_D_mean_m",
    "fig10_success",
    "fig10_T",
    "fig10_D_m",
    *(f"{c}_{k}" for c in CORRIDORS for k in ("aliasing_index", "false_minimum_rate")),
)


def compared(models) -> dict:
    """The models to compare, by the name their rows carry: a registry name (its defaults), or a
    ``FamiliarityModel`` with options (named by its ``label()``, e.g. ``infomax(rate_scaling='inputs')``).
    An unknown name is refused before anything runs."""
    out = {}
    for entry in models:
        model = make_model(entry) if isinstance(entry, str) else entry
        out[entry if isinstance(entry, str) else model.label()] = model
    return out


def run(
    survey: SurveyViews,
    out: Path,
    *,
    models=MODELS_COMPARED,
    resolutions=(10, 20, 40),
    starts: int = 56,
    interval: float = 2.0,
    divisor: float = 4.0,
    frames: int = 50,
    corridor_frames: int = 50,
    max_steps: int = 400,
    cache: Path | None = None,
    render: RenderOptions = RenderOptions(),
    invert: bool = False,
) -> dict:
    """Each model at each resolution, trained on the same views, run by the same agent
    (``invert``: every view made by an inverting sensor, Ardin et al.'s processing)."""
    import worlds
    from scenefam.tracking import route_from_waypoints
    from sim.agents.setup import same_lattice
    from sim.experiments.corridors import file_views, render_path
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey as run_survey

    models = compared(models)  # before anything renders
    cache = cache or out / "cache"
    lat = survey.lattice
    options = render.survey_options(PanoramaCamera(**survey.camera()))
    rearranged = worlds.load_world("lab_rearranged")
    moved_file = run_survey(
        rearranged, cache / f"lab_rearranged-{rearranged.spec_hash()[:10]}.h5", regions=["lab"], **options
    )
    moved = SurveyViews.load(moved_file, regions=("lab",))
    same_lattice(lat, moved.lattice, "the lab survey", "the rearranged lab's survey")
    later = months_later(worlds.load_world("lab"), seed=8)
    frame_panos, frame_xy, frame_heading = cart_path(
        later,
        cache / f"models-cart-{later.spec_hash()[:10]}-f{frames}.h5",
        frames=frames,
        corner_radius=CORNER_RADIUS_M,
        options=options,
    )
    corridor_files = {
        name: render_path(
            worlds.load_world(name),
            cache / f"{name}-{worlds.load_world(name).spec_hash()[:10]}-f{corridor_frames}.h5",
            frames=corridor_frames,
            both_directions=False,
            render=render,
        )
        for name in CORRIDORS
    }
    route = route_from_waypoints(lat, ROUTE)
    grid = starts_outside_goal(lat, route, starts)
    cart = route_from_frames(lat, frame_xy, frame_heading)
    rows, results = [], {}
    survey.views_at(resolutions, invert=invert)
    moved.views_at(resolutions, invert=invert)
    for n in resolutions:
        config = scenefam.SensorConfig(resolution=n, levels=10, geometry="polar", invert=invert)
        views, moved_views = survey.views(n, invert=invert), moved.views(n, invert=invert)
        memory = route_memory(views, route, geometry="polar")
        cart_memory = scenefam.views_from_panoramas(frame_panos, config, elevation_deg=options["camera"].elevation_deg)
        scenes = {name: file_views(f, config) for name, f in corridor_files.items()}
        probe = views[:: max(1, len(views) // 64)][:64]
        for name, model in models.items():
            begin = time.perf_counter()
            learned = model.learn(memory, geometry="polar")
            learn_s = time.perf_counter() - begin
            begin = time.perf_counter()
            learned.search(probe, interval_deg=interval)
            query = len(probe) / (time.perf_counter() - begin)
            runs = _runs(learned, lat, views, route, grid, interval, divisor, max_steps)
            moved_runs = _runs(learned, lat, moved_views, route, grid, interval, divisor, max_steps)
            cart_learned = model.learn(cart_memory, geometry="polar")
            source = LandscapeSource(lat, cart_learned.table(views, interval_deg=interval), cart, route_xy=frame_xy)
            cart_run = track(
                source,
                start=int(cart.nodes[0]),
                heading_deg=float(frame_heading[0]),
                threshold=familiarity_threshold(views, cart_learned, divisor=divisor),
                views=3,
                max_steps=max_steps,
            )
            aliasing = {c: _aliasing(model, v) for c, v in scenes.items()}
            record = {
                "memory_views": len(memory),
                "memory_bytes": learned.nbytes,
                "learn_s": round(learn_s, 4),
                "query_views_per_s": round(query, 1),
                "fig7_successes": sum(r.success for r in runs),
                "fig7_starts": len(grid),
                "fig7_T_mean": round(float(np.mean([r.T for r in runs])), 1),
                "fig7_D_mean_m": round(float(np.mean([r.D for r in runs])), 3),
                "rearranged_successes": sum(r.success for r in moved_runs),
                "rearranged_D_mean_m": round(float(np.mean([r.D for r in moved_runs])), 3),
                "fig10_success": bool(cart_run.success),
                "fig10_T": cart_run.T,
                "fig10_D_m": round(cart_run.D, 3),
                **{f"{c}_{k}": v for c, a in aliasing.items() for k, v in a.items()},
            }
            results.setdefault(name, {})[n] = record
            rows.append(tuple([name, n] + [record[c] for c in COLUMNS[2:]]))
    write_csv(out / "results.csv", list(COLUMNS), rows)
    _plot(out / "models.png", results, resolutions)
    lines = [
        f"Models: {', '.join(models)} at {', '.join(map(str, resolutions))} px; {interval:g} deg, threshold "
        f"{divisor:g}; Fig 7's route from {len(grid)} starts, in the lab and in the lab rearranged (island "
        f"bench 1 m north, bookshelves on other walls); Fig 10's cart path ({frames} frames, months later, "
        f"views 1-3); {', '.join(CORRIDORS)} ({corridor_frames} scenes each)",
        "model              N   Fig 7   rearranged   Fig 10   memory      learn s   views/s",
    ]
    for name in models:
        for n in resolutions:
            r = results[name][n]
            lines.append(
                f"{name:17s} {n:3d}   {r['fig7_successes']:2d}/{len(grid):<2d}   {r['rearranged_successes']:2d}/"
                f"{len(grid):<2d}        {'yes' if r['fig10_success'] else 'no ':3s}      {r['memory_bytes']:>9,d}"
                f"   {r['learn_s']:7.3f}   {r['query_views_per_s']:7.1f}"
            )
    return {"models": results, "starts": len(grid), "lines": lines}


def _runs(learned, lat, views, route, grid, interval, divisor, max_steps):
    source = LandscapeSource(lat, learned.table(views, interval_deg=interval), route)
    threshold = familiarity_threshold(views, learned, divisor=divisor)
    return [
        track(source, start=lat.index(t, p), heading_deg=0.0, threshold=threshold, max_steps=max_steps) for t, p in grid
    ]


def _aliasing(model, scenes: np.ndarray) -> dict:
    """Row i: a memory of scene i alone scoring every scene (scenes as they stand): the nearest-25
    curve's aliasing index and the false-minimum rate, as Fig 11 reads them from SAD."""
    matrix = np.stack([model.learn(scenes[i : i + 1], geometry="polar").scores(scenes) for i in range(len(scenes))])
    curve = scenefam.nearest_curve(matrix, nearest=min(25, len(scenes) - 1))
    return {
        "aliasing_index": None if np.isnan(curve.aliasing_index) else round(float(curve.aliasing_index), 2),
        "false_minimum_rate": round(scenefam.false_minimum_rate(matrix), 3),
    }


def _plot(path, results: dict, resolutions) -> None:
    plt = pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.4))
    names = list(results)
    for k, name in enumerate(names):
        by_n = results[name]
        ns = np.array([int(n) for n in by_n], float)
        x = ns * (1 + 0.02 * (k - (len(names) - 1) / 2))  # dodged, so equal lines stay visible
        rows = list(by_n.values())
        kw = {"marker": "osD^v<>"[k % 7], "color": f"C{k}", "label": name}
        axes[0].plot(x, [r["fig7_successes"] / r["fig7_starts"] for r in rows], **kw)
        axes[1].plot(x, [r["rearranged_successes"] / r["fig7_starts"] for r in rows], **kw)
        axes[2].plot(x, [r["fig10_D_m"] for r in rows], **kw)
        reached = [(xi, r["fig10_D_m"]) for xi, r in zip(x, rows) if r["fig10_success"]]
        if reached:
            axes[2].plot(*zip(*reached), "o", color="k", ms=3, ls="none")
        for c, style in zip(CORRIDORS, ("-", ":")):
            axes[3].plot(x, [r[f"{c}_false_minimum_rate"] for r in rows], ls=style, **{**kw, "label": None})
    axes[0].set(title="Fig 7's route:\nshare of starts reaching the end", ylim=(-0.05, 1.05))
    axes[1].set(title="trained in the lab, run in lab_rearranged:\nshare of starts reaching the end")
    axes[1].set_ylim(-0.05, 1.05)
    axes[2].set(title="Fig 10's cart path, months later:\nD (black dot: reached the end)", ylabel="D (m)")
    axes[3].set(title=f"false-minimum rate\n{CORRIDORS[0]} solid, {CORRIDORS[1]} dotted", ylim=(-0.05, 1.05))
    for ax in axes:
        ax.set(xlabel="sensor N (px)", xscale="log", xticks=list(resolutions), xticklabels=list(map(str, resolutions)))
        ax.minorticks_off()
    axes[0].set_ylabel("share of starts")
    axes[1].set_ylabel("share of starts")
    axes[3].set_ylabel("share of scenes")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    save(fig, path)


SPEC = Experiment(
    name="models",
    run=run,
    figure="models.png",
    claim="(ours) Which familiarity model survives aliasing, rearrangement and change; the paper tests perfect "
    "memory alone.",
    renders=True,
    cache=True,
    study=True,
    quick={"resolutions": (20,), "starts": 4, "corridor_frames": 12, "max_steps": 300},
    rows=(
        Row(
            "Fig 7 route, perfect memory, 20x20: successes", "models/perfect_memory/20/fig7_successes", "-", of="starts"
        ),
        Row("Fig 7 route, InfoMax, 20x20: successes", "models/infomax/20/fig7_successes", "-", of="starts"),
        Row("Fig 7 route, mushroom body, 20x20: successes", "models/mushroom_body/20/fig7_successes", "-", of="starts"),
        Row(
            "rearranged lab, perfect memory, 20x20: successes",
            "models/perfect_memory/20/rearranged_successes",
            "-",
            of="starts",
        ),
        Row(
            "rearranged lab, sequence memory, 20x20: successes",
            "models/sequence_memory/20/rearranged_successes",
            "-",
            of="starts",
        ),
    ),
)
