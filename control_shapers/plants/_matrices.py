"""Private matrix helpers: validated (stacks of) square matrices and
vectors, definiteness checks and stacked solves (for
:mod:`control_shapers.plants.mechanical`), energy square roots and independent rows
(for the designers)."""

import functools

import control as ct
import numpy as np
import scipy.linalg

from .. import _validate


def sym2_eigh(S):
    """Closed-form eigendecomposition of symmetric 2 x 2 stacks (Jacobi
    rotation; only the lower triangle is used)."""
    p, q, s = S[:, 0, 0], S[:, 1, 0], S[:, 1, 1]
    theta = 0.5 * np.arctan2(2 * q, p - s)
    cs_, sn = np.cos(theta), np.sin(theta)
    mid, rad = 0.5 * (p + s), np.hypot(0.5 * (p - s), q)
    lam = np.stack([mid + rad, mid - rad], axis=-1)
    V = np.empty_like(S)
    V[:, 0, 0], V[:, 1, 0] = cs_, sn
    V[:, 0, 1], V[:, 1, 1] = -sn, cs_
    return lam, V


def absmax(mat):
    r""":math:`\max |\mathrm{mat}|` of each matrix of a stack (..., n, n).  Small
    matrices are reduced entry by entry: NumPy's reduction over short
    trailing axes costs several times more."""
    n = mat.shape[-1] * mat.shape[-2]
    if n >= 256:
        # Large matrices: two reductions, no |mat| temporary.
        return np.maximum(mat.max(axis=(-2, -1), initial=0.0),
                          -mat.min(axis=(-2, -1), initial=0.0))
    if n > 9:
        return np.abs(mat).max(axis=(-2, -1), initial=0.0)
    flat = np.abs(mat.reshape(mat.shape[:-2] + (n,)))
    out = flat[..., 0].copy()
    for j in range(1, n):
        np.maximum(out, flat[..., j], out=out)
    return out


def matvec(mat, vec):
    """``mat @ vec`` for stacks (S, n, p) and (S, p): einsum for small
    matrices (stacked ``matmul`` costs about twice as much there), BLAS
    matmul from 8 columns on."""
    if mat.shape[-1] < 8:
        return np.einsum("sij,sj->si", mat, vec)
    return np.matmul(mat, vec[..., np.newaxis])[..., 0]


def exactly_symmetric(mat):
    """Whether every matrix of a stack equals its transpose exactly (NaN
    entries never do)."""
    n = mat.shape[-1]
    if n == 1:
        return True
    if n > 2:
        # One comparison with the transposed view (gathering the
        # triangles costs more from three rows on).
        return bool(np.array_equal(mat, np.swapaxes(mat, -1, -2)))
    i, j = _upper(n)
    return bool(np.array_equal(mat[..., i, j], mat[..., j, i]))


@functools.lru_cache(maxsize=64)
def _upper(n):
    """Indices of the strictly upper triangle of an n x n matrix."""
    return np.triu_indices(n, 1)


def _nonempty(arr, name):
    """`arr`, unless it is empty (a stack of no systems)."""
    if arr.size == 0:
        raise ValueError(f"{name} must not be empty")
    return arr


def _square(value, name, n=None):
    """A finite (n, n) matrix (scalars are 1 x 1)."""
    arr = np.atleast_2d(
        _nonempty(_validate.real_array(value, name, finite=True), name))
    if arr.ndim != 2 or arr.shape[0] != arr.shape[1]:
        raise ct.ControlDimension(f"{name} must be a square matrix, got shape "
                                  f"{np.shape(value)}")
    if n is not None and arr.shape[0] != n:
        raise ct.ControlDimension(f"{name} must be {n}x{n}, got {arr.shape}")
    return arr


def _batch_matrix(value, name, n):
    """A finite (n, n) or (N, n, n) matrix; for n == 1 a 1-D array is a
    batch of scalars (a 1-D array cannot be a square matrix)."""
    arr = _nonempty(_validate.real_array(value, name, finite=True), name)
    if arr.ndim <= 1 and n == 1:
        arr = arr.reshape(arr.shape + (1, 1)) if arr.ndim else \
            arr.reshape(1, 1)
    if arr.ndim not in (2, 3) or arr.shape[-2:] != (n, n):
        raise ct.ControlDimension(
            f"{name} must be {n}x{n} (or a stack of N such matrices), got "
            f"shape {np.shape(value)}")
    return arr


def _batch_vector(value, name, n):
    """A finite (n,) or (N, n) vector; for n == 1 a 1-D array is a batch."""
    arr = _nonempty(_validate.real_array(value, name, finite=True), name)
    if n == 1 and arr.ndim <= 1:
        arr = arr.reshape(-1, 1) if arr.ndim and arr.size > 1 else \
            arr.reshape(1)
    elif arr.ndim == 2 and arr.shape[-1] == 1 and n > 1 and arr.shape[0] == n:
        arr = arr[:, 0]
    if arr.ndim not in (1, 2) or arr.shape[-1] != n:
        raise ct.ControlDimension(
            f"{name} must have {n} entries (or be a stack of N such "
            f"vectors), got shape {np.shape(value)}")
    return arr


def _dof(*matrices):
    """Degrees of freedom from the first argument that is a matrix."""
    for value in matrices:
        try:
            shape = np.shape(value)
        except ValueError:      # ragged: refused by real_array, naming it
            continue
        if len(shape) >= 2:
            return shape[-1]
    return 1


def _smallest_eigenvalue(mat):
    """Smallest eigenvalue of every symmetric matrix of a stack (the lower
    triangle is used, as by ``eigvalsh``); closed forms for 1 x 1 and
    2 x 2, which are most of the large batches."""
    n = mat.shape[-1]
    if n == 1:
        return mat[..., 0, 0]
    if n == 2:
        p, q, s = mat[..., 0, 0], mat[..., 1, 0], mat[..., 1, 1]
        return 0.5 * (p + s) - np.hypot(0.5 * (p - s), q)
    return np.linalg.eigvalsh(mat)[..., 0]


def _is_symmetric(mat):
    """``np.allclose(mat, mat^T)`` for finite stacks; exact symmetry (the
    common case) is one comparison of the triangles, without
    temporaries."""
    if mat.shape[-1] == 1:
        return True
    if exactly_symmetric(mat):
        return True
    matT = np.swapaxes(mat, -1, -2)
    return bool(np.all(np.abs(mat - matT) <= 1e-8 + 1e-5 * np.abs(matT)))


def _exceeds(mat, floor):
    """Whether the smallest eigenvalue of every symmetric matrix of a
    stack (lower triangle) exceeds `floor` (per matrix).

    From three rows on, one Cholesky factorisation of ``mat - floor I``
    answers "yes" at a fraction of the cost of ``eigvalsh``; only a
    failure computes the eigenvalues (for the exact decision).
    """
    n = mat.shape[-1]
    if n >= 3:
        floor = np.asarray(floor, dtype=float)
        shifted = np.array(mat, dtype=float)
        diagonal = np.einsum("...ii->...i", shifted)   # a writable view
        diagonal -= floor[..., np.newaxis]
        try:
            np.linalg.cholesky(shifted)
            return True
        except np.linalg.LinAlgError:
            pass
    return not np.any(_smallest_eigenvalue(mat) <= floor)


def _positive_definite(mat, name, hint=""):
    """Raise unless every matrix of the stack is symmetric positive
    definite."""
    if not _is_symmetric(mat):
        raise ValueError(f"{name} must be symmetric{hint}")
    if not _exceeds(mat, 1e-12 * absmax(mat)):
        raise ValueError(f"{name} must be positive definite{hint}")


def _solve_shared(M, rhs):
    r""":math:`M^{-1} \mathrm{rhs}` for one matrix (n, n) and a stack (..., n, p):
    elementwise for a diagonal `M` (masses; exact), else one inverse (a
    mass matrix is symmetric positive definite, so the inverse is as
    accurate as a solve) applied by one broadcast product."""
    n = M.shape[-1]
    d = np.diagonal(M)
    if n == 1 or not np.any(M - np.diag(d)):
        if np.all(d == 1.0):
            return rhs
        return rhs / d[:, np.newaxis]
    return np.matmul(np.linalg.inv(M), rhs)


def _solve_stack(M, rhs):
    r""":math:`M^{-1} \mathrm{rhs}` for a matrix (n, n) or a stack (N, n, n) and a stack
    of right-hand sides (..., n, p); :func:`_solve_shared` when `M` is
    not stacked."""
    n = M.shape[-1]
    if M.ndim == 2 or M.shape[0] == 1:
        return _solve_shared(M.reshape(n, n), rhs)
    if n == 1:
        return rhs / M
    return np.linalg.solve(M, rhs)


def _energy_root(Q):
    """``L^T`` with :math:`Q = L L^T` for a symmetric positive semidefinite
    weight: terminal-state equations :math:`L^T e = 0` have the scale of the
    energy (a symmetric square root, so a singular Q works too)."""
    w, V = np.linalg.eigh((Q + Q.T) / 2)
    return (V * np.sqrt(np.maximum(w, 0.0))) @ V.T


def _independent_rows(jac, tol=1e-8):
    """Indices of a maximal set of linearly independent rows of `jac`."""
    if jac.size == 0:
        return np.zeros(0, dtype=int)
    _, R, piv = scipy.linalg.qr(jac.T, mode="economic", pivoting=True)
    diag = np.abs(np.diag(R))
    if diag.size == 0 or diag[0] == 0:
        return np.zeros(0, dtype=int)
    rank = int(np.count_nonzero(diag > tol * diag[0]))
    return np.sort(piv[:rank])
