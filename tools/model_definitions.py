"""The models as the field defines them beside scenefam's earlier definitions, everything else
the same: InfoMax under BoB robotics' rate (0.97 / (inputs x hidden), the default) and under
Baddeley et al.'s MATLAB rate (0.001 / inputs); and the models on views of Ardin et al.'s
inverting sensor (``SensorConfig(invert=True)``) beside the plain one. In the models study's
lab (Fig 7's route from its starts, the rearranged lab, the months-later cart path) and, where
the ant-world data is, on the ant-route study's routes recapitulated live by the scanning agent.

Run: .venv/bin/python tools/model_definitions.py --survey-file runs/reproduce/cache/lab_corridor.h5 \\
    --cache runs/reproduce/cache -o runs/model_definitions [--starts 8] [--ant-routes 3]
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from scenefam.models import InfoMax, MushroomBody

RATES = (InfoMax(), InfoMax(learning_rate=0.001, rate_scaling="inputs"))
SENSORS = {"plain": False, "inverted": True}  # the same models on each sensor
ON_BOTH = ("perfect_memory", InfoMax(), MushroomBody())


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
    survey = SurveyViews.load(args.survey_file, regions=experiment("models").regions)
    ants = args.ant_routes and os.environ.get(antroutes.DATA)
    summary: dict = {}
    for name, invert in SENSORS.items():
        compared = (*RATES, MushroomBody(), "perfect_memory") if not invert else ON_BOTH
        lab = models.run(
            survey,
            out / f"lab-{name}",
            models=list(compared),
            resolutions=resolutions,
            starts=args.starts,
            corridor_frames=12,
            max_steps=300,
            cache=Path(args.cache),
            invert=invert,
        )
        print(f"sensor: {name}\n" + "\n".join(lab["lines"]))
        summary[f"lab-{name}"] = {k: v for k, v in lab.items() if k != "lines"}
        if ants:
            run = antroutes.run(
                None,
                out / f"ants-{name}",
                routes=args.ant_routes,
                starts=1,
                models=list(compared),
                navigators=("scan",),
                resolutions=(20,),
                max_steps=300,
                invert=invert,
            )
            print(f"sensor: {name}\n" + "\n".join(run["lines"]))
            summary[f"ants-{name}"] = {k: v for k, v in run.items() if k != "lines"}
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str))


if __name__ == "__main__":
    main()
