"""One browser tab's GUI: the landscape opened, the route placed, the analyses, and the run
stepped on the tab's own worker thread (``sim.gui.session`` holds its state)."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from sim.gui.exports import _Exports
from sim.gui.session import GuiError, GuiSettings, parse_route_text
from sim.gui.widgets import QUIVER_SHOWN, RUN_COLOURS, RUN_COLUMNS, _png, _Widgets, plan_patches

logger = logging.getLogger(__name__)


class GuiApp(_Widgets, _Exports):
    """One tab's page. Heavy work runs in order on the tab's own worker thread; its results
    come back to the page on the document's next tick, so the page stays responsive."""

    def __init__(self, landscapes: dict[str, Path]):
        self._build(landscapes)

    def _later(self, handler, *, about: str | None = None):
        """``handler(event)`` on the document's next tick: Panel runs widget callbacks outside
        the Bokeh document's lock, and the map's sources may only change under it. ``about``
        names what the handler changes, so its success clears a message about it."""

        def deferred(event):
            self.doc.add_next_tick_callback(lambda: self._guard(handler, event, about=about))

        return deferred

    def _guard(self, fn, *args, about: str | None = None):
        """Run ``fn``; a GuiError (or a bad value) becomes the page's message, never a traceback.
        A change that succeeds clears a message about itself, and a refused run's (which a
        change of the route or the settings is what puts right)."""
        try:
            fn(*args)
        except (GuiError, ValueError) as exc:
            self._say(str(exc), about=about)
            return False
        if about is not None and self._said_about in (about, "run"):
            self._say(None)
        return True

    def _say(self, text: str | None, *, about: str | None = None) -> None:
        self.message.object, self.message.visible = (text or ""), bool(text)
        self._said_about = about if text else None

    def _no_run_under_way(self) -> None:
        """Refuse a change that would end a run still under way (running or paused)."""
        if self.run is not None and self.run.result is None:
            raise GuiError(
                f"a run is under way ({len(self.run.steps)} steps): let it finish, or Reset it, "
                "before changing the route"
            )

    def settings(self) -> GuiSettings:
        return GuiSettings(
            resolution=int(self.resolution.value),
            levels=int(self.levels.value),
            geometry=self.geometry.value,
            interval=int(self.interval.value),
            divisor=float(self.divisor.value),
            views=int(self.views.value),
            heading_policy=self.heading_policy.value,
            edge_policy=self.edge_policy.value,
            reference=self.reference.value,
            model=self.model.value,
            filter=self.filter.value,
        ).checked()

    def _open(self, name, height: float | None = None) -> None:
        self._stop()
        before, start = list(self.session.waypoints), self.session.start
        self.session.open(name, height=height)
        carried = ""
        if before:  # the route goes with the switch where the new lattice has its nodes, else visibly away
            try:
                self.session.set_waypoints(before)
                if start is not None:
                    self.session.lattice.index(*start)
                    self.session.start = start
                carried = f" The route ({len(before)} points) is carried over."
            except (GuiError, ValueError):
                self.session.waypoints, self.session.start = [], None
                carried = f" The route ({len(before)} points) is not on this lattice: it was cleared."
        self._syncing = True
        try:
            self.route_text.value = "; ".join(f"{t},{p}" for t, p in self.session.waypoints)
        finally:
            self._syncing = False
        self.layer = None
        if self.landscape.value != name:
            self.landscape.value = name
        levels = {f"{h:g}": h for h in self.session.heights}
        self._syncing = True
        try:
            self.level.options = list(levels)
            self.level.value = f"{self.session.height:g}" if self.session.height is not None else None
        finally:
            self._syncing = False
        self.level.visible = len(levels) > 1
        lat = self.session.lattice
        self.nodes.data = {
            "x": lat.xy[:, 0],
            "y": lat.xy[:, 1],
            "value": np.ones(len(lat)),
            "alpha": np.zeros(len(lat)),
            "dot": np.ones(len(lat)),
            "t": lat.transects,
            "p": lat.points,
        }
        self.plan.data = plan_patches(self.session.world)
        self.run = None
        self.runs = []
        self.runs_shown.options, self.runs_shown.value = [], []
        self._show_runs()
        self._draw_route()
        self._clear_run_display()
        self._say(None)
        self.status.object = f"{name}: {len(lat)} nodes." + (carried or " Place a route: click on the map.")
        self._refresh_analysis()
        try:  # the views of the opened landscape, made ready while the user places a route
            settings = self.settings()
        except GuiError:
            return
        self._background(
            "the landscape's views", lambda progress: self.session.views(settings, progress=progress), None, quiet=True
        )

    def _tap(self, event) -> None:
        if self.session.lattice is None:
            return
        mode = self.click_mode.value
        if mode == "route":
            self._no_run_under_way()
            self.session.add_waypoint(event.x, event.y)
            self._route_changed()
        elif mode == "start":
            self._no_run_under_way()
            self.session.start = self.session.snap(event.x, event.y)
            self._route_changed()
        else:
            self.volcano_node = self.session.snap(event.x, event.y)
            if self.analysis.value != "volcano of a node":
                self.analysis.value = "volcano of a node"
            else:
                self._refresh_analysis()

    def _dragged(self, attr, old, new) -> None:
        if self._syncing or self.session.lattice is None:
            return
        if not self._guard(self._no_run_under_way, about="route"):
            self._draw_route()  # the dragged point back where the run's route has it
            return
        self.session.waypoints = [self.session.snap(x, y) for x, y in zip(new["x"], new["y"])]
        self._route_changed()

    def _typed_route(self, text: str) -> None:
        if self._syncing:
            return
        nodes = parse_route_text(text)
        if nodes == self.session.waypoints:  # the page's own echo of a click
            return
        try:
            self._no_run_under_way()
        except GuiError:
            self._syncing = True
            try:  # the field shows the route the run follows
                self.route_text.value = "; ".join(f"{t},{p}" for t, p in self.session.waypoints)
            finally:
                self._syncing = False
            raise
        self.session.set_waypoints(nodes)  # an empty field clears the route
        self._route_changed(from_text=True)

    def _route_changed(self, from_text: bool = False) -> None:
        self._stop()
        self.run = None
        self._clear_run_display()
        self._draw_route()
        self._say(None)
        if not from_text:
            self.route_text.value = "; ".join(f"{t},{p}" for t, p in self.session.waypoints)
        n = len(self.session.waypoints)
        detail = ""
        if n >= 2:
            route = self.session.route()
            detail = f"; {len(route)} route nodes, bearings " + ", ".join(
                f"{b:.0f}" for b in dict.fromkeys(np.round(route.bearings_deg))
            )
        self.status.object = f"route: {n} point{'s' if n != 1 else ''}{detail}"
        if self.analysis.value == "route trough and quiver":
            self._refresh_analysis()

    def _settings_changed(self) -> None:
        self.settings()  # a refusal is the page's message, about the settings, until a change puts it right
        if self.run is not None:
            self._on_reset()
        self._refresh_analysis()

    def _draw_route(self) -> None:
        s = self.session
        xy = [s.node_xy(n) for n in s.waypoints]
        self._syncing = True
        try:
            self.waypoint_src.data = {"x": [x for x, _ in xy], "y": [y for _, y in xy]}
        finally:
            self._syncing = False
        if len(s.waypoints) >= 2:
            try:
                route = s.route()
                pts = s.lattice.xy[route.nodes]
                self.route_line.data = {"x": pts[:, 0], "y": pts[:, 1]}
            except GuiError:
                self.route_line.data = {"x": [x for x, _ in xy], "y": [y for _, y in xy]}
        else:
            self.route_line.data = {"x": [], "y": []}
        start = s.start if s.start is not None else (s.waypoints[0] if s.waypoints else None)
        self.start_src.data = {"x": [s.node_xy(start)[0]] if start else [], "y": [s.node_xy(start)[1]] if start else []}

    # -- heavy work off the page's thread -------------------------------------------------
    def _background(self, label: str, work, then, *, quiet: bool = False) -> None:
        """``then(work(progress))``, with ``work`` on the tab's worker thread (requests queue in order).
        ``work(progress)`` reports ``progress(done, total, what)``: the bar shows the fraction done.
        The status line says what is being done and, at the end, "done" or "stopped" (a
        ``quiet`` job, prepared ahead for the user, shows only the bar)."""
        self.busy += 1
        self.progress.visible, self.progress.active, self.progress.value = True, True, -1
        self.cancel.visible = True
        job = [label, quiet]
        self._pending.append(job)
        if not quiet:  # said at once: under way, or queued behind the work under way
            ahead = [j[0] for j in self._pending[:-1] if not j[1]]
            self.status.object = f"queued: {label} (after {ahead[0]})" if ahead else f"working: {label} ..."
        generation = self._generation

        def fraction(done: int, total: int, what: str) -> None:  # from the worker: the page updates on its tick
            if generation != self._generation:  # Cancel was pressed since this job was asked for
                raise GuiError(f"cancelled: {label}")
            value = int(100 * done / max(1, total))
            text = None if quiet else f"working: {what}, {done} of {total}"
            self.doc.add_next_tick_callback(lambda: self._progress(value, text))

        def work_unless_cancelled(progress):
            progress(0, 1, label)  # a job queued behind a cancelled one is cancelled too
            return work(progress)

        def done(future):
            def back():
                self._pending.remove(job)
                self.busy -= 1
                if not self.busy:
                    self.progress.visible, self.progress.active = False, False
                    self.cancel.visible = False
                try:
                    result = future.result()
                except (GuiError, ValueError) as exc:
                    if not quiet:
                        self.status.object = f"stopped: {label}"
                    self._say(str(exc))
                    return
                except Exception as exc:  # shown, and logged with its traceback for the developer
                    logger.exception("scenefam gui: %s failed", label)
                    if not quiet:
                        self.status.object = f"stopped: {label}"
                    self._say(f"{label} failed: {exc}")
                    return
                if then is not None and self._guard(then, result) and not quiet:
                    self._say(None)  # what went wrong before is put right
                if not quiet and str(self.status.object).startswith("working:"):
                    after = [j[0] for j in self._pending if not j[1]]  # what is queued runs next: said so
                    self.status.object = f"working: {after[0]} ..." if after else f"done: {label}"

            self.doc.add_next_tick_callback(back)

        self.executor.submit(work_unless_cancelled, fraction).add_done_callback(done)

    def _cancel_work(self) -> None:
        """Stop the work under way and what is queued behind it, at their next block."""
        self._generation += 1

    def _progress(self, value: int, text: str | None) -> None:
        if self.busy:
            self.progress.active, self.progress.value = False, value
            if text is not None:
                queued = [j[0] for j in self._pending[1:] if not j[1]]
                self.status.object = text + (f" (then: {'; '.join(queued)})" if queued else "")

    def _prepared(self, then) -> None:
        settings = self.settings()
        self.session.route()  # refuse a short or broken route before any work
        self._background(
            f"views at {settings.resolution}x{settings.resolution} and the per-node table",
            lambda progress: self.session.setup(settings, progress=progress),
            then,
        )

    # -- the run --------------------------------------------------------------------------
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

    # -- analyses -------------------------------------------------------------------------
    def _refresh_analysis(self) -> None:
        choice = self.analysis.value
        self.quiver.data = {"x0": [], "y0": [], "x1": [], "y1": []}
        if choice == "none" or self.session.lattice is None:
            if self.session.lattice is not None:  # the plan shows through
                n = len(self.session.lattice)
                self.nodes.data = {**self.nodes.data, "value": np.ones(n), "alpha": np.zeros(n), "dot": np.ones(n)}
                self.colour_bar.visible = False
                self.layer = None
            return
        settings = self.settings()
        if choice == "familiarity landscape":
            import scenefam

            self._background(
                "the familiarity landscape",
                lambda progress: scenefam.familiarity_landscape(self.session.views(settings, progress=progress)),
                lambda v: self._colour(v, title="mean SAD to every view (dark: familiar)"),
            )
        elif choice == "volcano of a node":
            if self.volcano_node is None:
                raise GuiError("choose 'volcano node' under 'a click places', then click a node")
            import scenefam

            k = self.session.lattice.index(*self.volcano_node)

            def volcano(progress):
                views = self.session.views(settings, progress=progress)
                return scenefam.sad_one_to_many(views[k], views).astype(float)

            self._background(
                f"the volcano of t{self.volcano_node[0]} p{self.volcano_node[1]}",
                volcano,
                lambda v: self._colour(v, title=f"SAD to t{self.volcano_node[0]} p{self.volcano_node[1]}'s view"),
            )
        else:
            self.session.route()
            self._prepared(self._trough)

    def _colour(self, values, *, title: str, bearings=None) -> None:
        """Shade the nodes by ``values`` (SAD: low, familiar, is dark) with the colour bar's
        ``title``, the node dots hidden under it; the map PNG exports this layer as it is."""
        values = np.asarray(values, float)
        n = len(values)
        self.nodes.data = {**self.nodes.data, "value": values, "alpha": np.full(n, 0.85), "dot": np.zeros(n)}
        self.layer = {"values": values, "title": title, "bearings": bearings}
        lo, hi = float(values.min()), float(values.max())
        self.mapper.low, self.mapper.high = lo, (hi if hi > lo else lo + 1)
        self.colour_bar.title, self.colour_bar.visible = title, True

    def _trough(self, setup) -> None:
        import scenefam

        self._colour(
            setup.match.familiarity,
            title="least SAD over memory and turns (dark: familiar)",
            bearings=np.asarray(setup.match.bearing_deg, float),
        )
        east, north = scenefam.quiver_arrows(setup.match)
        # An arrow's head has a fixed size on the screen: only the nodes familiar enough for a
        # visible shaft get one, so the trough's shading shows between them.
        shown = np.hypot(east, north) >= QUIVER_SHOWN
        xy, scale = setup.lattice.xy[shown], 0.1
        self.quiver.data = {
            "x0": xy[:, 0],
            "y0": xy[:, 1],
            "x1": xy[:, 0] + scale * east[shown],
            "y1": xy[:, 1] + scale * north[shown],
        }

    # -- exports --------------------------------------------------------------------------
