"""Modal factorisations of the engine's second-order samples.

A classically damped mechanical sample ``M y'' + C y' + K y = D u``
splits into independent scalar modes ``q'' + c q' + w2 q = u`` whose
responses have closed forms (:mod:`control_shapers.residual._kernels`).
:func:`mechanical_modes` finds them from the blocks (one symmetric
eigendecomposition of :math:`M^{-1/2} K M^{-1/2}` per sample, no 2n x 2n matrix);
:func:`second_order_modes` from a state-space pair ``(A, B)`` that has
the structure ``x = [y, y']``.  Both return the qualifying samples, their
modal stiffnesses and dampings and the map from modal responses to
displacements.
"""

import numpy as np
import scipy.linalg

from ..plants._matrices import absmax as _absmax
from ..plants._matrices import exactly_symmetric as _exactly_symmetric
from ..plants._matrices import matvec as _matvec
from ..plants._matrices import sym2_eigh as _sym2_eigh

__all__ = []

# Above this condition number of the eigenvector matrix a sample uses the
# augmented matrix exponential: eigenvector accuracy degrades like
# cond(V) * eps.
COND_LIMIT = 1e6

# Relative size of the off-diagonal part of the modal damping matrix below
# which a second-order plant counts as classically damped (its modes are
# then independent scalar oscillators).
CLASSICAL_TOL = 1e-12


def safe_inv(V):
    """Inverse of a stack; singular matrices give inf (never raise)."""
    try:
        return np.linalg.inv(V)
    except np.linalg.LinAlgError:
        out = np.full_like(V, np.inf)
        regular = np.linalg.det(V) != 0
        try:
            out[regular] = np.linalg.inv(V[regular])
        except np.linalg.LinAlgError:
            pass
        return out



def _modal_damping(Dm, w2):
    r"""The modal dampings ``c`` (N, m) of the modal damping matrices `Dm`
    (N, m, m; overwritten) and whether each sample is classically damped:
    every coupling :math:`|\mathrm{Dm}_{ij}|` within ``CLASSICAL_TOL`` of the pair's own
    scale ``s_i + s_j``, :math:`s = \sqrt{|w2|} + |c|` (rad/s).  A pair scale,
    not the sample's largest frequency: a stiff mode must not hide the
    coupling of two slow ones."""
    N, m = w2.shape
    flat = Dm.reshape(N, m * m)
    c = flat[:, ::m + 1].copy()
    flat[:, ::m + 1] = 0.0
    scale = np.sqrt(np.abs(w2)) + np.abs(c)
    off = np.maximum(flat.max(axis=1), -flat.min(axis=1))
    # Enough when the largest coupling is below the smallest pair scale
    # (the common case); the pairs one by one for the rest.
    ok = off <= CLASSICAL_TOL * 2 * scale.min(axis=1)
    rest = np.flatnonzero(~ok)
    if rest.size:
        s_rest = scale[rest]
        pair = s_rest[:, :, np.newaxis] + s_rest[:, np.newaxis, :]
        ok[rest] = np.all(np.abs(Dm[rest]) <= CLASSICAL_TOL * pair,
                          axis=(1, 2))
    return c, ok


def second_order_modes(A, B):
    r"""Independent scalar modes of classically damped second-order samples.

    A sample qualifies when ``A = [[0, I], [-Kt, -Ct]]`` and ``B = [0,
    b]`` (the state ``[y, y']`` of a :class:`MechanicalSystem`, :math:`\tilde{K}
    = M^{-1} K`, :math:`\tilde{C} = M^{-1} C`), :math:`\tilde{K} = \Phi
    \operatorname{diag}(w2) \Phi^{-1}` with a
    well-conditioned real ``Phi`` (it is similar to the symmetric :math:`M^{-1/2}
    K M^{-1/2}`, so rigid-body modes are no defect here) and :math:`\Phi^{-1}
    \tilde{C} \Phi` is diagonal (classical damping).

    Returns None if `A` has not the structure, else ``(mask, w2, c, W)``:
    the qualifying samples, their modal stiffnesses and dampings (S, m),
    and :math:`W = \Phi \operatorname{diag}(\Phi^{-1} b)` (S, m, m) mapping modal
    responses to
    displacements.
    """
    N, n = A.shape[:2]
    if n % 2 or N == 0:
        return None
    m = n // 2
    # The top rows must be [0, I] (one comparison over both blocks).
    top = np.concatenate([np.zeros((m, m)), np.eye(m)], axis=1)
    if np.any(B[:, :m]) or not (A[:, :m, :] == top).all():
        return None
    # Contiguous copies: stacked matmul only uses BLAS on contiguous
    # operands.
    Kt = np.ascontiguousarray(-A[:, m:, :m])
    Ct = np.ascontiguousarray(-A[:, m:, m:])
    b = B[:, m:]
    if m == 1:
        return (np.ones(N, dtype=bool), Kt[:, :, 0], Ct[:, :, 0],
                b[:, :, np.newaxis])
    scale_k = _absmax(Kt)
    if _symmetric(Kt):
        if m == 2:
            w2, Phi = _sym2_eigh(Kt)
        else:
            w2, Phi = np.linalg.eigh(Kt)
        Phinv = np.ascontiguousarray(np.swapaxes(Phi, 1, 2))
        ok = np.ones(N, dtype=bool)
    else:
        w2, Phi = np.linalg.eig(Kt)
        ok = np.all(np.abs(w2.imag) <= 1e-12 * np.maximum(
            scale_k, 1e-300)[:, np.newaxis], axis=1)
        ok &= np.all(np.abs(Phi.imag) <= 1e-12, axis=(1, 2))
        w2, Phi = w2.real, Phi.real
        with np.errstate(all="ignore"):
            Phinv = np.full_like(Phi, np.nan)
            good = ok & np.isfinite(Phi).all(axis=(1, 2))
            if good.any():
                Phinv[good] = safe_inv(Phi[good])
            cond = (np.abs(Phi).sum(axis=1).max(axis=1)
                    * np.abs(Phinv).sum(axis=1).max(axis=1))
        ok &= np.isfinite(cond) & (cond < COND_LIMIT)
    if Ct.any():
        c, classical = _modal_damping(Phinv @ Ct @ Phi, w2)
        ok &= classical
    else:
        # Undamped: the modal damping is exactly zero.
        c = np.zeros((N, m))
    beta = _matvec(Phinv, b)
    # Phi is this function's own array (an eigh output or a product).
    W = np.multiply(Phi, beta[:, np.newaxis, :], out=Phi)
    _finite(w2, c, W)
    if ok.all():
        return ok, w2, c, W
    return ok, w2[ok], c[ok], W[ok]



class NonFinite(ValueError):
    """Raised when a sample's modal data overflow (`sample`: its index)."""

    def __init__(self, sample):
        super().__init__(f"sample {sample} overflows")
        self.sample = int(sample)


def _finite(w2, c, *arrays):
    """Raise :class:`NonFinite` for the first sample with a non-finite
    entry in `w2`, `c` (and ``c**2``: the mode kernel squares the
    damping) or any of the other (N, ...) arrays."""
    with np.errstate(over="ignore"):
        c2 = c * c
    for arr in (w2, c, c2) + arrays:
        # One flat reduction (fast); the rows only to name a bad sample.
        if not np.isfinite(arr).all():
            ok = np.isfinite(arr.reshape(arr.shape[0], -1)).all(axis=1)
            raise NonFinite(np.argmin(ok))


def _column(values, N):
    """Per-sample values (scalar or (N,)) as a contiguous (N, 1) array."""
    values = np.asarray(values)
    if values.ndim == 0:
        return np.full((N, 1), values)
    return np.ascontiguousarray(values.reshape(N, 1))


def _symmetric(mat):
    """Whether each matrix of a stack is symmetric to 1e-14 of its
    largest entry."""
    if _exactly_symmetric(mat):
        return True
    scale = _absmax(mat)
    diff = np.abs(mat - np.swapaxes(mat, -1, -2))
    return bool(np.all(diff <= 1e-14 * scale[..., np.newaxis, np.newaxis]))


def _mass_transform(models):
    """``T`` with :math:`T^T M T = I` as ``(apply, S)``: `apply(U)` gives
    ``T U`` and :math:`S = T^T K T` (N, m, m).  Unit masses leave ``K`` as is;
    diagonal masses scale it; otherwise a Cholesky factor of ``M``."""
    M, K = models.blocks[0], models.blocks[2]
    if models.stacked(0) and np.array_equal(M, np.broadcast_to(M[0], M.shape)):
        # One mass matrix stacked per sample (a per-sample builder).
        M = M[0]
    if M.ndim == 2:
        d = np.diagonal(M)
        if not np.any(M - np.diag(d)):
            if np.all(d == 1.0):
                return (lambda U: U), K
            s = 1.0 / np.sqrt(d)
            return (lambda U: s[:, np.newaxis] * U), K * np.outer(s, s)
        Linv = scipy.linalg.solve_triangular(np.linalg.cholesky(M),
                                             np.eye(M.shape[-1]), lower=True)
        T = np.ascontiguousarray(Linv.T)
        return (lambda U: T @ U), Linv @ K @ T
    Linv = np.linalg.inv(np.linalg.cholesky(M))
    T = np.ascontiguousarray(np.swapaxes(Linv, 1, 2))
    return (lambda U: T @ U), Linv @ K @ T


def mechanical_modes(models):
    r""":func:`second_order_modes` from a mechanical system's blocks.

    With :math:`T^T M T = I` and :math:`T^T K T = U \operatorname{diag}(w2) U^T`, ``Phi
    = T U``
    is M-orthonormal (:math:`\Phi^{-1} = \Phi^T M`), the modal input is :math:`\Phi^T
    D` and the modal damping :math:`\Phi^T C \Phi` (diagonal for classical
    damping).  Returns None when ``K`` is not symmetric (the state-space
    route then decides).
    """
    M, C, K, D = models.blocks[:4]
    N, m = models.N, M.shape[-1]
    if m == 1:
        mass = M[..., 0, 0]
        with np.errstate(over="ignore"):
            w2, c = (_column(X[..., 0, 0] / mass, N) for X in (K, C))
            W = _column(D[..., 0] / mass, N)[:, :, np.newaxis]
        _finite(w2, c, W)
        return np.ones(N, dtype=bool), w2, c, W
    if not (models.exact or _symmetric(K)):
        return None
    apply, S = _mass_transform(models)
    S = np.ascontiguousarray(S if S.ndim == 3 else
                             np.broadcast_to(S, (N, m, m)))
    if not np.isfinite(S).all():
        raise NonFinite(np.argmin(np.isfinite(S).all(axis=(1, 2))))
    w2, U = _sym2_eigh(S) if m == 2 else np.linalg.eigh(S)
    Phi = apply(U)
    PhiT = np.swapaxes(Phi, 1, 2)
    ok = np.ones(N, dtype=bool)
    if C.any():
        c, classical = _modal_damping(PhiT @ C @ Phi, w2)
        ok &= classical
    else:
        c = np.zeros((N, m))
    # beta = Phi^T D per sample.
    beta = D @ Phi if D.ndim == 1 else _matvec(np.ascontiguousarray(PhiT), D)
    # Phi is this function's own array (an eigh output or a product).
    W = np.multiply(Phi, beta[:, np.newaxis, :], out=Phi)
    _finite(w2, c, W)
    if ok.all():
        return ok, w2, c, W
    return ok, w2[ok], c[ok], W[ok]
