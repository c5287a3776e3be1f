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
from sim.io.survey_file import write_survey_file
from sim.render.survey import survey_nodes
from sim.synthetic import BoxRoom
from worlds.spec import Region, Survey

pytestmark = [pytest.mark.render, pytest.mark.slow]

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ROUTE = [(3, 4), (12, 10), (8, 20)]


def _lab_survey(path, region: Region):
    """A survey file of ``region`` of the lab's lattice, its panoramas from the synthetic box room."""
    lab = worlds.load_world("lab")
    world = lab.replace(survey=Survey(origin=lab.survey.origin, pitch=lab.survey.pitch, regions=(region,)))
    nodes = survey_nodes(world)
    room = BoxRoom(width=7.3, depth=6.9, seed=3)
    panoramas = np.stack([room.panorama(x, y) for x, y in zip(nodes["x"], nodes["y"])])
    metadata = {"lattice": {"pitch": 0.127, "origin": list(world.survey.origin)}, "world": world.to_dict()}
    write_survey_file(path, panoramas, nodes, kind="survey", metadata=metadata)
    return path


@pytest.fixture(scope="module")
def landscape(tmp_path_factory):
    return _lab_survey(tmp_path_factory.mktemp("gui") / "room.h5", Region("part", (1, 16), (1, 24)))


def _small_landscape(path):
    """A survey of a corner of the room (transects 1-8, points 1-8): the long route is off it."""
    return _lab_survey(path, Region("corner", (1, 8), (1, 8)))


@pytest.fixture(scope="module")
def server(landscape):
    from sim.gui import serve

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    other = landscape.with_name("room_b.h5")  # a second file, for the landscape menu
    shutil.copyfile(landscape, other)
    thread = serve([landscape, other, _small_landscape(landscape.with_name("small.h5"))], port=port, threaded=True)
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
    from sim.io.survey_file import open_survey_file

    with open_survey_file(landscape) as land:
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
    page.locator(".btn-make-mp4 button").click()
    _wait(page, lambda: _status(page).startswith("done: the MP4"), "the MP4 to be made", timeout=120)
    for label, magic in (("map PNG", b"\x89PNG"), ("MP4", b"ftyp")):
        with page.expect_download() as download:
            page.get_by_text(label, exact=True).click()
        assert magic in Path(download.value.path()).read_bytes()[:16], label
    page.close()


def test_bad_input_gets_a_message_never_a_traceback(server, browser, tmp_path):
    for bad in ("../etc/passwd", "/etc/passwd", "nothere.h5"):
        page = _page(browser, f"{server}?survey={bad}")
        _wait(page, lambda: "unknown survey file" in _message(page), f"the refusal of {bad}")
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
    _wait(page, lambda: "sensor N: resolution=1 is out of range" in _message(page), "the refusal of N = 1")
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
    _wait(
        page,
        lambda: "unknown survey file" in _message(page),
        "the refusal of a tag as a survey file (by the old ?landscape=)",
    )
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
    from sim.io.survey_file import open_survey_file

    with open_survey_file(landscape) as land:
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
    from sim.gui.session import GuiError, GuiSession, GuiSettings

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
    with pytest.raises(GuiError, match="familiarity model: model=.hopfield. is not a familiarity model"):
        GuiSettings(model="hopfield").checked()


def _map_box(page):
    """The map's plotting frame on the page: (left, top, width, height) in CSS pixels."""
    return page.evaluate(
        """() => { const v = Bokeh.index.query_one(v => v.model.name == 'map');
        const r = v.el.getBoundingClientRect();
        return [r.left + v.frame.bbox.left, r.top + v.frame.bbox.top, v.frame.bbox.width, v.frame.bbox.height]; }"""
    )


def _shot(page, box) -> np.ndarray:
    import cv2

    left, top, width, height = box
    png = page.screenshot(clip={"x": left, "y": top, "width": width, "height": height})
    return cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR).astype(int)


def _choose(page, label, value):
    page.get_by_label(label, exact=True).select_option(value)


def _page_xy(page, xy):
    return page.evaluate(
        """([x, y]) => { const v = Bokeh.index.query_one(v => v.model.name == 'map');
        const r = v.el.getBoundingClientRect();
        return [r.left + v.frame.x_scale.compute(x), r.top + v.frame.y_scale.compute(y)]; }""",
        list(xy),
    )


def test_a_click_leaves_the_analysis_colouring_as_it_was(server, browser, landscape, tmp_path):
    from sim.io.survey_file import open_survey_file

    with open_survey_file(landscape) as land:
        lattice = land.lattice()
    page = _page(browser, server)
    _choose(page, "analysis", "familiarity landscape")
    _wait(page, lambda: _status(page) == "done: the familiarity landscape", "the landscape's shading")
    time.sleep(0.5)
    box = _map_box(page)
    before = _shot(page, box)
    _click_node(page, lattice.xy[lattice.index(3, 4)])
    _wait(page, lambda: "route: 1 point" in _status(page), "the click's waypoint")
    time.sleep(0.5)
    after = _shot(page, box)
    page.screenshot(path=str(tmp_path / "clicked.png"))
    # away from the click (the waypoint's dot), the shading is what it was
    cx, cy = (np.array(_page_xy(page, lattice.xy[lattice.index(3, 4)])) - box[:2]).astype(int)
    far = np.ones(before.shape[:2], bool)
    far[max(0, cy - 20) : cy + 20, max(0, cx - 20) : cx + 20] = False
    assert np.abs(before - after)[far].mean() < 1.0
    assert before[far].std() > 10  # and there is shading to keep: the nodes are not faded to white
    page.close()


def test_every_status_line_ends_in_done_or_an_error(server, browser, landscape):
    from sim.io.survey_file import open_survey_file

    with open_survey_file(landscape) as land:
        lattice = land.lattice()
    page = _page(browser, server)
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    _wait(page, lambda: "route: 3 points" in _status(page), "the typed route")
    for analysis in ("familiarity landscape", "route trough and quiver"):
        _choose(page, "analysis", analysis)
        _wait(page, lambda: _status(page).startswith("done: "), f"the {analysis} to be done")
    page.get_by_role("button", name="volcano node", exact=True).click()
    time.sleep(0.5)
    _click_node(page, lattice.xy[lattice.index(8, 12)])
    _wait(page, lambda: _status(page) == "done: the volcano of t8 p12", "the volcano to be done")
    _set(page, ".w-resolution", 1)
    _wait(page, lambda: "sensor N: resolution=1 is out of range" in _message(page), "the refusal of N = 1")
    assert not _status(page).startswith("working")
    page.close()


def test_an_error_goes_once_it_is_put_right_and_runs_run_again(server, browser):
    page = _page(browser, server)
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    _set(page, ".w-divisor", 1)
    _wait(page, lambda: "must be at least 2" in _message(page), "the refusal of divisor 1")
    _set(page, ".w-divisor", 4)
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "the run to end", timeout=120)
    assert _message(page) == ""

    def rows():
        return page.evaluate("() => Bokeh.index.query_one(v => v.model.name == 'runs').model.source.data['run']")

    _wait(page, lambda: len(rows()) == 1, "the first run in the runs table")
    _set(page, ".w-resolution", 10)
    page.locator(".btn-run button").click()  # a run after a finished run runs again
    _wait(page, lambda: len(rows()) == 2, "a second run, beside the first in the runs table", timeout=120)
    assert _status(page).startswith("finished")
    assert rows() == ["1", "2"]

    def earlier():
        return page.evaluate(
            "() => Bokeh.index.query_one(v => v.model.name == 'map').model.renderers"
            ".filter(r => r.glyph && r.glyph.type == 'MultiLine').map(r => r.data_source.data.xs.length)"
        )

    _wait(page, lambda: earlier() == [2], "both runs' paths, each in its colour")
    page.close()


def test_a_bad_landscape_in_the_url_can_be_left_from_the_menu(server, browser):
    page = _page(browser, f"{server}?survey=nothere.h5")
    _wait(page, lambda: "unknown survey file 'nothere.h5'" in _message(page), "the refusal")
    assert "showing room.h5" in _message(page) and _status(page).startswith("room.h5: 384 nodes")
    _choose(page, "survey file", "room_b.h5")
    _wait(page, lambda: _status(page).startswith("room_b.h5: 384 nodes"), "the other landscape")
    page.close()


def _colour_bar_columns(image) -> list[int]:
    """Columns of the right half of a gray image whose grays step from light to dark (a colour
    bar's levels) without turning back."""
    bars = []
    for c in range(image.shape[1] // 2, image.shape[1]):
        col = image[:, c]
        inner = col[(col > 5) & (col < 250)]
        steps = np.diff(inner)
        if len(inner) > 200 and np.ptp(inner) > 180 and min((steps < -2).sum(), (steps > 2).sum()) <= 2:
            bars.append(c)
    return bars


def test_the_map_shows_the_room_and_the_exported_map_has_a_colour_bar(server, browser, landscape, tmp_path):
    import cv2

    from sim.gui import plan_patches
    from worlds.specload import world_from_record

    page = _page(browser, server)
    page.screenshot(path=str(tmp_path / "plan.png"))
    # the island bench, drawn from above under the (unshaded) lattice
    from sim.io.survey_file import open_survey_file

    with open_survey_file(landscape) as land:
        world = world_from_record(land.metadata["world"])
    island = next(o for o in world.objects if o.name == "island")
    patches = plan_patches(world)
    x, y = island.position
    colour = next(
        c
        for xs, ys, c in zip(patches["xs"][::-1], patches["ys"][::-1], patches["color"][::-1])
        if min(xs) < x < max(xs) and min(ys) < y < max(ys)
    )
    box = _map_box(page)
    px, py = (np.array(_page_xy(page, (x + 0.2, y + 0.1))) - box[:2]).astype(int)
    seen = _shot(page, box)[py, px][::-1]  # BGR to RGB
    want = np.array([int(colour[k : k + 2], 16) for k in (1, 3, 5)])
    assert np.abs(seen - want).max() <= 12, (seen, want)
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    _choose(page, "analysis", "route trough and quiver")
    _wait(page, lambda: _status(page).startswith("done"), "the trough")
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "the run to end", timeout=120)
    with page.expect_download() as download:
        page.get_by_text("map PNG", exact=True).click()
    image = cv2.imread(download.value.path(), cv2.IMREAD_GRAYSCALE).astype(int)
    assert _colour_bar_columns(image), "no colour bar in the exported map"
    page.close()


def test_maps_draw_familiar_nodes_dark(tmp_path):
    import cv2

    import scenefam
    from sim.plots.maps import save_maps

    t, p = np.meshgrid(np.arange(1, 11), np.arange(1, 11), indexing="ij")
    lattice = scenefam.Lattice(t.ravel(), p.ravel(), pitch=0.127)
    fam = np.hypot(*(lattice.xy - lattice.xy[0]).T)  # most familiar at node 0, the south-west corner
    table = scenefam.RotationMatch(fam, np.zeros(len(fam)), np.zeros(len(fam), int))
    save_maps(tmp_path / "m.png", [{"lattice": lattice, "table": table, "arrows": False, "title": "t"}], ncols=1)
    image = cv2.imread(str(tmp_path / "m.png"), cv2.IMREAD_GRAYSCALE)
    h, w = image.shape
    dark = np.argwhere(image[:, : int(0.6 * w)] < 40)  # the map, left of its colour bar
    assert len(dark)
    # the familiar south-west corner is dark (rows grow southwards), the rest of the map is not
    assert np.median(dark[:, 0]) > h / 2 and np.median(dark[:, 1]) < 0.35 * w


# -- the third pass: state that never goes stale, records that match their run, work off the page


@pytest.fixture(scope="module")
def lattice(landscape):
    from sim.io.survey_file import open_survey_file

    with open_survey_file(landscape) as land:
        return land.lattice()


def _runs_drawn(page) -> int:
    return page.evaluate(
        "() => Bokeh.index.query_one(v => v.model.name == 'map').model.renderers"
        ".filter(r => r.glyph && r.glyph.type == 'MultiLine').map(r => r.data_source.data.xs.length)[0]"
    )


def _route_line(page) -> int:
    return page.evaluate(
        "() => Bokeh.index.query_one(v => v.model.name == 'map').model.renderers"
        ".filter(r => r.name == 'route').map(r => r.data_source.data.x.length)[0]"
    )


def _route_field(page) -> str:
    return page.locator(".w-route input").input_value()


def test_a_survey_switch_carries_the_route_or_clears_it_visibly(server, browser):
    page = _page(browser, server)
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    _wait(page, lambda: "route: 3 points" in _status(page), "the typed route")
    _choose(page, "survey file", "room_b.h5")  # the same lattice: the route goes with it
    _wait(page, lambda: "The route (3 points) is carried over" in _status(page), "the route carried over")
    assert _route_field(page) == "3,4; 12,10; 8,20" and _route_line(page) > 0
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "a run on the carried route", timeout=120)
    _choose(page, "survey file", "small.h5")  # a lattice without the route's nodes: cleared, and said so
    _wait(page, lambda: "not on this lattice: it was cleared" in _status(page), "the route cleared")
    assert _route_field(page) == "" and _route_line(page) == 0
    _set(page, ".w-route", "2,2; 7,7")
    _wait(page, lambda: "route: 2 points" in _status(page), "a route typed on the small survey")
    _set(page, ".w-route", "")  # an empty field clears the route from the map
    _wait(page, lambda: "route: 0 points" in _status(page), "the cleared route")
    assert _route_line(page) == 0
    page.close()


def test_an_earlier_runs_record_keeps_its_own_route(server, browser):
    page = _page(browser, server)
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "run 1", timeout=120)
    _set(page, ".w-route", "3,4; 12,10")
    _wait(page, lambda: "route: 2 points" in _status(page), "the new route")
    page.locator(".btn-run button").click()
    _wait(page, lambda: _runs_drawn(page) == 2, "run 2", timeout=120)
    _choose(page, "run to export", "run 1")
    with page.expect_download() as download:
        page.get_by_text("run.json").click()
    record = json.loads(Path(download.value.path()).read_text())
    assert record["route"] == [[3, 4], [12, 10], [8, 20]] and record["landscape"] == "room.h5"
    page.close()


def test_a_click_on_furniture_leaves_the_plan_as_it_was(server, browser, landscape):
    from sim.io.survey_file import open_survey_file
    from worlds.specload import world_from_record

    with open_survey_file(landscape) as land:
        world = world_from_record(land.metadata["world"])
    island = next(o for o in world.objects if o.name == "island")
    page = _page(browser, server)
    page.get_by_role("button", name="start", exact=True).click()  # a click places the start only
    time.sleep(0.5)
    box = _map_box(page)
    before = _shot(page, box)
    page.mouse.click(*_page_xy(page, island.position))
    _wait(page, lambda: "route: 0 points" in _status(page), "the click answered")
    time.sleep(0.5)
    after = _shot(page, box)
    cx, cy = (np.array(_page_xy(page, island.position)) - box[:2]).astype(int)
    far = np.ones(before.shape[:2], bool)
    far[max(0, cy - 30) : cy + 30, max(0, cx - 30) : cx + 30] = False  # the start's triangle
    assert np.abs(before - after)[far].max(axis=-1).mean() < 2.0  # walls and furniture keep their colours
    page.close()


def test_clicks_keep_runs_and_errors_go_once_put_right(server, browser, lattice):
    page = _page(browser, server)
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "run 1", timeout=120)
    _click_node(page, lattice.xy[lattice.index(14, 22)])  # a click after a run: the run stays drawn
    _wait(page, lambda: "route: 4 points" in _status(page), "the click's waypoint")
    assert _runs_drawn(page) == 1
    page.locator(".w-shown input").first.uncheck()  # until its box is unticked
    _wait(page, lambda: _runs_drawn(page) == 0, "run 1 hidden")
    page.locator(".btn-step button").click()  # a run under way: a click is refused, the run kept
    _wait(page, lambda: _status(page).startswith("running: 1 steps"), "one step")
    _click_node(page, lattice.xy[lattice.index(6, 6)])
    _wait(page, lambda: "a run is under way (1 steps)" in _message(page), "the refusal of the click")
    assert "route: " not in _status(page)
    assert page.locator(".w-route input").input_value() == "3,4; 12,10; 8,20; 14,22"
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "run 2", timeout=120)
    assert page.evaluate("() => Bokeh.index.query_one(v => v.model.name == 'runs').model.source.data['run']") == [
        "1",
        "2",
    ]
    title = "() => Bokeh.index.query_one(v => v.model.name == 'monitor').model.title.text"
    assert "threshold" in page.evaluate(title)
    page.locator(".btn-reset button").click()
    _wait(page, lambda: page.evaluate(title) == "familiarity monitor", "the monitor's title reset")
    for css, bad, good, words in (
        (".w-resolution", 1, 20, "sensor N: resolution=1 "),
        (".w-resolution", 5000, 20, "sensor N: resolution=5000 "),
        (".w-divisor", 1, 4, "must be at least 2"),
        (".w-interval", 7, 2, "rotation interval: interval_deg=7.0 must"),
        (".w-levels", 300, 10, "gray levels: levels=300 "),
    ):
        _set(page, css, bad)
        _wait(page, lambda: words in _message(page), f"the refusal of {bad}")
        _set(page, css, good)
        _wait(page, lambda: _message(page) == "", f"the refusal of {bad} gone once put right")
    page.close()


def test_exports_equal_the_page_and_marks_are_told_apart(server, browser, tmp_path):
    import cv2

    page = _page(browser, server)
    # the map opens fitted to the surveyed part of the room, not the whole lab
    ranges = page.evaluate(
        "() => { const m = Bokeh.index.query_one(v => v.model.name == 'map');"
        " return [m.frame.x_scale.source_range.start, m.frame.x_scale.source_range.end]; }"
    )
    assert ranges[1] - ranges[0] < 7.0, ranges  # the lab and its corridor span 15 m
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    _choose(page, "analysis", "familiarity landscape")
    _wait(page, lambda: _status(page) == "done: the familiarity landscape", "the landscape's shading")
    page.locator(".btn-run button").click()
    _wait(page, lambda: _status(page).startswith("finished"), "the run", timeout=120)
    with page.expect_download() as download:
        page.get_by_text("map PNG", exact=True).click()
    image = cv2.imread(download.value.path(), cv2.IMREAD_GRAYSCALE).astype(int)
    assert _colour_bar_columns(image), "no colour bar in the exported map of the familiarity landscape"
    colours = page.evaluate(
        "() => { const m = Bokeh.index.query_one(v => v.model.name == 'map').model;"
        " const arrow = m.center.find(a => a.type == 'Arrow');"
        " const line = r => m.renderers.find(g => g.name == r).glyph.line_color;"
        " return [arrow.line_color, [line('agent'), line('route')]]; }"
    )
    assert colours[0] not in colours[1], colours
    widths = page.evaluate(
        "() => Bokeh.index.query_one(v => v.model.name == 'runs').model.columns.map(c => [c.field, c.width])"
    )
    assert dict(widths)["settings"] >= 250 and "colour" in dict(widths)
    swatch = page.locator(".slick-cell span").first.evaluate("e => getComputedStyle(e).color")
    assert swatch.startswith("rgb(148, 103, 189)"), swatch  # run 1's line colour, #9467bd
    page.close()


def test_a_slow_models_map_shows_its_progress_and_the_page_answers_at_once(server, browser, lattice):
    page = _page(browser, server)
    _choose(page, "familiarity model", "mushroom_body")
    _set(page, ".w-route", "3,4; 12,10; 8,20")
    _wait(page, lambda: "route: 3 points" in _status(page), "the route")
    _choose(page, "analysis", "route trough and quiver")
    seen = []
    _wait(
        page,
        lambda: seen.append(_status(page)) or "the map of every node" in seen[-1],
        "the map's own progress",
    )
    assert page.locator(".btn-cancel button").is_visible()
    begin = time.monotonic()
    _click_node(page, lattice.xy[lattice.index(14, 22)])  # a click while the map is made: answered at once
    _wait(page, lambda: _route_field(page).endswith("14,22"), "the click answered", timeout=10)
    answered = time.monotonic() - begin
    _wait(page, lambda: "(then: views at 20x20" in _status(page) or "queued: " in _status(page), "the queued map")
    assert answered < 1.0, answered
    _wait(page, lambda: _status(page).startswith("done"), "both maps", timeout=240)
    fractions = [s for s in seen if "the map of every node" in s]
    assert any(" of 384" in s for s in fractions), seen
    _choose(page, "analysis", "route trough and quiver")  # made once: shown at once
    _wait(page, lambda: _status(page).startswith("done"), "the map again", timeout=10)
    _set(page, ".w-interval", 3)  # another map, cancelled part-way
    _wait(page, lambda: "the map of every node" in _status(page), "the second map under way", timeout=60)
    page.locator(".btn-cancel button").click()
    _wait(page, lambda: "cancelled" in _message(page), "the cancel", timeout=30)
    assert _status(page).startswith("stopped")
    page.close()
