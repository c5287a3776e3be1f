"""The ``scenefam`` command line."""

from __future__ import annotations

import argparse
import json
import logging
import sys


def _cmd_demo(args) -> int:
    from sim.demo import run_demo

    results = run_demo(args.output, transects=args.transects, points=args.points, resolution=args.resolution,
                       levels=args.levels, geometry=args.geometry, interval_deg=args.interval)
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
        w = worlds.load_world(name, check=False)
        nodes = sum((g.transects[1] - g.transects[0] + 1) * (g.points[1] - g.points[0] + 1)
                    for g in w.survey.regions) if w.survey else 0
        print(f"{name:14s} {nodes:5d} nodes  {w.description}")
    return 0


def _cmd_world(args) -> int:
    import worlds

    world = worlds.load_world(args.name)  # checks it
    if args.action == "check":
        print(f"{args.name}: ok ({len(worlds.world_parts(world))} parts, spec hash {world.spec_hash()[:12]})")
        return 0
    if args.output is None:
        raise ValueError("world show needs -o/--output PNG")
    from worlds.plan import draw_plan

    draw_plan(world, args.output)
    print(f"wrote {args.output}")
    return 0


def _camera(args):
    from sim.camera import PanoramaCamera

    lo, hi = (float(v) for v in args.elevation.split(","))
    return PanoramaCamera(face_size=args.face, width=args.width, height=args.height, elevation_deg=(lo, hi))


def _cmd_survey(args) -> int:
    import worlds
    from sim.survey import survey

    world = worlds.load_world(args.world)
    regions = args.regions.split(",") if args.regions else None
    path = survey(world, args.output, regions=regions, camera=_camera(args), gl=args.gl, backend=args.renderer,
                  workers=args.workers)
    print(f"wrote {path}")
    return 0


def _parse_points(text: str):
    try:
        pts = [tuple(float(v) for v in p.split(",")) for p in text.split(";") if p.strip()]
    except ValueError:
        raise ValueError(f"--waypoints {text!r} must be 'x,y;x,y;...' in metres") from None
    if len(pts) < 2 or any(len(p) != 2 for p in pts):
        raise ValueError(f"--waypoints {text!r} must give at least two 'x,y' points")
    return pts


def _cmd_trajectory(args) -> int:
    import worlds
    from sim.survey import render_trajectory

    world = worlds.load_world(args.world)
    if args.waypoints:
        waypoints = _parse_points(args.waypoints)
    else:
        named = {t.name: t for t in world.trajectories}
        if args.name not in named:
            raise ValueError(f"--name {args.name!r} is not a trajectory of {world.name} "
                             f"(it has: {', '.join(named) or 'none'}); or give --waypoints")
        waypoints = named[args.name].waypoints
    path = render_trajectory(world, waypoints, args.output, speed=args.speed, fps=args.fps, wobble_deg=args.wobble,
                             both_directions=args.both_directions, camera=_camera(args), gl=args.gl,
                             backend=args.renderer, workers=args.workers)
    print(f"wrote {path}")
    return 0


def _cmd_landscape(args) -> int:
    from sim.bob import export_bob, import_bob
    from sim.landscape import open_landscape

    if args.action == "import-bob":
        print(f"wrote {import_bob(args.source, args.target)}")
        return 0
    with open_landscape(args.source) as land:
        if args.action == "info":
            meta = land.metadata
            print(f"{land.path}: {land.kind}, {len(land)} panoramas {land.panoramas.shape[1:]} of world "
                  f"{meta.get('world_name')!r} (spec {str(meta.get('world_hash'))[:12]}), renderer "
                  f"{meta.get('renderer')}/{meta.get('gl')}, camera {meta.get('camera')}")
        else:
            if args.target is None:
                raise ValueError("export-bob needs a target folder")
            print(f"wrote {export_bob(land, args.target)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="scenefam", description="Navigation by scene familiarity testbed")
    parser.add_argument("-v", "--verbose", action="store_true", help="log what is chosen automatically")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="core demonstration on a synthetic ray-cast room of the laboratory's size (no renderer)")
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
    world.set_defaults(func=_cmd_world)

    def render_options(p):
        p.add_argument("world", help="a built-in world name or a .toml spec file")
        p.add_argument("-o", "--output", required=True, help="landscape file to write (HDF5)")
        p.add_argument("--workers", type=int, default=None, help="worker processes (default: the cores)")
        p.add_argument("--gl", default="auto", help="GL backend: osmesa, egl or auto")
        p.add_argument("--renderer", default="mujoco", help="mujoco or pyrender")
        p.add_argument("--face", type=int, default=128, help="cube face size in pixels")
        p.add_argument("--width", type=int, default=512, help="panorama width (azimuth samples)")
        p.add_argument("--height", type=int, default=128, help="panorama height (elevation samples)")
        p.add_argument("--elevation", default="-45,45", help="elevation band 'low,high' in degrees")

    surv = sub.add_parser("survey", help="render every survey node of a world (heading north); resumable")
    render_options(surv)
    surv.add_argument("--regions", help="comma-separated survey regions (default: all)")
    surv.set_defaults(func=_cmd_survey)

    traj = sub.add_parser("trajectory", help="render frames along a free path, facing the direction of travel")
    render_options(traj)
    traj.add_argument("--waypoints", help="'x,y;x,y;...' in metres")
    traj.add_argument("--name", default="centre", help="a trajectory named in the world spec (default: centre)")
    traj.add_argument("--speed", type=float, default=0.5, help="m/s")
    traj.add_argument("--fps", type=float, default=30.0, help="frames per second")
    traj.add_argument("--wobble", type=float, default=0.0, help="heading wobble amplitude in degrees")
    traj.add_argument("--both-directions", action="store_true", help="also run back from the end")
    traj.set_defaults(func=_cmd_trajectory)

    land = sub.add_parser("landscape", help="inspect a landscape file; export or import BoB image databases")
    land.add_argument("action", choices=("info", "export-bob", "import-bob"))
    land.add_argument("source", help="landscape file (info, export-bob) or BoB folder (import-bob)")
    land.add_argument("target", nargs="?", help="BoB folder (export-bob) or landscape file (import-bob)")
    land.set_defaults(func=_cmd_landscape)

    backends = sub.add_parser("backends", help="list the SAD kernel backends and the automatic choice")
    backends.set_defaults(func=_cmd_backends)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s")
    try:
        return args.func(args)
    except (ValueError, TypeError, RuntimeError) as exc:
        print(f"scenefam: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
