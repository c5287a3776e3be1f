"""World to MJCF: an XML string plus its assets, for ``mujoco.MjModel.from_xml_string``.

Every geom is static and collision-free (contype 0): the world is scenery for a camera.
Lighting (``worlds.lighting``) is the spec's fixed lights, ceiling luminaires shining down as
Lambertian panels (spot lights with a 90-degree cut-off and exponent 1), and the uniform
inter-reflected light, drawn as every material's emission: MuJoCo attenuates and spot-limits a
light's own ambient term, and a headlight's ambient would take one of the 8 lights fixed-function
GL draws. The headlight is off: it would follow each cube-face camera and leave seams.

Two forms of the same scene. ``merge=True`` (the default) joins the parts into meshes: the
plain-coloured parts into one mesh per floor cell that takes each part's colour from a texel of a
palette texture, the textured ones into one mesh per material and cell. Fixed-function GL clamps
the lit colour at 1 before a texture multiplies it, so a part whose vertices are lit (emission,
ambient and lamps) above ``LIT_LIMIT`` keeps a plain material of its own colour instead. On a
software rasteriser MuJoCo's classic renderer pays per geom and per vertex: the meshes copy its
own tessellation of its primitives (``worlds.tessellate``), so per-vertex lighting lands on the
same vertices, and drop the grid only along short edges and the sides a small cylinder does not
need. ``merge=False`` writes one primitive geom per part, for debugging and for the tests that
hold the two forms to the same pixels.
"""

from __future__ import annotations

import math
import struct
from xml.sax.saxutils import quoteattr

import numpy as np

from worlds.furniture import Part
from worlds.lighting import ambient_level, attenuation_coefficients, lit_bound
from worlds.model import shell_parts, world_parts
from worlds.rig import rig_parts
from worlds.spec import World
from worlds.tessellate import NUMQUADS, NUMSLICES, NUMSTACKS, Triangles, part_triangles
from worlds.textures import GRAIN_TILE, grain_image, png_bytes, texture_image

SHADOW_MAP = 256  # texels: shadows cost about 12x the render time even at this size (README)
CAMERA = "panorama"  # the one camera every renderer moves to each face
# MuJoCo scales its clipping planes by the model extent; fixing the extent makes znear 1 mm.
EXTENT = 10.0
DEFAULT_RGB = (0.5, 0.5, 0.5)
# Box edges no longer than this (metres) get one quad; longer ones MuJoCo's grid.
COARSE_BELOW = 0.5
# Furniture meshes are cut by floor cells of this side (metres), so each face culls what is behind it.
CELL_M = 2.0
# Plain parts lit (emission, ambient and lamps, brightest channel) up to this share a palette texture.
LIT_LIMIT = 0.95
PALETTE_WIDTH = 4096  # texels in the one-row palette: at most this many plain colours
# The survey rig's geoms are named rig_{frame}_...: the renderer moves the "track" ones to each
# node's track and the "car" ones under the camera, and hides both where a pose has no rig.
RIG_FRAMES = ("track", "car")


def _f(values) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def part_quat(part: Part) -> tuple[float, float, float, float]:
    """MuJoCo quaternion (w, x, y, z) of a part: a compass yaw is a clockwise turn about z;
    x-axis cylinders are first laid down (the z axis turned onto x)."""
    a = -math.radians(part.yaw) / 2
    yaw = (math.cos(a), 0.0, 0.0, math.sin(a))
    if part.shape == "cylinder" and part.axis == "x":
        lay = (math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0)
        w1, x1, y1, z1 = yaw
        w2, x2, y2, z2 = lay
        return (
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        )
    return yaw


def _look(world: World, part: Part, textured) -> tuple[str, tuple[float, float, float], float]:
    """(textured material or "", colour, emission) of a part as MuJoCo shows it."""
    if part.material:
        mat = world.material(part.material)
        return (part.material if part.material in textured else ""), mat.color, mat.emission
    return "", part.rgb or DEFAULT_RGB, part.emission


def msh_bytes(tris: Triangles, origin: np.ndarray, *, texcoords: bool = True) -> bytes:
    """MuJoCo's binary MSH mesh: a header of four int32 counts, then float32 vertices, normals
    and (when ``texcoords``) texture coordinates, one per triangle corner, then int32 faces.
    MuJoCo wants at least four vertices: a lone triangle is written twice."""
    if len(tris) == 1:
        tris = Triangles.concatenate([tris, tris])
    n = len(tris)
    verts = (tris.vertices - origin).reshape(-1, 3).astype("<f4")
    normals = tris.normals.reshape(-1, 3).astype("<f4")
    uv = tris.uv.reshape(-1, 2).astype("<f4") if texcoords else np.zeros((0, 2), "<f4")
    faces = np.arange(3 * n, dtype="<i4")
    return (
        struct.pack("<4i", 3 * n, 3 * n, len(uv), n)
        + verts.tobytes()
        + normals.tobytes()
        + uv.tobytes()
        + faces.tobytes()
    )


def to_mjcf(
    world: World, *, buffer_size: tuple[int, int] = (128, 128), fovy_deg: float = 90.0, merge: bool = True
) -> tuple[str, dict[str, bytes]]:
    """The world as MJCF XML and a dict of asset files (name -> bytes): textures as PNG and, when
    ``merge``, meshes as MSH. The XML includes the camera ``CAMERA`` with a vertical field of
    view ``fovy_deg`` and an off-screen buffer of ``buffer_size`` (width, height) pixels."""
    assets: dict[str, bytes] = {}
    asset_lines = []
    parts = world_parts(world)
    if any(s.outdoor for s in world.spaces):
        sky = _f(world.sky_color)
        asset_lines.append(
            f'<texture name="sky" type="skybox" builtin="flat" rgb1="{sky}" rgb2="{sky}" width="16" height="16"/>'
        )
    ambient = ambient_level(world)
    textured: dict[str, float] = {}  # textured material -> texrepeat
    for name, mat in world.materials:
        image = texture_image(name, mat, world.seed)
        common = f'specular="0" shininess="0" reflectance="0" emission="{mat.emission + ambient:.6g}"'
        if image is None:
            asset_lines.append(
                _plain_material(name, mat.color, mat.emission, ambient, world.surface_detail, merge=merge)
            )
            continue
        file = f"tex_{name}.png"
        assets[file] = png_bytes(image)
        textured[name] = 1.0 / mat.texture_size
        # Merged meshes carry their texture coordinates already scaled.
        repeat = (
            'texrepeat="1 1" texuniform="false"'
            if merge
            else f'texrepeat="{textured[name]:.6g} {textured[name]:.6g}" texuniform="true"'
        )
        asset_lines.append(f'<texture name={quoteattr("tex_" + name)} type="2d" file={quoteattr(file)}/>')
        asset_lines.append(
            f'<material name={quoteattr(name)} texture={quoteattr("tex_" + name)} {repeat} rgba="1 1 1 1" {common}/>'
        )
    body = []
    falloff = _f(attenuation_coefficients(world.light_falloff))
    shadow = "true" if world.shadows else "false"
    for k, light in enumerate(world.lights):
        diffuse = _f(c * light.intensity for c in light.color)
        beam = 'cutoff="90" exponent="1"' if light.beam == "down" else 'cutoff="180" exponent="0"'
        body.append(
            f'<light name="light_{k}" pos="{_f(light.position)}" dir="0 0 -1" directional="false" '
            f'diffuse="{diffuse}" specular="0 0 0" ambient="0 0 0" castshadow="{shadow}" '
            f'attenuation="{falloff}" {beam}/>'
        )
    grain = world.surface_detail > 0
    if grain:
        assets["tex_grain.png"] = png_bytes(grain_image(world.surface_detail, world.seed))
        asset_lines.append('<texture name="tex_grain" type="2d" file="tex_grain.png"/>')
    if merge:
        _merged(world, parts, textured, ambient, assets, asset_lines, body)
    else:
        _primitives(world, parts, ambient, asset_lines, body)
    _rig(world, ambient, assets, asset_lines, body, merge=merge)
    body.append(f'<camera name="{CAMERA}" pos="0 0 0" fovy="{fovy_deg:.9g}"/>')
    xml = "\n".join(
        [
            f"<mujoco model={quoteattr(world.name)}>",
            '  <compiler angle="radian"/>',
            f'  <statistic extent="{EXTENT:g}" center="0 0 0"/>',
            "  <visual>",
            '    <headlight active="0" ambient="0 0 0" diffuse="0 0 0" specular="0 0 0"/>',
            f'    <global offwidth="{buffer_size[0]}" offheight="{buffer_size[1]}"/>',
            f'    <quality shadowsize="{SHADOW_MAP if world.shadows else 0}" offsamples="0" numquads="{NUMQUADS}" '
            f'numslices="{NUMSLICES}" '
            f'numstacks="{NUMSTACKS}"/>',
            '    <map znear="0.001" zfar="60"/>',
            "  </visual>",
            "  <asset>",
            *("    " + line for line in asset_lines),
            "  </asset>",
            "  <worldbody>",
            *("    " + line for line in body),
            "  </worldbody>",
            "</mujoco>",
            "",
        ]
    )
    return xml, assets


def _plain_material(name: str, rgb, emission: float, ambient: float, grain: float, *, merge: bool) -> str:
    """A plain-coloured material lit also by the uniform ``ambient``; with ``grain`` > 0 (and no
    emission of its own: lamps stay uniform) it carries the surface grain, its colour raised by
    1 / (1 - grain) so the mean stays put. Merged meshes bake the grain's repeat into their
    texture coordinates; primitives take it from ``texuniform``."""
    common = f'specular="0" shininess="0" reflectance="0" emission="{emission + ambient:.6g}"'
    if grain <= 0 or emission > 0:
        return f'<material name={quoteattr(name)} rgba="{_f(rgb)} 1" {common}/>'
    lifted = _f(min(1.0, c / (1.0 - grain)) for c in rgb)
    repeat = (
        'texrepeat="1 1" texuniform="false"'
        if merge
        else f'texrepeat="{1 / GRAIN_TILE:.6g} {1 / GRAIN_TILE:.6g}" texuniform="true"'
    )
    return f'<material name={quoteattr(name)} texture="tex_grain" {repeat} rgba="{lifted} 1" {common}/>'


def _primitives(world: World, parts: list[Part], ambient: float, asset_lines: list[str], body: list[str]) -> None:
    colours: dict[tuple, str] = {}
    for part in parts:
        if part.shape == "box":
            size = _f(s / 2 for s in part.size)
            kind = "box"
        else:
            size = _f((part.size[0] / 2, part.size[2] / 2))
            kind = "cylinder"
        if part.material:
            look = f"material={quoteattr(part.material)}"
        elif world.surface_detail > 0 and not part.emission:  # the grain needs a material per colour
            rgb = tuple(part.rgb or DEFAULT_RGB)
            look = f'material="{colours.setdefault(rgb, f"_colour_{len(colours)}")}"'
        else:
            # The geom's rgba overrides its material's; the material carries the emission.
            look = f'rgba="{_f(part.rgb or DEFAULT_RGB)} 1" material="_emissive_{int(round(part.emission * 100))}"'
        body.append(
            f'<geom name={quoteattr(part.name)} type="{kind}" pos="{_f(part.center)}" '
            f'quat="{_f(part_quat(part))}" size="{size}" {look} contype="0" conaffinity="0"/>'
        )
    for rgb, name in colours.items():
        asset_lines.append(_plain_material(name, rgb, 0.0, ambient, world.surface_detail, merge=False))
    plain = [p for p in parts if not p.material and not (world.surface_detail > 0 and not p.emission)]
    for level in sorted({int(round(p.emission * 100)) for p in plain}):
        # rgba at MuJoCo's geom default, which a geom of that colour does not override
        asset_lines.append(
            f'<material name="_emissive_{level}" rgba="0.5 0.5 0.5 1" emission="{level / 100 + ambient:.6g}" '
            'specular="0" shininess="0"/>'
        )


def _merged(
    world: World,
    parts: list[Part],
    textured: dict[str, float],
    ambient: float,
    assets: dict[str, bytes],
    asset_lines: list[str],
    body: list[str],
) -> None:
    # Shells (floors, walls, ceilings) are drawn last: the furniture in front of them is then
    # already in the depth buffer, and the rasteriser skips shading the wall behind it.
    shells = {p.name for space in world.spaces for p in shell_parts(space)}
    groups: dict[tuple[bool, str, tuple[int, int]], list[Triangles]] = {}
    colours: dict[tuple, str] = {}
    emissive: set[str] = set()
    palette: dict[tuple, int] = {}  # colour -> its texel
    palette_materials: dict[float, str] = {}  # emission -> material

    def grained(material: str) -> bool:
        return world.surface_detail > 0 and material.startswith("_colour_") and material not in emissive

    for part in parts:
        material, colour, emission = _look(world, part, textured)
        shell = part.name in shells
        # Furniture is grouped by floor cell as well, so that a face culls what lies behind it.
        cell = (0, 0) if shell else (math.floor(part.center[0] / CELL_M), math.floor(part.center[1] / CELL_M))
        tris = None
        if not material and world.surface_detail <= 0:
            tris = part_triangles(part, texrepeat=0.0, coarse_below=COARSE_BELOW)
            flat = tris.vertices.reshape(-1, 3)
            lit = emission + ambient + lit_bound(world, flat, tris.normals.reshape(-1, 3)).max(initial=0.0)
            if lit <= LIT_LIMIT:
                # GL clamps the lit colour at 1 before a texture multiplies it: below that, a white
                # material times the part's colour in a palette texel is the coloured material.
                look = tuple(round(c, 6) for c in colour)
                texel = palette.setdefault(look, len(palette))
                material = palette_materials.setdefault(round(emission, 6), f"_palette_{len(palette_materials)}")
                uv = np.empty_like(tris.uv)
                uv[...] = ((texel + 0.5) / PALETTE_WIDTH, 0.5)
                tris = Triangles(tris.vertices, tris.normals, uv)
                groups.setdefault((shell, material, cell), []).append(tris)
                continue
        if not material:  # one plain material per colour and emission: lit exactly as a primitive
            look = (tuple(round(c, 6) for c in colour), round(emission, 6))
            material = colours.setdefault(look, f"_colour_{len(colours)}")
            if emission > 0:
                emissive.add(material)
        if tris is None:  # a plain part lit above the limit keeps the triangles made above
            repeat = textured.get(material, 1.0 / GRAIN_TILE if grained(material) else 0.0)
            tris = part_triangles(part, texrepeat=repeat, coarse_below=COARSE_BELOW)
        groups.setdefault((shell, material, cell), []).append(tris)
    for (rgb, emission), name in colours.items():
        asset_lines.append(_plain_material(name, rgb, emission, ambient, world.surface_detail, merge=True))
    if palette:
        if len(palette) > PALETTE_WIDTH:
            raise ValueError(f"{world.name}: {len(palette)} plain colours; the palette holds {PALETTE_WIDTH}")
        image = np.zeros((1, PALETTE_WIDTH, 3), np.uint8)
        for rgb, texel in palette.items():
            image[0, texel] = np.round(np.asarray(rgb) * 255)
        assets["tex_palette.png"] = png_bytes(image)
        asset_lines.append('<texture name="tex_palette" type="2d" file="tex_palette.png"/>')
        for emission, name in palette_materials.items():
            asset_lines.append(
                f'<material name="{name}" texture="tex_palette" texrepeat="1 1" texuniform="false" rgba="1 1 1 1" '
                f'specular="0" shininess="0" reflectance="0" emission="{emission + ambient:.6g}"/>'
            )
    order = sorted(groups, key=lambda key: (key[0], _natural(key[1]), key[2]))
    for n, (shell, material, cell) in enumerate(order):
        merged = Triangles.concatenate(groups[(shell, material, cell)])
        # Vertices relative to the mesh's centre keep float32 precise in large worlds.
        flat = merged.vertices.reshape(-1, 3)
        origin = np.round((flat.min(0) + flat.max(0)) / 2, 3)
        name = f"{'shell' if shell else 'objects'}_{n}"
        uv = material in textured or grained(material) or material.startswith("_palette_")
        assets[f"{name}.msh"] = msh_bytes(merged, origin, texcoords=uv)
        asset_lines.append(f'<mesh name="{name}" file="{name}.msh" inertia="shell"/>')
        body.append(
            f'<geom name="{name}" type="mesh" mesh="{name}" pos="{_f(origin)}" '
            f'material={quoteattr(material)} contype="0" conaffinity="0"/>'
        )


def _rig(world: World, ambient: float, assets, asset_lines: list[str], body: list[str], *, merge: bool) -> None:
    """The survey rig (``worlds.rig``) in its own frames at the world's origin, one plain
    material per colour: merged, one mesh per frame and colour; else one box per part."""
    colours: dict[tuple, str] = {}
    for frame, parts in zip(RIG_FRAMES, rig_parts(world)):
        groups: dict[str, list[Part]] = {}
        for part in parts:
            groups.setdefault(colours.setdefault(part.rgb, f"_rig_{len(colours)}"), []).append(part)
        for k, (material, group) in enumerate(groups.items()):
            name = f"rig_{frame}_{k}"
            if not merge:
                for j, part in enumerate(group):
                    body.append(
                        f'<geom name="{name}_{j}" type="box" pos="{_f(part.center)}" '
                        f'size="{_f(v / 2 for v in part.size)}" material="{material}" contype="0" conaffinity="0"/>'
                    )
                continue
            merged = Triangles.concatenate([part_triangles(p, texrepeat=0.0, coarse_below=COARSE_BELOW) for p in group])
            flat = merged.vertices.reshape(-1, 3)
            origin = np.round((flat.min(0) + flat.max(0)) / 2, 3)
            assets[f"{name}.msh"] = msh_bytes(merged, origin, texcoords=False)
            asset_lines.append(f'<mesh name="{name}" file="{name}.msh" inertia="shell"/>')
            body.append(
                f'<geom name="{name}" type="mesh" mesh="{name}" pos="{_f(origin)}" material="{material}" '
                'contype="0" conaffinity="0"/>'
            )
    for rgb, name in colours.items():
        asset_lines.append(_plain_material(name, rgb, 0.0, ambient, 0.0, merge=merge))


def _natural(name: str) -> tuple:
    """Sort key that orders _colour_2 before _colour_10."""
    head, _, tail = name.rpartition("_")
    return (head, int(tail)) if tail.isdigit() else (name, -1)
