"""Minimax design of robust time-delay filters (paper Secs. IV-VI.A).

The designer chooses the amplitudes ``A_i`` and times ``T_i`` of a
time-delay filter to

    min over (A_i, T_i)  max over p in the box  w(p) F(p),

with ``F`` the residual energy at the last impulse time (Eqs. 15-17) and
``w`` the optional Gaussian weight of Eq. 17.  It is solved as the
epigraph problem ``min z  s.t.  w_k^2 F_k^2 <= z`` on a grid of the box
with SLSQP and the closed-form gradients of :mod:`control_shapers.engine`
(no simulation in the loop), then the worst case is checked on a much finer
evaluation of the box and the grid is enlarged with any point the grid
missed, so that the reported worst case holds over the whole box.

The same machinery serves the bang-bang designer
(:mod:`control_shapers.bangbang`): any command whose step amplitudes and
times are affine functions of the design variables is a
:class:`StepParameterization`.
"""

import numbers
import warnings

import control as ct
import numpy as np
from scipy.optimize import OptimizeResult, minimize, minimize_scalar

from . import _validate, config, modal
from ._matrices import _energy_root, _independent_rows
from .engine import IntegrationEngine, ResidualEngine
from .exceptions import ConvergenceWarning
from .families import ZV, from_poles
from .plant import UncertainPlant
from .response import _as_steps
from .shaper import Shaper

__all__ = ["minimax_design", "MinimaxResult", "StepParameterization",
           "worst_case", "worst_residual"]


class MinimaxResult(OptimizeResult):
    """Result of :func:`minimax_design` (a ``scipy.optimize.OptimizeResult``).

    Attributes
    ----------
    shaper : Shaper
        The designed time-delay filter.
    max_cost : float
        Worst (weighted) residual energy over the whole box, found by the
        fine check after the solve (to about 1e-6 relative).
    worst_parameters : dict
        Parameter values where `max_cost` is attained.
    grid : ndarray (N, nparams)
        The parameter points the final solve used (the initial grid plus
        any points added by the worst-case check).
    costs : ndarray (N,)
        Weighted residual energy of `shaper` at every grid point.
    nominal_cost : float
        Residual energy at the nominal parameters.
    initial : Shaper
        The initial guess.
    success : bool
        Whether the optimizer converged.
    message : str
        The optimizer's message.
    nit, nfev, njev : int
        Iterations, cost evaluations and gradient evaluations, summed over
        the solves.
    refinements : int
        How many times the worst-case check enlarged the grid.
    x : ndarray
        Design variables of the final solve.
    """


class StepParameterization:
    """A command ``u = sum_i A_i H(t - T_i)`` affine in design variables.

    ``amplitudes = amp_matrix @ x + amp_offset`` and ``times =
    time_matrix @ x + time_offset``; the last time is the final time.
    Linear constraints ``ineq_matrix @ x >= ineq_offset`` and
    ``eq_matrix @ x == eq_offset`` and simple `bounds` complete it.

    Parameters
    ----------
    amp_matrix, amp_offset, time_matrix, time_offset : array_like
        The affine maps (k x m and k,).
    bounds : sequence of (lower, upper)
        Bounds on each of the m variables (None for unbounded).
    ineq : tuple (matrix, offset), optional
        Linear inequalities ``matrix @ x >= offset`` (default none).
    eq : tuple (matrix, offset), optional
        Linear equalities ``matrix @ x == offset`` (default none).
    """

    def __init__(self, amp_matrix, amp_offset, time_matrix, time_offset,
                 bounds, ineq=None, eq=None):
        self.amp_matrix = np.atleast_2d(np.asarray(amp_matrix, dtype=float))
        self.amp_offset = np.asarray(amp_offset, dtype=float).reshape(-1)
        self.time_matrix = np.atleast_2d(np.asarray(time_matrix, dtype=float))
        self.time_offset = np.asarray(time_offset, dtype=float).reshape(-1)
        self.bounds = list(bounds)
        m = self.amp_matrix.shape[1]
        self.ineq = ineq if ineq is not None else (np.zeros((0, m)),
                                                   np.zeros(0))
        self.eq = eq if eq is not None else (np.zeros((0, m)), np.zeros(0))

    @property
    def nvars(self):
        """Number of design variables m."""
        return self.amp_matrix.shape[1]

    def steps(self, x):
        """Step amplitudes and times for design variables `x`.

        Parameters
        ----------
        x : ndarray (m,)
            Design variables.

        Returns
        -------
        amplitudes, times : ndarray (k,)
            The step sequence (times in seconds).
        """
        return (self.amp_matrix @ x + self.amp_offset,
                self.time_matrix @ x + self.time_offset)

    def energy_squared(self, engine, x, gradient=False):
        """Squared residual energy ``F**2`` at every sample of `engine`.

        Parameters
        ----------
        engine : ResidualEngine
            The plant samples.
        x : ndarray (m,)
            Design variables.
        gradient : bool
            Also return the gradient with respect to `x`.

        Returns
        -------
        J : ndarray (N,)
            ``F**2`` (:meth:`ResidualEngine.energy_squared`).
        dJ_dx : ndarray (N, m)
            With `gradient`: its gradient with respect to `x`.
        """
        amps, times = self.steps(x)
        # Iterates may have unordered times (negative delays): the
        # engine's unchecked entry, smooth through them.
        steps = engine._steps(amps, times, None, ordered=False)
        if not gradient:
            return engine._energy_squared(steps, False)
        J, dJa, dJt = engine._energy_squared(steps, True)
        return J, dJa @ self.amp_matrix + dJt @ self.time_matrix

    def energy(self, engine, x, gradient=False):
        """Squared residual energy: deprecated name of :meth:`energy_squared`.

        .. deprecated:: 0.2
            It returns ``F**2``; use :meth:`energy_squared`.  Removed in
            the next release.

        Parameters
        ----------
        engine, x, gradient
            As for :meth:`energy_squared`.

        Returns
        -------
        tuple or ndarray
            As :meth:`energy_squared`.
        """
        warnings.warn("StepParameterization.energy is deprecated (it returns "
                      "F**2); use energy_squared", DeprecationWarning,
                      stacklevel=2)
        return self.energy_squared(engine, x, gradient)

    def error(self, engine, x):
        """State error at every sample and its Jacobian.

        Parameters
        ----------
        engine : ResidualEngine
            The plant samples.
        x : ndarray (m,)
            Design variables.

        Returns
        -------
        e : ndarray (N, n)
            State error ``x(T_f) - x_f``.
        de_dx : ndarray (N, n, m)
            Its Jacobian with respect to `x`.
        """
        amps, times = self.steps(x)
        e, dea, det = engine._error(
            engine._steps(amps, times, None, ordered=False), True)
        return e, dea @ self.amp_matrix + det @ self.time_matrix


def _time_delay_parameterization(num_impulses, scale, max_duration, positive):
    """Variables ``[A_0..A_{k-1}, T_1/scale..T_{k-1}/scale]``, ``T_0 = 0``."""
    k = num_impulses
    m = 2 * k - 1
    amp_matrix = np.hstack([np.eye(k), np.zeros((k, k - 1))])
    time_matrix = np.zeros((k, m))
    time_matrix[1:, k:] = scale * np.eye(k - 1)
    amp_bounds = [(0.0, None) if positive else (None, None)] * k
    time_bounds = [(0.0, max_duration / scale)] * (k - 1)
    # Times stay ordered: T_{i+1} - T_i >= 0.
    ineq = np.zeros((max(k - 2, 0), m))
    for i in range(k - 2):
        ineq[i, k + i] = -1.0
        ineq[i, k + i + 1] = 1.0
    eq = (np.concatenate([np.ones(k), np.zeros(k - 1)])[np.newaxis, :],
          np.ones(1))
    return StepParameterization(amp_matrix, np.zeros(k), time_matrix,
                                np.zeros(k), amp_bounds + time_bounds,
                                (ineq, np.zeros(ineq.shape[0])), eq)


def _default_initial(plant, k):
    """The paper's initial guess with `k` impulses for the nominal plant,
    built on the modes that ring.

    The modes are the oscillatory modes the residual weight sees (for the
    default modal weight of a state-space plant, its selected modes),
    restricted to the lightly damped ones (``zeta <= shapers.ring_zeta``)
    when there are any, so that a closed loop's well-damped servo pair is
    not what the guess cancels.  One such mode (or `k - 1` not a multiple
    of their number m): the ``(k-1)``-fold cascade of the Singh-Vadali
    filter (ZV) of the slowest of them.  Several modes with ``k - 1 = r
    m``: the multi-mode filter whose zeros of multiplicity r cancel every
    one (Eq. 7).
    """
    # The plant's own A and weight at the nominal parameters.
    A, _, Q = (a[0] for a in plant.residual_models(None)[:3])
    upper = modal._nominal_ringing_poles(A, Q, getattr(plant, "zeta_max",
                                                       None))
    if upper.size == 0:
        raise ValueError("the nominal plant has no underdamped mode that "
                         "the residual weight sees; give an initial shaper")
    m = upper.size
    if m > 1 and (k - 1) % m == 0:
        order = (k - 1) // m
        return from_poles(upper, multiplicity=order).with_name(
            f"multi-mode time-delay filter x{order}")
    wn = float(np.abs(upper[0]))
    return (ZV(wn, float(-upper[0].real / wn)) ** (k - 1)).with_name(
        f"time-delay filter x{k - 1}")


def _weights_for(plant, weighting):
    """A function params -> weights implementing `weighting`."""
    if weighting is None:
        return plant.weights
    if weighting == "uniform":
        return lambda params: np.ones(plant.as_params(params).shape[0])
    if weighting == "gaussian":
        if plant.distribution is None:
            raise ValueError("weighting='gaussian' needs an UncertainPlant "
                             "with distribution=Gaussian(...)")
        return plant.weights
    raise ValueError("weighting must be None (the plant's distribution), "
                     f"'uniform' or 'gaussian', got {weighting!r}")


def worst_case(plant, cost, *, num=None):
    """Worst value of a cost over the whole uncertain box.

    The cost is evaluated on a fine grid of the box (``num`` points per
    parameter, default ``shapers.check_grid`` = 1001 for one parameter and
    about as many points in total for several, at least 11 per axis up to
    four parameters and at most about 64 times as many points beyond), and
    every local maximum of the grid is refined by a bounded maximisation
    (Brent's method for one parameter, L-BFGS-B from the 5 worst points
    for several).

    Parameters
    ----------
    plant : UncertainPlant
        The uncertain plant (its box).
    cost : callable
        ``cost(params)`` for an (N, nparams) array returns N values.
    num : int, optional
        Points per parameter of the fine grid.

    Returns
    -------
    value : float
        The worst cost.
    params : ndarray (nparams,)
        Where it is attained.
    """
    d = plant.nparams
    if num is None:
        total = config._get("check_grid")
        # At least 11 per axis while that stays within 64x the total
        # (up to four parameters); then about 64x the total (memory).
        num = total if d == 1 else max(
            int(round(total ** (1.0 / d))),
            min(11, int((64 * total) ** (1.0 / d) + 1e-9)), 2)
    fine = plant.grid(num)
    values = cost(fine)
    best_i = int(np.argmax(values))
    best_val, best_p = float(values[best_i]), fine[best_i]
    if d == 1:
        p = fine[:, 0]
        interior = np.flatnonzero((values[1:-1] >= values[:-2])
                                  & (values[1:-1] >= values[2:])) + 1
        for i in interior:
            res = minimize_scalar(
                lambda q: -float(cost(np.array([[q]]))[0]),
                bounds=(p[i - 1], p[i + 1]), method="bounded",
                options={"xatol": 1e-12 * max(1.0, abs(p[i]))})
            if -res.fun > best_val:
                best_val, best_p = float(-res.fun), np.array([res.x])
        return best_val, best_p
    span = plant.upper - plant.lower
    for i in np.argsort(values)[::-1][:5]:
        res = minimize(lambda q: -float(cost(q[np.newaxis] * span
                                             + plant.lower)[0]),
                       (fine[i] - plant.lower) / span, method="L-BFGS-B",
                       bounds=[(0.0, 1.0)] * d)
        if -res.fun > best_val:
            best_val, best_p = float(-res.fun), res.x * span + plant.lower
    return best_val, best_p


def _parameter_grid(plant, grid):
    """The (N, nparams) design points that a `grid` argument means.

    None, an integer, or one integer per parameter: a uniform (tensor)
    grid with that many points per parameter (default ``shapers.grid``).
    Anything else: explicit points ((N, nparams) array, a dict of arrays,
    or an (N,) array for one parameter), which must lie in the box.
    """
    counts = grid is None or isinstance(grid, numbers.Integral) or (
        np.ndim(grid) == 1 and len(grid) == plant.nparams
        and all(isinstance(g, numbers.Integral) for g in grid))
    if counts:
        return plant.grid(grid)
    if isinstance(grid, numbers.Real):
        raise TypeError(f"grid must be an integer count or parameter "
                        f"points, got {grid!r}")
    points = plant.as_params(grid)
    outside = np.any((points < plant.lower) | (points > plant.upper), axis=1)
    if np.any(outside):
        raise ValueError(
            f"grid points must lie inside the bounds; "
            f"{np.count_nonzero(outside)} do not, e.g. "
            f"{dict(zip(plant.names, points[outside][0].tolist()))}")
    return points


def _add_point(plant, grid_params, point):
    """Add `point` to the grid, dropping grid points much closer to it
    than the grid spacing: nearly equal constraints make SLSQP's
    subproblems degenerate."""
    span = plant.upper - plant.lower
    scaled = (grid_params - plant.lower) / span
    p = (point - plant.lower) / span
    # The finest spacing of the grid along any axis (sorting, not pairs:
    # tensor grids have tens of thousands of points).
    spacing = 1.0
    for column in scaled.T:
        gaps = np.diff(np.unique(column))
        gaps = gaps[gaps > 1e-12]
        if gaps.size:
            spacing = min(spacing, float(gaps.min()))
    close = np.max(np.abs(scaled - p), axis=1) < spacing / 4
    return np.vstack([grid_params[~close], point])


class _Problem:
    """The epigraph problem on one grid, with cached evaluations."""

    def __init__(self, param, engine, weights2, scale, zero_engine, rows,
                 zero_root):
        self.param = param
        self.engine = engine
        self.weights2 = weights2
        self.scale = scale
        self.zero_engine = zero_engine
        self.rows = rows
        self.zero_root = zero_root
        self._key = None
        self.nfev = 0
        self.njev = 0

    def _evaluate(self, x):
        key = x.tobytes()
        if key != self._key:
            J, dJ = self.param.energy_squared(self.engine, x, gradient=True)
            self._J = self.weights2 * J / self.scale
            self._dJ = self.weights2[:, np.newaxis] * dJ / self.scale
            self._key = key
            self.nfev += 1

    def objective(self, xz):
        grad = np.zeros_like(xz)
        grad[-1] = 1.0
        return xz[-1], grad

    def cost_ineq(self, xz):
        self._evaluate(xz[:-1])
        return xz[-1] - self._J

    def cost_ineq_jac(self, xz):
        self._evaluate(xz[:-1])
        self.njev += 1
        return np.hstack([-self._dJ, np.ones((self._dJ.shape[0], 1))])

    def zero_eq(self, xz):
        e, _ = self.param.error(self.zero_engine, xz[:-1])
        return (self.zero_root @ e[0])[self.rows]

    def zero_eq_jac(self, xz):
        _, de = self.param.error(self.zero_engine, xz[:-1])
        jac = (self.zero_root @ de[0])[self.rows]
        return np.hstack([jac, np.zeros((jac.shape[0], 1))])

    def feasible(self, xz, tol=1e-8):
        """True if `xz` satisfies every constraint to `tol`."""
        for con in self.constraints():
            value = np.atleast_1d(con["fun"](xz))
            bad = value < -tol if con["type"] == "ineq" else \
                np.abs(value) > tol
            if np.any(bad):
                return False
        return True

    def constraints(self):
        p = self.param
        cons = [{"type": "ineq", "fun": self.cost_ineq,
                 "jac": self.cost_ineq_jac}]
        G, h = p.ineq
        if G.shape[0]:
            Gz = np.hstack([G, np.zeros((G.shape[0], 1))])
            cons.append({"type": "ineq", "fun": lambda xz: Gz @ xz - h,
                         "jac": lambda xz: Gz})
        E, f = p.eq
        if E.shape[0]:
            Ez = np.hstack([E, np.zeros((E.shape[0], 1))])
            cons.append({"type": "eq", "fun": lambda xz: Ez @ xz - f,
                         "jac": lambda xz: Ez})
        if self.zero_engine is not None and len(self.rows):
            cons.append({"type": "eq", "fun": self.zero_eq,
                         "jac": self.zero_eq_jac})
        return cons


def _solve(param, plant, grid_params, weights, x0, *, engine_cls,
           zero_at_nominal, tol, maxiter, method):
    """Solve the epigraph problem on `grid_params` from `x0`."""
    engine = engine_cls(plant, grid_params)
    w2 = weights(grid_params) ** 2
    J0 = param.energy_squared(engine, x0)
    scale = float(np.max(w2 * J0))
    if not scale > 0:
        scale = 1.0
    zero_engine, rows, root = None, np.zeros(0, dtype=int), None
    if zero_at_nominal:
        zero_engine = ResidualEngine(plant, None)
        # Equations in energy coordinates, L^T e = 0 with Q = L L^T, so
        # that every row has the scale of the energy.
        root = _energy_root(zero_engine.Q[0])
        _, de = param.error(zero_engine, x0)
        rows = _independent_rows(root @ de[0])
    problem = _Problem(param, engine, w2, scale, zero_engine, rows, root)
    xz0 = np.append(x0, float(np.max(w2 * J0)) / scale)
    bounds = param.bounds + [(0.0, None)]
    options = {"maxiter": maxiter}
    if method == "SLSQP":
        options["ftol"] = tol
    constraints = problem.constraints()
    res = minimize(problem.objective, xz0, jac=True, method=method,
                   bounds=bounds, constraints=constraints, options=options)
    if res.status == 8:
        # "Positive directional derivative in linesearch": SLSQP reached
        # the precision floor of `tol`.  Confirm the point with a looser
        # tolerance from where it stopped rather than report a failure.
        retry = minimize(problem.objective, res.x, jac=True, method=method,
                         bounds=bounds, constraints=constraints,
                         options=dict(options, ftol=tol * 1e3))
        same = abs(retry.fun - res.fun) <= 1e-6 * max(abs(res.fun), 1e-12)
        if retry.success or (retry.status == 8 and same
                             and problem.feasible(retry.x)):
            note = "" if retry.success else (
                "stopped at the same feasible point with both tolerances; ")
            retry.message = (f"{note}{retry.message} (confirmed with ftol="
                             f"{tol * 1e3:g} after: {res.message})")
            retry.success = True
            retry.nit += res.nit
            res = retry
    return res, problem


def _deprecated_method(method):
    """The optimizer of a deprecated ``method=`` argument: always SLSQP."""
    if method is None:
        return "SLSQP"
    if method != "SLSQP":
        # trust-constr was tried: its barrier method stalls far from the
        # optimum of this epigraph problem (thousands of iterations).
        raise ValueError(f"method must be 'SLSQP' (the only optimizer), got "
                         f"{method!r}")
    warnings.warn("minimax_design(method=) is deprecated: SLSQP is the only "
                  "optimizer; drop the argument", DeprecationWarning,
                  stacklevel=3)
    return method


def minimax_design(plant, initial=None, *, num_impulses=None, grid=None,
                   zero_at_nominal=False, positive=False, max_duration=None,
                   weighting=None, engine="closed_form", refine=True,
                   tol=1e-8, maxiter=500, max_refinements=10, method=None):
    """Minimax robust time-delay filter for an uncertain plant.

    Finds the amplitudes and times of ``A_0 + sum_i A_i exp(-s T_i)`` that
    minimise the worst (optionally Gaussian-weighted) residual energy over
    the uncertain box, with ``sum_i A_i = 1`` (T. Singh, "Minimax Design of
    Robust Controllers for Flexible Systems", Secs. IV-VI).

    Parameters
    ----------
    plant : UncertainPlant
        The uncertain plant; its residual energy is that of the built
        plants (:class:`MechanicalSystem` energy, or the state-space
        weight).
    initial : Shaper, optional
        Initial guess.  Default, as in the paper: the ``(k-1)``-fold
        cascade of the nominal plant's Singh-Vadali time-delay filter
        (ZV shaper) for its slowest underdamped mode, which has ``k``
        impulses.  A plant with m > 1 underdamped modes and ``k - 1 = r m``
        starts instead from :func:`~control_shapers.from_poles` with zeros
        of multiplicity r at every mode (a second or so to solve).
    num_impulses : int, optional
        Number of impulses ``k`` (>= 2).  Default ``len(initial)``, or 3
        (4 with `zero_at_nominal`) without an initial guess.
    grid : int, sequence of int or array_like, optional
        The parameter points of the minimax: points per parameter of a
        uniform grid (default ``shapers.grid`` = 41), or an explicit
        (N, nparams) array of points.
    zero_at_nominal : bool
        Also require ``F = 0`` at the nominal parameters (Eqs. 42-43),
        imposed as independent equations on the terminal state.
    positive : bool
        Require non-negative amplitudes.
    max_duration : float, optional
        Upper bound on the filter's duration in seconds.  Default
        ``shapers.duration_factor`` (1.2) times the initial guess's
        duration: without a bound, the residual energy of a damped plant
        keeps falling as the last impulse moves later.
    weighting : {None, 'uniform', 'gaussian'}
        Weighting of the box: None uses the plant's ``distribution``;
        'gaussian' requires one (Eq. 17).
    engine : {'closed_form', 'simulation'}
        How terminal states are computed inside the optimizer: the
        closed form (default), or numerical integration with
        finite-difference gradients (slow; for the paper's Table 1).
        The worst-case check always uses the closed form.
    refine : bool
        Check the worst case on a fine evaluation of the box and re-solve
        with any missed worst point added to the grid (default True).
    tol : float
        Optimizer tolerance (SLSQP ``ftol`` on the scaled objective).
    maxiter : int
        Maximum optimizer iterations per solve.
    max_refinements : int
        Maximum number of grid enlargements.
    method : {'SLSQP'}, optional
        Deprecated (SLSQP is the only optimizer: trust-constr's barrier
        method stalls on this epigraph problem).

        .. deprecated:: 0.2
            Passing ``method='SLSQP'`` warns; any other value raises
            ``ValueError``.  The argument is removed in the next release.

    Returns
    -------
    MinimaxResult
        With ``shaper``, ``max_cost``, ``worst_parameters``, ``grid``,
        ``costs``, ``success``, ``message``, ``nit``, ``nfev``.

    Warns
    -----
    ConvergenceWarning
        If the optimizer does not converge (``success`` is then False).

    Examples
    --------
    The paper's Eq. 41 (spring-mass-dashpot, k uncertain in [0.7, 1.3]):

    >>> import control_shapers as cs
    >>> plant = cs.UncertainPlant(
    ...     lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {'k': (0.7, 1.3)},
    ...     nominal={'k': 1.0})
    >>> result = cs.minimax_design(plant, num_impulses=3)
    >>> result.success
    True
    >>> bool(result.max_cost < 0.02)
    True
    """
    method = _deprecated_method(method)
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant")
    modal._refuse_rigid_body(plant, "minimax_design")
    if engine not in ("closed_form", "simulation"):
        raise ValueError(f"engine must be 'closed_form' or 'simulation', got "
                         f"{engine!r}")
    engine_cls = ResidualEngine if engine == "closed_form" else \
        IntegrationEngine
    weights = _weights_for(plant, weighting)
    maxiter = _validate.count(maxiter, "maxiter")
    max_refinements = _validate.count(max_refinements, "max_refinements",
                                      minimum=0)

    if initial is None:
        k = 4 if zero_at_nominal else 3
        k = _validate.count(num_impulses, "num_impulses", minimum=2) \
            if num_impulses is not None else k
        initial = _default_initial(plant, k)
    else:
        if not isinstance(initial, Shaper):
            raise TypeError("initial must be a control_shapers.Shaper")
        if num_impulses is not None and num_impulses != len(initial):
            raise ct.ControlArgument(
                f"num_impulses={num_impulses} conflicts with the "
                f"{len(initial)} impulses of initial")
        k = len(initial)
        if k < 2:
            raise ValueError("initial must have at least 2 impulses")
        if abs(initial.amplitudes.sum()) <= 1e-12 * np.abs(
                initial.amplitudes).sum():
            raise ValueError("initial amplitudes must not sum to zero (the "
                             "designed filter's amplitudes sum to 1)")
        if initial.times[0] != 0:
            raise ValueError("initial must start at time 0")
    if max_duration is None:
        max_duration = config._get("duration_factor") * initial.duration
    else:
        max_duration = _validate.positive(max_duration, "max_duration")
        if max_duration < initial.duration:
            raise ValueError(f"max_duration={max_duration} is shorter than "
                             f"the initial guess ({initial.duration:.6g} s)")

    grid_params = _parameter_grid(plant, grid)

    scale = initial.duration
    param = _time_delay_parameterization(k, scale, max_duration, positive)
    x = np.concatenate([initial.amplitudes / initial.amplitudes.sum(),
                        initial.times[1:] / scale])
    if positive:
        x[:k] = np.maximum(x[:k], 0.0)

    x, info = _solve_minimax(param, plant, x, grid_params, weights,
                            engine_cls=engine_cls,
                            zero_at_nominal=zero_at_nominal, tol=tol,
                            maxiter=maxiter, method=method, refine=refine,
                            max_refinements=max_refinements)
    amps, times = param.steps(x)
    name = "minimax" + (" (zero at nominal)" if zero_at_nominal else "")
    if not info["success"]:
        warnings.warn(f"minimax_design did not converge: {info['message']}",
                      ConvergenceWarning, stacklevel=2)
    return MinimaxResult(shaper=Shaper(amps, times, name=name),
                         initial=initial, **info)


def _solve_minimax(param, plant, x, grid_params, weights, *, engine_cls,
                  zero_at_nominal, tol, maxiter, method, refine,
                  max_refinements):
    """The minimax solve with worst-case refinement, for any
    :class:`StepParameterization`.

    Solves the epigraph problem on `grid_params` from `x`; then, if
    `refine`, finds the worst case over the whole box with
    :func:`worst_case` and, if the grid missed a worse point (by more than
    1e-6 relative), adds it and solves again, up to `max_refinements`
    times.

    Returns
    -------
    x : ndarray
        The design variables.
    info : dict
        ``max_cost``, ``worst_parameters``, ``grid``, ``costs``,
        ``nominal_cost``, ``success``, ``message``, ``nit``, ``nfev``,
        ``njev``, ``refinements`` and ``x`` (the fields of
        :class:`MinimaxResult`).
    """
    nit = nfev = njev = 0
    refinements = 0
    missed = False
    while True:
        res, problem = _solve(param, plant, grid_params, weights, x,
                              engine_cls=engine_cls,
                              zero_at_nominal=zero_at_nominal, tol=tol,
                              maxiter=maxiter, method=method)
        x = res.x[:-1]
        nit += int(res.get("nit", 0))
        nfev += problem.nfev
        njev += problem.njev
        report = _design_report(param, plant, x, grid_params, weights,
                               refine)
        if not refine:
            break
        worst_val, worst_p = report["max_cost"], report["worst_point"]
        missed = worst_val > report["costs"].max() * (1 + 1e-6) + 1e-15
        if not missed or refinements >= max_refinements:
            break
        grid_params = _add_point(plant, grid_params, worst_p)
        refinements += 1

    success = bool(res.success)
    message = str(res.message)
    if missed:
        success = False
        message += ("; the worst-case check still finds points worse than "
                    "the grid after max_refinements enlargements")
    report.pop("worst_point")
    info = dict(report, success=success, message=message, nit=nit,
                nfev=nfev, njev=njev, refinements=refinements, x=x)
    return x, info


def _weighted_residual(param, plant, weights, x):
    """``cost(params)``: the weighted residual energy ``w(p) F(p)`` of the
    design variables `x` at (N, nparams) parameter samples."""
    def cost(params):
        engine = ResidualEngine(plant, params)
        return weights(params) * np.sqrt(np.maximum(param.energy_squared(engine, x),
                                                    0.0))
    return cost


def _design_report(param, plant, x, grid_params, weights, refine):
    """The reported costs of a design: on the grid, at the nominal point,
    and the worst case (over the whole box with `refine`, else the grid).

    Returns
    -------
    dict
        ``max_cost``, ``worst_parameters`` (dict), ``worst_point``
        (array), ``grid``, ``costs`` and ``nominal_cost``.
    """
    cost = _weighted_residual(param, plant, weights, x)
    costs = cost(grid_params)
    if refine:
        worst, where = worst_case(plant, cost)
    else:
        i = int(np.argmax(costs))
        worst, where = float(costs[i]), grid_params[i]
    nominal = ResidualEngine(plant, None)
    return dict(
        max_cost=float(worst),
        worst_parameters=dict(zip(plant.names, np.atleast_1d(where)
                                  .astype(float).tolist())),
        worst_point=np.atleast_1d(where), grid=grid_params, costs=costs,
        nominal_cost=float(np.sqrt(max(param.energy_squared(nominal, x)[0], 0.0))))


def worst_residual(plant, design):
    """Worst residual energy of a design (shaper, profile or result) over
    the whole box of `plant` (:func:`worst_case`, closed form).

    Parameters
    ----------
    plant : UncertainPlant
        The uncertain plant.
    design : Shaper, BangBang or design result
        A shaper, anything with ``to_shaper()`` (a bang-bang profile) or a
        result with a ``shaper`` or ``profile`` field.

    Returns
    -------
    value : float
        The worst residual energy ``F``.
    params : ndarray (nparams,)
        Where it is attained.

    Examples
    --------
    >>> import control_shapers as cs
    >>> from control_shapers import paper
    >>> value, k = cs.worst_residual(paper.spring_mass_dashpot(),
    ...                              cs.ZVD(1.0, 0.1))
    >>> round(value, 4), k
    (0.0288, array([1.3]))
    """
    steps = _as_steps(design)

    def cost(params):
        engine = ResidualEngine(plant, params)
        return np.sqrt(np.maximum(engine.energy_squared(steps.amplitudes,
                                                steps.times), 0.0))
    return worst_case(plant, cost)
