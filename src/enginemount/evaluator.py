"""Fast sampling of a coefficient Function ``(t, p) -> (M, D, K, F)`` at many times.

Converting CasADi matrices to numpy costs about 50 ns per double, more than the
evaluation itself, so only what changes with time is sampled: the structural
nonzeros of the outputs that depend on ``t``, packed into one vector. Outputs that
do not depend on ``t`` (the mount stiffness, say) are evaluated once per parameter
vector. Mapped Functions are cached by size, and ``p`` is passed once, not tiled.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .compiled import compiled

__all__ = ["CoefficientSampler", "sampler_for", "COMPILE_MIN_INSTRUCTIONS"]

#: Packed Functions with at least this many instructions are evaluated by a compiled twin
#: (:mod:`enginemount.compiled`) when one can be built; smaller ones stay in the VM.
COMPILE_MIN_INSTRUCTIONS = 200

_KEYS = ("M", "D", "K", "F")


class CoefficientSampler:
    """Samples one coefficient Function; built once per Function (see :func:`sampler_for`)."""

    def __init__(self, coefficients: ca.Function):
        self.coefficients = coefficients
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
            nz = [o.nz[i] for i in range(o.nnz())]
            moving = np.array([bool(ca.depends_on(e, t)) for e in nz], dtype=bool)
            # Constant part (zero where the entry moves with t), once per p.
            still = o.zeros(o.sparsity())
            for i in np.flatnonzero(~moving):
                still.nz[int(i)] = nz[i]
            constant.append((key, ca.densify(still)))
            if moving.any():
                packed.extend(nz[i] for i in np.flatnonzero(moving))
                k = int(moving.sum())
                self.varying.append((key, rows[moving], cols[moving], offset, k))
                offset += k
        self.n_packed = offset
        self.packed = ca.Function("packed", [t, p], [ca.vertcat(*packed) if packed
                                                     else sym(0, 1)])
        self.constant_keys = tuple(k for k, _ in constant)
        self.constant = ca.Function("constant", [p], [o for _, o in constant])
        self._maps: dict[int, tuple] = {}
        self._fun: ca.Function | None = None

    @property
    def function(self) -> ca.Function:
        """The packed Function as evaluated: its compiled twin when there is one."""
        if self._fun is None:
            fast = (compiled(self.packed)
                    if self.packed.n_instructions() >= COMPILE_MIN_INSTRUCTIONS else None)
            self._fun = self.packed if fast is None else fast
        return self._fun

    @staticmethod
    def bucket(m: int) -> int:
        """Size of the mapped Function used for ``m`` samples: a power of two from 64 to
        1024, then a multiple of 1024. Padding wastes at most half of a small call but
        keeps the number of mapped Functions (each costs milliseconds to build) small:
        a sweep visits many step counts."""
        if m <= 1024:
            return max(64, 1 << (m - 1).bit_length())
        return -(-m // 1024) * 1024

    def _evaluator(self, m: int):
        """Mapped Function of size ``m`` with numpy buffers bound to it (zero copy)."""
        entry = self._maps.get(m)
        if entry is None:
            f = self.function.map(m, [False, True], [False])
            buf, run = f.buffer()
            t = np.zeros(m)
            p = np.zeros(self.packed.size1_in(1))
            out = np.zeros(self.n_packed * m)
            buf.set_arg(0, memoryview(t))
            buf.set_arg(1, memoryview(p))
            buf.set_res(0, memoryview(out))
            if len(self._maps) > 32:
                self._maps.clear()
            entry = (f, buf, run, t, p, out)
            self._maps[m] = entry
        return entry

    def constants(self, p: np.ndarray) -> dict[str, np.ndarray]:
        """Time-independent outputs at ``p``."""
        if not self.constant_keys:
            return {}
        vals = self.constant(p)
        vals = vals if isinstance(vals, (list, tuple)) else [vals]
        return {k: np.asarray(v, dtype=float) for k, v in zip(self.constant_keys, vals,
                                                              strict=True)}

    def sample(self, t: np.ndarray, p: np.ndarray, constants: dict | None = None):
        """``M, D, K`` (m, n, n) and ``F`` (m, n) at the times ``t``."""
        m, n = t.size, self.n
        const = self.constants(p) if constants is None else constants
        out = {key: np.repeat(value.reshape((1,) + value.shape), m, axis=0)
               for key, value in const.items()}
        out["F"] = out["F"].reshape(m, n)
        if self.varying:
            size = self.bucket(m)
            _, _, run, tb, pb, ob = self._evaluator(size)
            tb[:m] = t
            tb[m:] = t[-1]
            pb[:] = p
            run()
            V = ob.reshape(size, self.n_packed)[:m]
            for key, rows, cols, off, k in self.varying:
                if key == "F":
                    out[key][:, rows] += V[:, off:off + k]
                else:
                    out[key][:, rows, cols] += V[:, off:off + k]
        return out["M"], out["D"], out["K"], out["F"]


_CACHE: dict[int, CoefficientSampler] = {}


def sampler_for(coefficients: ca.Function) -> CoefficientSampler:
    """The cached sampler of ``coefficients`` (one per Function object)."""
    s = _CACHE.get(id(coefficients))
    if s is None or s.coefficients is not coefficients:
        s = CoefficientSampler(coefficients)
        _CACHE[id(coefficients)] = s
    return s
