"""The GUI page's widgets and layout: the control panel, the map with the room's plan under the
lattice, the monitor and the views, built for ``sim.gui.app.GuiApp``."""

from __future__ import annotations

import concurrent.futures
import logging
from pathlib import Path

import numpy as np

from scenefam.filters import FILTERS
from scenefam.models import MODELS
from sim.gui.session import GuiSession

logger = logging.getLogger(__name__)

TICK_MS = 40  # one agent step per tick while running
ANALYSES = ("none", "familiarity landscape", "volcano of a node", "route trough and quiver")
CLICK_MODES = ("route", "start", "volcano node")
QUIVER_SHOWN = 0.5  # arrows are drawn at nodes at least this familiar (0: the least, 1: the most)
RUN_COLUMNS = {
    "colour": "line",
    "run": "run",
    "settings": "settings",
    "start": "start",
    "success": "reached the end",
    "T": "T",
    "D": "D (m)",
    "end": "end distance (m)",
}
# Each run's line; none is the agent's red, the training path's blue or the arrows' orange.
RUN_COLOURS = ("#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#1b9e77", "#2ca02c", "#7f7f7f")
ARROW_COLOUR = "#ff7f0e"  # quiver arrows, apart from the agent's red path
AGENT_COLOUR = "#d62728"
RUN_WIDTHS = {"colour": 40, "run": 40, "settings": 280, "start": 70, "success": 150, "T": 40, "D": 60, "end": 110}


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


class _Widgets:
    """The page's widgets (``_build``) and their layout (``layout``)."""

    def _build(self, surveys: dict[str, Path]) -> None:
        pn = _need_panel()
        from bokeh.events import Tap
        from bokeh.models import (
            Arrow,
            ColorBar,
            ColumnDataSource,
            DataTable,
            HTMLTemplateFormatter,
            Legend,
            LinearColorMapper,
            PointDrawTool,
            StringFormatter,
            TableColumn,
            TapTool,
            VeeHead,
        )
        from bokeh.plotting import figure

        self.pn = pn
        self.executor = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="scenefam-gui")
        self.session = GuiSession(surveys)
        self.doc = pn.state.curdoc
        pn.state.on_session_destroyed(lambda _: self.executor.shutdown(wait=False, cancel_futures=True))
        self.run, self.timer, self.volcano_node = None, None, None
        self.layer = None  # the analysis the map shades: values, colour-bar title, bearings (or None)
        self._said_about = None  # what the message on the page is about: "settings", "route", "run"
        self._generation = 0  # a job started before the latest Cancel stops at its next block
        self._pending: list[tuple] = []  # (label, quiet) of each job asked for, the one under way first
        self.runs: list[dict] = []  # the tab's finished runs, kept to compare
        self._syncing = False

        w = pn.widgets
        self.survey = w.Select(label="survey file", options=sorted(surveys))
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
        # Long work (views, a model's map of every node) can be stopped: it checks between blocks.
        self.cancel = w.Button(label="Cancel", color="danger", visible=False, css_classes=["btn-cancel"])
        # Earlier runs stay drawn until their box is unticked.
        self.runs_shown = w.CheckBoxGroup(options=[], value=[], inline=True, css_classes=["w-shown"])
        # Disabled until a run has ended: a download before then would save an empty file.
        self.exports = {
            "json": w.FileDownload(callback=self._export_json, filename="run.json", label="run.json", disabled=True),
            "png": w.FileDownload(callback=self._export_png, filename="run_map.png", label="map PNG", disabled=True),
            "mp4": w.FileDownload(callback=self._export_mp4, filename="run.mp4", label="MP4", disabled=True),
        }
        # The MP4 takes seconds to write: it is made in the background, with its progress, then downloaded.
        self.make_mp4 = w.Button(label="make the MP4", disabled=True, css_classes=["btn-make-mp4"])
        # Plain-text panes (escaped, never parsed as HTML or Markdown): messages and statuses
        # carry text a user or a URL gave (a route, a survey file's name).
        self.message = pn.pane.Str(
            "", visible=False, css_classes=["gui-message"], styles=_MESSAGE_STYLE, stylesheets=_PLAIN
        )
        self.status = pn.pane.Str("Place a route: click on the map.", css_classes=["run-status"], stylesheets=_PLAIN)
        self.progress = w.Progress(active=False, visible=False, width=300, max=100)

        self.nodes = ColumnDataSource({"x": [], "y": [], "value": [], "alpha": [], "dot": [], "t": [], "p": []})
        self.plan = ColumnDataSource({"xs": [], "ys": [], "color": [], "line": []})
        self.past_runs = ColumnDataSource({"xs": [], "ys": [], "color": [], "label": []})  # every finished run shown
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
        # The room's plan under the lattice: walls dark, furniture in its colours; a click on it
        # selects nothing, so it never fades.
        patches = fig.patches("xs", "ys", source=self.plan, fill_color="color", line_color="line", line_width=0.5)
        patches.selection_glyph = patches.nonselection_glyph = None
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
        dots = fig.scatter("x", "y", source=self.nodes, size=2, color="#999999", alpha="dot")  # hidden under shading
        for renderer in (self.rects, dots):  # a click picks a node; it never fades the others
            renderer.selection_glyph = renderer.nonselection_glyph = None
        # the map opens fitted to the survey and a metre round it, not to the whole world's plan
        for axis in (fig.x_range, fig.y_range):
            axis.renderers, axis.range_padding, axis.range_padding_units = [self.rects], 1.0, "absolute"
        fig.select_one(TapTool).renderers = [self.rects]
        fig.add_layout(
            Arrow(
                end=VeeHead(size=3, fill_color=ARROW_COLOUR, line_color=ARROW_COLOUR, line_alpha=0.8, fill_alpha=0.8),
                x_start="x0",
                y_start="y0",
                x_end="x1",
                y_end="y1",
                source=self.quiver,
                line_color=ARROW_COLOUR,
                line_width=0.7,
                line_alpha=0.8,
            )
        )
        items = [
            ("earlier runs", [fig.multi_line("xs", "ys", source=self.past_runs, line_width=2, line_color="color")]),
            (
                "training path",
                [fig.line("x", "y", source=self.route_line, line_width=3, color="#1f77b4", name="route")],
            ),
        ]
        points = fig.scatter("x", "y", source=self.waypoint_src, size=10, color="#1f77b4")
        items += [
            ("considered views", [fig.scatter("x", "y", source=self.considered, size=4, color="black")]),
            ("agent path", [fig.line("x", "y", source=self.path, line_width=2, color=AGENT_COLOUR, name="agent")]),
            (
                "start",
                [
                    fig.scatter(
                        "x", "y", source=self.start_src, size=12, marker="triangle", color="#2ca02c", name="start"
                    )
                ],
            ),
        ]
        # Beside the map, not over it: a legend inside would swallow the clicks on its corner.
        fig.add_layout(Legend(items=items, label_text_font_size="8pt"), "below")
        self.colour_bar = ColorBar(color_mapper=self.mapper, title="", width=12, visible=False)
        fig.add_layout(self.colour_bar, "right")
        drag = PointDrawTool(renderers=[points], add=False)
        fig.add_tools(drag)
        fig.on_event(Tap, self._later(self._tap, about="route"))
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
        # The line column is a swatch of the run's colour (values are the page's own hex colours).
        swatch = HTMLTemplateFormatter(template='<span style="color:<%= value %>; font-size: 16px">&#9632;</span>')
        columns = [
            TableColumn(
                field=k, title=title, width=RUN_WIDTHS[k], formatter=swatch if k == "colour" else StringFormatter()
            )
            for k, title in RUN_COLUMNS.items()
        ]
        self.runs_table = DataTable(
            source=self.runs_src,
            columns=columns,
            width=800,
            height=150,
            index_position=None,
            name="runs",
            autosize_mode="none",
        )

        for key, handler in (
            ("run", self._on_run),
            ("pause", self._on_pause),
            ("step", self._on_step),
            ("reset", self._on_reset),
            ("clear", self._on_clear),
        ):
            self.buttons[key].on_click(self._later(handler, about="run" if key in ("run", "step") else None))
        self.survey.param.watch(self._later(lambda e: self._open(e.new)), "value")
        self.level.param.watch(self._later(lambda e: self._open_level(e.new)), "value")
        self.route_text.param.watch(self._later(lambda e: self._typed_route(e.new), about="route"), "value")
        self.analysis.param.watch(self._later(lambda e: self._refresh_analysis()), "value")
        self.speed.param.watch(self._later(lambda e: self._restart_ticking()), "value")
        self.make_mp4.on_click(self._later(lambda e: self._make_mp4()))
        self.cancel.on_click(lambda e: self._cancel_work())  # at once, not queued behind the work it stops
        self.runs_shown.param.watch(self._later(lambda e: self._draw_runs()), "value")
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
            widget.param.watch(self._later(lambda e: self._settings_changed(), about="settings"), "value")

        args = pn.state.session_args or {}
        asked = args.get("survey") or args.get("landscape")  # ?landscape=, its name until 0.1
        first = asked[0].decode("utf-8", "replace") if asked else (sorted(surveys)[0] if surveys else None)
        if not self._guard(self._open, first) and surveys and first != sorted(surveys)[0]:
            # A bad ?survey= says why and shows the first one, so the menu can leave it.
            said = self.message.object
            self._guard(self._open, sorted(surveys)[0])
            self._say(f"{said}; showing {sorted(surveys)[0]}")

    def _open_level(self, text) -> None:
        if self._syncing or not text or self.session.name is None or float(text) == self.session.height:
            return
        self._open(self.session.name, float(text))

    # -- layout ---------------------------------------------------------------------------
    def layout(self):
        pn = self.pn
        controls = pn.Column(
            "## scenefam",
            self.survey,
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
            pn.Row(self.progress, self.cancel),
            self.message,
            pn.pane.Markdown("runs of this tab (a ticked run is drawn on the map)"),
            self.runs_shown,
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
