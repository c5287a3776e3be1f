"""The live sweep's table: its typed Parquet and CSV rows, the success rates by agent and
resolution (with Wilson intervals), the failures by mode, their text and their plot."""

from __future__ import annotations

from pathlib import Path

from sim.io.files import save_figure, write_json, write_text
from sim.rates import wilson_interval
from sim.sweep.live_cell import COLUMNS
from sim.sweep.typed_table import write_table

#: The data dictionary: each column's meaning, unit and Arrow type name.
DESCRIPTIONS = {
    "route": ("the seeded route's name, r00 onwards", "", "string"),
    "turns": ("turns in the route (1 to 3)", "", "int64"),
    "length_m": ("the route's length through its waypoints", "m", "float64"),
    "resolution": ("sensor side N (views are N x N)", "pixels", "int64"),
    "agent": ("the agent (sim.sweep.live_spec.AGENTS)", "", "string"),
    "start": ("which of the route's starts 0.3 m off it (0: left, 1: right, 2: behind, of those clear)", "", "int64"),
    "success": ("the run ended within 2 lattice pitches of the route's end", "", "bool_"),
    "T": ("views considered in the run: the paper's time proxy", "views", "int64"),
    "D_m": ("sum over the chosen views of the distance to the nearest route place", "m", "float64"),
    "steps": ("steps taken", "steps", "int64"),
    "end_distance_m": ("distance from where the run ended to the route's end", "m", "float64"),
    "failure_mode": ("how a failed run ended (null for a success)", "", "string"),
    "budget_used": ("the run spent every step it was allowed", "", "bool_"),
}
AGENT_LABELS = {
    "live": "live agent (camera turns)",
    "lattice": "lattice agent, driven memory (Fig 10's), camera turns",
    "live_paper_rotation": "live agent, views rotated as the paper's",
    "lattice_paper_rotation": "lattice agent, views rotated as the paper's",
}


def write_live_results(out: Path, study, rows: list[list]) -> list[str]:
    """results.parquet and results.csv (one row per run), summary.json, summary.txt and sweep.png."""
    write_table(out, COLUMNS, DESCRIPTIONS, rows)
    table = [dict(zip(COLUMNS, r)) for r in rows]
    by_agent = rates(table, study.agents, study.resolutions)
    modes = failure_modes(table, study.agents)
    write_json(out / "summary.json", {"sweep": study.name, "rates": by_agent, "failure_modes": modes})
    write_text(out / "summary.txt", "\n".join(summary_lines(study, by_agent, modes)) + "\n")
    plot_rates(out / "sweep.png", by_agent, study.resolutions, study.routes, study.starts)
    return ["results.parquet", "results.csv", "summary.json", "summary.txt", "sweep.png"]


def rates(table: list[dict], agents, resolutions) -> dict:
    """Per agent and resolution: successes, runs, the rate (3 decimals) and its 95% Wilson interval."""
    out = {}
    for agent in agents:
        out[agent] = {}
        for n in resolutions:
            wins = [t["success"] for t in table if t["agent"] == agent and t["resolution"] == n]
            k = int(sum(wins))
            entry = {"successes": k, "runs": len(wins), "rate": round(k / len(wins), 3) if wins else None}
            entry["ci95"] = [round(v, 3) for v in wilson_interval(k, len(wins))] if wins else None
            out[agent][n] = entry
    return out


def failure_modes(table: list[dict], agents) -> dict:
    """Per agent, how many runs ended in each of the tracker's failure modes."""
    from scenefam.tracking import FAILURE_MODES

    return {
        agent: {m: sum(1 for t in table if t["agent"] == agent and t["failure_mode"] == m) for m in FAILURE_MODES}
        for agent in agents
    }


def summary_lines(study, by_agent: dict, modes: dict) -> list[str]:
    """The study's settings, its successes by agent and resolution, and its failures by mode."""
    lines = [
        f"Live study: {study.routes} seeded routes of 1-3 turns in lab_corridor's lab (seed {study.seed}), up to "
        f"{study.starts} starts 0.3 m off each, {study.interval_deg:g} deg, threshold {study.divisor:g}, "
        f"{study.max_steps} steps at most",
        "agent                  " + "".join(f"{n:>8d} px" for n in study.resolutions),
    ]
    for agent in study.agents:
        cells = (by_agent[agent][n] for n in study.resolutions)
        lines.append(f"{agent:22s} " + "".join(f"{c['successes']}/{c['runs']}".rjust(11) for c in cells))
    lines.append("failures by mode: " + "; ".join(f"{a}: {modes[a]}" for a in study.agents))
    return lines


def plot_rates(path, by_agent: dict, resolutions, n_routes: int, starts: int) -> None:
    """Share of runs reaching the route's end against the sensor's side, one line per agent."""
    from sim.plots import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for k, (agent, by_n) in enumerate(by_agent.items()):
        ax.plot(
            list(resolutions),
            [by_n[n]["rate"] for n in resolutions],
            marker="osD^"[k % 4],
            ls="-" if k < 2 else ":",
            label=AGENT_LABELS.get(agent, agent),
        )
    ax.set(
        xscale="log",
        xticks=list(resolutions),
        xticklabels=list(map(str, resolutions)),
        ylim=(-0.05, 1.05),
        xlabel="sensor N (px)",
        ylabel="share of runs reaching the route's end",
        title=f"{n_routes} routes of 1-3 turns, up to {starts} starts each",
    )
    ax.minorticks_off()
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
