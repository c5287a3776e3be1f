"""A ``track`` job: the tracking agent on a survey file from several starts (``run_track``), and
the files it leaves: track.json, runs.csv, the map and the video (``write_track``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from scenefam.budget import check_bytes
from scenefam.config import TrackerConfig
from sim.agents.setup import TrackSetup

BYTES_PER_CONSIDERED = 400  # a kept considered view with its share of its step (817 measured with one view a step)


@dataclasses.dataclass(frozen=True)
class TrackJob:
    """What a ``track`` runs: ``route`` and ``starts`` are lattice nodes (transect, point) of
    ``survey_file`` (at ``camera_height`` for a survey at several heights); the memory is the
    route's views of ``memory_file`` (default: the same file) at ``train_height``. ``live_world``
    renders every considered view in that world instead of reading the per-node table."""

    survey_file: Path
    route: tuple[tuple[int, int], ...]
    starts: tuple[tuple[int, int], ...]
    tracker: TrackerConfig
    heading_deg: float | None = None
    memory_file: Path | None = None
    camera_height: float | None = None
    train_height: float | None = None
    live_world: str | None = None


@dataclasses.dataclass
class TrackOutcome:
    """A finished job: its set-up, one ``TrackResult`` a start, and the record track.json holds."""

    job: TrackJob
    setup: TrackSetup
    results: list
    record: dict


def _regions_text(land) -> str:
    survey = land.metadata.get("world", {}).get("survey") or {}
    return "; ".join(
        f"{r['name']}: transects {r['transects'][0]}-{r['transects'][1]}, points {r['points'][0]}-{r['points'][1]}"
        for r in survey.get("regions", [])
    )


def run_track(job: TrackJob) -> TrackOutcome:
    """Every start's run of ``job``, on the per-node table (or live), with tqdm's progress."""
    from scenefam.tracking import route_from_waypoints, track
    from sim.agents.caches import survey_views
    from sim.agents.setup import run_record, same_lattice, track_setup
    from sim.io.survey_file import open_survey_file

    tracker = job.tracker
    with open_survey_file(job.survey_file, height=job.camera_height) as land:
        lattice = land.lattice()
        try:
            route = route_from_waypoints(lattice, list(job.route))
        except ValueError as exc:
            regions = _regions_text(land)
            raise ValueError(f"--route: {exc}" + (f". {job.survey_file} covers {regions}" if regions else "")) from None
        start_nodes = [lattice.index(*start) for start in job.starts]
        check_bytes(  # every run is kept, step by step with its considered views, for track.json and the maps
            float(len(job.starts)) * tracker.max_steps * tracker.views * BYTES_PER_CONSIDERED,
            what=f"{len(job.starts):,} starts of up to {tracker.max_steps} steps of {tracker.views} considered views",
            hint="fewer starts (--starts) or a smaller --max-steps",
        )
        memory_file = job.memory_file or job.survey_file
        trained_views, train_height = None, land.height
        if job.memory_file or job.train_height is not None:
            with open_survey_file(memory_file, height=job.train_height) as trained:
                same_lattice(lattice, trained.lattice(), job.survey_file, memory_file)
                trained_views, train_height = survey_views(trained, tracker.sensor), trained.height
        setup = track_setup(land, route, tracker, memory_views=trained_views)
        metadata, camera_height = land.metadata, land.height
    heading = float(route.bearings_deg[0]) if job.heading_deg is None else job.heading_deg
    agent = {"heading_deg": heading, "threshold": setup.threshold, **tracker.agent()}
    if job.live_world:
        results = _track_live(job, metadata, setup, start_nodes, agent)
    else:
        from tqdm import tqdm

        bar = tqdm(start_nodes, desc="tracking", unit="start", delay=1.0)
        results = [track(setup.source, start=node, **agent) for node in bar]
    runs = [run_record(lattice, start, result) for start, result in zip(job.starts, results)]
    record = {
        **(runs[0] if len(runs) == 1 else {}),
        "threshold_sad": setup.threshold,
        "sensor": tracker.sensor.to_dict(),
        "interval_deg": tracker.interval_deg,
        "divisor": tracker.divisor,
        "threshold_reference": tracker.threshold_reference,
        "heading_policy": tracker.heading_policy,
        "edge_policy": tracker.edge_policy,
        "views": tracker.views,
        "tracker": tracker.to_dict(),
        "memory_views": len(setup.memory),
        "memory_bytes": setup.learned.nbytes,
        "route": [list(node) for node in job.route],
        "landscape": str(job.survey_file),
        "memory": str(memory_file),
        "camera_height_m": camera_height,
        "train_height_m": train_height,
        "runs": runs,
    }
    return TrackOutcome(job, setup, results, record)


def _track_live(job: TrackJob, metadata: dict, setup: TrackSetup, start_nodes, agent) -> list:
    """The same runs with every considered view rendered live in the surveyed world, one
    lattice step at a time; positions come back as node indices, as the table's runs do."""
    import worlds
    from scenefam.tracking import track
    from sim.agents.sources import LiveSource
    from sim.render.camera import PanoramaCamera
    from sim.render.live import LiveWorld

    world = worlds.load_world(job.live_world)
    if world.spec_hash() != metadata.get("world_hash"):
        raise ValueError(
            f"--live {job.live_world}: spec hash {world.spec_hash()[:12]} is not the one {job.survey_file} was "
            f"surveyed in ({str(metadata.get('world_hash'))[:12]}); give that world"
        )
    camera = PanoramaCamera(**{k: tuple(v) if isinstance(v, list) else v for k, v in metadata["camera"].items()})
    lattice = setup.lattice
    index = {(round(x, 6), round(y, 6)): k for k, (x, y) in enumerate(lattice.xy)}

    def on(p):
        return index[(round(p[0], 6), round(p[1], 6))]

    results = []
    with LiveWorld(world, camera=camera) as live:
        source = LiveSource(
            live,
            setup.learned,
            lattice.xy[setup.route.nodes],
            config=job.tracker.sensor,
            interval_deg=job.tracker.interval_deg,
            lattice=lattice,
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


def write_track(outcome: TrackOutcome, out_dir, *, video=None, video_max_frames: int | None = None) -> int | None:
    """track.json, runs.csv and track_map.png into ``out_dir``, and the first start's run as an
    MP4 at ``video``; returns the video's frames (None without one)."""
    from sim.io.files import write_csv, write_json
    from sim.plots.maps import run_xy, save_maps

    out = Path(out_dir)
    setup, results, runs = outcome.setup, outcome.results, outcome.record["runs"]
    lattice = setup.lattice
    write_json(out / "track.json", outcome.record)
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
    first = results[0]
    title = (
        f"{'success' if first.success else first.failure_mode}: T = {first.T}, D = {first.D:.2f} m"
        if len(results) == 1
        else f"{sum(r.success for r in results)} of {len(results)} starts reach the end"
    )
    route_xy = lattice.xy[setup.route.nodes]
    drawn = [(*run_xy(lattice, result), result.success) for result in results]
    panel = {"lattice": lattice, "table": setup.match, "route_xy": route_xy, "runs": drawn, "title": title}
    save_maps(out / "track_map.png", [panel], ncols=1, size=7)
    if not video:
        return None
    from sim.plots.video import MAX_FRAMES, write_run_video

    return write_run_video(
        video,
        lattice=lattice,
        views=setup.views,
        memory=setup.memory,
        route_xy=route_xy,
        table=setup.match,
        result=first,
        geometry=outcome.job.tracker.sensor.geometry,
        threshold=setup.threshold,
        max_frames=video_max_frames or MAX_FRAMES,
    )
