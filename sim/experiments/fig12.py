"""Fig 12: corridor-survey scenes against every frame of every setting and both surveys (>25,000 scenes)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import scenefam
from scenefam.aliasing import neighbour_recall
from sim.experiments.base import save
from sim.experiments.corridors import CORRIDOR_SENSOR, SETTINGS, file_views, render_path
from sim.experiments.registry import Experiment, Row, Why
from sim.io.files import write_csv
from sim.plots import pyplot
from sim.render import RenderOptions


def run(
    survey,
    out: Path,
    *,
    frames_per_run: int = 954,
    focal: int = 10,
    cache: Path | None = None,
    render: RenderOptions = RenderOptions(),
    settings=SETTINGS,
) -> dict:
    """Ten focal corridor-survey scenes against every frame of every setting (both directions)
    and the lab and corridor surveys, streamed file by file."""
    import worlds

    cache = cache or out / "cache"
    config = scenefam.SensorConfig(**CORRIDOR_SENSOR)
    lat = survey.lattice
    corridor = np.flatnonzero(survey.in_region("corridor"))
    interior = [i for i in corridor if len(lat.neighbours(i)) == 8]
    chosen = np.random.default_rng(0).choice(interior, size=min(focal, len(interior)), replace=False)
    focal_views = scenefam.views_from_panoramas(survey.panoramas[chosen], config, elevation_deg=survey.elevation_deg)
    sources = [("survey", survey.path)]
    for name in settings:
        f = render_path(
            worlds.load_world(name),
            cache / f"{name}-all-f{frames_per_run}.h5",
            frames=frames_per_run,
            both_directions=True,
            render=render,
        )
        sources.append((name, f))
    sads, labels, ids = [], [], []
    for label, f in sources:  # one file's views at a time
        views = file_views(f, config)
        sads.append(scenefam.sad_matrix(focal_views, views))
        labels += [label] * len(views)
        ids.append(np.arange(len(views)))
    sad = np.concatenate(sads, axis=1).astype(np.float64)
    labels = np.asarray(labels)
    ids = np.concatenate(ids)
    n_scenes = sad.shape[1]
    recalls, foreign, rows, strays = [], 0, [], []
    plt = pyplot()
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
        strays += _strays(lat, node, row, labels, ids, others, best8)
        rows.append(
            (
                int(lat.transects[node]),
                int(lat.points[node]),
                round(recall, 3),
                int((~is_survey).sum()),
                int(np.sort(row[others])[0]),
            )
        )
        axes[0].plot(row, lw=0.3)
        axes[1].plot(row[order], lw=0.3)
        axes[2].plot(np.sort(row), lw=0.8)
    axes[0].set(
        title=f"Fig 12: {len(chosen)} focal corridor scenes vs all {n_scenes} scenes (file order)", ylabel="SAD"
    )
    axes[1].set(title="randomised order", ylabel="SAD")
    axes[2].set(title="rank-ordered", ylabel="SAD", xlabel="scene", xscale="log")
    fig.tight_layout()
    save(fig, out / "fig12_traces.png")
    write_csv(
        out / "results.csv",
        ["focal_transect", "focal_point", "best8_neighbour_share", "best8_from_elsewhere", "best_sad"],
        rows,
    )
    farthest = max((s["steps"] for s in strays), default=1)  # a neighbour is 1 step away
    lines = [
        f"Fig 12: {len(chosen)} focal scenes from the corridor survey against {n_scenes} scenes "
        f"(lab_corridor survey + {len(settings)} settings x 2 directions x {frames_per_run} frames)",
        f"share of each focal scene's 8 most similar scenes that are its lattice neighbours: mean "
        f"{np.mean(recalls):.2f} (min {np.min(recalls):.2f}); of the {8 * len(chosen)} best matches, {foreign} "
        "come from other settings",
        "paper: no aliasing; the 8 most similar scenes of each focal scene are its neighbours",
    ]
    return {
        "scenes": int(n_scenes),
        "mean_recall": float(np.mean(recalls)),
        "foreign_in_best8": foreign,
        "why": {
            "strays": strays,
            "farthest_steps": farthest,
            "farthest_m": farthest * lat.pitch,
            "focal_scenes": len(chosen),
        },
        "lines": lines,
    }


def _strays(lat, node, row, labels, ids, others, best8) -> list[dict]:
    """Each survey scene among a focal scene's 8 best that is not one of its lattice
    neighbours: where it lies (lattice steps, Chebyshev), its rank and SAD, and the neighbour
    it displaced (the best neighbour outside the 8)."""
    neighbours = set(lat.neighbours(node).tolist())
    ranked = others[np.argsort(row[others], kind="stable")]
    rank = {int(k): r + 1 for r, k in enumerate(ranked[:200])}
    survey_nb = [k for k in ranked[:200] if labels[k] == "survey" and int(ids[k]) in neighbours]
    left_out = [k for k in survey_nb if k not in set(best8.tolist())]
    out = []
    for k in best8:
        if labels[k] != "survey" or int(ids[k]) in neighbours:
            continue
        i = int(ids[k])
        dt, dp = int(lat.transects[i] - lat.transects[node]), int(lat.points[i] - lat.points[node])
        entry = {
            "focal": [int(lat.transects[node]), int(lat.points[node])],
            "offset": [dt, dp],
            "steps": max(abs(dt), abs(dp)),
            "rank": rank[int(k)],
            "sad": int(row[k]),
        }
        if left_out:
            j = left_out.pop(0)
            entry["displaced"] = {
                "offset": [
                    int(lat.transects[ids[j]] - lat.transects[node]),
                    int(lat.points[ids[j]] - lat.points[node]),
                ],
                "rank": rank[int(j)],
                "sad": int(row[j]),
            }
        out.append(entry)
    return out


def _why_text(record: dict) -> str:
    strays = record["why"]["strays"]
    if not strays:
        return ""
    parts = []
    for s in strays:
        d = s.get("displaced")
        text = (
            f"focal t{s['focal'][0]} p{s['focal'][1]}'s rank-{s['rank']} match lies {s['offset'][0]:+d} transects "
            f"{s['offset'][1]:+d} points away (SAD {s['sad']:,})"
        )
        if d:
            text += (
                f", just ahead of its neighbour at {d['offset'][0]:+d}, {d['offset'][1]:+d} (rank {d['rank']}, "
                f"SAD {d['sad']:,}, {100 * (d['sad'] / s['sad'] - 1):.1f} % more)"
            )
        parts.append(text)
    total = 8 * record["why"]["focal_scenes"]
    return (
        (f"{len(strays)} of the {total} best matches {'is' if len(strays) == 1 else 'are'} not a lattice neighbour: ")
        + "; ".join(parts)
        + (
            f". Every best match lies within {record['why']['farthest_steps']} lattice steps "
            f"({record['why']['farthest_m']:.3f} m) of its focal scene and {record['foreign_in_best8']} come from "
            "another setting: a scene on the second ring can look more alike than a neighbour, which is nearness, "
            "not aliasing"
        )
    )


SPEC = Experiment(
    name="fig12",
    run=run,
    figure="fig12_traces.png",
    claim="No aliasing among >25,000 scenes: each focal scene's 8 best matches are its lattice neighbours.",
    regions=None,
    renders=True,
    cache=True,
    quick={"frames_per_run": 6, "focal": 3, "settings": ("glc_f2",)},
    rows=(
        Row("scenes compared", "scenes", "25,703"),
        Row(
            "share of the 8 best matches that are lattice neighbours",
            "mean_recall",
            "all",
            "the 8 best matches are neighbours",
            lambda r: r["mean_recall"] == 1.0,
            why=Why("why/strays", _why_text),
        ),
        Row(
            "best matches from other settings",
            "foreign_in_best8",
            "0",
            "no best match from another setting",
            lambda r: r["foreign_in_best8"] == 0,
        ),
    ),
)
