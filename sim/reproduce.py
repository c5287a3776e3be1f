"""``scenefam reproduce``: every landscape and experiment of the paper, then one report.

Landscapes are rendered into ``DIR/cache`` and reused when their job hash (world spec, camera,
poses, renderer) matches; an experiment's results are reused when its key (experiment,
options, survey file, and the code of the core, the worlds and sim/) matches. ``report.md``
and ``report.html`` set each figure beside the paper's claim and tabulate every number the
paper states against ours, each cell citing the result file it was read from.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import html
import json
import os
import time
from pathlib import Path

from sim.io.files import write_json, write_text
from sim.rates import wilson_interval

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


def _job_key(name: str, quick: bool, options: dict, landscape: Path) -> str:
    from sim.io.landscape_file import open_landscape

    with open_landscape(landscape) as land:
        survey_id = land.metadata.get("job") or land.metadata.get("world_hash")
    blob = json.dumps(
        {
            "experiment": name,
            "quick": quick,
            "options": options,
            "survey": survey_id,
            "size": landscape.stat().st_size,
            "code": _code_digest(),
        },
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


def _code_digest() -> str:
    """The code that computes the results (the core, the worlds and sim/, less the command line
    and the GUI): an updated scenefam recomputes what it may compute differently, rather than
    report an older version's numbers."""
    from sim.codedigest import code_digest

    return code_digest(
        *(f"{package}/**/*{suffix}" for package in ("scenefam", "worlds", "sim") for suffix in (".py", ".toml")),
        exclude=("sim/cli/*", "sim/gui/*"),
    )


def reproduce(
    out_dir,
    *,
    quick: bool = False,
    landscape=None,
    render=None,
    only=None,
    jobs: int | None = None,
    log=print,
    **experiment_options,
) -> dict:
    """Render (or reuse) the survey, run (or reuse) every experiment (or those named in
    ``only``, in the registry's order), write the report. ``render`` (a ``RenderOptions``)
    is how the survey and the experiments that render do it. ``jobs``: experiments run at
    once, each in a process of its own (``None``: the cores; 1: one after another, here)."""
    from tqdm import tqdm

    import worlds
    from sim.experiments import experiment, experiments
    from sim.experiments.registry import BUILTIN
    from sim.render import RenderOptions
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs={jobs!r} must be a whole number >= 1, or None for the cores")
    if only is not None:
        wanted = {experiment(name).name for name in only}
        if not wanted:
            raise ValueError("only: name at least one experiment")
    chosen = [spec for spec in experiments().values() if only is None or spec.name in wanted]
    absent = [spec for spec in chosen if spec.data and not Path(os.environ.get(spec.data) or "/nonexistent").is_dir()]
    for spec in absent:
        log(f"{spec.name}: left out: it reads third-party data from ${spec.data}, which names no folder here")
    chosen = [spec for spec in chosen if spec not in absent]

    out = Path(out_dir)
    cache = out / "cache"
    cache.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    log(
        f"scenefam reproduce{' --quick' if quick else ''}: expected about {EXPECTED_MINUTES[quick]} minutes on 2 cores "
        "when nothing is cached"
    )
    render = render or RenderOptions()
    render = dataclasses.replace(render, camera=render.camera or PanoramaCamera())
    if landscape is None:
        landscape = cache / "lab_corridor.h5"
        before = landscape.stat().st_mtime_ns if landscape.exists() else None
        survey(worlds.load_world("lab_corridor"), landscape, **render.survey_options(render.camera))
        fresh = before is None or landscape.stat().st_mtime_ns != before
        log(f"survey lab_corridor: {'rendered' if fresh else 'reused (up to date)'} {landscape}")
    landscape = Path(landscape)
    status = {}
    todo = []
    for spec in chosen:
        name = spec.name
        options = dict(experiment_options.get(name, {}))
        if spec.renders:
            options["render"] = render
        if spec.cache:
            options["cache"] = cache
        # how many workers rendered it does not change a result
        keyed = {k: {**v.to_dict(), "workers": None} if k == "render" else v for k, v in options.items()}
        scaled = quick or spec.study  # our own studies run at their quick scale in reproduce
        key = _job_key(name, scaled, keyed, landscape)
        previous = out / name / "results.json"
        if previous.exists() and json.loads(previous.read_text()).get("key") == key:
            status[name] = "reused"
        else:
            todo.append((name, key, (name, landscape, out / name, scaled, options)))
    jobs = min(os.cpu_count() or 1, len(todo)) if jobs is None else min(jobs, max(len(todo), 1))
    registered = [name for name, *_ in todo if name not in BUILTIN]
    if jobs > 1 and registered:  # a new process knows the built-in experiments only
        log(f"experiments run one after another: {', '.join(registered)} registered in this process only")
        jobs = 1
    bar = tqdm(total=len(chosen), initial=len(chosen) - len(todo), desc="experiments", unit="exp")
    with bar, _lanes(jobs) as submit:
        for (name, key, _), record in zip(todo, submit([task for *_, task in todo])):
            record["key"] = key
            write_json(out / name / "results.json", record)
            status[name] = f"computed in {record['seconds']} s"
            bar.update()
    for spec in chosen:
        log(f"{spec.name}: {status[spec.name]}")
    results = {spec.name: json.loads((out / spec.name / "results.json").read_text()) for spec in chosen}
    rows = _table(chosen, results)
    write_text(out / "report.md", _markdown(out, chosen, rows, quick))
    write_text(out / "report.html", _html(out, chosen, rows, quick))
    seconds = time.perf_counter() - start
    log(f"wrote {out / 'report.md'} and {out / 'report.html'} in {seconds:.0f} s")
    return {"status": status, "rows": rows, "seconds": seconds}


_LANE_SURVEYS = None  # the surveys one lane has loaded, kept for the experiments it runs next


def _run_one(name, landscape, target, quick, options) -> dict:
    """One experiment, in a lane: its surveys stay loaded for the lane's next experiment."""
    global _LANE_SURVEYS
    from sim.experiments import run_experiment
    from sim.experiments.base import SurveyCache

    if _LANE_SURVEYS is None:
        _LANE_SURVEYS = SurveyCache()
    return run_experiment(name, landscape, target, quick=quick, surveys=_LANE_SURVEYS, **options)


@contextlib.contextmanager
def _lanes(jobs: int):
    """``submit(tasks)``: the records of ``_run_one(*task)`` for each task, in their order,
    as each is done in turn. One lane runs them here; more run them in as many processes,
    each experiment rendering with its own workers, so that one core does not idle while an
    experiment computes on the other (a survey in the cache another lane is writing is
    waited for, then reused: ``wait_for_writer``)."""
    if jobs <= 1:
        yield lambda tasks: (_run_one(*task) for task in tasks)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    context = multiprocessing.get_context("spawn")  # a fresh interpreter: no GL or threads inherited
    with ProcessPoolExecutor(jobs, mp_context=context) as pool:

        def submit(tasks):
            futures = [pool.submit(_run_one, *task) for task in tasks]
            try:
                for future in futures:
                    yield future.result()
            finally:
                for future in futures:
                    future.cancel()

        yield submit


def _table(chosen, results: dict) -> list[dict]:
    rows = []
    for spec in chosen:
        record = results[spec.name]
        # A figure of the paper run at our quick scale is not the paper's experiment: its numbers
        # are shown with their scale, and no claim is judged from them.
        judged = spec.study or not record.get("quick")
        for row in spec.rows:
            value = _get(record, row.path)
            verdict = None
            if row.holds is not None and judged:
                try:
                    verdict = bool(row.holds(_stringkeys(record)))
                except (KeyError, TypeError):
                    verdict = None  # not measured at this scale
            total = _get(record, row.of) if isinstance(row.of, str) else row.of
            if callable(total):
                total = total(_stringkeys(record))
            rows.append(
                {
                    "experiment": spec.name,
                    "quantity": row.label,
                    "paper": _rate(row.paper, row.paper_of),
                    "ours": _rate(value, total) + ("" if judged or value is None else _scale(record)),
                    "value": value,
                    "source": f"{spec.name}/results.json:{row.path}",
                    "claim": row.claim or "",
                    "holds": verdict,
                    "judged": judged,
                }
            )
    return rows


def _rate(value, total) -> str:
    """A count as a rate of its total, with its 95 % interval; anything else as it is."""
    count = value
    if isinstance(value, str):
        try:
            count = int(value)
        except ValueError:
            return value
    if total is None or isinstance(count, bool) or not isinstance(count, int) or not isinstance(total, int):
        return _fmt(value)
    low, high = wilson_interval(count, total)
    return f"{count} of {total} = {count / total:.0%} (95 % CI {low:.0%}-{high:.0%})"


def _scale(record: dict) -> str:
    """What a row was measured at where that is not the paper's scale (the quick run's smaller
    sensor or fewer starts; a row that names its resolution was measured at it), said in the
    same cell as the number."""
    options = record.get("options") or {}
    notes = []
    if isinstance(options.get("resolution"), int):
        notes.append(f"{options['resolution']}x{options['resolution']}")
    if isinstance(options.get("starts"), int):
        notes.append(f"{options['starts']} starts")
    return f" (ours at quick scale{': ' + ', '.join(notes) if notes else ''})"


def _tally(rows: list[dict]) -> str:
    claims = [r for r in rows if r["claim"]]
    held = sum(r["holds"] is True for r in claims)
    failed = sum(r["holds"] is False for r in claims)
    unjudged = sum(not r["judged"] for r in claims)
    absent = len(claims) - held - failed - unjudged
    return (
        f"Of the paper's {len(claims)} qualitative claims tabled here, {held} hold, {failed} do not hold, "
        f"{unjudged} are not judged at this scale (a quick run's numbers are not the paper's experiment) and "
        f"{absent} are not measured."
    )


def _stringkeys(value):
    """Keys as strings, as results.json writes them, for the claim checks."""
    if isinstance(value, dict):
        return {str(k): _stringkeys(v) for k, v in value.items()}
    return value


def _verdict(row: dict) -> str:
    if not row["claim"]:
        return "-"
    if not row["judged"]:
        return f"{row['claim']}: not judged at this scale"
    if row["holds"] is None:
        return f"{row['claim']}: not measured"
    return f"{row['claim']}: **{'holds' if row['holds'] else 'does not hold'}**"


def _summary(out: Path, name: str) -> str:
    path = out / name / "summary.txt"
    return path.read_text().strip() if path.exists() else ""


def _markdown(out: Path, chosen, rows: list[dict], quick: bool) -> str:
    lines = [
        f"# scenefam reproduction of Gaffin & Brayfield (2016){' (quick scale)' if quick else ''}",
        "",
        "Each figure stands beside the claim of the paper it tests. Where ours differs it says so: nothing is "
        "tuned to match.",
        "",
        _tally(rows),
        "",
        "## Numbers the paper states, and ours",
        "",
        "| experiment | quantity | paper | ours | qualitative claim | source |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['experiment']} | {r['quantity']} | {r['paper']} | {r['ours']} | {_verdict(r)} | `{r['source']}` |"
        )
    for spec in chosen:
        name = spec.name
        lines += [
            "",
            f"## {name}",
            "",
            f"Paper's claim: {spec.claim}",
            "",
            f"![{name}]({name}/{spec.figure})",
            "",
            "```",
            _summary(out, name),
            "```",
        ]
    return "\n".join(lines) + "\n"


def paper_page(out_dir) -> str:
    """The documentation's page of the paper beside our results, written from the results files
    of a ``reproduce`` run in ``out_dir`` (every experiment that has one), never typed."""
    from sim.experiments import experiments

    out = Path(out_dir)
    chosen = [spec for spec in experiments().values() if (out / spec.name / "results.json").exists()]
    if not chosen:
        raise ValueError(f"out_dir={str(out)!r} holds no experiment's results.json: run scenefam reproduce -o DIR")
    results = {spec.name: json.loads((out / spec.name / "results.json").read_text()) for spec in chosen}
    rows = _table(chosen, results)
    figures = [spec for spec in chosen if not results[spec.name].get("quick")]
    lines = [
        "# The paper beside our results",
        "",
        f"Generated by `tools/paper_page.py` from the results files of one `scenefam reproduce` run "
        f"({len(figures)} of its {len(chosen)} experiments at the paper's scale, our own studies at their quick "
        "scale); each number cites the file it was read from. Where ours differs it says so: nothing is tuned "
        "to match.",
        "",
        _tally(rows),
        "",
        "| experiment | quantity | paper | ours | qualitative claim | source |",
        "|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r['experiment']} | {r['quantity']} | {r['paper']} | {r['ours']} | {_verdict(r)} | `{r['source']}` |"
        for r in rows
    ]
    for spec in chosen:
        lines += [
            "",
            f"## {spec.name}",
            "",
            f"Paper's claim: {spec.claim}",
            "",
            "```text",
            _summary(out, spec.name),
            "```",
        ]
    return "\n".join(lines) + "\n"


def _html(out: Path, chosen, rows: list[dict], quick: bool) -> str:
    esc = html.escape
    cells = "".join(
        f"<tr><td>{esc(r['experiment'])}</td><td>{esc(r['quantity'])}</td><td>{esc(r['paper'])}</td>"
        f"<td>{esc(r['ours'])}</td><td>{esc(_verdict(r)).replace('**', '')}</td>"
        f"<td><code>{esc(r['source'])}</code></td></tr>"
        for r in rows
    )
    sections = "".join(
        f"<h2>{spec.name}</h2><p><b>Paper's claim:</b> {esc(spec.claim)}</p>"
        f'<img src="{spec.name}/{spec.figure}" style="max-width:100%"><pre>{esc(_summary(out, spec.name))}</pre>'
        for spec in chosen
    )
    return (
        '<!doctype html><html><head><meta charset="utf-8"><title>scenefam reproduction</title>'
        "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}td,th{border:1px solid #ccc;"
        "padding:3px 6px}table{border-collapse:collapse}</style></head><body>"
        f"<h1>scenefam reproduction of Gaffin &amp; Brayfield (2016){' (quick scale)' if quick else ''}</h1>"
        "<p>Each figure stands beside the claim of the paper it tests. Where ours differs it says so: nothing "
        f"is tuned to match.</p><p><b>{esc(_tally(rows))}</b></p><h2>Numbers the paper states, and ours</h2>"
        "<table><tr><th>experiment</th>"
        "<th>quantity</th><th>paper</th><th>ours</th><th>qualitative claim</th><th>source</th></tr>"
        f"{cells}</table>{sections}</body></html>\n"
    )
