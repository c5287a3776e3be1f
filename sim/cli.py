"""The ``scenefam`` command line."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

import numpy as np

from scenefam.errors import ScenefamError
from sim.outputs import guard_output
from sim.render import RENDERERS
from sim.render.gl import GL_BACKENDS


def _spec_file(name: str):
    """The world argument's file, when it names one (not a built-in)."""
    return name if Path(name).is_file() else None


def _cmd_demo(args) -> int:
    from sim.demo import run_demo

    guard_output("-o", args.output, folder=True)
    results = run_demo(
        args.output,
        transects=args.transects,
        points=args.points,
        resolution=args.resolution,
        levels=args.levels,
        geometry=args.geometry,
        interval_deg=args.interval,
    )
    print(json.dumps(results, indent=2))
    print(f"wrote {args.output}/: summary.txt results.json nodes.csv catchments.png quiver.png")
    return 0


def _cmd_backends(args) -> int:
    import scenefam
    from scenefam.backends import BACKENDS, available_backends

    usable = available_backends()
    for name in BACKENDS:
        print(f"{name:8s} {'available' if name in usable else 'unavailable'}")
    print(f"auto -> {scenefam.resolve_backend('auto')}")
    return 0


def _cmd_worlds(args) -> int:
    import worlds

    for name in worlds.builtin_names():
        try:
            w = worlds.load_world(name, check=False)
        except worlds.WorldSpecError as exc:  # a world of third-party data not present here
            print(f"{name:14s}     - nodes  (cannot be read here: {exc})")
            continue
        nodes = (
            sum((g.transects[1] - g.transects[0] + 1) * (g.points[1] - g.points[0] + 1) for g in w.survey.regions)
            if w.survey
            else 0
        )
        print(f"{name:14s} {nodes:5d} nodes  {w.description}")
    return 0


def _cmd_world(args) -> int:
    import worlds

    world = worlds.load_world(args.name)  # checks it
    if args.action == "check":
        print(f"{args.name}: ok ({len(worlds.world_parts(world))} parts, spec hash {world.spec_hash()[:12]})")
        from worlds.model import mesh_soups

        for mesh, soups in mesh_soups(world):
            tris = np.concatenate([s.triangles for s in soups]).reshape(-1, 3)
            lo, hi = tris.min(0), tris.max(0)
            print(
                f"  mesh {mesh.name}: {len(tris) // 3:,} triangles from {mesh.path}, x {lo[0]:.2f}..{hi[0]:.2f}, "
                f"y {lo[1]:.2f}..{hi[1]:.2f}, z {lo[2]:.2f}..{hi[2]:.2f} m, sha256 {mesh.sha256[:12]}"
            )
        if world.survey is not None:  # the lattice a sweep author writes routes and starts on
            ox, oy = world.survey.origin
            for g in world.survey.regions:
                n = (g.transects[1] - g.transects[0] + 1) * (g.points[1] - g.points[0] + 1)
                print(
                    f"  region {g.name}: transects {g.transects[0]}-{g.transects[1]}, points {g.points[0]}-"
                    f"{g.points[1]} ({n} nodes), pitch {world.survey.pitch:g} m, transect 1 point 1 at "
                    f"({ox:g}, {oy:g}) m"
                )
        if args.explain:
            from worlds.spec import BUILTIN_DIR, explain_extends

            path = BUILTIN_DIR / f"{args.name}.toml" if args.name in worlds.builtin_names() else Path(args.name)
            changes = explain_extends(path)
            print("\n".join(changes) if changes else f"{args.name} extends no other spec")
        return 0
    if args.output is None:
        raise ValueError("world show needs -o/--output PNG")
    guard_output("-o", args.output, folder=False, inputs=[("world spec", _spec_file(args.name))])
    from sim.plots.maps import save_world_plan

    save_world_plan(world, args.output)
    print(f"wrote {args.output}")
    return 0


def _camera(args):
    from sim.render.camera import PanoramaCamera

    try:
        lo, hi = (float(v) for v in args.elevation.split(","))
    except ValueError:
        raise ValueError(
            f"--elevation {args.elevation!r} must be 'low,high' in degrees, e.g. -45,45 "
            "(give a negative value as --elevation=-30,30)"
        ) from None
    try:
        return PanoramaCamera(face_size=args.face, width=args.width, height=args.height, elevation_deg=(lo, hi))
    except ValueError as exc:  # said with the flag
        flag = {"face_size": "--face", "width": "--width", "height": "--height"}.get(str(exc).split("=")[0])
        raise ValueError(f"{flag}: {exc}" if flag else str(exc)) from None


def _cmd_survey(args) -> int:
    from sim.render.survey import survey

    guard_output("-o", args.output, folder=False, inputs=[("world spec", _spec_file(args.world))])
    world = _world_under(args)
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
        camera=_camera(args),
        gl=args.gl,
        renderer=args.renderer,
        workers=args.workers,
        restart=args.restart,
        force_workers=args.force_workers,
    )
    print(f"wrote {path}")
    return 0


def _world_under(args, name: str | None = None):
    """The world ``args.world`` (or ``name``), under ``args.condition`` where one is given."""
    import worlds
    from worlds.conditions import apply_condition

    world = worlds.load_world(name or args.world)
    condition = getattr(args, "condition", None)
    if condition:
        try:
            world = apply_condition(world, condition)
        except ValueError as exc:
            raise ValueError(f"--condition: {exc}") from None
    return world


def _parse_points(text: str, flag: str = "--waypoints"):
    try:
        pts = [tuple(float(v) for v in p.split(",")) for p in text.split(";") if p.strip()]
    except ValueError:
        raise ValueError(f"{flag} {text!r} must be 'x,y;x,y;...' in metres") from None
    if len(pts) < 2 or any(len(p) != 2 for p in pts):
        raise ValueError(f"{flag} {text!r} must give at least two 'x,y' points")
    if not np.isfinite(pts).all():
        raise ValueError(f"{flag} {text!r}: every coordinate must be a finite number of metres")
    return pts


def _inside(world, points, flag: str) -> None:
    """Refuse points outside every space of ``world``, naming them and the spaces."""
    from worlds.check import in_world

    outside = [list(p) for p in points if not in_world(world, *p)]
    if outside:
        spaces = ", ".join(
            f"{sp.name}: x {sp.min[0]:g}..{sp.max[0]:g}, y {sp.min[1]:g}..{sp.max[1]:g}" for sp in world.spaces
        )
        raise ValueError(f"{flag}: {outside} lie outside every space of {world.name} ({spaces})")


def _cmd_trajectory(args) -> int:
    from sim.render.survey import render_trajectory

    guard_output("-o", args.output, folder=False, inputs=[("world spec", _spec_file(args.world))])
    world = _world_under(args)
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
        camera=_camera(args),
        gl=args.gl,
        renderer=args.renderer,
        workers=args.workers,
        restart=args.restart,
        force_workers=args.force_workers,
    )
    print(f"wrote {path}")
    return 0


def _cmd_landscape(args) -> int:
    from sim.io.bob import export_bob, import_bob
    from sim.io.landscape_file import open_landscape

    if args.action == "import-bob":
        if args.target is None:
            raise ValueError("import-bob needs a target landscape file")
        source, target = Path(args.source), Path(args.target)
        if source.is_dir() and target.exists() and target.resolve().is_relative_to(source.resolve()):
            raise ValueError(
                f"target {args.target} is a file of the BoB database {args.source} itself; writing "
                "there would destroy it (choose another output)"
            )
        print(f"wrote {import_bob(args.source, args.target)}")
        return 0
    source = [("landscape", args.source)]
    guard_output("target", args.target, folder=args.action == "export-bob", inputs=source)
    png = Path(args.png) if args.png else (Path(args.json).with_suffix(".png") if args.json else None)
    guard_output("--json", args.json, folder=False, inputs=source, derived=[] if args.png else [png])
    guard_output("--png", args.png, folder=False, inputs=source)
    with open_landscape(args.source) as land:
        if args.action == "stats":
            import scenefam
            from sim.stats import format_stats, landscape_stats, write_stats

            config = scenefam.SensorConfig(
                resolution=args.resolution,
                levels=args.levels,
                geometry=args.geometry,
                lens=args.lens,
                histeq=args.histeq,
            )
            stats = landscape_stats(land, config=config, sample=args.sample)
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


def _cmd_experiment(args) -> int:
    from sim.experiments import experiment, run_experiment

    spec = experiment(args.name)
    # a study that renders its own scenes reads no survey
    guard_output("-o", args.output, folder=True, inputs=[("landscape", args.landscape)] if spec.regions != () else [])
    extra = {"cache": Path(args.cache_dir)} if spec.cache else {}
    if spec.renders:
        from sim.render import RenderOptions

        extra["render"] = RenderOptions(gl=args.gl, workers=args.workers)
    record = run_experiment(args.name, args.landscape, args.output, quick=args.quick, **extra)
    print((Path(args.output) / "summary.txt").read_text(), end="")
    print(f"wrote {args.output}/ (results.json, results.csv, maps) in {record['seconds']} s")
    return 0


def _cmd_reproduce(args) -> int:
    from sim.reproduce import reproduce

    guard_output("-o", args.output, folder=True, inputs=[("landscape", args.landscape)])
    only = [name.strip() for name in args.only.split(",") if name.strip()] if args.only else None
    from sim.render import RenderOptions

    reproduce(
        args.output,
        quick=args.quick,
        landscape=args.landscape,
        render=RenderOptions(gl=args.gl, workers=args.workers),
        only=only,
        jobs=args.jobs,
    )
    return 0


def _cmd_run(args) -> int:
    import scenefam
    import worlds
    from sim.agents.live_run import RunConfig, run_live, write_run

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
    world = worlds.load_world(args.world)
    if args.route_file is not None:
        from sim.io.routes import read_route

        waypoints = read_route(args.route_file)
        _inside(world, waypoints.xy, "--route-file")
    elif args.route is not None:
        waypoints = _parse_points(args.route, "--route")
        _inside(world, waypoints, "--route")
    else:
        if world.survey is None:
            raise ValueError(f"--route-nodes: {world.name} has no survey lattice to name nodes on; use --route")
        nodes = _parse_nodes(args.route_nodes, "--route-nodes")
        if len(nodes) < 2:
            raise ValueError(f"--route-nodes {args.route_nodes!r} must give at least two 'transect,point' nodes")
        from sim.render.survey import survey_lattice

        lattice = survey_lattice(world)
        for t, p in nodes:
            try:
                lattice.index(t, p)
            except ValueError as exc:
                raise ValueError(f"--route-nodes: {exc} of {world.name}'s survey") from None
        (ox, oy), pitch = world.survey.origin, world.survey.pitch
        waypoints = [(round(ox + (p - 1) * pitch, 6), round(oy + (t - 1) * pitch, 6)) for t, p in nodes]
    try:
        start = tuple(float(v) for v in args.start.split(","))
    except ValueError:
        start = ()
    if len(start) not in (2, 3) or not all(np.isfinite(start)):
        raise ValueError(f"--start {args.start!r} must be 'x,y' or 'x,y,heading' (metres, compass degrees)")
    if args.perturb is not None and args.perturb < 0:
        raise ValueError(f"--perturb {args.perturb} must be a seed >= 0")
    if args.run_world and args.perturb is not None:
        raise ValueError("give --run-world or --perturb, not both")
    if args.condition and args.perturb is not None:
        raise ValueError("give --condition or --perturb, not both")
    run_world = worlds.load_world(args.run_world) if args.run_world else None
    if args.perturb is not None:
        from sim.experiments import months_later

        run_world = months_later(world, seed=args.perturb)
    if args.condition:
        run_world = _world_under(args, args.run_world) if args.run_world else _world_under(args)
    world, run_world = _at_heights(world, run_world, args.train_height, args.camera_height)
    if len(start) == 2:  # face along the route's first leg
        (xa, ya), (xb, yb) = _first_leg(waypoints)
        start = (*start, float(np.degrees(np.arctan2(xb - xa, yb - ya)) % 360.0))
    sensor = scenefam.SensorConfig(
        resolution=args.resolution,
        levels=args.levels,
        rotation_mode=args.rotation,
        filter=args.filter,
        filter_sigma=args.filter_sigma,
    )
    tracker = _tracker(args, sensor)
    try:
        config = RunConfig(
            tracker=tracker,
            step_m=args.step,
            learn_every_m=args.learn_every,
            corner_radius_m=args.corner_radius,
            route_headings=args.route_headings,
        )
    except ValueError as exc:
        flag = {"step_m": "--step", "learn_every_m": "--learn-every", "corner_radius_m": "--corner-radius"}
        raise ValueError(f"{flag[str(exc).split('=')[0]]}: {exc}") from None
    specs = [
        ("world spec", _spec_file(args.world)),
        ("--run-world spec", _spec_file(args.run_world) if args.run_world else None),
        ("--route-file", args.route_file),
    ]
    guard_output("-o", args.output, folder=True, inputs=specs, writes=("run.json", "run_map.png"))
    guard_output("--video", args.video, folder=False, inputs=specs)
    result, record = run_live(
        world,
        waypoints,
        start=start,
        config=config,
        run_world=run_world,
        camera=_camera(args),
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


def _at_heights(world, run_world, train_height, camera_height):
    """The learning world at ``--train-height`` and the run world at ``--camera-height`` (None:
    each world's own camera height), each checked against the world's floor and ceilings."""
    from worlds.check import check_world

    for flag, value in (("--train-height", train_height), ("--camera-height", camera_height)):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise ValueError(f"{flag} {value} must be a camera height in metres above the floor")
    if train_height is not None:
        world = _raised(world, train_height, "--train-height")
    if camera_height is not None:
        run_world = _raised(run_world or world, camera_height, "--camera-height")
    if run_world is not None:
        check_world(run_world)
    return world, run_world


def _raised(world, height: float, flag: str):
    """``world`` with its camera at ``height`` metres; one above a ceiling is refused naming ``flag``."""
    for space in world.spaces:
        if not space.outdoor and height >= space.height:
            raise ValueError(f"{flag} {height} m is not below space {space.name!r}'s ceiling at {space.height} m")
    return world.replace(camera_height=float(height))


def _first_leg(route):
    """The first two distinct places of waypoints or a recorded route."""
    xy = np.asarray(getattr(route, "xy", route), float)
    moved = np.flatnonzero(np.hypot(*(xy - xy[0]).T) > 0)
    return xy[0], xy[moved[0]]


def _model_args(parser) -> None:
    """The familiarity model, the sensor's filter and the training's learning walk, as ``track``
    and ``run`` take them."""
    from scenefam.filters import FILTERS
    from scenefam.models import MODELS

    parser.add_argument(
        "--filter",
        choices=FILTERS,
        default="none",
        help="filter the camera image before equalisation (scenefam.filters): none (the paper's), local mean "
        "removal, difference of Gaussians, local contrast normalisation, CLAHE or gradient magnitude",
    )
    parser.add_argument(
        "--filter-sigma", type=float, default=8.0, help="the filter's scale in pixels of the 400 px camera image"
    )
    parser.add_argument(
        "--model",
        choices=tuple(MODELS),
        default="perfect_memory",
        help="familiarity model: the paper's perfect memory, or another (docs: the models table)",
    )
    parser.add_argument(
        "--model-option",
        action="append",
        metavar="KEY=VALUE",
        default=[],
        help="an option of the model, e.g. window=21 or policy=adaptive for sequence_memory; repeatable",
    )
    parser.add_argument(
        "--navigator",
        choices=("paper", "scan"),
        default="paper",
        help="how the agent moves: the paper's (up to 5 views one step ahead, the first familiar one wins) or "
        "scan (the best heading over every turn at its own place, then a step along it)",
    )
    parser.add_argument(
        "--learning-walk",
        metavar="RADIUS[,VIEWS]",
        help="also learn a loop of VIEWS views (16) RADIUS metres round the route's end, facing it",
    )


def _tracker(args, sensor):
    """The one TrackerConfig of a command's flags (``track``'s and ``run``'s share their names);
    a bad value is named by its flag."""
    import scenefam
    from scenefam.models import make_model
    from scenefam.tracking import LearningWalk

    options = {}
    for item in args.model_option:
        key, eq, text = item.partition("=")
        if not eq or not key.strip():
            raise ValueError(f"--model-option {item!r} must be KEY=VALUE")
        options[key.strip()] = _option_value(text.strip())
    try:
        model = make_model(args.model, **options)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"--model {args.model} --model-option: {exc}") from None
    walk = None
    if args.learning_walk:
        parts = args.learning_walk.split(",")
        try:
            walk = LearningWalk(float(parts[0]), *(int(p) for p in parts[1:2]))
            if len(parts) > 2:
                raise ValueError("give RADIUS or RADIUS,VIEWS")
        except (TypeError, ValueError) as exc:
            raise ValueError(f"--learning-walk {args.learning_walk!r}: {exc}") from None
    flags = {"interval_deg": "--interval", "divisor": "--threshold", "views": "--views", "max_steps": "--max-steps"}
    settings = {
        "interval_deg": args.interval,
        "divisor": args.threshold,
        "views": args.views,
        "max_steps": args.max_steps,
        "heading_policy": args.heading_policy,
        "edge_policy": args.edge_policy,
        "threshold_reference": getattr(args, "threshold_reference", "mean_sad"),  # run has no such flag
        "navigator": args.navigator,
    }
    try:
        return scenefam.TrackerConfig(sensor=sensor, model=model, learning_walk=walk, **settings)
    except (TypeError, ValueError) as exc:  # said with the flag and the value as given
        text = str(exc)
        field = text.split("=", 1)[0]
        if field in flags and " " in text:
            text = f"{flags[field]} {settings[field]:g} {text.split(' ', 1)[1]}"
        raise ValueError(text) from None


def _option_value(text: str):
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _parse_nodes(text: str, what: str):
    try:
        nodes = [tuple(int(v) for v in p.split(",")) for p in text.split(";") if p.strip()]
    except ValueError:
        raise ValueError(f"{what} {text!r} must be 'transect,point;transect,point;...'") from None
    if any(len(n) != 2 for n in nodes):
        raise ValueError(f"{what} {text!r} must be 'transect,point' pairs")
    return nodes


MAX_STARTS_BYTES = 10_000_000  # a file of start nodes: a million lines is a mistake, not a study


def _read_starts(path: str) -> list[tuple[int, int]]:
    """'transect,point' per line of ``--starts FILE`` (blank lines and # comments skipped)."""
    from sim.io.inputs import regular_file

    try:
        lines = regular_file(path, "--starts", max_bytes=MAX_STARTS_BYTES).read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise ValueError(f"--starts {path}: cannot read it ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ValueError(f"--starts {path}: not UTF-8 text") from None
    text = ";".join(line.split("#", 1)[0].strip() for line in lines if line.split("#", 1)[0].strip())
    if not text:
        raise ValueError(f"--starts {path} holds no 'transect,point' lines")
    return _parse_nodes(text, f"--starts {path}")


def _regions_text(land) -> str:
    survey = land.metadata.get("world", {}).get("survey") or {}
    return "; ".join(
        f"{r['name']}: transects {r['transects'][0]}-{r['transects'][1]}, points {r['points'][0]}-{r['points'][1]}"
        for r in survey.get("regions", [])
    )


def _track_live(world_name, metadata, landscape, lattice, learned, route, config, interval, start_nodes, agent):
    """The same runs with every considered view rendered live in the surveyed world, one
    lattice step at a time; positions come back as node indices, as the table's runs do."""
    import worlds
    from scenefam.tracking import track
    from sim.agents.tracker import LiveSource
    from sim.render.camera import PanoramaCamera
    from sim.render.live import LiveWorld

    world = worlds.load_world(world_name)
    if world.spec_hash() != metadata.get("world_hash"):
        raise ValueError(
            f"--live {world_name}: spec hash {world.spec_hash()[:12]} is not the one {landscape} was "
            f"surveyed in ({str(metadata.get('world_hash'))[:12]}); give that world"
        )
    camera = PanoramaCamera(**{k: tuple(v) if isinstance(v, list) else v for k, v in metadata["camera"].items()})
    index = {(round(x, 6), round(y, 6)): k for k, (x, y) in enumerate(lattice.xy)}

    def on(p):
        return index[(round(p[0], 6), round(p[1], 6))]

    results = []
    with LiveWorld(world, camera=camera) as live:
        source = LiveSource(
            live, learned, lattice.xy[route.nodes], config=config, interval_deg=interval, lattice=lattice
        )
        for node in start_nodes:
            result = track(source, start=tuple(lattice.xy[node]), **agent)
            result.positions = [on(p) for p in result.positions]
            for step in result.steps:
                step.position = on(step.position)
                for c in step.considered:
                    c.position = on(c.position)
            results.append(result)
    return results


def _cmd_track(args) -> int:
    import scenefam
    from scenefam.tracking import route_from_waypoints, track
    from sim.agents.tracker import landscape_views, run_record, same_lattice, track_setup
    from sim.io.files import write_csv, write_json
    from sim.io.landscape_file import open_landscape
    from sim.plots.maps import run_xy, save_maps

    waypoints = _parse_nodes(args.route, "--route")
    starts = [s for text in args.start or () for s in _parse_nodes(text, "--start")]
    starts += _read_starts(args.starts) if args.starts else []
    if not starts:
        raise ValueError("give at least one start: --start TRANSECT,POINT (repeatable) or --starts FILE")
    if args.heading is not None and not np.isfinite(args.heading):
        raise ValueError(f"--heading {args.heading} must be a finite compass bearing in degrees")
    polar = scenefam.SensorConfig.polar_size
    if not 2 <= args.resolution <= polar:
        raise ValueError(f"--resolution {args.resolution} must be from 2 to {polar} (the polar image's side)")
    if args.video_max_frames < 1:
        raise ValueError(f"--video-max-frames {args.video_max_frames} must be at least 1")
    inputs = (("landscape", args.landscape), ("--memory landscape", args.memory), ("--starts file", args.starts))
    guard_output("--video", args.video, folder=False, inputs=inputs)
    guard_output("-o", args.output, folder=True, inputs=inputs, writes=("track.json", "runs.csv", "track_map.png"))
    config = scenefam.SensorConfig(
        resolution=args.resolution,
        levels=args.levels,
        geometry=args.geometry,
        filter=args.filter,
        filter_sigma=args.filter_sigma,
    )
    tracker = _tracker(args, config)
    with open_landscape(args.landscape, height=args.camera_height) as land:
        lattice = land.lattice()
        metadata = land.metadata
        try:
            route = route_from_waypoints(lattice, waypoints)
        except ValueError as exc:
            regions = _regions_text(land)
            raise ValueError(f"--route: {exc}" + (f". {args.landscape} covers {regions}" if regions else "")) from None
        start_nodes = [lattice.index(*start) for start in starts]
        trained_views = None
        if args.memory or args.train_height is not None:
            with open_landscape(args.memory or args.landscape, height=args.train_height) as trained:
                same_lattice(lattice, trained.lattice(), args.landscape, args.memory or args.landscape)
                trained_views = landscape_views(trained, config)
        setup = track_setup(land, route, tracker, memory_views=trained_views)
    views, memory, threshold, source = setup.views, setup.memory, setup.threshold, setup.source
    heading = float(route.bearings_deg[0]) if args.heading is None else args.heading
    agent = {"heading_deg": heading, "threshold": threshold, **tracker.agent()}
    if args.live:
        results = _track_live(
            args.live,
            metadata,
            args.landscape,
            lattice,
            setup.learned,
            route,
            config,
            args.interval,
            start_nodes,
            agent,
        )
    else:
        results = [track(source, start=node, **agent) for node in start_nodes]
    out = Path(args.output)

    runs = [run_record(lattice, start, result) for start, result in zip(starts, results)]
    record = {
        **(runs[0] if len(runs) == 1 else {}),
        "threshold_sad": threshold,
        "sensor": config.to_dict(),
        "interval_deg": args.interval,
        "divisor": args.threshold,
        "threshold_reference": args.threshold_reference,
        "heading_policy": args.heading_policy,
        "edge_policy": args.edge_policy,
        "views": args.views,
        "tracker": tracker.to_dict(),
        "memory_views": len(memory),
        "memory_bytes": setup.learned.nbytes,
        "route": waypoints,
        "landscape": str(args.landscape),
        "memory": str(args.memory or args.landscape),
        "camera_height_m": land.height,
        "train_height_m": trained.height if trained_views is not None else land.height,
        "runs": runs,
    }
    write_json(out / "track.json", record)
    write_csv(
        out / "runs.csv",
        ["start_transect", "start_point", "success", "T", "D_m", "steps", "end_distance_m", "failure_mode"],
        [
            (
                *r["start"],
                int(r["success"]),
                r["T"],
                round(r["D"], 3),
                r["steps"],
                round(r["end_distance_m"], 3),
                r["failure_mode"] or "",
            )
            for r in runs
        ],
    )
    drawn = [(*run_xy(lattice, result), result.success) for result in results]
    done = sum(r.success for r in results)
    title = (
        f"{'success' if results[0].success else results[0].failure_mode}: T = {results[0].T}, D = {results[0].D:.2f} m"
        if len(results) == 1
        else f"{done} of {len(results)} starts reach the end"
    )
    save_maps(
        out / "track_map.png",
        [
            {
                "lattice": lattice,
                "table": setup.match,
                "route_xy": lattice.xy[route.nodes],
                "runs": drawn,
                "title": title,
            }
        ],
        ncols=1,
        size=7,
    )
    if args.video:
        from sim.plots.video import write_run_video

        frames = write_run_video(
            args.video,
            lattice=lattice,
            views=views,
            memory=memory,
            route_xy=lattice.xy[route.nodes],
            table=setup.match,
            result=results[0],
            geometry=config.geometry,
            threshold=threshold,
            max_frames=args.video_max_frames,
        )
        print(f"wrote {args.video} ({frames} frames, the first start's run)")
    for start, result in zip(starts, results):
        print(json.dumps({"start": list(start), **result.summary()}))
    print(f"wrote {out}/track.json, runs.csv and track_map.png")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from scenefam.sensor import LENSES
    from scenefam.tracking import EDGE_POLICIES, HEADING_POLICIES, THRESHOLD_REFERENCES
    from sim.experiments import experiments
    from sim.paths import CORNER_RADIUS_M
    from sim.plots.video import MAX_FRAMES

    parser = argparse.ArgumentParser(prog="scenefam", description="Navigation by scene familiarity testbed")
    parser.add_argument("-v", "--verbose", action="store_true", help="log what is chosen automatically")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser(
        "demo", help="core demonstration on a synthetic ray-cast room of the laboratory's size (no renderer)"
    )
    demo.add_argument("-o", "--output", required=True, help="output folder")
    demo.add_argument("--transects", type=int, default=40)
    demo.add_argument("--points", type=int, default=45)
    demo.add_argument("--resolution", type=int, default=40, help="sensor N (views are N x N)")
    demo.add_argument("--levels", type=int, default=10, help="gray levels L")
    demo.add_argument("--geometry", choices=("polar", "cylindrical"), default="polar")
    demo.add_argument("--interval", type=float, default=2.0, help="rotation interval in degrees")
    demo.set_defaults(func=_cmd_demo)

    worlds_cmd = sub.add_parser("worlds", help="list the built-in worlds")
    worlds_cmd.set_defaults(func=_cmd_worlds)
    world = sub.add_parser("world", help="check a world, or draw its top-down plan")
    world.add_argument("action", choices=("show", "check"))
    world.add_argument("name", help="a built-in world name or a .toml spec file")
    world.add_argument("-o", "--output", help="PNG file for `show`")
    world.add_argument(
        "--explain",
        action="store_true",
        help="check: also list what the spec changes of the spec it extends (and so on down)",
    )
    world.set_defaults(func=_cmd_world)

    def render_options(p):
        p.add_argument("world", help="a built-in world name or a .toml spec file")
        p.add_argument("-o", "--output", required=True, help="landscape file to write (HDF5)")
        p.add_argument(
            "--workers",
            type=int,
            default=None,
            help="worker processes (default: the cores; more are capped at the cores unless --force-workers)",
        )
        p.add_argument("--force-workers", action="store_true", help="allow more workers than cores")
        p.add_argument("--gl", default="auto", choices=("auto", *GL_BACKENDS), help="GL backend: osmesa, egl or auto")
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

    land = sub.add_parser(
        "landscape", help="inspect a landscape file, its image statistics; export or import BoB image databases"
    )
    land.add_argument("action", choices=("info", "stats", "export-bob", "import-bob"))
    land.add_argument("source", help="landscape file (info, stats, export-bob) or BoB folder (import-bob)")
    land.add_argument("--verify", action="store_true", help="info: read every panorama, to find a corrupt file")
    land.add_argument("target", nargs="?", help="BoB folder (export-bob) or landscape file (import-bob)")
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
    land.set_defaults(func=_cmd_landscape)

    exp = sub.add_parser(
        "experiment",
        help="run one of the paper's experiments (or the clutter and scenes studies) on a lab_corridor survey",
    )
    exp.add_argument("name", choices=tuple(experiments()))
    exp.add_argument("-o", "--output", required=True, help="output folder")
    exp.add_argument(
        "--landscape",
        default="runs/lab_corridor.h5",
        help="lab_corridor survey file (scenefam survey lab_corridor -o FILE)",
    )
    exp.add_argument("--quick", action="store_true", help="reduced scale: fewer resolutions, starts and frames")
    exp.add_argument("--cache-dir", default="runs/cache", help="where rendered trajectories and surveys are kept")
    exp.add_argument(
        "--gl", default="auto", choices=("auto", *GL_BACKENDS), help="GL backend for what the experiment renders"
    )
    exp.add_argument("--workers", type=int, default=None, help="render worker processes (default: the cores)")
    exp.set_defaults(func=_cmd_experiment)

    rep = sub.add_parser("reproduce", help="every landscape and experiment of the paper, and report.html/report.md")
    rep.add_argument("-o", "--output", required=True, help="output folder (its cache/ is reused on the next run)")
    rep.add_argument("--quick", action="store_true", help="reduced scale: a first look in a few minutes")
    rep.add_argument("--landscape", help="use this lab_corridor survey instead of rendering one")
    rep.add_argument(
        "--only", help=f"comma-separated experiments to run and report (default: all of {', '.join(experiments())})"
    )
    rep.add_argument("--gl", default="auto", choices=("auto", *GL_BACKENDS), help="GL backend: osmesa, egl or auto")
    rep.add_argument("--workers", type=int, default=None, help="render worker processes (default: the cores)")
    rep.add_argument("--jobs", type=int, default=None, help="experiments run at once (default: the cores)")
    rep.set_defaults(func=_cmd_reproduce)

    trk = sub.add_parser(
        "track",
        help="run the tracking agent on a survey landscape from one or more starts",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    trk.add_argument("landscape", help="survey landscape file (the views the agent sees)")
    trk.add_argument("--route", required=True, help="training route: waypoints 'transect,point;transect,point;...'")
    trk.add_argument(
        "--start",
        action="append",
        metavar="T,P",
        help="a start node 'transect,point'; repeat for several starts (they share one per-node table)",
    )
    trk.add_argument("--starts", metavar="FILE", help="a file of start nodes, one 'transect,point' per line")
    trk.add_argument(
        "--memory",
        metavar="OTHER.h5",
        help="train on this landscape's route views instead (same lattice, node for node): the "
        "paper's 'months later', or a rearranged room",
    )
    trk.add_argument(
        "--heading", type=float, default=None, help="start heading in compass degrees (None: the route's first bearing)"
    )
    trk.add_argument("--resolution", type=int, default=40, help="sensor N (views are N x N)")
    trk.add_argument("--levels", type=int, default=10, help="gray levels of the views")
    trk.add_argument("--geometry", choices=("polar", "cylindrical"), default="polar", help="view geometry")
    trk.add_argument("--interval", type=float, default=1.0, help="rotation interval in degrees (divides 360)")
    trk.add_argument("--threshold", type=float, default=4.0, help="threshold divisor (>= 2; higher is stricter)")
    trk.add_argument(
        "--views",
        type=int,
        default=5,
        choices=range(1, 6),
        metavar="{1..5}",
        help="considered views: front, 45 right, 45 left, 90 right, 90 left; 3 for the Fig 10 variant",
    )
    trk.add_argument("--max-steps", type=int, default=500, help="steps before a run counts as exhausted")
    trk.add_argument(
        "--camera-height",
        type=float,
        default=None,
        help="the level of a survey at several heights the agent sees (metres; one of its heights)",
    )
    trk.add_argument(
        "--train-height",
        type=float,
        default=None,
        help="train on the route views of this level instead (of --memory's file, or the landscape's own)",
    )
    trk.add_argument(
        "--live",
        metavar="WORLD",
        help="render every considered view live in WORLD (the world the landscape was surveyed in, "
        "checked by its spec hash) instead of reading the per-node table; same runs, slower",
    )
    trk.add_argument(
        "--heading-policy",
        choices=HEADING_POLICIES,
        default="best_bearing",
        help="after a step, face the chosen view's best bearing (the paper's) or the step's direction",
    )
    trk.add_argument(
        "--edge-policy",
        choices=EDGE_POLICIES,
        default="stop",
        help="when no considered view leads anywhere: stop, turn round, or also consider views 4-5",
    )
    trk.add_argument(
        "--threshold-reference",
        choices=THRESHOLD_REFERENCES,
        default="mean_sad",
        help="what the divisor divides: mean SAD of surveyed against training views (the paper's), "
        "or the mean of the familiarity map",
    )
    _model_args(trk)
    trk.add_argument("-o", "--output", required=True, help="output folder")
    trk.add_argument(
        "--video",
        help="also write the (first start's) run as an MP4: map, familiarity monitor "
        "with the threshold, current and best-matching views",
    )
    trk.add_argument(
        "--video-max-frames", type=int, default=MAX_FRAMES, help="frames of the video at most (one per step)"
    )
    trk.set_defaults(func=_cmd_track)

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
        choices=("travel", "route"),
        default="travel",
        help="a --route-file's learned views face the direction of travel, or the route's own headings",
    )
    run.add_argument("--start", required=True, help="'x,y' or 'x,y,heading' (default heading: along the first leg)")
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
    run.add_argument("--gl", default="auto", choices=("auto", *GL_BACKENDS), help="GL backend: osmesa, egl or auto")
    run.add_argument("--face", type=int, default=128, help="cube face size in pixels")
    run.add_argument("--width", type=int, default=512, help="panorama width")
    run.add_argument("--height", type=int, default=128, help="panorama height")
    run.add_argument("--elevation", default="-45,45", help="the camera's elevation band 'low,high' in degrees")
    run.set_defaults(func=_cmd_run)

    swp = sub.add_parser(
        "sweep",
        help="a study over worlds, clutter, seeds, sensor and tracker settings, routes and "
        "starts, on Dask (a LocalCluster, or a scheduler); resumable",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    swp.add_argument("sweep", help="a built-in sweep name (clutter-study) or a sweep .toml spec file")
    swp.add_argument("-o", "--output", required=True, help="folder for landscapes, cells and the results table")
    swp.add_argument(
        "--scheduler",
        default=None,
        help="a Dask scheduler address (tcp://HOST:8786); 'serial' runs in this process without Dask; "
        "default: a LocalCluster with --workers processes",
    )
    swp.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: the cores)")
    swp.add_argument("--quick", action="store_true", help="the spec's [quick] settings")
    swp.add_argument(
        "--gl", default="auto", choices=("auto", *GL_BACKENDS), help="GL backend for the surveys: osmesa, egl or auto"
    )
    swp.set_defaults(func=_cmd_sweep)

    gui = sub.add_parser(
        "gui",
        help="the paper's tracking GUI in a browser: place a route, set the sensor, watch the agent",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    gui.add_argument(
        "landscapes",
        nargs="*",
        help="survey landscape files to offer (default: those found under "
        "runs/, e.g. runs/reproduce/cache/lab_corridor.h5)",
    )
    gui.add_argument("--port", type=int, default=5006, help="port to serve on")
    gui.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to serve on; anything but 127.0.0.1 lets other machines reach the page",
    )
    gui.add_argument("--show", action="store_true", help="open the page in a browser")
    gui.set_defaults(func=_cmd_gui)

    backends = sub.add_parser("backends", help="list the SAD kernel backends and the automatic choice")
    backends.set_defaults(func=_cmd_backends)
    for command in sub.choices.values():  # -v after the command too; SUPPRESS keeps a -v given before it
        command.add_argument(
            "-v", "--verbose", action="store_true", default=argparse.SUPPRESS, help="log what is chosen automatically"
        )
    return parser


def _cmd_sweep(args) -> int:
    from sim.sweep import run_sweep
    from sim.sweepspec import load_sweep

    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers {args.workers} must be at least 1")
    if args.workers is not None and args.scheduler is not None:
        raise ValueError("--workers sizes the LocalCluster; with --scheduler the workers are the scheduler's")
    sweep = load_sweep(args.sweep, quick=args.quick)
    from sim.sweep import OUTPUTS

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


def _cmd_gui(args) -> int:
    from sim.gui import find_landscapes, serve

    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port {args.port} must be from 1 to 65535")
    paths = args.landscapes or find_landscapes()
    if args.host != "127.0.0.1":
        logging.getLogger(__name__).warning("serving on %s: other machines can reach this page", args.host)
    print(f"scenefam gui: http://{args.host}:{args.port}/ offering " + ", ".join(str(p) for p in paths))
    serve(paths, port=args.port, address=args.host, show=args.show)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s")
    try:
        return args.func(args)
    except (ScenefamError, ValueError) as exc:  # a TypeError or RuntimeError is a bug: its traceback shows
        print(f"scenefam: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a path the user gave: missing, a folder, unwritable, a full disk
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"scenefam: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "scenefam: interrupted; finished survey chunks are kept in OUTPUT.partial/ and the same command "
            "resumes from them",
            file=sys.stderr,
        )
        return 130


if __name__ == "__main__":
    sys.exit(main())
