"""Coefficient rows straight from a compiled twin's C entry point (``sample_kernel.c``).

CasADi's mapped call of a compiled twin (:mod:`enginemount.compiled`) costs more around
the evaluation than the evaluation itself for the 6-DOF paper model (0.25 us of
0.33 us per sample): padding to bucket sizes, then a numpy fill and scatter into the
``[M, D, K, F]`` rows, and a copy of the parameter vector per sample when the samples
belong to different systems. :func:`row_sampler` calls the same compiled function on
the same inputs from a small C loop that writes each row in place, so the values are
bit-identical to the mapped call (tested). None when there is no compiler or the
Function has no twin: :class:`~enginemount.evaluator.CoefficientSampler` then keeps
CasADi's mapped call.
"""

from __future__ import annotations

import ctypes
from functools import cache
from importlib import resources

import casadi as ca
import numpy as np

from .compiled import build_library, library_of

__all__ = ["row_sampler"]

_FLAGS = ("-O2", "-shared", "-fPIC")


@cache
def _driver():
    source = resources.files("enginemount").joinpath("sample_kernel.c").read_text()
    path = build_library("sample_kernel", source, _FLAGS)
    if path is None:
        return None
    try:
        lib = ctypes.CDLL(str(path))
    except OSError:
        return None
    P = ctypes.c_void_p
    lib.sample_rows.restype = ctypes.c_int
    lib.sample_rows.argtypes = [P, ctypes.c_int64, P, P, P, ctypes.c_int64, P,
                                ctypes.c_int64, P, ctypes.c_int64, P, P, P, P, P, P]
    return lib


def _address(a: np.ndarray) -> int:
    return a.__array_interface__["data"][0]


class RowSampler:
    """Evaluates one compiled twin into coefficient rows (see :func:`row_sampler`)."""

    def __init__(self, driver, fun_address: int, sizes, positions: np.ndarray,
                 n_packed: int, n_p: int, keep):
        self._driver, self._fun = driver, fun_address
        self._keep = keep               # the twin's library stays loaded
        sz_arg, sz_res, sz_iw, sz_w = sizes
        self._arg = np.zeros(max(2, sz_arg), dtype=np.uintp)
        self._res = np.zeros(max(1, sz_res), dtype=np.uintp)
        self._iw = np.zeros(max(1, sz_iw), dtype=np.int64)
        self._w = np.zeros(max(1, sz_w))
        self._v = np.zeros(max(1, n_packed))
        self.positions = np.ascontiguousarray(positions, dtype=np.int64)
        self.n_packed, self.n_p = n_packed, n_p

    def __call__(self, t: np.ndarray, which: np.ndarray, P: np.ndarray, C: np.ndarray,
                 out: np.ndarray) -> np.ndarray:
        """Row ``i`` of ``out`` (m, width; C-contiguous float64): row ``which[i]`` of
        the constant rows ``C`` (G, width) with the packed values of the twin at
        ``(t[i], P[which[i]])`` (``P`` of shape (G, n_p)) scattered into it."""
        t = np.ascontiguousarray(t, dtype=float)
        which = np.ascontiguousarray(which, dtype=np.int64)
        P = np.ascontiguousarray(P, dtype=float)
        C = np.ascontiguousarray(C, dtype=float)
        m, width = out.shape
        if not (out.flags.c_contiguous and out.dtype == np.float64 and t.size == m
                and which.size == m and C.shape[1] == width and P.shape[1] == self.n_p):
            raise ValueError("row_sampler: inconsistent buffer shapes")
        if m and not (0 <= which.min() and which.max() < min(len(P), len(C))):
            raise ValueError("row_sampler: `which` names a row beyond P or C")
        bad = self._driver.sample_rows(
            self._fun, m, _address(t), _address(which), _address(P), self.n_p,
            _address(C), width, _address(self.positions), self.n_packed, _address(out),
            _address(self._arg), _address(self._res), _address(self._iw),
            _address(self._w), _address(self._v))
        if bad:
            raise RuntimeError(f"compiled coefficient function failed at sample {bad - 1}")
        return out


def row_sampler(twin: ca.Function, positions: np.ndarray, n_packed: int,
                n_p: int) -> RowSampler | None:
    """A :class:`RowSampler` for a twin from :func:`enginemount.compiled.compiled`
    (inputs ``t`` and ``p`` of ``n_p``, one output of ``n_packed``), or None."""
    found = library_of(twin)
    driver = _driver()
    if found is None or driver is None:
        return None
    path, name = found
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
                      n_packed, n_p, keep=lib)
