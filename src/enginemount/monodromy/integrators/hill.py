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
The error is estimated by repeating with ``N + N/2`` harmonics.

Cheap where the coefficients are smooth and need few harmonics (the SDOF chart, Mathieu);
for the 6-DOF engine the step-doubling RK4 path is the reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from enginemount.monodromy.driver import match_multipliers, sort_multipliers
from enginemount.periodic.system import PeriodicSystem, check_mass, state_matrices

__all__ = ["HillResult", "hill"]


@dataclass(frozen=True)
class HillResult:
    """Multipliers by Hill's method.

    Attributes
    ----------
    multipliers : ndarray, shape (2n,), complex
    exponents : ndarray, shape (2n,), complex
        ``mu`` in ``(-W/2, W/2]`` (imaginary part), 1 per time unit.
    harmonics : int
        ``N``, harmonics kept each side.
    error_estimate : float
        ``max |b_N - b_{3N/2}|`` after matching.
    """

    multipliers: np.ndarray
    exponents: np.ndarray
    harmonics: int
    error_estimate: float

    @property
    def instability_factor(self) -> float:
        return float(np.abs(self.multipliers).max())


def _fourier(system: PeriodicSystem, K: int) -> np.ndarray:
    """Coefficients ``P_k``, ``k = -K..K`` (shape (2K+1, 2n, 2n)) by FFT of samples."""
    m = max(8 * K + 8, 64)
    t = np.arange(m) * (system.period / m)
    c = system.evaluate(t)
    check_mass(c)
    P = state_matrices(c)
    Pk = np.fft.fft(P, axis=0) / m
    return np.concatenate([Pk[-K:], Pk[:K + 1]], axis=0) if K > 0 else Pk[:1]


def _hill_once(system: PeriodicSystem, N: int):
    n2 = 2 * system.n
    W = 2 * np.pi / system.period
    Pk = _fourier(system, 2 * N)                 # P_{-2N..2N}
    size = (2 * N + 1) * n2
    H = np.zeros((size, size), dtype=complex)
    for a, nn in enumerate(range(-N, N + 1)):
        for b_, mm in enumerate(range(-N, N + 1)):
            H[a * n2:(a + 1) * n2, b_ * n2:(b_ + 1) * n2] = Pk[nn - mm + 2 * N]
        H[a * n2:(a + 1) * n2, a * n2:(a + 1) * n2] -= 1j * nn * W * np.eye(n2)
    mu, V = np.linalg.eig(H)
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
    mu_sel = mu[np.array(taken)]
    return np.exp(mu_sel * system.period), mu_sel


def hill(system: PeriodicSystem, harmonics: int = 12) -> HillResult:
    """Floquet multipliers of ``system`` by Hill's method with ``harmonics`` each side.

    Examples
    --------
    >>> import numpy as np
    >>> from enginemount import floquet, mathieu_system
    >>> s = mathieu_system(2.5, 0.6)
    >>> a = np.sort_complex(hill(s).multipliers)
    >>> b = np.sort_complex(floquet(s, accuracy=1e-10).multipliers)
    >>> bool(np.abs(a - b).max() < 1e-8)
    True
    """
    if harmonics < 1:
        raise ValueError(f"`harmonics` must be >= 1, got {harmonics}")
    b1, mu1 = _hill_once(system, harmonics)
    b2, _ = _hill_once(system, harmonics + max(harmonics // 2, 2))
    err = float(np.abs(match_multipliers(b1, b2) - b1).max())
    order = np.argsort(-np.abs(b1))
    return HillResult(sort_multipliers(b1), mu1[order], harmonics, err)
