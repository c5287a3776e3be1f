"""``scenefam gui`` in a real headless browser (Debian's chromium driven by Playwright): a
route placed by clicks gives the run ``scenefam track`` gives, bad input gets a message on
the page, and two tabs are two sessions. Screenshots go to each test's folder."""

import json
import shutil
import socket
import time
from pathlib import Path

import numpy as np
import pytest

import worlds
from sim.cli import main
from sim.io.landscape_file import write_landscape
from sim.render.survey import survey_nodes
from sim.synthetic import BoxRoom
from worlds.spec import Region, Survey

pytestmark = [pytest.mark.render, pytest.mark.slow]

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ROUTE = [(3, 4), (12, 10), (8, 20)]


@pytest.fixture(scope="module")
def landscape(tmp_path_factory):
    lab = worlds.load_world("lab")
    world = lab.replace(
        survey=Survey(origin=lab.survey.origin, pitch=lab.survey.pitch, regions=(Region("part", (1, 16), (1, 24)),))
    )
    nodes = survey_nodes(world)
    room = BoxRoom(width=7.3, depth=6.9, seed=3)
    panoramas = np.stack([room.panorama(x, y) for x, y in zip(nodes["x"], nodes["y"])])
    path = tmp_path_factory.mktemp("gui") / "room.h5"
    write_landscape(
        path,
        panoramas,
        nodes,
        kind="survey",
        metadata={"lattice": {"pitch": 0.127, "origin": list(world.survey.origin)}},
    )
    return path


@pytest.fixture(scope="module")
def server(landscape):
    from sim.gui import serve

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    thread = serve([landscape], port=port, threaded=True)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                break
        time.sleep(0.2)
    yield f"http://127.0.0.1:{port}/"
    thread.stop()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    if CHROMIUM is None:
        pytest.fail("Debian's chromium is missing: scripts/setup.sh dev installs it")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield b
        b.close()


def _page(browser, url):
    page = browser.new_page(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    page.goto(url)
    page.wait_for_function(
        "() => window.Bokeh && Bokeh.index && Bokeh.index.query_one(v => v.model.name == 'map')", timeout=60000
    )
    page.wait_for_selector(".run-status", timeout=30000)
    return page


def _click_node(page, xy):
    """Click the map where the node at ``xy`` (metres) is drawn."""
    box = page.evaluate(
        """([x, y]) => { const v = Bokeh.index.query_one(v => v.model.name == 'map');
        const r = v.el.getBoundingClientRect();
        return [r.left + v.frame.x_scale.compute(x), r.top + v.frame.y_scale.compute(y)]; }""",
        list(xy),
    )
    page.mouse.click(*box)


_TEXT = (
    "e => [...(e.shadowRoot || e).children].filter(c => !['STYLE', 'LINK'].includes(c.tagName))"
    ".map(c => c.innerText).join(' ')"
)  # Panel draws each pane in a shadow root


def _status(page) -> str:
    return page.locator(".run-status").evaluate(_TEXT)


def _message(page) -> str:
    loc = page.locator(".gui-message")
    return loc.evaluate(_TEXT) if loc.count() and loc.is_visible() else ""


def _set(page, css, value):
    field = page.locator(f"{css} input")
    field.fill(str(value))
    field.press("Enter")


def _wait(page, predicate, what, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}; status {_status(page)!r}, message {_message(page)!r}")


def test_route_placed_by_clicks_runs_as_scenefam_track(server, browser, landscape, tmp_path):
    from sim.io.landscape_file import open_landscape

    with open_landscape(landscape) as land:
        lattice = land.lattice()
    page = _page(browser, server)
    _set(page, ".w-resolution", 20)
    _set(page, ".w-interval", 2)
    for node in ROUTE:
        _click_node(page, lattice.xy[lattice.index(*node)])
        time.sleep(0.3)
    _wait(page, lambda: "route: 3 points" in _status(page), "the route's three points")
    page.screenshot(path=str(tmp_path / "route.png"))
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "the run to end", timeout=120)
    page.screenshot(path=str(tmp_path / "finished.png"))
    with page.expect_download() as download:
        page.get_by_text("run.json").click()
    shown = json.loads(Path(download.value.path()).read_text())
    out = tmp_path / "cli"
    assert (
        main(
            [
                "track",
                str(landscape),
                "--route",
                ";".join(f"{t},{p}" for t, p in ROUTE),
                "--start",
                f"{ROUTE[0][0]},{ROUTE[0][1]}",
                "--resolution",
                "20",
                "--interval",
                "2",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    cli = json.loads((out / "track.json").read_text())
    assert shown["route"] == [list(n) for n in ROUTE]
    for key in ("success", "T", "D", "steps", "path", "end_distance_m", "failure_mode"):
        assert shown[key] == cli[key], key
    assert f"T = {cli['T']}" in _status(page)
    for label, magic in (("map PNG", b"\x89PNG"), ("MP4", b"ftyp")):
        with page.expect_download() as download:
            page.get_by_text(label).click()
        assert magic in Path(download.value.path()).read_bytes()[:16], label
    page.close()


def test_bad_input_gets_a_message_never_a_traceback(server, browser, tmp_path):
    for bad in ("../etc/passwd", "/etc/passwd", "nothere.h5"):
        page = _page(browser, f"{server}?landscape={bad}")
        _wait(page, lambda: "unknown landscape" in _message(page), f"the refusal of {bad}")
        assert repr(bad) in _message(page) and "room.h5" in _message(page)
        page.close()
    page = _page(browser, server)
    page.locator(".btn-run button").click()
    _wait(page, lambda: "at least two points" in _message(page), "the refusal of an empty route")
    _set(page, ".w-route", "3,4; 99,99")
    _wait(page, lambda: "not on this lattice" in _message(page), "the refusal of a node off the lattice")
    _set(page, ".w-route", "3,4; x")
    _wait(page, lambda: "'x' is not 'transect,point'" in _message(page), "the refusal of a malformed point")
    _set(page, ".w-route", "3,4; 12,10")
    _set(page, ".w-resolution", 1)
    _wait(page, lambda: "sensor N = 1 must be from 2" in _message(page), "the refusal of N = 1")
    _set(page, ".w-resolution", 20)
    _set(page, ".w-divisor", 1)
    _wait(
        page, lambda: "threshold divisor: divisor=1.0 must be at least 2" in _message(page), "the refusal of divisor 1"
    )
    page.screenshot(path=str(tmp_path / "refused.png"))
    assert "Traceback" not in page.content()
    page.close()


def test_text_from_a_url_or_a_field_is_shown_as_text_never_run(server, browser):
    from urllib.parse import quote

    attack = '<img src=x onerror="window.__x=1">'
    page = _page(browser, f"{server}?landscape={quote(attack)}")
    _wait(page, lambda: "unknown landscape" in _message(page), "the refusal of a tag as a landscape")
    assert attack in _message(page)  # the tag, as text
    assert page.evaluate("() => window.__x") is None
    page.close()
    page = _page(browser, server)
    _set(page, ".w-route", f"3,4; {attack}")
    _wait(page, lambda: "is not 'transect,point'" in _message(page), "the refusal of a tag in the route")
    assert attack in _message(page)
    _set(page, ".w-route", "<b>bold</b>")
    _wait(page, lambda: "<b>bold</b>" in _message(page), "the route's text shown as typed")
    assert page.evaluate("() => window.__x") is None
    assert page.locator(".gui-message").evaluate("e => (e.shadowRoot || e).querySelectorAll('img, b').length") == 0
    page.close()


def test_two_tabs_are_two_sessions(server, browser, landscape):
    from sim.io.landscape_file import open_landscape

    with open_landscape(landscape) as land:
        lattice = land.lattice()
    first, second = _page(browser, server), _page(browser, server)
    for node in ((3, 4), (12, 10)):
        _click_node(first, lattice.xy[lattice.index(*node)])
        time.sleep(0.3)
    _wait(first, lambda: "route: 2 points" in _status(first), "the first tab's route")
    assert _status(second).startswith("room.h5: 384 nodes")  # no route of its own yet
    second.locator(".btn-run button").click()  # a shared session would run the first tab's route
    _wait(second, lambda: "at least two points; it has 0" in _message(second), "the second tab's own empty route")
    first.close()
    second.close()


@pytest.mark.parametrize("model", ["sequence_memory", "mushroom_body"])
def test_the_gui_session_runs_a_model_as_scenefam_track_does(landscape, tmp_path, model):
    from sim.gui_session import GuiError, GuiSession, GuiSettings

    session = GuiSession({landscape.name: landscape})
    session.open(landscape.name)
    session.set_waypoints(ROUTE)
    settings = GuiSettings(resolution=10, interval=4, model=model)
    run = session.begin(session.setup(settings), settings)
    while run.advance() is not None:
        pass
    argv = ["track", str(landscape), "--route", ";".join(f"{t},{p}" for t, p in ROUTE), "--start", "3,4"]
    assert main([*argv, "--resolution", "10", "--interval", "4", "--model", model, "-o", str(tmp_path)]) == 0
    cli = json.loads((tmp_path / "track.json").read_text())
    shown = run.record()
    for key in ("success", "T", "D", "steps", "path"):
        assert shown[key] == cli[key], key
    assert cli["tracker"]["model"]["name"] == model
    with pytest.raises(GuiError, match="familiarity model 'hopfield' must be one of"):
        GuiSettings(model="hopfield").checked()
