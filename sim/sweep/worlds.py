"""The worlds a sweep renders: a world under a conditions-axis entry (its condition, its camera
height) and with its survey cut to the sweep's region, how such an entry reads in tables,
whether every world of a spec holds its routes and starts, and a built-in world's survey kept in
a sweep's folder."""

from __future__ import annotations


def condition_label(entry: dict) -> str:
    """How a conditions-axis entry reads in tables: the condition's name, ``base``, and the height."""
    name = entry["condition"] or "base"
    return name if entry["height"] is None else f"{name} @ {entry['height']:g} m"


def condition_world(world, entry: dict):
    """``world`` under a conditions-axis entry: its condition applied, its camera at the height
    (checked against the floor and every ceiling over the survey)."""
    from sim.render.survey import check_heights, survey_lattice
    from worlds.conditions import apply_condition

    if entry["condition"]:
        world = apply_condition(world, entry["condition"])
    if entry["height"] is not None:
        check_heights(world, [entry["height"]], survey_lattice(world))
        world = world.replace(camera_height=entry["height"])
    return world


def survey_world(world, region):
    """``world`` with its survey cut to ``region`` (transects, points), if one is given."""
    if region is None:
        return world
    from sim.render.survey import survey_lattice
    from worlds.spec import Region, Survey

    if world.survey is None:
        raise ValueError(f"world {world.name!r} has no survey lattice")

    own = survey_lattice(world)
    known = set(zip(own.transects.tolist(), own.points.tolist()))
    (t0, t1), (p0, p1) = region
    outside = [(t, p) for t in range(t0, t1 + 1) for p in range(p0, p1 + 1) if (t, p) not in known]
    if outside:
        raise ValueError(
            f"the region transects {t0}-{t1}, points {p0}-{p1} has {len(outside)} nodes outside "
            f"{world.name}'s own survey (transects {own.transects.min()}-{own.transects.max()}, points "
            f"{own.points.min()}-{own.points.max()}), e.g. (transect {outside[0][0]}, point {outside[0][1]})"
        )
    # Each node keeps its own region's rig, the track where that region's stood.
    from worlds.rig import track_point

    cut = []
    for g in world.survey.regions:
        ts = (max(t0, g.transects[0]), min(t1, g.transects[1]))
        ps = (max(p0, g.points[0]), min(p1, g.points[1]))
        if ts[0] <= ts[1] and ps[0] <= ps[1]:
            cut.append((g, ts, ps))
    regions = tuple(
        Region(
            "sweep" if len(cut) == 1 else f"sweep_{g.name}",
            ts,
            ps,
            rig=g.rig,
            track_point=track_point(g) if g.rig != "none" else None,
        )
        for g, ts, ps in cut
    )
    return world.replace(survey=Survey(origin=world.survey.origin, pitch=world.survey.pitch, regions=regions))


def world_problem(sweep) -> tuple[str, str] | None:
    """The first (field, message) of a sweep's worlds that does not load, lacks its region, or
    misses a route or start of its lattice; None when every world holds them all."""
    import worlds
    from scenefam.tracking import route_from_waypoints
    from sim.render.survey import survey_lattice

    for k, name in enumerate(sweep.worlds):
        try:
            world = survey_world(worlds.load_world(name), sweep.region_of(name))
            lattice = survey_lattice(world)
        except (ValueError, OSError) as exc:
            return f"axes.worlds[{k}]", f"{name!r}: {exc}"
        for i, entry in enumerate(sweep.conditions):
            try:
                condition_world(world, entry)
            except ValueError as exc:
                return f"axes.conditions[{i}]", f"on {name}: {exc}"
        for j, route in enumerate(sweep.routes):
            if not route.applies_to(name):
                continue
            try:
                route_from_waypoints(lattice, list(route.waypoints))
            except ValueError as exc:
                return f"routes[{j}].waypoints", f"on {name}: {exc}"
            for i, start in enumerate(route.starts):
                try:
                    lattice.index(*start)
                except (KeyError, ValueError):
                    in_region = " in its region" if sweep.region_of(name) else ""
                    return f"routes[{j}].starts[{i}]", f"{list(start)} is not a survey node of {name}{in_region}"
    return None


def world_survey(name: str, folder, **options):
    """The whole survey of the built-in world ``name`` in ``folder``, under its spec hash: rendered,
    resumed or reused (``options``: ``sim.render.survey.survey``'s)."""
    from pathlib import Path

    import worlds
    from sim.render.survey import survey

    world = worlds.load_world(name)
    return survey(world, Path(folder) / f"{world.name}-{world.spec_hash()[:16]}.h5", **options)
