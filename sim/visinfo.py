"""Visual information and aliasing experiments (the paper's Figs 3, 4, 11, 12) and the clutter
sweep that goes past it. Same conventions as ``sim.experiments``: each writes results.csv,
results.json, PNG figures, and the lines of its summary."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from scenefam.aliasing import false_minimum_rate, nearest_curve, neighbour_recall
from sim.files import write_csv
from sim.maps import _plt

SETTINGS = ("glc_f2", "cec_f4", "cec_f1", "sec_f1", "sec_f2", "sec_f2a", "rh_f1", "dh_bsmt", "em_bsmt", "c_d_tnl",
            "d_e_tnl", "brooks_walk")
PAPER = {"fig3": "mean SAD ~1.2e4 in the middle of the room to ~1.7e4 next to the door at t40 p1; a ridge along "
                 "transects 22-23",
         "idf_p50": {10: 0.86, 20: 0.56, 80: 0.36}, "ridf_p50": {10: 13.3, 20: 9.4, 80: 6.0}}
CORRIDOR_SENSOR = dict(resolution=100, levels=100, geometry="polar")


def _save(fig, path):
    from sim.files import save_figure

    save_figure(fig, path, dpi=100)
    _plt().close(fig)


def fig3(survey, out: Path, *, resolution: int = 100, levels: int = 10) -> dict:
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
    plt = _plt()
    fig = plt.figure(figsize=(12, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    px, ty = np.meshgrid(np.arange(table.shape[1]) + p0, np.arange(table.shape[0]) + t0)
    ax.plot_surface(px, ty, grid, cmap="viridis", linewidth=0)
    ax.set(xlabel="point", ylabel="transect", zlabel="mean SAD", title=f"Fig 3: familiarity landscape ({resolution}x{resolution})")
    ax2 = fig.add_subplot(1, 2, 2)
    im = ax2.imshow(grid, origin="lower", cmap="viridis", extent=(p0 - 0.5, p0 + table.shape[1] - 0.5,
                                                                 t0 - 0.5, t0 + table.shape[0] - 0.5))
    fig.colorbar(im, ax=ax2, label="mean SAD")
    ax2.set(xlabel="point (west to east)", ylabel="transect (south to north)", title="seen from above")
    _save(fig, out / "fig3_landscape.png")
    write_csv(out / "results.csv", ["transect", "point", "mean_sad"],
              [(int(t), int(p), round(float(v), 3)) for t, p, v in zip(lat.transects, lat.points, land)])
    result = {"middle_mean": float(middle), "door_t40_p1": door, "max": float(land.max()),
              "max_at": [int(lat.transects[top]), int(lat.points[top])], "min": float(land.min()),
              "ridge_t22_23_minus_flanks": float(ridge)}
    lines = [f"Fig 3: familiarity landscape of the lab at {resolution}x{resolution}, {levels} levels (1800 nodes)",
             f"middle of the room {middle:.0f}; next to the door (t40 p1) {door:.0f}; range {land.min():.0f}..{land.max():.0f} "
             f"(max at t{result['max_at'][0]} p{result['max_at'][1]}); transects 22-23 minus their flanks: {ridge:+.0f}",
             f"paper: {PAPER['fig3']}"]
    return {**result, "lines": lines}


def fig4(survey, out: Path, *, resolutions=(10, 20, 30, 40, 50, 60, 70, 80), levels: int = 10) -> dict:
    """IDF and RIDF curves and their p50 for eight sensor resolutions."""
    lat = survey.lattice
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    rows, idf_p50, ridf_p50 = [], {}, {}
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
    _save(fig, out / "fig4_catchments.png")
    write_csv(out / "results.csv", ["resolution", "idf_p50_m", "ridf_p50_deg", "idf_curves", "ridf_curves"], rows)
    falling_t = all(idf_p50[x] >= idf_p50[y] for x, y in zip(resolutions, resolutions[1:]))
    falling_r = all(ridf_p50[x] >= ridf_p50[y] for x, y in zip(resolutions, resolutions[1:]))
    lines = [f"Fig 4: IDF and RIDF at {', '.join(map(str, resolutions))} ({rows[0][3]} and {rows[0][4]} folded curves)",
             "resolution  IDF p50 (m)  paper   RIDF p50 (deg)  paper"]
    for n in resolutions:
        lines.append(f"{n:4d}x{n:<4d}  {idf_p50[n]:8.3f}  {PAPER['idf_p50'].get(n, '-'):>7}   {ridf_p50[n]:10.1f}  "
                     f"{PAPER['ridf_p50'].get(n, '-'):>7}")
    lines.append(f"p50 falls with resolution: IDF {'yes' if falling_t else 'no'}, RIDF {'yes' if falling_r else 'no'} "
                 "(paper: both fall)")
    return {"idf_p50": idf_p50, "ridf_p50": ridf_p50, "idf_falls": falling_t, "ridf_falls": falling_r, "lines": lines}


def _render_path(world, out_file, *, frames: int, both_directions: bool, camera, gl, workers):
    from sim.survey import path_length, render_trajectory

    path = world.trajectories[0].waypoints
    return render_trajectory(world, path, out_file, speed=path_length(path) / (frames - 1), fps=1.0,
                             both_directions=both_directions, camera=camera, gl=gl, workers=workers, progress=False)


def _file_views(path, config, *, direction: int | None = None, block: int = 256):
    """Sensor views of a landscape file, block by block (never the whole file in memory)."""
    from sim.landscape import open_landscape

    with open_landscape(path) as land:
        keep = np.ones(len(land), bool) if direction is None else land.nodes["direction"] == direction
        index = np.flatnonzero(keep)
        for start in range(0, index.size, block):
            sel = index[start : start + block]
            yield sel, scenefam.views_from_panoramas(land.panoramas[sel[0] : sel[-1] + 1][sel - sel[0]], config,
                                                     elevation_deg=land.elevation_deg)


def _corridor_curves(names, cache: Path, *, frames, camera, gl, workers, clutter=None, seed=None):
    import worlds

    config = scenefam.SensorConfig(**CORRIDOR_SENSOR)
    out = {}
    for name in names:
        world = worlds.load_world(name)
        if clutter is not None:
            world = world.replace(clutter=clutter, seed=seed)
        tag = f"{world.name}-{world.spec_hash()[:10]}-f{frames}"
        f = _render_path(world, cache / f"{tag}.h5", frames=frames, both_directions=False, camera=camera, gl=gl,
                         workers=workers)
        views = np.concatenate([v for _, v in _file_views(f, config)])
        matrix = scenefam.sad_all_pairs(views)
        out[name] = (matrix, nearest_curve(matrix, nearest=min(25, frames - 1)))
    return out


def fig11(survey, out: Path, *, frames: int = 50, cache: Path | None = None, camera=None, gl="auto", workers=None,
          settings=SETTINGS) -> dict:
    """Scenes along each setting's centre line: the SAD matrix, the nearest-25 curve, its
    local minima and the aliasing index, settings ranked."""
    from sim.camera import PanoramaCamera

    cache = cache or out / "cache"
    curves = _corridor_curves(settings, cache, frames=frames, camera=camera or PanoramaCamera(), gl=gl, workers=workers)
    plt = _plt()
    cols = 4
    rows_n = int(np.ceil(len(settings) / cols))
    fig, axes = plt.subplots(rows_n, cols, figsize=(4 * cols, 3.6 * rows_n), squeeze=False)
    fig2, axes2 = plt.subplots(rows_n, cols, figsize=(4 * cols, 3 * rows_n), squeeze=False)
    rows = []
    for k, name in enumerate(settings):
        matrix, c = curves[name]
        off = matrix[~np.eye(len(matrix), dtype=bool)]
        axes.flat[k].contourf(matrix, levels=12, cmap="viridis")
        axes.flat[k].set(title=name, aspect="equal")
        ax = axes2.flat[k]
        ax.errorbar(c.offsets, c.mean, yerr=c.sd, fmt="-", color="k", ecolor="0.7", capsize=1)
        ax.plot(c.offsets[c.minima], c.mean[c.minima], "v", color="tab:red")
        ax.set(title=f"{name}: index {c.aliasing_index:.0f}" if c.minima.size else f"{name}: no minima",
               xlabel="scenes away")
        rows.append((name, len(c.minima), " ".join(map(str, c.minima)), round(float(c.mean[1]), 1),
                     round(c.aliasing_index, 1) if c.minima.size else "", int(off.min())))
    for ax in list(axes.flat)[len(settings):] + list(axes2.flat)[len(settings):]:
        ax.axis("off")
    fig.tight_layout()
    fig2.tight_layout()
    _save(fig, out / "fig11_matrices.png")
    _save(fig2, out / "fig11_nearest.png")
    ranked = sorted(rows, key=lambda r: (r[4] == "", r[4] if r[4] != "" else 0))
    write_csv(out / "results.csv", ["setting", "local_minima", "minima_offsets", "nearest_sad", "aliasing_index",
                                    "min_offdiagonal_sad"], ranked)
    corridors = [r for r in rows if r[0] != "brooks_walk"]
    walk = [r for r in rows if r[0] == "brooks_walk"]
    lines = [f"Fig 11: {frames} scenes along each setting's centre line, 100x100, 100 levels, histogram-equalised, "
             "circularised; ranked by aliasing index (lowest local minimum - nearest-scene SAD; lower = more alias-prone)",
             *(f"  {i + 1:2d}. {r[0]:12s} minima {r[1]:2d}  index {r[4] if r[4] != '' else '-':>8}  "
               f"min off-diagonal SAD {r[5]}" for i, r in enumerate(ranked)),
             f"corridors with local minima: {sum(r[1] > 0 for r in corridors)}/{len(corridors)}"
             + (f"; walkway minima: {walk[0][1]}" if walk else "")
             + f"; any off-diagonal SAD of 0: {'yes' if any(r[5] == 0 for r in rows) else 'no'}",
             "paper: every corridor has local minima, the outdoor walkway has none, no off-diagonal SAD reaches zero"]
    return {"settings": {r[0]: {"minima": r[1], "aliasing_index": r[4], "min_offdiagonal": r[5]} for r in rows},
            "lines": lines}


def fig12(survey, out: Path, *, frames_per_run: int = 954, focal: int = 10, cache: Path | None = None, camera=None,
          gl="auto", workers=None, settings=SETTINGS, landscape: Path | None = None) -> dict:
    """Ten focal corridor-survey scenes against every frame of every setting (both directions)
    and the lab and corridor surveys, streamed file by file."""
    import worlds
    from sim.camera import PanoramaCamera

    cache = cache or out / "cache"
    config = scenefam.SensorConfig(**CORRIDOR_SENSOR)
    lat = survey.lattice
    corridor = np.flatnonzero(lat.transects >= 51)
    interior = [i for i in corridor if len(lat.neighbours(i)) == 8]
    chosen = np.random.default_rng(0).choice(interior, size=min(focal, len(interior)), replace=False)
    focal_views = scenefam.views_from_panoramas(survey.panoramas[chosen], config, elevation_deg=survey.elevation_deg)
    sources = [("survey", landscape)]
    for name in settings:
        f = _render_path(worlds.load_world(name), cache / f"{name}-all-f{frames_per_run}.h5", frames=frames_per_run,
                         both_directions=True, camera=camera or PanoramaCamera(), gl=gl, workers=workers)
        sources.append((name, f))
    sads, labels, ids = [], [], []
    for label, f in sources:
        for sel, views in _file_views(f, config):
            sads.append(scenefam.sad_matrix(focal_views, views))
            labels += [label] * len(sel)
            ids.append(sel)
    sad = np.concatenate(sads, axis=1).astype(np.float64)
    labels = np.asarray(labels)
    ids = np.concatenate(ids)
    n_scenes = sad.shape[1]
    recalls, foreign, rows = [], 0, []
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(12, 9))
    order = np.random.default_rng(1).permutation(n_scenes)
    for k, node in enumerate(chosen):
        row = sad[k]
        self_col = np.flatnonzero((labels == "survey") & (ids == node))
        others = np.setdiff1d(np.arange(n_scenes), self_col)
        best8 = others[np.argsort(row[others], kind="stable")[:8]]
        is_survey = labels[best8] == "survey"
        foreign += int((~is_survey).sum())
        recall = neighbour_recall(ids[best8][is_survey].tolist(), lat.neighbours(node).tolist())
        recalls.append(recall)
        rows.append((int(lat.transects[node]), int(lat.points[node]), round(recall, 3), int((~is_survey).sum()),
                     int(np.sort(row[others])[0])))
        axes[0].plot(row, lw=0.3)
        axes[1].plot(row[order], lw=0.3)
        axes[2].plot(np.sort(row), lw=0.8)
    axes[0].set(title=f"Fig 12: {len(chosen)} focal corridor scenes vs all {n_scenes} scenes (file order)", ylabel="SAD")
    axes[1].set(title="randomised order", ylabel="SAD")
    axes[2].set(title="rank-ordered", ylabel="SAD", xlabel="scene", xscale="log")
    fig.tight_layout()
    _save(fig, out / "fig12_traces.png")
    write_csv(out / "results.csv", ["focal_transect", "focal_point", "best8_neighbour_share", "best8_from_elsewhere",
                                    "best_sad"], rows)
    lines = [f"Fig 12: {len(chosen)} focal scenes from the corridor survey against {n_scenes} scenes "
             f"(lab_corridor survey + {len(settings)} settings x 2 directions x {frames_per_run} frames)",
             f"share of each focal scene's 8 most similar scenes that are its lattice neighbours: mean "
             f"{np.mean(recalls):.2f} (min {np.min(recalls):.2f}); of the {8 * len(chosen)} best matches, {foreign} "
             "come from other settings",
             "paper: no aliasing; the 8 most similar scenes of each focal scene are its neighbours"]
    return {"scenes": int(n_scenes), "mean_recall": float(np.mean(recalls)), "foreign_in_best8": foreign, "lines": lines}


def clutter(survey, out: Path, *, family: str = "glc_f2", levels=tuple(np.round(np.arange(0, 1.01, 0.1), 2)),
            seeds=(0, 1, 2), frames: int = 50, resolution: int = 20, cache: Path | None = None, camera=None, gl="auto",
            workers=None) -> dict:
    """One corridor family from bare (clutter 0) to densely furnished (1): aliasing index,
    false-minimum rate and recapitulation success along a route, against clutter."""
    import worlds
    from scenefam.tracking import familiarity_threshold, route_from_waypoints, route_memory, track
    from sim.camera import PanoramaCamera
    from sim.experiments import Survey
    from sim.survey import survey as run_survey
    from sim.tracking import landscape_source
    from worlds.spec import Region
    from worlds.spec import Survey as SurveySpec

    cache = cache or out / "cache"
    camera = camera or PanoramaCamera()
    base = worlds.load_world(family)
    rows, summary = [], {}
    for level in levels:
        idx, fmr = [], []
        for seed in seeds:
            (matrix, curve), = _corridor_curves([family], cache, frames=frames, camera=camera, gl=gl,
                                                workers=workers, clutter=float(level), seed=seed).values()
            idx.append(curve.aliasing_index)
            fmr.append(false_minimum_rate(matrix))
        world = base.replace(clutter=float(level), seed=seeds[0], survey=SurveySpec(
            origin=base.survey.origin, pitch=base.survey.pitch, regions=(Region("band", (2, 4), (1, 120)),)))
        land = run_survey(world, cache / f"{family}-band-{world.spec_hash()[:10]}.h5", camera=camera, gl=gl,
                          workers=workers, progress=False)
        band = Survey.load(land)
        lat = band.lattice
        route = route_from_waypoints(lat, [(3, 5), (3, 115)])
        views = band.views(resolution)
        memory = route_memory(views, route, geometry="polar")
        threshold = familiarity_threshold(views, memory, divisor=4)
        source = landscape_source(lat, views, memory, route, interval_deg=1, geometry="polar")
        starts = [(t, p) for t in (2, 4) for p in (3, 15, 27, 39, 51)]
        wins = sum(track(source, start=lat.index(t, p), heading_deg=90.0, threshold=threshold,
                         max_steps=400).success for t, p in starts)
        finite = [v for v in idx if np.isfinite(v)]
        summary[float(level)] = {"aliasing_index_mean": float(np.mean(finite)) if finite else None,
                                 "with_minima": len(finite), "false_minimum_rate": float(np.mean(fmr)),
                                 "success": wins, "starts": len(starts)}
        rows.append((float(level), len(finite), round(float(np.mean(finite)), 1) if finite else "",
                     round(float(np.mean(fmr)), 3), wins, len(starts)))
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    x = [r[0] for r in rows]
    axes[0].plot(x, [r[2] if r[2] != "" else np.nan for r in rows], "o-")
    axes[0].set(title="aliasing index (seed mean)", xlabel="clutter")
    axes[1].plot(x, [r[3] for r in rows], "o-")
    axes[1].set(title="false-minimum rate", xlabel="clutter")
    axes[2].plot(x, [r[4] / r[5] for r in rows], "o-")
    axes[2].set(title=f"recapitulation success ({resolution}x{resolution}, threshold 4)", xlabel="clutter", ylim=(0, 1.05))
    fig.tight_layout()
    _save(fig, out / "clutter.png")
    write_csv(out / "results.csv", ["clutter", "paths_with_minima", "aliasing_index_mean", "false_minimum_rate",
                                    "successes", "starts"], rows)
    fm = [r[3] for r in rows]
    su = [r[4] / r[5] for r in rows]
    trend = np.corrcoef(x, fm)[0, 1] if np.std(fm) > 0 else 0.0
    trend_s = np.corrcoef(x, su)[0, 1] if np.std(su) > 0 else 0.0
    lines = [f"Clutter sweep (new): {family} at clutter {', '.join(f'{v:g}' for v in x)}, seeds {list(seeds)}, "
             f"{frames} scenes per path; recapitulation along the band's centre from {rows[0][5]} starts",
             *(f"  clutter {r[0]:.1f}: minima on {r[1]}/{len(seeds)} paths, index {r[2] if r[2] != '' else '-'}, "
               f"false minima {r[3]:.3f}, success {r[4]}/{r[5]}" for r in rows),
             f"what it shows: correlation with clutter of the false-minimum rate {trend:+.2f} and of recapitulation "
             f"success {trend_s:+.2f} ({'more' if trend < 0 else 'less' if trend > 0 else 'no change in'} "
             "distinct scenes as clutter rises)"]
    return {"levels": summary, "lines": lines}
