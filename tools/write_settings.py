"""Authoring aid: writes the twelve aliasing settings (worlds/builtin/*.toml, Table 1 of the paper).

The TOML files are the source of truth and are committed; rerun this only to regenerate them."""

import textwrap
from pathlib import Path

BUILTIN = Path(__file__).resolve().parents[1] / "worlds" / "builtin"
HEAD = """# {title}
name = "{name}"
description = "{desc}"
seed = 0
camera_height = 1.28
{ambient}
[dressing]
level = {clutter}   # as sparse as the corridor's clutter: these settings were chosen for homogeneity

[clutter]
level = {clutter}
max_objects = {max_clutter}
zones = [
  {{ space = "{space}", side = "north", start = 0.5, stop = {zl}, depth = {zd} }},
  {{ space = "{space}", side = "south", start = 0.5, stop = {zl}, depth = {zd} }},
]

[[spaces]]
name = "{space}"
min = [0.0, 0.0]
max = [{L}, {W}]
height = {H}
wall_material = "wall"
floor_material = "floor"
{ceiling}{outdoor}
[survey]
origin = [3.0, {oy}]
pitch = 0.127
regions = [{{ name = "centre", transects = [1, 5], points = [1, 180] }}]

[[trajectories]]
name = "centre"
waypoints = [[1.0, {cy}], [{tl}, {cy}]]

[[lights]]
position = [2.0, {cy}, {lz}]
intensity = {li}
count = 7
step = [{ls}, 0.0, 0.0]
"""


def write(
    name, title, desc, L, W, H, mats, body, *, ambient=None, clutter=0.1, max_clutter=40, zd=0.5, outdoor=False, li=0.14
):
    cy = round(W / 2, 3)
    # Indoors the uniform light is the room's inter-reflection (worlds.lighting); outdoors the sky's,
    # which for the walkway is the level it had when its 0.45 was shared among its 7 lamps and
    # attenuated with distance from each (0.012-0.026 along the path, mean 0.021).
    txt = HEAD.format(
        title=title,
        name=name,
        desc=desc,
        ambient="" if ambient is None else f"ambient = {ambient}\n",
        clutter=clutter,
        max_clutter=max_clutter,
        space="walkway" if outdoor else "corridor",
        zl=L - 0.5,
        zd=zd,
        L=L,
        W=W,
        H=H,
        ceiling="" if outdoor else 'ceiling_material = "ceiling"\n',
        outdoor="outdoor = true\n" if outdoor else "",
        oy=round(cy - 2 * 0.127, 3),
        cy=cy,
        tl=L - 1.0,
        lz=(6.0 if outdoor else H - 0.2),
        li=li,
        ls=round((L - 4.0) / 6, 3),
    )
    txt += "\n[materials]\n" + "\n".join(f"{k} = {v}" for k, v in mats.items()) + "\n"
    txt += textwrap.dedent(body)
    (BUILTIN / f"{name}.toml").write_text(txt)


WHITE = '{ color = [0.90, 0.90, 0.88], texture = "noise", texture_size = 3.0, contrast = 0.05 }'
TILE = '{ color = [0.90, 0.90, 0.88], texture = "tiles", texture_size = 1.2, contrast = 0.15 }'


def floor(c, kind="concrete", size=0.8, con=0.25):
    return f'{{ color = [{c[0]}, {c[1]}, {c[2]}], texture = "{kind}", texture_size = {size}, contrast = {con} }}'


DOOR = '{ color = [0.50, 0.34, 0.20], texture = "wood", texture_size = 1.0, contrast = 0.25 }'


def rep(kind, name, x, y, facing, count, step, extra=""):
    return f'''
[[repeat]]
count = {count}
step = [{step}, 0.0]
object = {{ type = "{kind}", name = "{name}", position = [{x}, {y}], facing = {facing}{extra} }}
'''


def lights_ceiling(L, W):
    n = int((L - 2) / 2.5)
    return rep("ceiling_light", "panel", 1.5, round(W / 2, 3), 0, n, 2.5)


L = 30.0
# 1 GLC F2: white walls, few objects, evenly spaced office doors.
W = 2.2
write(
    "glc_f2",
    "Modelled on GLC F2: white walls, few objects, evenly spaced office doors.",
    "A corridor with white walls, few objects on the walls and multiple "
    "evenly spaced office doors (the paper's most aliasing-prone setting).",
    L,
    W,
    2.7,
    {"wall": WHITE, "floor": floor((0.6, 0.6, 0.58), "tiles", 0.6, 0.1), "ceiling": TILE, "door": DOOR},
    rep("door", "door_n", 2.5, round(W - 0.03, 3), 180, 9, 3.2, ', material = "door"')
    + rep("door", "door_s", 4.1, 0.03, 0, 8, 3.2, ', material = "door"')
    + lights_ceiling(L, W),
    clutter=0.05,
)
# 2 CEC F4: homogeneous beige, doors at 4 m, very few objects.
W = 2.4
write(
    "cec_f4",
    "Modelled on CEC F4: homogeneous beige walls, regular doors, almost bare.",
    "A homogeneous corridor: plain beige walls, doors every 4 "
    "m on both sides facing each other, one fire extinguisher.",
    L,
    W,
    2.8,
    {
        "wall": '{ color = [0.85, 0.80, 0.70], texture = "noise", texture_size = 3.0, contrast = 0.05 }',
        "floor": floor((0.45, 0.42, 0.40), "carpet", 0.5, 0.15),
        "ceiling": TILE,
        "door": "{ color = [0.70, 0.66, 0.58] }",
    },
    rep("door", "door_n", 2.5, round(W - 0.03, 3), 180, 7, 4.0, ', material = "door"')
    + rep("door", "door_s", 2.5, 0.03, 0, 7, 4.0, ', material = "door"')
    + lights_ceiling(L, W)
    + '\n[[objects]]\ntype = "fire_extinguisher"\nname = "extinguisher"\nposition = [15.0, 0.09]\n',
    clutter=0.05,
)
# 3 CEC F1: wide, glass wall on one side, notice boards on the other.
W = 3.2
write(
    "cec_f1",
    "Modelled on CEC F1: a wide ground-floor corridor, a glass wall and notice boards.",
    "A wide corridor with a glass wall along its south side and notice boards between doors on its north side.",
    L,
    W,
    3.2,
    {
        "wall": '{ color = [0.80, 0.78, 0.74], texture = "noise", texture_size = 2.0, contrast = 0.1 }',
        "floor": floor((0.55, 0.53, 0.50), "concrete", 0.5, 0.3),
        "ceiling": TILE,
        "door": DOOR,
    },
    rep("glass_wall", "glass", 3.0, 0.03, 0, 6, 4.0, ", size = [4.0, 0.05, 2.8]")
    + rep("door", "door_n", 2.0, round(W - 0.03, 3), 180, 6, 5.0, ', material = "door"')
    + rep("notice_board", "board", 4.5, round(W - 0.02, 3), 180, 5, 5.0)
    + lights_ceiling(L, W),
    clutter=0.3,
)
# 4 SEC F1: banks of lockers on both sides.
W = 2.6
write(
    "sec_f1",
    "Modelled on SEC F1: banks of lockers along both walls.",
    "A school-style corridor lined with repeating locker banks on both sides, interrupted by doors.",
    L,
    W,
    2.8,
    {
        "wall": '{ color = [0.88, 0.86, 0.78], texture = "brick", texture_size = 1.0, contrast = 0.1 }',
        "floor": floor((0.5, 0.5, 0.52), "tiles", 0.5, 0.2),
        "ceiling": TILE,
        "locker": "{ color = [0.25, 0.35, 0.55] }",
        "door": DOOR,
    },
    rep(
        "locker_bank", "lockers_n", 2.8, round(W - 0.2, 3), 180, 6, 4.5, ', material = "locker", size = [3.0, 0.4, 1.8]'
    )
    + rep("locker_bank", "lockers_s", 2.8, 0.2, 0, 6, 4.5, ', material = "locker", size = [3.0, 0.4, 1.8]')
    + rep("door", "door_n", 5.05, round(W - 0.03, 3), 180, 5, 4.5, ', material = "door"')
    + lights_ceiling(L, W),
    clutter=0.1,
    zd=0.4,
)
# 5 SEC F2: notice boards and doors alternating, brick south wall.
W = 2.4
write(
    "sec_f2",
    "Modelled on SEC F2: doors and notice boards alternating.",
    "A corridor whose walls alternate office doors and notice boards at a steady rhythm.",
    L,
    W,
    2.8,
    {
        "wall": '{ color = [0.78, 0.74, 0.68], texture = "brick", texture_size = 1.5, contrast = 0.25 }',
        "floor": floor((0.5, 0.46, 0.42), "tiles", 0.6, 0.2),
        "ceiling": TILE,
        "door": DOOR,
    },
    rep("door", "door_n", 2.0, round(W - 0.03, 3), 180, 8, 3.5, ', material = "door"')
    + rep("notice_board", "board_n", 3.75, round(W - 0.02, 3), 180, 7, 3.5)
    + rep("door", "door_s", 3.75, 0.03, 0, 7, 3.5, ', material = "door"')
    + rep("poster", "poster_s", 2.0, 0.01, 0, 8, 3.5)
    + lights_ceiling(L, W),
    clutter=0.2,
)
# 6 SEC F2a: windows along one side, doors on the other.
W = 2.5
write(
    "sec_f2a",
    "Modelled on SEC F2a: a row of windows along one side.",
    "A corridor with regularly spaced windows on its south wall and doors opposite.",
    L,
    W,
    2.8,
    {"wall": WHITE, "floor": floor((0.55, 0.5, 0.45), "wood", 1.0, 0.2), "ceiling": TILE, "door": DOOR},
    rep("window", "window_s", 2.0, 0.03, 0, 10, 2.8, ", size = [1.6, 0.05, 1.3]")
    + rep("door", "door_n", 3.0, round(W - 0.03, 3), 180, 7, 3.8, ', material = "door"')
    + lights_ceiling(L, W),
    clutter=0.15,
)
# 7 RH F1: an older corridor, wood doors, posters, benches, irregular.
W = 2.8
write(
    "rh_f1",
    "Modelled on RH F1: an older, irregularly furnished corridor.",
    "An older corridor with wood doors at irregular intervals, posters, benches and display cabinets.",
    L,
    W,
    3.0,
    {
        "wall": '{ color = [0.82, 0.76, 0.62], texture = "noise", texture_size = 1.5, contrast = 0.15 }',
        "floor": floor((0.45, 0.32, 0.22), "wood", 0.8, 0.35),
        "ceiling": TILE,
        "door": DOOR,
        "wood": '{ color = [0.50, 0.33, 0.18], texture = "wood", texture_size = 0.7, contrast = 0.4 }',
    },
    "".join(
        f'\n[[objects]]\ntype = "door"\nname = "door_{i}"\n'
        f'position = [{x}, {round(W - 0.03, 3)}]\nfacing = 180\nmaterial = "door"\n'
        for i, x in enumerate([2.2, 5.9, 8.1, 13.4, 17.0, 22.6, 26.3])
    )
    + "".join(
        f'\n[[objects]]\ntype = "poster"\nname = "poster_{i}"\nposition = [{x}, 0.01]\n'
        for i, x in enumerate([3.1, 7.7, 12.0, 19.5, 24.8])
    )
    + '\n[[objects]]\ntype = "bookshelf"\nname = "display"\nposition = [10.5, 0.18]\nmaterial = "wood"\n'
    + '\n[[objects]]\ntype = "bench"\nname = "bench"\nposition = [16.0, 0.23]\nmaterial = "wood"\n'
    + lights_ceiling(L, W),
    clutter=0.4,
)
# 8 DH BSMT: basement: painted block walls, pipes, sparse doors.
W = 2.2
write(
    "dh_bsmt",
    "Modelled on DH BSMT: a basement corridor of painted block walls and pipes.",
    "A basement corridor: painted concrete-block walls, pipes along the walls near the ceiling, a few steel doors.",
    L,
    W,
    2.6,
    {
        "wall": '{ color = [0.75, 0.75, 0.70], texture = "brick", texture_size = 1.2, contrast = 0.15 }',
        "floor": floor((0.5, 0.5, 0.5), "concrete", 0.8, 0.3),
        "ceiling": floor((0.6, 0.6, 0.6), "concrete", 1.0, 0.2),
        "steel": "{ color = [0.45, 0.48, 0.5] }",
        "pipe": "{ color = [0.6, 0.2, 0.15] }",
    },
    rep(
        "pipe",
        "pipe_n",
        5.0,
        round(W - 0.08, 3),
        180,
        3,
        10.0,
        ', material = "pipe", size = [10.0, 0.12, 0.12], z = 2.3',
    )
    + rep("pipe", "pipe_s", 5.0, 0.08, 0, 3, 10.0, ', material = "steel", size = [10.0, 0.08, 0.08], z = 2.15')
    + rep("door", "door", 4.0, round(W - 0.03, 3), 180, 4, 7.0, ', material = "steel"')
    + lights_ceiling(L, W),
    clutter=0.1,
    zd=0.4,
)
# 9 EM BSMT: basement with cabinets and a glass wall.
W = 2.6
write(
    "em_bsmt",
    "Modelled on EM BSMT: an engineering basement with cabinets, pipes and a glass wall.",
    "An engineering-building basement: storage cabinets, a glazed workshop wall, pipes and conduit.",
    L,
    W,
    2.9,
    {
        "wall": '{ color = [0.80, 0.80, 0.78], texture = "noise", texture_size = 2.0, contrast = 0.1 }',
        "floor": floor((0.42, 0.45, 0.48), "concrete", 0.7, 0.3),
        "ceiling": TILE,
        "cabinet": '{ color = [0.55, 0.58, 0.55], texture = "noise", texture_size = 1.0, contrast = 0.1 }',
        "pipe": "{ color = [0.7, 0.7, 0.3] }",
        "door": DOOR,
    },
    rep("glass_wall", "workshop", 12.0, 0.03, 0, 3, 4.0, ", size = [4.0, 0.05, 2.6]")
    + rep(
        "cabinet_bank",
        "cabinets",
        3.0,
        round(W - 0.3, 3),
        180,
        4,
        6.0,
        ', material = "cabinet", size = [2.0, 0.5, 2.0]',
    )
    + rep(
        "pipe",
        "conduit",
        5.0,
        round(W - 0.08, 3),
        180,
        3,
        10.0,
        ', material = "pipe", size = [10.0, 0.1, 0.1], z = 2.55',
    )
    + rep("door", "door_s", 3.0, 0.03, 0, 2, 4.5, ', material = "door"')
    + lights_ceiling(L, W),
    clutter=0.25,
    zd=0.45,
)
# 10 C-D TNL: concrete tunnel.
W = 2.5
write(
    "c_d_tnl",
    "Modelled on C-D TNL: an underground concrete tunnel between buildings.",
    "A concrete service tunnel: bare concrete walls, floor and ceiling, pipes on one wall, caged lights every 4 m.",
    L,
    W,
    2.6,
    {
        "wall": floor((0.62, 0.61, 0.58), "concrete", 1.0, 0.3),
        "floor": floor((0.5, 0.49, 0.47), "concrete", 1.0, 0.3),
        "ceiling": floor((0.6, 0.6, 0.58), "concrete", 1.0, 0.25),
        "pipe": "{ color = [0.35, 0.4, 0.45] }",
    },
    rep(
        "pipe",
        "pipe_a",
        5.0,
        round(W - 0.1, 3),
        180,
        3,
        10.0,
        ', material = "pipe", size = [10.0, 0.15, 0.15], z = 2.0',
    )
    + rep(
        "pipe", "pipe_b", 5.0, round(W - 0.1, 3), 180, 3, 10.0, ', material = "pipe", size = [10.0, 0.1, 0.1], z = 2.25'
    )
    + rep("ceiling_light", "cage", 2.0, round(W / 2, 3), 0, 7, 4.0, ", size = [0.4, 0.2, 0.1]"),
    clutter=0.05,
    zd=0.3,
)
# 11 D-E TNL: tunnel with painted band and conduits.
W = 2.8
write(
    "d_e_tnl",
    "Modelled on D-E TNL: a longer concrete tunnel with a painted band and conduits.",
    "A concrete tunnel with a painted dado band, cable trays and lights every 5 m.",
    L,
    W,
    2.7,
    {
        "wall": floor((0.68, 0.66, 0.62), "concrete", 1.2, 0.25),
        "floor": floor((0.45, 0.45, 0.45), "concrete", 0.8, 0.3),
        "ceiling": floor((0.62, 0.62, 0.6), "concrete", 1.0, 0.2),
        "band": "{ color = [0.35, 0.45, 0.6] }",
        "tray": "{ color = [0.55, 0.55, 0.5] }",
    },
    rep(
        "pipe",
        "band_n",
        5.0,
        round(W - 0.01, 3),
        180,
        3,
        10.0,
        ', material = "band", size = [10.0, 0.01, 0.3], z = 0.5',
    )
    + rep("pipe", "band_s", 5.0, 0.01, 0, 3, 10.0, ', material = "band", size = [10.0, 0.01, 0.3], z = 0.5')
    + rep("pipe", "tray", 5.0, 0.12, 0, 3, 10.0, ', material = "tray", size = [10.0, 0.2, 0.2], z = 2.2')
    + rep("ceiling_light", "cage", 2.5, round(W / 2, 3), 0, 6, 5.0, ", size = [0.4, 0.2, 0.1]"),
    clutter=0.05,
    zd=0.3,
)
# 12 Brooks Walk: outdoor walkway with trees and buildings.
W = 6.0
L2 = 40.0
write(
    "brooks_walk",
    "Modelled on Brooks Walk: an outdoor campus walkway with trees and buildings.",
    "An outdoor walkway: irregular trees and lamp posts along both sides, benches and bins, building facades behind.",
    L2,
    W,
    10.0,
    {
        "wall": "{ color = [0.5, 0.5, 0.5] }",
        "floor": floor((0.55, 0.52, 0.48), "brick", 1.0, 0.3),
        "brick": '{ color = [0.62, 0.38, 0.28], texture = "brick", texture_size = 2.0, contrast = 0.3 }',
        "stone": '{ color = [0.78, 0.74, 0.66], texture = "concrete", texture_size = 2.0, contrast = 0.2 }',
    },
    "".join(
        f'\n[[objects]]\ntype = "tree"\nname = "tree_{i}"\nposition = [{x}, {y}]\nsize = [{s}, {s}, {h}]\n'
        for i, (x, y, s, h) in enumerate(
            [
                (2.5, 1.2, 2.2, 6.0),
                (7.8, 4.9, 2.6, 7.5),
                (11.2, 1.0, 1.8, 5.0),
                (16.9, 5.0, 2.0, 6.5),
                (21.5, 1.1, 2.0, 5.5),
                (24.2, 4.8, 2.4, 7.0),
                (30.6, 1.2, 2.2, 6.2),
                (35.1, 4.9, 1.9, 5.2),
                (38.0, 1.0, 1.6, 4.8),
            ]
        )
    )
    + "".join(
        f'\n[[objects]]\ntype = "lamp_post"\nname = "lamp_{i}"\nposition = [{x}, {y}]\n'
        for i, (x, y) in enumerate([(5.0, 0.3), (13.5, 5.7), (19.0, 0.3), (28.0, 5.7), (33.3, 0.3)])
    )
    + '\n[[objects]]\ntype = "bench"\nname = "bench_a"\nposition = [9.0, 5.6]\nfacing = 180\n'
    + '\n[[objects]]\ntype = "bin"\nname = "bin_a"\nposition = [26.0, 0.3]\n'
    + '\n[[objects]]\ntype = "building_facade"\nname = "hall_north"\n'
    'position = [12.0, 6.8]\nfacing = 180\nsize = [18.0, 1.0, 12.0]\nmaterial = "brick"\n'
    + '\n[[objects]]\ntype = "building_facade"\nname = "library_north"\n'
    'position = [32.0, 6.8]\nfacing = 180\nsize = [14.0, 1.0, 9.0]\nmaterial = "stone"\n'
    + '\n[[objects]]\ntype = "building_facade"\nname = "hall_south"\n'
    'position = [20.0, -0.8]\nsize = [22.0, 1.0, 10.0]\nmaterial = "brick"\n',
    outdoor=True,
    clutter=0.2,
    li=0.3,
    ambient=0.021,
)
