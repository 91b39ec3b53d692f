"""The closed-form engine: terminal states and residual energy (Sec. V).

For a plant ``x' = A x + B u`` at rest and the step sequence
``u = sum_i A_i H(t - T_i)`` (a step through a shaper), the state at the
final time ``T_f`` is, by the Van Loan identity (Eqs. 21-23),

    x(T_f) = sum_i A_i Gamma(T_f - T_i),
    Gamma(t) = int_0^t exp(A s) ds B
             = top-right block of expm([[A, B], [0, 0]] t).

The gradients (Eqs. 27-33) are ``dx/dA_i = Gamma(T_f - T_i)``,
``dx/dT_i = -A_i exp(A (T_f - T_i)) B`` and, when ``T_f`` is the last
impulse time, the final-time term ``dx/dT_f = sum_i A_i exp(A (T_f - T_i)) B``
(Eq. 33).  The residual energy is ``F = sqrt(1/2 e^T Q e)``, ``e = x(T_f) -
x_f`` (Eqs. 15-16).

:class:`ResidualEngine` evaluates all of this at once for many parameter
samples: one eigendecomposition per sample, computed once and reused for
every call (the plant does not change inside an optimizer), then NumPy
broadcasting over samples and impulses.  Samples whose ``A`` is defective
or nearly so (rigid-body modes, repeated poles) use a batched matrix
exponential of the augmented matrix instead.
"""

import numpy as np
import scipy.linalg
from scipy.integrate import solve_ivp

import control as ct

from .plant import UncertainPlant, residual_model
from .shaper import Shaper

__all__ = ["ResidualEngine", "IntegrationEngine", "terminal_state",
           "residual_energy", "residual_energy_gradient",
           "mode_residual_vibration", "residual_response", "ResidualResponse",
           "as_steps"]

# Above this condition number of the eigenvector matrix a sample uses the
# augmented matrix exponential: eigenvector accuracy degrades like
# cond(V) * eps.
_COND_LIMIT = 1e6


def _phi1_times(lam, tau):
    """``(exp(lam tau) - 1) / lam``, continuous at ``lam = 0`` (= tau)."""
    z = lam * tau
    small = np.abs(z) < 1e-8
    safe = np.where(small, 1.0, lam)
    series = tau * (1 + z / 2 + z * z / 6)
    return np.where(small, series, np.expm1(z) / safe)


class ResidualEngine:
    """Closed-form terminal states and residual energy over many samples.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, control.StateSpace or control.TransferFunction
        The plant; an :class:`UncertainPlant` is evaluated at `params`.
    params : array_like or dict, optional
        Parameter samples of an :class:`UncertainPlant` ((N, nparams)
        array or dict of arrays; default: its nominal parameters).  Must
        be None for a fixed plant.
    Q : array_like, optional
        Residual weight of a state-space plant (see
        :func:`~control_shapers.plant.residual_model`).

    Notes
    -----
    Every method takes the step amplitudes ``A_i`` and times ``T_i`` (s)
    of the command ``u = sum_i A_i H(t - T_i)`` and an optional final time
    ``t_final`` (default: the last entry of `times`, which then moves with
    it).  Results have a leading axis of length N, the number of samples.

    Examples
    --------
    >>> import control_shapers as cs
    >>> plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    >>> engine = cs.ResidualEngine(plant)
    >>> zv = cs.ZV(1.0, 0.1)
    >>> float(engine.energy(zv.amplitudes, zv.times)[0]) < 1e-20
    True
    """

    def __init__(self, plant, params=None, *, Q=None):
        if isinstance(plant, UncertainPlant):
            if Q is not None:
                raise ct.ControlArgument("give Q to the UncertainPlant")
            self.params = plant.as_params(params)
            A, B, Qm, xf, scaled = plant.residual_models(self.params)
        else:
            if params is not None:
                raise ct.ControlArgument(
                    "params are only for an UncertainPlant")
            self.params = None
            A, B, Qm, xf, scaled = residual_model(plant, Q=Q)
            if A.ndim == 2:
                A, B, Qm, xf = (a[np.newaxis] for a in (A, B, Qm, xf))
            else:
                N = A.shape[0]
                A, B, Qm, xf = (np.broadcast_to(a, (N,) + a.shape[-(a.ndim - 1):])
                                for a in (A, B, Qm, xf))
        self.A, self.B, self.Q, self.target = A, B, Qm, xf
        self.scaled_target = scaled
        self._factor()

    @property
    def nsamples(self):
        """Number of parameter samples N."""
        return self.A.shape[0]

    @property
    def nstates(self):
        """Number of states n."""
        return self.A.shape[1]

    def _factor(self):
        lam, V = np.linalg.eig(self.A)
        cond = np.linalg.cond(V)
        modal = np.isfinite(cond) & (cond < _COND_LIMIT)
        self._modal = modal
        self._lam = lam[modal]
        self._V = V[modal]
        self._c = np.linalg.solve(V[modal], self.B[modal][..., np.newaxis].astype(
            complex))[..., 0] if modal.any() else np.zeros((0, self.nstates))
        # Augmented Van Loan matrices of the remaining samples.
        n = self.nstates
        aug = np.zeros((np.count_nonzero(~modal), n + 1, n + 1))
        aug[:, :n, :n] = self.A[~modal]
        aug[:, :n, n] = self.B[~modal]
        self._aug = aug

    def _gamma(self, tau):
        """``Gamma(tau_k)`` and ``exp(A tau_k) B`` for delays ``tau`` (k,).

        Returns two real arrays of shape (N, k, n).
        """
        N, n, k = self.nsamples, self.nstates, tau.size
        gamma = np.empty((N, k, n))
        expb = np.empty((N, k, n))
        if self._modal.any():
            lam = self._lam[:, np.newaxis, :]
            t = tau[np.newaxis, :, np.newaxis]
            c = self._c[:, np.newaxis, :]
            gm = _phi1_times(lam, t) * c
            em = np.exp(lam * t) * c
            # Back to physical coordinates: V @ (modal vector) for each k.
            gamma[self._modal] = np.einsum("sij,skj->ski", self._V, gm).real
            expb[self._modal] = np.einsum("sij,skj->ski", self._V, em).real
        if self._aug.shape[0]:
            mats = self._aug[:, np.newaxis] * tau[np.newaxis, :, np.newaxis,
                                                  np.newaxis]
            g = scipy.linalg.expm(mats)[..., :n, n]
            gamma[~self._modal] = g
            A = self.A[~self._modal]
            expb[~self._modal] = (np.einsum("sij,skj->ski", A, g)
                                  + self.B[~self._modal][:, np.newaxis, :])
        return gamma, expb

    @staticmethod
    def _steps(amplitudes, times, t_final):
        amplitudes = np.asarray(amplitudes, dtype=float).reshape(-1)
        times = np.asarray(times, dtype=float).reshape(-1)
        if amplitudes.shape != times.shape or amplitudes.size == 0:
            raise ct.ControlDimension("amplitudes and times must have the "
                                      "same nonzero length")
        tied = t_final is None
        tf = times[-1] if tied else float(t_final)
        if not tied and np.any(times > tf):
            raise ValueError("t_final must be >= every step time")
        return amplitudes, times, tf, tied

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
        dx_damp, dx_dtimes : ndarray (N, n, k)
            With `jacobian`: derivatives with respect to every amplitude
            and time; when `t_final` is None the last time's column
            includes the final-time term (Eq. 33).
        """
        amplitudes, times, tf, tied = self._steps(amplitudes, times, t_final)
        gamma, expb = self._gamma(tf - times)
        x = np.einsum("k,ski->si", amplitudes, gamma)
        if not jacobian:
            return x
        dx_damp = np.swapaxes(gamma, 1, 2)
        dx_dtimes = -amplitudes[np.newaxis, np.newaxis, :] * np.swapaxes(
            expb, 1, 2)
        if tied:
            dx_dtimes[:, :, -1] += np.einsum("k,ski->si", amplitudes, expb)
        return x, dx_damp, dx_dtimes

    def error(self, amplitudes, times, t_final=None, *, jacobian=False):
        """State error ``e = x(T_f) - x_f`` (same returns as :meth:`state`).

        ``x_f`` is the plant's target: the unit-input equilibrium scaled by
        the final input level ``sum_i A_i``, or a fixed target.
        """
        out = self.state(amplitudes, times, t_final, jacobian=jacobian)
        x = out[0] if jacobian else out
        level = float(np.sum(amplitudes)) if self.scaled_target else 1.0
        e = x - level * self.target
        if not jacobian:
            return e
        de_damp = out[1]
        if self.scaled_target:
            de_damp = de_damp - self.target[:, :, np.newaxis]
        return e, de_damp, out[2]

    def energy(self, amplitudes, times, t_final=None, *, gradient=False):
        """Squared residual energy ``F**2 = 1/2 e^T Q e`` at every sample.

        Returns
        -------
        J : ndarray (N,)
            ``F**2``.
        dJ_damp, dJ_dtimes : ndarray (N, k)
            With `gradient`: derivatives with respect to the amplitudes
            and the times (see :meth:`state` for the final-time term).
        """
        out = self.error(amplitudes, times, t_final, jacobian=gradient)
        e = out[0] if gradient else out
        Qe = np.einsum("sij,sj->si", self.Q, e)
        J = 0.5 * np.einsum("si,si->s", e, Qe)
        if not gradient:
            return J
        return (J, np.einsum("si,sik->sk", Qe, out[1]),
                np.einsum("si,sik->sk", Qe, out[2]))

    def residual_energy(self, amplitudes, times, t_final=None):
        """Residual energy ``F = sqrt(1/2 e^T Q e)`` at every sample (N,)."""
        return np.sqrt(np.maximum(self.energy(amplitudes, times, t_final), 0))


class IntegrationEngine(ResidualEngine):
    """Terminal states by numerical integration, for comparison only.

    The same interface as :class:`ResidualEngine`, but the state is found
    by integrating ``x' = A x + B u`` over every constant segment of the
    command with :func:`scipy.integrate.solve_ivp` (RK45, ``rtol`` and
    ``atol`` given), one sample at a time, as a conventional optimizer
    with a simulation in the loop would.  Derivatives are forward finite
    differences of simulations.  It reproduces the paper's Table 1
    comparison; do not use it for design.

    Parameters
    ----------
    plant, params, Q
        As for :class:`ResidualEngine`.
    rtol, atol : float
        Integration tolerances.
    """

    def __init__(self, plant, params=None, *, Q=None, rtol=1e-10, atol=1e-12):
        super().__init__(plant, params, Q=Q)
        self.rtol, self.atol = rtol, atol

    def _simulate(self, amplitudes, times, tf):
        order = np.argsort(times, kind="stable")
        bounds = np.append(times[order], tf)
        levels = np.cumsum(amplitudes[order])
        x = np.zeros((self.nsamples, self.nstates))
        for s in range(self.nsamples):
            A, B = self.A[s], self.B[s]
            xs = np.zeros(self.nstates)
            for level, t0, t1 in zip(levels, bounds[:-1], bounds[1:]):
                if t1 <= t0:
                    continue
                sol = solve_ivp(lambda t, z: A @ z + B * level, (t0, t1), xs,
                                rtol=self.rtol, atol=self.atol)
                xs = sol.y[:, -1]
            x[s] = xs
        return x

    def state(self, amplitudes, times, t_final=None, *, jacobian=False):
        amplitudes, times, tf, tied = self._steps(amplitudes, times, t_final)
        x = self._simulate(amplitudes, times, tf)
        if not jacobian:
            return x
        k = amplitudes.size
        dx_damp = np.empty(x.shape + (k,))
        dx_dtimes = np.empty(x.shape + (k,))
        step = 1e-7
        for i in range(k):
            da = amplitudes.copy()
            da[i] += step
            dx_damp[..., i] = (self._simulate(da, times, tf) - x) / step
            dt = times.copy()
            dt[i] += step
            tf_i = dt[-1] if tied else tf
            dx_dtimes[..., i] = (self._simulate(amplitudes, dt, tf_i) - x) / step
        return x, dx_damp, dx_dtimes


def _engine(plant, params, Q=None):
    return ResidualEngine(plant, params, Q=Q)


def _shaper(shaper):
    if not isinstance(shaper, Shaper):
        raise TypeError(f"shaper must be a control_shapers.Shaper, got "
                        f"{type(shaper).__name__}")
    return shaper


def _squeeze(values, plant):
    """Drop the sample axis for a single plant."""
    batched = isinstance(plant, UncertainPlant) or getattr(
        plant, "batch_size", None) is not None
    return values if batched else values[0]


def terminal_state(plant, shaper, params=None, *, t_final=None):
    """State of the plant at the final time after a step through `shaper`.

    The command is ``u = sum_i A_i H(t - T_i)`` (amplitudes need not sum
    to 1; negative steps allowed), from rest; the state is computed in
    closed form (Van Loan, Eqs. 21-23), without numerical integration.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, control.StateSpace or control.TransferFunction
        Continuous-time plant with one input.
    shaper : Shaper
        The step amplitudes and times (s).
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
    shaper = _shaper(shaper)
    engine = _engine(plant, params)
    return _squeeze(engine.state(shaper.amplitudes, shaper.times, t_final),
                    plant)


def residual_energy(plant, shaper, params=None, *, t_final=None, Q=None):
    """Residual energy ``F`` after a step through `shaper` (Eqs. 15-17).

    ``F = sqrt(1/2 e^T Q e)`` with ``e`` the state error about the target
    at the final time (default: the last impulse time).  For a
    :class:`MechanicalSystem`, ``Q`` is its energy (kinetic + potential +
    virtual spring); for a state-space plant, the observability Gramian by
    default.  With a Gaussian-weighted :class:`UncertainPlant` the energy
    is not weighted here (the weight belongs to the design objective, see
    :func:`~control_shapers.minimax_design`).

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, control.StateSpace or control.TransferFunction
    shaper : Shaper
    params : array_like or dict, optional
        Parameter samples of an :class:`UncertainPlant`.
    t_final : float, optional
        Final time in seconds.
    Q : array_like, optional
        Residual weight of a state-space plant.

    Returns
    -------
    float or ndarray
        ``F`` (in sqrt of the energy's units), one per sample for an
        UncertainPlant.

    Examples
    --------
    >>> import control_shapers as cs
    >>> plant = cs.UncertainPlant(
    ...     lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {'k': (0.7, 1.3)})
    >>> F = cs.residual_energy(plant, cs.ZV(1.0, 0.1), {'k': [0.7, 1.0]})
    >>> F.round(4) + 0.0
    array([0.1334, 0.    ])
    """
    shaper = _shaper(shaper)
    engine = _engine(plant, params, Q)
    return _squeeze(engine.residual_energy(shaper.amplitudes, shaper.times,
                                           t_final), plant)


def residual_energy_gradient(plant, shaper, params=None, *, t_final=None,
                             Q=None):
    """Residual energy and its analytic gradient (Eqs. 25-33).

    Returns
    -------
    F : float or ndarray
        Residual energy (see :func:`residual_energy`).
    dF_damplitudes, dF_dtimes : ndarray
        Derivatives of ``F`` with respect to each amplitude and each time
        (per second); with the default final time the last time's
        derivative includes the final-time term of Eq. 33.  Where ``F = 0``
        the gradient of ``F`` is undefined and returned as 0.
    """
    shaper = _shaper(shaper)
    engine = _engine(plant, params, Q)
    J, dJa, dJt = engine.energy(shaper.amplitudes, shaper.times, t_final,
                                gradient=True)
    F = np.sqrt(np.maximum(J, 0))
    scale = np.divide(0.5, F, out=np.zeros_like(F), where=F > 0)[:, np.newaxis]
    return (_squeeze(F, plant), _squeeze(scale * dJa, plant),
            _squeeze(scale * dJt, plant))


def mode_residual_vibration(plant, shaper, params=None, *, mode=0):
    """Classic residual vibration ratio of one mode of any plant.

    The plant's poles (of ``A``, at each sample) give the undamped natural
    frequency ``wn`` (rad/s) and damping ratio of its underdamped modes,
    sorted by ``wn``; the residual vibration of `shaper` for mode number
    `mode` is :meth:`Shaper.residual_vibration` at those values.

    Returns
    -------
    float or ndarray
        The ratio ``V`` (1.0 = unshaped), one per sample for an
        UncertainPlant.
    """
    shaper = _shaper(shaper)
    engine = _engine(plant, params)
    lam = np.linalg.eigvals(engine.A)
    wn_all, zeta_all = [], []
    for poles in lam:
        upper = poles[poles.imag > 1e-12 * np.maximum(1, np.abs(poles))]
        upper = upper[np.argsort(np.abs(upper))]
        if mode >= upper.size:
            raise ValueError(f"mode must be < {upper.size}, the number of "
                             f"underdamped modes, got {mode}")
        wn = np.abs(upper[mode])
        wn_all.append(wn)
        zeta_all.append(-upper[mode].real / wn)
    V = shaper.residual_vibration(np.array(wn_all), np.array(zeta_all))
    return _squeeze(np.atleast_1d(V), plant)


def as_steps(design):
    """The step sequence (a :class:`Shaper`) of a design.

    Accepts a :class:`Shaper`, anything with a ``to_shaper()`` method (a
    bang-bang profile) and design results with a ``shaper`` or ``profile``
    field.
    """
    if isinstance(design, Shaper):
        return design
    for field in ("shaper", "profile"):
        inner = design.get(field) if isinstance(design, dict) else None
        if inner is not None:
            return as_steps(inner)
    if hasattr(design, "to_shaper"):
        return design.to_shaper()
    raise TypeError("a design must be a Shaper, a profile with to_shaper() "
                    f"or a design result, got {type(design).__name__}")


class ResidualResponse:
    """Residual energy (or vibration) of several designs over parameters.

    Created by :func:`residual_response`; :meth:`plot` draws it with
    :func:`~control_shapers.residual_plot`.

    Attributes
    ----------
    params : ndarray (N, nparams)
        The parameter samples.
    param_names : tuple of str
        Names of the uncertain parameters.
    values : ndarray (ndesigns, N)
        Residual energy ``F`` (``kind='energy'``) or residual vibration
        ratio ``V`` (``kind='vibration'``) of each design at each sample.
    labels : list of str
        Name of each design.
    kind : {'energy', 'vibration'}
    shape : tuple
        Grid shape of `params` (points per parameter) for a tensor grid.
    """

    def __init__(self, params, param_names, values, labels, kind, shape):
        self.params = params
        self.param_names = tuple(param_names)
        self.values = values
        self.labels = list(labels)
        self.kind = kind
        self.shape = tuple(shape)

    def plot(self, *args, **kwargs):
        """Draw with :func:`~control_shapers.residual_plot`."""
        from .plot import residual_plot
        return residual_plot(self, *args, **kwargs)

    def __repr__(self):
        return (f"ResidualResponse({self.kind}, {len(self.labels)} design(s), "
                f"{self.params.shape[0]} samples of {self.param_names})")


def residual_response(designs, plant, params=None, *, kind="energy", mode=0,
                      num=None):
    """Residual energy or vibration of designs across the uncertain box.

    Parameters
    ----------
    designs : design or list of designs
        Shapers, bang-bang profiles or design results (see
        :func:`as_steps`).
    plant : UncertainPlant
        The uncertain plant.
    params : array_like or dict, optional
        Parameter samples; default a uniform grid of the box with `num`
        points per parameter (default 301 for one parameter, 61 per axis
        for two or more).
    kind : {'energy', 'vibration'}
        ``F`` of Eqs. 15-16 (closed form), or the classic residual
        vibration ratio of mode `mode` (:func:`mode_residual_vibration`).
    mode : int
        Mode index for ``kind='vibration'`` (sorted by natural frequency).
    num : int or sequence of int, optional
        Points per parameter of the default grid.

    Returns
    -------
    ResidualResponse

    Examples
    --------
    >>> import control_shapers as cs
    >>> from control_shapers import paper
    >>> plant = paper.spring_mass_dashpot()
    >>> resp = cs.residual_response([cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)],
    ...                             plant, num=5)
    >>> resp.values.shape
    (2, 5)
    """
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant")
    if kind not in ("energy", "vibration"):
        raise ValueError(f"kind must be 'energy' or 'vibration', got {kind!r}")
    items = list(designs) if isinstance(designs, (list, tuple)) else [designs]
    if not items:
        raise ValueError("designs must not be empty")
    steps = [as_steps(d) for d in items]
    if params is None:
        if num is None:
            num = 301 if plant.nparams == 1 else 61
        params = plant.grid(num)
        nums = [num] * plant.nparams if np.ndim(num) == 0 else list(num)
        shape = tuple(int(n) for n in nums)
    else:
        params = plant.as_params(params)
        shape = (params.shape[0],)
    if kind == "energy":
        engine = ResidualEngine(plant, params)
        values = np.stack([engine.residual_energy(s.amplitudes, s.times)
                           for s in steps])
    else:
        values = np.stack([mode_residual_vibration(plant, s, params,
                                                   mode=mode)
                           for s in steps])
    labels = [s.name or f"design[{k}]" for k, s in enumerate(steps)]
    return ResidualResponse(params, plant.names, values, labels, kind, shape)
