"""The scenes experiment (new): how the laboratory's catchments depend on what the room holds and
on the lens that sees it. The lab is rendered at a few dressing levels; each survey is viewed
through a few lens settings; IDF and RIDF p50 are plotted against resolution beside the paper's."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

import scenefam
from sim.experiments.base import SurveyViews
from sim.experiments.registry import Experiment, Row
from sim.io.files import write_csv
from sim.plots import pyplot
from sim.render import RenderOptions

# id: (description, lens, histeq): the mapping before the lens model, the default Bloggie
# model, and the Bloggie model with one thing changed at a time.
LENS_SETTINGS = {
    "before": ("panorama band, masked histeq (before the lens model)", scenefam.LENSES["panorama"], "masked"),
    "bloggie": ("Bloggie (the default)", scenefam.LENSES["bloggie"], "matlab"),
    "bloggie_masked": ("Bloggie, masked histeq", scenefam.LENSES["bloggie"], "masked"),
    "convex_mirror": (
        "a single convex mirror (rim at the top of the band)",
        scenefam.LENSES["convex_mirror"],
        "matlab",
    ),
}
PAPER = {"idf_p50": {10: 0.86, 20: 0.56, 80: 0.36}, "ridf_p50": {10: 13.3, 20: 9.4, 80: 6.0}}


def run(
    survey,
    out: Path,
    *,
    dressings=(0.0, 1.0),
    lenses=tuple(LENS_SETTINGS),
    resolutions=(10, 20, 40, 80),
    surface_details=(0.3,),
    max_transect: int = 40,
    cache: Path | None = None,
    render: RenderOptions = RenderOptions(),
) -> dict:
    """Render the lab (transects 1..``max_transect``) at each dressing level and evaluate each
    under each lens setting; then the most dressed lab with each of ``surface_details`` (grain
    on its plain-coloured parts) under the default lens. ``survey`` (the lab_corridor survey)
    is not used."""
    import worlds
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey as run_survey
    from worlds.spec import Survey as SurveySpec

    unknown = [name for name in lenses if name not in LENS_SETTINGS]
    if unknown:
        raise ValueError(f"lenses: {unknown} are not lens settings; choose from {list(LENS_SETTINGS)}")
    cache = cache or out / "cache"
    options = render.survey_options(PanoramaCamera())
    base = worlds.load_world("lab")
    lab_region = base.survey.regions[0]  # transects 1-40, points 1-45, the survey rig on its track
    region = SurveySpec(
        origin=base.survey.origin,
        pitch=base.survey.pitch,
        regions=(dataclasses.replace(lab_region, transects=(1, max_transect)),),
    )
    rows, results = [], {}
    cases = [(float(level), 0.0, tuple(lenses)) for level in dressings]
    cases += [(float(max(dressings)), float(detail), ("bloggie",)) for detail in surface_details]
    for level, detail, case_lenses in cases:
        world = base.replace(dressing=level, surface_detail=detail, survey=region)
        land = run_survey(
            world,
            cache / f"lab-dressing-{world.spec_hash()[:10]}.h5",
            **options,
            progress=False,
        )
        lab = SurveyViews.load(land)
        slope = float(np.median([scenefam.power_spectrum(p).slope for p in lab.panoramas[::45]]))
        for name in case_lenses:
            label, lens, histeq = LENS_SETTINGS[name]
            config = scenefam.SensorConfig(
                resolution=resolutions[0], levels=10, geometry="polar", lens=lens, histeq=histeq
            )
            by_n = scenefam.views_at_resolutions(lab.panoramas, config, resolutions, elevation_deg=lab.elevation_deg)
            idf, ridf = {}, {}
            for n in resolutions:
                views = by_n[n]
                idf[n] = round(scenefam.idf(views, lab.lattice).p50, 4)
                ridf[n] = round(scenefam.ridf(views, geometry="polar").p50, 2)
                rows.append((level, detail, name, n, idf[n], ridf[n]))
            key = f"d{level:g}_{name}" if detail == 0 else f"d{level:g}_detail{detail:g}_{name}"
            results[key] = {
                "dressing": level,
                "surface_detail": detail,
                "spectrum_slope": round(slope, 3),
                "lens": name,
                "lens_label": label,
                "sensor": scenefam.SensorConfig(lens=lens, histeq=histeq).to_dict(),
                "idf_p50": idf,
                "ridf_p50": ridf,
                **_trend(idf, ridf, resolutions),
            }
    write_csv(
        out / "results.csv", ["dressing", "surface_detail", "lens", "resolution", "idf_p50_m", "ridf_p50_deg"], rows
    )
    _plot(out / "scenes_catchments.png", results, resolutions)
    lines = [
        f"Scenes: the lab at dressing {', '.join(f'{d:g}' for d in dressings)} through {len(lenses)} lens "
        f"settings; p50 at {', '.join(map(str, resolutions))} px (paper: IDF 0.86 / 0.56 / - / 0.36 m, "
        "RIDF 13.3 / 9.4 / - / 6.0 deg)"
    ]
    ratio = f"{resolutions[-1]}/{resolutions[0]}"
    for r in results.values():
        grain = f", surface detail {r['surface_detail']:g}" if r["surface_detail"] else ""
        lines.append(
            f"dressing {r['dressing']:g}{grain} (panorama spectrum slope {r['spectrum_slope']:.2f}), "
            f"{r['lens_label']}: IDF {' / '.join(f'{v:.3f}' for v in r['idf_p50'].values())} m"
            f" (falls {'yes' if r['idf_falls'] else 'no'}, {ratio} {r['idf_ratio']:.2f}); RIDF "
            f"{' / '.join(f'{v:.1f}' for v in r['ridf_p50'].values())} deg (falls "
            f"{'yes' if r['ridf_falls'] else 'no'}, {ratio} {r['ridf_ratio']:.2f})"
        )
    return {"settings": results, "lines": lines}


def _trend(idf: dict, ridf: dict, resolutions) -> dict:
    first, last = resolutions[0], resolutions[-1]
    falls = lambda d: all(d[a] > d[b] for a, b in zip(resolutions, resolutions[1:]))  # noqa: E731
    return {
        "idf_falls": falls(idf),
        "ridf_falls": falls(ridf),
        "idf_ratio": idf[last] / idf[first],
        "ridf_ratio": ridf[last] / ridf[first],
    }


def _plot(path: Path, results: dict, resolutions) -> None:
    from sim.io.files import save_figure

    def detail(r: dict) -> str:
        return f", detail {r['surface_detail']:g}" if r["surface_detail"] else ""

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, key, unit in ((axes[0], "idf_p50", "m"), (axes[1], "ridf_p50", "deg")):
        paper = PAPER[key]
        ax.plot(list(paper), list(paper.values()), "k-o", lw=2.5, label="paper (real lab)")
        for r in results.values():
            style = "-" if r["dressing"] == max(v["dressing"] for v in results.values()) else ":"
            ax.plot(
                resolutions,
                [r[key][n] for n in resolutions],
                style,
                marker=".",
                label=f"dressing {r['dressing']:g}{detail(r)}, {r['lens_label']}",
            )
        ax.set(xlabel="sensor resolution N (N x N)", ylabel=f"p50 ({unit})", title=key.replace("_p50", "").upper())
        ax.set_xscale("log")
        ax.set_xticks(resolutions, [str(n) for n in resolutions])
        ax.minorticks_off()
    axes[1].legend(fontsize=6, loc="upper right")
    save_figure(fig, path, dpi=100)
    plt.close(fig)


SPEC = Experiment(
    name="scenes",
    run=run,
    regions=(),  # it renders its own scenes and reads no survey node
    figure="scenes_catchments.png",
    claim="(New) How the lab's catchments depend on what it holds (dressing) and on the lens model, "
    "against the paper's curve.",
    renders=True,
    cache=True,
    study=True,
    quick={"lenses": ("before", "bloggie"), "resolutions": (10, 20), "surface_details": (), "max_transect": 12},
    rows=(
        Row("RIDF p50 80/10 ratio, dressed lab, default lens", "settings/d1_bloggie/ridf_ratio", "0.45"),
        Row("IDF p50 80/10 ratio, dressed lab, default lens", "settings/d1_bloggie/idf_ratio", "0.42"),
    ),
)
