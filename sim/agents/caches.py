"""What a survey file's views and per-node tables cost once: computed block by block with
progress, and kept beside the file (``FILE.views/``) keyed by what made them, written whole or
not at all."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import os
import zipfile
from pathlib import Path

import numpy as np

import scenefam
from scenefam.config import TrackerConfig
from scenefam.models import Learned
from sim.codedigest import code_digest
from sim.io.files import create_exclusive


def survey_views(land, config: scenefam.SensorConfig, *, cache: bool = True, progress=None) -> np.ndarray:
    """Sensor views of every panorama of an open survey file, in file order. With ``cache``
    they are kept beside the file (``FILE.views/KEY.npy``), keyed by what made the panoramas
    (the render job and versions, or the file's size and time for a file without a job), the
    sensor configuration and the preprocessing code, so they are recomputed when any of those
    changes, and only then. A folder that cannot be written just means no cache."""
    return survey_views_at(land, config, [config.resolution], cache=cache, progress=progress)[config.resolution]


BLOCK = 256  # panoramas or nodes computed at a time, between progress reports


def survey_views_at(land, config: scenefam.SensorConfig, resolutions, *, cache: bool = True, progress=None) -> dict:
    """``survey_views`` at each of ``resolutions`` (``config``'s other settings), as a dict
    N -> views: those not cached are computed together, block by block, each panorama imaged
    and equalised once for all of them (``scenefam.views_at_resolutions``), and cached apart.
    ``progress(done, total, what)`` hears of each block."""
    configs = {n: dataclasses.replace(config, resolution=n) for n in resolutions}
    shapes = {n: (len(land), n, n) for n in configs}
    targets = {n: _views_cache_path(land, c) if cache else None for n, c in configs.items()}
    got = {}
    for n in configs:
        found = _load_cached(targets[n], lambda arrays, n=n: arrays["views"].shape == shapes[n])
        if found is not None:
            got[n] = found["views"]
    missing = [n for n in configs if n not in got]
    if missing:
        out = {n: np.empty(shapes[n], np.uint8) for n in missing}
        for start in range(0, len(land), BLOCK):
            block = land.panoramas[start : start + BLOCK]
            views = scenefam.views_at_resolutions(block, config, missing, elevation_deg=land.elevation_deg)
            for n in missing:
                out[n][start : start + len(block)] = views[n]
            if progress is not None:
                progress(start + len(block), len(land), "views")
        for n in missing:
            _store_cached(targets[n], {"views": out[n]}, land.path)
            got[n] = out[n]
    return {n: got[n] for n in resolutions}


PAPERS_MODEL = TrackerConfig().model  # the tracker's default: the paper's perfect memory


def survey_table(
    land, views, learned, *, config: scenefam.SensorConfig, interval_deg: float, cache: bool = True, progress=None
):
    """The per-node table of an open survey file's ``views`` (from ``survey_views(land,
    config)``) against a learned model. A model whose table is its map (``Learned.table_digest``: perfect
    memory's quiver map) is searched whole, with ``cache`` kept beside the views, keyed also by
    that digest, the interval and the rotation-search code, so a second run on the same route
    (other starts, thresholds or policies) does not search again. Another model's table
    searches each node when a run first asks for it.
    ``learned`` may also be training views, for the paper's perfect memory. ``progress(done,
    total, what)`` hears of each block of nodes searched."""
    if not isinstance(learned, Learned):  # training views: the tracker's default model, the paper's
        learned = PAPERS_MODEL.learn(learned, geometry=config.geometry)
    digest = learned.table_digest()  # the model says whether its table is worth searching whole
    if digest is None:
        return learned.table(views, interval_deg=interval_deg)

    def compute():
        match = search_in_blocks(learned, views, interval_deg=interval_deg, progress=progress, what="per-node table")
        return {name: getattr(match, name) for name in _MATCH_FIELDS}

    target = None
    if cache:
        blob = json.dumps(
            {
                "learned": digest,
                "interval": float(interval_deg),
                "code": code_digest("scenefam/rotation.py", "scenefam/sad.py", "scenefam/models/*.py"),
            }
        )
        views_path = _views_cache_path(land, config)
        target = views_path.with_name(f"{views_path.stem}-table-{hashlib.sha256(blob.encode()).hexdigest()[:16]}.npz")
    got = _cached(target, compute, lambda got: got["familiarity"].shape == (len(views),), land.path)
    return scenefam.RotationMatch(got["familiarity"], got["bearing_deg"], got["memory_index"])


_MATCH_FIELDS = ("familiarity", "bearing_deg", "memory_index")


def search_in_blocks(
    learned: Learned, views, *, interval_deg: float, block: int = BLOCK, progress=None, what: str = "nodes searched"
) -> scenefam.RotationMatch:
    """``learned.search(views)`` a block of ``block`` views at a time, ``progress(done, total,
    what)`` after each (which may raise to stop it): node by node, so the blocks give the whole
    search's answer."""
    parts = []
    for start in range(0, len(views), block):
        parts.append(learned.search(views[start : start + block], interval_deg=interval_deg))
        if progress is not None:
            progress(min(start + block, len(views)), len(views), what)
    return scenefam.RotationMatch(*(np.concatenate([getattr(p, f) for p in parts]) for f in _MATCH_FIELDS))


def _cached(target: Path | None, compute, valid, source) -> dict:
    """Arrays from ``target`` (.npy for one array named ``views``, else .npz) if it exists and
    passes ``valid``, else ``compute()``'s, written there by rename when the folder allows."""
    got = _load_cached(target, valid)
    if got is None:
        got = compute()
        _store_cached(target, got, source)
    return got


def _load_cached(target: Path | None, valid) -> dict | None:
    if target is None or not target.exists():
        return None
    try:
        with open(target, "rb") as file:  # numpy leaves a file open when a damaged .npz fails
            got = {"views": np.load(file)} if target.suffix == ".npy" else dict(np.load(file))
        return got if valid(got) else None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None  # a damaged cache entry is recomputed and replaced


def _store_cached(target: Path | None, arrays: dict, source) -> None:
    if target is None:
        return
    tmp = target.with_name(f"{target.stem}.{os.getpid()}.tmp{target.suffix}")
    try:
        target.parent.mkdir(exist_ok=True)
        tmp.unlink(missing_ok=True)  # a killed writer's, or a link planted there: never written through
        with os.fdopen(create_exclusive(tmp), "wb") as fh:
            if target.suffix == ".npy":
                np.save(fh, arrays["views"])
            else:
                np.savez(fh, **arrays)
        os.replace(tmp, target)
    except OSError as exc:
        logging.getLogger(__name__).info("not cached beside %s: %s", source, exc)
        tmp.unlink(missing_ok=True)  # a full disk leaves no half-written entry behind


def _views_cache_path(land, config: scenefam.SensorConfig) -> Path:
    path = Path(land.path)
    made = land.metadata.get("job")
    if made:
        made = [made, land.metadata.get("versions")]
    else:
        stat = path.stat()
        made = [stat.st_size, stat.st_mtime_ns]
    blob = json.dumps(
        {
            "landscape": made,
            "height": land.height,  # a survey at several heights: one level's views
            "sensor": config.to_dict(),
            "code": code_digest("scenefam/sensor.py", "scenefam/lens.py", "scenefam/image.py", "scenefam/filters.py"),
        },
        sort_keys=True,
        default=str,
    )
    return path.with_name(path.name + ".views") / f"{hashlib.sha256(blob.encode()).hexdigest()[:24]}.npy"
