"""Coefficient rows straight from a compiled twin's C entry point (``rows.c``).

CasADi's mapped call of a compiled twin (:mod:`enginemount.native.build`) costs more around
the evaluation than the evaluation itself for the 6-DOF paper model (0.25 us of
0.33 us per sample): padding to bucket sizes, then a numpy fill and scatter into the
``[M, D, K, F]`` rows, and a copy of the parameter vector per sample when the samples
belong to different systems. :func:`row_sampler` calls the same compiled function on
the same inputs from a small C loop that writes each row in place, so the values are
bit-identical to the mapped call (tested). None when there is no compiler or the
Function has no twin: :class:`~enginemount.periodic.sampling.CoefficientSampler` then keeps
CasADi's mapped call.
"""

from __future__ import annotations

import ctypes
from functools import cache

import numpy as np

from enginemount.native.build import Twin, call_with_arrays, load_package_library
from enginemount.native.build import address as _address

__all__ = ["row_sampler", "RowSampler"]

_FLAGS = ("-O2", "-shared", "-fPIC")


@cache
def _driver():
    lib = load_package_library("rows", _FLAGS)
    if lib is None:
        return None
    P, I64 = ctypes.c_void_p, ctypes.c_int64
    lib.sample_rows.restype = ctypes.c_int
    lib.sample_rows.argtypes = [P, I64, P, P, P, P, I64, P]
    return lib


class RowSampler:
    """Evaluates one compiled twin into coefficient rows (see :func:`row_sampler`).

    Fetching an array's address costs about 1 us in Python, more than a sample, so the
    work arrays' addresses are packed once into a context array, and calls of one
    system with at most :attr:`STAGE` samples (``PeriodicSystem.evaluate`` in an
    adaptive integrator's right-hand side) go through staging buffers whose addresses
    are fixed too. Every buffer behind a raw address (the work arrays, the context, the
    staging buffers) is an attribute of the sampler, so it lives as long as the sampler;
    a caller's arrays go through :func:`~enginemount.native.build.call_with_arrays`,
    which holds them until the call returns.
    """

    #: Largest call (samples of one system) that goes through the staging buffers.
    STAGE = 64

    def __init__(self, driver, fun_address: int, sizes, positions: np.ndarray,
                 n_packed: int, n_p: int, width: int, keep):
        self._driver, self._keep = driver, keep      # the twin's library stays loaded
        sz_arg, sz_res, sz_iw, sz_w = sizes
        self._arrays = (
            np.ascontiguousarray(positions, dtype=np.int64),
            np.zeros(max(2, sz_arg), dtype=np.uintp), np.zeros(max(1, sz_res), dtype=np.uintp),
            np.zeros(max(1, sz_iw), dtype=np.int64), np.zeros(max(1, sz_w)),
            np.zeros(max(1, n_packed)))
        self._ctx = np.array([fun_address, n_p, n_packed, *map(_address, self._arrays)],
                             dtype=np.uint64)
        self.n_packed, self.n_p, self.width = n_packed, n_p, width
        self._stage = (np.zeros(self.STAGE), np.zeros(self.STAGE, dtype=np.int64),
                       np.zeros(n_p), np.zeros(width), np.zeros((self.STAGE, width)))
        self._stage_at = tuple(map(_address, self._stage))
        self._ctx_at = _address(self._ctx)

    def __call__(self, t: np.ndarray, which: np.ndarray, P: np.ndarray, C: np.ndarray,
                 out: np.ndarray) -> np.ndarray:
        """Row ``i`` of ``out`` (m, width; C-contiguous float64): row ``which[i]`` of
        the constant rows ``C`` (G, width) with the packed values of the twin at
        ``(t[i], P[which[i]])`` (``P`` of shape (G, n_p)) scattered into it."""
        t = np.ascontiguousarray(t, dtype=float)
        which = np.ascontiguousarray(which, dtype=np.int64)
        P = np.ascontiguousarray(P, dtype=float)
        C = np.ascontiguousarray(C, dtype=float)
        m = t.size
        if not (out.flags.c_contiguous and out.dtype == np.float64
                and out.shape == (m, self.width) and which.size == m
                and C.shape[1] == self.width and P.shape[1] == self.n_p):
            raise ValueError("row_sampler: inconsistent buffer shapes")
        if m and not (0 <= which.min() and which.max() < min(len(P), len(C))):
            raise ValueError("row_sampler: `which` names a row beyond P or C")
        self._raise(call_with_arrays(self._driver.sample_rows, self._ctx, m, t, which, P, C,
                                     self.width, out))
        return out

    def single(self, t: np.ndarray, p: np.ndarray, c: np.ndarray,
               out: np.ndarray) -> np.ndarray:
        """The rows of one system: parameters ``p`` (n_p,), constant row ``c``
        (width,), times ``t`` (m,), into ``out`` (m, width)."""
        m = t.size
        if m > self.STAGE or not out.flags.c_contiguous:
            return self(t, np.zeros(m, dtype=np.int64), np.reshape(p, (1, -1)),
                        np.reshape(c, (1, -1)), out)
        ts, _, ps, cs, outs = self._stage
        ts[:m] = t
        ps[:] = p
        cs[:] = c
        at = self._stage_at
        self._run(m, at[0], at[1], at[2], at[3], at[4])
        out[...] = outs[:m]
        return out

    def _run(self, m, t, which, P, C, out):
        # raw addresses: only of the staging buffers, which self holds
        self._raise(self._driver.sample_rows(self._ctx_at, m, t, which, P, C, self.width, out))

    @staticmethod
    def _raise(bad: int) -> None:
        if bad:
            raise RuntimeError(f"compiled coefficient function failed at sample {bad - 1}")


def row_sampler(twin: Twin, positions: np.ndarray, n_packed: int, n_p: int,
                width: int) -> RowSampler | None:
    """A :class:`RowSampler` for a twin from :func:`enginemount.native.build.compile_twin`
    (inputs ``t`` and ``p`` of ``n_p``, one output of ``n_packed``; rows ``width``
    wide), or None."""
    driver = _driver()
    if driver is None:
        return None
    path, name = twin.library, twin.entry
    try:
        lib = ctypes.CDLL(str(path))
        entry = getattr(lib, name)
        work = getattr(lib, f"{name}_work")
    except (OSError, AttributeError):
        return None
    LL = ctypes.c_longlong
    sizes = [LL(0) for _ in range(4)]
    work.restype = ctypes.c_int
    if work(*(ctypes.byref(x) for x in sizes)):
        return None
    address = ctypes.cast(entry, ctypes.c_void_p).value
    return RowSampler(driver, address, [int(x.value) for x in sizes], positions,
                      n_packed, n_p, width, keep=lib)
