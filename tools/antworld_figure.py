"""The README's picture of the Seville ant world: its plan from above with an ant's route, and
the panorama an ant's eye (1 cm up) sees at one place of it, as scenefam renders it.

Run: SCENEFAM_ANTWORLD=/path/to/antworld .venv/bin/python tools/antworld_figure.py docs/figures/antworld.png
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import worlds
from sim.io.files import save_figure
from sim.io.routes import read_route
from sim.plots import pyplot
from sim.plots.plan import plan_axes
from sim.render import make_renderer


def main(out: str) -> None:
    world = worlds.load_world("antworld")
    route = read_route(Path(os.environ["SCENEFAM_ANTWORLD"]) / "ant1_route1.bin")
    xy, headings = route.poses(every_m=0.05)
    k = len(xy) // 2
    with make_renderer(world) as renderer:
        pano = renderer.panorama(xy[k, 0], xy[k, 1], headings[k])
    plt = pyplot()
    fig, (plan, view) = plt.subplots(1, 2, figsize=(15, 5.2), gridspec_kw={"width_ratios": [1, 2.4]})
    plan_axes(plan, world, lattice_labels=False)
    plan.plot(route.xy[:, 0], route.xy[:, 1], "-", color="tab:orange", lw=1.6, label="ant1_route1")
    plan.plot(*xy[k], "o", color="k", ms=5, label="the panorama's place")
    plan.legend(loc="lower left", fontsize=7)
    view.imshow(pano, cmap="gray", vmin=0, vmax=255, extent=(0, 360, -45, 45), aspect="auto")
    view.set(
        xlabel=f"azimuth (degrees clockwise from the heading, {headings[k]:.0f} deg)",
        ylabel="elevation (deg)",
        title="the panorama 1 cm above the ground (gray: BoB's green channel)",
    )
    fig.tight_layout()
    save_figure(fig, out, dpi=90)


if __name__ == "__main__":
    main(sys.argv[1])
