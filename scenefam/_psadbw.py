"""SAD kernels built on the x86 ``psadbw`` instruction (AVX-512BW or AVX2), via numba.

The inner loop is emitted as LLVM IR so that it reaches ``vpsadbw`` directly: a register
tile of ``rows_a x rows_b`` accumulators reuses every loaded chunk several times, which is
what lifts the kernel from load-bound to instruction-bound.
"""

from __future__ import annotations

import numba
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

_INTRINSIC_NAMES = {64: "llvm.x86.avx512.psad.bw.512", 32: "llvm.x86.avx2.psad.bw"}


def _make_tile(width: int, rows_a: int, rows_b: int):
    """An intrinsic ``tile(a, b, i0, j0, out)``: out[i0+r, j0+c] = SAD(a[i0+r], b[j0+c]).

    Rows are processed in chunks of ``width`` bytes; the last partial chunk is read as the
    final ``width`` bytes of the row with the already-counted leading bytes masked to zero
    in both operands, so no row needs padding and no read leaves the row. Requires
    ``a.shape[1] >= width``.
    """
    lanes = width // 8

    @intrinsic
    def tile(typingctx, a, b, i0, j0, out):
        sig = types.void(a, b, i0, j0, out)

        def codegen(context, builder, signature, args):
            # LLVM types are made here, not closed over: they gain cached state once used,
            # which would change how the intrinsic pickles (see the uuid below).
            vec_t = ir.VectorType(ir.IntType(8), width)
            acc_t = ir.VectorType(ir.IntType(64), lanes)
            a_ty, b_ty, _, _, out_ty = signature.args
            arr_a = context.make_array(a_ty)(context, builder, args[0])
            arr_b = context.make_array(b_ty)(context, builder, args[1])
            arr_o = context.make_array(out_ty)(context, builder, args[4])
            i0v, j0v = args[2], args[3]
            intp = context.get_value_type(types.intp)
            shape_a = cgutils.unpack_tuple(builder, arr_a.shape)
            n_bytes = shape_a[1]
            fn = cgutils.get_or_insert_function(
                builder.module, ir.FunctionType(acc_t, [vec_t, vec_t]), _INTRINSIC_NAMES[width]
            )

            def row_ptr(arr, ty, row):
                return cgutils.get_item_pointer2(
                    context,
                    builder,
                    data=arr.data,
                    shape=cgutils.unpack_tuple(builder, arr.shape),
                    strides=cgutils.unpack_tuple(builder, arr.strides),
                    layout=ty.layout,
                    inds=[row, ir.Constant(intp, 0)],
                )

            ptrs_a = [row_ptr(arr_a, a_ty, builder.add(i0v, ir.Constant(intp, r))) for r in range(rows_a)]
            ptrs_b = [row_ptr(arr_b, b_ty, builder.add(j0v, ir.Constant(intp, c))) for c in range(rows_b)]
            accs = []
            for _ in range(rows_a * rows_b):
                slot = cgutils.alloca_once(builder, acc_t)
                builder.store(ir.Constant(acc_t, None), slot)
                accs.append(slot)

            def load(ptr, offset):
                p = builder.gep(ptr, [offset])
                return builder.load(builder.bitcast(p, vec_t.as_pointer()), align=1)

            def accumulate(offset, mask=None):
                va = [load(p, offset) for p in ptrs_a]
                vb = [load(p, offset) for p in ptrs_b]
                if mask is not None:
                    va = [builder.and_(v, mask) for v in va]
                    vb = [builder.and_(v, mask) for v in vb]
                for r in range(rows_a):
                    for c in range(rows_b):
                        slot = accs[r * rows_b + c]
                        s = builder.call(fn, [va[r], vb[c]])
                        builder.store(builder.add(builder.load(slot), s), slot)

            w = ir.Constant(intp, width)
            n_full = builder.udiv(n_bytes, w)
            tail = builder.urem(n_bytes, w)
            with cgutils.for_range(builder, n_full) as loop:
                accumulate(builder.mul(loop.index, w))
            with builder.if_then(builder.icmp_unsigned("!=", tail, ir.Constant(intp, 0))):
                # Byte k of the final window is new iff k >= width - tail.
                iota = ir.Constant(ir.VectorType(intp, width), [ir.Constant(intp, k) for k in range(width)])
                first_new = builder.sub(w, tail)
                splat = builder.insert_element(
                    ir.Constant(ir.VectorType(intp, width), None), first_new, ir.Constant(ir.IntType(32), 0)
                )
                splat = builder.shuffle_vector(
                    splat,
                    ir.Constant(ir.VectorType(intp, width), None),
                    ir.Constant(ir.VectorType(ir.IntType(32), width), [0] * width),
                )
                keep = builder.icmp_unsigned(">=", iota, splat)
                mask = builder.sext(keep, vec_t)
                accumulate(builder.sub(n_bytes, w), mask)

            out_t = context.get_value_type(out_ty.dtype)
            for r in range(rows_a):
                for c in range(rows_b):
                    acc = builder.load(accs[r * rows_b + c])
                    total = builder.extract_element(acc, ir.Constant(ir.IntType(32), 0))
                    for k in range(1, lanes):
                        total = builder.add(total, builder.extract_element(acc, ir.Constant(ir.IntType(32), k)))
                    ptr = cgutils.get_item_pointer2(
                        context,
                        builder,
                        data=arr_o.data,
                        shape=cgutils.unpack_tuple(builder, arr_o.shape),
                        strides=cgutils.unpack_tuple(builder, arr_o.strides),
                        layout=out_ty.layout,
                        inds=[builder.add(i0v, ir.Constant(intp, r)), builder.add(j0v, ir.Constant(intp, c))],
                    )
                    builder.store(builder.trunc(total, out_t) if out_t.width < 64 else total, ptr)
            return context.get_dummy_value()

        return sig, codegen

    # numba keys its on-disk cache by the pickled closure of the kernel, and an intrinsic
    # pickles as its uuid, random per process unless set: a fixed one lets the cache hit.
    tile._set_uuid(f"scenefam._psadbw.tile-{width}-{rows_a}x{rows_b}")
    return tile


def make_sad_kernel(width: int, rows_a: int = 2):
    """A parallel kernel ``kernel(a, b, out, block_rows, symmetric, n_threads)`` writing
    SAD(a[i], b[j]) to out[i, j], cached on disk by numba.

    ``b`` is walked in blocks that stay resident in L2 while every row pair of ``a`` passes
    over them. Work items (block, row pair) are dealt to threads cyclically, which balances
    both the triangular all-vs-all case and a handful of queries against a large set. With
    ``symmetric`` (``a is b``) only tiles touching the upper triangle are computed and the
    rest is mirrored.
    """
    ra = rows_a
    t24, t14 = _make_tile(width, ra, 4), _make_tile(width, 1, 4)
    t21, t11 = _make_tile(width, ra, 1), _make_tile(width, 1, 1)

    # n_threads comes from the caller: numba.get_num_threads() inside would make the kernel
    # uncacheable (it is a ctypes pointer, a "dynamic global").
    @numba.njit(parallel=True, nogil=True, cache=True)
    def kernel(a, b, out, block_rows, symmetric, n_threads):
        m, n = a.shape[0], b.shape[0]
        n_pairs = (m + ra - 1) // ra
        n_blocks = (n + block_rows - 1) // block_rows
        # Whole blocks per task when there are enough of them, so each block of b is read
        # from memory by one thread only; otherwise split blocks by row pair.
        group = n_pairs if n_blocks >= 4 * n_threads else 1
        n_groups = (n_pairs + group - 1) // group
        n_tasks = n_groups * n_blocks
        for tid in numba.prange(n_threads):
            for task in range(tid, n_tasks, n_threads):
                j_start = (task // n_groups) * block_rows
                j_stop = min(j_start + block_rows, n)
                p_start = (task % n_groups) * group
                for pair in range(p_start, min(p_start + group, n_pairs)):
                    i0 = pair * ra
                    if symmetric and j_stop <= i0:
                        break
                    j0 = j_start
                    if symmetric:
                        j0 = max(j_start, i0 - i0 % 4)
                    if i0 + ra <= m:
                        j = j0
                        while j + 4 <= j_stop:
                            t24(a, b, i0, j, out)
                            j += 4
                        while j < j_stop:
                            t21(a, b, i0, j, out)
                            j += 1
                    else:
                        for i in range(i0, m):
                            j = j0
                            while j + 4 <= j_stop:
                                t14(a, b, i, j, out)
                                j += 4
                            while j < j_stop:
                                t11(a, b, i, j, out)
                                j += 1
        if symmetric:
            for i in numba.prange(m):
                for j in range(i):
                    out[i, j] = out[j, i]

    return kernel
