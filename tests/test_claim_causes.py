"""The measured causes the report gives where a claim of the paper does not hold: each
measurement checked on a case whose answer is known by construction, and the report's "why"
section with its source."""

import math

import numpy as np
import pytest

import scenefam
import worlds
from scenefam.aliasing import nearest_curve
from scenefam.tracking import route_from_waypoints
from sim.experiments import Experiment, Row, Why, fig3, fig4, fig7, fig8, fig11, fig12
from sim.report import _markdown, _table


def test_a_route_that_doubles_back_is_found_with_both_facings():
    lat = scenefam.Lattice.rectangle(10, 10)
    # east along transect 5 and straight back west over the same nodes: every node passed twice
    # is memorised facing 90 and again facing 270
    there_and_back = route_from_waypoints(lat, [(5, 2), (5, 6), (5, 3)])
    found = fig8.doubled_back(lat, there_and_back)
    assert [d["at"] for d in found] == [[5, 3], [5, 4], [5, 5], [5, 6]]
    assert all(d["bearings"] == [90.0, 270.0] for d in found)
    assert found[-1]["steps"] == [4, 5]  # the turn: the last step out, the first step back
    # a right-angle turn shares its corner between two facings 90 degrees apart: not doubling back
    assert fig8.doubled_back(lat, route_from_waypoints(lat, [(2, 2), (2, 6), (6, 6)])) == []
    assert fig8._faces(268.0, [90.0, 270.0]) == "onward" and fig8._faces(94.0, [90.0, 270.0]) == "back"


def test_minima_depths_are_measured_below_the_lower_neighbour():
    # a path whose scenes repeat every 4 steps, with a fixed rise: offsets 4 and 8 dip by a
    # known amount below their neighbours
    n = 30
    idx = np.arange(n)
    offset = np.abs(idx[:, None] - idx[None, :])
    matrix = (100.0 * np.minimum(offset, 6) - 40.0 * ((offset % 4 == 0) & (offset > 0))).astype(np.float64)
    curve = nearest_curve(matrix, nearest=10)
    depths = fig11.minima_depths(curve, n)
    # offset 4 (400 - 40 = 360) stays above offset 3 (300): no minimum; offset 8 (600 - 40)
    # lies 40 below both neighbours (600), of a height of 600, and every pair 8 apart is alike
    assert depths == [{"offset": 8, "share_of_height": round(40 / 600, 4), "standard_errors": None}]
    noisy = matrix + np.where(offset == 8, 10.0 * (idx[:, None] % 2), 0.0)
    (d,) = fig11.minima_depths(nearest_curve(noisy, nearest=10), n)
    sd = nearest_curve(noisy, nearest=10).sd[8]
    mean8 = (560.0 * (n - 8) + 10.0 * sum(i % 2 for i in range(n - 8))) / (n - 8)
    assert d["standard_errors"] == round((600.0 - mean8) / (sd / np.sqrt(n - 8)), 2)


def test_the_pooled_comparison_uses_fishers_exact_test():
    counts, far = {10: 39, 20: 40, 40: 35, 80: 34}, {n: [1, 2] for n in (10, 20, 40, 80)}
    w = fig7._pooled(counts, 56, far)

    def naive_fisher(a, b, total):  # two-sided: every table as likely as ours or less
        k, n = a + b, 2 * total
        p = [math.comb(total, x) * math.comb(total, k - x) / math.comb(n, k) for x in range(max(0, k - total), k + 1)]
        mine = math.comb(total, a) * math.comb(total, b) / math.comb(n, k)
        return sum(q for q in p if q <= mine * (1 + 1e-7))

    assert w["ours"]["low"] == 79 and w["ours"]["high"] == 69 and w["of"] == 112
    assert w["ours"]["p"] == pytest.approx(naive_fisher(79, 69, 112), rel=1e-9)
    assert w["paper"]["p"] == w["ours"]["p"]  # the same counts as the paper's
    assert fig7._pooled({10: 1, 20: 2}, 56, far) is None  # 40 and 80 px not run


def test_strays_name_the_second_ring_scene_and_the_neighbour_it_displaced():
    lat = scenefam.Lattice.rectangle(7, 7)
    node = lat.index(4, 4)
    sad = np.full(len(lat), 1000.0)
    for k in lat.neighbours(node):
        sad[k] = 100.0 + k  # the 8 neighbours first ...
    sad[lat.index(4, 5)] = 500.0  # ... but for one, pushed behind
    sad[lat.index(6, 4)] = 300.0  # by a scene two transects away
    sad[node] = 0.0
    labels, ids = np.array(["survey"] * len(lat)), np.arange(len(lat))
    others = np.setdiff1d(np.arange(len(lat)), [node])
    best8 = others[np.argsort(sad[others], kind="stable")[:8]]
    strays = fig12._strays(lat, node, sad, labels, ids, others, best8)
    assert len(strays) == 1
    s = strays[0]
    assert s["offset"] == [2, 0] and s["steps"] == 2 and s["sad"] == 300 and s["rank"] == 8
    assert s["displaced"] == {"offset": [0, 1], "rank": 9, "sad": 500}


def test_the_factors_of_fig3_take_away_one_thing_each():
    world = worlds.load_world("lab_corridor")
    no_channel = fig3._without(world, "cable_channel")
    assert {o.name for o in world.objects} - {o.name for o in no_channel.objects} == {"cable_channel"}
    closed = fig3._without(world, "the open doorway")
    corridor = {sp.name: sp for sp in closed.spaces}["corridor"]
    assert corridor.openings == () and len(closed.objects) == len(world.objects)
    assert closed.spec_hash() != world.spec_hash() != no_channel.spec_hash()
    assert fig3._without(worlds.load_world("glc_f2"), "cable_channel") is None  # nothing there to take away


def test_p50_to_the_plateau_interpolates():
    # a curve rising 1 a degree to a plateau of 10: half of it is reached at 5 degrees
    assert fig4._p50_to(np.arange(0.0, 8.0), 10.0) == pytest.approx(5.0)
    assert fig4._p50_to(np.array([0.0, 2.0, 6.0]), 8.0) == pytest.approx(1.5)


def _spec(why_text):
    return Experiment(
        name="fig8",
        run=lambda *a, **k: {},
        figure="x.png",
        claim="-",
        rows=(Row("successes at 4", "n", "0", "none at 4", lambda r: r["n"] == 0, why=Why("why/x", why_text)),),
    )


def test_the_report_gives_each_cause_with_its_source_and_only_where_measured(tmp_path):
    spec = _spec(lambda r: f"one junction decides <{r['why']['x']}>")
    rows = _table([spec], {"fig8": {"n": 3, "why": {"x": 7}, "quick": False}})
    assert rows[0]["why"] == {"text": "one junction decides <7>", "source": "fig8/results.json:why/x"}
    md = _markdown(tmp_path, [spec], rows, False)
    assert "none at 4: **does not hold** (why: below)" in md
    assert "## Why ours differs from the paper" in md
    assert "- **fig8, none at 4** (does not hold): one junction decides <7> (`fig8/results.json:why/x`)" in md
    from sim.report import _html

    assert "one junction decides &lt;7&gt;" in _html(tmp_path, [spec], rows, False)  # text, never HTML
    # not measured (a quick run, or the measurement absent), or nothing to explain: no line
    assert _table([spec], {"fig8": {"n": 3, "why": {"x": 7}, "quick": True}})[0]["why"] is None
    assert _table([spec], {"fig8": {"n": 3, "quick": False}})[0]["why"] is None
    assert _table([_spec(lambda r: "")], {"fig8": {"n": 0, "why": {"x": 1}, "quick": False}})[0]["why"] is None
    assert "Why ours differs" not in _markdown(tmp_path, [spec], _table([spec], {"fig8": {"n": 3}}), False)


def test_fig8s_cause_counts_the_runs_that_turned_back_and_the_tables_at_the_turn():
    lat = scenefam.Lattice.rectangle(10, 10)
    route = route_from_waypoints(lat, [(5, 1), (5, 8), (5, 6)])  # out to p8 (steps 0-7), back to p6 (8-10)
    doubled = fig8.doubled_back(lat, route)
    assert [d["at"] for d in doubled] == [[5, 6], [5, 7], [5, 8]]
    # rows: (resolution, interval, threshold, success, T, D, steps, end distance, mode, furthest route step)
    rows = [(10, 1, 2, 0, 0, 0, 0, 0, "", 7), (10, 1, 3, 0, 0, 0, 0, 0, "", 0), (10, 2, 2, 1, 0, 0, 0, 0, "", 10)]
    decisions = [(10, 1, 90.0, "back", 0.0), (10, 2, 270.0, "onward", 12.0)]
    w = fig8._why(lat, route, doubled, rows, decisions, (1, 2))
    assert w["at"] == [5, 8] and w["route_steps"] == [5, 10] and w["route_length"] == 11
    assert w["steps_from_start"] == 7  # p8 against the start at p1
    # of the two failures, only the one that got as far as the doubled stretch turned back there
    assert w["failures"] == 2 and w["turned_back_there"] == 1
    assert w["onward_tables"] == {1: 0, 2: 1} and w["exact_tables"] == {1: 1, 2: 0}
    assert "exact (SAD 0" in fig8._why_text({"why": w}) and "1 of 1 at 1 deg, 0 of 1 at 2 deg" in fig8._why_text(
        {"why": w}
    )
