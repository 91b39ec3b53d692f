"""Plants and their uncertain parameters.

Two kinds of plant feed the residual engine:

* :class:`MechanicalSystem`, the paper's Eq. 13, ``M y'' + C y' + K y = D r``,
  whose residual pseudo-energy (Eqs. 15-16) is kinetic plus potential
  energy about the target, plus a virtual spring for rigid-body modes;
* any python-control ``StateSpace`` or SISO ``TransferFunction``, whose
  residual cost is a quadratic form of the state error with a weight ``Q``
  (by default the modal weight of its lightly damped modes, see
  :mod:`~control_shapers.modal`).

:class:`UncertainPlant` maps uncertain parameters (in a box, Eq. 14) to
plants, provides grids and samples of the box, and the Gaussian weighting
of Eq. 17.
"""

import numbers

import control as ct
import numpy as np
from scipy.stats import qmc

from . import _validate, config, modal
from ._building import ModelBuilder
from ._kernels import absmax, exactly_symmetric
from ._matrices import (
    _batch_matrix,
    _batch_vector,
    _dof,
    _exceeds,
    _positive_definite,
    _smallest_eigenvalue,
    _solve_shared,
    _solve_stack,
    _square,
)

__all__ = ["MechanicalSystem", "UncertainPlant", "Gaussian", "residual_model"]


def _frozen(values):
    """A read-only float copy."""
    arr = np.array(values, dtype=float)
    arr.flags.writeable = False
    return arr


def _frozen_matrix(value, name):
    """A read-only float copy of a matrix or vector argument."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of real numbers, got "
                        f"{type(value).__name__}") from None
    arr.flags.writeable = False
    return arr


class MechanicalSystem:
    """Second-order mechanical model ``M y'' + C y' + K y = D r`` (Eq. 13).

    Parameters
    ----------
    M, C, K : float or array_like
        Mass, damping and stiffness matrices (n x n; scalars for one
        degree of freedom), in consistent units (e.g. kg, N s/m, N/m).
        `M` must be symmetric positive definite, `K` symmetric positive
        semidefinite.  A stack of N matrices (N x n x n; for one degree
        of freedom a 1-D array of N values) describes N systems at once,
        which is what a vectorised :class:`UncertainPlant` builds.
    D : float or array_like
        Input matrix (n, or n x 1; N x n for a stack): how the command
        ``r`` enters.
    target : array_like, optional
        Final displacements ``y_f`` (n,).  Default: the static
        equilibrium ``K^{-1} D`` for a unit command, scaled by the final
        command level (the sum of the step amplitudes).  Required when
        `K` is singular (rigid-body modes).
    virtual_spring : float or array_like, optional
        The virtual spring ``R`` of Eq. 16 whose potential energy
        ``1/2 e^T R e`` is added so that the energy is positive definite
        for rigid-body modes: a matrix (n x n), or per-coordinate
        stiffnesses (n,) placed on the diagonal.
    name : str, optional
        Name of the system (used for ``to_ss``).

    Notes
    -----
    The state is ``x = [y, y']`` and the residual pseudo-energy at the end
    of a move is

    ``F = sqrt(1/2 e'^T M e' + 1/2 e^T K e + 1/2 e^T R e)``,
    ``e = y - y_f``, i.e. ``F = sqrt(1/2 (x - x_f)^T Q (x - x_f))`` with
    ``Q = blockdiag(K + R, M)``.

    Examples
    --------
    The paper's spring-mass-dashpot, ``m y'' + c y' + k y = k r``:

    >>> import control_shapers as cs
    >>> plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    >>> plant.to_ss().nstates
    2

    The floating oscillator of Example B, with a virtual spring on the
    rigid-body coordinate:

    >>> k = 1.0
    >>> oscillator = cs.MechanicalSystem(
    ...     [[1, 0], [0, 1]], [[0, 0], [0, 0]], [[k, -k], [-k, k]], [1, 0],
    ...     target=[1, 1], virtual_spring=[1, 0])
    >>> oscillator.ndof
    2
    """

    def __init__(self, M, C, K, D, *, target=None, virtual_spring=None,
                 name=None):
        n = _dof(M, C, K)
        self.M = _batch_matrix(M, "M", n)
        self.C = _batch_matrix(C, "C", n)
        self.K = _batch_matrix(K, "K", n)
        self.D = _batch_vector(D, "D", n)
        if name is not None and not isinstance(name, str):
            raise TypeError("name must be a string")
        self.name = name
        lead = [a.shape[0] for a in (self.M, self.C, self.K) if a.ndim == 3]
        lead += [self.D.shape[0]] if self.D.ndim == 2 else []
        if len(set(lead) - {1}) > 1:
            raise ct.ControlDimension(
                f"stacked M, C, K, D must have one batch length, got {lead}")
        self.batch_size = max(lead) if lead else None
        _positive_definite(self.M, "M")
        if virtual_spring is None:
            R = np.zeros((n, n))
        else:
            R = np.asarray(virtual_spring, dtype=float)
            R = np.diag(np.broadcast_to(R, (n,))) if R.ndim <= 1 else \
                _square(R, "virtual_spring", n)
        self.virtual_spring = R
        checked = False      # K + R known to be positive definite
        if target is None:
            scale = absmax(self.K)
            floor = 1e-12 * np.maximum(1.0, scale)
            symmetric = exactly_symmetric(self.K)
            Ksym = self.K if symmetric else \
                (self.K + np.swapaxes(self.K, -1, -2)) / 2
            if not _exceeds(Ksym, floor):
                if not np.any(np.abs(_smallest_eigenvalue(Ksym)) <= floor):
                    raise ValueError(
                        "K must be positive semidefinite (a stiffness "
                        "matrix); it has a negative eigenvalue")
                raise ValueError(
                    "K is singular (the system has rigid-body modes): give "
                    "the final displacements as target= and a "
                    "virtual_spring= on the rigid coordinates (Eq. 16)")
            self.target = None
            # Without a virtual spring, K + R = K has just passed the same
            # test (one factorisation less per sample).
            checked = symmetric and not R.any()
        else:
            self.target = _batch_vector(target, "target", n)
        if not checked:
            _positive_definite(
                self.K + R if R.any() else self.K, "K + virtual_spring",
                " so that the residual energy vanishes only at the target; "
                "add a virtual_spring on the rigid-body coordinates")

    @property
    def ndof(self):
        """Number of degrees of freedom n (the state has 2n entries)."""
        return self.M.shape[-1]

    def to_ss(self, *, name=None):
        """State-space model with state ``[y, y']`` and outputs ``y``.

        Parameters
        ----------
        name : str, optional
            System name (default the MechanicalSystem's name).

        Returns
        -------
        control.StateSpace
            ``x' = A x + B u``, ``y = [I 0] x`` with one input.

        Raises
        ------
        ValueError
            For a stack of systems (convert one at a time).
        """
        if self.batch_size is not None:
            raise ValueError("to_ss() needs a single system, not a stack")
        A, B = self._state_matrices()
        n = self.ndof
        Cout = np.hstack([np.eye(n), np.zeros((n, n))])
        kwargs = {}
        if name or self.name:
            kwargs["name"] = name or self.name
        return ct.ss(A, B[:, np.newaxis], Cout, np.zeros((n, 1)), **kwargs)

    def _stack(self):
        """Batch length (1 for a single system) for internal use."""
        return 1 if self.batch_size is None else self.batch_size

    def _state_matrices(self):
        """``A`` (..., 2n, 2n) and ``B`` (..., 2n) of ``x = [y, y']``."""
        n = self.ndof
        lead = () if self.batch_size is None else (self.batch_size,)
        A = np.zeros(lead + (2 * n, 2 * n))
        A[..., :n, n:] = np.eye(n)
        B = np.zeros(lead + (2 * n,))
        if self.M.ndim == 2 or self.M.shape[0] == 1:
            # A shared M: each of K, C, D solved on its own, so that the
            # unstacked ones are solved once and broadcast on assignment.
            M = self.M.reshape(n, n)
            np.negative(_solve_shared(M, self.K), out=A[..., n:, :n])
            np.negative(_solve_shared(M, self.C), out=A[..., n:, n:])
            B[..., n:] = _solve_shared(M, self.D[..., np.newaxis])[..., 0]
            return A, B
        # One solve for M^-1 [K, C, D] per stacked M.
        rhs = np.concatenate([
            np.broadcast_to(self.K, lead + (n, n)),
            np.broadcast_to(self.C, lead + (n, n)),
            np.broadcast_to(self.D[..., np.newaxis], lead + (n, 1))],
            axis=-1)
        sol = _solve_stack(self.M, rhs)
        np.negative(sol[..., :2 * n], out=A[..., n:, :])
        B[..., n:] = sol[..., 2 * n]
        return A, B

    def energy_weight(self):
        """The weight ``Q = blockdiag(K + R, M)`` of the residual energy.

        Returns
        -------
        ndarray (2n, 2n) or (N, 2n, 2n)
            ``1/2 x^T Q x`` is the kinetic plus potential energy (with
            the virtual spring ``R``) of the state ``x = [y, y']``.
        """
        n = self.ndof
        lead = () if self.batch_size is None else (self.batch_size,)
        Q = np.zeros(lead + (2 * n, 2 * n))
        Q[..., :n, :n] = self.K + self.virtual_spring
        Q[..., n:, n:] = self.M
        return Q

    def _target_state(self):
        """``x_f`` (..., 2n) and whether it scales with the final input."""
        n = self.ndof
        lead = () if self.batch_size is None else (self.batch_size,)
        if self.target is None:
            D = np.broadcast_to(self.D, lead + (n,))
            y_f = _solve_stack(self.K, D[..., np.newaxis])[..., 0]
            scaled = True
        else:
            y_f = np.broadcast_to(self.target, lead + (n,))
            scaled = False
        return np.concatenate([y_f, np.zeros(lead + (n,))], axis=-1), scaled

    def __repr__(self):
        stack = f", stack of {self.batch_size}" if self.batch_size else ""
        return (f"MechanicalSystem(ndof={self.ndof}{stack}"
                + (f", name={self.name!r}" if self.name else "") + ")")


def residual_model(plant, *, Q=None, target=None, modes=None, zeta_max=None,
                   omega_band=None):
    """Matrices of the residual cost of a plant.

    The residual cost of a move is ``F = sqrt(1/2 e^T Q e)``, ``e =
    x(T_f) - x_f`` the state error about the target at the final time.

    * A :class:`MechanicalSystem` weighs ``e`` by its mechanical energy
      (kinetic + potential + virtual spring, the paper's Eqs. 15-16).
    * A state-space plant weighs, by default, the **modes that ring**:
      with ``A = V diag(lam) V^-1`` and ``w_k^H`` the rows of ``V^-1``
      (``w_k^H v_k = 1``), the error rings in the output as
      ``sum_k 2 Re(C v_k z_k exp(lam_k t))`` with ``z_k = w_k^H e``, of
      amplitude ``a_k = 2 ||C v_k|| |z_k|`` (the 2-norm over the
      outputs).  ``Q = sum_k Q_k`` over the selected modes, each ``Q_k``
      real symmetric positive semidefinite (rank 2 per output) with
      ``1/2 e^T Q_k e = a_k**2 / 2``, so ``F = sqrt(sum_k a_k**2 / 2)``
      (see :func:`~control_shapers.modal_weight`).  For a step through a
      shaper ``sum_i A_i exp(-s t_i)`` ending at its last impulse
      ``t_n``, ``z_k = (c_k / lam_k) sum_i A_i exp(lam_k (t_n - t_i))``
      with ``c = V^-1 B``: ``a_k`` is the unshaped step's amplitude times
      the classic residual vibration ratio ``V_k`` of the mode
      (:meth:`~control_shapers.Shaper.residual_vibration`).  The
      well-damped dynamics of a closed loop (its servo pair), which are
      the intended motion, do not count.

    Parameters
    ----------
    plant : MechanicalSystem, control.StateSpace or control.TransferFunction
        Continuous-time plant with one input.
    Q : None, 'output' or array_like, optional
        Weight of the state error for state-space plants.  None (default):
        the modal weight of the selected modes (above).  ``'output'``: the
        observability Gramian of the output, so that ``F**2`` is half the
        integrated squared output error of the free motion after the move
        (every mode counts; needs a stable plant).  An array: an n x n
        symmetric positive semidefinite weight that sees at least one
        oscillatory mode (``v_k^H Q v_k > 0``), if the plant has any.
    target : array_like, optional
        The fixed target: the final state (n,) of a state-space plant, or
        the final displacements (ndof,) of a :class:`MechanicalSystem`
        (overriding its own).  Default: the plant's target, or the
        equilibrium ``-A^{-1} B`` for a unit input scaled by the final
        input level.
    modes : int or sequence of int, optional
        Modal weight only: select the modes by index, in order of
        increasing undamped natural frequency (0 = the slowest), among
        all oscillatory pole pairs.  Excludes `zeta_max` and `omega_band`.
    zeta_max : float, optional
        Modal weight only: select the oscillatory modes with damping ratio
        ``<= zeta_max`` (in [0, 1]).  Default ``shapers.ring_zeta`` (0.3)
        when neither `modes` nor `omega_band` is given.
    omega_band : (float, float), optional
        Modal weight only: select the modes whose undamped natural
        frequency (rad/s) lies in ``[low, high]`` (with `zeta_max` too if
        given).

    Returns
    -------
    A, B, Q, x_f : ndarray
        ``A`` (n, n), ``B`` (n,), ``Q`` (n, n) and ``x_f`` (n,).
    scaled : bool
        True if ``x_f`` is the unit-input equilibrium (to be scaled by the
        final input level), False if it is a fixed target.

    Raises
    ------
    ValueError
        If no mode is selected (the message says how to pass ``Q=`` or
        choose modes), a selected mode is unstable, or a weight is not
        symmetric positive semidefinite or sees no oscillatory mode.
    control.ControlArgument
        For mode-selection keywords with a :class:`MechanicalSystem` or an
        explicit `Q`.

    Examples
    --------
    A servo pair (wn 2 rad/s, zeta 0.6) and a flexible mode (wn 20 rad/s,
    zeta 0.02): the default weight measures the flexible mode only, so a
    ZV on it leaves no residual.

    >>> import control as ct
    >>> import control_shapers as cs
    >>> sys = ct.tf([4], [1, 2.4, 4]) * ct.tf([400], [1, 0.8, 400])
    >>> A, B, Q, x_f, scaled = cs.residual_model(sys)
    >>> Q.shape, scaled
    ((4, 4), True)
    >>> bool(cs.residual_energy(sys, cs.ZV(20.0, 0.02)) < 1e-8)
    True
    >>> bool(cs.residual_energy(sys, cs.ZV(20.0, 0.02), Q='output') > 0.1)
    True
    """
    selection = (modes, zeta_max, omega_band)
    if isinstance(plant, MechanicalSystem):
        if Q is not None or any(s is not None for s in selection):
            raise ct.ControlArgument(
                "Q and the mode selection (modes=, zeta_max=, omega_band=) "
                "are for state-space plants; a MechanicalSystem's weight is "
                "its energy")
        A, B = plant._state_matrices()
        x_f, scaled = plant._target_state()
        if target is not None:
            y_f = _batch_vector(target, "target", plant.ndof)
            x_f = np.concatenate(np.broadcast_arrays(
                y_f, np.zeros(plant.ndof)), axis=-1)
            x_f = np.broadcast_to(x_f, A.shape[:-1])
            scaled = False
        return A, B, plant.energy_weight(), x_f, scaled
    sys = _validate.statespace(plant, "plant")
    if not sys.isctime():
        raise ValueError("plant must be a continuous-time system")
    if sys.ninputs != 1:
        raise ct.ControlDimension(
            f"plant must have one input, got {sys.ninputs}; select one with "
            "sys[:, j] or build a MechanicalSystem")
    A = np.asarray(sys.A, dtype=float)
    B = np.asarray(sys.B, dtype=float)[:, 0]
    n = A.shape[0]
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ValueError("plant must have finite A and B")
    stable = np.all(np.linalg.eigvals(A).real < 0) if n else True
    Cout = np.asarray(sys.C, dtype=float)
    Q = modal._state_space_weight(A, Cout, Q, stable, selection)
    if target is None:
        if not stable and np.linalg.matrix_rank(A) < n:
            raise ValueError("A is singular (a pole at the origin): give the "
                             "final state as target=")
        x_f = np.linalg.solve(A, -B)
        scaled = True
    else:
        x_f = np.asarray(target, dtype=float).reshape(-1)
        if x_f.size != n:
            raise ct.ControlDimension(f"target must have {n} entries")
        scaled = False
    return A, B, Q, x_f, scaled


class Gaussian:
    """Gaussian weighting of the uncertain parameters (paper Eq. 17).

    The residual energy at parameters ``p`` is weighted by
    ``w(p) = exp(-(p - p_nom)^T Gamma^{-1} (p - p_nom))`` exactly as printed
    in Eq. 17 (no factor 1/2: it is the density of a normal distribution
    with covariance ``Gamma / 2``, up to scale).

    Parameters
    ----------
    covariance : float or array_like
        ``Gamma``: a variance (one parameter), per-parameter variances, or
        a symmetric positive definite matrix, in the parameters' units
        squared.
    mean : dict, optional
        ``p_nom``; defaults to the nominal parameters of the plant.
    """

    def __init__(self, covariance, mean=None):
        cov = np.asarray(covariance, dtype=float)
        if not np.all(np.isfinite(cov)):
            raise ValueError("covariance must be finite")
        self.covariance = cov
        self.mean = mean

    def _matrix(self, nparams):
        cov = self.covariance
        if cov.ndim <= 1:
            cov = np.diag(np.broadcast_to(cov, (nparams,)).astype(float))
        if cov.shape != (nparams, nparams):
            raise ct.ControlDimension(
                f"covariance must be {nparams}x{nparams}, got {cov.shape}")
        if not np.allclose(cov, cov.T) or np.any(np.linalg.eigvalsh(cov) <= 0):
            raise ValueError("covariance must be symmetric positive definite")
        return cov

    def __repr__(self):
        return f"Gaussian(covariance={self.covariance.tolist()!r})"


# Default design grids of many parameters are capped near this many points
# (41 per axis up to three parameters); any grid above _GRID_MAX points is
# refused before it is allocated.
_DEFAULT_GRID_TOTAL = 1e5
_GRID_MAX = 1 << 24


class UncertainPlant:
    """A plant whose parameters lie in a box (paper Eq. 14).

    Parameters
    ----------
    build : callable
        ``build(**params)`` returns the plant at the given parameter
        values: a :class:`MechanicalSystem`, a ``control.StateSpace`` or a
        SISO ``control.TransferFunction`` (continuous time, one input).
    bounds : dict
        Maps each uncertain parameter name to ``(lower, upper)``.
    nominal : dict, optional
        Nominal value of each parameter (default: the middle of its
        bounds).  Must lie inside the bounds.
    distribution : None, 'uniform' or Gaussian, optional
        Weighting of the uncertain box: uniform (default) or the Gaussian
        weighting of Eq. 17.
    Q : None, 'output' or array_like, optional
        Residual weight for state-space plants (see :func:`residual_model`):
        by default the modal weight of the modes that ring.
    target : array_like, optional
        Fixed target of every built plant (see :func:`residual_model`):
        final state of a state-space plant, needed for plants with
        rigid-body modes, or final displacements of a
        :class:`MechanicalSystem`.
    vectorized : bool
        If True, `build` is called once with every parameter as an array
        of N samples and must return a :class:`MechanicalSystem` holding
        the N systems as stacked matrices (for one degree of freedom, 1-D
        arrays of N values).  Without it, a builder that happens to
        accept arrays is used the same way after a probe: one call with
        arrays, checked against per-sample calls at a few samples (see
        :attr:`batch_build`); a builder that needs scalars is called once
        per new parameter point.
    modes, zeta_max, omega_band : optional
        Which modes the default residual of a state-space plant measures:
        by index, by damping ratio at most `zeta_max` (default
        ``shapers.ring_zeta``, read when the plant is made) or by band of
        undamped natural frequency (rad/s); see :func:`residual_model`.

    Notes
    -----
    The plant is immutable: its built models are cached (per parameter
    point, and for the last few parameter sets), so an attribute change
    would silently keep the old plants.  Make changed copies with
    :meth:`with_target`, :meth:`with_Q`, :meth:`with_nominal`,
    :meth:`with_bounds` and :meth:`with_distribution`.
    :attr:`build_calls` counts the calls of `build`.

    Examples
    --------
    The paper's Example A, stiffness uncertain in [0.7, 1.3]:

    >>> import control_shapers as cs
    >>> plant = cs.UncertainPlant(
    ...     lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {'k': (0.7, 1.3)},
    ...     nominal={'k': 1.0})
    >>> plant.grid(3)
    array([[0.7],
           [1. ],
           [1.3]])
    """

    def __init__(self, build, bounds, nominal=None, *, distribution=None,
                 Q=None, target=None, vectorized=False, modes=None,
                 zeta_max=None, omega_band=None):
        if not callable(build):
            raise TypeError("build must be callable: build(**params) -> plant")
        if not isinstance(bounds, dict) or not bounds:
            raise TypeError("bounds must be a non-empty dict "
                            "{name: (lower, upper)}")
        names, lower, upper = [], [], []
        for key, pair in bounds.items():
            try:
                lo, hi = (float(v) for v in pair)
            except (TypeError, ValueError):
                raise ValueError(f"bounds[{key!r}] must be a pair "
                                 "(lower, upper) of numbers") from None
            if not (np.isfinite(lo) and np.isfinite(hi)) or lo >= hi:
                raise ValueError(f"bounds[{key!r}] must be finite with "
                                 f"lower < upper, got ({lo}, {hi})")
            names.append(str(key))
            lower.append(lo)
            upper.append(hi)
        self._build = build
        self._names = tuple(names)
        self._lower = _frozen(lower)
        self._upper = _frozen(upper)
        if nominal is None:
            self._nominal = _frozen((self._lower + self._upper) / 2)
        else:
            if set(nominal) != set(names):
                raise ValueError(f"nominal must give exactly the parameters "
                                 f"{names}, got {sorted(nominal)}")
            try:
                self._nominal = _frozen([float(nominal[k]) for k in names])
            except (TypeError, ValueError):
                raise TypeError("nominal must map each parameter to a "
                                "number") from None
            for k, v, lo, hi in zip(names, self._nominal, lower, upper):
                if not lo <= v <= hi:
                    raise ValueError(f"nominal[{k!r}]={v} is outside its "
                                     f"bounds [{lo}, {hi}]")
        self._set_distribution(distribution)
        # As given (with_target passes them on), then checked and resolved.
        self._user_selection = {"modes": modes, "zeta_max": zeta_max,
                                "omega_band": omega_band}
        selection = modal._weight_options(Q, vectorized, modes, zeta_max,
                                          omega_band)
        self._selected, (self._modes, self._zeta_max, self._omega_band) = \
            selection
        # 'output' (a name) or a weight matrix.
        self._Q = Q if Q is None or isinstance(Q, str) else \
            _frozen_matrix(Q, "Q")
        self._target = None if target is None else \
            _frozen_matrix(target, "target")
        self._vectorized = bool(vectorized)
        self._model_cache = {}
        self._builder = ModelBuilder(build, self._names, self._model,
                                     MechanicalSystem, self._vectorized)

    def _set_distribution(self, distribution):
        """Validate and keep the weighting of the box (Eq. 17)."""
        if distribution is None or (isinstance(distribution, str)
                                    and distribution == "uniform"):
            self._distribution = None
            return
        if not isinstance(distribution, Gaussian):
            raise TypeError("distribution must be None, 'uniform' or a "
                            "control_shapers.Gaussian")
        self._distribution = distribution
        self._cov_inv = np.linalg.inv(distribution._matrix(self.nparams))
        if distribution.mean is None:
            self._mean = self._nominal
            return
        self._mean = self._point(distribution.mean, "distribution.mean")
        outside = (self._mean < self._lower) | (self._mean > self._upper)
        if np.any(outside):
            raise ValueError(
                "distribution.mean must lie inside the bounds, got "
                f"{dict(zip(self._names, self._mean.tolist()))}")

    def __setattr__(self, name, value):
        # Immutable: the built models are cached, so a changed attribute
        # would silently keep the old plants.  (Other attributes, such as
        # annotations of the modes a plant was made from, may be added.)
        if isinstance(getattr(type(self), name, None), property):
            raise AttributeError(
                f"UncertainPlant is immutable (its built models are cached); "
                f"make a changed copy with the with_* methods (with_target, "
                f"with_Q, with_nominal, with_bounds, with_distribution) "
                f"instead of setting {name!r}")
        object.__setattr__(self, name, value)

    # -- read-only attributes ------------------------------------------------
    @property
    def build(self):
        """The builder ``build(**params) -> plant`` (read-only)."""
        return self._build

    @property
    def names(self):
        """Names of the uncertain parameters (tuple of str)."""
        return self._names

    @property
    def lower(self):
        """Lower bound of each parameter (read-only array)."""
        return self._lower

    @property
    def upper(self):
        """Upper bound of each parameter (read-only array)."""
        return self._upper

    @property
    def nominal(self):
        """Nominal parameters (read-only array)."""
        return self._nominal

    @property
    def distribution(self):
        """None (uniform weighting) or the Gaussian of Eq. 17."""
        return self._distribution

    @property
    def Q(self):
        """Residual weight of state-space plants, or None (read-only)."""
        return self._Q

    @property
    def target(self):
        """Fixed target of every built plant, or None (read-only)."""
        return self._target

    @property
    def vectorized(self):
        """Whether `build` is declared to take arrays."""
        return self._vectorized

    @property
    def mode_selection(self):
        """The modes the default modal weight of state-space plants
        measures: a dict of the resolved ``modes``, ``zeta_max`` and
        ``omega_band`` (see :func:`residual_model`; read-only)."""
        return {"modes": self._modes, "zeta_max": self._zeta_max,
                "omega_band": self._omega_band}

    @property
    def build_calls(self):
        """Number of calls of `build` so far (a batch call counts once).

        A plain builder that also accepts arrays is called once per batch
        after a probe; one that does not is called once per new parameter
        point (points are cached per plant).
        """
        return self._builder.calls

    @property
    def batch_build(self):
        """Whether batches are built by one call of `build`: True for a
        vectorized builder or a plain one that passed the probe, False if
        the probe failed, None before the first batch."""
        return self._builder.batch

    def _model(self, plant):
        """:func:`residual_model` of one built plant with this plant's
        weight, target and mode selection (the default selection applies
        to state-space plants only)."""
        if isinstance(plant, MechanicalSystem) and not self._selected:
            return residual_model(plant, Q=self._Q, target=self._target)
        return residual_model(plant, Q=self._Q, target=self._target,
                              modes=self._modes, zeta_max=self._zeta_max,
                              omega_band=self._omega_band)

    # -- parameters --------------------------------------------------------
    @property
    def nparams(self):
        """Number of uncertain parameters."""
        return len(self.names)

    def _point(self, values, argname):
        if isinstance(values, dict):
            if set(values) != set(self.names):
                raise ValueError(f"{argname} must give the parameters "
                                 f"{list(self.names)}")
            return np.array([float(values[k]) for k in self.names])
        arr = np.asarray(values, dtype=float).reshape(-1)
        if arr.size != self.nparams:
            raise ct.ControlDimension(f"{argname} must have {self.nparams} "
                                      "entries")
        return arr

    def as_params(self, params):
        """Parameter samples as an (N, nparams) array.

        Parameters
        ----------
        params : array_like, dict or None
            An (N, nparams) or (N,) array (one parameter), a dict of
            equal-length arrays keyed by parameter name, or None for the
            nominal parameters.

        Returns
        -------
        ndarray (N, nparams)
            The samples, one row each, columns in the order of ``names``.
        """
        if params is None:
            return self.nominal[np.newaxis, :]
        if isinstance(params, dict):
            if set(params) != set(self.names):
                raise ValueError(f"params must give the parameters "
                                 f"{list(self.names)}, got {sorted(params)}")
            cols = [np.asarray(params[k], dtype=float).reshape(-1)
                    for k in self.names]
            sizes = {k: c.size for k, c in zip(self.names, cols)}
            if len(set(sizes.values()) - {1}) > 1:
                raise ct.ControlDimension(
                    f"params must give arrays of one length (or single "
                    f"values), got lengths {sizes}")
            arr = np.stack(np.broadcast_arrays(*cols), axis=-1)
        else:
            arr = np.asarray(params, dtype=float)
            if arr.ndim <= 1:
                arr = arr.reshape(-1, 1) if self.nparams == 1 else \
                    arr.reshape(1, -1)
        if arr.ndim != 2 or arr.shape[1] != self.nparams:
            raise ct.ControlDimension(
                f"params must have shape (N, {self.nparams}), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError("params must be finite")
        return arr

    def grid(self, num=None):
        """Uniform grid of the box, shape (N, nparams).

        Parameters
        ----------
        num : int or sequence of int, optional
            Points per parameter; several parameters give the tensor
            grid.  One point holds that parameter at its nominal value.
            Default ``shapers.grid`` (41) per parameter, reduced for four
            or more parameters so that the grid has at most about 10^5
            points (17 per axis for four parameters, 10 for five, 6 for
            six).

        Returns
        -------
        ndarray (N, nparams)
            The grid points, the last parameter varying fastest.

        Raises
        ------
        ValueError
            For a grid of more than 2^24 (about 1.7e7) points, before
            allocating it: use fewer points per parameter, or
            :meth:`samples` (Sobol points cover many parameters better).
        """
        default = num is None
        num = config._get("grid", num)
        if isinstance(num, numbers.Integral) and not isinstance(num, bool):
            nums = [num] * self.nparams
        elif np.ndim(num) == 1 and not isinstance(num, (str, bytes)):
            nums = list(num)
        else:
            raise TypeError(f"num must be an integer count of points per "
                            f"parameter, or one count per parameter, got "
                            f"{num!r}")
        if len(nums) != self.nparams:
            raise ValueError(f"num must give {self.nparams} counts, got "
                             f"{len(nums)}")
        # One point on an axis means that parameter is held at its nominal.
        nums = [_validate.count(n, "num", minimum=1) for n in nums]
        if default and self.nparams > 1:
            cap = int(np.floor(_DEFAULT_GRID_TOTAL ** (1.0 / self.nparams)
                               + 1e-9))
            nums = [min(n, max(cap, 2)) for n in nums]
        total = int(np.prod([float(n) for n in nums]))
        if total > _GRID_MAX:
            raise ValueError(
                f"a grid of {' x '.join(map(str, nums))} = {total:.3g} points "
                f"would need about {total * self.nparams * 8 / 2**30:.2g} GB "
                f"for the points alone (limit {_GRID_MAX:.3g} points): give "
                "fewer points per parameter (num=...), or use Sobol samples "
                "(plant.samples(n)) for many parameters")
        axes = [np.linspace(lo, hi, n) if n > 1 else np.array([nom])
                for lo, hi, n, nom in zip(self.lower, self.upper, nums,
                                          self.nominal)]
        mesh = np.meshgrid(*axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=-1)

    def samples(self, n, *, method="sobol", seed=None):
        """Samples of the box, shape (n, nparams).

        Parameters
        ----------
        n : int
            Number of samples.
        method : {'sobol', 'halton', 'random', 'gaussian'}
            Scrambled low-discrepancy sequences, uniform random samples, or
            draws from the Gaussian weighting (normal with covariance
            ``Gamma / 2``, see :class:`Gaussian`) truncated to the box.
        seed : int or numpy.random.Generator, optional
            Seed for reproducible samples.

        Returns
        -------
        ndarray (n, nparams)
            The samples, inside the box.
        """
        n = _validate.count(n, "n", minimum=1)
        rng = np.random.default_rng(seed)
        d = self.nparams
        if method == "sobol":
            unit = qmc.Sobol(d, scramble=True, seed=rng).random(n)
        elif method == "halton":
            unit = qmc.Halton(d, scramble=True, seed=rng).random(n)
        elif method == "random":
            unit = rng.random((n, d))
        elif method == "gaussian":
            if self.distribution is None:
                raise ValueError("method='gaussian' needs a Gaussian "
                                 "distribution on the plant")
            cov = np.linalg.inv(self._cov_inv) / 2
            out = np.empty((0, d))
            drawn = 0
            while out.shape[0] < n:
                draw = rng.multivariate_normal(self._mean, cov, size=2 * n)
                drawn += 2 * n
                inside = np.all((draw >= self.lower) & (draw <= self.upper),
                                axis=1)
                out = np.concatenate([out, draw[inside]])
                if out.shape[0] < n and drawn >= 1000 * n:
                    raise ValueError(
                        "the Gaussian distribution puts almost no mass "
                        f"inside the bounds ({out.shape[0]} of {drawn} "
                        "draws): widen the bounds or the covariance")
            return out[:n]
        else:
            raise ValueError("method must be 'sobol', 'halton', 'random' or "
                             f"'gaussian', got {method!r}")
        return qmc.scale(unit, self.lower, self.upper)

    def weights(self, params):
        """Weight of each sample: 1 (uniform) or Eq. 17's Gaussian weight.

        Parameters
        ----------
        params : array_like or dict
            Parameter samples (see :meth:`as_params`).

        Returns
        -------
        ndarray (N,)
            ``w(p) = exp(-(p - p0)^T Gamma^-1 (p - p0))``, or ones.
        """
        params = self.as_params(params)
        if self.distribution is None:
            return np.ones(params.shape[0])
        d = params - self._mean
        return np.exp(-np.einsum("ni,ij,nj->n", d, self._cov_inv, d))

    # -- plants ------------------------------------------------------------
    def plant(self, params=None):
        """The plant at one parameter point.

        Parameters
        ----------
        params : dict or sequence of float, optional
            The point (default the nominal parameters).

        Returns
        -------
        MechanicalSystem or control.StateSpace
            What `build` returns there.
        """
        p = self.nominal if params is None else self._point(params, "params")
        return self._builder._call(dict(zip(self.names, p.tolist())))

    def _replace(self, *, share_models, **changes):
        args = dict(bounds=dict(zip(self._names, zip(self._lower.tolist(),
                                                     self._upper.tolist()))),
                    nominal=dict(zip(self._names, self._nominal.tolist())),
                    distribution=self._distribution, Q=self._Q,
                    target=self._target, vectorized=self._vectorized,
                    **self._user_selection)
        if "Q" in changes:
            # A new weight replaces the mode selection of the old one.
            args.update(modes=None, zeta_max=None, omega_band=None)
        args.update(changes)
        new = UncertainPlant(self._build, args.pop("bounds"),
                             args.pop("nominal"), **args)
        if share_models and new._names == self._names:
            # The built models depend on build, Q, target and the selection.
            new._builder = self._builder
        return new

    def with_target(self, target):
        """The same uncertain plant with another fixed target.

        Parameters
        ----------
        target : array_like or None
            The fixed terminal state or displacements (see
            :func:`residual_model`); None restores the unit-input
            equilibrium.

        Returns
        -------
        UncertainPlant
            Same builder, box, nominal, distribution and weight.
        """
        return self._replace(share_models=False, target=target)

    def with_Q(self, Q):
        """The same uncertain plant with another residual weight.

        Parameters
        ----------
        Q : None, 'output' or array_like
            Residual weight of state-space plants (see
            :func:`residual_model`).

        Returns
        -------
        UncertainPlant
            Same builder, box, nominal, distribution and target.
        """
        return self._replace(share_models=False, Q=Q)

    def with_nominal(self, nominal):
        """The same uncertain plant with other nominal parameters.

        Parameters
        ----------
        nominal : dict
            Nominal value of each parameter, inside the bounds.

        Returns
        -------
        UncertainPlant
            Same builder and box; the built models are shared.
        """
        return self._replace(share_models=True, nominal=nominal)

    def with_bounds(self, bounds, nominal=None):
        """The same builder on another box.

        Parameters
        ----------
        bounds : dict
            Maps each parameter name to ``(lower, upper)``.
        nominal : dict, optional
            Nominal parameters (default: the middle of the new box).

        Returns
        -------
        UncertainPlant
            Same builder, distribution, weight and target; the built
            models are shared when the parameter names agree.
        """
        return self._replace(share_models=True, bounds=bounds,
                             nominal=nominal)

    def with_distribution(self, distribution):
        """The same uncertain plant with another weighting.

        Parameters
        ----------
        distribution : None, 'uniform' or Gaussian
            Weighting of the uncertain box.

        Returns
        -------
        UncertainPlant
            Same builder and box; the built models are shared.
        """
        return self._replace(share_models=True, distribution=distribution)

    def residual_models(self, params, *, cache=True):
        """Stacked residual-cost matrices at every sample (see
        :func:`residual_model`): ``A`` (N, n, n), ``B`` (N, n), ``Q``
        (N, n, n), ``x_f`` (N, n) and the `scaled` flag (read-only
        arrays).

        The plant does not change between calls, so built models are
        cached: the last few parameter sets, and each parameter point of
        batches up to a few thousand samples, so that an optimizer, its
        refinement points and its worst-case checks build every point
        once.

        Parameters
        ----------
        params : array_like or dict
            Parameter samples (see :meth:`as_params`).
        cache : bool
            False builds without keeping the result (for samples used
            once, such as Monte Carlo chunks).

        Returns
        -------
        tuple
            ``(A, B, Q, x_f, scaled)``.
        """
        params = self.as_params(params)
        if not cache:
            return self._build_models(params, cache=False)
        key = params.tobytes()
        cached = self._model_cache.get(key)
        if cached is None:
            cached = self._build_models(params)
            # Single points (a 1-D search) go to the per-point cache only,
            # so that they do not push the design grids out.
            if params.shape[0] > 1:
                if len(self._model_cache) >= 8:
                    self._model_cache.pop(next(iter(self._model_cache)))
                self._model_cache[key] = cached
        return cached

    def _build_models(self, params, cache=True):
        out = self._builder.models(params, cache=cache)
        for arr in out[:4]:
            arr.flags.writeable = False
        return out

    def __repr__(self):
        box = ", ".join(f"{k} in [{lo:g}, {hi:g}]"
                        for k, lo, hi in zip(self.names, self.lower,
                                             self.upper))
        return f"UncertainPlant({box})"
