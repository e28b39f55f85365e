"""The compiled Gauss-Legendre step (``floquet_kernels.c``, and ``first_order.c`` for
first-order systems), loaded through ctypes.

A Gauss step of the 6-DOF model is one 48 x 48 stage solve with 12 right-hand sides,
and numpy spends more on calling LAPACK for such small matrices (and on the assembly
around it) than on the arithmetic. The C twin assembles the stage matrix, eliminates
with partial pivoting (as LAPACK's ``dgesv``) and forms the step matrix in one pass per
step, compiled once with ``-O3 -march=native`` into the cache of
:mod:`enginemount.native.build`. Without a compiler (or with ``ENGINEMOUNT_COMPILE=0``),
:func:`segments_kernel` returns None and :mod:`enginemount.monodromy.integrators.gauss`
keeps its numpy step; the two
agree to round-off (tested), not bit for bit (different summation order, FMA). On one
machine every executor runs the same binary, so results do not depend on the executor.

This is the lowest layer: the method's numbers (the Butcher tableau) come in as an
argument, packed by the caller, so nothing here imports the integrators.

Every call goes through :func:`~enginemount.native.build.call_with_arrays`, which holds
each array (a workspace made for the call included) until C returns; each workspace is
bound to a name before the call as well, for the reader. The callers check dtypes and
shapes before.
"""

from __future__ import annotations

import ctypes
from functools import cache

import numpy as np

from enginemount.native.build import call_with_arrays, load_package_library

__all__ = ["segments_kernel", "trace_kernel", "mass_screen_kernel", "peaks_kernel", "FLAGS"]

#: Compiler flags of the kernel (the cache key includes the CPU's features).
FLAGS = ("-O3", "-march=native", "-shared", "-fPIC")


@cache
def _library():
    lib = load_package_library("floquet_kernels", FLAGS)
    if lib is None:
        return None
    P, I = ctypes.c_void_p, ctypes.c_int
    lib.gauss_steps.restype = I
    lib.gauss_steps.argtypes = [I, I, I, I, P, P, I, P, ctypes.c_double, P, P, P]
    lib.gauss_segments.restype = I
    lib.gauss_segments.argtypes = [I, P, P, I, I, I, P, P, I, P, P, P, P]
    lib.segment_peaks.restype = None
    lib.segment_peaks.argtypes = [I, P, I, P, I, P, P]
    lib.mass_screen.restype = None
    lib.mass_screen.argtypes = [I, I, P, I, P, P, P]
    lib.trace_md.restype = I
    lib.trace_md.argtypes = [I, I, P, I, P, P]
    return lib


def _check(C: np.ndarray, n: int, s: int = 1) -> None:
    if not (C.flags.c_contiguous and C.dtype == np.float64 and C.ndim == 2
            and C.shape[1] >= 3 * n * n and C.shape[0] % s == 0):
        raise ValueError("the coefficient buffer must be C-contiguous float64 of "
                         "shape (B * s, >= 3 n^2)")


def _stages(size: int) -> int:
    """``s`` of a packed tableau of ``2 s^2 + 3 s`` entries."""
    s = int(round((-3 + (9 + 8 * size) ** 0.5) / 4))
    if 2 * s * s + 3 * s != size:
        raise ValueError(f"a packed tableau has 2 s^2 + 3 s entries, got {size}")
    return s


@cache
def _first_order_library():
    lib = load_package_library("first_order", FLAGS)
    if lib is None:
        return None
    P, I = ctypes.c_void_p, ctypes.c_int
    lib.gauss_first_segments.restype = I
    lib.gauss_first_segments.argtypes = [I, P, P, I, I, I, P, P, I, P, P, P, P]
    return lib


@cache
def segments_kernel():
    """``segments(C, tableau, steps, h, X, dofs=None, peak=None, first=False) -> bad``, or
    None without a compiler.

    ``tableau``: the ``s``-stage method packed as ``[A, A^2, c, bA, b]`` (float64,
    ``2 s^2 + 3 s`` entries, C-contiguous); ``n`` is ``X.shape[1] // 2``. Several
    monodromies in one call: segment ``g`` has ``steps[g]`` steps of length ``h[g]``
    on the next ``steps[g] * s`` rows of ``C`` (row ``b s + i`` the flattened
    ``[M, D, K, ...]`` at node ``i`` of step ``b``; C-contiguous float64), and its
    product ``X[g]`` (``X`` C-contiguous of shape ``(G, 2n, 2n)``) is updated in place.
    ``dofs``: take the steps for these DOFs only (a group whose equations do not
    involve the other DOFs), updating the rows ``[dofs, n + dofs]`` of each ``X[g]``.
    ``peak`` (float64, ``(G,)``, in/out): raised to the largest sum of squares of those
    rows of ``X[g]`` after any step (the running product's size).
    ``first``: the first-order system ``M x' + D x = 0`` (``K`` not read), state ``x``:
    ``X`` of shape ``(G, n, n)``, rows ``dofs`` updated.
    Returns 0, or the 1-based index (over all segments) of the first step with an
    exactly zero pivot.
    """
    lib, first_lib = _library(), _first_order_library()
    if lib is None or first_lib is None:
        return None

    def segments(C, tableau, steps, h, X, dofs=None, peak=None, first=False):
        s = _stages(tableau.size)
        m = X.shape[-1]
        n = m if first else m // 2
        steps = np.ascontiguousarray(steps, dtype=np.intc)
        h = np.ascontiguousarray(h, dtype=float)
        idx = np.ascontiguousarray(np.arange(n) if dofs is None else dofs, dtype=np.intc)
        _check(C, n, s)
        if C.shape[0] != int(steps.sum()) * s or X.shape != (steps.size, m, m) \
                or not X.flags.c_contiguous or h.shape != steps.shape \
                or not (idx.size and idx.min() >= 0 and idx.max() < n) \
                or not (tableau.dtype == np.float64 and tableau.flags.c_contiguous
                        and tableau.size == 2 * s * s + 3 * s):
            raise ValueError("inconsistent segment arrays")
        if peak is None:
            peak = np.zeros(steps.size)
        elif not (peak.dtype == np.float64 and peak.shape == steps.shape):
            raise ValueError("inconsistent peak array")
        nb = idx.size
        N, mb = s * nb, (1 if first else 2) * nb
        work = np.empty(N * (N + mb) + mb * mb + mb * m)
        fun = first_lib.gauss_first_segments if first else lib.gauss_segments
        return int(call_with_arrays(fun, steps.size, steps, h, s, n, nb, idx, C, C.shape[1],
                                    tableau, X, work, peak))

    return segments


@cache
def peaks_kernel():
    """``peaks(C, rows, width) -> (G, width)`` array of ``max |C|`` over each segment's
    rows (``rows[g]`` consecutive rows per segment; NaN where an entry is not finite),
    or None without a compiler."""
    lib = _library()
    if lib is None:
        return None

    def peaks(C, rows, width):
        rows = np.ascontiguousarray(rows, dtype=np.intc)
        if not (C.flags.c_contiguous and C.dtype == np.float64 and C.ndim == 2
                and width <= C.shape[1] and int(rows.sum()) == C.shape[0]):
            raise ValueError("inconsistent peak arrays")
        out = np.empty((rows.size, width))
        work = np.empty(width)
        call_with_arrays(lib.segment_peaks, rows.size, rows, width, C, C.shape[1], out, work)
        return out

    return peaks


@cache
def mass_screen_kernel():
    """``screen(C, n, rtol) -> bool``, or None without a compiler: True when every row's
    ``M`` passes the test of :func:`enginemount.periodic.checks.check_mass` (finite ``[M, D, K,
    F]``, symmetric, Cholesky diagonal ratio above ``rtol``). False means: run the full
    check, which names the problem (or accepts a non-symmetric but regular ``M``)."""
    lib = _library()
    if lib is None:
        return None

    def screen(C, n, rtol=1e-12):
        _check(C, n)
        rows = C.shape[0]
        dmin, dmax = np.empty(rows), np.empty(rows)
        work = np.empty(n * n)
        call_with_arrays(lib.mass_screen, rows, n, C, C.shape[1], dmin, dmax, work)
        if rows == 0:
            return True
        return bool((dmin >= 0).all() and (dmin**2 > rtol * dmax.max() ** 2).all())

    return screen


@cache
def trace_kernel():
    """``trace(C, n) -> (tr(M^-1 D) per row of C, bad)``, or None without a compiler.

    ``bad`` is 0, or ``r + 1`` for the first row whose ``M`` met an exactly zero pivot.
    """
    lib = _library()
    if lib is None:
        return None

    def trace(C, n):
        _check(C, n)
        out = np.zeros(C.shape[0])
        work = np.empty(2 * n * n)
        bad = call_with_arrays(lib.trace_md, C.shape[0], n, C, C.shape[1], out, work)
        return out, int(bad)

    return trace
