"""Writing result files whole or not at all: write to a temporary name beside, then rename."""

from __future__ import annotations

import contextlib
import csv
import json
import os
import re
import tempfile
from pathlib import Path

# mkstemp's names: the prefix, 8 characters of this alphabet, the suffix
_TEMP_MIDDLE = "[a-z0-9_]{8}"


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; on success it is renamed to ``path``."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=target.suffix or ".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would outlive the rename
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def temporaries_of(path: str | os.PathLike) -> list[Path]:
    """The temporary files ``atomic_path(path)`` makes that a killed write left beside ``path``:
    exactly its own names (``.NAME.XXXXXXXXSUFFIX``), never another file that a pattern of the
    name would also match (a name may hold ``*`` or ``[``)."""
    target = Path(path)
    suffix = target.suffix or ".tmp"
    own = re.compile(re.escape(f".{target.name}.") + _TEMP_MIDDLE + re.escape(suffix))
    try:
        names = os.listdir(target.parent)
    except FileNotFoundError:
        return []
    return [target.parent / n for n in sorted(names) if own.fullmatch(n) and not os.path.islink(target.parent / n)]


def create_exclusive(path: str | os.PathLike, mode: int = 0o644) -> int:
    """A file descriptor of ``path`` created anew for writing: a file or a symbolic link already
    there is an error (``FileExistsError``), so nothing is ever written through a link."""
    return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, mode)


def write_text(path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json(path, data) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def write_csv(path, header: list[str], rows) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(header)
            writer.writerows(rows)


def save_figure(fig, path, **kwargs) -> None:
    """Save a matplotlib figure as PNG atomically."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", **kwargs)
