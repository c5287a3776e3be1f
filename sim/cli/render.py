"""Commands that render and read survey files: ``survey``, ``trajectory``, ``survey-file`` (and
``landscape``, its old name, kept one release with a deprecation message)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from sim.cli.common import (
    _camera,
    _inside,
    _parse_points,
    _spec_file,
    _world_under,
)
from sim.outputs import guard_output
from sim.render import RENDERERS
from sim.render.gl import GL_PLATFORMS


def _cmd_survey(args) -> int:
    from sim.render.survey import survey

    world = _world_under(args)
    guard_output("-o", args.output, folder=False, inputs=[("world spec", _spec_file(args.world))], worlds=[world])
    regions = args.regions.split(",") if args.regions else None
    heights = None
    if args.heights:
        try:
            heights = [float(v) for v in args.heights.split(",")]
        except ValueError:
            raise ValueError(f"--heights {args.heights!r} must be camera heights in metres, 'h,h,...'") from None
    path = survey(
        world,
        args.output,
        regions=regions,
        heights=heights,
        **_render_options(args),
    )
    print(f"wrote {path}")
    return 0


def _render_options(args) -> dict:
    """The keyword arguments of a survey or trajectory render that ``render_options`` parses."""
    return {
        "camera": _camera(args),
        "gl": args.gl,
        "renderer": args.renderer,
        "workers": args.workers,
        "restart": args.restart,
        "force_workers": args.force_workers,
    }


def _cmd_trajectory(args) -> int:
    from sim.render.survey import render_trajectory

    world = _world_under(args)
    inputs = [("world spec", _spec_file(args.world)), ("--route-file", args.route_file)]
    guard_output("-o", args.output, folder=False, inputs=inputs, worlds=[world])
    if args.waypoints and args.route_file:
        raise ValueError("give --waypoints or --route-file, not both")
    if args.route_file:
        from sim.io.routes import read_route

        route = read_route(args.route_file)
        _inside(world, route.xy, "--route-file")
        waypoints = route.xy[np.concatenate([[True], np.hypot(*np.diff(route.xy, axis=0).T) > 0])]
    elif args.waypoints:
        waypoints = _parse_points(args.waypoints)
        _inside(world, waypoints, "--waypoints")
    else:
        named = {t.name: t for t in world.trajectories}
        if args.name not in named:
            raise ValueError(
                f"--name {args.name!r} is not a trajectory of {world.name} "
                f"(it has: {', '.join(named) or 'none'}); or give --waypoints"
            )
        waypoints = named[args.name].waypoints
    path = render_trajectory(
        world,
        waypoints,
        args.output,
        speed=args.speed,
        fps=args.fps,
        corner_radius=args.corner_radius,
        wobble_deg=args.wobble,
        both_directions=args.both_directions,
        **_render_options(args),
    )
    print(f"wrote {path}")
    return 0


def _cmd_landscape(args) -> int:
    print("scenefam: 'scenefam landscape' is deprecated; use 'scenefam survey-file'", file=sys.stderr)
    return _cmd_survey_file(args)


def _cmd_survey_file(args) -> int:
    from sim.io.bob import export_bob, import_bob
    from sim.io.survey_file import open_survey_file

    if args.action == "import-bob":
        if args.target is None:
            raise ValueError("import-bob needs a target survey file")
        source, target = Path(args.source), Path(args.target)
        if source.is_dir() and target.exists() and target.resolve().is_relative_to(source.resolve()):
            raise ValueError(
                f"target {args.target} is a file of the BoB database {args.source} itself; writing "
                "there would destroy it (choose another output)"
            )
        print(f"wrote {import_bob(args.source, args.target)}")
        return 0
    source = [("survey file", args.source)]
    guard_output("target", args.target, folder=args.action == "export-bob", inputs=source)
    png = Path(args.png) if args.png else (Path(args.json).with_suffix(".png") if args.json else None)
    guard_output("--json", args.json, folder=False, inputs=source, derived=[] if args.png else [png])
    guard_output("--png", args.png, folder=False, inputs=source)
    with open_survey_file(args.source) as land:
        if args.action == "stats":
            import scenefam
            from sim.stats import format_stats, survey_stats, write_stats

            config = scenefam.SensorConfig(
                resolution=args.resolution,
                levels=args.levels,
                geometry=args.geometry,
                lens=args.lens,
                histeq=args.histeq,
            )
            if args.sample < 1:
                raise ValueError(f"--sample {args.sample} must be at least 1 panorama")
            stats = survey_stats(land, config=config, sample=args.sample)
            print("\n".join(format_stats(stats)))
            write_stats(stats, json_path=Path(args.json) if args.json else None, png_path=png)
            for path in (args.json, png):
                if path:
                    print(f"wrote {path}")
        elif args.action == "info":
            if args.verify:
                land.verify()
            meta = land.metadata
            print(
                f"{land.path}: {land.kind}, {len(land)} panoramas {land.panoramas.shape[1:]} of world "
                f"{meta.get('world_name')!r} (spec {str(meta.get('world_hash'))[:12]}), renderer "
                f"{meta.get('renderer')}/{meta.get('gl')}, camera {meta.get('camera')}"
            )
        else:
            if args.target is None:
                raise ValueError("export-bob needs a target folder")
            print(f"wrote {export_bob(land, args.target)}")
    return 0


def add_parsers(sub) -> None:
    """This group's commands, on the ``scenefam`` parser's subparsers."""
    from scenefam.sensor import LENSES
    from sim.paths import CORNER_RADIUS_M

    def render_options(p):
        p.add_argument("world", help="a built-in world name or a .toml spec file")
        p.add_argument("-o", "--output", required=True, help="survey file to write (HDF5)")
        p.add_argument(
            "--workers",
            type=int,
            default=None,
            help="worker processes (default: the cores; more are capped at the cores unless --force-workers)",
        )
        p.add_argument("--force-workers", action="store_true", help="allow more workers than cores")
        p.add_argument("--gl", default="auto", choices=("auto", *GL_PLATFORMS), help="GL platform: osmesa, egl or auto")
        p.add_argument("--renderer", default="mujoco", choices=RENDERERS, help="mujoco or pyrender")
        p.add_argument("--face", type=int, default=128, help="cube face size in pixels")
        p.add_argument("--width", type=int, default=512, help="panorama width (azimuth samples)")
        p.add_argument("--height", type=int, default=128, help="panorama height (elevation samples)")
        p.add_argument("--elevation", default="-45,45", help="elevation band 'low,high' in degrees")
        p.add_argument(
            "--restart",
            action="store_true",
            help="discard finished chunks a different job left in OUTPUT.partial/ and start again",
        )

    surv = sub.add_parser("survey", help="render every survey node of a world (heading north); resumable")
    render_options(surv)
    surv.add_argument("--regions", help="comma-separated survey regions (default: all)")
    surv.add_argument(
        "--heights",
        metavar="H,H,...",
        help="camera heights in metres, one lattice level each (default: the world's camera height)",
    )
    surv.add_argument("--condition", help="survey the world under this condition of its spec (lamps, daylight)")
    surv.set_defaults(func=_cmd_survey)

    traj = sub.add_parser("trajectory", help="render frames along a free path, facing the direction of travel")
    render_options(traj)
    traj.add_argument("--waypoints", help="'x,y;x,y;...' in metres")
    traj.add_argument("--route-file", help="a recorded route to render along: BoB's route .bin or a CSV x,y[,heading]")
    traj.add_argument("--name", default="centre", help="a trajectory named in the world spec (default: centre)")
    traj.add_argument("--speed", type=float, default=0.5, help="m/s")
    traj.add_argument("--fps", type=float, default=30.0, help="frames per second")
    traj.add_argument(
        "--corner-radius",
        type=float,
        default=CORNER_RADIUS_M,
        help=f"metres on which the cart rounds each corner (default {CORNER_RADIUS_M:g}; 0: sharp corners)",
    )
    traj.add_argument("--wobble", type=float, default=0.0, help="heading wobble amplitude in degrees")
    traj.add_argument("--both-directions", action="store_true", help="also run back from the end")
    traj.add_argument("--condition", help="render the world under this condition of its spec (lamps, daylight)")
    traj.set_defaults(func=_cmd_trajectory)

    def survey_file_options(land):
        land.add_argument("action", choices=("info", "stats", "export-bob", "import-bob"))
        land.add_argument("source", help="survey file (info, stats, export-bob) or BoB folder (import-bob)")
        land.add_argument("--verify", action="store_true", help="info: read every panorama, to find a corrupt file")
        land.add_argument("target", nargs="?", help="BoB folder (export-bob) or survey file (import-bob)")
        land.add_argument("--json", help="stats: write the statistics here (and the spectra PNG beside it)")
        land.add_argument("--png", help="stats: the spectra PNG (default: beside --json)")
        land.add_argument("--sample", type=int, default=200, help="stats: panoramas to use, spread through the file")
        land.add_argument("--resolution", type=int, default=80, help="stats: sensor N for the view statistics")
        land.add_argument("--levels", type=int, default=10, help="stats: gray levels of the views")
        land.add_argument("--geometry", choices=("polar", "cylindrical"), default="polar", help="stats: view geometry")
        land.add_argument(
            "--lens", choices=tuple(LENSES), default="bloggie", help="stats: the sensor's lens (scenefam.LENSES)"
        )
        land.add_argument("--histeq", choices=("matlab", "masked"), default="matlab", help="stats: equalisation")

    help_text = "inspect a survey file, its image statistics; export or import BoB image databases"
    survey_file = sub.add_parser("survey-file", help=help_text)
    survey_file_options(survey_file)
    survey_file.set_defaults(func=_cmd_survey_file)
    old = sub.add_parser("landscape", help="deprecated: the old name of survey-file")
    survey_file_options(old)
    old.set_defaults(func=_cmd_landscape)
