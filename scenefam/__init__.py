"""scenefam's familiarity core: preprocessing, SAD, rotation search, familiarity landscapes,
IDF/RIDF catchments and quiver maps, over plain uint8 arrays (numpy, OpenCV and numba only)."""

from importlib import metadata as _metadata

from scenefam import models
from scenefam._renamed import renamed
from scenefam.aliasing import NearestCurve, false_minimum_rate, local_minima, nearest_curve, neighbour_recall
from scenefam.catchment import CatchmentCurve, fold_slices, idf, idf_from_sad, p50, ridf, ridf_from_sad
from scenefam.config import MAX_STEPS, TrackerConfig
from scenefam.errors import ScenefamError
from scenefam.fieldview import FieldView, field_view
from scenefam.imagestats import (
    Spectrum,
    angular_structure,
    band_shares,
    mean_and_contrast,
    panorama_elevation,
    power_spectrum,
)
from scenefam.kernels import KERNELS, available_kernels, resolve_kernel
from scenefam.landscape import familiarity_landscape, familiarity_landscape_from_sad, quiver_arrows, quiver_map
from scenefam.lattice import PITCH_M, Lattice
from scenefam.rotation import (
    RotationMatch,
    angles_for_interval,
    best_rotation,
    rotate,
    rotation_indices,
    rotation_search,
    rotations,
    self_rotation_sad,
)
from scenefam.sad import min_sad, sad, sad_all_pairs, sad_matrix, sad_one_to_many
from scenefam.sensor import (
    HISTEQ_MODES,
    LENS_PROFILES,
    LENSES,
    PANORAMA_ELEVATION_DEG,
    Lens,
    SensorConfig,
    area_downsample,
    band_from_panorama,
    circular_mask,
    crop_square,
    equalize_histogram,
    equalize_histogram_matlab,
    polar_elevation,
    polar_from_panorama,
    preprocess,
    quantize,
    to_gray,
    turn_panorama,
    turned_views,
    view_from_panorama,
    views_at_resolutions,
    views_from_panoramas,
)

try:
    __version__ = _metadata.version("scenefam")
except _metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"

_renamed_names = renamed(
    "scenefam",
    "scenefam",
    {"BACKENDS": "KERNELS", "available_backends": "available_kernels", "resolve_backend": "resolve_kernel"},
)


def __getattr__(name: str) -> object:
    if name == "sensor_rotations":  # now turned_views(reimage=True); it warns when called
        from scenefam.sensor import sensor_rotations

        return sensor_rotations
    return _renamed_names(name)


__all__ = [
    "KERNELS",
    "MAX_STEPS",
    "TrackerConfig",
    "models",
    "HISTEQ_MODES",
    "LENSES",
    "LENS_PROFILES",
    "PANORAMA_ELEVATION_DEG",
    "PITCH_M",
    "CatchmentCurve",
    "Lattice",
    "Lens",
    "RotationMatch",
    "SensorConfig",
    "FieldView",
    "field_view",
    "Spectrum",
    "angular_structure",
    "band_from_panorama",
    "band_shares",
    "equalize_histogram_matlab",
    "mean_and_contrast",
    "panorama_elevation",
    "polar_elevation",
    "power_spectrum",
    "angles_for_interval",
    "area_downsample",
    "available_kernels",
    "best_rotation",
    "circular_mask",
    "crop_square",
    "equalize_histogram",
    "familiarity_landscape",
    "familiarity_landscape_from_sad",
    "fold_slices",
    "idf",
    "idf_from_sad",
    "min_sad",
    "p50",
    "polar_from_panorama",
    "preprocess",
    "quantize",
    "quiver_arrows",
    "quiver_map",
    "resolve_kernel",
    "ridf",
    "ridf_from_sad",
    "rotate",
    "rotation_indices",
    "rotation_search",
    "rotations",
    "sad",
    "sad_all_pairs",
    "sad_matrix",
    "sad_one_to_many",
    "self_rotation_sad",
    "turned_views",
    "to_gray",
    "turn_panorama",
    "view_from_panorama",
    "views_at_resolutions",
    "views_from_panoramas",
    "ScenefamError",
    "NearestCurve",
    "false_minimum_rate",
    "local_minima",
    "nearest_curve",
    "neighbour_recall",
]
