"""Light that behaves: ceiling luminaires shine down (nothing above the horizontal), the
inter-reflected light is one uniform level estimated from the room (split flux), and the
renderer draws both as the model says. Rendered answers are known by construction."""

import numpy as np
import pytest

import worlds
from worlds.lighting import attenuation, direct_irradiance, indirect_light, luma
from worlds.spec import Light, WorldSpecError


def _room(
    *, beam: str = "down", ambient="room", intensity: float = 0.5, reflectance: float = 0.5, falloff: float = 1.5
) -> worlds.World:
    grey = [reflectance] * 3
    return worlds.world_from_dict(
        {
            "name": "lit_room",
            "seed": 0,
            "ambient": ambient,
            "light_falloff": falloff,
            "materials": {"wall": {"color": grey}, "floor": {"color": grey}, "ceiling": {"color": grey}},
            "spaces": [
                {
                    "name": "room",
                    "min": [0.0, 0.0],
                    "max": [4.0, 4.0],
                    "height": 3.0,
                    "wall_material": "wall",
                    "floor_material": "floor",
                    "ceiling_material": "ceiling",
                }
            ],
            "lights": [{"position": [2.0, 2.0, 2.9], "intensity": intensity, "beam": beam}],
        },
        source="<lit_room>",
    )


def test_a_downlight_sends_nothing_above_the_horizontal_and_falls_as_the_cosine():
    light = Light(position=(0.0, 0.0, 2.0), intensity=1.0, beam="down")
    up = np.array([[0.0, 0.0, 1.0]])
    below = direct_irradiance(light, 0.0, np.array([[0.0, 0.0, 0.0]]), up)
    at_60 = direct_irradiance(light, 0.0, np.array([[2.0 * np.tan(np.radians(60)), 0.0, 0.0]]), up)
    # no fall-off: cos(60) from the beam times cos(60) of incidence on the floor
    assert below[0] == pytest.approx(1.0) and at_60[0] == pytest.approx(0.25)
    ceiling = direct_irradiance(light, 0.0, np.array([[1.0, 0.0, 3.0]]), np.array([[0.0, 0.0, -1.0]]))
    assert ceiling[0] == 0.0
    omni = direct_irradiance(
        Light(position=(0.0, 0.0, 2.0), intensity=1.0, beam="omni"),
        0.0,
        np.array([[1.0, 0.0, 3.0]]),
        np.array([[0.0, 0.0, -1.0]]),
    )
    assert omni[0] == pytest.approx(np.cos(np.radians(45)))
    assert attenuation(1.5, 1.5) == pytest.approx(1.0) and attenuation(0.0, 1.5) == pytest.approx(2.0)


def test_the_split_flux_estimate_scales_as_the_physics_says():
    base = indirect_light(_room())
    assert base > 0
    assert indirect_light(_room(intensity=1.0)) == pytest.approx(2 * base)  # linear in the light
    # rho / (1 - rho) for the first bounce and the rest: 0.5 -> 1, 0.75 -> 3
    assert indirect_light(_room(reflectance=0.75)) == pytest.approx(3 * base)
    assert indirect_light(_room(beam="omni")) > base  # a bare lamp also lights the ceiling
    assert luma((1.0, 1.0, 1.0)) == pytest.approx(1.0)


def test_outdoor_and_unlit_worlds_have_no_inter_reflection():
    walk = worlds.load_world("brooks_walk")
    assert walk.ambient == 0.021 and indirect_light(walk) == 0.0
    assert indirect_light(_room().replace(lights=())) == 0.0


@pytest.mark.parametrize(
    "field, value, words",
    [
        ("ambient", "roomy", 'give "room" or a number 0..1'),
        ("ambient", 1.5, "out of range; allowed: 0.0..1.0"),
    ],
)
def test_bad_ambient_is_refused_naming_the_field(field, value, words):
    with pytest.raises(WorldSpecError, match=field) as err:
        _room(ambient=value)
    assert words in str(err.value)


def test_bad_beam_is_refused_naming_the_field():
    with pytest.raises(WorldSpecError, match=r"lights\[0\]\.beam.*choose one of: down, omni"):
        _room(beam="up")


@pytest.mark.render
@pytest.mark.parametrize("beam", ["down", "omni"])
def test_the_ceiling_above_a_downlight_shows_only_the_uniform_light(beam):
    """Looking straight up past the lamp: under a downlight the ceiling gets the uniform level
    alone (255 x reflectance x level); a bare lamp 10 cm below it adds its grazing light."""
    pytest.importorskip("mujoco")
    from sim.render import make_renderer
    from sim.render.camera import PanoramaCamera
    from worlds.lighting import ambient_level

    world = _room(beam=beam)
    level = ambient_level(world)
    camera = PanoramaCamera(face_size=64, width=256, height=64, elevation_deg=(30.0, 80.0))
    with make_renderer(world, camera=camera, gl="auto") as renderer:
        pano = renderer.panorama(1.0, 2.0, 0.0, z=1.5)
    ceiling = float(np.median(pano[:16]))  # rows near +80 deg: the ceiling above (1, 2), away from the lamp
    expected = 255 * 0.5 * level
    if beam == "down":
        assert abs(ceiling - expected) <= 1.5
    else:
        assert ceiling > expected + 3  # grazing light from a lamp 10 cm below the ceiling, 1 m away


def test_a_vast_hall_is_sampled_within_bounds():
    """A 1 km hall (the longest a spec allows) is integrated on at most MAX_SAMPLES per side."""
    import dataclasses

    from worlds.lighting import MAX_SAMPLES, _surfaces

    world = _room()
    vast = world.replace(spaces=(dataclasses.replace(world.spaces[0], max=(1000.0, 1000.0)),))
    assert all(len(points) <= MAX_SAMPLES**2 for points, *_ in _surfaces(vast.spaces[0], vast))
    assert 0.0 < indirect_light(vast) < indirect_light(world)
