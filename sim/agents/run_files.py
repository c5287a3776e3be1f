"""What a live run leaves on disk: run.json (every step and considered view, the memory,
threshold and speeds) and run_map.png (the plan, the learned route and the agent's path)."""

from __future__ import annotations

import numpy as np

from scenefam.tracking import TrackResult
from worlds.spec import World


def write_run(out, result: TrackResult, record: dict, *, world: World, run_world: World | None = None) -> None:
    """run.json (every step and considered view, the memory, threshold and speeds) and
    run_map.png (the run world's plan, the learned route, the agent's path, its considered views)."""
    from pathlib import Path

    from sim.io.files import save_figure, write_json
    from sim.plots import pyplot
    from sim.plots.plan import plan_axes

    out = Path(out)
    steps = [
        {
            "position": [round(float(v), 4) for v in s.position],
            "heading": round(s.heading_deg, 3),
            "passed": s.passed,
            "chosen_view": s.considered[s.chosen].view,
            "considered": [
                {
                    "view": c.view,
                    "position": [round(float(v), 4) for v in c.position],
                    "sad": c.familiarity,
                    "bearing": c.bearing_deg,
                }
                for c in s.considered
            ],
        }
        for s in result.steps
    ]
    write_json(
        out / "run.json",
        {
            **record,
            **result.summary(),
            "path": [[round(float(v), 4) for v in p] for p in result.positions],
            "headings": [round(h, 3) for h in result.headings],
            "steps_detail": steps,
        },
    )
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 8))
    plan_axes(ax, run_world or world, lattice_labels=False)
    learned = np.asarray(record["learned_xy"])
    ax.plot(learned[:, 0], learned[:, 1], "-", color="tab:blue", lw=2.5, label="learned route (driven)")
    ax.plot(*learned[-1], "o", color="tab:blue", ms=7, label="route end")
    considered = np.array([c.position for s in result.steps for c in s.considered]).reshape(-1, 2)
    if len(considered):
        ax.plot(considered[:, 0], considered[:, 1], ".", ms=2, color="orange", label="considered views")
    path = np.asarray(result.positions, float)
    ax.plot(
        path[:, 0],
        path[:, 1],
        "-",
        color="red" if result.success else "darkred",
        lw=1.2,
        label=f"agent path ({result.failure_text()})",
    )
    ax.plot(*path[0], "^", color="red", ms=7, label="start")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    ax.set_title(
        f"{record['run_world']}: {'success' if result.success else result.failure_mode}, T = {result.T}, "
        f"D = {result.D:.2f} m, {len(result.steps)} steps"
    )
    save_figure(fig, out / "run_map.png", dpi=100, bbox_inches="tight")
    plt.close(fig)
