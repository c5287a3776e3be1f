"""Helpers the command groups share: world and camera arguments, points and nodes, the
familiarity model's options and the tracker's settings."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def _spec_file(name: str):
    """The world argument's file, when it names one (not a built-in)."""
    return name if Path(name).is_file() else None


def _camera(args):
    from sim.render.camera import PanoramaCamera

    try:
        lo, hi = (float(v) for v in args.elevation.split(","))
    except ValueError:
        raise ValueError(f"--elevation {args.elevation!r} must be 'low,high' in degrees, e.g. -45,45") from None
    try:
        return PanoramaCamera(face_size=args.face, width=args.width, height=args.height, elevation_deg=(lo, hi))
    except ValueError as exc:  # said with the flag
        flag = {"face_size": "--face", "width": "--width", "height": "--height"}.get(str(exc).split("=")[0])
        raise ValueError(f"{flag}: {exc}" if flag else str(exc)) from None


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
        "--invert",
        action="store_true",
        help="invert the image before the lens (Ardin et al. 2016's processing: dark parts of the scene bright)",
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
        "--scan",
        type=float,
        default=360.0,
        metavar="DEGREES",
        help="how much of the circle the scanning navigator turns through, centred on its heading "
        "(Ardin et al. 2016: 120; less than 360 needs the camera turning, --rotation sensor)",
    )
    parser.add_argument(
        "--reset-beyond",
        type=float,
        metavar="METRES",
        help="put the agent back on the route, and count it, when a step ends farther than this from it "
        "(the field's rule: Ardin et al. 2016 reset at 0.2 m, Kagioulis et al. 2021 at 0.3 m); default: never",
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
    flags = {
        "interval_deg": "--interval",
        "divisor": "--threshold",
        "views": "--views",
        "max_steps": "--max-steps",
        "reset_m": "--reset-beyond",
        "scan_deg": "--scan",
    }
    settings = {
        "interval_deg": args.interval,
        "divisor": args.threshold,
        "views": args.views,
        "max_steps": args.max_steps,
        "heading_policy": args.heading_policy,
        "edge_policy": args.edge_policy,
        "threshold_reference": getattr(args, "threshold_reference", "mean_sad"),  # run has no such flag
        "navigator": args.navigator,
        "reset_m": args.reset_beyond,
        "scan_deg": args.scan,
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


def _deprecated_alias(parser, old: str, new: str, dest: str) -> None:
    """``old`` kept one release as a hidden spelling of ``new``, saying so when it is used."""

    class Deprecated(argparse.Action):
        def __call__(self, parser, namespace, values, option_string=None):
            print(f"scenefam: {old} is deprecated; use {new}", file=sys.stderr)
            setattr(namespace, self.dest, values)

    parser.add_argument(old, dest=dest, action=Deprecated, help=argparse.SUPPRESS)
