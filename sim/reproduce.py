"""``scenefam reproduce``: every survey and experiment of the paper, then one report.

Landscapes are rendered into ``DIR/cache`` and reused when their job hash (world spec, camera,
poses, renderer) matches; an experiment's results are reused when its key (experiment,
options, survey file, and the code of the core, the worlds and sim/) matches. ``report.md``
and ``report.html`` (``sim.report``) set each figure beside the paper's claim and tabulate
every number the paper states against ours, each cell citing the result file it was read from.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import time
from pathlib import Path

from sim.io.files import write_json
from sim.report import write_report

EXPECTED_MINUTES = {False: 8, True: 2}


def _job_key(name: str, quick: bool, options: dict, survey_file: Path) -> str:
    from sim.io.survey_file import survey_id

    blob = json.dumps(
        {
            "experiment": name,
            "quick": quick,
            "options": options,
            "survey": survey_id(survey_file),
            "size": survey_file.stat().st_size,
            "code": _code_digest(),
        },
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


def _code_digest() -> str:
    """The code that computes the results (the core, the worlds and sim/, less the command line,
    the GUI and the report's writer): an updated scenefam recomputes what it may compute
    differently, rather than report an older version's numbers."""
    from sim.codedigest import code_digest

    return code_digest(
        *(f"{package}/**/*{suffix}" for package in ("scenefam", "worlds", "sim") for suffix in (".py", ".toml")),
        exclude=("sim/cli/*", "sim/gui/*", "sim/report.py"),
    )


def reproduce(
    out_dir,
    *,
    quick: bool = False,
    survey_file=None,
    render=None,
    only=None,
    jobs: int | None = None,
    scheduler: str | None = None,
    log=print,
    **experiment_options,
) -> dict:
    """Render (or reuse) the survey, run (or reuse) every experiment (or those named in
    ``only``, in the registry's order), write the report. ``render`` (a ``RenderOptions``)
    is how the survey and the experiments that render do it. ``jobs``: experiments run at
    once, each in a process of its own (``None``: the cores; 1: one after another, here).
    ``scheduler``: where every study that runs as cells runs them, ``"serial"``, ``"local"`` (a
    LocalCluster) or a Dask scheduler's address (``tcp://HOST:PORT``); None: each study's own
    default. The results are the same wherever the cells ran."""
    from tqdm import tqdm

    import worlds
    from sim.experiments import experiment, experiments
    from sim.experiments.registry import BUILTIN, runs_as_cells
    from sim.render import RenderOptions
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs={jobs!r} must be a whole number >= 1, or None for the cores")
    if scheduler is not None:
        from sim.sweep.cluster import check_scheduler

        check_scheduler(scheduler)
    if only is not None:
        wanted = {experiment(name).name for name in only}
        if not wanted:
            raise ValueError("only: name at least one experiment")
    chosen = [spec for spec in experiments().values() if only is None or spec.name in wanted]
    absent = [spec for spec in chosen if spec.data and not Path(os.environ.get(spec.data) or "/nonexistent").is_dir()]
    for spec in absent:
        log(f"{spec.name}: left out: it reads third-party data from ${spec.data}, which names no folder here")
    chosen = [spec for spec in chosen if spec not in absent]
    studies = [spec.name for spec in chosen if spec.study]
    if quick and only is None and studies:  # a quick run is the paper's figures; named studies run too
        log(f"our own studies are left to the full run (scenefam reproduce -o DIR): {', '.join(studies)}")
        chosen = [spec for spec in chosen if not spec.study]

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
    if survey_file is None:
        survey_file = cache / "lab_corridor.h5"
        before = survey_file.stat().st_mtime_ns if survey_file.exists() else None
        survey(worlds.load_world("lab_corridor"), survey_file, **render.survey_options(render.camera))
        fresh = before is None or survey_file.stat().st_mtime_ns != before
        log(f"survey lab_corridor: {'rendered' if fresh else 'reused (up to date)'} {survey_file}")
    survey_file = Path(survey_file)
    status = {}
    todo = []
    for spec in chosen:
        name = spec.name
        options = dict(experiment_options.get(name, {}))
        if spec.renders:
            options["render"] = render
        if spec.cache:
            options["cache"] = cache
        if scheduler is not None and runs_as_cells(spec):
            options["scheduler"] = scheduler
        # how many workers rendered it, or where its cells ran, does not change a result
        keyed = {k: {**v.to_dict(), "workers": None} if k == "render" else v for k, v in options.items()}
        keyed.pop("scheduler", None)
        # our own studies run at their quick scale in reproduce; a figure without one at the paper's
        scaled = (quick and bool(spec.quick)) or spec.study
        key = _job_key(name, scaled, keyed, survey_file)
        previous = out / name / "results.json"
        if previous.exists() and json.loads(previous.read_text()).get("key") == key:
            status[name] = "reused"
        else:
            todo.append((name, key, (name, survey_file, out / name, scaled, options)))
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
    rows = write_report(out, chosen, results, quick=quick)
    seconds = time.perf_counter() - start
    log(f"wrote {out / 'report.md'} and {out / 'report.html'} in {seconds:.0f} s")
    return {"status": status, "rows": rows, "seconds": seconds}


_LANE_SURVEYS = None  # the surveys one lane has loaded, kept for the experiments it runs next


def _run_one(name, survey_file, target, quick, options) -> dict:
    """One experiment, in a lane: its surveys stay loaded for the lane's next experiment."""
    global _LANE_SURVEYS
    from sim.experiments import run_experiment
    from sim.experiments.base import SurveyCache

    if _LANE_SURVEYS is None:
        _LANE_SURVEYS = SurveyCache()
    return run_experiment(name, survey_file, target, quick=quick, surveys=_LANE_SURVEYS, **options)


def _lane_threads(threads: int) -> None:
    """A lane's share of the cores for numba's and OpenCV's thread pools: lanes that each ran a
    pool as wide as the machine would oversubscribe it, and their parallel loops wait on one
    another at every barrier."""
    os.environ["NUMBA_NUM_THREADS"] = str(threads)
    import cv2

    cv2.setNumThreads(threads)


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
    threads = max(1, (os.cpu_count() or 1) // jobs)
    with ProcessPoolExecutor(jobs, mp_context=context, initializer=_lane_threads, initargs=(threads,)) as pool:

        def submit(tasks):
            futures = [pool.submit(_run_one, *task) for task in tasks]
            try:
                for future in futures:
                    yield future.result()
            finally:
                for future in futures:
                    future.cancel()

        yield submit
