"""The models as the field defines them beside scenefam's earlier definitions, everything else
the same: InfoMax under BoB robotics' rate (0.97 / (inputs x hidden), the default) and under
Baddeley et al.'s MATLAB rate (0.001 / inputs); the mushroom body driven by the inverted view
(Ardin's, the default) and by the view itself. In the models study's lab (Fig 7's route from its
starts, the rearranged lab, the months-later cart path) and, where the ant-world data is, on the
ant-route study's routes recapitulated live by the scanning agent.

Run: .venv/bin/python tools/model_definitions.py --survey-file runs/reproduce/cache/lab_corridor.h5 \
    --cache runs/reproduce/cache -o runs/model_definitions [--starts 8] [--ant-routes 3]
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from scenefam.models import InfoMax, MushroomBody

VARIANTS = (
    InfoMax(),
    InfoMax(learning_rate=0.001, rate_scaling="inputs"),
    MushroomBody(),
    MushroomBody(invert=False),
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--survey-file", required=True, help="the lab_corridor survey file")
    parser.add_argument("--cache", required=True, help="where the models study's renders are kept")
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--starts", type=int, default=8)
    parser.add_argument("--resolutions", default="10,20,40")
    parser.add_argument("--ant-routes", type=int, default=3, help="ant routes to run live (0: none)")
    args = parser.parse_args()
    from sim.experiments import SurveyViews, antroutes, experiment, models

    out = Path(args.output)
    resolutions = tuple(int(v) for v in args.resolutions.split(","))
    lab = models.run(
        SurveyViews.load(args.survey_file, regions=experiment("models").regions),
        out / "lab",
        models=list(VARIANTS),
        resolutions=resolutions,
        starts=args.starts,
        corridor_frames=12,
        max_steps=300,
        cache=Path(args.cache),
    )
    print("\n".join(lab["lines"]))
    summary = {"lab": {k: v for k, v in lab.items() if k != "lines"}}
    if args.ant_routes and os.environ.get(antroutes.DATA):
        ants = antroutes.run(
            None,
            out / "ants",
            routes=args.ant_routes,
            starts=1,
            models=list(VARIANTS),
            navigators=("scan",),
            resolutions=(20,),
            max_steps=300,
        )
        print("\n".join(ants["lines"]))
        summary["ants"] = {k: v for k, v in ants.items() if k != "lines"}
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))


if __name__ == "__main__":
    main()
