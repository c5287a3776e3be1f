"""``scenefam gui``: the paper's tracking GUI (its Fig 6) as a web page served by Panel on
127.0.0.1: a control panel, the room map where clicks place and drags move the route's
points, the analyses (familiarity landscape, a node's volcano, the route's trough with quiver
arrows) and the run, streamed step by step with its familiarity monitor and views. Each
browser tab is a session of its own (``sim.gui_session`` holds its state)."""

from __future__ import annotations

import concurrent.futures
import io
import json
import logging
import tempfile
from pathlib import Path

import numpy as np

from scenefam.filters import FILTERS
from scenefam.models import MODELS
from sim.gui_session import GuiError, GuiSession, GuiSettings, landscape_names, parse_route_text

logger = logging.getLogger(__name__)
TICK_MS = 40  # one agent step per tick while running
ANALYSES = ("none", "familiarity landscape", "volcano of a node", "route trough and quiver")
CLICK_MODES = ("route", "start", "volcano node")
QUIVER_SHOWN = 0.5  # arrows are drawn at nodes at least this familiar (0: the least, 1: the most)
RUN_COLUMNS = {
    "run": "run",
    "settings": "settings",
    "start": "start",
    "success": "reached the end",
    "T": "T",
    "D": "D (m)",
    "end": "end distance (m)",
}
RUN_COLOURS = ("#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#ff7f0e", "#2ca02c", "#7f7f7f")


def plan_patches(world) -> dict:
    """The room's plan (``worlds.plan.plan_footprints``) as Bokeh patches: walls dark, every
    other part in its colour lightened, so the lattice's shading stays legible; none without a world."""
    if world is None:
        return {"xs": [], "ys": [], "color": [], "line": []}
    from worlds.model import world_parts
    from worlds.plan import plan_footprints

    footprints = plan_footprints(world, world_parts(world))
    return {
        "xs": [list(c[:, 0]) for c, _, _ in footprints],
        "ys": [list(c[:, 1]) for c, _, _ in footprints],
        "color": [
            "#%02x%02x%02x" % tuple(round(255 * (v if wall else 0.45 + 0.55 * v)) for v in rgb)
            for _, rgb, wall in footprints
        ],
        "line": ["#555555"] * len(footprints),
    }


def _need_panel():
    try:
        import panel as pn
    except ImportError:
        raise ImportError("scenefam gui needs the 'gui' extra: pip install 'scenefam[gui]'") from None
    return pn


_PLAIN = ["pre { white-space: pre-wrap; font-family: inherit; margin: 0; }"]  # wrapped, in the page's font
_MESSAGE_STYLE = {
    "color": "#842029",
    "background": "#f8d7da",
    "border": "1px solid #f5c2c7",
    "border-radius": "4px",
    "padding": "8px 12px",
}


def _png(view: np.ndarray, levels: int, size: int = 160) -> bytes:
    import cv2

    img = np.asarray(view, np.float64) * (255.0 / max(1, levels - 1))
    img = cv2.resize(img.astype(np.uint8), (size, size), interpolation=cv2.INTER_NEAREST)
    ok, data = cv2.imencode(".png", img)
    return data.tobytes()


class GuiApp:
    """One tab's page. Heavy work runs in order on the tab's own worker thread; its results
    come back to the page on the document's next tick, so the page stays responsive."""

    def __init__(self, landscapes: dict[str, Path]):
        pn = _need_panel()
        from bokeh.events import Tap
        from bokeh.models import (
            Arrow,
            ColorBar,
            ColumnDataSource,
            DataTable,
            Legend,
            LinearColorMapper,
            PointDrawTool,
            TableColumn,
            VeeHead,
        )
        from bokeh.plotting import figure

        self.pn = pn
        self.executor = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="scenefam-gui")
        self.session = GuiSession(landscapes)
        self.doc = pn.state.curdoc
        pn.state.on_session_destroyed(lambda _: self.executor.shutdown(wait=False, cancel_futures=True))
        self.run, self.timer, self.busy, self.volcano_node = None, None, 0, None
        self.runs: list[dict] = []  # the tab's finished runs, kept to compare
        self._syncing = False

        w = pn.widgets
        self.landscape = w.Select(label="landscape", options=sorted(landscapes))
        # No bounds on the inputs: a value out of range gets the page's message saying what is allowed.
        self.resolution = w.IntInput(label="sensor N (N x N)", value=20, css_classes=["w-resolution"])
        self.levels = w.IntInput(label="gray levels L", value=10, css_classes=["w-levels"])
        self.geometry = w.Select(label="geometry", options=["polar", "cylindrical"], value="polar")
        self.interval = w.IntInput(label="rotation interval (degrees)", value=2, css_classes=["w-interval"])
        self.divisor = w.FloatInput(label="threshold divisor", value=4.0, step=0.5, css_classes=["w-divisor"])
        self.views = w.RadioButtonGroup(label="considered views", options=["3", "5"], value="5")
        self.heading_policy = w.Select(label="heading after a step", options=["best_bearing", "step_direction"])
        self.edge_policy = w.Select(label="when boxed in", options=["stop", "turn_back", "wider_views"])
        self.reference = w.Select(label="threshold reference", options=["mean_sad", "map_mean"])
        self.model = w.Select(label="familiarity model", options=list(MODELS))
        self.filter = w.Select(label="filter before equalisation", options=list(FILTERS), value="none")
        # a survey at several camera heights is shown one level at a time
        self.level = w.Select(label="camera height (m)", options=[], visible=False, css_classes=["w-level"])
        self.click_mode = w.RadioButtonGroup(label="a click places", options=list(CLICK_MODES), value="route")
        self.route_text = w.TextInput(
            label="route (transect,point; ...)", placeholder="5,10; 20,10; 30,30", css_classes=["w-route"]
        )
        self.analysis = w.Select(label="analysis", options=list(ANALYSES), value="none")
        self.speed = w.IntSlider(label="steps per second", start=1, end=50, value=1000 // TICK_MS)
        self.run_pick = w.Select(label="run to export", options=[], css_classes=["w-run-pick"])
        buttons = [
            ("run", "Run", "primary"),
            ("pause", "Pause", "default"),
            ("step", "Step", "default"),
            ("reset", "Reset", "default"),
            ("clear", "Clear route", "warning"),
        ]
        self.buttons = {k: w.Button(label=label, color=kind, css_classes=[f"btn-{k}"]) for k, label, kind in buttons}
        # Disabled until a run has ended: a download before then would save an empty file.
        self.exports = {
            "json": w.FileDownload(callback=self._export_json, filename="run.json", label="run.json", disabled=True),
            "png": w.FileDownload(callback=self._export_png, filename="run_map.png", label="map PNG", disabled=True),
            "mp4": w.FileDownload(callback=self._export_mp4, filename="run.mp4", label="MP4", disabled=True),
        }
        # The MP4 takes seconds to write: it is made in the background, with its progress, then downloaded.
        self.make_mp4 = w.Button(label="make the MP4", disabled=True, css_classes=["btn-make-mp4"])
        # Plain-text panes (escaped, never parsed as HTML or Markdown): messages and statuses
        # carry text a user or a URL gave (a route, a landscape's name).
        self.message = pn.pane.Str(
            "", visible=False, css_classes=["gui-message"], styles=_MESSAGE_STYLE, stylesheets=_PLAIN
        )
        self.status = pn.pane.Str("Place a route: click on the map.", css_classes=["run-status"], stylesheets=_PLAIN)
        self.progress = w.Progress(active=False, visible=False, width=300, max=100)

        self.nodes = ColumnDataSource({"x": [], "y": [], "value": [], "alpha": [], "t": [], "p": []})
        self.plan = ColumnDataSource({"xs": [], "ys": [], "color": [], "line": []})
        self.past_runs = ColumnDataSource({"xs": [], "ys": [], "color": [], "label": []})
        self.runs_src = ColumnDataSource({k: [] for k in RUN_COLUMNS})
        self.quiver = ColumnDataSource({"x0": [], "y0": [], "x1": [], "y1": []})
        self.route_line = ColumnDataSource({"x": [], "y": []})
        self.waypoint_src = ColumnDataSource({"x": [], "y": []})
        self.start_src = ColumnDataSource({"x": [], "y": []})
        self.considered = ColumnDataSource({"x": [], "y": []})
        self.path = ColumnDataSource({"x": [], "y": []})
        self.mapper = LinearColorMapper(palette="Greys256", low=0, high=1)  # dark = familiar, as in the paper
        fig = figure(
            name="map",
            width=640,
            height=560,
            match_aspect=True,
            tools="tap,pan,wheel_zoom,reset",
            toolbar_location="above",
            x_axis_label="x east (m)",
            y_axis_label="y north (m)",
        )
        # The room's plan under the lattice: walls dark, furniture in its colours.
        fig.patches("xs", "ys", source=self.plan, fill_color="color", line_color="line", line_width=0.5)
        self.rects = fig.rect(
            "x",
            "y",
            width=0.127,
            height=0.127,
            source=self.nodes,
            line_color=None,
            fill_color={"field": "value", "transform": self.mapper},
            fill_alpha="alpha",
        )
        dots = fig.scatter("x", "y", source=self.nodes, size=2, color="#999999")
        for renderer in (self.rects, dots):  # a click picks a node; it never fades the others
            renderer.selection_glyph = renderer.nonselection_glyph = None
        fig.add_layout(
            Arrow(
                end=VeeHead(size=3, fill_color="#d62728", line_color="#d62728", line_alpha=0.7, fill_alpha=0.7),
                x_start="x0",
                y_start="y0",
                x_end="x1",
                y_end="y1",
                source=self.quiver,
                line_color="#d62728",
                line_width=0.7,
                line_alpha=0.7,
            )
        )
        items = [
            ("earlier runs", [fig.multi_line("xs", "ys", source=self.past_runs, line_width=2, line_color="color")]),
            ("training path", [fig.line("x", "y", source=self.route_line, line_width=3, color="#1f77b4")]),
        ]
        points = fig.scatter("x", "y", source=self.waypoint_src, size=10, color="#1f77b4")
        items += [
            ("considered views", [fig.scatter("x", "y", source=self.considered, size=4, color="black")]),
            ("agent path", [fig.line("x", "y", source=self.path, line_width=2, color="#d62728")]),
            ("start", [fig.scatter("x", "y", source=self.start_src, size=12, marker="triangle", color="#2ca02c")]),
        ]
        # Beside the map, not over it: a legend inside would swallow the clicks on its corner.
        fig.add_layout(Legend(items=items, label_text_font_size="8pt"), "below")
        self.colour_bar = ColorBar(color_mapper=self.mapper, title="", width=12, visible=False)
        fig.add_layout(self.colour_bar, "right")
        drag = PointDrawTool(renderers=[points], add=False)
        fig.add_tools(drag)
        fig.on_event(Tap, self._tap)
        self.waypoint_src.on_change("data", self._dragged)
        self.map = fig

        self.monitor_src = ColumnDataSource({"x": [], "y": []})
        monitor = figure(
            name="monitor",
            width=420,
            height=200,
            title="familiarity monitor",
            x_axis_label="training view",
            y_axis_label="SAD",
            tools="",
        )
        monitor.line("x", "y", source=self.monitor_src, color="black", legend_label="SAD to each training view")
        self.threshold_src = ColumnDataSource({"x": [], "y": []})
        monitor.line("x", "y", source=self.threshold_src, color="#d62728", line_dash="dashed", legend_label="threshold")
        monitor.legend.label_text_font_size, monitor.legend.location = "7pt", "top_right"
        self.monitor = monitor
        self.current_view = pn.pane.PNG(None, width=160, height=160)
        self.best_view = pn.pane.PNG(None, width=160, height=160)
        self.current_label = pn.pane.Str("", css_classes=["current-label"], stylesheets=_PLAIN)
        self.best_label = pn.pane.Str("", css_classes=["best-label"], stylesheets=_PLAIN)
        columns = [TableColumn(field=k, title=title) for k, title in RUN_COLUMNS.items()]
        self.runs_table = DataTable(
            source=self.runs_src, columns=columns, width=640, height=150, index_position=None, name="runs"
        )

        for key, handler in (
            ("run", self._on_run),
            ("pause", self._on_pause),
            ("step", self._on_step),
            ("reset", self._on_reset),
            ("clear", self._on_clear),
        ):
            self.buttons[key].on_click(self._later(handler))
        self.landscape.param.watch(self._later(lambda e: self._open(e.new)), "value")
        self.level.param.watch(self._later(lambda e: self._open_level(e.new)), "value")
        self.route_text.param.watch(self._later(lambda e: self._typed_route(e.new)), "value")
        self.analysis.param.watch(self._later(lambda e: self._refresh_analysis()), "value")
        self.speed.param.watch(self._later(lambda e: self._restart_ticking()), "value")
        self.make_mp4.on_click(self._later(lambda e: self._make_mp4()))
        self.run_pick.param.watch(self._later(lambda e: self._picked()), "value")
        for widget in (
            self.resolution,
            self.levels,
            self.geometry,
            self.interval,
            self.divisor,
            self.reference,
            self.model,
            self.filter,
        ):
            widget.param.watch(self._later(lambda e: self._settings_changed()), "value")

        asked = pn.state.session_args.get("landscape") if pn.state.session_args else None
        first = asked[0].decode("utf-8", "replace") if asked else (sorted(landscapes)[0] if landscapes else None)
        if not self._guard(self._open, first) and landscapes and first != sorted(landscapes)[0]:
            # A bad ?landscape= says why and shows the first one, so the menu can leave it.
            said = self.message.object
            self._guard(self._open, sorted(landscapes)[0])
            self._say(f"{said}; showing {sorted(landscapes)[0]}")

    def _open_level(self, text) -> None:
        if self._syncing or not text or self.session.name is None or float(text) == self.session.height:
            return
        self._open(self.session.name, float(text))

    # -- layout ---------------------------------------------------------------------------
    def layout(self):
        pn = self.pn
        controls = pn.Column(
            "## scenefam",
            self.landscape,
            self.level,
            self.resolution,
            self.levels,
            self.geometry,
            self.interval,
            self.divisor,
            pn.pane.Markdown("considered views"),
            self.views,
            self.heading_policy,
            self.edge_policy,
            self.reference,
            self.model,
            self.filter,
            pn.pane.Markdown("a click on the map places"),
            self.click_mode,
            self.route_text,
            pn.Row(self.buttons["run"], self.buttons["pause"], self.buttons["step"]),
            pn.Row(self.buttons["reset"], self.buttons["clear"]),
            self.analysis,
            self.speed,
            pn.pane.Markdown("export a run"),
            self.run_pick,
            pn.Row(self.exports["json"], self.exports["png"]),
            pn.Row(self.make_mp4, self.exports["mp4"]),
            width=330,
        )
        # The map comes first and its place never moves: what appears and goes (the progress
        # bar, a message) lies below it.
        centre = pn.Column(
            self.monitor,
            pn.pane.Bokeh(self.map),
            self.status,
            self.progress,
            self.message,
            pn.pane.Markdown("runs of this tab"),
            pn.pane.Bokeh(self.runs_table),
        )
        views = pn.Column(
            "### current view",
            self.current_view,
            self.current_label,
            "### best-matching training view",
            self.best_view,
            self.best_label,
        )
        return pn.Row(controls, centre, views)

    # -- input ----------------------------------------------------------------------------
    def _later(self, handler):
        """``handler(event)`` on the document's next tick: Panel runs widget callbacks outside
        the Bokeh document's lock, and the map's sources may only change under it."""

        def deferred(event):
            self.doc.add_next_tick_callback(lambda: self._guard(handler, event))

        return deferred

    def _guard(self, fn, *args):
        """Run ``fn``; a GuiError (or a bad value) becomes the page's message, never a traceback."""
        try:
            fn(*args)
        except (GuiError, ValueError) as exc:
            self._say(str(exc))
            return False
        return True

    def _say(self, text: str | None) -> None:
        self.message.object, self.message.visible = (text or ""), bool(text)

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
        self.session.open(name, height=height)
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
            "t": lat.transects,
            "p": lat.points,
        }
        self.plan.data = plan_patches(self.session.world)
        self.run = None
        self.runs = []
        self._show_runs()
        self._draw_route()
        self._clear_run_display()
        self._say(None)
        self.status.object = f"{name}: {len(lat)} nodes. Place a route: click on the map."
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
            self.session.add_waypoint(event.x, event.y)
            self._route_changed()
        elif mode == "start":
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
        self.session.waypoints = [self.session.snap(x, y) for x, y in zip(new["x"], new["y"])]
        self._route_changed()

    def _typed_route(self, text: str) -> None:
        nodes = parse_route_text(text)
        if not nodes or nodes == self.session.waypoints:  # empty, or the page's own echo of a click
            return
        self.session.set_waypoints(nodes)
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
        self.settings()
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
        if not quiet:
            self.status.object = f"working: {label} ..."

        def fraction(done: int, total: int, what: str) -> None:  # from the worker: the page updates on its tick
            value = int(100 * done / max(1, total))
            text = None if quiet else f"working: {what}, {done} of {total}"
            self.doc.add_next_tick_callback(lambda: self._progress(value, text))

        def done(future):
            def back():
                self.busy -= 1
                if not self.busy:
                    self.progress.visible, self.progress.active = False, False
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
                    self.status.object = f"done: {label}"

            self.doc.add_next_tick_callback(back)

        self.executor.submit(work, fraction).add_done_callback(done)

    def _progress(self, value: int, text: str | None) -> None:
        if self.busy:
            self.progress.active, self.progress.value = False, value
            if text is not None:
                self.status.object = text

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
        self.runs.append(
            {
                "run": self.run,
                "settings": s,
                "xy": xy,
                "row": {
                    "run": str(len(self.runs) + 1),
                    "settings": f"{s.resolution}px {s.model} {s.filter} {s.interval}deg /{s.divisor:g} {s.views}v",
                    "start": "t{} p{}".format(*self.run.start),
                    "success": "yes" if r.success else f"no ({r.failure_mode})",
                    "T": str(r.T),
                    "D": f"{r.D:.2f}",
                    "end": f"{r.end_distance:.2f}",
                },
            }
        )
        self._show_runs()

    def _show_runs(self) -> None:
        """The runs table, each earlier run's path in its own colour, and the export menu."""
        rows = [r["row"] for r in self.runs]
        self.runs_src.data = {k: [row[k] for row in rows] for k in RUN_COLUMNS}
        colours = [RUN_COLOURS[k % len(RUN_COLOURS)] for k in range(len(self.runs))]
        self.past_runs.data = {
            "xs": [list(r["xy"][:, 0]) for r in self.runs[:-1]],
            "ys": [list(r["xy"][:, 1]) for r in self.runs[:-1]],
            "color": colours[:-1],
            "label": [r["row"]["run"] for r in self.runs[:-1]],
        }
        options = [f"run {r['row']['run']}" for r in self.runs]
        self.run_pick.options = options
        self.run_pick.value = options[-1] if options else None
        self._picked()

    def _picked(self) -> None:
        """The export buttons for the run the menu names: the MP4 once it has been made."""
        chosen = self._chosen()
        self.exports["json"].disabled = self.exports["png"].disabled = chosen is None
        self.make_mp4.disabled = chosen is None or "mp4" in chosen
        self.exports["mp4"].disabled = chosen is None or "mp4" not in chosen

    def _chosen(self) -> dict | None:
        picked = str(self.run_pick.value or "")
        return next((r for r in self.runs if f"run {r['row']['run']}" == picked), None)

    def _make_mp4(self) -> None:
        from sim.plots.video import write_run_video

        chosen = self._chosen()
        if chosen is None:
            raise GuiError("run the agent to its end first")
        run, s = chosen["run"], chosen["settings"]
        trough = self.analysis.value == "route trough and quiver"  # the video shades the map as the page does
        self.make_mp4.disabled = True

        def work(progress):
            lat = run.setup.lattice
            with tempfile.TemporaryDirectory() as tmp:
                target = Path(tmp) / "run.mp4"
                write_run_video(
                    target,
                    lattice=lat,
                    views=run.setup.views,
                    memory=run.setup.memory,
                    route_xy=lat.xy[run.setup.route.nodes],
                    table=run.setup.match if trough else None,
                    result=run.result,
                    geometry=s.geometry,
                    threshold=run.setup.threshold,
                    max_frames=300,
                    progress=lambda done, total: progress(done, total, "MP4 frames"),
                )
                return target.read_bytes()

        def made(data: bytes) -> None:
            chosen["mp4"] = data
            self._picked()

        self._background(f"the MP4 of run {chosen['row']['run']}", work, made)

    def _clear_run_display(self) -> None:
        for src in (self.considered, self.path, self.monitor_src, self.threshold_src):
            src.data = {"x": [], "y": []}
        self.current_view.object = self.best_view.object = None
        self.current_label.object = self.best_label.object = ""

    # -- analyses -------------------------------------------------------------------------
    def _refresh_analysis(self) -> None:
        choice = self.analysis.value
        self.quiver.data = {"x0": [], "y0": [], "x1": [], "y1": []}
        if choice == "none" or self.session.lattice is None:
            if self.session.lattice is not None:  # the plan shows through
                n = len(self.session.lattice)
                self.nodes.data = {**self.nodes.data, "value": np.ones(n), "alpha": np.zeros(n)}
                self.colour_bar.visible = False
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

    def _colour(self, values, *, title: str) -> None:
        """Shade the nodes by ``values`` (SAD: low, familiar, is dark) with the colour bar's ``title``."""
        values = np.asarray(values, float)
        self.nodes.data = {**self.nodes.data, "value": values, "alpha": np.full(len(values), 0.85)}
        lo, hi = float(values.min()), float(values.max())
        self.mapper.low, self.mapper.high = lo, (hi if hi > lo else lo + 1)
        self.colour_bar.title, self.colour_bar.visible = title, True

    def _trough(self, setup) -> None:
        import scenefam

        self._colour(setup.match.familiarity, title="least SAD over memory and turns (dark: familiar)")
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
    def _ended_run(self):
        """The run the export menu names (the latest by default)."""
        if not self.runs:
            raise GuiError("run the agent to its end first")
        return self._chosen() or self.runs[-1]

    def _export(self, write):
        """The bytes ``write(run, folder)`` leaves in the file it returns, for a run that has
        ended; otherwise the page says why and the download is empty."""
        try:
            chosen = self._ended_run()
        except GuiError as exc:
            self._say(str(exc))
            return io.BytesIO(b"")
        with tempfile.TemporaryDirectory() as tmp:
            return io.BytesIO(write(chosen["run"], chosen["settings"], Path(tmp)).read_bytes())

    def _export_json(self):
        def write(run, s, folder):
            record = {
                **run.record(),
                "threshold_sad": run.setup.threshold,
                "sensor": s.sensor().to_dict(),
                "interval_deg": s.interval,
                "divisor": s.divisor,
                "threshold_reference": s.reference,
                "heading_policy": s.heading_policy,
                "edge_policy": s.edge_policy,
                "views": s.views,
                "tracker": s.tracker().to_dict(),
                "route": [list(n) for n in self.session.waypoints],
                "landscape": self.session.name,
            }
            (folder / "run.json").write_text(json.dumps(record, indent=2, sort_keys=True) + "\n")
            return folder / "run.json"

        return self._export(write)

    def _export_png(self):
        from sim.plots.maps import run_xy, save_maps

        def write(run, s, folder):
            lat, r = run.setup.lattice, run.result
            trough = self.analysis.value == "route trough and quiver"
            verdict = "success" if r.success else f"failed ({r.failure_mode})"
            save_maps(
                folder / "map.png",
                [
                    {
                        "lattice": lat,
                        "table": run.setup.match if trough else None,
                        "arrows": trough,
                        "route_xy": lat.xy[run.setup.route.nodes],
                        "runs": [(*run_xy(lat, r), r.success)],
                        "title": f"{self.session.name}, {s.resolution}x{s.resolution} {s.model}: {verdict}\n"
                        f"T = {r.T}, D = {r.D:.2f} m, {len(r.steps)} steps, {r.end_distance:.2f} m from the end",
                    }
                ],
                ncols=1,
                size=7,
            )
            return folder / "map.png"

        return self._export(write)

    def _export_mp4(self):
        chosen = self._chosen()
        if chosen is None or "mp4" not in chosen:
            self._say("make the MP4 first (the button beside the download)")
            return io.BytesIO(b"")
        return io.BytesIO(chosen["mp4"])


def find_landscapes(root: Path = Path("runs")) -> list[Path]:
    """Survey landscapes found under ``root`` (the reproduce caches first)."""
    found = sorted(root.glob("*/cache/lab_corridor.h5")) + sorted(root.glob("*.h5"))
    return list(dict.fromkeys(found))


def serve(paths, *, port: int = 5006, address: str = "127.0.0.1", show: bool = False, threaded: bool = False):
    """Serve the page for ``paths`` (landscape files) on ``address:port``; returns Panel's server
    (a thread with ``stop()`` when ``threaded``)."""
    pn = _need_panel()
    names = landscape_names(paths)
    if not names:
        raise ValueError(
            "no landscape to open: give files (scenefam gui FILE.h5 ...) or make one with "
            "`scenefam reproduce --quick -o runs/reproduce`"
        )
    for name, path in names.items():
        if not Path(path).is_file():
            raise ValueError(f"landscape {path} does not exist")

    def page():
        return GuiApp(names).layout()

    origins = [f"{address}:{port}"] + ([f"localhost:{port}"] if address == "127.0.0.1" else [])
    return pn.serve(
        page,
        port=port,
        address=address,
        websocket_origin=origins,
        show=show,
        threaded=threaded,
        title="scenefam",
        verbose=False,
    )
