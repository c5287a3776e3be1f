"""Parametric furniture: each type turns one spec object into primitive parts.

Parts are built in the object's frame (x to the right seen from the front, y towards the
front, z up from the base, footprint centred on the origin) and then placed in the world.
Colour variation (book spines, papers, windows) is drawn from a generator seeded by the
world seed and the object's name, so a spec always builds the same parts.
"""

from __future__ import annotations

import numpy as np

from worlds.parts import (
    BOOK_COLOURS,
    CABLE_COLOURS,
    PAPER_COLOURS,
    SIGN_COLOURS,
    FurnitureType,
    Part,
    _Builder,
    _colour,
    _gray,
    _rot,
)
from worlds.spec import Object


def _bookshelf(b: _Builder):
    w, d, h, t = b.w, b.d, b.h, 0.02
    shelves = int(b.obj.param("shelves", 5))
    b.box(-w / 2, -w / 2 + t, -d / 2, d / 2, 0, h)
    b.box(w / 2 - t, w / 2, -d / 2, d / 2, 0, h)
    b.box(-w / 2, w / 2, -d / 2, -d / 2 + t, 0, h)
    gap = (h - t) / shelves
    for k in range(shelves + 1):
        b.box(-w / 2 + t, w / 2 - t, -d / 2 + t, d / 2, k * gap, k * gap + t)
    for k in range(shelves):
        x = -w / 2 + t
        while x < w / 2 - t - 0.05:
            bw = float(b.rng.uniform(0.02, 0.06))
            if b.rng.random() < 0.08:  # an empty gap
                x += bw * 2
                continue
            bh = float(b.rng.uniform(0.55, 0.92)) * (gap - t)
            x1 = min(x + bw, w / 2 - t)
            b.box(x, x1, -d / 2 + t, d / 2 - 0.03, k * gap + t, k * gap + t + bh, rgb=_colour(b, BOOK_COLOURS))
            x = x1 + 0.002


def _cabinet_bank(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2 - PLINTH_RECESS, 0, PLINTH_HEIGHT, rgb=PLINTH_RGB)
    b.box(-w / 2, w / 2, -d / 2, d / 2 - 0.02, PLINTH_HEIGHT, h)
    doors = max(1, int(round(b.obj.param("doors", max(1, round(w / 0.5))))))
    dw = w / doors
    for k in range(doors):
        x0 = -w / 2 + k * dw
        b.box(x0 + 0.01, x0 + dw - 0.01, d / 2 - 0.02, d / 2, 0.08, h - 0.02, rgb=_gray(b, 0.55, 0.7))
        hx = x0 + (dw - 0.06 if k % 2 == 0 else 0.06)
        b.box(hx - 0.01, hx + 0.01, d / 2, d / 2 + 0.025, h * 0.45, h * 0.6, rgb=HANDLE_RGB)


# Base units as laboratory casework is built: a recessed dark plinth (toe kick), a drawer row
# under the top and doors below it, each front with a gap around it and a handle.
PLINTH_HEIGHT = 0.1
PLINTH_RECESS = 0.06
PLINTH_RGB = (0.08, 0.08, 0.08)
HANDLE_RGB = (0.15, 0.15, 0.15)
GAP_RGB = (0.05, 0.05, 0.05)  # the shadowed gap between fronts
DRAWER_HEIGHT = 0.16
FRONT_GAP = 0.006


def _base_fronts(b: _Builder, y_face: float, sign: float, z_top: float) -> None:
    """Drawers and doors on the face at local ``y_face`` (outward along ``sign`` y), between
    the plinth and ``z_top``: 0.5-0.6 m wide fronts proud of a dark backing, handles on each."""
    w = b.w
    units = max(1, int(round(w / 0.6)))
    uw = w / units
    z_drawer = z_top - DRAWER_HEIGHT
    back, front = sorted((y_face, y_face + sign * 0.02))
    b.box(-w / 2, w / 2, *sorted((y_face - sign * 0.005, y_face)), PLINTH_HEIGHT, z_top, rgb=GAP_RGB)
    grip = sorted((y_face + sign * 0.02, y_face + sign * 0.04))
    for k in range(units):
        x0, x1 = -w / 2 + k * uw + FRONT_GAP / 2, -w / 2 + (k + 1) * uw - FRONT_GAP / 2
        b.box(x0, x1, back, front, z_drawer + FRONT_GAP / 2, z_top - FRONT_GAP / 2)
        b.box(x0, x1, back, front, PLINTH_HEIGHT + FRONT_GAP / 2, z_drawer - FRONT_GAP / 2)
        xc = (x0 + x1) / 2
        b.box(xc - 0.06, xc + 0.06, *grip, z_drawer + 0.07, z_drawer + 0.09, rgb=HANDLE_RGB)
        hx = x1 - 0.05 if k % 2 == 0 else x0 + 0.05
        b.box(hx - 0.01, hx + 0.01, *grip, z_drawer - 0.25, z_drawer - 0.1, rgb=HANDLE_RGB)


def _countertop(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2 - 0.05 - PLINTH_RECESS, 0, PLINTH_HEIGHT, rgb=PLINTH_RGB)
    b.box(-w / 2, w / 2, -d / 2, d / 2 - 0.07, PLINTH_HEIGHT, h - 0.04)
    b.box(-w / 2, w / 2, -d / 2, d / 2, h - 0.04, h, rgb=(0.12, 0.12, 0.12))
    _base_fronts(b, d / 2 - 0.07, 1.0, h - 0.05)


def _lab_bench(b: _Builder):
    w, d, h = b.w, b.d, b.h
    # An island: casework on both long sides under an overhanging dark top.
    b.box(
        -w / 2 + 0.05,
        w / 2 - 0.05,
        -d / 2 + 0.05 + PLINTH_RECESS,
        d / 2 - 0.05 - PLINTH_RECESS,
        0,
        PLINTH_HEIGHT,
        rgb=PLINTH_RGB,
    )
    b.box(-w / 2 + 0.05, w / 2 - 0.05, -d / 2 + 0.07, d / 2 - 0.07, PLINTH_HEIGHT, h - 0.04)
    b.box(-w / 2, w / 2, -d / 2, d / 2, h - 0.04, h, rgb=(0.1, 0.1, 0.1))
    for sign in (1.0, -1.0):
        _base_fronts(b, sign * (d / 2 - 0.07), sign, h - 0.05)


def _fume_hood(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, 0.9)
    b.box(-w / 2, w / 2, -d / 2, d / 2 - 0.1, 0.9, h)
    b.box(-w / 2 + 0.08, w / 2 - 0.08, d / 2 - 0.1, d / 2 - 0.08, 1.0, h - 0.35, rgb=(0.55, 0.65, 0.7))
    b.box(-w / 2, w / 2, d / 2 - 0.12, d / 2, h - 0.35, h, rgb=(0.85, 0.85, 0.8))
    b.box(-0.15, 0.15, -0.15, 0.15, h, h + 0.4, rgb=(0.7, 0.7, 0.7))


def _refrigerator(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h)
    b.box(-w / 2, w / 2, d / 2, d / 2 + 0.005, h * 0.62, h * 0.63, rgb=(0.2, 0.2, 0.2))
    b.box(w / 2 - 0.08, w / 2 - 0.05, d / 2, d / 2 + 0.04, h * 0.3, h * 0.58, rgb=(0.3, 0.3, 0.3))
    b.box(w / 2 - 0.08, w / 2 - 0.05, d / 2, d / 2 + 0.04, h * 0.67, h * 0.85, rgb=(0.3, 0.3, 0.3))


def _card_catalog(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2 - 0.02, 0, h)
    cols, rows = int(b.obj.param("columns", 4)), int(b.obj.param("rows", 6))
    for i in range(cols):
        for j in range(rows):
            x0, z0 = -w / 2 + i * w / cols, 0.1 + j * (h - 0.15) / rows
            b.box(
                x0 + 0.01,
                x0 + w / cols - 0.01,
                d / 2 - 0.02,
                d / 2,
                z0 + 0.01,
                z0 + (h - 0.15) / rows - 0.01,
                rgb=_gray(b, 0.45, 0.6),
            )
            xc, zc = x0 + w / cols / 2, z0 + (h - 0.15) / rows / 2
            b.box(xc - 0.015, xc + 0.015, d / 2, d / 2 + 0.015, zc - 0.008, zc + 0.008, rgb=(0.8, 0.75, 0.5))


def _chalkboard(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=(0.45, 0.3, 0.15))
    b.box(-w / 2 + 0.04, w / 2 - 0.04, -d / 2, d / 2 + 0.005, 0.04, h - 0.04)
    b.box(-w / 2, w / 2, d / 2, d / 2 + 0.06, 0, 0.03, rgb=(0.45, 0.3, 0.15))


def _door(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2 - 0.05, w / 2 + 0.05, -d / 2, d / 2, 0, h + 0.05, rgb=_gray(b, 0.3, 0.4))
    b.box(-w / 2, w / 2, -d / 2, d / 2 + 0.01, 0, h)
    b.box(w / 2 - 0.12, w / 2 - 0.06, d / 2 + 0.01, d / 2 + 0.06, 0.95, 1.0, rgb=(0.75, 0.7, 0.5))
    if b.obj.param("window", 0) > 0:
        b.box(-0.1, 0.1, d / 2 + 0.01, d / 2 + 0.015, 1.3, 1.9, rgb=(0.25, 0.3, 0.35))


def _ceiling_light(b: _Builder):
    b.box(-b.w / 2, b.w / 2, -b.d / 2, b.d / 2, 0, b.h, rgb=(1.0, 1.0, 0.97), emission=0.8)


def _pillar(b: _Builder):
    b.box(-b.w / 2, b.w / 2, -b.d / 2, b.d / 2, 0, b.h)


def _poster(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=_colour(b, PAPER_COLOURS))
    for k in range(int(b.obj.param("stripes", 3))):
        z0 = float(b.rng.uniform(0.05, 0.8)) * h
        b.box(
            -w / 2 + 0.04,
            w / 2 - 0.04,
            d / 2,
            d / 2 + 0.003,
            z0,
            min(h - 0.02, z0 + 0.06 * h),
            rgb=_colour(b, BOOK_COLOURS),
        )


def _notice_board(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=(0.6, 0.45, 0.3))
    for _ in range(int(b.obj.param("papers", max(2, int(w * h * 10))))):
        pw, ph = float(b.rng.uniform(0.15, 0.25)), float(b.rng.uniform(0.2, 0.3))
        x0, z0 = float(b.rng.uniform(-w / 2, w / 2 - pw)), float(b.rng.uniform(0, max(0.01, h - ph)))
        b.box(x0, x0 + pw, d / 2, d / 2 + 0.004, z0, z0 + ph, rgb=_colour(b, PAPER_COLOURS))


def _fire_extinguisher(b: _Builder):
    b.cylinder(0, 0, 0, b.h * 0.85, b.w, rgb=(0.75, 0.05, 0.05))
    b.cylinder(0, 0, b.h * 0.85, b.h, b.w * 0.4, rgb=(0.1, 0.1, 0.1))


def _bench(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, h - 0.05, h)
    for x in (-w / 2 + 0.1, w / 2 - 0.1):
        b.box(x - 0.03, x + 0.03, -d / 2 + 0.05, d / 2 - 0.05, 0, h - 0.05, rgb=(0.2, 0.2, 0.2))


def _bin(b: _Builder):
    b.cylinder(0, 0, 0, b.h, b.w)


def _pipe(b: _Builder):
    b.cylinder(0, 0, 0, b.h, b.d, axis="x")


def _tree(b: _Builder):
    trunk = b.h * 0.45
    b.cylinder(0, 0, 0, trunk, b.w * 0.12, rgb=(0.35, 0.25, 0.15))
    levels = 3
    for k in range(levels):
        s = b.w * (1.0 - 0.25 * k)
        z0 = trunk + k * (b.h - trunk) / levels
        b.box(
            -s / 2,
            s / 2,
            -s / 2,
            s / 2,
            z0,
            z0 + (b.h - trunk) / levels,
            rgb=_colour(b, [(0.15, 0.4, 0.12), (0.25, 0.5, 0.15)]),
        )


def _facade(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h)
    floors, bays = max(1, int(h / 3.2)), max(1, int(w / 2.5))
    for i in range(bays):
        for j in range(floors):
            x0, z0 = -w / 2 + i * w / bays, 0.9 + j * h / floors
            bright = b.rng.random() < 0.3
            b.box(
                x0 + 0.4,
                x0 + w / bays - 0.4,
                d / 2,
                d / 2 + 0.02,
                z0,
                min(h - 0.2, z0 + 1.6),
                rgb=(0.75, 0.8, 0.85) if bright else (0.15, 0.18, 0.22),
            )


def _locker_bank(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2 - 0.01, 0, h)
    n = max(1, int(round(w / 0.3)))
    for k in range(n):
        x0 = -w / 2 + k * w / n
        b.box(x0 + 0.005, x0 + w / n - 0.005, d / 2 - 0.01, d / 2, 0.1, h - 0.02)
        for v in range(3):
            z = h - 0.15 - v * 0.04
            b.box(x0 + 0.06, x0 + w / n - 0.06, d / 2, d / 2 + 0.004, z, z + 0.015, rgb=(0.15, 0.15, 0.15))
        b.box(x0 + w / n - 0.06, x0 + w / n - 0.04, d / 2, d / 2 + 0.02, 1.0, 1.1, rgb=(0.7, 0.7, 0.7))


def _window(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=(0.9, 0.9, 0.9))
    b.box(-w / 2 + 0.05, w / 2 - 0.05, -d / 2, d / 2 + 0.005, 0.05, h - 0.05, rgb=(0.85, 0.92, 1.0), emission=0.6)
    b.box(-0.02, 0.02, d / 2, d / 2 + 0.01, 0.05, h - 0.05, rgb=(0.9, 0.9, 0.9))


def _glass_wall(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=(0.6, 0.7, 0.75))
    panes = max(1, int(round(w / 1.2)))
    for k in range(panes + 1):
        x = -w / 2 + k * w / panes
        b.box(x - 0.03, x + 0.03, d / 2, d / 2 + 0.02, 0, h, rgb=(0.3, 0.3, 0.32))


def _lamp_post(b: _Builder):
    b.cylinder(0, 0, 0, b.h, 0.1, rgb=(0.2, 0.2, 0.22))
    b.box(-0.15, 0.15, -0.15, 0.15, b.h, b.h + 0.3, rgb=(0.95, 0.95, 0.85), emission=0.5)


def _block(b: _Builder):
    b.box(-b.w / 2, b.w / 2, -b.d / 2, b.d / 2, 0, b.h)


def _clock(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=(0.1, 0.1, 0.1))
    b.box(-w / 2 + 0.02, w / 2 - 0.02, d / 2, d / 2 + 0.003, 0.02, h - 0.02, rgb=(0.95, 0.95, 0.92))
    b.box(-0.006, 0.006, d / 2 + 0.003, d / 2 + 0.006, h / 2, h / 2 + 0.4 * h / 2, rgb=(0.05, 0.05, 0.05))
    b.box(0.0, 0.3 * w, d / 2 + 0.003, d / 2 + 0.006, h / 2 - 0.006, h / 2 + 0.006, rgb=(0.05, 0.05, 0.05))


def _switch(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=_gray(b, 0.85, 0.95))
    b.box(-w / 4, w / 4, d / 2, d / 2 + 0.006, h * 0.3, h * 0.7, rgb=_gray(b, 0.7, 0.8))


def _socket(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=_gray(b, 0.85, 0.95))
    for x in (-w / 5, w / 5):
        b.box(x - 0.004, x + 0.004, d / 2, d / 2 + 0.002, h * 0.35, h * 0.65, rgb=(0.1, 0.1, 0.1))


def _sign(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, h, rgb=_colour(b, SIGN_COLOURS))
    # A line of lettering: dark blocks of seeded widths.
    x = -w / 2 + 0.03
    while x < w / 2 - 0.05:
        lw = float(b.rng.uniform(0.01, 0.05))
        b.box(x, x + lw, d / 2, d / 2 + 0.002, h * 0.3, h * 0.7, rgb=(0.95, 0.95, 0.95))
        x += lw + float(b.rng.uniform(0.008, 0.03))


def _cable_tray(b: _Builder):
    w, d, h = b.w, b.d, b.h
    b.box(-w / 2, w / 2, -d / 2, d / 2, 0, 0.01, rgb=_gray(b, 0.55, 0.7))
    b.box(-w / 2, w / 2, d / 2 - 0.01, d / 2, 0, h, rgb=_gray(b, 0.55, 0.7))
    for k in range(int(b.rng.integers(1, 4))):  # the cables in it
        z = 0.012 + k * 0.012
        b.box(-w / 2, w / 2, -d / 2 + 0.01, d / 2 - 0.02, z, z + 0.01, rgb=_colour(b, CABLE_COLOURS))


TYPES: dict[str, FurnitureType] = {
    "bookshelf": FurnitureType((1.0, 0.35, 2.0), "floor", 0.0, {"shelves": (1, 12)}, _bookshelf),
    "cabinet_bank": FurnitureType((2.0, 0.6, 2.1), "floor", 0.0, {"doors": (1, 40)}, _cabinet_bank),
    "countertop": FurnitureType((2.0, 0.65, 0.92), "floor", 0.0, {}, _countertop),
    "lab_bench": FurnitureType((3.0, 1.2, 0.92), "floor", 0.0, {}, _lab_bench),
    "fume_hood": FurnitureType((1.5, 0.8, 2.3), "floor", 0.0, {}, _fume_hood),
    "refrigerator": FurnitureType((0.8, 0.75, 1.8), "floor", 0.0, {}, _refrigerator),
    "card_catalog": FurnitureType((0.8, 0.5, 1.3), "floor", 0.0, {"columns": (1, 12), "rows": (1, 20)}, _card_catalog),
    "chalkboard": FurnitureType((3.0, 0.03, 1.2), "wall", 0.85, {}, _chalkboard),
    "door": FurnitureType((0.9, 0.05, 2.1), "wall", 0.0, {"window": (0, 1)}, _door),
    "ceiling_light": FurnitureType((1.2, 0.3, 0.04), "ceiling", 0.0, {}, _ceiling_light),
    "pillar": FurnitureType((0.038, 0.032, 1.9), "floor", 0.0, {}, _pillar),
    "poster": FurnitureType((0.6, 0.01, 0.8), "wall", 1.2, {"stripes": (0, 10)}, _poster),
    "notice_board": FurnitureType((1.2, 0.02, 0.9), "wall", 1.0, {"papers": (0, 60)}, _notice_board),
    "fire_extinguisher": FurnitureType((0.16, 0.16, 0.55), "wall", 0.4, {}, _fire_extinguisher),
    "bench": FurnitureType((1.5, 0.45, 0.45), "floor", 0.0, {}, _bench),
    "bin": FurnitureType((0.4, 0.4, 0.7), "floor", 0.0, {}, _bin),
    "pipe": FurnitureType((3.0, 0.1, 0.1), "wall", 2.3, {}, _pipe),
    "tree": FurnitureType((2.5, 2.5, 6.0), "floor", 0.0, {}, _tree),
    "building_facade": FurnitureType((20.0, 1.0, 12.0), "floor", 0.0, {}, _facade),
    "locker_bank": FurnitureType((3.0, 0.4, 1.8), "floor", 0.0, {}, _locker_bank),
    "window": FurnitureType((1.2, 0.05, 1.2), "wall", 1.0, {}, _window),
    "glass_wall": FurnitureType((4.0, 0.05, 2.6), "floor", 0.0, {}, _glass_wall),
    "lamp_post": FurnitureType((0.3, 0.3, 4.0), "floor", 0.0, {}, _lamp_post),
    "block": FurnitureType((1.0, 1.0, 1.0), "floor", 0.0, {}, _block),
    "clock": FurnitureType((0.3, 0.04, 0.3), "wall", 2.1, {}, _clock),
    "switch": FurnitureType((0.08, 0.015, 0.12), "wall", 1.05, {}, _switch),
    "socket": FurnitureType((0.08, 0.015, 0.08), "wall", 0.3, {}, _socket),
    "sign": FurnitureType((0.35, 0.01, 0.12), "wall", 2.0, {}, _sign),
    "cable_tray": FurnitureType((3.0, 0.1, 0.05), "wall", 2.45, {}, _cable_tray),
}


def object_size(obj: Object) -> tuple[float, float, float]:
    return obj.size if obj.size is not None else TYPES[obj.type].size


def object_parts(obj: Object, *, material: str, seed: int, ceiling: float) -> list[Part]:
    """The world-frame parts of one object (``ceiling``: the height of the space it is in)."""
    kind = TYPES[obj.type]
    builder = _Builder(obj, object_size(obj), material, seed)
    kind.build(builder)
    return place_parts(obj, builder, base_height(obj, ceiling))


def base_height(obj: Object, ceiling: float) -> float:
    """The height of an object's base: its own ``z``, else its type's mount."""
    kind = TYPES[obj.type]
    return obj.z if obj.z is not None else (ceiling - object_size(obj)[2] if kind.mount == "ceiling" else kind.z)


def place_parts(obj: Object, builder: "_Builder", base: float, *, prefix: str = "") -> list[Part]:
    """The builder's parts (in ``obj``'s frame) placed in the world, named ``{obj.name}/{prefix}{k}``."""
    size = object_size(obj)
    rot = _rot(obj.facing)
    parts = []
    for k, (shape, geom, mat, rgb, emission, axis) in enumerate(builder.parts):
        if shape == "box":
            x0, x1, y0, y1, z0, z1 = geom
            centre_local, extent = ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2), (x1 - x0, y1 - y0, z1 - z0)
        else:
            x, y, z0, z1, dia = geom
            # A horizontal pipe runs along local x at its radius above the base.
            centre_local = (x, y, (z0 + z1) / 2) if axis == "z" else (x, y, dia / 2)
            extent = (dia, dia, z1 - z0) if axis == "z" else (dia, dia, size[0])
        cx, cy = rot @ np.array(centre_local[:2]) + np.array(obj.position)
        parts.append(
            Part(
                name=f"{obj.name}/{prefix}{k}",
                shape=shape,
                center=(round(float(cx), 6), round(float(cy), 6), round(base + centre_local[2], 6)),
                size=tuple(round(float(v), 6) for v in extent),
                yaw=obj.facing,
                material=mat if rgb is None else "",
                rgb=rgb,
                emission=emission,
                axis=axis,
            )
        )
    return parts
