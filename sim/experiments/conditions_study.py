"""The conditions study (ours): routes learned in the lab's own light at its camera height,
recapitulated under changed light and height, for every filter of the sensor and every model.
It runs the built-in sweep ``conditions-study`` and plots success, D and the RIDF against the
size of each change (the mean gray difference it makes to the raw panoramas along the route)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.experiments.base import SurveyViews, builtin_sweep, save
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.render import RenderOptions


def run(
    survey: SurveyViews,
    out: Path,
    *,
    quick: bool = False,
    cache: Path | None = None,
    scheduler: str = "local",
    render: RenderOptions = RenderOptions(),
) -> dict:
    """The built-in conditions-study sweep on a LocalCluster or ``scheduler`` (its landscapes and cells kept in
    ``cache``, resumable), then this study's table and figure. ``survey`` is unused: the study
    renders the lab under each condition itself."""
    import shutil

    sweep, folder, done, groups = builtin_sweep(
        "conditions-study", out, quick=quick, cache=cache, render=render, scheduler=scheduler
    )
    shutil.copyfile(folder / "results.csv", out / "sweep_results.csv")
    sizes, offsets = change_sizes(sweep, folder)
    conditions = list(sizes)
    filters = list(sweep.filters)
    models = sorted({g["model"] for g in groups if g["model"]})
    by_filter, by_model = _tables(groups, conditions, filters, models)
    changed = [c for c in conditions if c != "base"]
    best = max(
        filters,
        key=lambda f: (
            np.mean([by_filter[f][c]["success_rate"] for c in changed]),
            np.mean([by_filter[f][c]["ridf_depth"] for c in changed]),
        ),
    )
    rows = [
        (
            f,
            c,
            sizes[c],
            by_filter[f][c]["success_rate"],
            by_filter[f][c]["D_mean_m"],
            by_filter[f][c]["ridf_p50_deg"],
            by_filter[f][c]["ridf_depth"],
        )
        for f in filters
        for c in conditions
    ]
    write_csv(
        out / "results.csv",
        ["filter", "condition", "change_gray", "success_rate", "D_mean_m", "ridf_p50_deg", "ridf_depth"],
        rows,
    )
    _plot(out / "conditions.png", sizes, offsets, by_filter, by_model, filters, models, best)
    lines = [
        f"conditions study ({'quick' if quick else 'full'}): {sweep.description}",
        f"{done['cells']} cells, {done['rows']} rows; {done['computed']} computed now; models: {', '.join(models)}",
        "success (all models) by filter; change = mean |gray difference| of the raw panoramas along the route",
        "condition        change  " + "  ".join(f"{f:>10s}" for f in filters),
        *(
            f"{c:15s}  {sizes[c]:6.1f}  " + "  ".join(f"{by_filter[f][c]['success_rate']:10.2f}" for f in filters)
            for c in conditions
        ),
        f"best filter under change (mean success over the changed conditions): {best}",
    ]
    return {
        "by_filter": {f: {slug(c): v for c, v in by_c.items()} for f, by_c in by_filter.items()},
        "by_model": {
            m: {f: {slug(c): v for c, v in by_c.items()} for f, by_c in t.items()} for m, t in by_model.items()
        },
        "change_gray": {slug(c): v for c, v in sizes.items()},
        "height_offset_m": {slug(c): v for c, v in offsets.items()},
        "best_filter": best,
        "quick": quick,
        "lines": lines,
    }


def slug(condition: str) -> str:
    """A condition's label as a results.json key: ``base @ 1.08 m`` is ``base_at_1.08m``."""
    return condition.replace(" @ ", "_at_").replace(" m", "m")


def change_sizes(sweep, folder: Path) -> tuple[dict[str, float], dict[str, float]]:
    """Each condition's size, in the sweep's order: the mean absolute difference (gray levels)
    between its raw panoramas and the base survey's at the nodes of the sweep's routes; and its
    camera height less the base's (metres)."""
    from scenefam.tracking import route_from_waypoints
    from sim.io.survey_file import open_survey_file
    from sim.sweep.engine import landscape_cells

    sizes, offsets = {}, {}
    for cell in landscape_cells(sweep):
        with (
            open_survey_file(folder / "landscapes" / cell["memory"]["file"]) as base,
            open_survey_file(folder / "landscapes" / cell["file"]) as changed,
        ):
            lattice = base.lattice()
            nodes = np.unique(
                np.concatenate(
                    [route_from_waypoints(lattice, list(r.waypoints)).nodes for r in sweep.routes_of(cell["world"])]
                )
            )
            a = base.panoramas[nodes].astype(np.int16)
            b = changed.panoramas[nodes].astype(np.int16)
        sizes[cell["condition"]] = round(float(np.mean(np.abs(a - b))), 3)
        offsets[cell["condition"]] = round(cell["camera_height"] - cell["memory"]["spec"].camera_height, 3)
    return sizes, offsets


def _tables(groups, conditions, filters, models):
    """Success, D and the RIDF by filter and condition (runs pooled over models); success by
    model, filter and condition."""
    by_filter: dict = {f: {} for f in filters}
    by_model: dict = {m: {f: {} for f in filters} for m in models}
    for f in filters:
        for c in conditions:
            mine = [g for g in groups if g["filter"] == f and g["condition"] == c and g["model"]]
            runs = sum(g["runs"] for g in mine)
            wins = sum(g["successes"] for g in mine)
            d = [g["D_mean_m"] * g["runs"] for g in mine if g["D_mean_m"] is not None]
            route = mine[0] if mine else {}
            by_filter[f][c] = {
                "success_rate": round(wins / runs, 4) if runs else None,
                "successes": wins,
                "runs": runs,
                "D_mean_m": round(sum(d) / runs, 4) if runs else None,
                "ridf_p50_deg": route.get("ridf_p50_deg"),
                "ridf_depth": route.get("ridf_depth"),
            }
            for g in mine:
                by_model[g["model"]][f][c] = g["success_rate"]
    return by_filter, by_model


def _plot(path, sizes, offsets, by_filter, by_model, filters, models, best) -> None:
    """Three rows of four panels: under changed light (x: the size of the change in gray
    levels) and at another camera height (x: metres from the learning height), success, D and
    the RIDF by filter (runs pooled over models), then success by model (no filter, best filter)."""
    from sim.plots import pyplot

    plt = pyplot()
    light = sorted((c for c in sizes if offsets[c] == 0), key=lambda c: sizes[c])
    heights = sorted((c for c in sizes if offsets[c] != 0 or c == "base"), key=lambda c: offsets[c])
    groups = (("light", light, [sizes[c] for c in light]), ("height", heights, [offsets[c] for c in heights]))
    xlabels = {
        "light": "changed light: mean |gray difference| of the raw panoramas",
        "height": "camera height - learning height (m)",
    }
    fig, axes = plt.subplots(3, 4, figsize=(20, 12.5))
    measures = (
        ("success_rate", "share of runs reaching the end"),
        ("D_mean_m", "mean D (m)"),
        ("ridf_depth", "RIDF depth at the route (1: as learned)"),
        ("ridf_p50_deg", "RIDF half-width p50 (deg)"),
    )
    for row, (kind, names, x) in enumerate(groups):
        for col, (key, title) in enumerate(measures):
            ax = axes[row, col]
            for k, f in enumerate(filters):
                y = [np.nan if by_filter[f][c][key] is None else by_filter[f][c][key] for c in names]
                ax.plot(x, y, marker="osD^v<>"[k % 7], lw=2.5 if f == best else 1.2, label=f)
            ax.set(title=f"{title}\n({kind}; filters, models pooled)", xlabel=xlabels[kind])
            if key in ("success_rate", "ridf_depth"):
                ax.set_ylim(-0.03, 1.08)
        for c, xc in zip(names, x):
            axes[row, 0].annotate(c, (xc, 1.02), rotation=35, fontsize=7, ha="left", va="bottom")
    axes[0, 0].legend(title="filter (bold: best)", fontsize=8)
    for col, ((kind, names, x), chosen) in enumerate((g, f) for f in ("none", best) for g in groups):
        ax = axes[2, col]
        for k, m in enumerate(models):
            y = [by_model[m][chosen].get(c) for c in names]
            ax.plot(x, [np.nan if v is None else v for v in y], marker="osD^v<>"[k % 7], label=m)
        ax.set(title=f"success by model, filter {chosen}\n({kind})", xlabel=xlabels[kind], ylim=(-0.03, 1.03))
        ax.legend(fontsize=8)
    fig.suptitle(
        "Conditions study: routes learned in the lab's own light at its camera height, tracked under each change"
    )
    fig.tight_layout()
    save(fig, path)


SPEC = Experiment(
    name="conditions_study",
    run=run,
    regions=(),  # it renders its own scenes and reads no survey node
    figure="conditions.png",
    claim="(ours) Routes learned under one light and height, recapitulated under another: lamps off by bank, "
    "dimmed, warm, daylight at three hours, the camera 0.2 m lower or higher; which filter makes views robust "
    "(`scenefam sweep conditions-study`).",
    renders=True,
    cache=True,
    study=True,
    quick={"quick": True},
    rows=(
        Row("base light, no filter: share of runs reaching the end", "by_filter/none/base/success_rate", "-"),
        Row("north bank off, no filter: share reaching the end", "by_filter/none/north_off/success_rate", "-"),
        Row("daylight 09:00, no filter: share reaching the end", "by_filter/none/h09/success_rate", "-"),
        Row("camera 0.2 m lower, no filter: share reaching the end", "by_filter/none/base_at_1.08m/success_rate", "-"),
        Row("best filter under change", "best_filter", "-"),
    ),
)
