"""One realisation rule for the residual engine: a continuous-time,
balanced state-space model of a fixed plant.

* **Discrete time.** A sampled model (``ct.c2d`` with a zero-order hold,
  ``x[k+1] = Ad x[k] + Bd u[k]``) is replaced by the continuous-time model
  whose zero-order-hold discretisation it is:
  ``[[Ac, Bc], [0, 0]] = logm([[Ad, Bd], [0, I]]) / dt`` (the principal
  matrix logarithm; the inverse of the ``expm`` that ``ct.c2d`` computes).
  Its poles are ``log(z) / dt``, the modes that
  :func:`~control_shapers.plants._poles.continuous_poles` (and so
  ``from_plant``) reads from the sampled model.  A pole at ``z = 0`` or on
  the negative real axis has no such equivalent and is refused.
* **Balancing.** An ill-conditioned realisation, one whose balancing
  scales states by more than ``2**20`` relative to each other, is
  rescaled by a diagonal similarity of powers of two (exact in floating
  point; input-output behaviour unchanged) that balances the rows and
  columns of :math:`[[A, |B|], [|C|, 0]]` (``scipy.linalg.matrix_balance``):
  python-control realises a Pade delay of order 15 with entries up to
  about 1e34, which overflows the residual engine's exponentials;
  balanced, its entries are about 1e4.  A realisation that needs less
  keeps its state coordinates (the user's weights, targets and states
  refer to them).
"""

import control as ct
import numpy as np
import scipy.linalg

__all__ = []

# Relative size of the imaginary part of logm above which the logarithm is
# taken as complex (a pole on the negative real axis).
_LOG_IMAG_RTOL = 1e-8
# Condition number of the eigenvector basis of a sampled A above which
# its logarithm is taken by logm instead (a defective A: integrators).
_EIG_COND = 1e8
# Spread of the balancing's state scaling above which a realisation is
# ill-conditioned and is balanced (2**20: about 1e6).
_BALANCE_SPREAD = 2.0 ** 20


def continuous_equivalent(sys, name="plant"):
    """The continuous-time model of a zero-order-hold sampled `sys`
    (returned unchanged when it is continuous time)."""
    if not sys.isdtime(strict=True):
        return sys
    dt = sys.dt
    if dt is True or not dt > 0:
        raise ValueError(
            f"{name} is discrete time with an unspecified sampling period "
            "(dt=True): give it one (ct.ss(..., dt=0.01)) or pass the "
            "continuous-time plant")
    A, B = np.asarray(sys.A, float), np.asarray(sys.B, float)
    n, m = B.shape
    z = np.linalg.eigvals(A) if n else np.zeros(0)
    scale = max(np.abs(z).max(initial=0.0), 1.0)
    bad = (np.abs(z) <= 1e-12 * scale) | (
        (z.real < 0) & (np.abs(z.imag) <= 1e-9 * np.abs(z)))
    if bad.any():
        raise ValueError(
            f"{name} is discrete time with a pole at z = {z[bad][0]:.4g} "
            "(zero or negative real), which no continuous-time plant "
            "sampled with a zero-order hold has: design on the "
            "continuous-time plant (before ct.c2d), or sample it faster")
    AB = _modal_log(A, B, z, dt)
    if AB is None:
        AB = _block_log(A, B, dt)
    size = max(np.abs(AB[0]).max(initial=0.0), 1e-300)
    if not all(np.all(np.isfinite(x)) for x in AB) or max(
            np.abs(np.imag(x)).max(initial=0.0) for x in AB) > \
            _LOG_IMAG_RTOL * size * max(1.0, np.abs(AB[1]).max(initial=0.0)
                                        / size):
        raise ValueError(
            f"{name} is discrete time and its state matrix has no real "
            "logarithm (no continuous-time equivalent): design on the "
            "continuous-time plant (before ct.c2d)")
    return ct.ss(np.real(AB[0]), np.real(AB[1]), sys.C, sys.D)


def _modal_log(A, B, z, dt):
    """``Ac, Bc`` from the eigendecomposition of a diagonalisable `A`
    (eigenvalues `z`): ``s = log(z) / dt`` and ``Bd = phi(Ac) Bc`` with
    ``phi(s) = (z - 1) / s`` (``dt`` at ``s = 0``), to the accuracy of the
    eigenvalues (scipy's logm loses digits when the eigenvalues cluster
    near 1, as they do for a fast sampling); None for an ill-conditioned
    eigenvector basis."""
    with np.errstate(all="ignore"):
        z, V = np.linalg.eig(A)
        if not np.all(np.isfinite(V)) or np.linalg.cond(V) > _EIG_COND:
            return None
        Vinv = np.linalg.inv(V)
        s = np.log(z.astype(complex)) / dt
        small = np.abs(s) * dt < 1e-8
        phi = np.where(small, dt * (1 + s * dt / 2),
                       (z - 1) / np.where(small, 1.0, s))
        Ac = (V * s) @ Vinv
        Bc = (V / phi) @ (Vinv @ B)
    return Ac, Bc


def _block_log(A, B, dt):
    """``Ac, Bc`` from ``logm([[Ad, Bd], [0, I]]) / dt`` (any `A`, a
    defective one included)."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:], M[n:, n:] = A, B, np.eye(m)
    with np.errstate(all="ignore"):
        L = np.asarray(scipy.linalg.logm(M)) / dt
    return L[:n, :n], L[:n, n:]


def balance_scaling(A, B, C):
    """The diagonal ``t`` (powers of two) of the similarity :math:`x = T x_b`
    that balances :math:`[[A, |B|], [|C|, 0]]`, keeping the input and output
    scale."""
    n = A.shape[0]
    if n == 0:
        return np.ones(0)
    mag = np.abs(np.concatenate([A.ravel(), np.ravel(B), np.ravel(C)]))
    mag = mag[mag > 0]
    if mag.size == 0 or mag.max() <= _BALANCE_SPREAD * mag.min():
        # Entries within the spread: the realisation is not ill-conditioned
        # by this rule (and matrix_balance costs more than the rest).
        return np.ones(n)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A
    M[:n, n] = np.abs(B).max(axis=1, initial=0.0)
    M[n, :n] = np.abs(C).max(axis=0, initial=0.0)
    if not np.all(np.isfinite(M)):
        return np.ones(n)
    _, (s, _) = scipy.linalg.matrix_balance(M, permute=False, separate=True)
    return s[:n] / s[n]


def balanced(sys):
    r"""`sys` in balanced state coordinates, and the scaling ``t``
    (:math:`x = \operatorname{diag}(t) x_b`)."""
    A, B, C = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    t = balance_scaling(A, B, C)
    if t.size == 0 or t.max() <= _BALANCE_SPREAD * t.min():
        return sys, np.ones_like(t)
    return ct.ss(A / t[:, None] * t, B / t[:, None], C * t,
                 sys.D, sys.dt), t


def realise(sys, name="plant"):
    """Continuous-time equivalent (of a sampled `sys`), balanced; returns
    it and the state scaling ``t`` of the balancing."""
    return balanced(continuous_equivalent(sys, name))
