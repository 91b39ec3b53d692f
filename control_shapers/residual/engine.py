r"""The closed-form engine: terminal states and residual energy (Sec. V).

For a plant ``x' = A x + B u`` at rest and the step sequence
:math:`u = \sum_i A_i H(t - T_i)` (a step through a shaper), the state at the
final time ``T_f`` is, by the Van Loan identity (Eqs. 21-23),

    x(T_f) = sum_i A_i Gamma(T_f - T_i),
    Gamma(t) = int_0^t exp(A s) ds B
             = top-right block of expm([[A, B], [0, 0]] t).

The gradients (Eqs. 27-33) are :math:`\partial x / \partial A_i = \Gamma(T_f - T_i)`,
:math:`\partial x / \partial T_i = -A_i e^{A (T_f - T_i)} B` and, when ``T_f`` is the
last
impulse time, the final-time term :math:`\partial x / \partial T_f = \sum_i A_i e^{A
(T_f - T_i)} B`
(Eq. 33).  The residual energy is :math:`F = \sqrt{\tfrac12 e^T Q e}`, ``e = x(T_f) -
x_f`` (Eqs. 15-16).

:class:`ResidualEngine` evaluates all of this at once for many parameter
samples, factoring each sample once and reusing the factorisation for
every call (the plant does not change inside an optimizer), then NumPy
broadcasting over samples and impulses.  Three paths, chosen per sample:
second-order plants ``x = [y, y']`` with classical damping split into
independent scalar modes whose responses have closed forms (rigid-body,
critically damped and overdamped modes included); other plants use one
eigendecomposition; samples whose ``A`` is defective or nearly so fall back
to the matrix exponential of the augmented matrix.  A
:class:`~control_shapers.MechanicalSystem` is factored from its blocks
``M, C, K`` (:mod:`control_shapers.residual._so_modes`) and its energy weighed
block by block, so that its 2n x 2n ``A`` and ``Q`` are formed only for
samples that need the other paths (or when the attributes are read).

The scalar-mode closed forms are in :mod:`control_shapers.residual._kernels`;
without a Jacobian, the terminal state is summed over the steps in modal
coordinates before it is mapped back (no samples x steps x states
arrays).  :func:`terminal_state` is the engine's function form.  The residual energy
functions are in :mod:`control_shapers.residual.energy`; this module computes
numbers only and knows nothing of plots.
"""


import control as ct
import numpy as np
import scipy.linalg
from scipy.integrate import solve_ivp

from .. import _validate
from .._threads import single_blas_thread
from ..plants._adapt import as_residual_models
from ..plants._building import _point_text
from ..plants._matrices import matvec as _matvec
from ..plants.uncertain import UncertainPlant
from ..shapers.shaper import Shaper
from ..shapers.smoother import Smoother
from ._kernels import mode_responses as _mode_responses
from ._kernels import phi1_times as _phi1_times
from ._so_modes import COND_LIMIT as _COND_LIMIT
from ._so_modes import NonFinite as _NonFinite
from ._so_modes import mechanical_modes as _mechanical_modes
from ._so_modes import safe_inv as _safe_inv
from ._so_modes import second_order_modes as _second_order_modes

__all__ = ["ResidualEngine", "IntegrationEngine", "terminal_state"]

# Largest number of samples evaluated at once by the public functions
# (terminal_state, residual_energy, residual_energy_gradient); larger
# batches are built, factored and evaluated chunk by chunk so that memory
# stays bounded.  The chunk also shrinks with the number of states.
_CHUNK = 1 << 14
_CHUNK_ELEMENTS = 1 << 18


# Up to this many entries (samples x states^2) a mechanical system's Q is
# formed and applied in one product.
_SMALL_Q = 1 << 12


def _chunk_size(nstates):
    """Samples per chunk for plants with `nstates` states."""
    return int(max(256, min(_CHUNK, _CHUNK_ELEMENTS // max(nstates, 1) ** 2)))


def _expm_last_column(mats):
    """Last column of ``expm`` of a stack of matrices (..., p, p)."""
    return scipy.linalg.expm(mats)[..., -1]


class ResidualEngine:
    r"""Closed-form terminal states and residual energy over many samples.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The plant; an :class:`UncertainPlant` is evaluated at `params`.
    params : array_like or dict, optional
        Parameter samples of an :class:`UncertainPlant` ((N, nparams)
        array or dict of arrays; default: its nominal parameters).  Must
        be None for a fixed plant.
    Q : array_like, optional
        Residual weight of a state-space plant (see
        :func:`~control_shapers.plants.mechanical.residual_model`).
    target : array_like, optional
        Fixed target of a plant that is not an :class:`UncertainPlant`
        (see :func:`~control_shapers.plants.mechanical.residual_model`).
    cache : bool
        Keep the built models in the UncertainPlant's cache (default);
        False for samples used once.

    Notes
    -----
    Every method takes the step amplitudes ``A_i`` and times ``T_i`` (s)
    of the command :math:`u = \sum_i A_i H(t - T_i)` and an optional final time
    ``t_final`` (default: the last entry of `times`, which then moves with
    it).  Results have a leading axis of length N, the number of samples.

    Examples
    --------
    >>> import control_shapers as cs
    >>> plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    >>> engine = cs.ResidualEngine(plant)
    >>> zv = cs.ZV(1.0, 0.1)
    >>> float(engine.energy_squared(zv.amplitudes, zv.times)[0]) < 1e-20
    True
    """

    def __init__(self, plant, params=None, *, Q=None, target=None,
                 cache=True):
        cache = _validate.boolean(cache, "cache")
        models, self.params, self._scaling = as_residual_models(
            plant, params, Q=Q, target=target, cache=cache)
        self._names = None if self.params is None else plant.names
        self._models = models
        self.scaled_target = models.scaled
        self._B = models.input_vector()
        # The energy weight block by block for a mechanical system
        # (Q = blockdiag(K + R, M) is never formed), unless it is small:
        # one product with Q is then the cheaper call (design loops).
        if models.mechanical and models.N * models.nstates ** 2 > _SMALL_Q:
            M, K, R = models.blocks[0], models.blocks[2], models.blocks[4]
            self._weights = (K + R if R.any() else K, M)
        else:
            self._weights = None
        self._Q_all = None        # Q (N, n, n), when applied whole
        self._factor()
        if not models.has_target() and self._so.all() and \
                models.unit_mass():
            models.set_target(self._equilibrium())
        self.target = models.target

    @property
    def nsamples(self):
        """Number of parameter samples N."""
        return self._models.N

    @property
    def nstates(self):
        """Number of states n."""
        return self._models.nstates

    @property
    def paths(self):
        """How each sample is evaluated, an (N,) array of strings.

        ``'second_order'``: independent second-order modes in closed form
        (classically damped mechanical samples); ``'modal'``: the
        eigendecomposition of ``A`` (diagonalisable samples);
        ``'expm'``: matrix exponentials (defective or ill-conditioned
        samples).  All three give the same numbers to rounding; the
        first is the fastest.

        Examples
        --------
        >>> import control_shapers as cs
        >>> cs.ResidualEngine(cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)).paths
        array(['second_order'], dtype='<U12')
        """
        out = np.full(self.nsamples, "expm", dtype="<U12")
        out[self._modal] = "modal"
        out[self._so] = "second_order"
        return out

    @property
    def A(self):
        """State matrices (N, n, n) of the samples (read-only; formed on
        first access for a mechanical system).  Like :attr:`B`, :attr:`Q`
        and :attr:`target`, in the engine's realisation: the
        continuous-time equivalent of a sampled plant, balanced when the
        plant's own realisation is ill-conditioned (:meth:`state` and
        :meth:`error` of a fixed plant are in its own coordinates)."""
        return self._models.as_tuple()[0]

    @property
    def B(self):
        """Input vectors (N, n) of the samples (read-only)."""
        return self._B

    @property
    def Q(self):
        """Residual weights (N, n, n) of the samples (read-only; formed on
        first access for a mechanical system)."""
        return self._models.as_tuple()[2]

    def _factor(self):
        """Factor every sample once (the plant does not change between
        calls).

        Three disjoint sets of samples: ``_so`` (classically damped
        second-order plants: independent scalar modes with closed-form
        responses, rigid-body modes included), ``_modal`` (a
        well-conditioned eigendecomposition of ``A``) and the rest, which
        use the matrix exponential of the augmented Van Loan matrix.
        """
        N, n = self.nsamples, self.nstates
        models = self._models
        try:
            so = _mechanical_modes(models) if models.mechanical else None
            if so is None:
                so = _second_order_modes(*models.as_tuple()[:2])
        except _NonFinite as exc:
            where = "" if self.params is None else " at " + _point_text(
                self._names, self.params[exc.sample])
            raise ValueError(
                f"the plant{where} overflows: M^-1 K, M^-1 C or M^-1 D (the "
                "squared natural frequencies, in (rad/s)^2, the dampings "
                "and the input gains) are not finite in floating point; "
                "rescale its units") from None
        if so is None:
            self._so = np.zeros(N, dtype=bool)
            self._so_w2 = self._so_c = np.zeros((0, max(n // 2, 1)))
            self._so_W = np.zeros((0, max(n // 2, 1), max(n // 2, 1)))
        else:
            self._so, self._so_w2, self._so_c, self._so_W = so
        # Modes that are free rigid bodies at every sample (w2 = c = 0,
        # e.g. a floating oscillator's) have the exact responses
        # (tau^2/2, tau, 1): the kernel runs on the other modes only.
        self._so_rigid = np.all((self._so_w2 == 0) & (self._so_c == 0),
                                axis=0) if self._so_w2.shape[0] else \
            np.zeros(self._so_w2.shape[1], dtype=bool)
        rest = ~self._so
        self._modal = np.zeros(N, dtype=bool)
        self._lam = np.zeros((0, n), dtype=complex)
        self._V = np.zeros((0, n, n), dtype=complex)
        self._c = np.zeros((0, n), dtype=complex)
        A_fall, B_fall = np.zeros((0, n, n)), np.zeros((0, n))
        if rest.any():
            # Only these samples' state matrices are formed.
            A_rest, B_rest = models.state_space(rest)
            lam, V = np.linalg.eig(A_rest)
            V = V.astype(complex, copy=False)
            with np.errstate(all="ignore"):
                Vinv = _safe_inv(V)
                # 1-norm condition number (no SVD needed).
                cond = (np.abs(V).sum(axis=1).max(axis=1)
                        * np.abs(Vinv).sum(axis=1).max(axis=1))
            good = np.isfinite(cond) & (cond < _COND_LIMIT)
            idx = np.flatnonzero(rest)
            self._modal[idx[good]] = True
            self._lam = lam[good].astype(complex, copy=False)
            self._V = V[good]
            self._c = np.einsum("sij,sj->si", Vinv[good],
                                B_rest[good].astype(complex))
            A_fall, B_fall = A_rest[~good], B_rest[~good]
        fallback = ~(self._so | self._modal)
        self._fallback = fallback
        # Augmented Van Loan matrices of the remaining samples.
        aug = np.zeros((A_fall.shape[0], n + 1, n + 1))
        aug[:, :n, :n] = A_fall
        aug[:, :n, n] = B_fall
        self._aug = aug

    def _equilibrium(self):
        """:math:`x_f = [K^{-1} D, 0]` from the modes (each rests at ``1 / w2``;
        no rigid-body mode with this target).  For unit masses only: the
        modes are ``K``'s, as accurate as a solve (``M^-1/2`` would add
        its condition number)."""
        if self._so_W.shape[1] == 1:
            y_f = self._so_W[:, :, 0] / self._so_w2
        else:
            y_f = _matvec(self._so_W, 1.0 / self._so_w2)
        return np.concatenate([y_f, np.zeros_like(y_f)], axis=1)

    @staticmethod
    def _put(out, mask, values):
        """``out[mask] = values`` without a copy when every sample is in."""
        if mask.all():
            out[...] = values
        else:
            out[mask] = values

    def _gamma(self, tau):
        r"""``Gamma(tau_k)`` and :math:`e^{A \tau_k} B` for delays ``tau`` (k,).

        Returns two real arrays of shape (N, k, n).  Zero delays (the
        last step of a sequence ending at its final time) are exact:
        every path gives ``Gamma(0) = 0`` exactly, and :math:`e^{0} B = B` is
        set (the paths give it to rounding).
        """
        gamma, expb = self._gamma_all(tau)
        zero = tau == 0
        if zero.any():
            expb[:, zero] = self.B[:, np.newaxis, :]
        return gamma, expb

    def _so_modal(self, tau):
        """Modal step and impulse responses (S, k, m) of the second-order
        samples, and the map ``W`` to displacements."""
        t = tau[np.newaxis, :, np.newaxis]
        rigid = self._so_rigid
        if not rigid.any() or rigid.all():
            return _mode_responses(self._so_w2[:, np.newaxis, :],
                                   self._so_c[:, np.newaxis, :], t)
        S, m, k = self._so_w2.shape[0], rigid.size, tau.size
        g, h, hp = (np.empty((S, k, m)) for _ in range(3))
        flex = ~rigid
        g[..., flex], h[..., flex], hp[..., flex] = _mode_responses(
            self._so_w2[:, np.newaxis, flex], self._so_c[:, np.newaxis, flex],
            t)
        g[..., rigid] = 0.5 * t * t
        h[..., rigid] = t
        hp[..., rigid] = 1.0
        return g, h, hp

    def _so_sums(self, amplitudes, tau):
        r""":math:`\sum_k A_k g(\tau_k)` and :math:`\sum_k A_k h(\tau_k)` (S, m) of the
        second-order samples' modes: the kernel runs with the delays on
        the last axis, so that the sums are one matrix-vector product,
        and free rigid-body modes are the exact sums of ``tau^2/2`` and
        ``tau``."""
        rigid = self._so_rigid
        w2, c = self._so_w2, self._so_c
        S, m, k = w2.shape[0], rigid.size, tau.size
        if rigid.all():
            return (np.full((S, m), 0.5 * (amplitudes @ (tau * tau))),
                    np.full((S, m), amplitudes @ tau))
        mixed = rigid.any()
        if mixed:
            w2, c = w2[:, ~rigid], c[:, ~rigid]
        g, h, _ = _mode_responses(w2[..., np.newaxis], c[..., np.newaxis],
                                  tau)
        gq = (g.reshape(-1, k) @ amplitudes).reshape(S, -1)
        hq = (h.reshape(-1, k) @ amplitudes).reshape(S, -1)
        if not mixed:
            return gq, hq
        G, H = np.empty((S, m)), np.empty((S, m))
        G[:, ~rigid], H[:, ~rigid] = gq, hq
        G[:, rigid] = 0.5 * (amplitudes @ (tau * tau))
        H[:, rigid] = amplitudes @ tau
        return G, H

    def _terminal(self, amplitudes, tau):
        r""":math:`x(T_f) = \sum_k A_k \Gamma(\tau_k)` (N, n), contracted over the
        steps in modal coordinates before mapping back (no (N, k, n)
        arrays on the closed-form paths)."""
        N, n = self.nsamples, self.nstates
        x = np.empty((N, n))
        if self._so.any():
            m = n // 2
            # (S, m) sums over the steps, then displacements W @ q.
            gq, hq = self._so_sums(amplitudes, tau)
            if m == 1:
                W = self._so_W[:, :, 0]
                gy, gv = W * gq, W * hq
            else:
                gy = _matvec(self._so_W, gq)
                gv = _matvec(self._so_W, hq)
            self._put(x, self._so, np.concatenate([gy, gv], axis=-1))
        if self._modal.any():
            lam = self._lam[:, np.newaxis, :]
            t = tau[np.newaxis, :, np.newaxis]
            q = np.matmul(amplitudes.astype(complex),
                          _phi1_times(lam, t)) * self._c
            self._put(x, self._modal,
                      np.matmul(self._V, q[..., np.newaxis])[..., 0].real)
        if self._aug.shape[0]:
            mats = self._aug[:, np.newaxis] * tau[np.newaxis, :, np.newaxis,
                                                  np.newaxis]
            g = _expm_last_column(mats)[..., :n]
            self._put(x, self._fallback, np.matmul(amplitudes, g))
        return x

    def _gamma_all(self, tau):
        """:meth:`_gamma` on every delay, path by path."""
        N, n, k = self.nsamples, self.nstates, tau.size
        gamma = np.empty((N, k, n))
        expb = np.empty((N, k, n))
        if self._so.any():
            m = n // 2
            g, h, hp = self._so_modal(tau)
            if m == 1:
                W = self._so_W[:, :, 0][:, np.newaxis, :]   # (S, 1, 1)
                gy, gv, ev = W * g, W * h, W * hp
            else:
                Wt = np.swapaxes(self._so_W, 1, 2)
                gy, gv, ev = g @ Wt, h @ Wt, hp @ Wt
            # Gamma = [y, y'] of the step response; exp(A tau) B = its
            # derivative [y', y''].
            if self._so.all():
                gamma[..., :m], gamma[..., m:] = gy, gv
                expb[..., :m], expb[..., m:] = gv, ev
            else:
                gamma[self._so] = np.concatenate([gy, gv], axis=-1)
                expb[self._so] = np.concatenate([gv, ev], axis=-1)
        if self._modal.any():
            lam = self._lam[:, np.newaxis, :]
            t = tau[np.newaxis, :, np.newaxis]
            c = self._c[:, np.newaxis, :]
            gm = _phi1_times(lam, t) * c
            em = np.exp(lam * t) * c
            # Back to physical coordinates: V @ (modal vector) for each k.
            Vt = np.swapaxes(self._V, 1, 2)
            self._put(gamma, self._modal, (gm @ Vt).real)
            self._put(expb, self._modal, (em @ Vt).real)
        if self._aug.shape[0]:
            mats = self._aug[:, np.newaxis] * tau[np.newaxis, :, np.newaxis,
                                                  np.newaxis]
            g = _expm_last_column(mats)[..., :n]
            self._put(gamma, self._fallback, g)
            A, B = self._aug[:, :n, :n], self._aug[:, :n, n]
            self._put(expb, self._fallback,
                      g @ np.swapaxes(A, 1, 2) + B[:, np.newaxis, :])
        return gamma, expb

    @staticmethod
    def _steps(amplitudes, times, t_final, ordered=True):
        """Validated ``(amplitudes, times, t_final, tied)``.

        With `ordered` False, steps after a default final time are
        allowed (negative delays, the analytic continuation that the
        designers' root finders step through); public calls refuse them.
        """
        amplitudes = _validate.real_array(amplitudes, "amplitudes",
                                          finite=True)
        times = _validate.real_array(times, "times", finite=True)
        for arr, name in ((amplitudes, "amplitudes"), (times, "times")):
            if arr.ndim > 1:
                raise ct.ControlDimension(f"{name} must be 1-D, got shape "
                                          f"{arr.shape}")
        amplitudes, times = amplitudes.reshape(-1), times.reshape(-1)
        if amplitudes.shape != times.shape or amplitudes.size == 0:
            raise ct.ControlDimension("amplitudes and times must have the "
                                      "same nonzero length")
        tied = t_final is None
        if tied:
            # The default final time is the last step; an earlier step
            # after it would be a step in the future.  Rounding (an
            # optimizer's ordering constraint) is tolerated.
            tf = times[-1]
            tol = 1e-9 * max(1.0, float(np.abs(times).max()))
            if ordered and np.any(times > tf + tol):
                raise ValueError(
                    "times must end with their largest entry when t_final "
                    f"is not given (last {tf:g} s, largest "
                    f"{times.max():g} s): sort them or pass t_final")
        else:
            tf = _validate.real_scalar(t_final, "t_final")
            if np.any(times > tf):
                raise ValueError(f"t_final must be >= every step time "
                                 f"({times.max():g} s), got {tf:g}")
        return amplitudes, times, tf, tied

    @single_blas_thread
    def state(self, amplitudes, times, t_final=None, *, jacobian=False):
        """Terminal state ``x(T_f)`` of the step sequence.

        Parameters
        ----------
        amplitudes, times : array_like
            Step amplitudes and times (s), same length k.
        t_final : float, optional
            Final time (s); default ``times[-1]``.
        jacobian : bool
            Also return the derivatives.

        Returns
        -------
        x : ndarray (N, n)
            Terminal states.
        dx_damplitudes, dx_dtimes : ndarray (N, n, k)
            With `jacobian`: derivatives with respect to every amplitude
            and time; when `t_final` is None the last time's column
            includes the final-time term (Eq. 33).

        Raises
        ------
        ValueError
            For non-finite amplitudes or times, a `t_final` before a step,
            or (without `t_final`) a step after the last one: the steps
            need not be sorted, but the final time must follow them all.
        """
        jacobian = _validate.boolean(jacobian, "jacobian")
        return self._unbalance(
            self._state(self._steps(amplitudes, times, t_final), jacobian))

    def _unbalance(self, out):
        return _unbalanced(out, self._scaling)

    def _state(self, steps, jacobian):
        """:meth:`state` of validated steps (see :meth:`_steps`)."""
        amplitudes, times, tf, tied = steps
        if not jacobian:
            return self._terminal(amplitudes, tf - times)
        gamma, expb = self._gamma(tf - times)
        x = np.einsum("k,ski->si", amplitudes, gamma)
        dx_damplitudes = np.swapaxes(gamma, 1, 2)
        dx_dtimes = -amplitudes[np.newaxis, np.newaxis, :] * np.swapaxes(
            expb, 1, 2)
        if tied:
            dx_dtimes[:, :, -1] += np.einsum("k,ski->si", amplitudes, expb)
        return x, dx_damplitudes, dx_dtimes

    @single_blas_thread
    def error(self, amplitudes, times, t_final=None, *, jacobian=False):
        r"""State error ``e = x(T_f) - x_f``.

        ``x_f`` is the plant's target: the unit-input equilibrium scaled by
        the final input level :math:`\sum_i A_i`, or a fixed target.

        Parameters
        ----------
        amplitudes, times : array_like
            Step amplitudes and times (s), same length k.
        t_final : float, optional
            Final time (s); default ``times[-1]``.
        jacobian : bool
            Also return the derivatives.

        Returns
        -------
        e : ndarray (N, n)
            State errors.
        de_damplitudes, de_dtimes : ndarray (N, n, k)
            With `jacobian`: derivatives as for :meth:`state` (the scaled
            target depends on the amplitudes too).
        """
        jacobian = _validate.boolean(jacobian, "jacobian")
        return self._unbalance(
            self._error(self._steps(amplitudes, times, t_final), jacobian))

    def _error(self, steps, jacobian):
        """:meth:`error` of validated steps (see :meth:`_steps`)."""
        out = self._state(steps, jacobian)
        x = out[0] if jacobian else out
        e = self._target_error(x, float(np.sum(steps[0])))
        if not jacobian:
            return e
        de_damplitudes = out[1]
        if self.scaled_target:
            de_damplitudes = de_damplitudes - self.target[:, :, np.newaxis]
        return e, de_damplitudes, out[2]

    def _target_error(self, x, level):
        """``x - x_f``: the target scaled by the command's final `level`
        (for a scaled target)."""
        return x - (level if self.scaled_target else 1.0) * self.target

    def _energy_of(self, e):
        r""":math:`\tfrac12 e^T Q e` (N,) and ``Q e`` (N, n)."""
        Qe = self._weigh(e)
        return 0.5 * np.einsum("si,si->s", e, Qe), Qe

    @single_blas_thread
    def energy_squared(self, amplitudes, times, t_final=None, *,
                       gradient=False):
        r"""Squared residual energy :math:`F^2 = \tfrac12 e^T Q e` at every sample.

        The square of :meth:`residual_energy` (and of
        :func:`~control_shapers.residual_energy`), which is smooth where
        ``F = 0``: the objective the designers use.

        Parameters
        ----------
        amplitudes, times : array_like
            Step amplitudes and times (s), same length k.
        t_final : float, optional
            Final time (s); default ``times[-1]``.
        gradient : bool
            Also return the derivatives.

        Returns
        -------
        J : ndarray (N,)
            ``F**2`` (units of the energy).
        dJ_damplitudes, dJ_dtimes : ndarray (N, k)
            With `gradient`: derivatives with respect to the amplitudes
            and the times (per second; see :meth:`state` for the
            final-time term).
        """
        gradient = _validate.boolean(gradient, "gradient")
        return self._energy_squared(self._steps(amplitudes, times, t_final),
                                    gradient)

    def _energy_squared(self, steps, gradient):
        """:meth:`energy_squared` of validated steps (see :meth:`_steps`)."""
        out = self._error(steps, gradient)
        e = out[0] if gradient else out
        J, Qe = self._energy_of(e)
        if not np.all(np.isfinite(J)):
            self._refuse_overflow(J)
        if not gradient:
            return J
        Qr = Qe[:, np.newaxis, :]
        return (J, np.matmul(Qr, out[1])[:, 0], np.matmul(Qr, out[2])[:, 0])

    def _refuse_overflow(self, J):
        """Raise on a non-finite residual energy, naming the sample: the
        plant's realisation overflows the closed form even balanced, and
        no result built on it can be certified."""
        i = int(np.argmax(~np.isfinite(J)))
        where = "the plant" if self.params is None else (
            "the plant at " + ", ".join(
                f"{k}={float(v)!r}" for k, v in zip(self._names,
                                                    self.params[i])))
        raise ValueError(
            f"the residual energy of {where} is not finite ({J[i]}): "
            "F**2 overflows (rescale the plant's input gain D or the "
            "weight Q) or its realisation overflows the closed form (give "
            "a better conditioned realisation, such as a modal form, or a "
            "lower-order delay approximation)")

    def _weigh(self, e):
        """``Q e`` (N, n): for a mechanical system :math:`[(K + R) e_y,
        M e_v]`, a shared block applied once to every sample."""
        if self._weights is None:
            if self._Q_all is None:
                self._Q_all = self.Q
            return _matvec(self._Q_all, e)
        m = e.shape[1] // 2
        return np.concatenate([_apply(w, part) for w, part in
                               zip(self._weights, (e[:, :m], e[:, m:]))],
                              axis=1)

    @single_blas_thread
    def residual_energy(self, amplitudes, times, t_final=None):
        r"""Residual energy :math:`F = \sqrt{\tfrac12 e^T Q e}` at every sample.

        Parameters
        ----------
        amplitudes, times : array_like
            Step amplitudes and times (s), same length k.
        t_final : float, optional
            Final time (s); default ``times[-1]``.

        Returns
        -------
        F : ndarray (N,)
            Residual energy (square root of the energy's units).
        """
        return np.sqrt(np.maximum(
            self.energy_squared(amplitudes, times, t_final), 0))

    # -- a smoother's command ------------------------------------------
    def smoother_state(self, smoother, t_final=None):
        r"""Terminal state after a unit step through a smoother.

        The command :math:`u(t) = \int_0^t w` is a polynomial of degree
        ``d + 1`` on each piece of the kernel, so each piece is one block
        of the Van Loan exponential: ``expm`` of ``[[A h, B h, 0], [0, 0,
        N]]`` with ``N`` a chain of ``d + 1`` integrators (one exponential
        per distinct piece width, stacked over the samples), exact.

        Parameters
        ----------
        smoother : Smoother
            The kernel ``w`` (any area; the command ends at its area).
        t_final : float, optional
            Final time in seconds, >= the smoother's duration (default
            the duration).

        Returns
        -------
        ndarray (N, n)
            The terminal states.
        """
        return self._unbalance(self._smoother_state(smoother, t_final))

    def _smoother_state(self, smoother, t_final):
        """:meth:`smoother_state` in the engine's realisation."""
        smoother = _smoother(smoother)
        tf = smoother.duration if t_final is None else _validate.real_scalar(
            t_final, "t_final")
        if tf < smoother.duration:
            raise ValueError(f"t_final must be >= the smoother's duration "
                             f"({smoother.duration:g} s), got {tf:g}")
        A, B = np.asarray(self.A), np.asarray(self.B)
        breaks, coef = smoother.breakpoints, smoother.coefficients
        widths = np.diff(breaks)
        blocks = {}
        x = np.zeros(B.shape)
        level = 0.0
        for k, h in enumerate(widths.tolist()):
            if h not in blocks:
                blocks[h] = _polynomial_input_blocks(A, B, h,
                                                     coef.shape[1] - 1)
            phi, cols = blocks[h]
            # u on the piece in powers of v in [0, 1]: level + h b_j
            # v**(j+1) / (j+1); column m of the chain is the response to
            # v**m / m!.
            g = np.concatenate(([level], h * coef[k] / np.arange(
                1, coef.shape[1] + 1)))
            weights = g * _factorials(g.size)
            x = _apply(phi, x) + np.einsum("m,smi->si", weights, cols)
            level += float(g[1:].sum())
        rest = tf - smoother.duration
        if rest > 0:
            phi, cols = _polynomial_input_blocks(A, B, rest, 0)
            x = _apply(phi, x) + level * cols[:, 0]
        return x

    def smoother_energy(self, smoother, t_final=None):
        r"""Residual energy ``F`` after a unit step through a smoother.

        :math:`F = \sqrt{\tfrac12 e^T Q e}`, ``e = x(T_f) - x_f`` with the target
        scaled by the smoother's area (as :meth:`error` scales it by the
        sum of the amplitudes).

        Parameters
        ----------
        smoother : Smoother
            The kernel.
        t_final : float, optional
            Final time (s), >= the duration (default the duration).

        Returns
        -------
        F : ndarray (N,)
            Residual energy at every sample.
        """
        e = self._target_error(self._smoother_state(smoother, t_final),
                               smoother.dcgain())
        J = self._energy_of(e)[0]
        return np.sqrt(np.maximum(J, 0.0))

    # Pickle and deepcopy restore arrays writeable: the read-only ones
    # (params, target, the input vector) stay read-only.
    __getstate__ = _validate.readonly_state
    __setstate__ = _validate.restore_readonly_state


# Most periods of the fastest mode one IntegrationEngine call integrates:
# solve_ivp's steps grow with them (1.6e4 periods of a 1 rad/s mode take
# 8 s), and a longer span would run for hours.
_MAX_PERIODS = 1e5


class IntegrationEngine(ResidualEngine):
    r"""Terminal states by numerical integration, for comparison only.

    The same interface as :class:`ResidualEngine`, but the state is found
    by integrating :math:`\dot x = A x + B u` over every constant segment of the
    command with :func:`scipy.integrate.solve_ivp` (RK45, ``rtol`` and
    ``atol`` given), the samples stacked into one system (vectorised over
    the samples, as a careful simulation-in-the-loop optimizer would be,
    with the tolerances divided by the square root of the number of
    samples, so that each sample is integrated as accurately as on its
    own).  The divided tolerances are floored at :math:`100 \varepsilon`
    (2.2e-14, the smallest relative tolerance solve_ivp honours) and at
    the smallest normal float: with `rtol` below
    :math:`100 \varepsilon \sqrt{N}` (for instance `rtol` 1e-13 and
    :math:`N \ge 21` samples) each sample is integrated less accurately
    than on its own.  Derivatives are forward
    finite differences of simulations.  It reproduces the paper's
    Table 1 comparison; do not use it for design.

    Parameters
    ----------
    plant, params, Q
        As for :class:`ResidualEngine`.
    rtol, atol : float
        Integration tolerances: `rtol` in [1e-13, 1e-3] (solve_ivp loops
        for ever on NaN and is meaningless above), `atol` finite and > 0.

    Notes
    -----
    The time integrated, from the first step to the final time, is at
    most 1e5 periods :math:`2 \pi / |\lambda|` of
    the fastest mode (the eigenvalue of largest modulus over the
    samples): the solver's number of steps grows with it, and beyond it
    a call would run for minutes or hours.  A longer `t_final` raises
    ``ValueError``.
    """

    def __init__(self, plant, params=None, *, Q=None, rtol=1e-10, atol=1e-12):
        rtol = _validate.real_scalar(rtol, "rtol")
        if not 1e-13 <= rtol <= 1e-3:
            raise ValueError(f"rtol must be in [1e-13, 1e-3], got {rtol}")
        atol = _validate.real_scalar(atol, "atol")
        # A subnormal atol overflows solve_ivp's error norm.
        if not np.finfo(float).tiny <= atol <= 1e-3:
            raise ValueError(f"atol must be in [{np.finfo(float).tiny:g}, "
                             f"1e-3], got {atol}")
        super().__init__(plant, params, Q=Q)
        self.rtol, self.atol = rtol, atol
        self._fastest_rate = None  # max |eigenvalue|, on first use

    def _steps(self, amplitudes, times, t_final, ordered=True):
        """:meth:`ResidualEngine._steps`, and the time span bounded by
        ``_MAX_PERIODS`` periods of the fastest mode."""
        steps = ResidualEngine._steps(amplitudes, times, t_final, ordered)
        span = float(steps[2] - steps[1].min())
        if self._fastest_rate is None:
            A = np.asarray(self.A)
            self._fastest_rate = float(np.abs(np.linalg.eigvals(A)).max(
                initial=0.0)) if A.size else 0.0
        periods = span * self._fastest_rate / (2 * np.pi)
        if periods > _MAX_PERIODS:
            raise ValueError(
                f"t_final must be within {_MAX_PERIODS:g} periods of "
                f"the fastest mode after the first step (here "
                f"{_MAX_PERIODS * 2 * np.pi / self._fastest_rate:.6g} s"
                f" after it), got {float(steps[2]):g} s ({periods:.3g} "
                "periods): the integration would not end in reasonable "
                "time; use ResidualEngine (closed form) for long horizons")
        return steps

    def _simulate(self, amplitudes, times, tf):
        order = np.argsort(times, kind="stable")
        bounds = np.append(times[order], tf)
        levels = np.cumsum(amplitudes[order])
        N, n = self.nsamples, self.nstates
        A = np.broadcast_to(np.asarray(self.A), (N, n, n))
        B = np.broadcast_to(np.asarray(self.B), (N, n)).ravel()

        def rhs(t, z, b):
            return np.matmul(A, z.reshape(N, n, 1)).ravel() + b

        # solve_ivp bounds the RMS error over all N n components: divided
        # by sqrt(N), the tolerances bound every sample's own RMS error as
        # an integration of that sample alone would.
        shrink = np.sqrt(N)
        rtol = max(self.rtol / shrink, 100 * np.finfo(float).eps)
        atol = max(self.atol / shrink, np.finfo(float).tiny)
        z = np.zeros(N * n)
        for level, t0, t1 in zip(levels, bounds[:-1], bounds[1:]):
            if t1 <= t0:
                continue
            sol = solve_ivp(rhs, (t0, t1), z, args=(B * level,),
                            rtol=rtol, atol=atol)
            z = sol.y[:, -1]
        return z.reshape(N, n)

    def state(self, amplitudes, times, t_final=None, *, jacobian=False):
        """Terminal state ``x(T_f)`` by ``scipy.integrate.solve_ivp``.

        Parameters
        ----------
        amplitudes, times : array_like
            Step amplitudes and times (s), same length k.
        t_final : float, optional
            Final time (s); default ``times[-1]``.
        jacobian : bool
            Also return the derivatives.

        Returns
        -------
        x : ndarray (N, n)
            Terminal states.
        dx_damplitudes, dx_dtimes : ndarray (N, n, k)
            With `jacobian`: forward finite differences (step 1e-7).
        """
        jacobian = _validate.boolean(jacobian, "jacobian")
        return self._unbalance(
            self._state(self._steps(amplitudes, times, t_final), jacobian))

    def _state(self, steps, jacobian):
        """:meth:`state` of validated steps, by integration."""
        amplitudes, times, tf, tied = steps
        x = self._simulate(amplitudes, times, tf)
        if not jacobian:
            return x
        k = amplitudes.size
        dx_damplitudes = np.empty(x.shape + (k,))
        dx_dtimes = np.empty(x.shape + (k,))
        step = 1e-7
        for i in range(k):
            da = amplitudes.copy()
            da[i] += step
            dx_damplitudes[..., i] = (self._simulate(da, times, tf) - x) / step
            dt = times.copy()
            dt[i] += step
            tf_i = dt[-1] if tied else tf
            dx_dtimes[..., i] = (self._simulate(amplitudes, dt, tf_i) - x) / step
        return x, dx_damplitudes, dx_dtimes


def _apply(mat, vec):
    """``mat @ vec`` per sample for a shared (m, m) or stacked matrix."""
    if mat.ndim == 2:
        return vec @ mat.T
    return _matvec(mat, vec)


def _engine(plant, params, Q=None):
    return ResidualEngine(plant, params, Q=Q)


def _chunked(plant, params, Q, evaluate):
    """``evaluate(engine)`` over the samples of `plant`, chunk by chunk.

    For an :class:`UncertainPlant` with more samples than one chunk (see
    :func:`_chunk_size`), each chunk is built, factored and evaluated in
    turn and the results (arrays with a leading sample axis, or tuples of
    them) are concatenated, so that memory stays bounded; the plant's
    model cache is bypassed for such batches.  Otherwise one engine.
    """
    if isinstance(plant, UncertainPlant) and Q is None:
        params = plant.as_params(params)
        N = params.shape[0]
        # The number of states is known after building one sample.
        if N > _CHUNK:
            n = plant.residual_models(params[:1], cache=False).nstates
            size = _chunk_size(n)
            parts = []
            for start in range(0, N, size):
                chunk = params[start:start + size]
                engine = ResidualEngine(plant, chunk, cache=False)
                parts.append(evaluate(engine))
            if isinstance(parts[0], tuple):
                return tuple(np.concatenate(p) for p in zip(*parts))
            return np.concatenate(parts)
    return evaluate(_engine(plant, params, Q))


def _instance(value, kind, name):
    """`value`, checked to be a `kind` (the argument `name`)."""
    if not isinstance(value, kind):
        raise TypeError(f"{name} must be a control_shapers.{kind.__name__}, "
                        f"got {type(value).__name__}")
    return value


def _shaper(shaper):
    return _instance(shaper, Shaper, "shaper")


def _squeeze(values, plant):
    """Drop the sample axis for a single plant."""
    batched = isinstance(plant, UncertainPlant) or getattr(
        plant, "batch_size", None) is not None
    return values if batched else values[0]


def terminal_state(plant, shaper, params=None, *, t_final=None):
    r"""State of the plant at the final time after a step through `shaper`.

    The command is :math:`u = \sum_i A_i H(t - T_i)` (amplitudes need not sum
    to 1; negative steps allowed), from rest; the state is computed in
    closed form (Van Loan, Eqs. 21-23), without numerical integration.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        Continuous-time plant with one input.
    shaper : Shaper or Smoother
        The step amplitudes and times (s), or a smoother (a unit step
        through it: :meth:`ResidualEngine.smoother_state`).
    params : array_like or dict, optional
        Parameter samples of an :class:`UncertainPlant` (default: its
        nominal parameters).
    t_final : float, optional
        Final time in seconds (default: the shaper's last impulse time).

    Returns
    -------
    ndarray
        The state (n,) for a fixed plant, (N, n) for an UncertainPlant.

    Examples
    --------
    >>> import control_shapers as cs
    >>> plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    >>> x = cs.terminal_state(plant, cs.ZV(1.0, 0.1))
    >>> x.round(10) + 0.0
    array([1., 0.])
    """
    if isinstance(shaper, Smoother):
        def evaluate(engine):
            return engine.smoother_state(shaper, t_final)
    else:
        shaper = _shaper(shaper)

        def evaluate(engine):
            return engine.state(shaper.amplitudes, shaper.times, t_final)
    return _squeeze(_chunked(plant, params, None, evaluate), plant)


def _smoother(smoother):
    return _instance(smoother, Smoother, "smoother")


def _factorials(n):
    return np.cumprod(np.concatenate(([1.0], np.arange(1.0, n))))


def _polynomial_input_blocks(A, B, h, degree):
    """:math:`e^{A h}` (N, n, n) and the responses (N, degree + 2, n) over
    ``[0, h]`` to the inputs :math:`(s / h)^m / m!`, ``m = 0..degree + 1``
    (the Van Loan exponential of the plant with a chain of integrators,
    in the time ``s / h``)."""
    N, n = B.shape
    m = degree + 2
    M = np.zeros((N, n + m, n + m))
    M[:, :n, :n] = A * h
    M[:, :n, n] = B * h
    M[:, n + np.arange(m - 1), n + 1 + np.arange(m - 1)] = 1.0
    E = scipy.linalg.expm(M)
    return E[:, :n, :n], np.swapaxes(E[:, :n, n:], 1, 2)


def _command_energy(engine, design, t_final):
    """Residual energy of a shaper's or a smoother's command."""
    if isinstance(design, Smoother):
        return engine.smoother_energy(design, t_final)
    return engine.residual_energy(design.amplitudes, design.times, t_final)


def _unbalanced(out, scaling):
    """States (and their derivatives) in the fixed plant's own coordinates,
    when the engine works on its balanced realisation (`scaling` the
    diagonal of the similarity, None when there is none)."""
    if scaling is None:
        return out
    if isinstance(out, tuple):
        return (out[0] * scaling,) + tuple(d * scaling[:, np.newaxis]
                                           for d in out[1:])
    return out * scaling
