"""Harmonic balance inside the NLP: the forced response of hysteretic mounts (loss
factor, dynamic tables) by the Hill system of :mod:`enginemount.response.harmonic`,
written in CasADi with the design and the speed as symbols.

Over the forced period ``T = r / f`` (``r`` revolutions), ``q(t) = sum_{l=-H..H} Q_l
exp(i l W t)``, ``W = 2 pi / T``, and balancing harmonic ``j``:

    sum_l [ -(l W)^2 M_{j-l} + i l W D_{j-l} + K_{j-l} ] Q_l + Z_j Q_j = F_j,

with the Fourier coefficients ``A_m`` of ``A = M, D, K, F`` from ``S = max(8 H, 64)``
uniform samples of the model's Functions, and ``Z_l`` the exchange of each elastomer
mount's time-domain stand-in for its complex stiffness, ``T^T diag(k*(f_l) - k - i l W
c_eq) T`` (zero for viscous mounts, and for an elastomer axis without loss). That is
:func:`~enginemount.response.harmonic.hill_solve`'s system at truncation ``H`` term for
term (the same samples, the same ``Z``), so the NLP's response is the response's; its
unknowns are real here: the response is real, ``Q_{-l} = conj(Q_l)``, so ``Q_0`` and
the real and imaginary parts of ``Q_1 .. Q_H`` (``n (2 H + 1)`` numbers) solve the real
equations of harmonics ``0 .. H``, one dense LU solve (LAPACK) whose reverse-mode
derivative is one solve with the transpose. The Hill matrix is assembled from the
coefficients by one product with a constant sparse map (:func:`hill_maps`) and its
block rows stacked, so the graph has a few nodes per harmonic.

The mount forces are harmonic too: ``f_l = (k*(f_l) + i l W c) T Q_l`` per elastomer
mount (viscous ``c`` alone), ``(k + i l W c) T Q_l`` per linear mount, and the objective's
mean squares are sums over harmonics (Parseval: ``mean x^2 = |X_0|^2 + 2 sum_{l>0}
|X_l|^2``, :func:`harmonic_weights`), which the response's sampled means equal for
``2 H`` below its samples.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np
import scipy.sparse as sps

from enginemount.design.averaged import averaged_matrices
from enginemount.plant.mounts import CASADI, mount_element
from enginemount.response.forced import default_method, over_revolutions
from enginemount.response.harmonic import harmonic_truncation

__all__ = ["HarmonicBalance", "RESPONSE_ACCURACY", "default_harmonics", "harmonic_objective",
           "harmonic_weights", "hill_graph", "hill_maps", "hill_matrix", "mount_harmonics",
           "parseval_weights", "uses_harmonic_balance"]

#: ``accuracy`` of ``kind: response`` by default: the target of the adaptive truncation of
#: its harmonic balance, which the NLP's default truncation repeats.
RESPONSE_ACCURACY = 1e-8


def uses_harmonic_balance(model, values) -> bool:
    """Whether ``kind: response`` solves the model at these parameter values by harmonic
    balance (a mount has a loss factor or a dynamic table)."""
    mounts = model.parameters.describe(np.asarray(values, float)).mount_list()
    return default_method(mounts) == "harmonic_balance"


def default_harmonics(model, dmap, problem) -> int:
    """The NLP's truncation ``H``: ``2 N`` for ``problem.harmonics = N`` (as
    ``kind: response``'s ``harmonics``), else the largest over the design speeds of the
    truncation that ``kind: response``'s adaptive harmonic balance reports at the start
    design (:func:`~enginemount.response.harmonic.harmonic_truncation`)."""
    if problem.harmonics is not None:
        return 2 * int(problem.harmonics)
    H = 0
    for f in problem.speeds_hz:
        v = dmap.values(dmap.start)
        v[dmap.i_speed] = f
        system = over_revolutions(model.system(v), problem.revolutions)
        mounts = model.parameters.describe(v).mount_list()
        H = max(H, harmonic_truncation(system, mounts, problem.revolutions,
                                       accuracy=RESPONSE_ACCURACY))
    return H


def parseval_weights(H: int) -> np.ndarray:
    """Weights ``w_l`` (H + 1,) of ``mean x^2 = sum_l w_l |X_l|^2`` over harmonics
    ``0 .. H`` of a real signal: 1 for the mean, 2 for the others."""
    w = np.full(H + 1, 2.0)
    w[0] = 1.0
    return w


def harmonic_weights(problem, H: int) -> np.ndarray:
    """The weight of each harmonic ``0 .. H`` in the objective's mean squares: Parseval's
    (:func:`parseval_weights`), and for ``order_mean_square`` 2 at its orders ``k``
    (harmonic ``k r``) and 0 elsewhere; the mean (harmonic 0, the static part) only with
    ``include_static``. The one place where the objective's set of orders is chosen (an
    order beyond the truncation has no harmonic here, as in the response, whose series
    stops there too)."""
    if problem.objective != "order_mean_square":
        w = parseval_weights(H)
        if not problem.include_static:
            w[0] = 0.0
        return w
    w = np.zeros(H + 1)
    if problem.include_static:
        w[0] = 1.0
    for order in problem.orders:
        l = int(round(order * problem.revolutions))
        if l <= H:
            w[l] = 2.0
    return w


def _block(l, part):
    """Index of the ``n``-block of harmonic ``l``: its real part (``part`` 0; the mean
    for ``l = 0``) or its imaginary part (``part`` 1)."""
    return np.where(l == 0, 0, 2 * l - 1 + part)


def _terms(gr, gi, m):
    """``g A_m`` as ``[(real part of A?, |m|, factor)]`` for its real and imaginary part,
    with ``A_m = Ac_|m| + i sign(m) As_|m|`` (a real signal's coefficients)."""
    s = np.where(m < 0, -1.0, 1.0)
    am = np.abs(m)
    re = [(0, am, gr), (1, am, -gi * s)]
    im = [(1, am, gr * s), (0, am, gi)]
    return re, im


def _coefficient_blocks(H: int, name: str):
    """Block-level triplets ``(row block, column block, source, factor)`` of ``X = K, D,
    M`` in the real Hill matrix: ``H_{j,l} = g(l) X_{j-l}`` with ``g = 1, i l, -l^2``;
    source ``part L + |m|`` is the real (part 0) or imaginary (1) part of ``X_m``. In
    the equations of harmonic ``j >= 0`` the unknowns ``Q_{+-l}`` enter as
    ``P Re Q_l + i Mn Im Q_l``, ``P = H_{j,l} + H_{j,-l}``, ``Mn = H_{j,l} - H_{j,-l}``;
    the mean ``Q_0`` with ``H_{j,0}`` alone; ``j = 0`` has no imaginary row (it is zero
    for a real signal)."""
    L = 2 * H + 1
    j, l = (a.ravel() for a in np.meshgrid(np.arange(H + 1), np.arange(H + 1), indexing="ij"))
    lp = l.astype(float) ** {"K": 0, "D": 1, "M": 2}[name]
    gr1, gi1, gr2, gi2 = (c * lp for c in {"K": (1.0, 0.0, 1.0, 0.0), "D": (0.0, 1.0, 0.0, -1.0),
                                           "M": (-1.0, 0.0, -1.0, 0.0)}[name])
    re1, im1 = _terms(gr1, gi1, j - l)                 # g(l) X_{j-l}
    re2, im2 = _terms(gr2, gi2, j + l)                 # g(-l) X_{j+l}
    zero, pos, has_im = l == 0, l > 0, j > 0
    ra, ia, ca_, cb_ = _block(j, 0), _block(j, 1), _block(l, 0), _block(l, 1)
    out = []
    for row, col, terms, sign, mask in (
            (ra, ca_, re1, 1.0, zero), (ia, ca_, im1, 1.0, zero & has_im),   # H_{j,0}
            (ra, ca_, re1, 1.0, pos), (ra, ca_, re2, 1.0, pos),              # Re P
            (ia, ca_, im1, 1.0, pos & has_im), (ia, ca_, im2, 1.0, pos & has_im),  # Im P
            (ra, cb_, im1, -1.0, pos), (ra, cb_, im2, 1.0, pos),             # -Im Mn
            (ia, cb_, re1, 1.0, pos & has_im), (ia, cb_, re2, -1.0, pos & has_im)):  # Re Mn
        for part, am, fac in terms:
            keep = mask & (fac != 0)
            out.append((row[keep], col[keep], part * L + am[keep], sign * fac[keep]))
    return out


def _z_blocks(H: int):
    """Block-level triplets of ``Z_l Q_l`` in the equations of harmonic ``l >= 1``
    (``Z_0 = 0``); source ``part (H + 1) + l``."""
    ll, ones = np.arange(1, H + 1), np.ones(H)
    return [(_block(ll, rp), _block(ll, cp), part * (H + 1) + ll, sign * ones)
            for rp, cp, part, sign in ((0, 0, 0, 1.0), (0, 1, 1, -1.0), (1, 0, 1, 1.0),
                                       (1, 1, 0, 1.0))]


@lru_cache(maxsize=16)
def hill_maps(n: int, H: int) -> ca.DM:
    """The constant sparse map ``R`` (CasADi DM) of the real Hill matrix ``A``
    (``N_r = n (2 H + 1)`` square) of the unknowns ``[Q_0, Re Q_1, Im Q_1, ..., Im Q_H]``
    and the equations in the same order: ``[X_K, W X_D, W^2 X_M, X_Z] R`` holds the
    block rows of ``A`` side by side (``n x N_r (2 H + 1)``; :func:`hill_matrix`), where
    ``X_K = [Re K_0 .. Re K_2H, Im K_0 .. Im K_2H]`` (``n x n`` blocks side by side) are
    the Fourier coefficients of ``K`` (likewise ``D``, ``M``) and ``X_Z = [Re Z_0 ..
    Re Z_H, Im Z_0 .. Im Z_H]``. ``R`` has one ``n x n`` identity (times a factor) per
    block of ``A`` and term, so it holds ``n`` numbers where an entry-by-entry map would
    hold ``n^2``."""
    L, Nr = 2 * H + 1, n * (2 * H + 1)
    offsets = {"K": 0, "D": 2 * L, "M": 4 * L}
    blocks = [(r, c, src + offsets[name], f) for name in ("K", "D", "M")
              for r, c, src, f in _coefficient_blocks(H, name)]
    blocks += [(r, c, src + 6 * L, f) for r, c, src, f in _z_blocks(H)]
    rb, cb, src, fac = (np.concatenate(x) for x in zip(*blocks, strict=True))
    k = np.arange(n)
    rows = (src[:, None] * n + k[None, :]).ravel()
    cols = (rb[:, None] * Nr + cb[:, None] * n + k[None, :]).ravel()
    A = sps.csc_matrix((np.repeat(fac, n), (rows, cols)),
                       shape=(n * (6 * L + 2 * (H + 1)), Nr * L))
    A.sum_duplicates()
    A.sort_indices()
    sp = ca.Sparsity(A.shape[0], A.shape[1], A.indptr.tolist(), A.indices.tolist())
    return ca.DM(sp, A.data)


def hill_matrix(n: int, H: int, wide):
    """The real Hill matrix (CasADi, ``N_r x N_r``) from ``wide = [X_K, W X_D, W^2 X_M,
    X_Z]`` (:func:`hill_maps`): the block rows of ``wide R``, stacked."""
    Nr = n * (2 * H + 1)
    Y = ca.mtimes(wide, hill_maps(n, H))
    return ca.vertcat(*[Y[:, r * Nr:(r + 1) * Nr] for r in range(2 * H + 1)])


def _interp(x, xp, fp):
    """``numpy.interp(x, xp, fp)`` on a CasADi scalar: linear between the points, flat
    beyond them."""
    y = float(fp[0])
    for a, b, fa, fb in zip(xp[:-1], xp[1:], fp[:-1], fp[1:], strict=True):
        y = y + (fb - fa) / (b - a) * (ca.fmin(ca.fmax(x, a), b) - a)
    return y


def _axis_corrections(el, a: int, f_l, w_l):
    """``(Re, Im)`` of ``k*(f_l) - k - i w_l c_eq`` of an elastomer axis (SX)."""
    k, eta = el.stiffness.as_list()[a], el.loss_factor.as_list()[a]
    table = el.dynamic
    if table is not None and table.stiffness[a] is not None:
        kd = _interp(f_l, table.frequency_hz, table.stiffness[a])
    else:
        kd = k
    if table is not None and table.loss_factor[a] is not None:
        eta = _interp(f_l, table.frequency_hz, table.loss_factor[a])
    return kd - k, kd * eta - w_l * el.equivalent_damping()[a]


def mount_harmonics(model, H: int, revolutions: int) -> ca.Function:
    """SX Function ``p -> (dr, di, Zr, Zi)``: per mount and axis (rows ``3 k + a``) and
    harmonic ``l = 0 .. H`` (columns) the real and imaginary part of ``k*(f_l) - k -
    i l W c_eq`` (zero for linear mounts and at ``l = 0``), and ``Z_l`` (``n^2`` rows,
    column-major, per harmonic)."""
    pv = model.parameters
    n = len(model.dof_names)
    f = pv.symbols[pv.index("speed_hz")]
    mounts = [mount_element(m) for m in pv.symbolic.mount_list()]
    dr, di = ca.SX.zeros(3 * len(mounts), H + 1), ca.SX.zeros(3 * len(mounts), H + 1)
    Zr, Zi = ca.SX.zeros(n * n, H + 1), ca.SX.zeros(n * n, H + 1)
    for m, el in enumerate(mounts):
        if not hasattr(el, "loss_factor"):
            continue
        T = el.T(CASADI)
        for a in range(3):
            for l in range(1, H + 1):
                dr[3 * m + a, l], di[3 * m + a, l] = _axis_corrections(
                    el, a, l * f / revolutions, 2 * np.pi * l * f / revolutions)
            outer = ca.vec(ca.mtimes(T[a, :].T, T[a, :]))
            Zr += ca.mtimes(outer, dr[3 * m + a, :])
            Zi += ca.mtimes(outer, di[3 * m + a, :])
    return ca.Function("mount_harmonics", [pv.symbols], [dr, di, Zr, Zi])


def harmonic_load_function(model) -> ca.Function:
    """SX Function ``(a, b, w, dr, di, p) -> (F_re, F_im, M_re, M_im, f_re, f_im)`` of
    one harmonic ``Q = a + i b`` at ``w = l W`` (rad/s) with the mounts' corrections
    ``dr + i di`` (a column of :func:`mount_harmonics`): the total force and moment on
    the ground and each mount's force (3 x n_mounts), real and imaginary parts. Each
    mount's time-domain ``force(q, q')`` is linear, so ``(K + i w C) Q`` is
    ``force(a, -w b) + i force(b, w a)``."""
    pv = model.parameters
    n = len(model.dof_names)
    a, b, w = ca.SX.sym("a", n), ca.SX.sym("b", n), ca.SX.sym("w")
    mounts = [mount_element(m) for m in pv.symbolic.mount_list()]
    dr, di = ca.SX.sym("dr", 3 * len(mounts)), ca.SX.sym("di", 3 * len(mounts))
    fr, fi = [], []
    for m, el in enumerate(mounts):
        T = el.T(CASADI)
        ua, ub = ca.mtimes(T, a), ca.mtimes(T, b)
        r, s = dr[3 * m:3 * m + 3], di[3 * m:3 * m + 3]
        fr.append(el.force(a, -w * b, CASADI) + r * ua - s * ub)
        fi.append(el.force(b, w * a, CASADI) + r * ub + s * ua)
    moments = [(el.moment(x, CASADI), el.moment(y, CASADI))
               for el, x, y in zip(mounts, fr, fi, strict=True)]
    out = [sum(fr[1:], fr[0]), sum(fi[1:], fi[0]),
           sum((x for x, _ in moments), ca.SX.zeros(3)),
           sum((y for _, y in moments), ca.SX.zeros(3)), ca.horzcat(*fr), ca.horzcat(*fi)]
    return ca.Function("harmonic_loads", [a, b, w, dr, di, pv.symbols], out)


def _fourier(V, S: int, count: int, rows: int):
    """Real and imaginary parts of the Fourier coefficients ``m = 0 .. count - 1`` of
    samples ``V`` (rows x S, one column per sample), as ``numpy.fft.fft(.) / S``."""
    m, s = np.meshgrid(np.arange(count), np.arange(S))
    arg = 2 * np.pi * m * s / S
    Vs = ca.reshape(V, rows, S)
    return ca.mtimes(Vs, ca.DM(np.cos(arg) / S)), ca.mtimes(Vs, ca.DM(-np.sin(arg) / S))


def hill_graph(model, p: ca.MX, f: ca.MX, H: int, revolutions: int = 1,
               constant: bool = False):
    """The harmonics of the periodic response and of the loads, differentiable in ``p``.

    Returns
    -------
    a, b : MX, shape (n, H + 1)
        ``Re Q_l`` and ``Im Q_l``, ``l = 0 .. H`` (``b[:, 0] = 0``).
    loads : tuple of MX
        ``(F_re, F_im, M_re, M_im)`` (3 x (H + 1)) and ``(f_re, f_im)`` (3 x
        n_mounts (H + 1), the mounts of harmonic ``l`` side by side) of
        :func:`harmonic_load_function`.
    """
    n = len(model.dof_names)
    L, S = 2 * H + 1, max(8 * H, 64)
    W = 2 * np.pi * f / revolutions
    Mv, Dv, Kv, Fv = model.coefficients.map(S)(ca.DM(np.arange(S) / S).T * revolutions / f,
                                               ca.repmat(p, 1, S))
    if constant:
        Mv, Dv, Kv = (ca.repmat(A, 1, S) for A in averaged_matrices(model.coefficients, p, f))
    wide = []
    for V, scale in ((Kv, 1), (Dv, W), (Mv, W**2)):
        c, s = _fourier(V, S, L, n * n)
        wide.append(scale * ca.reshape(ca.horzcat(c, s), n, 2 * n * L))
    dr, di, Zr, Zi = mount_harmonics(model, H, revolutions)(p)
    wide.append(ca.reshape(ca.horzcat(Zr, Zi), n, 2 * n * (H + 1)))
    A = hill_matrix(n, H, ca.horzcat(*wide))
    Fc, Fs = _fourier(Fv, S, H + 1, n)
    order = [0] + [c for l in range(1, H + 1) for c in (l, H + 1 + l)]
    rhs = ca.vec(ca.horzcat(Fc, Fs)[:, order])
    Y = ca.reshape(ca.solve(A, rhs, "lapacklu"), n, L)
    a = Y[:, [0] + list(range(1, L, 2))]
    b = ca.horzcat(ca.MX.zeros(n, 1), Y[:, list(range(2, L, 2))])
    loads = harmonic_load_function(model).map(H + 1)(
        a, b, W * ca.DM(np.arange(H + 1)).T, dr, di, ca.repmat(p, 1, H + 1))
    return a, b, tuple(loads)


class HarmonicBalance:
    """The response of one speed by harmonic balance with ``harmonics`` harmonics
    (hysteretic mounts: ``kind: response``'s model) and its objective; the block the
    NLP's speed terms are built from where :class:`~enginemount.design.collocation.
    Collocation` would integrate the time-domain stand-in."""

    def __init__(self, harmonics: int):
        self.harmonics = int(harmonics)

    def objective(self, problem, model, p: ca.MX, f: ca.MX, constant: bool = False) -> ca.MX:
        """:func:`harmonic_objective` at parameters ``p`` and speed ``f`` (symbols)."""
        return harmonic_objective(problem, model, p, f, self.harmonics, constant)


def harmonic_objective(problem, model, p: ca.MX, f: ca.MX, H: int,
                       constant: bool = False) -> ca.MX:
    """The design objective of one speed (:data:`~enginemount.design.problem.OBJECTIVES`)
    from :func:`hill_graph`'s harmonics: mean squares as sums over the harmonics with
    :func:`harmonic_weights`."""
    _, _, (Fr, Fi, Mr, Mi, fr, fi) = hill_graph(model, p, f, H, problem.revolutions,
                                                 constant)
    w = ca.DM(harmonic_weights(problem, H)).T
    if problem.objective == "mount_rms_sum":
        n_m = fr.shape[1] // (H + 1)
        w3 = ca.repmat(w, 3, 1)
        return sum(ca.sum1(ca.sqrt(ca.sum2(w3 * (fr[:, k::n_m] ** 2 + fi[:, k::n_m] ** 2))
                                   + 1e-12)) for k in range(n_m))
    return (ca.sum2(w * ca.sum1(Fr**2 + Fi**2))
            + ca.sum2(w * ca.sum1(Mr**2 + Mi**2)) / problem.moment_length**2)
