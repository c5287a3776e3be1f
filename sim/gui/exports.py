"""The GUI's exports: a finished run as JSON, a PNG of the map, and the MP4 made in the
background, each of the run picked in the runs table."""

from __future__ import annotations

import io
import json
import logging
import tempfile
from pathlib import Path

from sim.gui.session import GuiError
from sim.gui.widgets import ARROW_COLOUR

logger = logging.getLogger(__name__)


class _Exports:
    """Downloads of the run picked in the runs table."""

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
                "route": [list(n) for n in run.waypoints],
                "landscape": run.survey,
            }
            (folder / "run.json").write_text(json.dumps(record, indent=2, sort_keys=True) + "\n")
            return folder / "run.json"

        return self._export(write)

    def _export_png(self):
        from sim.plots.maps import run_xy, save_maps

        def write(run, s, folder):
            import numpy as np

            import scenefam

            lat, r = run.setup.lattice, run.result
            layer = self.layer  # the analysis the page shades, as it shades it
            table = None
            if layer is not None:
                bearings = layer["bearings"] if layer["bearings"] is not None else np.zeros(len(lat))
                table = scenefam.RotationMatch(layer["values"], bearings, np.zeros(len(lat), int))
            verdict = "success" if r.success else f"failed ({r.failure_mode})"
            save_maps(
                folder / "map.png",
                [
                    {
                        "lattice": lat,
                        "table": table,
                        "arrows": layer is not None and layer["bearings"] is not None,
                        "arrow_colour": ARROW_COLOUR,
                        "bar_label": layer["title"] if layer is not None else "",
                        "route_xy": lat.xy[run.setup.route.nodes],
                        "runs": [(*run_xy(lat, r), r.success)],
                        "title": f"{run.survey}, {s.resolution}x{s.resolution} {s.model}: {verdict}\n"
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
