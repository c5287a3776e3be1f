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

    backends = sub.add_parser("backends", help="list the SAD kernel backends and the automatic choice")
    backends.set_defaults(func=_cmd_backends)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s")
    try:
        return args.func(args)
    except (ValueError, TypeError) as exc:
        print(f"scenefam: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
