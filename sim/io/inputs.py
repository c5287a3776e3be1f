"""Reading a path a user gave: only a regular file (a FIFO would block forever, a device never
end), within a size limit, and inside a folder where the format says it lies (a symlink out of
it is refused, not followed); every refusal names the path and what was wrong."""

from __future__ import annotations

import stat
from pathlib import Path


def regular_file(path, what: str, *, max_bytes: int | None = None, inside=None) -> Path:
    """``path`` checked as a readable input: ValueError naming ``what`` and the path unless it
    is a regular file (after links), at most ``max_bytes`` long, and, with ``inside``, a file
    whose real path lies in that folder."""
    p = Path(path)
    try:
        info = p.stat()
    except FileNotFoundError:
        raise ValueError(f"{what} {p}: cannot read it (no such file)") from None
    except OSError as exc:
        raise ValueError(f"{what} {p}: cannot be read ({exc.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a folder" if stat.S_ISDIR(info.st_mode) else "a FIFO" if stat.S_ISFIFO(info.st_mode) else "a device"
        raise ValueError(f"{what} {p} is {kind}, not a regular file")
    if inside is not None and not p.resolve().is_relative_to(Path(inside).resolve()):
        raise ValueError(f"{what} {p} leads outside {inside} (to {p.resolve()}); it must lie in that folder")
    if max_bytes is not None and info.st_size > max_bytes:
        raise ValueError(f"{what} {p} is {info.st_size:,} bytes, above the limit {max_bytes:,}")
    return p
