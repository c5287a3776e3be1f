"""One digest of the code that makes a result: each cache (landscapes, views, tables, sweep cells,
experiments) keys its entries by the digest of the files that compute them, so that changed
code computes them again rather than reuse what older code made."""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@functools.cache
def code_digest(*patterns: str, exclude: tuple[str, ...] = ()) -> str:
    """The first 16 hex digits of the SHA-256 of every file matching ``patterns`` (globs relative
    to the repository's root, ``**`` for any depth), path and contents, in sorted order, less
    those matching ``exclude``."""
    files = sorted({p for pattern in patterns for p in ROOT.glob(pattern) if p.is_file()})
    if not files:
        raise ValueError(f"patterns={patterns!r} match no file under {ROOT}")
    digest = hashlib.sha256()
    for path in files:
        name = path.relative_to(ROOT).as_posix()
        if not any(path.match(x) for x in exclude):
            digest.update(name.encode() + path.read_bytes())
    return digest.hexdigest()[:16]
