"""Familiarity-model benchmark: per model, learning (views/s) and scoring every rotation of a
batch of views (views/s, all rotations at the interval), scenefam's path beside a naive numpy
formulation of the same model on the same data in the same process, with medians and the
ratio; the two are checked to agree before any time is reported.

Naive formulations: perfect and sequence memory turn each view one angle at a time and take
SAD against each memory view in a Python loop; InfoMax scores one turned view at a time and
learns with the full (I - (y + u) u^T) W product; the mushroom body sums each cell's pixels
with numpy indexing in integers and sorts the cells of each turned view; the Fourier baseline
(which searches no rotations) compares each ring's harmonic amplitudes against each memory
view in Python loops.

Run: .venv/bin/python benchmarks/bench_models.py [--resolution 20] [--repeats 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from bench_sad import timed  # the same timer: a warm-up call, then the median of the repeats

import scenefam
from scenefam.models import FourierAmplitude, InfoMax, MushroomBody, PerfectMemory, SequenceMemory
from scenefam.models.fourier import ring_samples
from scenefam.models.infomax import initial_weights, standardise


def turned(views, angles):
    return scenefam.rotations(views, angles, geometry="polar")


def naive_pm_scores(memory, views, angles):
    out = np.empty((len(views), len(angles)))
    for i, v in enumerate(views):
        for k, a in enumerate(angles):
            t = scenefam.rotate(v, a, geometry="polar").astype(np.int32)
            out[i, k] = min(int(np.abs(t - m.astype(np.int32)).sum()) for m in memory)
    return out


def naive_infomax_learn(memory, model):
    pixels = np.flatnonzero(scenefam.circular_mask(memory.shape[1]).reshape(-1))
    w = initial_weights(pixels.size, pixels.size, seed=model.seed)
    for x in standardise(memory.reshape(len(memory), -1)[:, pixels]):
        u = w @ x
        w = w + model.learning_rate / w.size * (
            (np.eye(len(u)) - np.outer(np.tanh(u) + u, u)) @ w
        )  # BoB's rate / (N M)
    return w


def naive_infomax_scores(learned, views, angles):
    out = np.empty((len(views), len(angles)))
    for i, v in enumerate(views):
        for k, a in enumerate(angles):
            x = standardise(scenefam.rotate(v, a, geometry="polar").reshape(1, -1)[:, learned.pixels])[0]
            out[i, k] = np.abs(learned.weights @ x).sum()
    return out


def naive_mb_scores(learned, views, angles):
    out = np.empty((len(views), len(angles)))
    for i, v in enumerate(views):
        for k, a in enumerate(angles):
            x = scenefam.rotate(v, a, geometry="polar").reshape(-1)[learned.pixels].astype(np.int64)
            drive = x[learned.connections].sum(axis=1)
            active = np.argsort(-drive, kind="stable")[: learned.k]
            out[i, k] = learned.weights[active].sum()
    return out


def naive_mb_learn(memory, model):
    learned = model.learn(memory[:1], geometry="polar")  # for its connections and pixels
    weights = np.ones(model.kenyon_cells)
    for v in memory:
        x = v.reshape(-1)[learned.pixels].astype(np.int64)
        active = np.argsort(-x[learned.connections].sum(axis=1), kind="stable")[: learned.k]
        weights[active] *= 1.0 - model.depression
    return weights


def naive_fourier_scores(learned, views):
    """Per view, per memory view: ring by ring, the harmonics' amplitudes compared one at a time."""
    rings = ring_samples(views, "polar")
    memory_rings = ring_samples(learned.training_views, "polar")
    k = learned.model.harmonics + 1
    out = np.empty(len(views))
    for i, v in enumerate(rings):
        best = np.inf
        for m in memory_rings:
            total = 0.0
            for ring_v, ring_m in zip(v, m):
                total += np.abs(np.abs(np.fft.rfft(ring_v))[:k] - np.abs(np.fft.rfft(ring_m))[:k]).sum()
            best = min(best, total)
        out[i] = best
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--resolution", type=int, default=20)
    parser.add_argument("--memory", type=int, default=60, help="training views")
    parser.add_argument("--views", type=int, default=8, help="views scored")
    parser.add_argument("--interval", type=float, default=2.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    n = args.resolution
    mask = scenefam.circular_mask(n)
    memory = (rng.integers(0, 10, (args.memory, n, n), dtype=np.uint8) * mask).astype(np.uint8)
    views = (rng.integers(0, 10, (args.views, n, n), dtype=np.uint8) * mask).astype(np.uint8)
    angles = scenefam.angles_for_interval(args.interval)
    rows = []

    def report(model, what, count, fast, naive, agree):
        (t_fast, a), (t_naive, b) = fast, naive
        assert agree(a, b), f"{model} {what}: the fast and naive results differ"
        rows.append(
            {
                "model": model,
                "task": what,
                "fast_per_s": count / t_fast,
                "naive_per_s": count / t_naive,
                "ratio": t_naive / t_fast,
            }
        )
        print(
            f"{model:16s} {what:8s} ours {count / t_fast:10.1f} views/s   naive {count / t_naive:10.1f} views/s"
            f"   ratio {t_naive / t_fast:7.1f}x",
            flush=True,
        )

    close = lambda a, b: np.allclose(a, b, rtol=0, atol=1e-6)  # noqa: E731
    print(f"{n} x {n} polar views, {args.memory} training views, {len(angles)} rotations, median of {args.repeats}")
    for model in (PerfectMemory(), SequenceMemory()):
        learned = model.learn(memory, geometry="polar")
        report(
            model.name,
            "score",
            len(views),
            timed(lambda: learned.rotation_scores(views, angles), args.repeats),
            timed(lambda: naive_pm_scores(memory, views, angles), 1),
            close,
        )
    im = InfoMax()
    report(
        "infomax",
        "learn",
        len(memory),
        timed(lambda: im.learn(memory, geometry="polar").weights, args.repeats),
        timed(lambda: naive_infomax_learn(memory, im), 1),
        lambda a, b: np.allclose(a, b, rtol=0, atol=1e-9),
    )
    learned = im.learn(memory, geometry="polar")
    report(
        "infomax",
        "score",
        len(views),
        timed(lambda: learned.rotation_scores(views, angles), args.repeats),
        timed(lambda: naive_infomax_scores(learned, views, angles), 1),
        close,
    )
    mb = MushroomBody()
    report(
        "mushroom_body",
        "learn",
        len(memory),
        timed(lambda: mb.learn(memory, geometry="polar").weights, args.repeats),
        timed(lambda: naive_mb_learn(memory, mb), 1),
        np.array_equal,
    )
    learned = mb.learn(memory, geometry="polar")
    report(
        "mushroom_body",
        "score",
        len(views),
        timed(lambda: learned.rotation_scores(views, angles), args.repeats),
        timed(lambda: naive_mb_scores(learned, views, angles), 1),
        close,
    )
    fa = FourierAmplitude()
    learned = fa.learn(memory, geometry="polar")
    report(
        "fourier",
        "search",
        len(views),
        timed(lambda: learned.search(views, interval_deg=args.interval).familiarity, args.repeats),
        timed(lambda: naive_fourier_scores(learned, views), 1),
        close,
    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"resolution": n, "rotations": len(angles), "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
