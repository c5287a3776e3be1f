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

from worlds.lighting import ambient_level, attenuation_coefficients, lit_bound
from worlds.model import mesh_soups, shell_parts, world_parts
from worlds.parts import Part
from worlds.rig import rig_parts
from worlds.spec import World
from worlds.tessellate import NUMQUADS, NUMSLICES, NUMSTACKS, Triangles, part_triangles
from worlds.textures import GRAIN_TILE, grain_image, png_bytes, texture_image

SHADOW_MAP = 256  # texels: shadows cost about 12x the render time even at this size (README)
CAMERA = "panorama"  # the one camera every renderer moves to each face
# MuJoCo scales its clipping planes by the model extent, fixed here so that they are known.
EXTENT = 10.0
NEAR_M = 0.01  # the near clip in metres, or a quarter of the camera height where that is less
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
MESH_PALETTE_SIDE = 256  # a mesh's triangle colours, quantised to 8 bits, as texels of a square palette
SKY_FACE = 64  # texels per side of each face of a graded sky's cube map
# Textures each triangle samples at one texel's centre (its colour): a renderer may sample them
# nearest, without mipmaps, for the same pixels at less cost.
PALETTE_TEXTURES = ("tex_palette", "tex_meshpalette")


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


def msh_bytes(tris: Triangles, origin: np.ndarray) -> bytes:
    """MuJoCo's binary MSH mesh: a header of four int32 counts, then float32 vertices, normals
    and texture coordinates, one per triangle corner, then int32 faces. The coordinates are
    written even for an untextured material: MuJoCo draws a mesh without them with normals of
    its own, not the ones given, and the baked lamps (``sim.render.baked_light``) live in those.
    MuJoCo wants at least four vertices: a lone triangle is written twice."""
    if len(tris) == 1:
        tris = Triangles.concatenate([tris, tris])
    n = len(tris)
    verts = (tris.vertices - origin).reshape(-1, 3).astype("<f4")
    normals = tris.normals.reshape(-1, 3).astype("<f4")
    uv = tris.uv.reshape(-1, 2).astype("<f4")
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
    if open_air(world):
        _sky(world, assets, asset_lines)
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
    if not world.lights:
        # MuJoCo lights a model that has no light of its own (about 0.3 of every plain colour):
        # one dark lamp keeps an unlit world to its materials' emission alone.
        body.append('<light name="dark" pos="0 0 1" diffuse="0 0 0" specular="0 0 0" ambient="0 0 0"/>')
    grain = world.surface_detail > 0
    if grain:
        assets["tex_grain.png"] = png_bytes(grain_image(world.surface_detail, world.seed))
        asset_lines.append('<texture name="tex_grain" type="2d" file="tex_grain.png"/>')
    if merge:
        _merged(world, parts, textured, ambient, assets, asset_lines, body)
    else:
        _primitives(world, parts, ambient, asset_lines, body)
    _meshes(world, ambient, assets, asset_lines, body)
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
            f'    <map znear="{min(NEAR_M, world.camera_height / 4) / EXTENT:.6g}" zfar="60"/>',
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


def open_air(world: World) -> bool:
    """Whether the sky shows: an outdoor space or a mesh world."""
    return bool(world.meshes) or any(s.outdoor for s in world.spaces)


def sky_colour(world: World, elevation_deg) -> np.ndarray:
    """The sky's colour (..., 3) at elevations in degrees: ``sky_color`` at and below the horizon,
    graded linearly in elevation to ``sky_zenith`` straight up (uniform without a zenith colour)."""
    e = np.clip(np.asarray(elevation_deg, np.float64) / 90.0, 0.0, 1.0)[..., None]
    zenith = world.sky_zenith if world.sky_zenith is not None else world.sky_color
    return np.asarray(world.sky_color) + e * (np.asarray(zenith) - np.asarray(world.sky_color))


def _sky(world: World, assets: dict[str, bytes], asset_lines: list[str]) -> None:
    if world.sky_zenith is None:
        sky = _f(world.sky_color)
        asset_lines.append(
            f'<texture name="sky" type="skybox" builtin="flat" rgb1="{sky}" rgb2="{sky}" width="16" height="16"/>'
        )
        return
    # A cube map in MuJoCo's cross layout: the side faces graded by each texel's elevation, the
    # top and bottom faces by their distance from the face's centre.
    n = SKY_FACE
    c = (np.arange(n) + 0.5) / n * 2 - 1
    u, v = np.meshgrid(c, -c)  # v up the image
    side = sky_colour(world, np.degrees(np.arctan2(v, np.hypot(u, 1.0))))
    top = sky_colour(world, np.degrees(np.arctan2(1.0, np.hypot(u, v))))
    bottom = sky_colour(world, -np.degrees(np.arctan2(1.0, np.hypot(u, v))))
    image = np.zeros((3 * n, 4 * n, 3))
    image[:n, n : 2 * n] = top
    image[2 * n :, n : 2 * n] = bottom
    for k in range(4):
        image[n : 2 * n, k * n : (k + 1) * n] = side
    assets["tex_sky.png"] = png_bytes(np.round(image * 255).astype(np.uint8))
    asset_lines.append(
        '<texture name="sky" type="skybox" file="tex_sky.png" gridsize="3 4" gridlayout=".U..LFRB.D.."/>'
    )


def _meshes(world: World, ambient: float, assets: dict[str, bytes], asset_lines: list[str], body: list[str]) -> None:
    """The spec's meshes: each triangle drawn in both windings (scans and the ant world mix
    them, and MuJoCo culls back faces), cut by floor cells; plain colours as texels of one
    palette (a triangle's three corners sample its texel's centre, so its colour is exact to
    8 bits), textures as their own materials."""
    plain: list[tuple[Triangles, np.ndarray]] = []
    textured: list[tuple[Triangles, np.ndarray, np.ndarray]] = []
    for mesh, soups in mesh_soups(world):
        for soup in soups:
            tris, keep = _two_sided(soup.triangles, soup.uv)
            colours = np.concatenate([soup.colours[keep], soup.colours[keep]])
            if soup.texture is None:
                plain.append((tris, colours))
            else:
                textured.append((tris, colours[0], soup.texture))
    geoms: list[tuple[str, Triangles]] = []
    if plain:
        tris = Triangles.concatenate([t for t, _ in plain])
        quantised = np.round(np.concatenate([c for _, c in plain]) * 255).astype(np.uint8)
        palette, texel = np.unique(quantised, axis=0, return_inverse=True)
        side = MESH_PALETTE_SIDE
        if len(palette) > side * side:
            raise ValueError(f"{world.name}: meshes with {len(palette)} colours; the palette holds {side * side}")
        rows = max(1, -(-len(palette) // side))
        image = np.zeros((rows, side, 3), np.uint8)
        image.reshape(-1, 3)[: len(palette)] = palette
        texel = texel.reshape(-1)
        uv = np.empty((len(tris), 3, 2))
        uv[:, :, 0] = ((texel % side + 0.5) / side)[:, None]
        uv[:, :, 1] = ((texel // side + 0.5) / rows)[:, None]
        assets["tex_meshpalette.png"] = png_bytes(image)
        asset_lines.append('<texture name="tex_meshpalette" type="2d" file="tex_meshpalette.png"/>')
        asset_lines.append(
            '<material name="_meshpalette" texture="tex_meshpalette" texrepeat="1 1" texuniform="false" '
            f'rgba="1 1 1 1" specular="0" shininess="0" reflectance="0" emission="{ambient:.6g}"/>'
        )
        geoms += [("_meshpalette", cut) for cut in _by_cell(Triangles(tris.vertices, tris.normals, uv))]
    for k, (tris, colour, texture) in enumerate(textured):
        assets[f"tex_mesh_{k}.png"] = png_bytes(texture)
        asset_lines.append(f'<texture name="tex_mesh_{k}" type="2d" file="tex_mesh_{k}.png"/>')
        asset_lines.append(
            f'<material name="_meshtex_{k}" texture="tex_mesh_{k}" texrepeat="1 1" texuniform="false" '
            f'rgba="{_f(colour)} 1" specular="0" shininess="0" reflectance="0" emission="{ambient:.6g}"/>'
        )
        geoms += [(f"_meshtex_{k}", cut) for cut in _by_cell(tris)]
    for n, (material, tris) in enumerate(geoms):
        flat = tris.vertices.reshape(-1, 3)
        origin = np.round((flat.min(0) + flat.max(0)) / 2, 3)
        name = f"mesh_{n}"
        assets[f"{name}.msh"] = msh_bytes(tris, origin)
        asset_lines.append(f'<mesh name="{name}" file="{name}.msh" inertia="shell"/>')
        body.append(
            f'<geom name="{name}" type="mesh" mesh="{name}" pos="{_f(origin)}" material="{material}" '
            'contype="0" conaffinity="0"/>'
        )


def _two_sided(triangles: np.ndarray, uv: np.ndarray | None) -> tuple[Triangles, np.ndarray]:
    """Triangles and the same triangles wound the other way, each with its face normal, and
    which triangles were kept (those of no area are dropped)."""
    normal = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    length = np.linalg.norm(normal, axis=1)
    keep = length > 1e-12
    triangles, normal = triangles[keep], normal[keep] / length[keep, None]
    uv = np.zeros((len(triangles), 3, 2)) if uv is None else uv[keep]
    back = triangles[:, ::-1]
    normals = np.repeat(normal[:, None], 3, axis=1)
    both = Triangles(
        np.concatenate([triangles, back]), np.concatenate([normals, -normals]), np.concatenate([uv, uv[:, ::-1]])
    )
    return both, keep


def _by_cell(tris: Triangles) -> list[Triangles]:
    """``tris`` cut by the floor cell of each triangle's centroid (``CELL_M``), cells in order."""
    centre = tris.vertices.mean(axis=1)
    cell = np.floor(centre[:, :2] / CELL_M).astype(np.int64)
    keys, which = np.unique(cell, axis=0, return_inverse=True)
    which = which.reshape(-1)
    return [
        Triangles(tris.vertices[which == k], tris.normals[which == k], tris.uv[which == k]) for k in range(len(keys))
    ]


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
        assets[f"{name}.msh"] = msh_bytes(merged, origin)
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
            assets[f"{name}.msh"] = msh_bytes(merged, origin)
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
