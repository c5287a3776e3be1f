"""The lens model sends known elevations to known radii, the MATLAB-style equalisation matches
hand-computed values, bad lens settings name the field, and the image statistics give back the
spectrum of fields made with a known one."""

import numpy as np
import pytest

import scenefam
from scenefam.imagestats import random_field
from scenefam.sensor import Lens


def _marker_panorama(elevation_deg, *, band=(-45.0, 45.0), height=180, width=360):
    """A dark panorama with one bright row at ``elevation_deg``."""
    pano = np.full((height, width), 20, np.uint8)
    row = int(round((band[1] - elevation_deg) / (band[1] - band[0]) * height - 0.5))
    pano[row] = 240
    return pano


def _bright_radius(image):
    size = image.shape[0]
    column = image[: size // 2, size // 2].astype(int)  # 12 o'clock: from the rim down to the centre
    return (size / 2 - (int(np.argmax(column)) + 0.5)) / (size / 2)


@pytest.mark.parametrize(
    "lens, elevation, radius",
    [
        (Lens(elevation_deg=(-30.0, 30.0)), 0.0, 0.5),
        (Lens(elevation_deg=(-30.0, 30.0)), 15.0, 0.75),
        (Lens(elevation_deg=(-30.0, 30.0), blind_radius=0.2), 0.0, 0.6),
        (Lens(elevation_deg=(-30.0, 30.0), donut_radius=0.8), 0.0, 0.4),
        # equal area: ring area from the inner edge is proportional to the solid angle below
        (Lens(elevation_deg=(-30.0, 30.0), profile="equal_area"), 0.0, np.sqrt(0.5)),
        (scenefam.LENSES["panorama"], 22.5, 0.75),
        # rim "low": the top of the band at the inner edge
        (Lens(elevation_deg=(-30.0, 30.0), rim="low"), 15.0, 0.25),
        (Lens(elevation_deg=(-30.0, 30.0), rim="low", blind_radius=0.2), -15.0, 0.8),
        # Levin's Bloggie curve: half-way down the band lies at radius share 0.185/4 + 0.8184/2 - 0.0028
        (Lens(elevation_deg=(-30.0, 30.0), profile="bloggie", rim="low"), 0.0, 0.185 / 4 + 0.8184 / 2 - 0.0028),
    ],
)
def test_lens_sends_a_known_elevation_to_the_expected_radius(lens, elevation, radius):
    image = scenefam.polar_from_panorama(_marker_panorama(elevation), size=400, lens=lens)
    assert abs(_bright_radius(image) - radius) < 0.01
    if lens.elevation_deg is not None:
        assert abs(float(lens.elevation_at(radius / lens.donut_radius)) - elevation) < 1e-6


def test_spherical_mirror_profile_is_monotone_and_spans_the_band():
    lens = Lens(elevation_deg=(-30.0, 30.0), profile="spherical_mirror", blind_radius=0.3)
    rho = np.linspace(0.3, 1.0, 50)
    el = lens.elevation_at(rho)
    assert np.all(np.diff(el) > 0) and abs(el[0] + 30) < 1e-6 and abs(el[-1] - 30) < 1e-6
    assert np.isnan(lens.elevation_at(0.1)) and np.isnan(lens.elevation_at(1.01))
    image = scenefam.polar_from_panorama(_marker_panorama(el[25]), size=400, lens=lens)
    assert abs(_bright_radius(image) - rho[25]) < 0.01
    assert image[200, 200] == 0  # the blind centre


def test_bloggie_lens_is_the_measured_geometry():
    lens = scenefam.LENSES["bloggie"]
    assert (lens.profile, lens.rim, lens.donut_radius, lens.blind_radius) == ("bloggie", "low", 0.97, 0.227)
    rho = np.linspace(0.227, 1.0, 60)
    el = lens.elevation_at(rho)
    assert np.all(np.diff(el) < 0) and abs(el[0] - 30) < 0.5 and abs(el[-1] + 30) < 0.1
    # the measured curve spreads the bottom of the band over more radius than the top
    assert np.diff(el)[-1] > np.diff(el)[0]
    image = scenefam.polar_from_panorama(_marker_panorama(10.0), size=400, lens=lens)
    assert abs(_bright_radius(image) - 0.97 * float(rho[np.argmin(abs(el - 10.0))])) < 0.02
    assert image[200, 200] == 0 and image[200, 1] == 0  # the mount, and the crop outside the donut


def test_cylindrical_views_keep_only_the_lens_band():
    pano = _marker_panorama(40.0)
    band = scenefam.band_from_panorama(pano, lens=Lens(elevation_deg=(-30.0, 30.0)))
    assert band.shape == (120, 360) and band.max() < 200  # the marker at +40 lies outside
    inside = scenefam.band_from_panorama(_marker_panorama(10.0), lens=Lens(elevation_deg=(-30.0, 30.0)))
    assert abs(int(np.argmax(inside[:, 0])) - 40) <= 1  # 20 degrees below the top at 2 rows a degree


def test_matlab_histeq_against_hand_values():
    # Four levels, 4 pixels each, into 4 bins: MATLAB gives 0, 85, 170, 255.
    img = np.repeat(np.array([10, 50, 100, 200], np.uint8), 4).reshape(4, 4)
    out = scenefam.equalize_histogram_matlab(img, bins=4)
    assert sorted(np.unique(out)) == [0, 85, 170, 255]
    assert (out[img == 10] == 0).all() and (out[img == 200] == 255).all()
    # Half the pixels at one level, half at another, 64 bins: cumulative 0.5 -> bin 31, then the last.
    two = np.array([[0, 0], [255, 255]], np.uint8)
    assert scenefam.equalize_histogram_matlab(two).tolist() == [[round(31 * 255 / 63)] * 2, [255, 255]]
    # One level: half its own count is forgiven, so it lands on the middle bin (MATLAB: 0.49).
    flat = np.full((5, 5), 77, np.uint8)
    assert (scenefam.equalize_histogram_matlab(flat) == round(31 * 255 / 63)).all()


def test_sensor_config_records_the_lens_and_refuses_bad_values():
    config = scenefam.SensorConfig(resolution=20)
    record = config.to_dict()
    assert record["lens"]["profile"] == "bloggie" and record["lens"]["rim"] == "low" and record["histeq"] == "matlab"
    with pytest.raises(ValueError, match="lens.blind_radius=1.2"):
        Lens(blind_radius=1.2)
    with pytest.raises(ValueError, match="lens.elevation_deg"):
        Lens(elevation_deg=(20.0, -20.0))
    with pytest.raises(ValueError, match="lens.profile='fisheye'"):
        Lens(profile="fisheye")
    with pytest.raises(ValueError, match="lens.rim='middle'.*'high', 'low'"):
        Lens(rim="middle")
    with pytest.raises(ValueError, match="lens='zoom'"):
        scenefam.SensorConfig(lens="zoom")
    with pytest.raises(ValueError, match="histeq='clahe'"):
        scenefam.SensorConfig(histeq="clahe")
    with pytest.raises(ValueError, match="reaches outside the panorama's band"):
        Lens(elevation_deg=(-60.0, 30.0)).band((-45.0, 45.0))


@pytest.mark.parametrize("slope", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("shape", [(256, 256), (128, 512)])
def test_power_spectrum_slope_of_a_known_field(slope, shape):
    # One field's spectrum scatters (its amplitudes are random); eight fields' mean slope does not.
    slopes = [scenefam.power_spectrum(random_field(shape, slope, seed=k)).slope for k in range(8)]
    assert abs(np.mean(slopes) - slope) < 0.1


def test_band_shares_structure_function_and_contrast():
    pano = np.zeros((90, 360))
    pano[:45] = np.tile(np.arange(360) % 2 * 100.0, (45, 1))  # all the variance above the horizon
    el = scenefam.panorama_elevation(pano.shape, (-45.0, 45.0))
    shares = scenefam.band_shares(pano, el, [(-45, 0), (0, 45)])
    # The mean is 25: pixels above deviate by 25 or 75 (mean square 3125), below by 25 (625).
    assert shares[0]["pixel_share"] == pytest.approx(0.5)
    assert shares[1]["variance_share"] == pytest.approx(3125 / (3125 + 625))
    structure = scenefam.angular_structure(pano, [0, 1, 2, 360])
    assert structure[0] == 0 and structure[2] == 0 and structure[3] == 0
    assert structure[1] == pytest.approx(0.5 * 100.0**2)  # every other row pair differs by 100
    mean, contrast = scenefam.mean_and_contrast(np.array([[10.0, 30.0]]))
    assert mean == 20.0 and contrast == pytest.approx(0.5)
    with pytest.raises(ValueError, match="fit_range"):
        scenefam.power_spectrum(pano, fit_range=(0.3, 0.1))
