"""The experiment registry: the command line's choices, reproduce's order and the report's table
come from it, so an experiment registered here shows up in all three; survey regions are chosen
by the names the world spec gives them."""

import json

import numpy as np
import pytest

import worlds
from sim.cli import main
from sim.experiments import BUILTIN, Experiment, Row, SurveyViews, experiment, experiments, register, unregister
from sim.io.survey_file import write_survey_file
from sim.render.survey import survey_nodes


@pytest.fixture(scope="module")
def landscape(tmp_path_factory):
    """The lab_corridor lattice with a panorama per node that encodes its transect (no renderer)."""
    world = worlds.load_world("lab_corridor")
    nodes = survey_nodes(world)
    panoramas = np.zeros((len(nodes["x"]), 8, 32), np.uint8) + nodes["transect"].astype(np.uint8)[:, None, None]
    path = tmp_path_factory.mktemp("registry") / "lab_corridor.h5"
    write_survey_file(
        path,
        panoramas,
        nodes,
        kind="survey",
        metadata={"world": world.to_dict(), "lattice": {"pitch": 0.127, "origin": [0.856, 1.008]}},
    )
    return path


def _dummy(survey, out, *, scale: int = 1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure()
    fig.savefig(out / "dummy.png")
    plt.close(fig)
    nodes = int(len(survey.lattice))
    return {"nodes": nodes, "scaled": nodes * scale, "lines": [f"dummy: {nodes} nodes, scale {scale}"]}


@pytest.fixture
def dummy():
    spec = register(
        Experiment(
            name="dummy_count",
            run=_dummy,
            figure="dummy.png",
            claim="A dummy counts nodes.",
            regions=("entry", "threshold"),
            quick={"scale": 3},
            rows=(
                Row(
                    "nodes in entry and threshold",
                    "nodes",
                    "102",
                    "entry and threshold hold 102 nodes",
                    lambda r: r["nodes"] == 102,
                ),
                Row("nodes x scale", "scaled", "-"),
            ),
        )
    )
    yield spec
    unregister(spec.name)


def test_builtin_experiments_come_in_reproduce_order():
    assert tuple(experiments()) == BUILTIN
    assert experiment("fig9").regions is None and experiment("fig4").regions == ("lab",)
    assert experiment("fig10").renders and not experiment("fig10").cache and experiment("fig12").cache


def test_a_registered_experiment_is_a_cli_choice_and_runs(dummy, landscape, tmp_path, capsys):
    with pytest.raises(SystemExit):
        main(["experiment", "--help"])
    assert "dummy_count" in capsys.readouterr().out
    assert (
        main(["experiment", "dummy_count", "--survey-file", str(landscape), "-o", str(tmp_path / "d"), "--quick"]) == 0
    )
    record = json.loads((tmp_path / "d" / "results.json").read_text())
    # entry is 7 x 14 and threshold 3 x 6 lattice nodes: the regions were chosen by name
    assert record["nodes"] == 7 * 14 + 3 * 6 and record["scaled"] == 3 * record["nodes"]
    assert record["options"] == {"scale": 3} and "dummy: 116 nodes, scale 3" in capsys.readouterr().out


def test_a_registered_experiment_gets_its_report_rows_and_section(dummy, landscape, tmp_path):
    from sim.reproduce import reproduce

    logs = []
    done = reproduce(
        tmp_path,
        survey_file=landscape,
        only=["dummy_count", "fig3"],
        log=logs.append,
        fig3={"resolution": 4, "diagnose": False},
    )
    assert list(done["status"]) == ["fig3", "dummy_count"]  # the registry's order, not the caller's
    report = (tmp_path / "report.md").read_text()
    assert (
        "## dummy_count" in report
        and "A dummy counts nodes." in report
        and "![dummy_count](dummy_count/dummy.png)" in report
    )
    row = "| dummy_count | nodes in entry and threshold | 102 | 116 | entry and threshold hold 102 nodes: "
    assert row + "**does not hold** |" in report
    assert "## fig4" not in report
    assert "dummy_count" in (tmp_path / "report.html").read_text()


def test_unknown_and_clashing_experiments_are_refused(dummy):
    with pytest.raises(ValueError, match="did you mean 'fig4'"):
        experiment("fig04")
    with pytest.raises(ValueError, match="already registered"):
        register(dummy)
    with pytest.raises(ValueError, match="built-in"):
        unregister("fig3")
    with pytest.raises(ValueError, match="Python identifier"):
        Experiment(name="my exp", run=_dummy, figure="x.png", claim="-")
    with pytest.raises(ValueError, match="both claim and holds"):
        Row("x", "x", "-", claim="a claim")
    with pytest.raises(ValueError, match="cache=True is for experiments that render"):
        Experiment(name="x", run=_dummy, figure="x.png", claim="-", cache=True)


def test_survey_regions_are_chosen_by_name(landscape):
    lab = SurveyViews.load(landscape, regions=("lab",))
    assert len(lab.lattice) == 1800 and lab.lattice.transects.max() == 40
    whole = SurveyViews.load(landscape)
    corridor = whole.in_region("corridor")
    assert corridor.sum() == 900 and (whole.panoramas[corridor] >= 51).all()
    with pytest.raises(ValueError, match="no region 'hall'.*'lab', 'entry', 'threshold', 'corridor'"):
        SurveyViews.load(landscape, regions=("hall",))


@pytest.mark.slow
def test_the_html_report_renders_in_a_browser(dummy, landscape, tmp_path):
    """The report as a reader sees it: Debian's chromium (Playwright) opens report.html, every
    figure loads, the table holds one line per row and the tally of claims stands above it."""
    import shutil

    from sim.reproduce import reproduce

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.fail("Debian's chromium is missing: scripts/setup.sh dev installs it")
    from playwright.sync_api import sync_playwright

    done = reproduce(
        tmp_path,
        survey_file=landscape,
        only=["dummy_count", "fig3"],
        log=lambda _: None,
        fig3={"resolution": 4, "diagnose": False},
    )
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        page.goto((tmp_path / "report.html").as_uri())
        page.wait_for_load_state("load")
        images = page.evaluate("() => [...document.images].map(i => [i.getAttribute('src'), i.naturalWidth])")
        rows = page.evaluate("() => document.querySelectorAll('table tr').length")
        tally = page.evaluate("() => document.querySelector('p b').textContent")
        shot = page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
        browser.close()
    assert sorted(src for src, _ in images) == ["dummy_count/dummy.png", "fig3/fig3_landscape.png"]
    assert all(width > 0 for _, width in images), images
    assert rows == 1 + len(done["rows"])  # the header and one line per row
    assert tally.startswith("Of the paper's 3 qualitative claims tabled here,")
    assert shot[:8] == b"\x89PNG\r\n\x1a\n" and len(shot) > 10_000


def test_a_file_without_named_regions_is_one_region(tmp_path):
    """An imported camera database names no survey regions: every experiment reads all of it."""
    from scenefam.lattice import Lattice

    lat = Lattice.rectangle(3, 4)
    nodes = {
        "transect": lat.transects,
        "point": lat.points,
        "x": lat.xy[:, 0],
        "y": lat.xy[:, 1],
        "z": np.full(12, 1.28),
        "heading": np.zeros(12),
        "time": np.full(12, np.nan),
        "direction": np.zeros(12, np.int8),
    }
    path = tmp_path / "db.h5"
    write_survey_file(
        path,
        np.zeros((12, 8, 32), np.uint8),
        nodes,
        kind="survey",
        metadata={"lattice": {"pitch": 0.127, "origin": [0.0, 0.0]}},
    )
    assert len(SurveyViews.load(path, regions=("lab",)).lattice) == 12


@pytest.mark.parametrize(
    "field, value, words",
    [
        ("gl", "vulkan", "gl='vulkan' is not a GL platform; valid names: auto, osmesa, egl"),
        ("renderer", "vray", "renderer='vray' is not a renderer; valid names: mujoco, pyrender"),
        ("workers", 0, "workers=0 must be a whole number >= 1, or None for the cores"),
        ("workers", True, "workers=True must be a whole number"),
    ],
)
def test_render_options_refuse_bad_values_naming_them(field, value, words):
    from sim.render import RenderOptions

    with pytest.raises(ValueError, match=words.replace("(", r"\(").replace(")", r"\)")):
        RenderOptions(**{field: value})


def test_a_count_is_reported_as_a_rate_with_its_interval():
    from sim.rates import wilson_interval
    from sim.report import _rate

    low, high = wilson_interval(4, 8)
    assert (round(low, 3), round(high, 3)) == (0.215, 0.785)  # Wilson's 95 % interval of 4 in 8
    assert wilson_interval(0, 10)[0] == 0.0 and wilson_interval(10, 10)[1] == 1.0
    assert _rate(4, 8) == "4 of 8 = 50% (95 % CI 22%-78%)"
    assert _rate("39", 56) == "39 of 56 = 70% (95 % CI 57%-80%)"  # the paper's count, from its text
    assert _rate("~1.2e4", None) == "~1.2e4" and _rate(0.5, 8) == "0.5"
    with pytest.raises(ValueError, match="total=0"):
        wilson_interval(0, 0)
    with pytest.raises(ValueError, match="paper_of needs of"):
        Row("x", "x", "39", paper_of=56)


def _celled(survey, out, *, scheduler: str = "serial"):
    (out / "dummy.png").write_bytes(b"")
    return {"scheduler": scheduler, "lines": [f"cells ran on {scheduler}"]}


def test_reproduce_sends_a_scheduler_to_the_studies_that_run_as_cells_and_keys_nothing_by_it(
    dummy, landscape, tmp_path
):
    from sim.experiments.registry import runs_as_cells
    from sim.reproduce import reproduce

    celled = register(Experiment(name="dummy_cells", run=_celled, figure="dummy.png", claim="-", regions=()))
    try:
        assert runs_as_cells(celled) and not runs_as_cells(dummy)
        assert {n for n, s in experiments().items() if runs_as_cells(s)} >= {"live", "clutter_study"}
        only = ["dummy_count", "dummy_cells"]
        done = reproduce(tmp_path, survey_file=landscape, only=only, scheduler="local", log=lambda _: None)
        assert all(v.startswith("computed") for v in done["status"].values())
        assert json.loads((tmp_path / "dummy_cells" / "results.json").read_text())["scheduler"] == "local"
        # where the cells ran does not change a result: the run without a scheduler reuses it
        again = reproduce(tmp_path, survey_file=landscape, only=only, log=lambda _: None)
        assert set(again["status"].values()) == {"reused"}
        with pytest.raises(ValueError, match="--scheduler 'seriall' is neither 'serial', 'local' nor a scheduler "):
            reproduce(tmp_path, survey_file=landscape, only=only, scheduler="seriall", log=lambda _: None)
    finally:
        unregister(celled.name)
