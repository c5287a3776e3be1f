"""Dressing builds, compiles in MuJoCo and is seeded; its amount follows the level; door furniture
repeats with the doors; bad levels name the field; new textures keep to their spectrum."""

import dataclasses

import numpy as np
import pytest

import worlds
from worlds.dressing import dressing_level, surface_parts, wall_objects
from worlds.mjcf import to_mjcf
from worlds.spec import WorldSpecError
from worlds.specload import world_from_dict
from worlds.textures import texture_image

NEW_TYPES = ("clock", "switch", "socket", "sign", "cable_tray")


def _room(**top) -> dict:
    return {
        "name": "dressed",
        "seed": 4,
        "materials": {"paint": {"color": [0.8, 0.8, 0.78], "texture": "noise", "slope": 2.0}},
        "spaces": [
            {
                "name": "room",
                "min": [0.0, 0.0],
                "max": [6.0, 5.0],
                "height": 2.8,
                "wall_material": "paint",
                "floor_material": "paint",
                "ceiling_material": "paint",
            }
        ],
        "lights": [{"position": [3.0, 2.5, 2.6]}],
        "objects": [
            {"type": "countertop", "name": "counter", "position": [3.0, 0.33], "facing": 0},
            {"type": "lab_bench", "name": "island", "position": [3.0, 2.5], "params": {"dressing": 0.5}},
            {"type": "bookshelf", "name": "shelf", "position": [0.5, 4.8], "facing": 180},
            {"type": "door", "name": "door_a", "position": [2.0, 4.97], "facing": 180},
            {"type": "door", "name": "door_b", "position": [4.5, 4.97], "facing": 180},
            *(
                {"type": t, "name": t, "position": [5.97, 1.0 + k * 0.6], "facing": 270}
                for k, t in enumerate(NEW_TYPES)
                if t != "cable_tray"
            ),
            {"type": "cable_tray", "name": "cable_tray", "position": [3.0, 0.06], "facing": 0, "z": 2.5},
        ],
        **top,
    }


def test_dressing_builds_compiles_and_is_seeded():
    mujoco = pytest.importorskip("mujoco")
    world = world_from_dict(_room(dressing={"level": 1.0}))
    worlds.check_world(world)
    parts = worlds.world_parts(world)
    bare = worlds.world_parts(world.replace(dressing=0.0))
    assert len(parts) > len(bare) + 40
    for merge in (False, True):
        model = mujoco.MjModel.from_xml_string(*to_mjcf(world, merge=merge))
        assert model.ngeom > 0
    again = world_from_dict(_room(dressing={"level": 1.0}))
    assert to_mjcf(again) == to_mjcf(world)  # same spec and seed, same bytes
    assert to_mjcf(world.replace(seed=5)) != to_mjcf(world)
    names = {p.name.split("/")[0] for p in parts}
    assert any(n.startswith("room_") and "dressing" in n for n in names)  # wall items
    assert all(f"{t}" in names for t in NEW_TYPES)


def test_dressing_level_sets_the_amount_and_zero_is_bare():
    counts = []
    for level in (0.0, 0.25, 0.5, 1.0):
        world = world_from_dict(_room(dressing={"level": level}))
        counter = next(o for o in world.objects if o.name == "counter")
        counts.append((len(surface_parts(world, counter, ceiling=2.8)), len(wall_objects(world, list(world.objects)))))
    assert counts[0] == (0, 0)
    assert [c[0] for c in counts] == sorted(c[0] for c in counts) and counts[-1][0] > counts[1][0] > 0
    assert [c[1] for c in counts] == sorted(c[1] for c in counts) and counts[-1][1] > counts[1][1] > 0


def test_surface_items_stay_under_the_camera_and_object_level_overrides():
    world = world_from_dict(_room(dressing={"level": 1.0}))
    island = next(o for o in world.objects if o.name == "island")
    assert dressing_level(world, island) == 0.5
    items = surface_parts(world, island, ceiling=2.8)
    assert items and max(p.center[2] + p.size[2] / 2 for p in items) <= world.camera_height - 0.1 + 1e-9


def test_door_furniture_repeats_with_the_doors():
    world = world_from_dict(_room(dressing={"level": 1.0}))
    a, b = (next(o for o in world.objects if o.name == n) for n in ("door_a", "door_b"))
    pa, pb = surface_parts(world, a, ceiling=2.8), surface_parts(world, b, ceiling=2.8)
    assert len(pa) == len(pb) >= 5
    shift = np.array(b.position) - np.array(a.position)
    for p, q in zip(pa, pb):
        assert (
            np.allclose(np.array(q.center[:2]) - np.array(p.center[:2]), shift) and p.size == q.size and p.rgb == q.rgb
        )


@pytest.mark.parametrize(
    "data, field",
    [
        ({"dressing": {"level": 1.5}}, "dressing.level"),
        ({"dressing": {"amount": 0.5}}, "dressing.amount"),
        ({"light_falloff": -1.0}, "light_falloff"),
    ],
)
def test_bad_dressing_and_light_values_name_the_field(data, field):
    with pytest.raises(WorldSpecError, match=field.replace(".", r"\.")):
        world_from_dict(_room(**data))


def test_object_dressing_out_of_range_is_refused():
    spec = _room()
    spec["objects"][0]["params"] = {"dressing": 2.0}
    with pytest.raises(WorldSpecError, match=r"objects\[0\] \(counter\)\.params\.dressing: 2\.0 is out of range"):
        worlds.check_world(world_from_dict(spec))


@pytest.mark.parametrize("slope", [1.0, 2.0, 3.0])
def test_noise_texture_has_the_spectrum_it_is_given(slope):
    from scenefam.imagestats import power_spectrum

    world = world_from_dict(_room())
    material = world.material("paint")
    slopes = []
    for seed in range(6):
        image = (
            texture_image("paint", dataclasses.replace(material, slope=slope, contrast=0.2), seed)
            .astype(float)
            .mean(axis=2)
        )
        slopes.append(power_spectrum(image, fit_range=(0.03, 0.2)).slope)
    assert abs(np.mean(slopes) - slope) < 0.25


def test_photographic_texture_builds_and_an_unknown_one_is_refused():
    mujoco = pytest.importorskip("mujoco")
    spec = _room()
    spec["materials"]["poster"] = {"color": [0.9, 0.9, 0.9], "texture": "photo", "image": "photo_coffee"}
    spec["objects"].append(
        {
            "type": "block",
            "name": "board",
            "position": [3.0, 4.9],
            "size": [1.0, 0.02, 0.8],
            "z": 1.2,
            "material": "poster",
        }
    )
    world = world_from_dict(spec)
    image = texture_image("poster", world.material("poster"), world.seed)
    assert image.shape == (128, 128, 3) and image.std() > 10  # the photograph, not a flat colour
    mujoco.MjModel.from_xml_string(*to_mjcf(world))
    spec["materials"]["poster"]["image"] = "mona_lisa"
    with pytest.raises(WorldSpecError, match=r"materials\.poster\.image: 'mona_lisa' is not a photographic"):
        world_from_dict(spec)
