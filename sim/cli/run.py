"""Commands that run the agent live: ``run`` (learn a route by driving it, then recapitulate) and ``gui``."""

from __future__ import annotations

import argparse
import json
import logging

import numpy as np

from sim.cli.common import (
    _at_heights,
    _camera,
    _inside,
    _model_args,
    _parse_nodes,
    _parse_points,
    _spec_file,
    _tracker,
    _world_under,
)
from sim.outputs import guard_output
from sim.render.gl import GL_PLATFORMS


def _route(args, world):
    """The route of ``--route``, ``--route-nodes`` or ``--route-file`` (exactly one)."""
    given = [
        f
        for f, v in (("--route", args.route), ("--route-nodes", args.route_nodes), ("--route-file", args.route_file))
        if v
    ]
    if len(given) != 1:
        raise ValueError(
            "give the route one way: --route 'x,y;...' (metres), --route-nodes 'transect,point;...' or "
            f"--route-file FILE (BoB's .bin or a CSV); got {', '.join(given) or 'none'}"
        )
    if args.route_file is not None:
        from sim.io.routes import read_route

        waypoints = read_route(args.route_file)
        _inside(world, waypoints.xy, "--route-file")
        return waypoints
    if args.route is not None:
        waypoints = _parse_points(args.route, "--route")
        _inside(world, waypoints, "--route")
        return waypoints
    from sim.render.survey import node_waypoints

    nodes = _parse_nodes(args.route_nodes, "--route-nodes")
    if len(nodes) < 2:
        raise ValueError(f"--route-nodes {args.route_nodes!r} must give at least two 'transect,point' nodes")
    return node_waypoints(world, nodes, flag="--route-nodes")


def _start(args, waypoints, run_config) -> tuple[float, float, float]:
    """``--start`` as (x, y, heading); without a heading, facing along the route's first leg.
    With ``--protocol`` and no ``--start``: the protocol's, the route's first snapshot place
    facing its learned heading (BoB's ``resetAntPosition``)."""
    if args.start is None:
        if run_config.protocol is None:
            raise ValueError("--start is required (without --protocol): 'x,y' or 'x,y,heading'")
        if not hasattr(waypoints, "poses"):
            raise ValueError("--protocol without --start starts at a recorded route's first place: give --route-file")
        xy, headings = waypoints.poses(every_points=run_config.learn_every_points, headings=run_config.route_headings)
        return (float(xy[0, 0]), float(xy[0, 1]), float(headings[0]))
    try:
        start = tuple(float(v) for v in args.start.split(","))
    except ValueError:
        start = ()
    if len(start) not in (2, 3) or not all(np.isfinite(start)):
        raise ValueError(f"--start {args.start!r} must be 'x,y' or 'x,y,heading' (metres, compass degrees)")
    if len(start) == 2:
        (xa, ya), (xb, yb) = _first_leg(waypoints)
        start = (*start, float(np.degrees(np.arctan2(xb - xa, yb - ya)) % 360.0))
    return start


def _worlds(args):
    """The world the route is learned in and the one the agent runs in (None: the same), at
    their camera heights."""
    import worlds

    if args.perturb is not None and args.perturb < 0:
        raise ValueError(f"--perturb {args.perturb} must be a seed >= 0")
    if args.run_world and args.perturb is not None:
        raise ValueError("give --run-world or --perturb, not both")
    if args.condition and args.perturb is not None:
        raise ValueError("give --condition or --perturb, not both")
    world = worlds.load_world(args.world)
    run_world = worlds.load_world(args.run_world) if args.run_world else None
    if args.perturb is not None:
        from sim.experiments import months_later

        run_world = months_later(world, seed=args.perturb)
    if args.condition:
        run_world = _world_under(args, args.run_world) if args.run_world else _world_under(args)
    return _at_heights(world, run_world, args.train_height, args.camera_height)


# The flags a --protocol sets (by their argparse dest): given with a value other than the
# parser's default, they are refused, so that a run never names a protocol it does not follow.
PROTOCOL_SETS = (
    "resolution",
    "levels",
    "interval",
    "rotation",
    "step",
    "learn_every",
    "route_headings",
    "max_steps",
    "navigator",
    "scan",
    "reset_beyond",
    "filter",
    "filter_sigma",
    "invert",
    "face",
    "width",
    "height",
    "elevation",
)


def _protocol(args):
    """The run's protocol (``sim.protocols``) and its camera, its flags checked; (None, None) without one."""
    if args.protocol is None:
        return None, None
    from sim.protocols import protocol

    preset = protocol(args.protocol)
    clashes = [
        f"--{dest.replace('_', '-')}"
        for dest in PROTOCOL_SETS
        if getattr(args, dest) != args.run_parser.get_default(dest)
    ]
    if clashes:
        raise ValueError(
            f"--protocol {preset.name} sets {', '.join(clashes)} itself (sim.protocols); leave them out, or run "
            "without --protocol"
        )
    return preset, preset.panorama_camera()


def _run_config(args, preset=None):
    """The run's settings: the flags', or ``preset``'s (a ``sim.protocols.Protocol``) with the
    model, threshold, views and policies of the flags."""
    import dataclasses

    import scenefam
    from sim.agents.live_run import RunConfig

    if preset is not None:
        base = preset.run_config()
        try:
            return dataclasses.replace(base, tracker=_tracker_of_protocol(args, base.tracker))
        except ValueError as exc:
            raise ValueError(f"--protocol {preset.name}: {exc}") from None

    sensor = scenefam.SensorConfig(
        resolution=args.resolution,
        levels=args.levels,
        rotation_mode=args.rotation,
        filter=args.filter,
        filter_sigma=args.filter_sigma,
        invert=args.invert,
    )
    try:
        return RunConfig(
            tracker=_tracker(args, sensor),
            step_m=args.step,
            learn_every_m=args.learn_every,
            corner_radius_m=args.corner_radius,
            route_headings=args.route_headings,
        )
    except ValueError as exc:
        flag = {"step_m": "--step", "learn_every_m": "--learn-every", "corner_radius_m": "--corner-radius"}
        raise ValueError(f"{flag[str(exc).split('=')[0]]}: {exc}") from None


def _tracker_of_protocol(args, tracker):
    """The protocol's tracker with the model, the threshold, views and policies of the flags
    (the settings a protocol leaves to the user)."""
    import dataclasses

    mine = _tracker(args, tracker.sensor)
    return dataclasses.replace(
        tracker,
        model=mine.model,
        divisor=mine.divisor,
        views=mine.views,
        heading_policy=mine.heading_policy,
        edge_policy=mine.edge_policy,
        learning_walk=mine.learning_walk,
    )


def _cmd_run(args) -> int:
    from sim.agents.live_run import run_live
    from sim.agents.run_files import write_run

    world, run_world = _worlds(args)
    waypoints = _route(args, world)
    preset, protocol_camera = _protocol(args)  # a flag its protocol sets is refused before anything else
    run_config = _run_config(args, preset)
    start = _start(args, waypoints, run_config)
    specs = [
        ("world spec", _spec_file(args.world)),
        ("--run-world spec", _spec_file(args.run_world) if args.run_world else None),
        ("--route-file", args.route_file),
    ]
    loaded = [w for w in (world, run_world) if w is not None]
    guard_output("-o", args.output, folder=True, inputs=specs, writes=("run.json", "run_map.png"), worlds=loaded)
    guard_output("--video", args.video, folder=False, inputs=specs, worlds=loaded)
    result, record = run_live(
        world,
        waypoints,
        start=start,
        run_config=run_config,
        run_world=run_world,
        camera=protocol_camera or _camera(args),
        gl=args.gl,
        video=args.video,
        video_max_frames=args.video_max_frames,
    )
    write_run(args.output, result, record, world=world, run_world=run_world)
    print(
        json.dumps({**result.summary(), "steps_per_second": record["steps_per_second"], "seconds": record["seconds"]})
    )
    print(f"wrote {args.output}/run.json and run_map.png" + (f", and {args.video}" if args.video else ""))
    return 0


def _first_leg(route):
    """The first two distinct places of waypoints or a recorded route."""
    xy = np.asarray(getattr(route, "xy", route), float)
    moved = np.flatnonzero(np.hypot(*(xy - xy[0]).T) > 0)
    return xy[0], xy[moved[0]]


def _cmd_gui(args) -> int:
    from sim.gui import find_survey_files, serve

    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port {args.port} must be from 1 to 65535")
    from sim.io.survey_file import open_survey_file, survey_heights

    paths = args.survey_files or find_survey_files()
    for path in args.survey_files or ():  # each is opened and checked before the page offers it
        with open_survey_file(path, height=(survey_heights(path) or (None,))[0]) as land:
            if land.kind != "survey":
                raise ValueError(f"{path} is a {land.kind} file; the GUI maps a survey (scenefam survey writes one)")
            land.lattice()
    if args.host != "127.0.0.1":
        logging.getLogger(__name__).warning("serving on %s: other machines can reach this page", args.host)
    print(f"scenefam gui: http://{args.host}:{args.port}/ offering " + ", ".join(str(p) for p in paths))
    serve(paths, port=args.port, address=args.host, show=args.show)
    return 0


def add_parsers(sub) -> None:
    """This group's commands, on the ``scenefam`` parser's subparsers."""
    from scenefam.tracking import EDGE_POLICIES, HEADING_POLICIES
    from sim.io.routes import HEADING_SOURCES
    from sim.paths import CORNER_RADIUS_M
    from sim.plots.video import MAX_FRAMES
    from sim.protocols import PROTOCOLS

    run = sub.add_parser(
        "run",
        help="learn a route by driving it through a world, then run the agent there live at continuous poses",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    run.add_argument("world", help="the world the route is learned in: a built-in name or a .toml spec")
    run.add_argument("--route", help="waypoints 'x,y;x,y;...' in metres, driven with rounded corners")
    run.add_argument(
        "--route-nodes",
        metavar="T,P;...",
        help="or the waypoints as lattice nodes 'transect,point;...' of the world's survey",
    )
    run.add_argument(
        "--route-file",
        help="a recorded route, learned as it was walked: BoB's route .bin (cm, degrees) or a CSV x,y[,heading] "
        "(metres, compass degrees)",
    )
    run.add_argument(
        "--route-headings",
        choices=HEADING_SOURCES,
        default="travel",
        help="a --route-file's learned views face the direction of travel, the route's own headings, or the "
        "next place rounded to 2 degrees (bob: BoB's RouteArdin)",
    )
    run.add_argument(
        "--start",
        help="'x,y' or 'x,y,heading' (default heading: along the first leg); with --protocol it may be left "
        "out: the route's first place, facing its learned heading",
    )
    run.add_argument(
        "--protocol",
        choices=tuple(PROTOCOLS),
        help="follow the route as a field's protocol does (sim.protocols): its view, scan, steps, snapshots, "
        "resets, goal and budget; the flags it sets may not be given",
    )
    run.add_argument("--run-world", help="run in this world instead (a rearranged copy, given as a spec)")
    run.add_argument(
        "--condition", help="run under this condition of the world's spec (lamps off, dimmed, daylight at an hour)"
    )
    run.add_argument("--camera-height", type=float, default=None, help="the run's camera height in metres")
    run.add_argument(
        "--train-height", type=float, default=None, help="the camera height the route is learned at, in metres"
    )
    run.add_argument(
        "--perturb",
        type=int,
        metavar="SEED",
        help="run in a perturbed copy of the world: 4 objects moved up to 0.3 m, lights changed",
    )
    run.add_argument("-o", "--output", required=True, help="output folder (run.json, run_map.png)")
    run.add_argument("--resolution", type=int, default=40, help="sensor N")
    run.add_argument("--levels", type=int, default=10, help="gray levels")
    run.add_argument("--interval", type=float, default=1.0, help="rotation interval in degrees (divides 360)")
    run.add_argument("--threshold", type=float, default=4.0, help="threshold divisor (>= 2)")
    run.add_argument("--views", type=int, default=5, choices=range(1, 6), metavar="{1..5}", help="considered views")
    run.add_argument(
        "--rotation",
        choices=("sensor", "paper"),
        default="sensor",
        help="how the search turns a considered view: the camera turns (sensor, the default: the panorama is "
        "turned, then imaged) or the pixelated view is rotated as the paper's MATLAB did (paper)",
    )
    run.add_argument("--step", type=float, default=0.127, help="step length in metres")
    run.add_argument("--learn-every", type=float, default=0.127, help="metres between training views")
    run.add_argument("--corner-radius", type=float, default=CORNER_RADIUS_M, help="the cart's corner radius (m)")
    run.add_argument("--max-steps", type=int, default=300, help="steps before a run counts as exhausted")
    run.add_argument("--heading-policy", choices=HEADING_POLICIES, default="best_bearing", help="see scenefam track")
    run.add_argument("--edge-policy", choices=EDGE_POLICIES, default="stop", help="see scenefam track")
    _model_args(run)
    run.add_argument(
        "--video",
        help="also write the run as an MP4: plan, familiarity monitor with the threshold, "
        "current and best-matching views",
    )
    run.add_argument("--video-max-frames", type=int, default=MAX_FRAMES, help="frames of the video at most")
    run.add_argument("--gl", default="auto", choices=("auto", *GL_PLATFORMS), help="GL platform: osmesa, egl or auto")
    run.add_argument("--face", type=int, default=128, help="cube face size in pixels")
    run.add_argument("--width", type=int, default=512, help="panorama width")
    run.add_argument("--height", type=int, default=128, help="panorama height")
    run.add_argument("--elevation", default="-45,45", help="the camera's elevation band 'low,high' in degrees")
    run.set_defaults(func=_cmd_run, run_parser=run)
    gui = sub.add_parser(
        "gui",
        help="the paper's tracking GUI in a browser: place a route, set the sensor, watch the agent",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    gui.add_argument(
        "survey_files",
        metavar="SURVEY_FILE",
        nargs="*",
        help="survey files to offer (default: those found under runs/, e.g. runs/reproduce/cache/lab_corridor.h5)",
    )
    gui.add_argument("--port", type=int, default=5006, help="port to serve on")
    gui.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to serve on; anything but 127.0.0.1 lets other machines reach the page",
    )
    gui.add_argument("--show", action="store_true", help="open the page in a browser")
    gui.set_defaults(func=_cmd_gui)
