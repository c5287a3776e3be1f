"""``scenefam gui``: the paper's tracking GUI (its Fig 6) as a web page served by Panel on
127.0.0.1: a control panel, the room map where clicks place and drags move the route's
points, the analyses (familiarity landscape, a node's volcano, the route's trough with quiver
arrows) and the run, streamed step by step with its familiarity monitor and views. Each
browser tab is a session of its own (``sim.gui.session`` holds its state)."""

from __future__ import annotations

from pathlib import Path

from sim.gui.app import GuiApp
from sim.gui.session import survey_names
from sim.gui.widgets import (  # noqa: F401  (the page's constants, for the tests and tools)
    ANALYSES,
    CLICK_MODES,
    QUIVER_SHOWN,
    RUN_COLOURS,
    RUN_COLUMNS,
    TICK_MS,
    _need_panel,
    plan_patches,
)


def find_survey_files(root: Path = Path("runs")) -> list[Path]:
    """Survey files found under ``root`` (the reproduce caches first)."""
    found = sorted(root.glob("*/cache/lab_corridor.h5")) + sorted(root.glob("*.h5"))
    return list(dict.fromkeys(found))


def serve(paths, *, port: int = 5006, address: str = "127.0.0.1", show: bool = False, threaded: bool = False):
    """Serve the page for ``paths`` (survey files) on ``address:port``; returns Panel's server
    (a thread with ``stop()`` when ``threaded``)."""
    pn = _need_panel()
    names = survey_names(paths)
    if not names:
        raise ValueError(
            "no survey file to open: give files (scenefam gui FILE.h5 ...) or make one with "
            "`scenefam reproduce --quick -o runs/reproduce`"
        )
    for name, path in names.items():
        if not Path(path).is_file():
            raise ValueError(f"survey file {path} does not exist")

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
