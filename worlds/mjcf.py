"""World to MJCF: an XML string plus its texture assets, for ``mujoco.MjModel.from_xml_string``.

Every geom is static and collision-free (contype 0): the world is scenery for a camera.
Lighting is the spec's fixed lights with the ambient share spread over them; the headlight is
off, because a headlight follows each cube-face camera and leaves brightness seams.
"""

from __future__ import annotations

import math
from xml.sax.saxutils import quoteattr

from worlds.furniture import Part
from worlds.model import world_parts
from worlds.textures import png_bytes, texture_image
from worlds.spec import World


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
        return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)
    return yaw


def to_mjcf(world: World, *, offscreen_size: int = 512) -> tuple[str, dict[str, bytes]]:
    """The world as MJCF XML and a dict of texture files (name -> PNG bytes)."""
    assets: dict[str, bytes] = {}
    asset_lines = []
    parts = world_parts(world)
    if any(s.outdoor for s in world.spaces):
        sky = _f(world.sky_color)
        asset_lines.append(f'<texture name="sky" type="skybox" builtin="flat" rgb1="{sky}" rgb2="{sky}" width="16" height="16"/>')
    for name, mat in world.materials:
        image = texture_image(name, mat, world.seed)
        common = f'specular="0" shininess="0" reflectance="0" emission="{mat.emission:.6g}"'
        if image is None:
            asset_lines.append(f'<material name={quoteattr(name)} rgba="{_f(mat.color)} 1" {common}/>')
        else:
            file = f"tex_{name}.png"
            assets[file] = png_bytes(image)
            repeat = 1.0 / mat.texture_size
            asset_lines.append(f'<texture name={quoteattr("tex_" + name)} type="2d" file={quoteattr(file)}/>')
            asset_lines.append(f'<material name={quoteattr(name)} texture={quoteattr("tex_" + name)} '
                               f'texrepeat="{repeat:.6g} {repeat:.6g}" texuniform="true" rgba="1 1 1 1" {common}/>')
    body = []
    n_lights = max(1, len(world.lights))
    ambient = world.ambient / n_lights
    for k, light in enumerate(world.lights):
        diffuse = _f(c * light.intensity for c in light.color)
        body.append(f'<light name="light_{k}" pos="{_f(light.position)}" dir="0 0 -1" directional="false" '
                    f'diffuse="{diffuse}" specular="0 0 0" ambient="{_f([ambient] * 3)}" castshadow="false" '
                    f'attenuation="1 0 0" cutoff="180" exponent="0"/>')
    for part in parts:
        if part.shape == "box":
            size = _f(s / 2 for s in part.size)
            kind = "box"
        else:
            size = _f((part.size[0] / 2, part.size[2] / 2))
            kind = "cylinder"
        look = (f'material={quoteattr(part.material)}' if part.material
                else f'rgba="{_f(part.rgb or (0.5, 0.5, 0.5))} 1"')
        if part.emission and not part.material:
            look += f' material="_emissive_{int(round(part.emission * 100))}"'
        body.append(f'<geom name={quoteattr(part.name)} type="{kind}" pos="{_f(part.center)}" '
                    f'quat="{_f(part_quat(part))}" size="{size}" {look} contype="0" conaffinity="0"/>')
    for level in sorted({int(round(p.emission * 100)) for p in parts if p.emission and not p.material}):
        asset_lines.append(f'<material name="_emissive_{level}" emission="{level / 100:.6g}" specular="0" shininess="0"/>')
    xml = "\n".join([
        f"<mujoco model={quoteattr(world.name)}>",
        '  <compiler angle="radian"/>',
        "  <visual>",
        '    <headlight active="0" ambient="0 0 0" diffuse="0 0 0" specular="0 0 0"/>',
        f'    <global offwidth="{offscreen_size}" offheight="{offscreen_size}"/>',
        '    <quality shadowsize="0"/>',
        '    <map znear="0.01" zfar="200"/>',
        "  </visual>",
        "  <asset>", *("    " + line for line in asset_lines), "  </asset>",
        "  <worldbody>", *("    " + line for line in body), "  </worldbody>",
        "</mujoco>", "",
    ])
    return xml, assets
