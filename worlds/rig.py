"""The camera's support in a grid survey, as the parts the camera sees: the paper's rail rig (a
beam carrying model-train track on cinder blocks and two lab carts) and the flatcar it rides on.

The paper's camera was never alone in its views: every survey image shows the track running
east and west below the horizon, and the carts and blocks under it. A region's ``rig`` says how
it was surveyed; the renderer places the rig at each node (``sim.render``): the track along the
node's transect, centred on the region's ``track_point``, and the flatcar under the camera.
"""

from __future__ import annotations

import numpy as np

from worlds.parts import Part
from worlds.spec import RIGS

__all__ = ["RIGS", "RigError", "rail_parts", "rig_parts", "survey_rig_origins", "track_centre", "track_point"]

# Gaffin & Brayfield (2016), Methods.
BEAM_LENGTH_M = 6.1  # two 6.1 m aluminium C-channels fastened along their middle: an I-shaped beam
CHANNEL_WIDTH_M = 0.025  # each channel 2.5 cm wide ...
CHANNEL_HEIGHT_M = 0.051  # ... and 5.1 cm tall
SUPPORT_INSET_M = 1.5  # the two cinder blocks stand 1.5 m in from the track's ends, on lab carts
LENS_ABOVE_RAIL_M = 0.13  # the track raised to 115 cm, the lens at 128 cm
# The crossties (every 12.7 cm, the survey's pitch) were the camera's stations: one under each node.

# Not in the paper: trade sizes of what it names.
TRACK_HEIGHT_M = 0.02  # Lionel O gauge tubular track, tie bottom to rail top
GAUGE_M = 0.0318  # 1.25 in between the running rails; the third rail runs between them
RAIL_M = 0.005  # a tubular rail's width
TIE_M = (0.012, 0.07, 0.004)  # stamped steel tie: along the track, across it, thick
BLOCK_M = (0.194, 0.397, 0.194)  # a standard 8 x 8 x 16 in concrete block, its length across the beam
CART_M = (0.45, 0.6)  # a two-shelf laboratory cart's top, along and across the track
CART_SHELF_M = 0.15  # height of its lower shelf
CART_POST_M = 0.025
MIN_CART_M = 0.25  # the lowest cart top that still has room for its lower shelf
FLATCAR_M = (0.27, 0.065, 0.01)  # the flatcar's deck: long, wide, thick ...
FLATCAR_DECK_M = 0.035  # ... its top this far above the rail top

ALUMINIUM = (0.77, 0.77, 0.78)
TINPLATE = (0.72, 0.72, 0.70)
BLACKENED_STEEL = (0.12, 0.12, 0.12)
CONCRETE = (0.55, 0.54, 0.50)
STAINLESS = (0.62, 0.62, 0.62)
BLACK_PLASTIC = (0.08, 0.08, 0.08)


class RigError(ValueError):
    """A rig that cannot carry the camera where the survey asks."""


def rail_top(camera_height: float) -> float:
    """The rails' top: the lens rode this far above it."""
    return camera_height - LENS_ABOVE_RAIL_M


def cart_height(camera_height: float) -> float:
    """The carts' top: under the block, the beam and the track."""
    return rail_top(camera_height) - TRACK_HEIGHT_M - CHANNEL_HEIGHT_M - BLOCK_M[2]


def half_reach() -> float:
    """How far either side of the track's centre the camera can stand: the beam's half length
    less half a flatcar."""
    return BEAM_LENGTH_M / 2 - FLATCAR_M[0] / 2


def _box(name, x0, x1, y0, y1, z0, z1, rgb) -> Part:
    return Part(
        name=name,
        shape="box",
        center=((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2),
        size=(x1 - x0, y1 - y0, z1 - z0),
        rgb=rgb,
    )


def rail_parts(camera_height: float, pitch: float) -> tuple[list[Part], list[Part]]:
    """(track, car): the rail rig's parts. The track's are in its own frame: x along the track
    (east), 0 at its centre, y across it, z up from the floor; a tie at every multiple of
    ``pitch``. The car's are in the camera's frame: x, y at the camera, z up from the floor."""
    top = rail_top(camera_height)
    cart = cart_height(camera_height)
    if cart < MIN_CART_M:
        lowest = camera_height - cart + MIN_CART_M
        raise RigError(
            f"camera_height={camera_height!r}: the rail rig carries the lens {LENS_ABOVE_RAIL_M} m above track on "
            f"blocks on carts at least {MIN_CART_M} m tall, which needs a camera at least {lowest:.3f} m high"
        )
    half = BEAM_LENGTH_M / 2
    beam_top = top - TRACK_HEIGHT_M
    beam_bottom = beam_top - CHANNEL_HEIGHT_M
    track = [_box("rig/beam", -half, half, -CHANNEL_WIDTH_M, CHANNEL_WIDTH_M, beam_bottom, beam_top, ALUMINIUM)]
    tie_top = beam_top + TIE_M[2]
    # Tubular rails are folded tubes crimped into the ties: a 5 mm wide strip from tie to rail top.
    for k, y in enumerate((-GAUGE_M / 2, 0.0, GAUGE_M / 2)):
        track.append(_box(f"rig/rail_{k}", -half, half, y - RAIL_M / 2, y + RAIL_M / 2, tie_top, top, TINPLATE))
    n = int(np.floor((half - TIE_M[0]) / pitch))
    for k in range(-n, n + 1):
        x = k * pitch
        track.append(
            _box(
                f"rig/tie_{k + n}",
                x - TIE_M[0] / 2,
                x + TIE_M[0] / 2,
                -TIE_M[1] / 2,
                TIE_M[1] / 2,
                beam_top,
                tie_top,
                BLACKENED_STEEL,
            )
        )
    for side, sign in (("west", -1), ("east", 1)):
        x = sign * (half - SUPPORT_INSET_M)
        bx, by, _ = BLOCK_M
        track.append(_box(f"rig/block_{side}", x - bx / 2, x + bx / 2, -by / 2, by / 2, cart, beam_bottom, CONCRETE))
        cx, cy = CART_M
        for shelf, (z0, z1) in (("top", (cart - 0.03, cart)), ("shelf", (CART_SHELF_M - 0.03, CART_SHELF_M))):
            track.append(_box(f"rig/cart_{side}_{shelf}", x - cx / 2, x + cx / 2, -cy / 2, cy / 2, z0, z1, STAINLESS))
        p = CART_POST_M
        for k, (sx, sy) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1))):
            px, py = x + sx * (cx / 2 - p / 2), sy * (cy / 2 - p / 2)
            track.append(
                _box(
                    f"rig/cart_{side}_post_{k}",
                    px - p / 2,
                    px + p / 2,
                    py - p / 2,
                    py + p / 2,
                    0.08,
                    cart - 0.03,
                    STAINLESS,
                )
            )
    fx, fy, fz = FLATCAR_M
    deck = top + FLATCAR_DECK_M
    car = [_box("rig/flatcar", -fx / 2, fx / 2, -fy / 2, fy / 2, deck - fz, deck, BLACK_PLASTIC)]
    return track, car


def track_point(region) -> int:
    """The point a region's track is centred on: its ``track_point``, else its middle point (the
    lower of two). A tie lies under every node either way."""
    return region.track_point if region.track_point is not None else (region.points[0] + region.points[1]) // 2


def track_centre(survey, region) -> float:
    """The x of the track's centre for a region of ``survey``."""
    return survey.origin[0] + (track_point(region) - 1) * survey.pitch


def survey_rig_origins(world, transects: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(n, 2) the track frame's origin (x, y) for each survey node, NaN where its region has no rig."""
    out = np.full((len(transects), 2), np.nan)
    survey = world.survey
    for g in survey.regions:
        if g.rig == "none":
            continue
        inside = (
            (transects >= g.transects[0])
            & (transects <= g.transects[1])
            & (points >= g.points[0])
            & (points <= g.points[1])
        )
        out[inside, 0] = track_centre(survey, g)
        out[inside, 1] = survey.origin[1] + (transects[inside] - 1) * survey.pitch
    return out


def rig_parts(world) -> tuple[list[Part], list[Part]]:
    """The rig parts a world's survey needs (empty lists when no region has one)."""
    if world.survey is None or all(g.rig == "none" for g in world.survey.regions):
        return [], []
    return rail_parts(world.camera_height, world.survey.pitch)
