"""``scenefam reproduce``: every landscape and experiment of the paper, then one report.

Landscapes are rendered into ``DIR/cache`` and reused when their job hash (world spec, camera,
poses, renderer) matches; an experiment's results are reused when its key (experiment,
options, survey file, and the code of the core, the worlds and sim/) matches. ``report.md`` and ``report.html`` set each figure beside the
paper's claim and tabulate every number the paper states against ours, each cell citing the
result file it was read from.
"""

from __future__ import annotations

import functools
import hashlib
import html
import json
import time
from pathlib import Path

from sim.files import write_json, write_text

ORDER = ("fig3", "fig4", "fig5", "fig7", "fig8", "fig9", "fig10", "fig11", "fig12", "clutter", "scenes",
         "clutter_study")
FIGURES = {"fig3": "fig3_landscape.png", "fig4": "fig4_catchments.png", "fig5": "fig5_maps.png", "fig7": "fig7_maps.png",
           "fig8": "fig8_maps.png", "fig9": "fig9_maps.png", "fig10": "fig10_maps.png", "fig11": "fig11_nearest.png",
           "fig12": "fig12_traces.png", "clutter": "clutter.png", "scenes": "scenes_catchments.png",
           "clutter_study": "sweep.png"}
CLAIMS = {
    "fig3": "The lab holds abundant visual information: a shallow trough, lowest mid-room, highest by the door (t40 p1), a ridge along transects 22-23.",
    "fig4": "Translational and rotational catchments narrow as sensor resolution rises (p50 falls).",
    "fig5": "Familiarity falls steeply away from a focal scene and forms troughs along routes; arrows point along them.",
    "fig7": "A simple route is recovered from most of 56 start points at every resolution.",
    "fig8": "A complex 'ou' route is recapitulated in some settings; none succeed at a 4 degree interval.",
    "fig9": "A route whose end is hidden from its start (through the doorway) is recapitulated.",
    "fig10": "A free cart path recorded months later is recapitulated with views 1-3.",
    "fig11": "Every corridor shows local minima (aliasing risk); the outdoor walkway shows none; no two scenes are identical.",
    "fig12": "No aliasing among >25,000 scenes: each focal scene's 8 best matches are its lattice neighbours.",
    "clutter": "(New) How aliasing and recapitulation change as one corridor goes from bare to densely furnished.",
    "scenes": "(New) How the lab's catchments depend on what it holds (dressing) and on the lens model, against the paper's curve.",
    "clutter_study": "(New) The lab and the GLC-F2 corridor from bare to densely cluttered, over seeds: recapitulation from off-route starts, and aliasing along the routes (a sweep, `scenefam sweep clutter-study`).",
}
EXPECTED_MINUTES = {False: 20, True: 3}


def _get(record: dict, path: str):
    value = record
    for part in path.split("/"):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def _fmt(value) -> str:
    if value is None:
        return "not run at this scale"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


# (experiment, label, path in results.json, the paper's value, None or (the paper's qualitative claim,
# whether it holds in ours: record -> bool))
ROWS = [
    ("fig3", "mean SAD, middle of the room", "middle_mean", "~1.2e4", None),
    ("fig3", "mean SAD, next to the door (t40 p1)", "door_t40_p1", "~1.7e4",
     ("higher by the door than mid-room", lambda r: r["door_t40_p1"] > r["middle_mean"])),
    ("fig3", "transects 22-23 above their flanks (ridge)", "ridge_t22_23_minus_flanks", "a ridge",
     ("a ridge along t22-23", lambda r: r["ridge_t22_23_minus_flanks"] > 0)),
    ("fig4", "IDF p50 (m), 10x10", "idf_p50/10", "0.86", None),
    ("fig4", "IDF p50 (m), 20x20", "idf_p50/20", "0.56", None),
    ("fig4", "IDF p50 (m), 80x80", "idf_p50/80", "0.36", ("IDF p50 falls as resolution rises", lambda r: r["idf_falls"])),
    ("fig4", "RIDF p50 (deg), 10x10", "ridf_p50/10", "13.3", None),
    ("fig4", "RIDF p50 (deg), 20x20", "ridf_p50/20", "9.4", None),
    ("fig4", "RIDF p50 (deg), 80x80", "ridf_p50/80", "6.0", ("RIDF p50 falls as resolution rises", lambda r: r["ridf_falls"])),
    ("fig5", "focal t20 p22: of the 9 most familiar, focal or neighbours", "summary/focal/best_9_are_focal_and_neighbours",
     "the minimum is at the focal scene", ("the focal scene and its neighbours are the most familiar", lambda r: r["summary"]["focal"]["best_9_are_focal_and_neighbours"] >= 5)),
    ("fig5", "line route: share of on-route arrows within 45 deg", "summary/line/within_45_deg", "a trough along the route",
     ("arrows point along the route", lambda r: r["summary"]["line"]["within_45_deg"] > 0.5)),
    ("fig7", "successes of 56, 10x10", "successes/10", "39", None),
    ("fig7", "successes of 56, 20x20", "successes/20", "40", None),
    ("fig7", "successes of 56, 40x40", "successes/40", "35", None),
    ("fig7", "successes of 56, 80x80", "successes/80", "34",
     ("most starts succeed at every resolution", lambda r: all(v > r["starts"] / 2 for v in r["successes"].values()))),
    ("fig8", "successes, 10x10 (of 20)", "per_resolution/10", "5", None),
    ("fig8", "successes, 20x20 (of 20)", "per_resolution/20", "6", None),
    ("fig8", "successes, 40x40 (of 20)", "per_resolution/40", "4", None),
    ("fig8", "successes, 80x80 (of 20)", "per_resolution/80", "6", None),
    ("fig8", "successes at a 4 degree interval", "per_interval/4", "0", ("no success at 4 degrees", lambda r: r["per_interval"].get("4", 0) == 0)),
    ("fig9", "success, 10x10", "runs/10/success", "recapitulated", None),
    ("fig9", "success, 40x40", "runs/40/success", "recapitulated",
     ("recapitulated at every resolution", lambda r: all(v["success"] for v in r["runs"].values()))),
    ("fig10", "success, 10x10 (views 1-3)", "runs/10/success", "recapitulated", None),
    ("fig10", "success, 40x40 (views 1-3)", "runs/40/success", "recapitulated",
     ("recapitulated at every resolution", lambda r: all(v["success"] for v in r["runs"].values()))),
    ("fig11", "local minima, glc_f2", "settings/glc_f2/minima", "present", ("corridors have local minima", lambda r: r["settings"]["glc_f2"]["minima"] > 0)),
    ("fig11", "local minima, brooks_walk (outdoor)", "settings/brooks_walk/minima", "0",
     ("the walkway has none", lambda r: r["settings"]["brooks_walk"]["minima"] == 0)),
    ("fig11", "smallest off-diagonal SAD, glc_f2", "settings/glc_f2/min_offdiagonal", "> 0",
     ("no two scenes are identical", lambda r: r["settings"]["glc_f2"]["min_offdiagonal"] > 0)),
    ("fig12", "scenes compared", "scenes", "25,703", None),
    ("fig12", "share of the 8 best matches that are lattice neighbours", "mean_recall", "all",
     ("the 8 best matches are neighbours", lambda r: r["mean_recall"] == 1.0)),
    ("fig12", "best matches from other settings", "foreign_in_best8", "0", ("no best match from another setting", lambda r: r["foreign_in_best8"] == 0)),
    ("clutter", "false-minimum rate, clutter 0", "levels/0.0/false_minimum_rate", "(new)", None),
    ("clutter", "false-minimum rate, clutter 1", "levels/1.0/false_minimum_rate", "(new)", None),
    ("clutter_study", "success rate, glc_f2 corridor 10x10, clutter 0", "success_rate/glc_f2/10/0.0", "(new)", None),
    ("clutter_study", "success rate, glc_f2 corridor 10x10, clutter 1", "success_rate/glc_f2/10/1.0", "(new)", None),
    ("clutter_study", "false-minimum rate, glc_f2 corridor 10x10, clutter 0", "false_minimum_rate/glc_f2/10/0.0",
     "(new)", None),
    ("clutter_study", "success rate, lab 10x10, clutter 0", "success_rate/lab/10/0.0", "(new)", None),
    ("clutter_study", "success rate, lab 10x10, clutter 1", "success_rate/lab/10/1.0", "(new)", None),
    ("scenes", "RIDF p50 80/10 ratio, dressed lab, default lens", "settings/d1_bloggie/ridf_ratio", "0.45",
     None),
    ("scenes", "IDF p50 80/10 ratio, dressed lab, default lens", "settings/d1_bloggie/idf_ratio", "0.42",
     None),
]


def _job_key(name: str, quick: bool, options: dict, landscape: Path) -> str:
    from sim.landscape import open_landscape

    with open_landscape(landscape) as land:
        survey_id = land.metadata.get("job") or land.metadata.get("world_hash")
    blob = json.dumps({"experiment": name, "quick": quick, "options": options, "survey": survey_id,
                       "size": landscape.stat().st_size, "code": _code_digest()}, sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


@functools.cache
def _code_digest() -> str:
    """The code that computes the results (the core, the worlds and sim/): an updated scenefam
    recomputes what it may compute differently, rather than report an older version's numbers."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for package in ("scenefam", "worlds", "sim"):
        for path in sorted((root / package).rglob("*")):
            if path.suffix in (".py", ".toml") and path.name not in ("gui.py", "gui_session.py", "cli.py"):
                digest.update(path.relative_to(root).as_posix().encode() + path.read_bytes())
    return digest.hexdigest()[:16]


def reproduce(out_dir, *, quick: bool = False, landscape=None, camera=None, gl: str = "auto",
              workers: int | None = None, log=print, **experiment_options) -> dict:
    """Render (or reuse) the survey, run (or reuse) every experiment, write the report."""
    from tqdm import tqdm

    import worlds
    from sim.camera import PanoramaCamera
    from sim.experiments import run_experiment
    from sim.survey import survey

    out = Path(out_dir)
    cache = out / "cache"
    cache.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    log(f"scenefam reproduce{' --quick' if quick else ''}: expected about {EXPECTED_MINUTES[quick]} minutes on 2 cores "
        "when nothing is cached")
    camera = camera or PanoramaCamera()
    if landscape is None:
        landscape = cache / "lab_corridor.h5"
        before = landscape.stat().st_mtime_ns if landscape.exists() else None
        survey(worlds.load_world("lab_corridor"), landscape, camera=camera, gl=gl, workers=workers)
        fresh = before is None or landscape.stat().st_mtime_ns != before
        log(f"survey lab_corridor: {'rendered' if fresh else 'reused (up to date)'} {landscape}")
    landscape = Path(landscape)
    status = {}
    for name in tqdm(ORDER, desc="experiments", unit="exp"):
        options = dict(experiment_options.get(name, {}))
        if name in ("fig10", "fig11", "fig12", "clutter", "scenes", "clutter_study"):
            options.update(camera=camera, gl=gl, workers=workers)
        if name in ("fig11", "fig12", "clutter", "scenes", "clutter_study"):
            options["cache"] = cache
        key = _job_key(name, quick, {k: v for k, v in options.items() if k != "workers"}, landscape)
        target = out / name
        previous = target / "results.json"
        if previous.exists() and json.loads(previous.read_text()).get("key") == key:
            status[name] = "reused"
            continue
        record = run_experiment(name, landscape, target, quick=quick, **options)
        record["key"] = key
        write_json(target / "results.json", record)
        status[name] = f"computed in {record['seconds']} s"
    for name in ORDER:
        log(f"{name}: {status[name]}")
    results = {name: json.loads((out / name / "results.json").read_text()) for name in ORDER}
    rows = _table(results)
    write_text(out / "report.md", _markdown(out, results, rows, quick))
    write_text(out / "report.html", _html(out, results, rows, quick))
    seconds = time.perf_counter() - start
    log(f"wrote {out / 'report.md'} and {out / 'report.html'} in {seconds:.0f} s")
    return {"status": status, "rows": rows, "seconds": seconds}


def _table(results: dict) -> list[dict]:
    rows = []
    for name, label, path, paper, holds in ROWS:
        record = results[name]
        value = _get(record, path)
        verdict, claim = None, ""
        if holds is not None:
            claim, check = holds
            try:
                verdict = bool(check(_stringkeys(record)))
            except (KeyError, TypeError):
                verdict = None  # not measured at this scale
        rows.append({"experiment": name, "quantity": label + _scale(record), "paper": paper, "ours": _fmt(value),
                     "value": value, "source": f"{name}/results.json:{path}", "claim": claim, "holds": verdict})
    return rows


def _scale(record: dict) -> str:
    """What a row was measured at when that is not the paper's scale (the quick run's smaller
    sensor or fewer starts), so that a number is never read against the paper's as a like."""
    options = record.get("options") or {}
    notes = []
    if record.get("quick") and isinstance(options.get("resolution"), int):
        notes.append(f"{options['resolution']}x{options['resolution']}")
    if record.get("quick") and isinstance(options.get("starts"), int):
        notes.append(f"{options['starts']} starts")
    return f" (ours at {', '.join(notes)})" if notes else ""


def _tally(rows: list[dict]) -> str:
    claims = [r for r in rows if r["claim"]]
    held = sum(r["holds"] is True for r in claims)
    failed = sum(r["holds"] is False for r in claims)
    return (f"Of the paper's {len(claims)} qualitative claims tabled here, {held} hold, {failed} do not hold and "
            f"{len(claims) - held - failed} are not measured at this scale.")


def _stringkeys(value):
    """Keys as strings, as results.json writes them, for the claim checks."""
    if isinstance(value, dict):
        return {str(k): _stringkeys(v) for k, v in value.items()}
    return value


def _verdict(row: dict) -> str:
    if not row["claim"]:
        return "-"
    if row["holds"] is None:
        return f"{row['claim']}: not measured at this scale"
    return f"{row['claim']}: **{'holds' if row['holds'] else 'does not hold'}**"


def _summary(out: Path, name: str) -> str:
    path = out / name / "summary.txt"
    return path.read_text().strip() if path.exists() else ""


def _markdown(out: Path, results: dict, rows: list[dict], quick: bool) -> str:
    lines = [f"# scenefam reproduction of Gaffin & Brayfield (2016){' (quick scale)' if quick else ''}", "",
             "Each figure stands beside the claim of the paper it tests. Where ours differs it says so: nothing is "
             "tuned to match.", "", _tally(rows), "", "## Numbers the paper states, and ours", "",
             "| experiment | quantity | paper | ours | qualitative claim | source |", "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['experiment']} | {r['quantity']} | {r['paper']} | {r['ours']} | {_verdict(r)} | "
                     f"`{r['source']}` |")
    for name in ORDER:
        lines += ["", f"## {name}", "", f"Paper's claim: {CLAIMS[name]}", "", f"![{name}]({name}/{FIGURES[name]})", "",
                  "```", _summary(out, name), "```"]
    return "\n".join(lines) + "\n"


def _html(out: Path, results: dict, rows: list[dict], quick: bool) -> str:
    esc = html.escape
    cells = "".join(
        f"<tr><td>{esc(r['experiment'])}</td><td>{esc(r['quantity'])}</td><td>{esc(r['paper'])}</td>"
        f"<td>{esc(r['ours'])}</td><td>{esc(_verdict(r)).replace('**', '')}</td>"
        f"<td><code>{esc(r['source'])}</code></td></tr>"
        for r in rows)
    sections = "".join(
        f"<h2>{name}</h2><p><b>Paper's claim:</b> {esc(CLAIMS[name])}</p>"
        f"<img src=\"{name}/{FIGURES[name]}\" style=\"max-width:100%\"><pre>{esc(_summary(out, name))}</pre>"
        for name in ORDER)
    return ("<!doctype html><html><head><meta charset=\"utf-8\"><title>scenefam reproduction</title>"
            "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}td,th{border:1px solid #ccc;"
            "padding:3px 6px}table{border-collapse:collapse}</style></head><body>"
            f"<h1>scenefam reproduction of Gaffin &amp; Brayfield (2016){' (quick scale)' if quick else ''}</h1>"
            "<p>Each figure stands beside the claim of the paper it tests. Where ours differs it says so: nothing "
            f"is tuned to match.</p><p><b>{esc(_tally(rows))}</b></p><h2>Numbers the paper states, and ours</h2>"
            "<table><tr><th>experiment</th>"
            "<th>quantity</th><th>paper</th><th>ours</th><th>qualitative claim</th><th>source</th></tr>"
            f"{cells}</table>{sections}</body></html>\n")
