"""The ``track`` command: the agent on a survey file, from one or more starts."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sim.cli.common import (
    _model_args,
    _parse_nodes,
    _tracker,
)
from sim.outputs import guard_output

MAX_STARTS_BYTES = 10_000_000  # a file of start nodes: a million lines is a mistake, not a study
MAX_STARTS = 20_000  # starts of one track: every node of a survey several times the lab's


def _read_starts(path: str) -> list[tuple[int, int]]:
    """'transect,point' per line of ``--starts FILE`` (blank lines and # comments skipped)."""
    from sim.io.inputs import regular_file

    try:
        lines = regular_file(path, "--starts", max_bytes=MAX_STARTS_BYTES).read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise ValueError(f"--starts {path}: cannot read it ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ValueError(f"--starts {path}: not UTF-8 text") from None
    entries = [line.split("#", 1)[0].strip() for line in lines if line.split("#", 1)[0].strip()]
    if not entries:
        raise ValueError(f"--starts {path} holds no 'transect,point' lines")
    if len(entries) > MAX_STARTS:
        raise ValueError(f"--starts {path} holds {len(entries):,} starts, above the limit {MAX_STARTS:,}")
    return _parse_nodes(";".join(entries), f"--starts {path}")


def _cmd_track(args) -> int:
    import scenefam
    from sim.agents.track_job import TrackJob, run_track, write_track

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
    inputs = (("survey file", args.survey_file), ("--memory", args.memory), ("--starts file", args.starts))
    guard_output("--video", args.video, folder=False, inputs=inputs)
    guard_output("-o", args.output, folder=True, inputs=inputs, writes=("track.json", "runs.csv", "track_map.png"))
    sensor = scenefam.SensorConfig(
        resolution=args.resolution,
        levels=args.levels,
        geometry=args.geometry,
        filter=args.filter,
        filter_sigma=args.filter_sigma,
        invert=args.invert,
    )
    job = TrackJob(
        survey_file=Path(args.survey_file),
        route=tuple(waypoints),
        starts=tuple(starts),
        tracker=_tracker(args, sensor),
        heading_deg=args.heading,
        memory_file=Path(args.memory) if args.memory else None,
        camera_height=args.camera_height,
        train_height=args.train_height,
        live_world=args.live,
    )
    outcome = run_track(job)
    frames = write_track(outcome, args.output, video=args.video, video_max_frames=args.video_max_frames)
    if frames is not None:
        print(f"wrote {args.video} ({frames} frames, the first start's run)")
    for start, result in zip(starts, outcome.results):
        print(json.dumps({"start": list(start), **result.summary()}))
    print(f"wrote {args.output}/track.json, runs.csv and track_map.png")
    return 0


def add_parsers(sub) -> None:
    """This group's commands, on the ``scenefam`` parser's subparsers."""
    from scenefam.tracking import EDGE_POLICIES, HEADING_POLICIES, THRESHOLD_REFERENCES
    from sim.plots.video import MAX_FRAMES

    trk = sub.add_parser(
        "track",
        help="run the tracking agent on a survey file from one or more starts",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    trk.add_argument("survey_file", metavar="SURVEY_FILE", help="survey file (the views the agent sees)")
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
        help="train on this survey file's route views instead (same lattice, node for node): the "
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
        help="train on the route views of this level instead (of --memory's file, or the survey file's own)",
    )
    trk.add_argument(
        "--live",
        metavar="WORLD",
        help="render every considered view live in WORLD (the world the survey file was surveyed in, "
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
