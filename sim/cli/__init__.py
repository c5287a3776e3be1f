"""The ``scenefam`` command line: one module a command group (``sim.cli.worlds``,
``sim.cli.render``, ``sim.cli.studies``, ``sim.cli.track``, ``sim.cli.run``), assembled here."""

from __future__ import annotations

import argparse
import logging
import sys

from scenefam.errors import ScenefamError
from sim.cli import render, run, studies, track, worlds


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="scenefam", description="Navigation by scene familiarity testbed")
    parser.add_argument("-v", "--verbose", action="store_true", help="log what is chosen automatically")
    sub = parser.add_subparsers(dest="command", required=True)
    for group in (worlds, render, studies, track, run):
        group.add_parsers(sub)
    for command in sub.choices.values():  # -v after the command too; SUPPRESS keeps a -v given before it
        command.add_argument(
            "-v", "--verbose", action="store_true", default=argparse.SUPPRESS, help="log what is chosen automatically"
        )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(name)s: %(message)s")
    try:
        return args.func(args)
    except (ScenefamError, ValueError) as exc:  # a TypeError or RuntimeError is a bug: its traceback shows
        print(f"scenefam: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a path the user gave: missing, a folder, unwritable, a full disk
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"scenefam: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "scenefam: interrupted; finished survey chunks are kept in OUTPUT.partial/ and the same command "
            "resumes from them",
            file=sys.stderr,
        )
        return 130
