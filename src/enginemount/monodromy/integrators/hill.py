"""Hill's method: Floquet multipliers from the harmonic balance of the periodic
coefficients, a second method independent of time stepping.

With ``x' = P(t) x``, ``P(t) = sum_k P_k exp(i k W t)`` (``W = 2 pi / T``), a Floquet
solution ``x = exp(mu t) sum_n c_n exp(i n W t)`` gives the eigenproblem

    sum_m (P_{n-m} - i n W delta_nm) c_m = mu c_n,     n, m = -N..N

whose eigenvalues are every exponent ``mu_j`` shifted by all ``i k W``. Shifting an
exponent by ``i W`` shifts its eigenvector by one harmonic, so the right copy of each is
the one whose eigenvector is centred on the zeroth harmonic: we take the ``2n``
eigenvalues whose mean harmonic index ``sum n |c_n|^2 / sum |c_n|^2`` is closest to 0 (the
eigenvector-based selection of Lazarus and Thomas, 2010), and ``b = exp(mu T)``.

:class:`Hill` is the integrator behind the name ``"hill"``: its levels are numbers of
harmonics ``N``, growing by half (``N + max(N // 2, 2)``), and its error estimate is the
plain difference of the multipliers at the last two levels (the convergence is
geometric once ``N`` covers the oscillation frequencies, so the finer level is the better
one; no extrapolation). The reported ``steps`` are harmonics, there is no monodromy
matrix (``monodromy`` is None) and the Liouville residual compares the product of the
multipliers with ``exp(integral of tr P)``.

It is a cross-check, not the production path. It is cheap where the coefficients are
smooth and the natural frequencies within a few harmonics of the speed (the SDOF chart,
Mathieu: agrees with ``gauss16`` to its own error estimate, tested). For the 6-DOF engine
at low speeds the matrix grows with the number of harmonics needed (``(2N+1) 2n``
square): Gauss-Legendre (the default) or RK4 (the paper's method) are the methods there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from enginemount.monodromy.integrators.base import Integrator, Level
from enginemount.periodic.checks import check_mass
from enginemount.periodic.coefficients import state_matrices
from enginemount.periodic.system import PeriodicSystem

__all__ = ["Hill", "hill_multipliers"]


def _fourier(system: PeriodicSystem, K: int) -> np.ndarray:
    """Coefficients ``P_k``, ``k = -K..K`` (shape (2K+1, states, states)) by FFT of
    samples."""
    m = max(8 * K + 8, 64)
    t = np.arange(m) * (system.period / m)
    c = system.evaluate(t)
    check_mass(c)
    P = state_matrices(c, system.order)
    Pk = np.fft.fft(P, axis=0) / m
    return np.concatenate([Pk[-K:], Pk[:K + 1]], axis=0) if K > 0 else Pk[:1]


def hill_multipliers(system: PeriodicSystem, N: int, floor: bool = False):
    """Multipliers ``exp(mu T)`` and exponents ``mu`` (``states`` each) of ``system`` by Hill's
    method with ``N`` harmonics each side (see the module docstring).

    ``floor=True``: also the round-off floor of the multipliers,
    ``max_i |b_i| T min(kappa_i E, sqrt(E ||H||_F))``, ``E = 4 u ||H||_F``, with
    ``kappa_i`` the condition number of the exponent ``mu_i`` of the Hill matrix ``H``
    (right eigenvectors and the rows of their inverse; the square root bounds it next to a
    double exponent):
    what round-off in the eigenproblem leaves, whatever the harmonics.
    """
    n2 = system.states
    W = 2 * np.pi / system.period
    Pk = _fourier(system, 2 * N)                 # P_{-2N..2N}
    size = (2 * N + 1) * n2
    H = np.zeros((size, size), dtype=complex)
    for a, nn in enumerate(range(-N, N + 1)):
        for b_, mm in enumerate(range(-N, N + 1)):
            H[a * n2:(a + 1) * n2, b_ * n2:(b_ + 1) * n2] = Pk[nn - mm + 2 * N]
        H[a * n2:(a + 1) * n2, a * n2:(a + 1) * n2] -= 1j * nn * W * np.eye(n2)
    mu, V = np.linalg.eig(H)
    V_flat = V
    V = V.reshape(2 * N + 1, n2, -1)
    weight = (np.abs(V) ** 2).sum(axis=1)               # (2N+1, size): per harmonic
    harm = np.arange(-N, N + 1)[:, None]
    centre = (harm * weight).sum(axis=0) / weight.sum(axis=0)
    # Copies of one exponent have the same multiplier exp(mu T). Take eigenvalues by
    # centrality, at most as many per multiplier as it has at one location of H (its
    # multiplicity), so that two equally central copies of one exponent (a real
    # multiplier pair at -1, say) are not both taken.
    b_all = np.exp(mu * system.period)
    tol = 1e-6 * max(1.0, np.abs(mu).max() * system.period * 1e-3)
    taken: list[int] = []
    for i in np.argsort(np.abs(centre), kind="stable"):
        same_b = [j for j in taken if abs(b_all[j] - b_all[i]) <= 1e-6 * max(1, abs(b_all[i]))]
        mult = int(np.sum(np.abs(mu - mu[i]) <= tol))
        if len(same_b) < mult:
            taken.append(i)
        if len(taken) == n2:
            break
    taken = np.array(taken)
    mu_sel = mu[taken]
    b_sel = np.exp(mu_sel * system.period)
    if not floor:
        return b_sel, mu_sel
    # the left eigenvectors of the selected exponents: their rows of V^-1 (V^T z = e_i),
    # one LU of V and 2n solves rather than every left eigenvector of H
    from scipy.linalg import LinAlgError, lu_factor, lu_solve  # only for the floor

    x = V_flat[:, taken]
    try:
        rows = lu_solve(lu_factor(V_flat), np.eye(size)[:, taken], trans=1)
        kappa = np.linalg.norm(x, axis=0) * np.linalg.norm(rows, axis=0)
    except (LinAlgError, ValueError):
        kappa = np.full(taken.size, np.inf)        # a defective H: the square root below
    kappa = np.where(np.isfinite(kappa), kappa, np.inf)
    norm = np.linalg.norm(H)
    E = 4 * np.finfo(float).eps * norm
    # first order (kappa E) for a simple exponent, sqrt(E ||H||) next to a double one
    d_mu = np.minimum(kappa * E, np.sqrt(E * norm))
    return b_sel, mu_sel, float((np.abs(b_sel) * system.period * d_mu).max())


@dataclass(frozen=True)
class Hill(Integrator):
    """Hill's method (harmonic balance): ``"hill"``. See the module docstring.

    Parameters
    ----------
    max_harmonics : int
        Cap of the automatic selection (the eigenproblem is ``(2N+1) 2n`` square);
        stopping there gives ``converged=False``.

    Examples
    --------
    >>> import numpy as np
    >>> from enginemount import floquet, mathieu_system
    >>> s = mathieu_system(2.5, 0.6)
    >>> h = floquet(s, accuracy=1e-10, method="hill")
    >>> g = floquet(s, accuracy=1e-10)
    >>> bool(np.abs(h.multipliers - g.multipliers).max() < 1e-9), h.monodromy is None
    (True, True)
    """

    max_harmonics: int = 64
    name = "hill"
    order = math.inf

    def initial_steps(self, rho_t: float, accuracy: float) -> int:
        """Harmonics: the fastest exponent ``rho`` is ``rho T / (2 pi)`` harmonics of the
        speed; a few more, at least 8."""
        return int(min(self.max_harmonics, max(8, math.ceil(rho_t / (2 * np.pi)) + 4)))

    def first_levels(self, fine: int) -> tuple[int, int, bool]:
        return fine, fine, True

    def grow(self, k: int) -> int:
        return k + max(k // 2, 2)

    def trusts(self, ratio, d_prev, expected, b, coarse_steps) -> bool:
        return False

    def max_level(self, max_steps: int) -> int:
        return min(max_steps, self.max_harmonics)

    def levels(self, systems, steps, want, check: bool = True) -> list[Level]:
        """No monodromy (None): the multipliers of each system at ``steps[g]``
        harmonics, and where ``want`` their round-off floor (:func:`hill_multipliers`)."""
        out = []
        for sy, N, w in zip(systems, steps, want, strict=True):
            res = hill_multipliers(sy, int(N), floor=bool(w))
            out.append(Level(int(N), None, res[0], res[2] if w else math.nan))
        return out

    def single(self, system, steps: int):
        return None, None, hill_multipliers(system, int(steps))[0]

    def check_steps(self, steps: int) -> int:
        return self.grow(steps)

    def fixed_error(self, difference: float) -> float:
        return difference


