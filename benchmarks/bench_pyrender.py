"""pyrender renderer benchmark: panoramas/s with pyrender's stock shader cache (which never
hits under OSMesa) beside scenefam's context-stable cache, same renderer, same poses.

Run: .venv/bin/python benchmarks/bench_pyrender.py [--gl osmesa] [--world lab] [--count 20]
"""

from __future__ import annotations

import argparse
import time

from sim.render.gl import configure_gl


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gl", default="osmesa")
    parser.add_argument("--world", default="lab")
    parser.add_argument("--count", type=int, default=20)
    args = parser.parse_args()
    configure_gl(args.gl)
    import pyrender

    import worlds
    from sim.render.pyrender_renderer import PyrenderRenderer

    renderer = PyrenderRenderer(worlds.load_world(args.world), gl=args.gl)
    ours_cache = renderer._renderer._renderer._program_cache
    stock_cache = pyrender.shader_program.ShaderProgramCache()
    rates = {}
    for name, cache in (
        ("stock cache", stock_cache),
        ("scenefam cache", ours_cache),
        ("stock cache again", stock_cache),
    ):
        renderer._renderer._renderer._program_cache = cache
        renderer.panorama(3.0, 3.0, 0.0)
        start = time.perf_counter()
        for k in range(args.count):
            renderer.panorama(3.0, 2.0 + 0.05 * k, 0.0)
        rates[name] = args.count / (time.perf_counter() - start)
        print(f"{name:18s} {rates[name]:6.1f} panoramas/s")
    print(
        f"ratio scenefam/stock: {rates['scenefam cache'] / min(rates['stock cache'], rates['stock cache again']):.1f}x"
    )
    renderer.close()


if __name__ == "__main__":
    main()
