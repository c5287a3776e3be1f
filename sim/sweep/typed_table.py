"""A flat sweep's table as files: results.parquet, typed, each column's description and unit in
its schema, and results.csv, the same rows (the live, ant-route and models sweeps)."""

from __future__ import annotations

import json
from pathlib import Path

from sim.io.files import atomic_path, write_csv


def write_table(out: Path, columns, descriptions: dict, rows: list[list]) -> list[str]:
    """``rows`` (lists in the order of ``columns``) as ``out/results.parquet`` and
    ``out/results.csv``; ``descriptions`` maps each column to (meaning, unit, Arrow type name).
    Returns the names written."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    fields = [
        pa.field(c, getattr(pa, kind)(), metadata={"description": text, "unit": unit})
        for c in columns
        for text, unit, kind in [descriptions[c]]
    ]
    schema = pa.schema(fields, metadata={"scenefam.columns": json.dumps(descriptions)})
    with atomic_path(out / "results.parquet") as tmp:
        pq.write_table(pa.Table.from_pylist([dict(zip(columns, r)) for r in rows], schema=schema), tmp)
    write_csv(out / "results.csv", list(columns), rows)
    return ["results.parquet", "results.csv"]
