"""The GUI's run: Run, Pause, Step and Reset, the agent stepped on the document's ticks with its
monitor and views, and the tab's finished runs kept, tabled and drawn until unticked."""

from __future__ import annotations

import numpy as np

from sim.gui.widgets import RUN_COLOURS, RUN_COLUMNS, _png


class _Runs:
    """The run in progress and the runs that have ended."""

    def _on_run(self, _=None) -> None:
        if self.run is not None and self.run.result is None:
            self._start_ticking()
            return
        # no run yet, or the last one has ended: a new run from the start
        self._guard(self._prepared, lambda setup: (self._begin(setup), self._start_ticking()))

    def _on_step(self, _=None) -> None:
        self._stop()
        if self.run is None:
            self._guard(self._prepared, lambda setup: (self._begin(setup), self._tick()))
        else:
            self._tick()

    def _on_pause(self, _=None) -> None:
        self._stop()
        if self.run is not None and self.run.result is None:
            self.status.object = f"paused after {len(self.run.steps)} steps"

    def _on_reset(self, _=None) -> None:
        self._stop()
        self.run = None
        self._clear_run_display()
        self.status.object = "reset"

    def _on_clear(self, _=None) -> None:
        self._no_run_under_way()
        self.session.waypoints, self.session.start = [], None
        self.route_text.value = ""
        self._route_changed(from_text=True)

    def _begin(self, setup) -> None:
        self._clear_run_display()
        self.run = self.session.begin(setup, self.settings())
        self.threshold_src.data = {"x": [0, max(1, len(setup.memory) - 1)], "y": [setup.threshold] * 2}
        self.monitor.title.text = f"familiarity monitor: threshold {setup.threshold:.0f} SAD"
        self._show_position()
        self._refresh_analysis()

    def _start_ticking(self) -> None:
        if self.timer is None:
            self.timer = self.doc.add_periodic_callback(self._tick, max(20, 1000 // int(self.speed.value)))

    def _restart_ticking(self) -> None:
        if self.timer is not None:
            self._stop()
            self._start_ticking()

    def _stop(self) -> None:
        if self.timer is not None:
            self.doc.remove_periodic_callback(self.timer)
            self.timer = None

    def _tick(self) -> None:
        run = self.run
        if run is None:
            self._stop()
            return
        step = run.advance()
        if step is None:
            self._stop()
            self._finished()
            return
        xy = run.setup.lattice.xy
        self.considered.stream(
            {"x": [xy[c.position][0] for c in step.considered], "y": [xy[c.position][1] for c in step.considered]}
        )
        self.path.stream({"x": [xy[run.position][0]], "y": [xy[run.position][1]]})
        self._show_position()

    def _show_position(self) -> None:
        run = self.run
        node = run.position
        levels = int(self.levels.value)
        sad = run.monitor(node)
        self.monitor_src.data = {"x": np.arange(len(sad)), "y": sad}
        self.current_view.object = _png(run.setup.views[node], levels)
        best = int(run.setup.match.memory_index[node])
        if best < 0:  # a model without stored views: the training view nearest in SAD
            best = int(np.argmin(sad))
        self.best_view.object = _png(run.setup.memory[best], levels)
        t, p = run.setup.lattice.transects[node], run.setup.lattice.points[node]
        heading = float(run.setup.match.bearing_deg[node])
        self.current_label.object = f"node t{t} p{p} ({node}), best bearing {heading:.0f} deg"
        self.best_label.object = f"training view {best} of {len(run.setup.memory)}, SAD {float(sad[best]):.0f}"
        if not self.path.data["x"]:
            x, y = run.setup.lattice.xy[node]
            self.path.data = {"x": [x], "y": [y]}
        self.status.object = f"running: {len(run.steps)} steps"

    def _finished(self) -> None:
        r = self.run.result
        verdict = "success" if r.success else f"failed ({r.failure_mode})"
        self.status.object = (
            f"finished: {verdict}; T = {r.T}, D = {r.D:.3f} m, {len(r.steps)} steps, "
            f"{r.end_distance:.2f} m from the route's end"
        )
        s = self.settings()
        xy = self.run.setup.lattice.xy[np.asarray(r.positions, int)]
        label = str(len(self.runs) + 1)
        self.runs.append(
            {
                "run": self.run,
                "settings": s,
                "xy": xy,
                "row": {
                    "colour": RUN_COLOURS[(int(label) - 1) % len(RUN_COLOURS)],
                    "run": label,
                    "settings": f"{s.resolution}px {s.model} {s.filter} {s.interval}deg /{s.divisor:g} {s.views}v",
                    "start": "t{} p{}".format(*self.run.start),
                    "success": "yes" if r.success else f"no ({r.failure_mode})",
                    "T": str(r.T),
                    "D": f"{r.D:.2f}",
                    "end": f"{r.end_distance:.2f}",
                },
            }
        )
        self.path.data = {"x": [], "y": []}  # the live path: the finished run is drawn in its own colour
        shown = f"run {label}"
        self.runs_shown.options = [f"run {r['row']['run']}" for r in self.runs]
        self.runs_shown.value = [*self.runs_shown.value, shown]
        self._show_runs()

    def _draw_runs(self) -> None:
        """Every finished run whose box is ticked, in its own colour (the table's swatch)."""
        shown = [r for r in self.runs if f"run {r['row']['run']}" in self.runs_shown.value]
        self.past_runs.data = {
            "xs": [list(r["xy"][:, 0]) for r in shown],
            "ys": [list(r["xy"][:, 1]) for r in shown],
            "color": [r["row"]["colour"] for r in shown],
            "label": [r["row"]["run"] for r in shown],
        }

    def _show_runs(self) -> None:
        """The runs table, the finished runs drawn, and the export menu."""
        rows = [r["row"] for r in self.runs]
        self.runs_src.data = {k: [row[k] for row in rows] for k in RUN_COLUMNS}
        self._draw_runs()
        options = [f"run {r['row']['run']}" for r in self.runs]
        self.run_pick.options = options
        self.run_pick.value = options[-1] if options else None
        self._picked()

    def _clear_run_display(self) -> None:
        for src in (self.considered, self.path, self.monitor_src, self.threshold_src):
            src.data = {"x": [], "y": []}
        self.current_view.object = self.best_view.object = None
        self.current_label.object = self.best_label.object = ""
        self.monitor.title.text = "familiarity monitor"
