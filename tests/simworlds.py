"""Small worlds built in code for the rendering tests, with answers known by construction."""

import worlds


def marker_room(*, lights: bool = True, headlight_like: bool = False, clutter: float = 0.0) -> "worlds.World":
    """A 6 m x 6 m dark room, camera at its centre (3, 3); a bright emissive post stands due
    east at (5.5, 3). A 2 x 3 survey lattice surrounds the centre."""
    spec = {
        "name": "marker_room",
        "seed": 0,
        "ambient": 0.4,
        "materials": {
            "dark": {"color": [0.25, 0.25, 0.25]},
            "floor": {"color": [0.3, 0.3, 0.3]},
            "glow": {"color": [1.0, 1.0, 1.0], "emission": 1.0},
        },
        "spaces": [
            {
                "name": "room",
                "min": [0.0, 0.0],
                "max": [6.0, 6.0],
                "height": 3.0,
                "wall_material": "dark",
                "floor_material": "floor",
                "ceiling_material": "dark",
            }
        ],
        "objects": [
            {"type": "block", "name": "marker", "position": [5.5, 3.0], "size": [0.3, 0.3, 2.5], "material": "glow"}
        ],
        "lights": [{"position": [3.0, 3.0, 2.8], "intensity": 0.5}] if lights else [],
        "survey": {"origin": [2.873, 2.873], "regions": [{"name": "centre", "transects": [1, 2], "points": [1, 3]}]},
    }
    return worlds.world_from_dict(spec, source="<marker_room>")


def textured_room(transects: int = 4, points: int = 8) -> "worlds.World":
    """The laboratory's shell and walls, cut down to a small survey for fast tests."""
    lab = worlds.load_world("lab")
    from worlds.spec import Region, Survey

    return lab.replace(
        survey=Survey(
            origin=lab.survey.origin,
            pitch=lab.survey.pitch,
            regions=(Region("part", (18, 17 + transects), (10, 9 + points)),),
        )
    )
