"""Lens remap benchmark: cv2.remap (INTER_LINEAR, float maps), which images every view, beside a
precomputed gather that gives its bytes, in the same process: whether a gather is faster.

OpenCV 5's linear remap of 8-bit images interpolates in float32 with fused multiply-adds (its
vector path: v0 = fma(ax, p01 - p00, p00), v1 = fma(ax, p11 - p10, p10), v = fma(ay, v1 - v0, v0),
rounded to nearest even), and its scalar tail does the same without fusing; the two differ in
about 1 pixel in 10^5. The gather below precomputes each output pixel's source offset and its two
fractions once per map (12 bytes a pixel, against cv2's 8 bytes of map) and evaluates the fused
form in float64, which is exact for the first two products and rounds the third once more.

Run: .venv/bin/python benchmarks/bench_remap.py [--repeats 5] [--calls 300]
"""

from __future__ import annotations

import argparse
import statistics
import time

import cv2
import numba
import numpy as np

from scenefam.lens import _lens, _polar_map


@numba.njit(nogil=True, cache=True)
def gather(src, base, ax, ay, out):
    """The remap as a gather over ``src`` padded by one wrapped row and column."""
    rows, cols = src.shape
    step = cols + 1
    pad = np.empty((rows + 1) * step, np.float32)
    for r in range(rows + 1):
        for c in range(step):
            pad[r * step + c] = src[r % rows, c % cols]
    flat = out.ravel()
    for k in range(flat.size):
        b = base[k]
        if b < 0:  # outside the lens's donut
            flat[k] = 0
            continue
        p00, p01, p10, p11 = pad[b], pad[b + 1], pad[b + step], pad[b + step + 1]
        a = np.float64(ax[k])
        v0 = np.float32(a * (p01 - p00) + p00)
        v1 = np.float32(a * (p11 - p10) + p10)
        v = np.rint(np.float32(np.float64(ay[k]) * np.float32(v1 - v0) + v0))
        flat[k] = 0 if v < 0 else (255 if v > 255 else np.uint8(v))
    return out


def prepared(map_col, map_row, outside, rows: int, cols: int):
    """Each output pixel's offset into the padded source (-1 outside) and its two fractions."""
    fx, fy = np.floor(map_col), np.floor(map_row)
    base = ((fy.astype(np.int64) % rows) * (cols + 1) + fx.astype(np.int64) % cols).astype(np.int32)
    base[outside] = -1
    return base.ravel(), (map_col - fx).astype(np.float32).ravel(), (map_row - fy).astype(np.float32).ravel()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--calls", type=int, default=300)
    args = parser.parse_args()
    rows, cols = 128, 512
    rng = np.random.default_rng(0)
    print(f"cv2 {cv2.__version__}, numba {numba.__version__}; {rows}x{cols} panoramas, the Bloggie lens")
    for size in (40, 100, 400):
        map_col, map_row, outside = _polar_map(size, rows, cols, _lens("bloggie"), (-30.0, 30.0))
        base, ax, ay = prepared(map_col, map_row, outside, rows, cols)
        out = np.empty((size, size), np.uint8)
        differ = 0
        for _ in range(20):
            pano = rng.integers(0, 256, (rows, cols), dtype=np.uint8)
            ref = cv2.remap(pano, map_col, map_row, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
            ref[outside] = 0
            differ += int(np.count_nonzero(gather(pano, base, ax, ay, out) != ref))
        pano = rng.integers(0, 256, (rows, cols), dtype=np.uint8)

        def with_cv2():
            image = cv2.remap(pano, map_col, map_row, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
            image[outside] = 0
            return image

        times: dict[str, list[float]] = {"cv2.remap": [], "gather": []}
        for _ in range(args.repeats):  # interleaved, so drift hits both alike
            for name, call in (("cv2.remap", with_cv2), ("gather", lambda: gather(pano, base, ax, ay, out))):
                start = time.perf_counter()
                for _ in range(args.calls):
                    call()
                times[name].append((time.perf_counter() - start) / args.calls * 1e3)
        cv, ours = (statistics.median(times[k]) for k in ("cv2.remap", "gather"))
        print(
            f"{size:4d} px: cv2.remap {cv:.4f} ms, gather {ours:.4f} ms (cv2 / gather {cv / ours:.2f}x); "
            f"{differ} of {20 * size * size:,} pixels differ"
        )


if __name__ == "__main__":
    main()
