"""Fast sampling of a coefficient Function ``(t, p) -> (M, D, K, F)`` at many times.

Converting CasADi matrices to numpy costs about 50 ns per double, more than the
evaluation itself, so only what changes with time is sampled: the structural
nonzeros of the outputs that depend on ``t``, packed into one vector. Outputs that
do not depend on ``t`` (the mount stiffness, say) are evaluated once per parameter
vector. Mapped Functions are cached by size, and ``p`` is passed once, not tiled.

One :class:`CoefficientSampler` serves every system that shares a coefficient Function
(the points of a sweep): :func:`sampler_for` keeps it on the Function object itself, so
it lives and dies with the Function (no table keyed by ``id()``, whose values outlive
their keys' objects). :func:`function_cache` is that per-Function store, also used for
other objects derived from the Function (the RK4 step Function).

The compiled twin comes from :func:`~enginemount.native.build.compile_twin`, which
returns None without a compiler; the sampler then evaluates in CasADi's virtual machine.
A twin already in the compile cache is used at once; a new one is compiled only once the
sampler has evaluated :data:`COMPILE_AFTER_SAMPLES` samples in the virtual machine (ten
times as many for a small Function): a compile costs 0.1-2 s, which a small job (one
response, a check, most tests) never earns back, while a sweep passes the threshold
within its first points. The twin and the
virtual machine give bit-identical values (no FMA contraction, tested), so results do
not depend on when the switch happens.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from enginemount.native.build import compile_twin
from enginemount.native.rows import row_sampler

__all__ = ["CoefficientSampler", "sampler_for", "function_cache", "COMPILE_MIN_INSTRUCTIONS",
           "COMPILE_AFTER_SAMPLES", "SMALL_FACTOR", "EXPAND_INSTRUCTIONS",
           "EXPAND_MAX_FUNCTION"]

#: Packed Functions with fewer instructions than this are compiled only after
#: :data:`SMALL_FACTOR` times :data:`COMPILE_AFTER_SAMPLES` samples (a twin in the compile
#: cache is used at once whatever the size).
COMPILE_MIN_INSTRUCTIONS = 200

#: A small Function costs 0.3 us a sample in the VM against 0.07 us compiled (with the
#: row loop), and about 0.1 s to compile (a two-DOF system, measured): worth it after
#: some 400,000 samples, ten times the threshold of a large one.
SMALL_FACTOR = 10

#: Samples evaluated in the virtual machine before a twin that is not in the compile cache
#: is compiled: at 1-13 us a sample in the VM against 0.35 us compiled, 50,000 samples
#: cost 0.05-0.65 s, about what one compile costs.
COMPILE_AFTER_SAMPLES = 50_000

#: The most instructions of a mapped VM Function written out as one SX Function
#: (:meth:`CoefficientSampler._expands`): 1024 samples of a Function of 64 instructions.
EXPAND_INSTRUCTIONS = 65_536

#: Only Functions of at most this many instructions are written out: their VM cost is
#: the per-sample call, not the instructions (a chain of 100 masses has 705 instructions,
#: whose written-out map of 64 samples costs 10 ms to build, more than it saves).
EXPAND_MAX_FUNCTION = 64

_KEYS = ("M", "D", "K", "F")


class CoefficientSampler:
    """Samples one coefficient Function; built once per Function (see :func:`sampler_for`).

    ``native_rows=False``: never the compiled row loop (:attr:`rows` is None), CasADi's
    mapped calls of the same Function instead (bit-identical; tests compare the two).
    """

    def __init__(self, coefficients: ca.Function, native_rows: bool = True,
                 compile_after: int = COMPILE_AFTER_SAMPLES):
        self.coefficients = coefficients
        self.compile_after = int(compile_after)
        self.samples = 0               # evaluated so far (for the compile threshold)
        sym = ca.SX if coefficients.is_a("SXFunction") else ca.MX
        n_p = coefficients.size1_in(1) * coefficients.size2_in(1)
        t = sym.sym("t")
        p = sym.sym("p", n_p)
        outs = coefficients(t, p)
        self.n = coefficients.size1_out(0)
        packed, self.varying, constant = [], [], []
        offset = 0
        for key, o in zip(_KEYS, outs, strict=True):
            if key == "F":
                o = ca.reshape(o, self.n, 1)
            rows, cols = (np.array(a, dtype=int) for a in o.sparsity().get_triplet())
            nnz = o.nnz()
            nz = o.nz[list(range(nnz))] if nnz else o.zeros(0, 1)
            # which entries move with t: one symbolic query for the whole output
            moving = np.array(ca.which_depends(nz, t, 1, True) if nnz else [], dtype=bool)
            # Constant part (zero where the entry moves with t), once per p.
            still = o.zeros(o.sparsity())
            keep = [int(i) for i in np.flatnonzero(~moving)]
            if keep:
                still.nz[keep] = nz[keep]
            constant.append((key, ca.densify(still)))
            if moving.any():
                packed.append(nz[[int(i) for i in np.flatnonzero(moving)]])
                k = int(moving.sum())
                self.varying.append((key, rows[moving], cols[moving], offset, k))
                offset += k
        self.n_packed = offset
        self.packed = ca.Function("packed", [t, p], [ca.vertcat(*packed) if packed
                                                     else sym(0, 1)])
        # one flat row [M, D, K, F] (row-major matrices: vec of the transpose)
        self.constant = ca.Function("constant", [p], [ca.vertcat(*(ca.vec(o.T)
                                                                  for _, o in constant))])
        self._constant_maps: dict[int, ca.Function] = {}
        self._maps: dict[int, tuple] = {}
        self._twin = False             # not looked for yet (None: there is none)
        self._cached_checked = False   # the compile cache looked at once
        # False: not looked for yet; None: there is none (or not wanted)
        self._native_rows = native_rows
        self._rows = False if native_rows else None

    @property
    def twin(self):
        """The compiled twin of the packed Function
        (:class:`~enginemount.native.build.Twin`), or None: not compiled yet (not in the
        compile cache and fewer than :attr:`compile_after` samples so far, or
        :data:`SMALL_FACTOR` times as many for a Function of fewer than
        :data:`COMPILE_MIN_INSTRUCTIONS` instructions), or no compiler."""
        if self._twin is not False:
            return self._twin
        small = self.packed.n_instructions() < COMPILE_MIN_INSTRUCTIONS
        due = self.samples >= self.compile_after * (SMALL_FACTOR if small else 1)
        if not (due or not self._cached_checked):
            return None                                  # deferred, looked already
        self._cached_checked = True
        twin = compile_twin(self.packed, build=due)
        if twin is not None or due:
            self._twin = twin
            self._maps.clear()                           # mapped the VM Function so far
        return twin

    def compile_now(self):
        """The twin, compiled now if it is not yet (or None without a compiler)."""
        self.compile_after = 0
        return self.twin

    @property
    def function(self) -> ca.Function:
        """The packed Function as evaluated: its compiled twin when there is one."""
        twin = self.twin
        return self.packed if twin is None else twin.function

    @property
    def rows(self):
        """The in-place row sampler of the compiled twin
        (:func:`enginemount.native.rows.row_sampler`), or None (no twin, no compiler):
        then CasADi's mapped call is used."""
        if self._rows is False:
            twin = self.twin
            if twin is None and self._twin is False:
                return None                              # deferred: ask again later
            self._rows = None if twin is None or not self.varying else row_sampler(
                twin, self.positions, self.n_packed, self.packed.size1_in(1),
                3 * self.n * self.n + self.n)
        return self._rows

    def sample_rows(self, t: np.ndarray, which: np.ndarray, P: np.ndarray,
                    C: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Coefficient rows of several parameter vectors: row ``i`` at time ``t[i]`` for
        the parameters ``P[which[i]]``, whose constant row (:meth:`constants`) is
        ``C[which[i]]``. Shape ``(m, 3 n^2 + n)``, written into ``out`` when given.

        The compiled twin's entry point in a C loop when there is one (:attr:`rows`);
        otherwise CasADi's mapped calls, a run of 64 or more samples of one system with
        its parameters passed once (:meth:`sample_flat`), shorter ones together with a
        parameter vector per sample (:meth:`sample_flat_many`). The same arithmetic per
        sample either way.
        """
        t = np.ascontiguousarray(t, dtype=float)
        which = np.asarray(which, dtype=np.int64)
        P = np.atleast_2d(np.asarray(P, dtype=float))
        C = np.atleast_2d(np.asarray(C, dtype=float))
        if out is None:
            out = np.empty((t.size, C.shape[1]))
        fast = self.rows
        if fast is not None:
            return fast(t, which, P, C, out)
        starts = np.flatnonzero(np.r_[True, which[1:] != which[:-1]]) if t.size else \
            np.zeros(0, dtype=int)
        ends = np.r_[starts[1:], t.size]
        long = (ends - starts) >= 64
        for lo, hi in zip(starts[long].tolist(), ends[long].tolist(), strict=True):
            g = which[lo]
            self.sample_flat(t[lo:hi], P[g], C[g], out=out[lo:hi])
        if not long.any():          # all short (the Gauss batches of many points): in place
            np.take(C, which, axis=0, out=out)
            self._mapped_into(out, t, P[which], per_sample=True)
        elif not long.all():
            idx = np.flatnonzero(~np.repeat(long, ends - starts))
            out[idx] = self.sample_flat_many(t[idx], P[which[idx]], C[which[idx]])
        return out

    @staticmethod
    def bucket(m: int) -> int:
        """Size of the mapped Function used for ``m`` samples: a power of two from 16 to
        1024, then a multiple of 1024. Padding wastes at most half of a small call but
        keeps the number of mapped Functions (each costs milliseconds to build) small:
        a sweep visits many step counts."""
        if m <= 1024:
            return max(16, 1 << (m - 1).bit_length())
        return -(-m // 1024) * 1024

    def _evaluator(self, m: int, per_sample: bool = False):
        """Mapped Function of size ``m`` with numpy buffers bound to it (zero copy); the
        parameter vector shared by the samples, or one per sample."""
        key = -m if per_sample else m
        entry = self._maps.get(key)
        if entry is None:
            f = self.function.map(m, [False, not per_sample], [False])
            if self._expands(m):
                f = f.expand()
            buf, run = f.buffer()
            t = np.zeros(m)
            p = np.zeros((m if per_sample else 1) * self.packed.size1_in(1))
            out = np.zeros(self.n_packed * m)
            buf.set_arg(0, memoryview(t))
            buf.set_arg(1, memoryview(p))
            buf.set_res(0, memoryview(out))
            if len(self._maps) > 32:
                self._maps.clear()
            entry = (f, buf, run, t, p, out)
            self._maps[key] = entry
        return entry

    def _expands(self, m: int) -> bool:
        """Whether the mapped VM Function of ``m`` samples is expanded into one SX
        Function (its instructions written out ``m`` times): a small Function's map then
        costs 25-55 ns a sample instead of 130-270 (the VM's per-call overhead, measured
        on a two-DOF system of 12 instructions), the same operations in the same order
        (bit-identical, tested). Not the compiled twin (an external Function), and not
        past :data:`EXPAND_INSTRUCTIONS` written-out instructions (building costs about
        0.3 us each, once per mapped size), and only Functions of at most
        :data:`EXPAND_MAX_FUNCTION` instructions."""
        f = self.function
        k = f.n_instructions() if f.is_a("SXFunction") else EXPAND_MAX_FUNCTION + 1
        return k <= EXPAND_MAX_FUNCTION and k * m <= EXPAND_INSTRUCTIONS

    def sample_flat_many(self, t: np.ndarray, P: np.ndarray,
                         constants: np.ndarray) -> np.ndarray:
        """Like :meth:`sample_flat` with a parameter vector per sample.

        ``t`` (m,), ``P`` (m, n_p) and ``constants`` (m, 3 n^2 + n): the rows of
        :meth:`constants` for each sample's parameters, which are overwritten and
        returned (pass a fresh array). Sample by sample the same arithmetic as
        :meth:`sample_flat` (the same compiled or VM Function).
        """
        out = np.ascontiguousarray(constants, dtype=float)
        self._mapped_into(out, t, np.asarray(P, dtype=float), per_sample=True)
        return out

    def _mapped_into(self, out: np.ndarray, t: np.ndarray, P: np.ndarray,
                     per_sample: bool) -> None:
        """Scatter the packed values at the times ``t`` into the rows of ``out`` by
        CasADi's mapped calls, in blocks of at most 1024 samples padded to
        :meth:`bucket` sizes; ``P`` one parameter vector for all samples, or (with
        ``per_sample``) one row per sample."""
        m = t.size
        self.samples += m
        if not (self.varying and m):
            return
        n_p = self.packed.size1_in(1)
        for lo in range(0, m, 1024):
            hi = min(m, lo + 1024)
            size = self.bucket(hi - lo)
            _, _, run, tb, pb, ob = self._evaluator(size, per_sample=per_sample)
            tb[:hi - lo] = t[lo:hi]
            tb[hi - lo:] = t[hi - 1]
            if per_sample:
                pv = pb.reshape(size, n_p)
                pv[:hi - lo] = P[lo:hi]
                pv[hi - lo:] = P[hi - 1]
            else:
                pb[:] = P
            run()
            out[lo:hi, self.positions] = ob.reshape(size, self.n_packed)[:hi - lo]

    def constants(self, p: np.ndarray) -> np.ndarray:
        """Time-independent parts at ``p``: one flat row ``[M, D, K, F]`` of width
        ``3 n^2 + n`` (zero where an entry moves with ``t``)."""
        return np.asarray(self.constant(p), dtype=float).ravel()

    def constants_many(self, P: np.ndarray) -> np.ndarray:
        """:meth:`constants` for each row of ``P`` (G, n_p): shape (G, 3 n^2 + n), one
        mapped call (the same arithmetic per row)."""
        P = np.atleast_2d(np.asarray(P, dtype=float))
        G = P.shape[0]
        if G == 1:                  # one row: no mapped Function (padded to 16 rows)
            return self.constants(P[0])[None].copy()
        size = self.bucket(G)
        f = self._constant_maps.get(size)
        if f is None:
            f = self._constant_maps[size] = self.constant.map(size)
        Pp = np.empty((size, P.shape[1]))
        Pp[:G] = P
        Pp[G:] = P[-1]
        return np.asarray(f(Pp.T), dtype=float).T[:G].copy()

    @property
    def positions(self) -> np.ndarray:
        """Flat positions of the packed entries in the ``[M, D, K, F]`` row."""
        pos = getattr(self, "_positions", None)
        if pos is None:
            n, parts = self.n, []
            for key, rows, cols, _, _ in self.varying:
                off = _KEYS.index(key) * n * n
                parts.append(off + (rows if key == "F" else rows * n + cols))
            pos = np.concatenate(parts) if parts else np.zeros(0, dtype=int)
            self._positions = pos
        return pos

    def sample_flat(self, t: np.ndarray, p: np.ndarray,
                    constants: np.ndarray | None = None,
                    out: np.ndarray | None = None) -> np.ndarray:
        """Coefficients at the times ``t``: one C-contiguous buffer of shape
        ``(m, 3 n^2 + n)``, rows ``[M, D, K, F]`` flattened (row-major; viewed as matrices
        by :func:`enginemount.periodic.coefficients.split_flat`), written into ``out``
        when given."""
        m = t.size
        const = self.constants(p) if constants is None else constants
        if out is None:
            out = np.empty((m, const.size))
        fast = self.rows
        if fast is not None:
            return fast.single(t, p, const, out)
        out[:] = const
        self._mapped_into(out, t, p, per_sample=False)
        return out


#: Attribute of a coefficient Function under which :func:`function_cache` keeps its dict.
_ATTRIBUTE = "_enginemount_cache"


def function_cache(fun: ca.Function) -> dict:
    """The dict of objects derived from ``fun`` (its sampler, its RK4 step Function),
    kept on the Function object itself: built once per Function, dropped with it, and not
    pickled (CasADi pickles a Function by its serialisation only)."""
    store = getattr(fun, _ATTRIBUTE, None)
    if store is None:
        store = {}
        setattr(fun, _ATTRIBUTE, store)
    return store


def sampler_for(coefficients: ca.Function) -> CoefficientSampler:
    """The sampler of ``coefficients``, built on first use and kept on the Function
    (:func:`function_cache`): every system sharing the Function shares it."""
    store = function_cache(coefficients)
    s = store.get("sampler")
    if s is None:
        s = store["sampler"] = CoefficientSampler(coefficients)
    return s
