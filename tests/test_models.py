"""Familiarity models through the seam: each against a plainly written reference, the seam's
invariants, and one known answer each on rendered lab views (route views score as more
familiar than views 1 m off the route)."""

from __future__ import annotations

import numpy as np
import pytest

import scenefam
from scenefam.models import (
    MODELS,
    FourierAmplitude,
    InfoMax,
    MushroomBody,
    PerfectMemory,
    SequenceMemory,
    best_turns,
    make_model,
)
from scenefam.models.infomax import infomax_update, initial_weights, input_pixels, standardise
from scenefam.tracking import LandscapeSource, Route, familiarity_threshold, track

ALL = [
    PerfectMemory(),
    SequenceMemory(),
    InfoMax(),
    MushroomBody(kenyon_cells=2000),
    FourierAmplitude(),
]


@pytest.fixture
def views(rng):
    mem = rng.integers(0, 10, (12, 10, 10), dtype=np.uint8)
    mem *= scenefam.circular_mask(10)
    return mem


def test_perfect_memory_search_equals_the_core_rotation_search(views, rng):
    probe = rng.integers(0, 10, (7, 10, 10), dtype=np.uint8) * scenefam.circular_mask(10)
    learned = PerfectMemory().learn(views, geometry="polar")
    got = learned.search(probe, interval_deg=4)
    want = scenefam.rotation_search(probe, views, interval_deg=4, geometry="polar")
    for name in ("familiarity", "bearing_deg", "memory_index"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
    assert got.familiarity.dtype == want.familiarity.dtype
    assert learned.mean_score(probe) == pytest.approx(
        np.abs(probe[:, None].astype(int) - views[None].astype(int)).sum(axis=(2, 3)).mean()
    )


@pytest.mark.parametrize("model", ALL, ids=lambda m: m.name)
def test_every_model_scores_a_training_view_lower_than_others_and_turns_it_back(model, views):
    learned = model.learn(views, geometry="polar")
    own = learned.scores(views[:4])
    other = learned.scores(np.ascontiguousarray(views[:4, ::-1]))
    assert own.shape == (4,) and own.dtype == np.float64
    assert (own < other).all()
    assert learned.nbytes > 0
    # a training view turned left by 40 degrees is found 40 degrees to the right (all rotations in one call)
    turned = scenefam.rotations(views[:3], [-40.0], geometry="polar")[:, 0]
    match = learned.search(turned, interval_deg=10)
    assert match.familiarity.shape == (3,)
    np.testing.assert_array_equal(match.bearing_deg, [40.0, 40.0, 40.0])


@pytest.mark.parametrize("model", ALL, ids=lambda m: m.name)
def test_rotation_scores_are_the_scores_of_each_turned_view(model, views):
    learned = model.learn(views, geometry="cylindrical")
    angles = [0.0, 90.0, 180.0, 270.0]
    got = learned.rotation_scores(views[:3], angles)
    turned = scenefam.rotations(views[:3], angles, geometry="cylindrical")
    want = np.stack([learned.scores(turned[:, k]) for k in range(4)], axis=1)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    # a full turn is the identity
    np.testing.assert_allclose(learned.rotation_scores(views[:3], [360.0])[:, 0], learned.scores(views[:3]))


@pytest.mark.parametrize(("scaling", "rate"), [("inputs_hidden", 0.97), ("inputs", 0.001)])
def test_infomax_equals_the_references_equations_written_out(views, scaling, rate):
    """BoB robotics' include/navigation/infomax.h (3b6dd9d): W drawn standard normal as inputs x
    hidden, each input's row normalised (mean 0, population SD 1), transposed; per view
    u = W x, y = tanh u, W += rate / (N M) (I - (y + u) u^T) W; score sum |W x|. The MATLAB's
    infomax_learn2 divides the rate by N alone. Inputs z-scored (BoB's ZScore)."""
    model = InfoMax(learning_rate=rate, rate_scaling=scaling, seed=3)
    learned = model.learn(views, geometry="polar")
    pixels = np.flatnonzero(scenefam.circular_mask(10).reshape(-1))
    n = m = pixels.size
    w = np.random.default_rng(3).standard_normal((n, m))  # (inputs, hidden)
    for j in range(n):
        w[j] = (w[j] - w[j].mean()) / np.sqrt(((w[j] - w[j].mean()) ** 2).mean())
    w = w.T
    eta = rate / (n * m) if scaling == "inputs_hidden" else rate / n
    for view in views:
        x = view.reshape(-1)[pixels].astype(np.float64)
        x = (x - x.mean()) / np.sqrt(((x - x.mean()) ** 2).mean())
        u = np.array([sum(w[i, j] * x[j] for j in range(n)) for i in range(m)])
        y = np.tanh(u)
        w = w + eta * ((np.eye(m) - np.outer(y + u, u)) @ w)
    np.testing.assert_allclose(learned.weights, w, rtol=0, atol=1e-12)
    x = views[5].reshape(-1)[pixels].astype(np.float64)
    x = (x - x.mean()) / x.std()
    assert learned.scores(views[5:6])[0] == pytest.approx(np.abs(w @ x).sum(), abs=1e-9)


def test_infomax_under_bobs_rate_one_view_nearly_forgets_its_own_output(views):
    """With z-scored inputs a view shrinks its own output by about the rate under BoB's
    scaling, and by about rate x hidden under the MATLAB's (0.001 x 80 here)."""
    pixels = input_pixels((10, 10), "polar")
    x = standardise(views[:1].reshape(1, -1)[:, pixels])
    before = np.abs(initial_weights(pixels.size, pixels.size, seed=0) @ x[0]).sum()
    bob = InfoMax().learn(views[:1], geometry="polar").scores(views[:1])[0]
    matlab = InfoMax(learning_rate=0.001, rate_scaling="inputs").learn(views[:1], geometry="polar").scores(views[:1])[0]
    assert bob / before < 0.1 < 0.5 < matlab / before < 1.0


def test_infomax_divergence_is_refused_naming_the_rate(views):
    with pytest.raises(
        ValueError, match=r"learning_rate=1000000.0 \(rate_scaling=.inputs_hidden.\): .*smaller learning_rate"
    ):
        InfoMax(learning_rate=1e6).learn(views, geometry="polar")
    with pytest.raises(ValueError, match="learning_rate=-1"):
        InfoMax(learning_rate=-1)
    with pytest.raises(
        ValueError, match="rate_scaling='hidden' is not allowed; choose one of: 'inputs_hidden', 'inputs'"
    ):
        InfoMax(rate_scaling="hidden")
    with pytest.raises(ValueError, match="hidden=.*weights; at most"):
        InfoMax(hidden=65536).learn(np.zeros((1, 100, 100), np.uint8), geometry="cylindrical")


def test_infomax_pieces_are_what_they_say():
    w = initial_weights(5, 40, seed=1)
    assert w.shape == (5, 40)  # each input's weights over the hidden units: mean 0, SD 1
    np.testing.assert_allclose(w.mean(axis=0), 0, atol=1e-12)
    np.testing.assert_allclose(w.std(axis=0), 1, atol=1e-12)
    x = standardise(np.arange(40, dtype=np.uint8)[None])[0]
    assert x.mean() == pytest.approx(0) and x.std() == pytest.approx(1)
    assert not standardise(np.full((1, 9), 7, np.uint8)).any()  # a flat view: zeros, not NaN
    w2 = infomax_update(w, x, 0.5)
    u = w @ x
    np.testing.assert_allclose(w2, w + 0.5 * ((np.eye(5) - np.outer(np.tanh(u) + u, u)) @ w), atol=1e-12)
    assert input_pixels((6, 6), "polar").size == int(scenefam.circular_mask(6).sum())


def test_mushroom_body_active_fraction_and_learning(views):
    model = MushroomBody(kenyon_cells=3000, inputs_per_cell=7, active_fraction=0.02)
    learned = model.learn(views, geometry="polar")
    active = learned.active(views)
    assert active.shape == (len(views), 60)  # 2% of 3000, exactly, for every view
    assert all(len(set(row)) == 60 for row in active)
    # the active cells are the most driven ones
    drive = learned.drive(views)
    for row, cells in zip(drive, active):
        assert row[cells].min() >= np.delete(row, cells).max()
    # each cell sums its sampled pixels, as the connections say
    x = views.reshape(len(views), -1)[:, input_pixels((10, 10), "polar")].astype(int)
    np.testing.assert_array_equal(drive, x[:, learned.connections].sum(axis=2))
    # learning silenced every cell a training view activates: its output is 0
    np.testing.assert_array_equal(learned.scores(views), 0.0)
    assert learned.weights.sum() == 3000 - len(np.unique(active))
    half = MushroomBody(kenyon_cells=3000, inputs_per_cell=7, active_fraction=0.02, depression=0.5)
    assert half.learn(views[:1], geometry="polar").scores(views[:1])[0] == pytest.approx(30.0)


def test_mushroom_body_equals_ardins_rule_written_out_with_its_tie_rule(views):
    """Ardin et al. 2016 as a rate model: KC drive = sum of its inputs (of the view the sensor
    made: Ardin's inverts the image, SensorConfig(invert=True)); the 1% most driven are active,
    ties at the cut-off to the lower-indexed cells; learning sets an active cell's output weight
    to 0; novelty = sum of the active cells' weights."""
    model = MushroomBody(kenyon_cells=1000, inputs_per_cell=5, active_fraction=0.01, seed=2)
    learned = model.learn(views[:6], geometry="polar")
    pixels = input_pixels((10, 10), "polar")
    k = 10

    def active(view):
        x = view.reshape(-1)[pixels].astype(int)
        drive = [sum(x[j] for j in learned.connections[c]) for c in range(1000)]
        return sorted(sorted(range(1000), key=lambda c: (-drive[c], c))[:k])

    weights = np.ones(1000)
    for view in views[:6]:
        weights[active(view)] = 0.0
    np.testing.assert_array_equal(learned.weights, weights)
    for view in views[6:]:
        assert learned.scores(view[None])[0] == weights[active(view)].sum()
        np.testing.assert_array_equal(learned.active(view[None])[0], active(view))
    flat = (np.full((1, 10, 10), 5, np.uint8) * scenefam.circular_mask(10)).astype(np.uint8)
    tied = model.learn(flat, geometry="polar")  # every cell's drive is 25: all tie
    np.testing.assert_array_equal(tied.active(flat)[0], np.arange(k))
    assert tied.weights[:k].sum() == 0 and tied.weights[k:].all() and tied.scores(flat)[0] == 0.0


def test_fourier_amplitudes_need_no_rotation_search(rng):
    # cylindrical turns are exact column shifts: the amplitudes do not change at all, and the
    # phase gives the turn back; the match is the view's own memory view
    memory = rng.integers(0, 10, (6, 8, 36), dtype=np.uint8)
    learned = FourierAmplitude(harmonics=5).learn(memory, geometry="cylindrical")
    for angle in (-170.0, -40.0, 10.0, 90.0):
        turned = scenefam.rotations(memory, [angle], geometry="cylindrical")[:, 0]
        np.testing.assert_allclose(learned.scores(turned), 0.0, atol=1e-9)
        match = learned.search(turned, interval_deg=10)
        np.testing.assert_array_equal(match.memory_index, np.arange(6))
        np.testing.assert_array_equal(match.bearing_deg, np.full(6, (-angle) % 360.0))
    # the descriptor is the amplitudes of harmonics 0..5 of each row, and the score their L1 distance
    spectrum = np.abs(np.fft.rfft(memory[1].astype(float), axis=1))[:, :6]
    other = np.abs(np.fft.rfft(memory[2].astype(float), axis=1))[:, :6]
    own = FourierAmplitude(harmonics=5).learn(memory[1:2], geometry="cylindrical")
    assert own.scores(memory[2:3])[0] == pytest.approx(np.abs(spectrum - other).sum())


def test_best_turns_breaks_ties_as_the_core_does():
    angles = np.arange(0, 360, 30.0)
    scores = np.array([[5, 1, 1, 1, 5, 5, 5, 5, 5, 5, 5, 5], [1] + [2] * 10 + [1], [3] * 12], float)
    best, bearing = best_turns(scores, angles)
    np.testing.assert_array_equal(best, [1, 1, 3])
    # the middle of a run; the smaller turn right of a split pair; a flat row: no turn
    np.testing.assert_array_equal(bearing, [60.0, 0.0, 0.0])


def test_sequence_window_follows_a_constructed_sequence(rng):
    # a route of distinct views; a "walk" shown views 0, 1, ..., each moves the place on by one
    route = rng.integers(0, 10, (30, 8, 8), dtype=np.uint8)
    model = SequenceMemory(window=5, min_window=3, max_window=9)
    learned = model.learn(route, geometry="cylindrical")
    context = learned.initial_context()
    assert learned.window(context) == (0, 5)
    for k in range(30):
        score, bearing, context = learned.evaluate(route[k], interval_deg=90, context=context)
        assert (score, bearing, context[0]) == (0.0, 0.0, k)
        lo, hi = learned.window(context)
        assert lo == max(0, k - 2) and hi == min(30, lo + 5)
    # a view far along the route is not found from the start: the window hides it
    far, _, ctx = learned.evaluate(route[25], interval_deg=90, context=learned.initial_context())
    assert far > 0 and ctx[0] < 5


def test_adaptive_window_widens_on_worse_matches_and_narrows_on_better(rng):
    route = rng.integers(0, 10, (40, 8, 8), dtype=np.uint8)
    learned = SequenceMemory(window=9, policy="adaptive", min_window=5, max_window=13, step=2).learn(
        route, geometry="cylindrical"
    )
    ctx = learned.initial_context()
    _, _, ctx = learned.evaluate(route[0], interval_deg=90, context=ctx)  # a perfect match: narrower
    assert ctx[1] == 7
    noise = rng.integers(0, 10, (8, 8), dtype=np.uint8)
    _, _, ctx = learned.evaluate(noise, interval_deg=90, context=ctx)  # worse: wider
    assert ctx[1] == 9


def test_the_lattice_agent_passes_the_sequence_context_along(rng):
    # a 1 x 12 corridor whose route views are distinct and whose nodes show them: the agent
    # walks the route east, its place in the route moving with it
    lat = scenefam.Lattice.rectangle(1, 12)
    views = rng.integers(0, 10, (12, 6, 6), dtype=np.uint8)
    route = Route(np.arange(12), np.full(12, 90.0), ((1, 1), (1, 12)))
    memory = scenefam.rotations(views, [90.0], geometry="cylindrical")[:, 0]
    learned = SequenceMemory(window=3, min_window=3, max_window=3).learn(memory, geometry="cylindrical")
    source = LandscapeSource(lat, learned.table(views, interval_deg=90), route)
    result = track(source, start=0, heading_deg=90.0, threshold=1.0, views=3, max_steps=20)
    assert result.success
    places = [s.considered[s.chosen].context[0] for s in result.steps]
    assert places == list(range(1, len(places) + 1))


def test_make_model_names_bad_names_and_options():
    assert make_model("sequence_memory", window=21).window == 21
    with pytest.raises(ValueError, match="model='infomx' is not a familiarity model; choose one of"):
        make_model("infomx")
    with pytest.raises(ValueError, match="infomax has no option 'rate'; its options are: learning_rate"):
        make_model("infomax", rate=1)
    with pytest.raises(ValueError, match="window=3 must lie in min_window..max_window"):
        SequenceMemory(window=3)
    with pytest.raises(ValueError, match="policy='grow'"):
        SequenceMemory(policy="grow")
    with pytest.raises(ValueError, match="active_fraction=0"):
        MushroomBody(active_fraction=0)
    assert set(MODELS) == {"perfect_memory", "sequence_memory", "infomax", "mushroom_body", "fourier"}
    assert InfoMax(learning_rate=0.01).label() == "infomax(learning_rate=0.01)"


def test_tracker_config_is_checked_once_and_round_trips():
    from scenefam.tracking import LearningWalk

    config = scenefam.TrackerConfig(model=SequenceMemory(policy="adaptive"), learning_walk=LearningWalk(0.4, 8))
    assert scenefam.TrackerConfig.from_dict(config.to_dict()) == config
    for bad, words in (
        ({"divisor": 1.5}, "divisor=1.5 must be at least 2"),
        ({"divisor": float("inf")}, "divisor=inf must be at least 2 and finite"),
        ({"interval_deg": 7}, "interval_deg=7 must be a whole number of degrees that divides 360"),
        ({"max_steps": 10**9}, "max_steps=1000000000 is out of range; allowed: 1..100000"),
        ({"views": 6}, "views=6 is out of range"),
        ({"heading_policy": "north"}, "heading_policy='north' is not allowed"),
        ({"model": "infomax"}, "model must be a FamiliarityModel"),
    ):
        with pytest.raises((TypeError, ValueError), match=words):
            scenefam.TrackerConfig(**bad)
    with pytest.raises(ValueError, match="radius_m=0"):
        LearningWalk(radius_m=0)


def test_threshold_goes_through_the_model(views):
    learned = InfoMax().learn(views, geometry="polar")
    floor = learned.scores(views).mean()  # its training views score above 0
    assert floor > 0 and learned.floor == pytest.approx(floor)
    other = np.ascontiguousarray(views[:, ::-1])
    mean = learned.scores(other).mean()
    assert familiarity_threshold(other, learned, divisor=4) == pytest.approx(floor + (mean - floor) / 4)
    pm = familiarity_threshold(views, views[:3], divisor=2)
    assert pm == familiarity_threshold(views, PerfectMemory().learn(views[:3], geometry="polar"), divisor=2)


def test_learning_walk_faces_the_goal_from_round_it():
    from scenefam.tracking import LearningWalk, learning_walk_route, route_from_waypoints

    lat = scenefam.Lattice.rectangle(20, 20)
    route = route_from_waypoints(lat, [(3, 3), (10, 10)])
    walk = learning_walk_route(lat, route, LearningWalk(radius_m=0.5, views=8))
    goal = lat.xy[route.nodes[-1]]
    assert len(walk) == 8
    for node, bearing in zip(walk.nodes, walk.bearings_deg):
        dx, dy = goal - lat.xy[node]
        assert abs((np.degrees(np.arctan2(dx, dy)) - bearing + 180) % 360 - 180) <= 0.5
        assert abs(np.hypot(dx, dy) - 0.5) < lat.pitch


@pytest.fixture(scope="module")
def lab_route_views():
    """Rendered lab views at 20 px: 31 along a route by the cabinets, facing north (the
    training views), and those 1 m east of them, facing north too."""
    import worlds
    from sim.agents.sources import standing_room
    from sim.render.camera import PanoramaCamera
    from sim.render.live import LiveWorld

    lab = worlds.load_world("lab")
    config = scenefam.SensorConfig(resolution=20, levels=10)
    ys = 1.6 + 0.127 * np.arange(31)
    free = standing_room(lab)
    off = [(2.45, y) for y in ys if free((2.45, y))]
    assert len(off) >= 20
    with LiveWorld(lab, camera=PanoramaCamera(face_size=48, width=180, height=48)) as live:
        route = np.stack([live.view(1.45, y, 0.0, config) for y in ys])
        away = np.stack([live.view(x, y, 0.0, config) for x, y in off])
    return route, away


def _auc(positive: np.ndarray, negative: np.ndarray) -> float:
    """P(a route view scores lower than an off-route one), ties counting half."""
    lower = (positive[:, None] < negative[None, :]).mean()
    tied = (positive[:, None] == negative[None, :]).mean()
    return float(lower + 0.5 * tied)


@pytest.mark.render
@pytest.mark.parametrize("model", [m() for m in MODELS.values()], ids=lambda m: m.name)
def test_trained_on_a_lab_route_a_model_knows_its_route(model, lab_route_views):
    """ROC AUC >= 0.9: the training views, searched over turns, against views 1 m off the route."""
    route, away = lab_route_views
    learned = model.learn(route, geometry="polar")
    own = learned.search(route, interval_deg=10).familiarity
    other = learned.search(away, interval_deg=10).familiarity
    assert _auc(np.asarray(own, float), np.asarray(other, float)) >= 0.9


def test_the_model_says_whether_its_table_is_searched_whole(views):
    """The cache decision is the model's (``Learned.table_digest``): the sim side names no model."""
    import ast
    from pathlib import Path

    learned = {name: make_model(name).learn(views, geometry="polar") for name in MODELS}
    whole = {name for name, state in learned.items() if state.table_digest() is not None}
    assert whole == {"perfect_memory"}  # its table is the quiver map; a sequence's needs the agent's context
    other = make_model("perfect_memory").learn(views[::-1], geometry="polar")
    assert other.table_digest() != learned["perfect_memory"].table_digest()  # the memory's own bytes
    assert (
        make_model("perfect_memory").learn(views, geometry="polar").table_digest()
        == learned["perfect_memory"].table_digest()
    )
    named = [
        f"{path}:{node.lineno}"
        for path in sorted((Path(__file__).resolve().parents[1] / "sim").rglob("*.py"))
        for node in ast.walk(ast.parse(path.read_text()))
        if isinstance(node, ast.ImportFrom) and node.module == "scenefam.models.perfect"
    ]
    assert named == []
