"""The residual-cost data of a batch of plant samples.

:class:`ResidualModels` holds what the engine needs of N samples: the
state-space arrays ``(A, B, Q, x_f)`` of state-space plants, or the blocks
``(M, C, K, D, R, y_f)`` of mechanical systems (Eq. 13).  For the latter,
``A`` (2n x 2n), ``B``, ``Q = blockdiag(K + R, M)`` and ``x_f = [y_f, 0]``
follow on demand: the engine factors a mechanical sample from its blocks
(one symmetric eigendecomposition) and weighs the error block by block,
so that the 2n x 2n matrices of large plants, whose allocation and
filling cost more than the factorisation, are never formed on its default
path.  A shared block (one matrix for every sample, such as a unit mass
matrix) is kept once.

It reads as the tuple ``(A, B, Q, x_f, scaled)`` of
:func:`~control_shapers.plants.mechanical.residual_model`, with a leading sample axis.
"""

import control as ct
import numpy as np

from ._matrices import _solve_shared, _solve_stack

__all__ = []

_MECHANICAL = "mechanical"
_STATE = "state"
# Trailing dimensions of each block of a kind (a block with one more is
# stacked over the samples; with exactly these it is shared).
_ITEM_NDIM = {_MECHANICAL: (2, 2, 2, 1, 2, 1), _STATE: (2, 1, 2, 1)}


def state_matrices(M, C, K, D, lead):
    """``A`` (lead + (2n, 2n)) and ``B`` (lead + (2n,)) of ``x = [y, y']``
    for blocks that are shared ((n, n), (n,)) or stacked over `lead`."""
    n = M.shape[-1]
    A = np.zeros(lead + (2 * n, 2 * n))
    A[..., :n, n:] = np.eye(n)
    B = np.zeros(lead + (2 * n,))
    if M.ndim == 2 or M.shape[0] == 1:
        # A shared M: each of K, C, D solved on its own, so that the
        # unstacked ones are solved once and broadcast on assignment.
        M = M.reshape(n, n)
        np.negative(_solve_shared(M, K), out=A[..., n:, :n])
        # Undamped: A is zero there already (broadcasting a zero C into
        # the stack costs more than the stiffness block).
        if C.any():
            np.negative(_solve_shared(M, C), out=A[..., n:, n:])
        B[..., n:] = _solve_shared(M, D[..., np.newaxis])[..., 0]
        return A, B
    # One solve for M^-1 [K, C, D] per stacked M.
    rhs = np.concatenate([
        np.broadcast_to(K, lead + (n, n)), np.broadcast_to(C, lead + (n, n)),
        np.broadcast_to(D[..., np.newaxis], lead + (n, 1))], axis=-1)
    sol = _solve_stack(M, rhs)
    np.negative(sol[..., :2 * n], out=A[..., n:, :])
    B[..., n:] = sol[..., 2 * n]
    return A, B


def energy_weight(M, K, R, lead):
    """``Q = blockdiag(K + R, M)`` (lead + (2n, 2n))."""
    n = M.shape[-1]
    Q = np.zeros(lead + (2 * n, 2 * n))
    Q[..., :n, :n] = K + R
    Q[..., n:, n:] = M
    return Q


class ResidualModels:
    """Residual-cost data of N samples (see the module docstring).

    Parameters
    ----------
    kind : {'mechanical', 'state'}
        What `blocks` are.
    blocks : tuple of ndarray
        ``(M, C, K, D, R, y_f)`` or ``(A, B, Q, x_f)``; each either shared
        (no sample axis) or stacked with a leading axis of length `N`.  A
        mechanical system whose target is the unit-input equilibrium
        (`scaled`) has no ``y_f`` block: :math:`y_f = K^{-1} D` is computed when
        first needed, or supplied by the engine from its modes
        (:meth:`set_target`).
    scaled : bool
        Whether the target scales with the final input level.
    N : int
        Number of samples.
    exact : bool
        ``K`` is known to be exactly symmetric at every sample (the
        mechanical system's constructor checked it).
    """

    __slots__ = ("kind", "blocks", "scaled", "N", "exact", "_stacked",
                 "_tuple", "_target", "_B")

    def __init__(self, kind, blocks, scaled, N, exact=False):
        self.kind = kind
        self.exact = bool(exact)
        self.blocks = tuple(blocks)
        self.scaled = bool(scaled)
        self.N = int(N)
        self._stacked = tuple(b.ndim > item for b, item in
                              zip(self.blocks, _ITEM_NDIM[kind]))
        self._tuple = self._target = self._B = None

    # Pickle and deepcopy restore arrays writeable: the read-only ones stay
    # read-only (the per-point caches and the engines share them).
    def __getstate__(self):
        state = {name: getattr(self, name) for name in self.__slots__}
        state["_readonly"] = tuple(not b.flags.writeable for b in self.blocks)
        return state

    def __setstate__(self, state):
        state = dict(state)
        readonly = state.pop("_readonly")
        for name, value in state.items():
            setattr(self, name, value)
        derived = (self._target, self._B) + (self._tuple or ())[:4]
        frozen = [b for b, ro in zip(self.blocks, readonly) if ro]
        for arr in frozen + [a for a in derived if a is not None]:
            arr.flags.writeable = False

    # -- sizes -------------------------------------------------------------
    @property
    def mechanical(self):
        """Whether the blocks are a mechanical system's."""
        return self.kind == _MECHANICAL

    @property
    def nstates(self):
        """Number of states n (2 ndof for a mechanical system)."""
        size = self.blocks[0].shape[-1]
        return 2 * size if self.mechanical else size

    def _lead(self):
        return (self.N,)

    def stacked(self, i):
        """Whether block `i` has a sample axis."""
        return self._stacked[i]

    def full(self, i):
        """Block `i` with a sample axis (a broadcast view if shared)."""
        block = self.blocks[i]
        if self.stacked(i):
            return block
        return np.broadcast_to(block, self._lead() + block.shape)

    def point_nbytes(self):
        """Memory of one sample's blocks (shared blocks counted too)."""
        return sum(b[0].nbytes if self.stacked(i) else b.nbytes
                   for i, b in enumerate(self.blocks))

    # -- the tuple (A, B, Q, x_f, scaled) ----------------------------------
    def as_tuple(self):
        """``(A, B, Q, x_f, scaled)`` with a leading sample axis (built
        once, read-only)."""
        if self._tuple is None:
            if self.mechanical:
                M, C, K, D, R = self.blocks[:5]
                A, B = state_matrices(M, C, K, D, self._lead())
                Q = energy_weight(M, K, R, self._lead())
                x_f = self.target
            else:
                A, B, Q, x_f = (self.full(i) for i in range(4))
            for arr in (A, B, Q):
                if arr.flags.writeable:
                    arr.flags.writeable = False
            self._tuple = (A, B, Q, x_f, self.scaled)
        return self._tuple

    def __iter__(self):
        return iter(self.as_tuple())

    def __len__(self):
        return 5

    def __getitem__(self, index):
        return self.as_tuple()[index]

    @property
    def target(self):
        """``x_f`` (N, n) (read-only)."""
        if not self.mechanical:
            return self.full(3)
        if self._target is None:
            if len(self.blocks) == 6:
                y_f = self.full(5)
            else:
                K, D = self.blocks[2], self.blocks[3]
                n = K.shape[-1]
                D = np.broadcast_to(D, self._lead() + (n,))
                y_f = _solve_stack(K, D[..., np.newaxis])[..., 0]
            self.set_target(np.concatenate([y_f, np.zeros_like(y_f)],
                                           axis=-1))
        return self._target

    def unit_mass(self):
        """Whether a mechanical system's mass matrix is the identity at
        every sample."""
        if not self.mechanical:
            return False
        M = self.blocks[0]
        return bool(np.array_equal(M, np.broadcast_to(np.eye(M.shape[-1]),
                                                      M.shape)))

    def has_target(self):
        """Whether ``x_f`` is known without a solve."""
        return self._target is not None or not self.mechanical or \
            len(self.blocks) == 6

    def set_target(self, x_f):
        """Keep ``x_f`` (N, n), computed elsewhere (read-only)."""
        x_f = np.asarray(x_f, dtype=float)
        x_f.flags.writeable = False
        self._target = x_f

    def input_vector(self):
        """``B`` (N, n) without forming ``A``."""
        if not self.mechanical:
            return self.full(1)
        if self._B is None:
            M, D = self.blocks[0], self.blocks[3]
            n = M.shape[-1]
            B = np.zeros(self._lead() + (2 * n,))
            if M.ndim == 2:
                B[:, n:] = _solve_shared(M, D[..., np.newaxis])[..., 0]
            else:
                D = np.broadcast_to(D, self._lead() + (n,))
                B[:, n:] = _solve_stack(M, D[..., np.newaxis])[..., 0]
            B.flags.writeable = False
            self._B = B
        return self._B

    def state_space(self, mask):
        """``A`` and ``B`` of the samples in `mask` (bool (N,)) only."""
        if not self.mechanical:
            return self.full(0)[mask], self.full(1)[mask]
        sub = self.take(np.flatnonzero(mask))
        M, C, K, D = sub.blocks[:4]
        return state_matrices(M, C, K, D, (sub.N,))

    # -- samples -------------------------------------------------------------
    def take(self, index):
        """The samples `index` (int array) as new models (views where the
        indexing allows)."""
        index = np.asarray(index)
        blocks = tuple(b[index] if self.stacked(i) else b
                       for i, b in enumerate(self.blocks))
        return ResidualModels(self.kind, blocks, self.scaled, index.size,
                              self.exact)

    def point(self, j):
        """Sample `j` as models of one sample (views)."""
        blocks = tuple(b[j:j + 1] if self.stacked(i) else b
                       for i, b in enumerate(self.blocks))
        return ResidualModels(self.kind, blocks, self.scaled, 1, self.exact)

    def copy(self):
        """Models owning their stacked blocks (shared ones are kept)."""
        blocks = tuple(b.copy() if self.stacked(i) else b
                       for i, b in enumerate(self.blocks))
        return ResidualModels(self.kind, blocks, self.scaled, self.N,
                              self.exact)

    def broadcast(self, N):
        """These models (one sample, or N) as N samples."""
        if self.N == N:
            return self
        if self.N != 1:
            raise ct.ControlDimension(
                f"cannot broadcast {self.N} samples to {N}")
        blocks = tuple(np.broadcast_to(b, (N,) + b.shape[1:])
                       if self.stacked(i) else b
                       for i, b in enumerate(self.blocks))
        return ResidualModels(self.kind, blocks, self.scaled, N, self.exact)

    def freeze(self):
        """Make every block read-only (the caller shares them)."""
        for b in self.blocks:
            if b.flags.writeable:
                b.flags.writeable = False
        return self

    def finite_rows(self):
        """bool (N,): the samples whose blocks are all finite."""
        ok = np.ones(self.N, dtype=bool)
        for i, b in enumerate(self.blocks):
            if self.stacked(i):
                ok &= np.isfinite(b.reshape(b.shape[0], -1)).all(axis=1)
            elif not np.all(np.isfinite(b)):
                ok[:] = False
        return ok

    def row(self, i, j):
        """Block `i` of sample `j` (without the sample axis)."""
        b = self.blocks[i]
        return b[j] if self.stacked(i) else b

    def same_shapes(self, other):
        """Whether `other` has the kind and the per-sample block shapes."""
        if other.kind != self.kind or len(other.blocks) != len(self.blocks):
            return False
        return all(self.row(i, 0).shape == other.row(i, 0).shape
                   for i in range(len(self.blocks)))

    @classmethod
    def concat(cls, parts):
        """Samples of several models in order (one kind, one target kind,
        one size); a block every part shares as one object stays shared."""
        first = parts[0]
        if len({p.scaled for p in parts}) != 1:
            raise ValueError("build must give the same kind of target at "
                             "every parameter value")
        if not all(first.same_shapes(p) for p in parts[1:]):
            raise ct.ControlDimension("build must give plants of one kind and "
                                      "size")
        N = sum(p.N for p in parts)
        blocks = []
        for i, b in enumerate(first.blocks):
            if not any(p._stacked[i] for p in parts) and all(
                    p.blocks[i] is b for p in parts):
                blocks.append(b)
            else:
                blocks.append(np.concatenate([
                    p.blocks[i] if p._stacked[i] else
                    np.broadcast_to(p.blocks[i], (p.N,) + p.blocks[i].shape)
                    for p in parts]))
        return cls(first.kind, blocks, first.scaled, N,
                   all(p.exact for p in parts))


def state_models(A, B, Q, x_f, scaled):
    """Models of state-space arrays (with or without a sample axis)."""
    A = np.asarray(A, dtype=float)
    if A.ndim == 2:
        A, B, Q, x_f = (np.asarray(a, dtype=float)[np.newaxis]
                        for a in (A, B, Q, x_f))
    N = A.shape[0]
    # Copies: the models are cached, the arrays may be the caller's.
    blocks = tuple(np.array(np.broadcast_to(a, (N,) + a.shape[1:]))
                   for a in (A, B, Q, x_f))
    return ResidualModels(_STATE, blocks, scaled, N)


def mechanical_models(M, C, K, D, R, y_f, scaled, batch_size, exact=False):
    """Models of a mechanical system's blocks (`batch_size` None for one
    system; `y_f` None for the equilibrium :math:`K^{-1} D`): stacked blocks of
    length 1 are kept as shared ones."""
    N = 1 if batch_size is None else int(batch_size)
    blocks = []
    given = (M, C, K, D, R) if y_f is None else (M, C, K, D, R, y_f)
    for b, item in zip(given, _ITEM_NDIM[_MECHANICAL]):
        b = np.asarray(b, dtype=float)
        if b.ndim > item and b.shape[0] == 1:
            b = b[0]
        if b.ndim > item and b.shape[0] != N:
            raise ct.ControlDimension("stacked blocks must have one batch "
                                      "length")
        blocks.append(b)
    return ResidualModels(_MECHANICAL, blocks, scaled, N, exact)
