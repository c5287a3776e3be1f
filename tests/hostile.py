"""What the reliability tests share: a small room's spec, a survey file of noise panoramas, and
the check that a command failed in one line naming what was wrong."""

import numpy as np

from sim.cli import main
from sim.io.survey_file import COLUMNS, write_survey_file


def room(width: float = 4.0, depth: float = 3.0, *, outdoor: bool = False) -> str:
    """A spec's materials and one space ``width`` x ``depth`` metres (outdoor: no ceiling)."""
    return (
        '\n[materials]\npaint = { color = [0.8, 0.8, 0.8] }\n[[spaces]]\nname = "room"\n'
        f"min = [0.0, 0.0]\nmax = [{width}, {depth}]\nheight = 2.8\n"
        'wall_material = "paint"\nfloor_material = "paint"\nceiling_material = "paint"\n'
        + ("outdoor = true\n" if outdoor else "")
    )


def noise_landscape(path, n: int = 12):
    """A survey file of ``n`` noise panoramas (8 x 16) on a lattice 4 points wide."""
    nodes = {c: np.zeros(n) for c in COLUMNS}
    nodes["transect"], nodes["point"] = np.arange(n) // 4 + 1, np.arange(n) % 4 + 1
    panoramas = np.random.default_rng(0).integers(0, 255, (n, 8, 16), dtype=np.uint8)
    write_survey_file(path, panoramas, nodes, kind="survey", metadata={"lattice": {"pitch": 0.127, "origin": [0, 0]}})
    return path


def fails(capsys, argv, words: str) -> str:
    """``scenefam ARGV`` exits 2 with one line on stderr holding ``words``, and no traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    return err
