"""The ``scenefam`` command line: one module a command group (``sim.cli.worlds``,
``sim.cli.render``, ``sim.cli.studies``, ``sim.cli.track``, ``sim.cli.run``), assembled here."""

from __future__ import annotations

import argparse
import logging
import re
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


# A value of numbers that starts with a minus ("-45,45", "-1.5,2;3,4"): argparse takes it for a flag.
_NEGATIVE_NUMBERS = re.compile(r"-[\d.][\d.eE+\-]*([,;][\s\d.eE+\-]*)*")


def _negative_values_joined(argv: list[str]) -> list[str]:
    """``--flag -45,45`` as ``--flag=-45,45``, the form argparse reads, so the documented form works."""
    out: list[str] = []
    for token in argv:
        if out and _NEGATIVE_NUMBERS.fullmatch(token) and out[-1].startswith("--") and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={token}"
        else:
            out.append(token)
    return out


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(_negative_values_joined(list(sys.argv[1:] if argv is None else argv)))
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
