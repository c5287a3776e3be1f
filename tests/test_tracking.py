"""The tracking agent: routes, threshold, metrics and failure modes by hand, and on a rendered
world (landscape and live sources, which must agree when the live step is the lattice's)."""

import dataclasses

import numpy as np
import pytest

import scenefam
from scenefam.rotation import RotationMatch
from scenefam.tracking import (
    LandscapeSource,
    Resets,
    familiarity_threshold,
    route_from_waypoints,
    route_memory,
    track,
)


def test_route_from_waypoints_nodes_and_bearings():
    lat = scenefam.Lattice.rectangle(10, 10)
    route = route_from_waypoints(lat, [(1, 1), (4, 1), (4, 4)])
    names = [(int(lat.transects[i]), int(lat.points[i])) for i in route.nodes]
    assert names == [(1, 1), (2, 1), (3, 1), (4, 1), (4, 1), (4, 2), (4, 3), (4, 4)]
    np.testing.assert_array_equal(route.bearings_deg, [0, 0, 0, 0, 90, 90, 90, 90])
    diag = route_from_waypoints(lat, [(1, 1), (3, 3)])
    assert [(int(lat.transects[i]), int(lat.points[i])) for i in diag.nodes] == [(1, 1), (2, 2), (3, 3)]
    assert diag.bearings_deg[0] == 45.0
    with pytest.raises(ValueError, match=r"node \(transect 11, point 1\) is not on this lattice"):
        route_from_waypoints(lat, [(1, 1), (11, 1)])
    with pytest.raises(ValueError, match="repeats"):
        route_from_waypoints(lat, [(1, 1), (1, 1)])


def test_route_bearings_are_whole_compass_degrees():
    lat = scenefam.Lattice.rectangle(20, 20)
    route = route_from_waypoints(lat, [(10, 10), (12, 6), (16, 9)])  # atan2: 296.57 and 36.87 degrees
    assert set(route.bearings_deg) == {297.0, 37.0}
    assert np.all(route.bearings_deg == np.round(route.bearings_deg))
    # the corner node is kept once per segment, facing each segment's way
    corner = lat.index(12, 6)
    assert list(route.bearings_deg[route.nodes == corner]) == [297.0, 37.0]


def test_rotation_ties_go_to_the_middle_of_the_tied_run_without_a_compass_preference(rng):
    memory = rng.integers(0, 10, (1, 6, 6), dtype=np.uint8)
    angles = np.arange(360.0)

    def bearing_for(tied):
        rotated = np.repeat((memory[0] + 1)[None, None], 360, axis=1) % 10  # all differ from the memory
        rotated[0, list(tied)] = memory[0]
        return float(scenefam.best_rotation(rotated, memory, angles).bearing_deg[0])

    assert bearing_for(range(2, 9)) == 5.0  # the old rule took 2, the first of the run
    assert bearing_for([355, 356, 357, 358, 359, 0, 1]) == 358.0  # across north: the run's middle
    assert bearing_for([350, 10]) == 10.0  # symmetric about 0: the smaller turn, right first
    assert bearing_for([350]) == 350.0


def test_a_failed_run_reports_where_it_ended():
    lat = scenefam.Lattice.rectangle(6, 6)
    route = route_from_waypoints(lat, [(1, 1), (6, 1)])
    fam = np.full(len(lat), 500, np.int32)
    source = LandscapeSource(lat, RotationMatch(fam, np.full(len(lat), 90.0), np.zeros(len(lat), np.intp)), route)
    result = track(source, start=lat.index(2, 1), heading_deg=90.0, threshold=10.0, max_steps=3)
    assert not result.success
    end = result.positions[-1]
    assert result.end_distance == pytest.approx(np.hypot(*(lat.xy[end] - lat.xy[route.nodes[-1]])))
    assert result.summary()["end_distance_m"] == pytest.approx(result.end_distance)


def test_fig7_starts_all_lie_outside_the_goal_region():
    from sim.experiments.base import starts_outside_goal
    from sim.experiments.fig7 import ROUTE

    lat = scenefam.Lattice.rectangle(40, 45)
    route = route_from_waypoints(lat, ROUTE)
    starts = starts_outside_goal(lat, route, 56)
    end = lat.transects[route.nodes[-1]], lat.points[route.nodes[-1]]
    assert len(set(starts)) == 56
    assert all(max(abs(t - end[0]), abs(p - end[1])) > 2 for t, p in starts)
    assert (38, 43) in starts and (38, 42) not in starts  # the one start that lay in the goal moved along its row


def test_heading_policy_sets_where_the_agent_faces_after_a_step():
    lat = scenefam.Lattice.rectangle(12, 9)
    route = route_from_waypoints(lat, [(1, 5), (12, 5)])
    table = corridor_table(lat, route.nodes, bearing=20.0)  # on the route, views suggest 20 degrees
    source = LandscapeSource(lat, table, route)
    best = track(source, start=lat.index(1, 5), heading_deg=0.0, threshold=50.0, max_steps=1)
    stepped = track(
        source, start=lat.index(1, 5), heading_deg=0.0, threshold=50.0, max_steps=1, heading_policy="step_direction"
    )
    assert best.headings[1] == 20.0 and stepped.headings[1] == 0.0
    assert best.positions == stepped.positions
    with pytest.raises(ValueError, match="heading_policy='north'"):
        track(source, start=0, heading_deg=0.0, threshold=50.0, heading_policy="north")


def test_edge_policy_decides_what_an_agent_boxed_in_by_the_edge_does():
    lat = scenefam.Lattice.rectangle(6, 6)
    route = route_from_waypoints(lat, [(1, 1), (1, 6)])
    fam = np.full(len(lat), 500, np.int32)
    table = RotationMatch(fam, np.full(len(lat), 0.0), np.zeros(len(lat), np.intp))
    source = LandscapeSource(lat, table, route)
    start = lat.index(6, 3)  # the north edge, facing north: views 1-3 all lead off the lattice
    stop = track(source, start=start, heading_deg=0.0, threshold=10.0, views=3, max_steps=5)
    assert stop.failure_mode == "boxed_in" and not stop.steps
    back = track(source, start=start, heading_deg=0.0, threshold=10.0, views=3, max_steps=1, edge_policy="turn_back")
    assert [int(lat.transects[p]) for p in back.positions] == [6, 5]  # turned round and stepped south
    wide = track(source, start=start, heading_deg=0.0, threshold=10.0, views=3, max_steps=1, edge_policy="wider_views")
    assert [c.view for c in wide.steps[0].considered] == [4, 5]  # 90 right and 90 left, along the edge
    assert {int(lat.points[wide.positions[1]])} <= {2, 4}


def test_threshold_reference_is_a_stated_choice(rng):
    views = rng.integers(0, 10, (6, 8, 8), dtype=np.uint8)
    familiarity = np.array([10.0, 20.0, 30.0, 40.0, 50.0, 60.0])
    assert familiarity_threshold(views, views[:2], divisor=2, reference="map_mean", familiarity=familiarity) == 17.5
    with pytest.raises(ValueError, match="needs familiarity="):
        familiarity_threshold(views, views[:2], divisor=2, reference="map_mean")
    with pytest.raises(ValueError, match="reference='median'"):
        familiarity_threshold(views, views[:2], divisor=2, reference="median")


def test_threshold_is_mean_sad_over_divisor(rng):
    views = rng.integers(0, 10, (6, 8, 8), dtype=np.uint8)
    memory = views[:2]
    ref = np.abs(views[:, None].astype(int) - memory[None].astype(int)).sum(axis=(2, 3)).mean()
    assert familiarity_threshold(views, memory, divisor=4) == pytest.approx(ref / 4)
    with pytest.raises(ValueError, match="divisor=1.5 must be at least 2"):
        familiarity_threshold(views, memory, divisor=1.5)


def corridor_table(lat, route_nodes, bearing=0.0):
    """A hand-made quiver table: route nodes perfectly familiar facing ``bearing``; elsewhere
    the SAD grows with the distance to the route and the bearing points back towards it."""
    xy = lat.xy
    rx = xy[route_nodes, 0].mean()
    fam = np.where(np.isin(np.arange(len(lat)), route_nodes), 0, 100 + 100 * np.abs(xy[:, 0] - rx) / lat.pitch)
    bearing = np.where(xy[:, 0] < rx - 1e-9, 90.0, np.where(xy[:, 0] > rx + 1e-9, 270.0, bearing))
    return RotationMatch(fam.astype(np.int32), bearing, np.zeros(len(lat), np.intp))


def test_agent_follows_and_joins_a_route_with_exact_T_and_D():
    lat = scenefam.Lattice.rectangle(12, 9)
    route = route_from_waypoints(lat, [(1, 5), (12, 5)])
    source = LandscapeSource(lat, corridor_table(lat, route.nodes), route)
    on = track(source, start=lat.index(1, 5), heading_deg=0.0, threshold=50.0)
    assert on.success and on.D == 0.0 and on.failure_mode is None
    assert [int(lat.transects[n]) for n in on.positions] == list(range(1, 11))  # stops within 2 of the end
    assert on.T == sum(len(s.considered) for s in on.steps) == 9  # the front view passes each time
    off = track(source, start=lat.index(1, 3), heading_deg=0.0, threshold=50.0)
    assert off.success and int(lat.points[off.positions[-1]]) == 5
    assert off.T == sum(len(s.considered) for s in off.steps) > len(off.steps)
    assert off.D == pytest.approx(sum(source.route_distance(p) for p in off.positions[1:]))


def test_oscillation_is_reported():
    lat = scenefam.Lattice.rectangle(6, 6)
    route = route_from_waypoints(lat, [(1, 1), (6, 1)])
    # Two nodes that each point at the other: the agent shuttles between them.
    fam = np.full(len(lat), 500, np.int32)
    bearing = np.zeros(len(lat))
    a, b = lat.index(3, 4), lat.index(4, 4)
    fam[[a, b]] = 0
    bearing[a], bearing[b] = 0.0, 180.0
    source = LandscapeSource(lat, RotationMatch(fam, bearing, np.zeros(len(lat), np.intp)), route)
    result = track(source, start=a, heading_deg=0.0, threshold=10.0, max_steps=30)
    assert not result.success and result.failure_mode == "oscillation"
    with pytest.raises(ValueError, match="views=6 is out of range"):
        track(source, start=a, heading_deg=0.0, threshold=10.0, views=6)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    pytest.importorskip("mujoco")
    from simworlds import textured_room

    from sim.io.survey_file import open_survey_file
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    world = textured_room(10, 12)
    camera = PanoramaCamera(face_size=48, width=180, height=48)
    path = survey(
        world, tmp_path_factory.mktemp("track") / "s.h5", camera=camera, gl="osmesa", workers=2, progress=False
    )
    config = scenefam.SensorConfig(resolution=20, levels=10, geometry="polar", polar_size=120)
    from sim.agents.caches import survey_views

    with open_survey_file(path) as land:
        return world, camera, config, land.lattice(), survey_views(land, config)


@pytest.mark.render
def test_rendered_straight_route_is_followed_and_joined(rendered):
    from sim.agents.setup import landscape_source

    world, camera, config, lat, views = rendered
    route = route_from_waypoints(lat, [(18, 15), (27, 15)])
    memory = route_memory(views, route, geometry="polar")
    threshold = familiarity_threshold(views, memory, divisor=4)
    source = landscape_source(lat, views, memory, route, interval_deg=5, geometry="polar")
    on = track(source, start=lat.index(18, 15), heading_deg=0.0, threshold=threshold, max_steps=40)
    assert on.success and on.D == 0.0
    assert on.T == sum(len(s.considered) for s in on.steps)
    off = track(source, start=lat.index(18, 13), heading_deg=0.0, threshold=threshold, max_steps=40)
    assert off.success
    assert any(source.route_distance(p) == 0.0 for p in off.positions[1:-1])  # it joined the route
    full = scenefam.rotations(memory, [360.0], geometry="polar")[:, 0]
    again = track(
        landscape_source(lat, views, full, route, interval_deg=5, geometry="polar"),
        start=lat.index(18, 13),
        heading_deg=0.0,
        threshold=threshold,
        max_steps=40,
    )
    assert again.positions == off.positions and again.T == off.T


@pytest.mark.render
def test_live_agent_agrees_with_the_landscape_agent(rendered):
    from sim.agents.setup import landscape_source
    from sim.agents.sources import LiveSource
    from sim.render.live import LiveWorld

    world, camera, config, lat, views = rendered
    route = route_from_waypoints(lat, [(18, 12), (26, 16)])
    memory = route_memory(views, route, geometry="polar")
    threshold = familiarity_threshold(views, memory, divisor=3)
    land = track(
        landscape_source(lat, views, memory, route, interval_deg=5, geometry="polar"),
        start=lat.index(19, 14),
        heading_deg=30.0,
        threshold=threshold,
        max_steps=25,
    )
    with LiveWorld(world, camera=camera) as live:
        source = LiveSource(live, memory, lat.xy[route.nodes], config=config, interval_deg=5, lattice=lat)
        start = tuple(lat.xy[lat.index(19, 14)])
        alive = track(source, start=start, heading_deg=30.0, threshold=threshold, max_steps=25)
    assert alive.success == land.success and alive.T == land.T
    np.testing.assert_allclose([p for p in alive.positions], lat.xy[land.positions], atol=1e-6)


def test_boxed_in_at_the_lattice_edge():
    lat = scenefam.Lattice.rectangle(4, 4)
    route = route_from_waypoints(lat, [(1, 1), (1, 4)])
    table = RotationMatch(np.full(len(lat), 500, np.int32), np.zeros(len(lat)), np.zeros(len(lat), np.intp))
    result = track(LandscapeSource(lat, table, route), start=lat.index(4, 2), heading_deg=0.0, threshold=10.0, views=3)
    assert result.failure_mode == "boxed_in" and result.T == 0 and not result.steps


def test_route_from_frames_takes_nearest_nodes_and_own_headings():
    from scenefam.tracking import route_from_frames

    lat = scenefam.Lattice.rectangle(5, 5)
    route = route_from_frames(lat, [(0.01, 0.0), (0.13, 0.12), (0.25, 0.5)], [10.0, 370.0, 45.0])
    assert [(int(lat.transects[n]), int(lat.points[n])) for n in route.nodes] == [(1, 1), (2, 2), (5, 3)]
    np.testing.assert_allclose(route.bearings_deg, [10.0, 10.0, 45.0])
    with pytest.raises(ValueError, match="at least two frames"):
        route_from_frames(lat, [(0, 0)], [0.0])


def test_iter_track_yields_the_steps_track_takes():
    from scenefam.tracking import iter_track

    lat = scenefam.Lattice.rectangle(12, 9)
    route = route_from_waypoints(lat, [(1, 5), (12, 5)])
    source = LandscapeSource(lat, corridor_table(lat, route.nodes), route)
    whole = track(source, start=lat.index(1, 3), heading_deg=0.0, threshold=50.0)
    walk = iter_track(source, start=lat.index(1, 3), heading_deg=0.0, threshold=50.0)
    steps = []
    with pytest.raises(StopIteration) as end:
        while True:
            steps.append(next(walk))
    assert steps == whole.steps and end.value.value == whole
    with pytest.raises(ValueError, match="heading_policy"):
        iter_track(source, start=0, heading_deg=0.0, threshold=1.0, heading_policy="north")  # checked at once


def test_the_scanning_navigator_steps_along_the_bearing_at_its_own_place():
    lat = scenefam.Lattice.rectangle(12, 9)
    route = route_from_waypoints(lat, [(1, 5), (12, 5)])
    source = LandscapeSource(lat, corridor_table(lat, route.nodes), route)
    run = track(source, start=lat.index(1, 3), heading_deg=0.0, threshold=50.0, navigator="scan")
    # east to the route (the bearing off it), then north along it to within 2 nodes of the end
    expected = [(1, 3), (1, 4), (1, 5)] + [(t, 5) for t in range(2, 11)]
    assert [(int(lat.transects[n]), int(lat.points[n])) for n in run.positions] == expected
    assert run.success and run.T == len(run.steps) == len(expected) - 1  # one view a step: its own place's
    assert all(s.considered[0].position == s.position for s in run.steps)
    assert run.D == pytest.approx(lat.pitch)  # one step off the route, at (1, 4)
    assert [s.passed for s in run.steps[:2]] == [False, False] and all(s.passed for s in run.steps[2:])
    with pytest.raises(ValueError, match="navigator='walk' is not allowed"):
        track(source, start=lat.index(1, 3), heading_deg=0.0, threshold=50.0, navigator="walk")


def test_resets_put_the_agent_back_the_fields_way_and_are_counted():
    """BoB robotics' rule (projects/ardin_mb/state_handler.cc): beyond the distance, to the
    route place after the farther of the nearest and the farthest reached, facing the route."""
    lat = scenefam.Lattice.rectangle(12, 9)
    route = route_from_waypoints(lat, [(1, 5), (12, 5)])
    east = RotationMatch(np.full(len(lat), 500, np.int32), np.full(len(lat), 90.0), np.zeros(len(lat), np.intp))
    source = LandscapeSource(lat, east, route)
    # every place says "east": one step off the route is within 0.19 m, two are beyond it
    run = track(source, start=lat.index(1, 5), heading_deg=0.0, threshold=50.0, navigator="scan", reset_m=0.19)
    path = [(int(lat.transects[n]), int(lat.points[n])) for n in run.positions]
    expected = [(1, 5)] + [p for t in range(1, 10) for p in ((t, 6), (t + 1, 5))]
    assert path == expected and run.success and run.resets == 9 and len(run.steps) == 18
    assert [step for step, _ in run.reset_from] == list(range(1, 18, 2))
    assert [int(lat.points[p]) for _, p in run.reset_from] == [7] * 9  # where each excursion ended
    assert run.headings[2] == 0.0 and run.summary()["resets"] == 9  # facing as the route does
    without = track(source, start=lat.index(1, 5), heading_deg=0.0, threshold=50.0, navigator="scan", max_steps=8)
    assert without.resets == 0 and not without.success  # the paper's agent: no resets
    # the farther of the nearest route place and the farthest reached: never back down the route
    resets = Resets(source, 0.19)
    resets.after(0, lat.index(6, 5), 0.0)  # on the route at its 6th place
    place, heading = resets.after(1, lat.index(2, 8), 0.0)  # far off, nearest the 2nd place
    assert (int(lat.transects[place]), int(lat.points[place])) == (7, 5) and heading == 0.0
    paper = track(source, start=lat.index(1, 5), heading_deg=90.0, threshold=50.0, reset_m=0.19, max_steps=40)
    assert paper.resets > 0
    with pytest.raises(ValueError, match=r"reset_m=-1 must be a positive finite distance in metres"):
        track(source, start=lat.index(1, 5), heading_deg=0.0, threshold=50.0, reset_m=-1)
    with pytest.raises(ValueError, match="reset_m=0 must be"):
        scenefam.TrackerConfig(reset_m=0)
    assert scenefam.TrackerConfig(reset_m=0.2).agent()["reset_m"] == 0.2


def test_a_scan_of_less_than_the_circle_asks_the_source_about_the_turns_round_the_heading():
    lat = scenefam.Lattice.rectangle(12, 9)
    route = route_from_waypoints(lat, [(1, 5), (12, 5)])
    east = RotationMatch(np.full(len(lat), 500, np.int32), np.full(len(lat), 90.0), np.zeros(len(lat), np.intp))
    asked = []

    class Scanned(LandscapeSource):
        def evaluate_scan(self, node, context, heading_deg, scan_deg):
            asked.append((heading_deg, scan_deg))
            return 0.0, heading_deg + scan_deg / 2, context  # the farthest turn right it may take

    run = track(
        Scanned(lat, east, route),
        start=lat.index(6, 5),
        heading_deg=0.0,
        threshold=1.0,
        navigator="scan",
        scan_deg=120.0,
        max_steps=3,
    )
    assert asked == [(0.0, 120.0), (60.0, 120.0), (120.0, 120.0)]  # each scan centred on the heading it took
    assert run.headings[1:] == [60.0, 120.0, 180.0]
    with pytest.raises(ValueError, match="per-node table keeps only the best turn"):
        track(
            LandscapeSource(lat, east, route), start=0, heading_deg=0.0, threshold=1.0, navigator="scan", scan_deg=120
        )
    with pytest.raises(ValueError, match="scan_deg=120 applies to the scanning navigator"):
        track(LandscapeSource(lat, east, route), start=0, heading_deg=0.0, threshold=1.0, scan_deg=120)
    with pytest.raises(ValueError, match="scan_deg=0 must be a scan width in degrees"):
        scenefam.TrackerConfig(navigator="scan", scan_deg=0)
    assert scenefam.TrackerConfig(navigator="scan", scan_deg=120).agent()["scan_deg"] == 120.0


@pytest.mark.render
def test_a_live_scan_keeps_to_its_turns_and_equals_the_full_search_over_the_circle(rendered):
    from sim.agents.sources import LiveSource
    from sim.render.live import LiveWorld

    world, camera, config, lat, views = rendered
    sensor = dataclasses.replace(config, rotation_mode="sensor")
    route = route_from_waypoints(lat, [(18, 12), (26, 16)])
    memory = route_memory(views, route, geometry="polar")
    with LiveWorld(world, camera=camera) as live:
        source = LiveSource(live, memory, lat.xy[route.nodes], config=sensor, interval_deg=5, lattice=lat)
        place = tuple(lat.xy[lat.index(19, 14)])
        whole = source.evaluate(place, None)
        assert source.evaluate_scan(place, None, 0.0, 360.0)[:2] == whole[:2]
        for heading in (0.0, 100.0, 250.0):
            score, bearing, _ = source.evaluate_scan(place, None, heading, 120.0)
            assert abs((bearing - heading + 180.0) % 360.0 - 180.0) <= 60.0 and score >= whole[0]
        paper = LiveSource(live, memory, lat.xy[route.nodes], config=config, interval_deg=5, lattice=lat)
        with pytest.raises(ValueError, match="needs rotation_mode='sensor'"):
            paper.evaluate_scan(place, None, 0.0, 120.0)
