"""Write docs/paper.md, the paper beside our results, from a `scenefam reproduce` run's results.

Run: .venv/bin/python tools/paper_page.py RUN_DIR [-o docs/paper.md]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sim.io.files import write_text
from sim.report import paper_page


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="the folder a scenefam reproduce run wrote")
    parser.add_argument("-o", "--output", default=str(Path(__file__).resolve().parents[1] / "docs" / "paper.md"))
    args = parser.parse_args()
    write_text(Path(args.output), paper_page(args.run))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
