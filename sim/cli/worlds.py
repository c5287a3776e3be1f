"""Commands about worlds and the machine: ``demo``, ``worlds``, ``world``, ``kernels`` (and ``backends``,
its old name, kept one release)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from sim.cli.common import (
    _spec_file,
)
from sim.outputs import guard_output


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


def _cmd_kernels(args) -> int:
    import scenefam
    from scenefam.kernels import KERNELS, available_kernels

    usable = available_kernels()
    for name in KERNELS:
        print(f"{name:8s} {'available' if name in usable else 'unavailable'}")
    print(f"auto -> {scenefam.resolve_kernel('auto')}")
    return 0


def _cmd_backends(args) -> int:
    print("scenefam: 'scenefam backends' is deprecated; use 'scenefam kernels'", file=sys.stderr)
    return _cmd_kernels(args)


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
        from worlds.model import mesh_soups

        lines = []  # every mesh read before "ok": a mesh that cannot be read fails the check
        for mesh, soups in mesh_soups(world):
            tris = np.concatenate([s.triangles for s in soups]).reshape(-1, 3)
            lo, hi = tris.min(0), tris.max(0)
            lines.append(
                f"  mesh {mesh.name}: {len(tris) // 3:,} triangles from {mesh.path}, x {lo[0]:.2f}..{hi[0]:.2f}, "
                f"y {lo[1]:.2f}..{hi[1]:.2f}, z {lo[2]:.2f}..{hi[2]:.2f} m, sha256 {mesh.sha256[:12]}"
            )
        print(f"{args.name}: ok ({len(worlds.world_parts(world))} parts, spec hash {world.spec_hash()[:12]})")
        for line in lines:
            print(line)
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
            from worlds.specload import BUILTIN_DIR, explain_extends

            path = BUILTIN_DIR / f"{args.name}.toml" if args.name in worlds.builtin_names() else Path(args.name)
            changes = explain_extends(path)
            print("\n".join(changes) if changes else f"{args.name} extends no other spec")
        return 0
    if args.output is None:
        raise ValueError("world show needs -o/--output PNG")
    guard_output("-o", args.output, folder=False, inputs=[("world spec", _spec_file(args.name))], worlds=[world])
    from sim.plots.maps import save_world_plan

    save_world_plan(world, args.output)
    print(f"wrote {args.output}")
    return 0


def add_parsers(sub) -> None:
    """This group's commands, on the ``scenefam`` parser's subparsers."""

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

    kernels = sub.add_parser("kernels", help="list the SAD kernels this machine runs and the automatic choice")
    kernels.set_defaults(func=_cmd_kernels)
    old = sub.add_parser("backends", help="deprecated: the old name of kernels")
    old.set_defaults(func=_cmd_backends)
