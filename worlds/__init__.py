"""Declarative worlds: TOML specs of rooms, corridors and walkways, their validation, and
builders to MJCF (MuJoCo) and trimesh. Nothing here imports OpenGL."""

from __future__ import annotations

import difflib
from pathlib import Path

from worlds.check import SurveyGrid, check_world, survey_grid
from worlds.model import all_objects, world_parts
from worlds.perturb import perturb
from worlds.spec import World, WorldSpecError
from worlds.specload import BUILTIN_DIR, load_world_file, world_from_dict


def builtin_names() -> list[str]:
    """The names of the built-in worlds, sorted."""
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.toml"))


def load_world(name_or_path: str | Path, *, check: bool = True) -> World:
    """A built-in world by name, or a spec file by path; checked unless ``check=False``."""
    text = str(name_or_path)
    if text in builtin_names():
        world = load_world_file(BUILTIN_DIR / f"{text}.toml").replace(source=f"worlds/builtin/{text}.toml")
    elif Path(text).suffix == ".toml" or Path(text).exists():
        world = load_world_file(text)
    else:
        close = difflib.get_close_matches(text, builtin_names(), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"world {text!r} is neither a built-in ({', '.join(builtin_names())}) nor a .toml file{hint}")
    if check:
        check_world(world)
    return world


__all__ = [
    "SurveyGrid",
    "World",
    "WorldSpecError",
    "all_objects",
    "builtin_names",
    "check_world",
    "load_world",
    "load_world_file",
    "perturb",
    "survey_grid",
    "world_from_dict",
    "world_parts",
]
