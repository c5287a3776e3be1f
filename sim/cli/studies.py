"""Commands that run studies: ``experiment``, ``reproduce``, ``sweep``."""

from __future__ import annotations

import argparse
from pathlib import Path

from sim.cli.common import _deprecated_alias
from sim.outputs import guard_output
from sim.render.gl import GL_PLATFORMS


def _cmd_experiment(args) -> int:
    from sim.experiments import experiment, run_experiment

    name, extra = args.name, {}
    if args.protocol is not None:  # the ant routes as a field's protocol runs them
        from sim.protocols import protocol

        if name not in ("antroutes", "antroutes_protocol"):
            raise ValueError(f"--protocol applies to the ant-route study (antroutes), not {name!r}")
        name, extra = "antroutes_protocol", {"protocol": protocol(args.protocol).name}
    spec = experiment(name)
    # a study that renders its own scenes reads no survey
    guard_output(
        "-o", args.output, folder=True, inputs=[("--survey-file", args.survey_file)] if spec.regions != () else []
    )
    if args.scheduler is not None:
        from sim.experiments.registry import experiments, runs_as_cells
        from sim.sweep.cluster import check_scheduler

        if not runs_as_cells(spec):
            celled = ", ".join(n for n, s in experiments().items() if runs_as_cells(s))
            raise ValueError(f"--scheduler applies to a study that runs as cells ({celled}), not {name!r}")
        check_scheduler(args.scheduler)
        extra["scheduler"] = args.scheduler
    if spec.cache:
        extra["cache"] = Path(args.cache_dir)
    if spec.renders:
        from sim.render import RenderOptions

        extra["render"] = RenderOptions(gl=args.gl, workers=args.workers)
    record = run_experiment(name, args.survey_file, args.output, quick=args.quick, **extra)
    print((Path(args.output) / "summary.txt").read_text(), end="")
    print(f"wrote {args.output}/ (results.json, results.csv, maps) in {record['seconds']} s")
    return 0


def _cmd_reproduce(args) -> int:
    from sim.reproduce import reproduce

    guard_output("-o", args.output, folder=True, inputs=[("--survey-file", args.survey_file)])
    only = [name.strip() for name in args.only.split(",") if name.strip()] if args.only else None
    from sim.render import RenderOptions

    reproduce(
        args.output,
        quick=args.quick,
        survey_file=args.survey_file,
        render=RenderOptions(gl=args.gl, workers=args.workers),
        only=only,
        jobs=args.jobs,
        scheduler=args.scheduler,
    )
    return 0


def _cmd_sweep(args) -> int:
    from sim.sweep.engine import run_sweep
    from sim.sweep.spec import load_sweep

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} must be at least 1")
    if args.workers is not None and args.scheduler is not None:
        raise ValueError("--workers sizes the LocalCluster; with --scheduler the workers are the scheduler's")
    sweep = load_sweep(args.sweep, quick=args.quick)
    from sim.sweep.engine import OUTPUTS

    guard_output(
        "-o",
        args.output,
        folder=True,
        inputs=[("sweep spec", args.sweep if Path(args.sweep).is_file() else None)],
        writes=OUTPUTS,
    )
    done = run_sweep(sweep, args.output, scheduler=args.scheduler, workers=args.workers, gl=args.gl)
    print(
        f"sweep {sweep.name}: {done['computed']} cells computed, {done['cells'] - done['computed']} reused; "
        f"{done['rows']} rows; wrote {args.output}/" + ", ".join(done["files"])
    )
    return 0


def add_parsers(sub) -> None:
    """This group's commands, on the ``scenefam`` parser's subparsers."""
    from sim.experiments import experiments

    exp = sub.add_parser(
        "experiment",
        help="run one of the paper's experiments (or the clutter and scenes studies) on a lab_corridor survey",
    )
    exp.add_argument("name", choices=tuple(experiments()))
    exp.add_argument("-o", "--output", required=True, help="output folder")
    exp.add_argument(
        "--survey-file",
        default="runs/lab_corridor.h5",
        help="lab_corridor survey file (scenefam survey lab_corridor -o FILE)",
    )
    _deprecated_alias(exp, "--landscape", "--survey-file", "survey_file")
    exp.add_argument("--quick", action="store_true", help="reduced scale: fewer resolutions, starts and frames")
    exp.add_argument("--cache-dir", default="runs/cache", help="where rendered trajectories and surveys are kept")
    exp.add_argument(
        "--gl", default="auto", choices=("auto", *GL_PLATFORMS), help="GL platform for what the experiment renders"
    )
    exp.add_argument("--workers", type=int, default=None, help="render worker processes (default: the cores)")
    exp.add_argument(
        "--protocol",
        default=None,
        help="antroutes only: follow the routes as a field's protocol does (sim.protocols: ardin2016)",
    )
    exp.add_argument(
        "--scheduler",
        default=None,
        help="a study that runs as cells (live, clutter_study, conditions_study, models, antroutes, with or "
        "without --protocol): run them in this process (serial), on a local Dask cluster of the cores (local) or on "
        "the Dask scheduler at tcp://HOST:PORT (default: the study's own)",
    )
    exp.set_defaults(func=_cmd_experiment)

    rep = sub.add_parser("reproduce", help="every survey and experiment of the paper, and report.html/report.md")
    rep.add_argument("-o", "--output", required=True, help="output folder (its cache/ is reused on the next run)")
    rep.add_argument("--quick", action="store_true", help="reduced scale: a first look in a few minutes")
    rep.add_argument("--survey-file", help="use this lab_corridor survey file instead of rendering one")
    _deprecated_alias(rep, "--landscape", "--survey-file", "survey_file")
    rep.add_argument(
        "--only", help=f"comma-separated experiments to run and report (default: all of {', '.join(experiments())})"
    )
    rep.add_argument("--gl", default="auto", choices=("auto", *GL_PLATFORMS), help="GL platform: osmesa, egl or auto")
    rep.add_argument("--workers", type=int, default=None, help="render worker processes (default: the cores)")
    rep.add_argument("--jobs", type=int, default=None, help="experiments run at once (default: the cores)")
    rep.add_argument(
        "--scheduler",
        default=None,
        help="where the studies that run as cells run them: serial, local (a Dask LocalCluster) or a Dask "
        "scheduler's address tcp://HOST:PORT (default: each study's own); the report is the same",
    )
    rep.set_defaults(func=_cmd_reproduce)
    swp = sub.add_parser(
        "sweep",
        help="a study over worlds, clutter, seeds, sensor and tracker settings, routes and "
        "starts, on Dask (a LocalCluster, or a scheduler); resumable",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    swp.add_argument("sweep", help="a built-in sweep name (clutter-study) or a sweep .toml spec file")
    swp.add_argument("-o", "--output", required=True, help="folder for survey files, cells and the results table")
    swp.add_argument(
        "--scheduler",
        default=None,
        help="a Dask scheduler address (tcp://HOST:8786); 'serial' runs in this process without Dask; "
        "default: a LocalCluster with --workers processes",
    )
    swp.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: the cores)")
    swp.add_argument("--quick", action="store_true", help="the spec's [quick] settings")
    swp.add_argument(
        "--gl", default="auto", choices=("auto", *GL_PLATFORMS), help="GL platform for the surveys: osmesa, egl or auto"
    )
    swp.set_defaults(func=_cmd_sweep)
