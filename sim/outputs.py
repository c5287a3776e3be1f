"""One guard for every output a command writes, run before any work: an output may not be one
of the command's inputs (nor a spec they extend, a mesh file a world reads, or a built-in spec),
and must be writable."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

_BUILTIN_SPECS = (
    Path(__file__).resolve().parents[1] / "worlds" / "builtin",
    Path(__file__).resolve().parent / "sweeps",
)


def _same(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        return False
    return a.resolve() == b.resolve()


def protected(inputs: Iterable[tuple[str, object]], worlds: Iterable = ()) -> list[tuple[str, Path]]:
    """The files an output must not replace: each input, every spec a world spec extends (a
    ``.toml`` input's chain), every mesh file of ``worlds`` (``worlds.spec.World``s, the ant
    world's data among them), and every built-in world and sweep spec."""
    out: list[tuple[str, Path]] = []
    for world in worlds:
        out += [(f"mesh file of {world.name}'s {m.name}", Path(m.path)) for m in world.meshes if m.path]
    for what, path in inputs:
        if path is None or not Path(path).exists():
            continue
        out.append((what, Path(path)))
        if Path(path).suffix == ".toml" and Path(path).is_file():
            from worlds.specload import spec_files

            try:
                chain = spec_files(path)
            except (ValueError, OSError):
                chain = ()  # a spec that does not read is refused by the command itself
            out += [(f"spec {Path(path).name} extends", f) for f in chain[1:]]
    for folder in _BUILTIN_SPECS:
        out += [(f"built-in spec {f.name}", f) for f in sorted(folder.glob("*.toml"))]
    return out


def guard_output(
    flag: str,
    path,
    *,
    folder: bool,
    inputs: Iterable[tuple[str, object]] = (),
    writes: Iterable[str] = (),
    derived: Iterable[object] = (),
    worlds: Iterable = (),
) -> None:
    """Refuse ``flag``'s output ``path`` before any work if it, or a file the command writes
    there (``writes``: names inside a folder output; ``derived``: paths written beside a file
    output), is one of ``protected(inputs, worlds)``, or if it cannot be written: a folder wanted where a
    file is (or the reverse), or a nearest existing folder that is not writable. Nothing is
    created here, so a refused command leaves nothing behind."""
    if path is None:
        return
    p = Path(path)
    targets = [p, *(p / name for name in writes)] if folder else [p, *map(Path, derived)]
    for what, kept in protected(inputs, worlds):
        for target in targets:
            if _same(target, kept):
                name = f"{flag} {path}" if target == p else f"{flag} {path}: its {target.name}"
                kind = what if what.startswith(("built-in", "mesh file")) or "extends" in what else f"{what} itself"
                where = f" ({kept})" if "extends" in what else ""
                raise ValueError(f"{name} is the {kind}{where}; writing there would destroy it (choose another output)")
    if p.exists():
        if folder and not p.is_dir():
            raise ValueError(f"{flag} {path} is a file; give a folder")
        if not folder and p.is_dir():
            raise ValueError(f"{flag} {path} is a folder; give a file name")
    # an existing file output is replaced: what must be writable is the folder that holds it
    start = p if (p.exists() and p.is_dir()) else p.absolute().parent
    existing = next((a for a in (start, *start.parents) if a.exists()), Path("/"))
    if not existing.is_dir():
        raise ValueError(f"{flag} {path}: {existing} is a file, so nothing can be written below it")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"{flag} {path}: {existing} is not writable")
