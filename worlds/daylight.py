"""Daylight through a world's windows: where the sun stands at an hour of the day, how strong a
clear sky's light is, and the sunlit patches it throws on the floor and on furniture tops.

The model, and its limits:

- **Sun position**: solar declination ``23.44 sin(360 (day - 81) / 365)`` degrees and the hour
  angle ``15 (hour - 12)`` degrees of local solar time (no equation of time), on a spherical
  Earth without refraction.
- **Strength**: direct normal irradiance ``sun x 0.7 ** (AM ** 0.678) / 0.7`` (Meinel & Meinel's
  clear-sky attenuation, scaled so the sun at the zenith gives ``sun``) with Kasten & Young's
  (1989) air mass ``AM``; none below the horizon. The diffuse sky is ``sky`` times the direct
  normal irradiance on a horizontal surface (ASHRAE's clear-sky ratio), half of it on a vertical
  window (an isotropic sky seen through a wall).
- **Sunlit patches**: a directional sun, so each aperture's rectangle projects along the sun's
  rays onto every horizontal surface that faces up (the floor, tops of furniture) where nothing
  stands between it and the aperture. The patch is drawn as a thin slab of the surface's colour
  lit by the direct irradiance ``direct x sin(elevation)`` (saturating, as a camera exposed for
  the lamps does); sun on walls and on the sides of furniture is not drawn, furniture is tested
  as its parts' bounding boxes, and meshes neither receive nor cast sun.
- **Indirect light**: the sun's flux through the apertures and the sky's add to the
  inter-reflected light of ``worlds.lighting`` (first bounce off the floor for the sun, off the
  room's mean reflectance for the sky).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from worlds.furniture import base_height, object_size
from worlds.parts import Part
from worlds.spec import Object, Sun, World

PATCH_CELL_M = 0.02  # the side of the cells a sunlit patch is drawn in
PATCH_THICKNESS_M = 0.002
FRAME_M = 0.05  # a window's frame: the pane (the aperture) lies this far inside the object's outline


def sun_position(*, hour: float, day: int, latitude: float) -> tuple[float, float]:
    """The sun's (compass azimuth, elevation) in degrees at ``hour`` of local solar time on
    ``day`` of the year at ``latitude`` degrees north."""
    if not 0.0 <= hour <= 24.0:
        raise ValueError(f"hour={hour} is not allowed; give local solar time 0..24")
    if not 1 <= day <= 366:
        raise ValueError(f"day={day} is not allowed; give the day of the year 1..366")
    if not -90.0 <= latitude <= 90.0:
        raise ValueError(f"latitude={latitude} is not allowed; give degrees -90..90")
    decl = math.radians(23.44 * math.sin(math.radians(360.0 * (day - 81) / 365.0)))
    h = math.radians(15.0 * (hour - 12.0))
    lat = math.radians(latitude)
    east = -math.cos(decl) * math.sin(h)
    north = math.sin(decl) * math.cos(lat) - math.cos(decl) * math.sin(lat) * math.cos(h)
    up = math.sin(decl) * math.sin(lat) + math.cos(decl) * math.cos(lat) * math.cos(h)
    return math.degrees(math.atan2(east, north)) % 360.0, math.degrees(math.asin(max(-1.0, min(1.0, up))))


def air_mass(elevation_deg: float) -> float:
    """Kasten & Young's (1989) relative air mass at a solar elevation in degrees."""
    e = max(elevation_deg, 0.0)
    return 1.0 / (math.sin(math.radians(e)) + 0.50572 * (e + 6.07995) ** -1.6364)


def direct_normal(strength: float, elevation_deg: float) -> float:
    """Clear-sky direct normal irradiance: ``strength`` at the zenith, Meinel's attenuation below."""
    if elevation_deg <= 0.0:
        return 0.0
    return strength * 0.7 ** (air_mass(elevation_deg) ** 0.678) / 0.7 ** (air_mass(90.0) ** 0.678)


def world_sun(world: World, *, hour: float, day: int | None = None) -> Sun:
    """The sun over ``world`` (its ``[daylight]``) at ``hour``: azimuth in the world's own
    bearings (its +y is ``daylight.north``), elevation, direct normal and vertical sky irradiance."""
    if world.daylight is None:
        raise ValueError(f"world {world.name!r} has no [daylight] table: it does not say where the sun is")
    d = world.daylight
    azimuth, elevation = sun_position(hour=hour, day=d.day if day is None else day, latitude=d.latitude)
    direct = direct_normal(d.sun, elevation)
    horizontal_sky = d.sky * direct
    return Sun(
        azimuth=round((azimuth - d.north) % 360.0, 6),
        elevation=round(elevation, 6),
        direct=round(direct, 6),
        sky=round(0.5 * horizontal_sky, 6),
    )


def sun_vector(sun: Sun) -> np.ndarray:
    """The unit vector towards the sun in the world's (x east, y north, z up) frame."""
    a, e = math.radians(sun.azimuth), math.radians(sun.elevation)
    return np.array([math.sin(a) * math.cos(e), math.cos(a) * math.cos(e), math.sin(e)])


@dataclasses.dataclass(frozen=True)
class Aperture:
    """A window pane or door leaf daylight comes in through: its centre, the unit vectors along
    its width (``right``) and into the room (``inward``), its width, and its sill and head heights."""

    name: str
    centre: np.ndarray
    right: np.ndarray
    inward: np.ndarray
    width: float
    sill: float
    head: float
    front: float  # how far the object stands into the room from its position, at its face

    @property
    def area(self) -> float:
        return self.width * (self.head - self.sill)


def apertures(world: World) -> list[Aperture]:
    """The world's daylight apertures (``daylight.apertures``), in that order."""
    if world.daylight is None:
        return []
    objects = {o.name: o for o in world.objects}
    return [_aperture(objects[name]) for name in world.daylight.apertures]


def _aperture(obj: Object) -> Aperture:
    w, d, h = object_size(obj)
    base = base_height(obj, math.nan)  # windows and doors hang on walls: no ceiling enters
    f = math.radians(obj.facing)
    inward = np.array([math.sin(f), math.cos(f), 0.0])
    right = np.array([math.cos(f), -math.sin(f), 0.0])
    frame = FRAME_M if obj.type == "window" else 0.0
    return Aperture(
        name=obj.name,
        centre=np.array([obj.position[0], obj.position[1], 0.0]),
        right=right,
        inward=inward,
        width=w - 2 * frame,
        sill=base + frame,
        head=base + h - frame,
        front=d / 2 + 0.01,
    )


def incoming(aperture: Aperture, sun: Sun) -> float:
    """cos of the sun's incidence on the aperture from outside (0 where it shines from inside)."""
    return max(0.0, -float(sun_vector(sun) @ aperture.inward)) if sun.elevation > 0 else 0.0


def _boxes(parts: list[Part]) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounds (n, 3) low and high of each part (a turned part: its footprint's bounds)."""
    lo, hi = np.empty((len(parts), 3)), np.empty((len(parts), 3))
    for k, p in enumerate(parts):
        xy = p.corners_xy()
        height = p.size[0] if p.shape == "cylinder" and p.axis == "x" else p.size[2]
        lo[k] = (*xy.min(0), p.center[2] - height / 2)
        hi[k] = (*xy.max(0), p.center[2] + height / 2)
    return lo, hi


def _blocked(points: np.ndarray, toward: np.ndarray, length: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Whether the segment from each point along ``toward`` for ``length`` metres crosses any box
    (slab test): a box the point lies inside counts, one whose face it lies on and leaves does not."""
    out = np.zeros(len(points), bool)
    inv = 1.0 / np.where(np.abs(toward) < 1e-12, 1e-12, toward)
    for start in range(0, len(points), 256):
        p = points[start : start + 256, None, :]
        t0 = (lo[None] - p) * inv
        t1 = (hi[None] - p) * inv
        near = np.minimum(t0, t1).max(axis=2)
        far = np.maximum(t0, t1).min(axis=2)
        hit = (near < far) & (far > 1e-6) & (near < length[start : start + 256, None])
        out[start : start + 256] = hit.any(axis=1)
    return out


def sunlit_parts(world: World, parts: list[Part]) -> list[Part]:
    """The sunlit patches of ``world.sun`` through its apertures on the floor and on the tops of
    ``parts`` (the world's other parts), as thin plain slabs named ``sun/<aperture>/<k>``."""
    sun = world.sun
    if sun is None or sun.elevation <= 0 or sun.direct <= 0:
        return []
    s = sun_vector(sun)
    lo, hi = _boxes(parts)
    glow = sun.direct * s[2]
    out: list[Part] = []
    for ap in apertures(world):
        if incoming(ap, sun) <= 0:
            continue
        face = ap.centre + ap.inward * ap.front
        # Upward-facing surfaces whose top is below the aperture's head: the floor of each space
        # and each part's top, each sampled in cells and tested against the aperture and the parts.
        surfaces = _surfaces_below(world, parts, lo, hi, ap.head)
        k = 0
        for top, (x0, y0, x1, y1), rgb in surfaces:
            corners = []
            for u in (-ap.width / 2, ap.width / 2):
                for z in (ap.sill, ap.head):
                    p = face + ap.right * u + np.array([0.0, 0.0, z])
                    t = (z - top) / s[2]
                    corners.append(p[:2] - s[:2] * t)
            corners_xy = np.array(corners)
            bx0, by0 = np.maximum(corners_xy.min(0), (x0, y0))
            bx1, by1 = np.minimum(corners_xy.max(0), (x1, y1))
            if bx0 >= bx1 or by0 >= by1:
                continue
            xs = np.arange(bx0 + PATCH_CELL_M / 2, bx1, PATCH_CELL_M)
            ys = np.arange(by0 + PATCH_CELL_M / 2, by1, PATCH_CELL_M)
            if not len(xs) or not len(ys):
                continue
            gx, gy = np.meshgrid(xs, ys)
            cells = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, top)])
            # Where each cell's ray towards the sun crosses the aperture's plane.
            t = ((face - cells) @ ap.inward) / float(s @ ap.inward)
            hit = cells + t[:, None] * s[None]
            u = (hit - face) @ ap.right
            inside = (t > 0) & (np.abs(u) <= ap.width / 2) & (hit[:, 2] >= ap.sill) & (hit[:, 2] <= ap.head)
            lit = inside.copy()
            if inside.any():
                lit[inside] = ~_blocked(cells[inside], s, t[inside], lo, hi)
            grid = lit.reshape(gx.shape)
            for row, y in enumerate(ys):
                runs = np.flatnonzero(np.diff(np.concatenate([[0], grid[row].astype(np.int8), [0]])))
                for a, b in zip(runs[::2], runs[1::2]):
                    xa, xb = xs[a] - PATCH_CELL_M / 2, xs[b - 1] + PATCH_CELL_M / 2
                    out.append(
                        Part(
                            name=f"sun/{ap.name}/{k}",
                            shape="box",
                            center=(float((xa + xb) / 2), float(y), top + PATCH_THICKNESS_M / 2),
                            size=(float(xb - xa), PATCH_CELL_M, PATCH_THICKNESS_M),
                            rgb=rgb,
                            emission=round(float(glow), 6),
                        )
                    )
                    k += 1
    return out


def _surfaces_below(world: World, parts: list[Part], lo: np.ndarray, hi: np.ndarray, head: float):
    """(top height, (x0, y0, x1, y1), colour) of each indoor floor and each part's top below ``head``."""
    out = []
    for space in world.spaces:
        if not space.outdoor:
            rgb = world.material(space.floor_material).color
            out.append((0.0, (*space.min, *space.max), rgb))
    for k, p in enumerate(parts):
        top = float(hi[k, 2])
        if 0.05 < top < head and p.shape == "box" and p.yaw % 90 == 0:
            rgb = world.material(p.material).color if p.material else (p.rgb or (0.5, 0.5, 0.5))
            out.append((top, (lo[k, 0], lo[k, 1], hi[k, 0], hi[k, 1]), rgb))
    return out


def daylight_flux(world: World) -> tuple[float, float]:
    """(direct, diffuse) flux entering the world's rooms through its apertures: the sun's direct
    normal irradiance times cos(incidence) times each aperture's area, and the sky's."""
    if world.sun is None:
        return 0.0, 0.0
    direct = sum(world.sun.direct * incoming(a, world.sun) * a.area for a in apertures(world))
    diffuse = sum(world.sun.sky * a.area for a in apertures(world)) if world.sun.elevation > 0 else 0.0
    return direct, diffuse
