"""What one process keeps between the cells of the live, ant-route and models sweeps: a renderer
per world and camera, the reference views a live threshold is measured on, and the surveys the
cells read. A Dask worker is such a process, and so is the one a serial study runs in (``close``
ends it there). What is kept never changes a row, so this module keys no cell."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

MAX_SURVEYS = 2  # surveys kept at once: a models cell reads two; a worker moving on drops the oldest
_KEPT: dict = {}


def camera_key(camera) -> str:
    """A camera as a key: its settings as sorted JSON."""
    return json.dumps(camera.to_dict(), sort_keys=True)


def live_world(world_name: str, camera, gl: str):
    """This process's ``LiveWorld`` of the built-in world ``world_name`` seen by ``camera``."""
    key = ("live", world_name, camera_key(camera), gl)
    if key not in _KEPT:
        import worlds
        from sim.render.gl import in_process_gl
        from sim.render.live import LiveWorld

        _KEPT[key] = LiveWorld(worlds.load_world(world_name), camera=camera, gl=in_process_gl(gl))
    return _KEPT[key]


def sensor_views(panoramas, n: int, camera, *, invert: bool = False) -> np.ndarray:
    """The N x N views (10 levels, polar; ``invert``: an inverting sensor) of panoramas ``camera``
    took: the rotation mode does not change a view."""
    import scenefam

    sensor = scenefam.SensorConfig(resolution=n, levels=10, invert=invert)
    return scenefam.views_from_panoramas(panoramas, sensor, elevation_deg=camera.elevation_deg)


def reference_views(world_name: str, camera, gl: str, *, seed: int, n: int, invert: bool = False) -> np.ndarray:
    """The views at ``n`` of ``reference_panoramas`` (the world's free places, facing north, drawn
    with ``seed``), rendered once in this process."""
    key = ("reference", world_name, camera_key(camera), gl, seed)
    if key not in _KEPT:
        from sim.agents.live_run import reference_panoramas
        from sim.agents.sources import standing_room

        live = live_world(world_name, camera, gl)
        _KEPT[key] = (reference_panoramas(live, standing_room(live.world), seed=seed)[1], {})
    panoramas, by_sensor = _KEPT[key]
    if (n, invert) not in by_sensor:
        by_sensor[n, invert] = sensor_views(panoramas, n, camera, invert=invert)
    return by_sensor[n, invert]


def file_key(kind: str, path) -> tuple:
    """A file as this process keeps it: a file changed on disk is another one."""
    stat = Path(path).stat()
    return (kind, str(path), stat.st_size, stat.st_mtime_ns)


def survey(path, regions: tuple[str, ...] = ("lab",)):
    """The ``SurveyViews`` of ``path``'s nodes in ``regions``, loaded once (or lent by
    ``use_survey``); at most ``MAX_SURVEYS`` are kept."""
    key = (*file_key("survey", path), regions)
    if key not in _KEPT:
        from sim.experiments.base import SurveyViews

        surveys = [k for k in _KEPT if k[0] == "survey"]  # oldest first
        for old in surveys[: len(surveys) - MAX_SURVEYS + 1]:
            del _KEPT[old]
        _KEPT[key] = SurveyViews.load(path, regions=regions)
    return _KEPT[key]


def use_survey(views, path, regions: tuple[str, ...] = ("lab",)) -> None:
    """Let this process's cells use ``views`` (a ``SurveyViews`` of ``path``'s nodes in
    ``regions``, already loaded) rather than load it again."""
    _KEPT[(*file_key("survey", path), regions)] = views


def kept(key: tuple, make):
    """What ``make()`` returns, made once in this process under ``key``."""
    if key not in _KEPT:
        _KEPT[key] = make()
    return _KEPT[key]


def forget(kind: str, *, keep=None) -> None:
    """Forget what is kept under keys of ``kind``, but for ``keep``'s."""
    for old in [k for k in _KEPT if k[0] == kind and k != keep]:
        del _KEPT[old]


def close() -> None:
    """Close this process's renderers and forget everything kept."""
    for value in _KEPT.values():
        if hasattr(value, "close"):
            value.close()
    _KEPT.clear()
