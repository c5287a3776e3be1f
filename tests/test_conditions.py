"""Conditions that change: lamp groups, colour temperature, daylight by the hour, preprocessing
filters against plainly written references, and surveys at several camera heights."""

import dataclasses
import math

import numpy as np
import pytest

import scenefam
import worlds
from scenefam import filters
from worlds.conditions import apply_condition, colour_temperature_rgb
from worlds.daylight import sun_position, sun_vector, sunlit_parts, world_sun
from worlds.model import world_parts


def _room(*, lights, daylight=None, conditions=(), objects=(), ambient=0.1):
    """A 6 x 6 x 3 m plain room: uniform gray surfaces, a fixed ambient (so the inter-reflected
    light does not follow the lamps), its camera at the centre."""
    spec = {
        "name": "plain_room",
        "ambient": ambient,
        "camera_height": 1.2,
        "materials": {"gray": {"color": [0.5, 0.5, 0.5]}, "floor": {"color": [0.4, 0.4, 0.4]}},
        "spaces": [
            {
                "name": "room",
                "min": [0.0, 0.0],
                "max": [6.0, 6.0],
                "height": 3.0,
                "wall_material": "gray",
                "floor_material": "floor",
                "ceiling_material": "gray",
            }
        ],
        "lights": list(lights),
        "objects": list(objects),
        "conditions": list(conditions),
        "survey": {"origin": [2.746, 2.746], "regions": [{"name": "centre", "transects": [1, 3], "points": [1, 3]}]},
    }
    if daylight is not None:
        spec["daylight"] = daylight
    return worlds.world_from_dict(spec, source="<plain_room>")


# ---------------------------------------------------------------- the spec


def test_conditions_change_exactly_the_lamps_they_name():
    lab = worlds.load_world("lab")
    groups = {li.group for li in lab.lights}
    assert groups == {"south", "north", "corridor"}
    off = apply_condition(lab, "north_off")
    assert [li.group for li in off.lights].count("north") == 0
    assert len(off.lights) == len(lab.lights) - 3
    assert [li for li in off.lights] == [li for li in lab.lights if li.group != "north"]
    dim = apply_condition(lab, "dim50")
    assert [li.intensity for li in dim.lights] == pytest.approx([0.5 * li.intensity for li in lab.lights])
    warm = apply_condition(lab, "warm3000")
    for before, after in zip(lab.lights, warm.lights):
        assert after.color == colour_temperature_rgb(3000)
        lum = 0.299 * after.color[0] + 0.587 * after.color[1] + 0.114 * after.color[2]
        assert lum * after.intensity == pytest.approx(before.intensity, rel=1e-5)  # same luma
    assert warm.spec_hash() != lab.spec_hash() != off.spec_hash()
    assert apply_condition(lab, "h09").sun is not None and off.sun is None


def test_colour_temperature_is_warm_below_and_cool_above_daylight():
    r, g, b = colour_temperature_rgb(2700)
    assert r == 1.0 and r > g > b
    r, g, b = colour_temperature_rgb(12000)
    assert b == 1.0 and b > g > r
    assert min(colour_temperature_rgb(6500)) > 0.9  # about white


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"hour": 25}, "conditions[0].hour", "out of range"),
        ({"lamps_off": ["attic"]}, "conditions[0] (c).lamps_off", "lamp group 'attic' does not exist"),
        ({"dim": {"attic": 0.5}}, "conditions[0] (c).dim", "lamp group 'attic' does not exist"),
        ({"dim": 1.5}, "conditions[0].dim.*", "out of range"),
        ({"color_temperature": 500}, "conditions[0].color_temperature", "out of range"),
        ({"hour": 9}, "conditions[0] (c).hour", "needs the world's [daylight] table"),
        ({"brightness": 2}, "conditions[0].brightness", "unknown key"),
    ],
)
def test_bad_conditions_are_refused_naming_the_field(change, field, words):
    with pytest.raises(worlds.WorldSpecError) as err:
        _room(lights=[{"position": [3, 3, 2.9], "group": "a"}], conditions=[{"name": "c", **change}])
    assert err.value.field == field and words in str(err.value)


def test_an_unknown_condition_name_is_refused_with_the_names():
    lab = worlds.load_world("lab")
    with pytest.raises(ValueError, match=r"condition='h9' is not a condition of world 'lab' .*h09"):
        apply_condition(lab, "h9")
    with pytest.raises(ValueError, match="already under condition"):
        apply_condition(apply_condition(lab, "h09"), "h12")


def test_a_spec_can_be_the_lab_under_a_condition(tmp_path):
    spec = tmp_path / "evening.toml"
    spec.write_text('extends = "lab"\nname = "lab_evening"\ncondition = "h17_north_off"\n')
    world = worlds.load_world(spec)
    assert world.condition == "h17_north_off" and world.sun is not None
    assert not any(li.group == "north" for li in world.lights)


def test_daylight_apertures_must_be_windows_or_doors():
    with pytest.raises(worlds.WorldSpecError, match="'shelf' is not a window or door"):
        _room(lights=[], daylight={"apertures": ["shelf"]})


# ---------------------------------------------------------------- the sun


def test_the_sun_stands_where_astronomy_puts_it():
    # Noon: due south at 90 - latitude + declination; the equinox sun rises due east at 06:00.
    az, el = sun_position(hour=12, day=81, latitude=35.2)
    assert az == pytest.approx(180.0) and el == pytest.approx(90 - 35.2, abs=0.05)
    az, el = sun_position(hour=6, day=81, latitude=35.2)
    assert az == pytest.approx(90.0, abs=0.05) and el == pytest.approx(0.0, abs=0.05)
    az_am, el_am = sun_position(hour=9, day=172, latitude=35.2)
    az_pm, el_pm = sun_position(hour=15, day=172, latitude=35.2)
    assert az_am + az_pm == pytest.approx(360.0) and el_am == pytest.approx(el_pm)  # symmetric about noon
    _, summer = sun_position(hour=12, day=172, latitude=35.2)
    assert summer == pytest.approx(90 - 35.2 + 23.44, abs=0.05)
    with pytest.raises(ValueError, match="hour=25"):
        sun_position(hour=25, day=1, latitude=0)


def _window_room(hour):
    return apply_condition(
        _room(
            lights=[{"position": [3, 3, 2.9]}],
            daylight={"latitude": 35.2, "day": 80, "sun": 6.0, "apertures": ["win"]},
            objects=[{"type": "window", "name": "win", "position": [3.0, 0.03], "size": [1.0, 0.05, 1.0], "z": 1.0}],
            conditions=[{"name": "now", "hour": hour}],
        ),
        "now",
    )


@pytest.mark.parametrize("hour", [9.0, 10.5, 12.0, 13.5, 15.0])
def test_the_sunlit_patch_lies_where_the_suns_rays_through_the_window_land(hour):
    world = _window_room(hour)
    patch = [p for p in world_parts(world) if p.name.startswith("sun/")]
    assert patch, "a south window lets the sun in at this hour"
    s = sun_vector(world.sun)
    # The pane's centre (x 3, z 1.5 m, 0.085 m into the room) projected down the sun's rays onto the floor.
    centre = np.array([3.0, 0.03 + 0.035, 1.5])
    expected = centre[:2] - s[:2] * centre[2] / s[2]
    area = np.array([p.size[0] * p.size[1] for p in patch])
    got = np.sum([np.array(p.center[:2]) * a for p, a in zip(patch, area)], axis=0) / area.sum()
    assert np.allclose(got, expected, atol=0.03)
    # ... so the patch lies from the window on the bearing opposite the sun's azimuth.
    bearing = math.degrees(math.atan2(got[0] - 3.0, got[1] - centre[1])) % 360
    assert bearing == pytest.approx((world.sun.azimuth + 180) % 360, abs=2.0)
    # Its area is the pane's (0.9 x 0.9 m) seen along the rays, divided by the floor's slant.
    cos_in = -s @ np.array([0.0, 1.0, 0.0])
    assert area.sum() == pytest.approx(0.81 * cos_in / s[2], rel=0.06)


def test_furniture_between_the_window_and_the_floor_shades_the_patch():
    bare = _window_room(12.0)
    shaded = bare.replace(
        objects=bare.objects
        + (worlds.spec.Object(type="block", name="bench", position=(3.0, 0.8), size=(2.0, 0.6, 0.9)),)
    )
    floor = lambda w: sum(  # noqa: E731
        p.size[0] * p.size[1]
        for p in sunlit_parts(w, [q for q in world_parts(w) if not q.name.startswith("sun/")])
        if p.center[2] < 0.01
    )
    top = [p for p in world_parts(shaded) if p.name.startswith("sun/") and p.center[2] > 0.9]
    assert floor(shaded) < 0.6 * floor(bare) and top  # sun on the bench's top instead


def test_no_sun_comes_in_from_the_wrong_side_or_at_night():
    assert world_sun(_window_room(12.0), hour=23.0).direct == 0.0
    world = _window_room(12.0)
    north = world.replace(objects=(dataclasses.replace(world.objects[0], facing=180.0),))
    assert sunlit_parts(north, []) == []  # a window facing south into the room: the sun is behind the wall


# ---------------------------------------------------------------- preprocessing references


def _naive_mean(img, sigma, mask):
    k = filters.gaussian_kernel(sigma)
    r = len(k) // 2
    h, w = img.shape
    out = np.zeros((h, w))
    for y in range(h):
        for x in range(w):
            if not mask[y, x]:
                continue
            num = den = 0.0
            for dy in range(-r, r + 1):
                for dx in range(-r, r + 1):
                    yy, xx = y + dy, x + dx
                    if 0 <= yy < h and 0 <= xx < w and mask[yy, xx]:
                        wgt = k[dy + r] * k[dx + r]
                        num += wgt * img[yy, xx]
                        den += wgt
            out[y, x] = num / den
    return out


def _image(size=24, seed=0):
    rng = np.random.default_rng(seed)
    img = (rng.random((size, size)) * 255).astype(np.uint8)
    mask = scenefam.circular_mask(size)
    return np.where(mask, img, 0).astype(np.uint8), mask


def _u8(values, mask):
    return np.where(mask, np.clip(np.rint(values), 0, 255), 0).astype(np.uint8)


def test_local_mean_equals_a_plain_normalised_convolution():
    img, mask = _image()
    assert np.allclose(filters.local_mean(img, sigma=1.5, mask=mask), _naive_mean(img.astype(float), 1.5, mask))


@pytest.mark.parametrize("name", ["local_mean", "dog", "lcn"])
def test_each_local_filter_equals_its_reference(name):
    img, mask = _image(seed=1)
    f = img.astype(float)
    sigma = 2.0
    mean = _naive_mean(f, sigma, mask)
    if name == "local_mean":
        ref = 128 + 0.5 * (f - mean)
    elif name == "dog":
        ref = 128 + 0.5 * (_naive_mean(f, max(0.3, 0.25 * sigma), mask) - mean)
    else:
        var = np.clip(_naive_mean(f * f, sigma, mask) - mean**2, 0, None)
        ref = 128 + 32 * (f - mean) / np.sqrt(var + 16)
    got = filters.apply_filter(img, name, sigma=sigma, mask=mask)
    want = _u8(ref, mask)
    # equal but where the float sums land within rounding of a half level
    assert np.mean(got == want) > 0.995 and np.abs(got.astype(int) - want).max() <= 1


def test_gradient_magnitude_equals_a_plain_sobel():
    img, mask = _image(seed=2)
    f = np.where(mask, img, 0).astype(float)
    pad = np.pad(f, 1)
    gx = np.zeros_like(f)
    gy = np.zeros_like(f)
    for y in range(f.shape[0]):
        for x in range(f.shape[1]):
            win = pad[y : y + 3, x : x + 3]
            gx[y, x] = (win[:, 2] - win[:, 0]) @ [1, 2, 1]
            gy[y, x] = (win[2, :] - win[0, :]) @ [1, 2, 1]
    want = _u8(np.hypot(gx, gy) / (4 * math.sqrt(2)), mask)
    assert np.array_equal(filters.apply_filter(img, "gradient", sigma=1.0, mask=mask), want)


def _naive_clahe(img, tiles, clip):
    h, w = img.shape
    th, tw = h // tiles, w // tiles
    luts = np.zeros((tiles, tiles, 256))
    for ty in range(tiles):
        for tx in range(tiles):
            hist = np.zeros(256)
            for v in img[ty * th : (ty + 1) * th, tx * tw : (tx + 1) * tw].ravel():
                hist[v] += 1
            limit = clip * th * tw / 256
            excess = sum(max(0.0, c - limit) for c in hist)
            hist = np.array([min(c, limit) + excess / 256 for c in hist])
            total = 0.0
            for v in range(256):
                total += hist[v]
                luts[ty, tx, v] = min(255.0, total * 255.0 / (th * tw))
    out = np.zeros_like(img)
    for y in range(h):
        for x in range(w):
            fy, fx = (y + 0.5) / th - 0.5, (x + 0.5) / tw - 0.5
            y0, x0 = min(max(math.floor(fy), 0), tiles - 1), min(max(math.floor(fx), 0), tiles - 1)
            y1, x1 = min(y0 + 1, tiles - 1), min(x0 + 1, tiles - 1)
            ay, ax = min(max(fy - y0, 0.0), 1.0), min(max(fx - x0, 0.0), 1.0)
            v = img[y, x]
            top = (1 - ax) * luts[y0, x0, v] + ax * luts[y0, x1, v]
            bottom = (1 - ax) * luts[y1, x0, v] + ax * luts[y1, x1, v]
            out[y, x] = np.rint((1 - ay) * top + ay * bottom)
    return out


def test_clahe_equals_its_reference():
    rng = np.random.default_rng(3)
    img = (rng.random((32, 32)) ** 3 * 255).astype(np.uint8)
    assert np.array_equal(filters.clahe(img, tiles=4, clip=2.0), _naive_clahe(img, 4, 2.0))
    odd = img[:30, :29]  # sides that do not divide: reflected out, cut back
    assert filters.clahe(odd, tiles=4).shape == odd.shape


def test_the_filters_flow_through_the_sensor_and_are_recorded():
    pano = (np.random.default_rng(4).random((64, 256)) * 255).astype(np.uint8)
    plain = scenefam.SensorConfig(resolution=20, polar_size=80)
    views = {
        f: scenefam.view_from_panorama(pano, scenefam.SensorConfig(resolution=20, polar_size=80, filter=f))
        for f in filters.FILTERS
    }
    assert np.array_equal(views["none"], scenefam.view_from_panorama(pano, plain))
    assert all(not np.array_equal(views[f], views["none"]) for f in filters.FILTERS if f != "none")
    assert scenefam.SensorConfig(filter="dog").to_dict()["filter"] == "dog"
    turned = scenefam.turned_views(pano, scenefam.SensorConfig(resolution=20, polar_size=80, filter="lcn"), [0.0])
    assert np.array_equal(turned[0], views["lcn"])
    with pytest.raises(ValueError, match="filter"):
        scenefam.SensorConfig(filter="sharpen")
    with pytest.raises(ValueError, match="filter_sigma=0.1"):
        scenefam.SensorConfig(filter_sigma=0.1)


# ---------------------------------------------------------------- heights


def test_heights_below_the_floor_or_above_the_ceiling_are_refused():
    from sim.render.survey import survey_nodes

    room = _room(lights=[])
    nodes = survey_nodes(room, heights=[1.0, 1.5])
    assert np.array_equal(nodes["z"], np.repeat([1.0, 1.5], 9))
    assert np.array_equal(nodes["transect"][:9], nodes["transect"][9:])
    with pytest.raises(ValueError, match="heights: -0.1 m is below the floor"):
        survey_nodes(room, heights=[-0.1])
    with pytest.raises(ValueError, match="heights: 3.5 m is above the ceiling of space 'room'"):
        survey_nodes(room, heights=[1.0, 3.5])
    with pytest.raises(ValueError, match="different camera heights"):
        survey_nodes(room, heights=[1.0, 1.0])


# ---------------------------------------------------------------- rendered


def _pixel_points(width, height, band, camera_xyz, room=(6.0, 6.0, 3.0)):
    """Where each panorama pixel's ray (column 0 north, clockwise) meets the inside of the room's
    box, and that surface's inward normal."""
    lo, hi = band
    az = np.radians(np.arange(width) * 360.0 / width)[None, :]
    el = np.radians(hi - (np.arange(height) + 0.5) * (hi - lo) / height)[:, None]
    d = np.stack([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el) * np.ones_like(az)], -1)
    d = d.reshape(-1, 3)
    c = np.asarray(camera_xyz, float)
    size = np.asarray(room)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(d > 0, (size - c) / d, np.where(d < 0, -c / d, np.inf))
    axis = np.argmin(t, axis=1)
    dist = t[np.arange(len(d)), axis]
    points = c + d * dist[:, None]
    normals = np.zeros_like(points)
    normals[np.arange(len(d)), axis] = -np.sign(d[np.arange(len(d)), axis])
    return points, normals


@pytest.mark.render
def test_a_lamp_switched_off_darkens_exactly_the_surfaces_it_lit():
    from sim.render import make_renderer
    from sim.render.camera import PanoramaCamera
    from worlds.lighting import direct_irradiance

    room = _room(
        lights=[
            {"position": [1.5, 3.0, 2.9], "intensity": 0.3, "group": "a"},
            {"position": [4.5, 3.0, 2.9], "intensity": 0.3, "group": "b"},
        ],
        conditions=[{"name": "a_off", "lamps_off": ["a"]}],
    )
    band = (-60.0, 60.0)
    camera = PanoramaCamera(face_size=128, width=360, height=120, elevation_deg=band)
    panos = []
    for world in (room, apply_condition(room, "a_off")):
        with make_renderer(world, "mujoco", camera=camera) as r:
            panos.append(r.panorama(3.0, 3.0, 0.0).astype(float))
    measured = (panos[0] - panos[1]).reshape(-1)
    points, normals = _pixel_points(360, 120, band, (3.0, 3.0, 1.2))
    rho = np.where(points[:, 2] < 1e-9, 0.4, 0.5)
    lamp = room.lights[0]
    predicted = 255.0 * rho * direct_irradiance(lamp, room.light_falloff, points, normals)
    # Away from the room's edges, where a pixel may see either of two surfaces:
    inner = np.ones(len(points), bool)
    for k, top in enumerate((6.0, 6.0, 3.0)):
        on_face = np.abs(normals[:, k]) > 0
        others = [j for j in range(3) if j != k]
        for j in others:
            inner &= ~on_face | ((points[:, j] > 0.15) & (points[:, j] < (6.0, 6.0, 3.0)[j] - 0.15))
    ceiling = inner & (points[:, 2] > 3.0 - 1e-9)
    assert ceiling.sum() > 100 and np.all(measured[ceiling] == 0)  # a down-light never reaches the ceiling
    lit = inner & (predicted > 3.0)
    assert lit.sum() > 2000
    err = measured[lit] - predicted[lit]
    assert np.median(np.abs(err)) <= 2.5, np.median(np.abs(err))
    assert np.corrcoef(measured[inner], predicted[inner])[0, 1] > 0.97
    # and the far lamp's side is darkened only by what the near lamp threw across the room
    assert np.all(measured >= -1)


@pytest.mark.render
def test_the_hour_moves_the_rendered_sunlit_patch_as_the_sun_goes_round():
    from sim.render import make_renderer
    from sim.render.camera import PanoramaCamera

    band = (-60.0, 45.0)
    camera = PanoramaCamera(face_size=128, width=360, height=105, elevation_deg=band)
    elevation = band[1] - (np.arange(105) + 0.5)
    bearings = {}
    for hour in (10.0, 12.0, 14.0):
        world = _window_room(hour)
        patch = [p for p in world_parts(world) if p.name.startswith("sun/") and p.center[2] < 0.01]
        area = np.array([p.size[0] * p.size[1] for p in patch])
        centre = np.sum([np.array(p.center[:2]) * a for p, a in zip(patch, area)], axis=0) / area.sum()
        expected = math.degrees(math.atan2(centre[0] - 3.0, centre[1] - 3.0)) % 360
        with make_renderer(world, "mujoco", camera=camera) as r:
            pano = r.panorama(3.0, 3.0, 0.0)
        bright = (pano >= 250) & (elevation[:, None] < -15)
        cols = np.nonzero(bright)[1]
        assert len(cols) > 20, f"no sunlit floor seen at {hour}"
        seen = math.degrees(np.angle(np.mean(np.exp(1j * np.radians(cols * 1.0))))) % 360
        assert abs((seen - expected + 180) % 360 - 180) < 4.0, (hour, seen, expected)
        bearings[hour] = seen
    # the morning sun, in the south-east, throws the patch west of the window; the afternoon's east
    assert 270 > bearings[10.0] > 185 and 175 > bearings[14.0] > 90


@pytest.mark.render
def test_a_survey_at_two_heights_stores_both_and_track_picks_the_one_asked(tmp_path):
    from sim.cli import main
    from sim.io.survey_file import SurveyFileError, open_survey_file
    from sim.render.camera import PanoramaCamera
    from sim.render.survey import survey

    room = _room(lights=[{"position": [3.0, 3.0, 2.9], "intensity": 0.4}])
    out = survey(
        room,
        tmp_path / "two.h5",
        heights=[1.0, 1.6],
        camera=PanoramaCamera(face_size=48, width=180, height=48),
        gl="osmesa",
        workers=1,
        progress=False,
    )
    with pytest.raises(SurveyFileError, match=r"2 camera heights \(1, 1.6 m\): give height"):
        open_survey_file(out)
    with pytest.raises(SurveyFileError, match="height=1.3 m is not one of its camera heights"):
        open_survey_file(out, height=1.3)
    with open_survey_file(out, height=1.0) as low, open_survey_file(out, height=1.6) as high:
        assert low.heights == high.heights == (1.0, 1.6)
        assert len(low) == len(high) == 9 and set(low.nodes["z"]) == {1.0} and set(high.nodes["z"]) == {1.6}
        assert np.array_equal(low.nodes["transect"], high.nodes["transect"])
        assert not np.array_equal(low.panoramas[()], high.panoramas[()])
        assert np.array_equal(high.panoramas[3], high.panoramas[()][3])
    args = ["track", str(out), "--route", "1,1;3,3", "--start", "1,1", "--resolution", "10", "--interval", "10"]
    assert main([*args, "-o", str(tmp_path / "t"), "--camera-height", "1.6", "--train-height", "1.0"]) == 0
    record = __import__("json").loads((tmp_path / "t" / "track.json").read_text())
    assert record["camera_height_m"] == 1.6 and record["train_height_m"] == 1.0
    assert main([*args, "-o", str(tmp_path / "u")]) == 2  # several heights: --camera-height is needed
    # the GUI's session shows one level at a time, the lowest first
    from sim.gui.session import GuiSession, GuiSettings

    session = GuiSession({"two.h5": out})
    session.open("two.h5")
    assert session.heights == (1.0, 1.6) and session.height == 1.0
    settings = GuiSettings(resolution=10, filter="dog")
    low = session.views(settings)
    session.open("two.h5", height=1.6)
    assert session.height == 1.6 and not np.array_equal(session.views(settings), low)
