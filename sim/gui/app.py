"""One browser tab's GUI: the survey file opened, the route placed and the analyses; its heavy work
(``sim.gui.work``), its runs (``sim.gui.runs``) and exports (``sim.gui.exports``) are mixed in,
and ``sim.gui.session`` holds its state."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.gui.exports import _Exports
from sim.gui.runs import _Runs
from sim.gui.session import GuiError, GuiSettings, parse_route_text
from sim.gui.widgets import QUIVER_SHOWN, _Widgets, plan_patches
from sim.gui.work import _Work


class GuiApp(_Widgets, _Work, _Runs, _Exports):
    """One tab's page. Heavy work runs in order on the tab's own worker thread; its results
    come back to the page on the document's next tick, so the page stays responsive."""

    def __init__(self, surveys: dict[str, Path]):
        self._build(surveys)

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

    def _show_route_text(self) -> None:
        """The route field as the session's route; its echo back to ``_typed_route`` is the
        same route, so it changes nothing."""
        self.route_text.value = "; ".join(f"{t},{p}" for t, p in self.session.waypoints)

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
        self._show_route_text()
        self.layer = None
        if self.survey.value != name:
            self.survey.value = name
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
        try:  # the views of the opened survey file, made ready while the user places a route
            settings = self.settings()
        except GuiError:
            return
        self._background(
            "the survey's views", lambda progress: self.session.views(settings, progress=progress), None, quiet=True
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
        nodes = parse_route_text(text)
        if nodes == self.session.waypoints:  # the page's own echo of a click
            return
        try:
            self._no_run_under_way()
        except GuiError:
            self._show_route_text()  # the field shows the route the run follows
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
            self._show_route_text()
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
