"""The ``track`` command: the agent on a survey landscape, from one or more starts."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from scenefam.budget import check_bytes
from sim.cli.common import (
    _model_args,
    _parse_nodes,
    _tracker,
)
from sim.outputs import guard_output

MAX_STARTS_BYTES = 10_000_000  # a file of start nodes: a million lines is a mistake, not a study
MAX_STARTS = 20_000  # starts of one track: every node of a survey several times the lab's
BYTES_PER_CONSIDERED = 400  # a kept considered view with its share of its step (817 measured with one view a step)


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
    from sim.agents.sources import LiveSource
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
    from sim.agents.caches import landscape_views
    from sim.agents.setup import run_record, same_lattice, track_setup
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
        check_bytes(  # every run is kept, step by step with its considered views, for track.json and the maps
            float(len(starts)) * tracker.max_steps * tracker.views * BYTES_PER_CONSIDERED,
            what=f"{len(starts):,} starts of up to {tracker.max_steps} steps of {tracker.views} considered views",
            hint="fewer starts (--starts) or a smaller --max-steps",
        )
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
        from tqdm import tqdm

        runs_bar = tqdm(start_nodes, desc="tracking", unit="start", delay=1.0)
        results = [track(source, start=node, **agent) for node in runs_bar]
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


def add_parsers(sub) -> None:
    """This group's commands, on the ``scenefam`` parser's subparsers."""
    from scenefam.tracking import EDGE_POLICIES, HEADING_POLICIES, THRESHOLD_REFERENCES
    from sim.plots.video import MAX_FRAMES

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
