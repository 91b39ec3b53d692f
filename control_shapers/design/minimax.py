"""Minimax design of robust time-delay filters (paper Secs. IV-VI.A).

The designer chooses the amplitudes ``A_i`` and times ``T_i`` of a
time-delay filter to

    min over (A_i, T_i)  max over p in the box  w(p) F(p),

with ``F`` the residual energy at the last impulse time (Eqs. 15-17) and
``w`` the optional Gaussian weight of Eq. 17.  It is solved as the
epigraph problem ``min z  s.t.  w_k^2 F_k^2 <= z`` on a grid of the box
with SLSQP and the closed-form gradients of :mod:`control_shapers.residual.engine`
(no simulation in the loop), then the worst case is checked on a much finer
evaluation of the box and the grid is enlarged with any point the grid
missed, so that the reported worst case holds over the whole box.

The same machinery serves the bang-bang designer
(:mod:`control_shapers.design.bangbang`): any command whose step amplitudes and
times are affine functions of the design variables is a
:class:`StepParameterization`.
"""

import warnings

import control as ct
import numpy as np
from scipy.optimize import OptimizeResult

from .. import _validate, config
from ..exceptions import ConvergenceWarning
from ..families import ZV, from_poles
from ..plants import modes as modal
from ..plants._box import _check_num, _parameter_grid, _read_defaults, _worst_case
from ..plants.mechanical import MechanicalSystem
from ..plants.uncertain import UncertainPlant
from ..residual.engine import IntegrationEngine, ResidualEngine
from ..residual.response import _as_steps
from ..shapers.shaper import Shaper
from ._epigraph import _solve_minimax
from .tolerance import _robust_cascade

__all__ = ["minimax_design", "MinimaxResult", "StepParameterization",
           "worst_case", "worst_residual"]


class MinimaxResult(OptimizeResult):
    """Result of :func:`minimax_design` (a ``scipy.optimize.OptimizeResult``).

    Attributes
    ----------
    shaper : Shaper
        The designed time-delay filter.
    max_cost : float
        Worst (weighted) residual energy over the whole box, certified by
        the fine check after the solve (``shapers.check_grid`` points,
        every local maximum polished), with or without `refine`.
    grid_max_cost : float
        Largest (weighted) residual energy on the design grid; below
        `max_cost` by at most 1e-5 relative when the refinement converged.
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
        Whether the design converged: the optimizer converged on the final
        grid and (with `refine`) the grid represents the whole box.
    limited_by : str or None
        None when converged, else what limited the design: ``'iteration
        limit'``, ``'line-search precision'``, ``'infeasible zero
        constraint'``, ``'incompatible constraints'``, ``'singular
        subproblem'`` or ``'refinement budget'``.
    message : str
        What the optimizer and the refinement reported.
    nit, nfev, njev : int
        Iterations, cost evaluations and gradient evaluations, summed over
        the solves.
    refinements : int
        How many times the worst-case check enlarged the grid.
    x : ndarray
        Design variables of the final solve.
    """


def _matrix(value, name, shape=None):
    """A finite 2-D float array (of `shape`, if given)."""
    arr = _validate.real_array(value, name, finite=True)
    if arr.ndim != 2:
        raise ct.ControlDimension(f"{name} must be a 2-D array (steps x "
                                  f"variables), got shape {arr.shape}")
    if shape is not None and arr.shape != shape:
        raise ct.ControlDimension(f"{name} must have shape {shape} (as "
                                  f"amp_matrix), got {arr.shape}")
    return arr


def _vector(value, name, n):
    arr = _validate.real_array(value, name, finite=True).reshape(-1)
    if arr.size != n:
        raise ct.ControlDimension(f"{name} must have {n} entries (one per "
                                  f"step), got {arr.size}")
    return arr


def _bounds(bounds, m):
    try:
        pairs = [tuple(b) for b in bounds]
    except TypeError:
        raise TypeError("bounds must be a sequence of (lower, upper) "
                        "pairs") from None
    if len(pairs) != m or any(len(b) != 2 for b in pairs):
        raise ct.ControlDimension(f"bounds must give one (lower, upper) "
                                  f"pair per variable ({m}), got "
                                  f"{len(pairs)}")
    return pairs


def _linear(pair, name, m):
    """Linear constraints ``(matrix (r, m), offset (r,))``."""
    if pair is None:
        return np.zeros((0, m)), np.zeros(0)
    try:
        matrix, offset = pair
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a pair (matrix, offset)") from None
    matrix = np.asarray(matrix, dtype=float).reshape(-1, m) if np.size(
        matrix) % m == 0 and np.ndim(matrix) == 2 else None
    if matrix is None:
        raise ct.ControlDimension(f"{name} matrix must have {m} columns "
                                  f"(one per variable)")
    offset = _vector(offset, f"{name} offset", matrix.shape[0])
    return matrix, offset


class StepParameterization:
    """A command ``u = sum_i A_i H(t - T_i)`` affine in design variables.

    ``amplitudes = amp_matrix @ x + amp_offset`` and ``times =
    time_matrix @ x + time_offset``; the last time is the final time.
    Linear constraints ``ineq_matrix @ x >= ineq_offset`` and
    ``eq_matrix @ x == eq_offset`` and simple `bounds` complete it.

    Parameters
    ----------
    amp_matrix, amp_offset, time_matrix, time_offset : array_like
        The affine maps (k x m and k,); shapes that do not match raise
        ``control.ControlDimension``.
    bounds : sequence of (lower, upper)
        Bounds on each of the m variables (None for unbounded).
    ineq : tuple (matrix, offset), optional
        Linear inequalities ``matrix @ x >= offset`` (default none).
    eq : tuple (matrix, offset), optional
        Linear equalities ``matrix @ x == offset`` (default none).
    """

    def __init__(self, amp_matrix, amp_offset, time_matrix, time_offset,
                 bounds, ineq=None, eq=None):
        self.amp_matrix = _matrix(amp_matrix, "amp_matrix")
        k, m = self.amp_matrix.shape
        self.amp_offset = _vector(amp_offset, "amp_offset", k)
        self.time_matrix = _matrix(time_matrix, "time_matrix", (k, m))
        self.time_offset = _vector(time_offset, "time_offset", k)
        self.bounds = _bounds(bounds, m)
        self.ineq = _linear(ineq, "ineq", m)
        self.eq = _linear(eq, "eq", m)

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

    The modes are those that ring by the rule of
    :func:`~control_shapers.ringing_modes` (with the plant's
    ``mode_selection``) among the oscillatory modes the residual weight
    sees (all of those it sees if the rule selects none), so that a
    closed loop's well-damped servo pair is not what the guess cancels.
    One such mode (or `k - 1` not a multiple of their number m): the
    ``(k-1)``-fold cascade of the Singh-Vadali filter (ZV) of the
    slowest of them.  Several modes with ``k - 1 = r
    m``: the multi-mode filter whose zeros of multiplicity r cancel every
    one (Eq. 7); where no positive such filter exists, the robust cascade
    of one ZV-D^n shaper per mode over the box.
    """
    # The plant's own A and weight at the nominal parameters.
    A, _, Q = (a[0] for a in plant.residual_models(None)[:3])
    upper = modal._nominal_ringing_poles(A, Q, plant.mode_selection)
    if upper.size == 0:
        raise ValueError("the nominal plant has no underdamped mode that "
                         "the residual weight sees; give an initial shaper")
    m = upper.size
    if m > 1 and (k - 1) % m == 0:
        order = (k - 1) // m
        try:
            return from_poles(upper, multiplicity=order).with_name(
                f"multi-mode time-delay filter x{order}")
        except ValueError:
            cascade = _robust_cascade(plant, k)
            if cascade is not None:
                return cascade.with_name(f"robust cascade of {m} modes")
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
    about as many points in total for several, at least 11 per axis), and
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
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant")
    if not callable(cost):
        raise TypeError("cost must be callable: cost(params) -> N values")
    if num is None:
        num = _check_num(plant, _validate.count(
            config._get("check_grid"), "shapers.check_grid", minimum=3))
    else:
        num = _validate.count(num, "num", minimum=3)
    return _worst_case(plant, cost, num)


def _solver_options(tol, maxiter, max_refinements, refine):
    """Validated (tol, maxiter or None, max_refinements)."""
    tol = _validate.positive(tol, "tol")
    if maxiter is not None:
        maxiter = _validate.count(maxiter, "maxiter")
    max_refinements = _validate.count(max_refinements, "max_refinements",
                                      minimum=0)
    _validate.boolean(refine, "refine")
    return tol, maxiter, max_refinements


def minimax_design(plant, initial=None, *, num_impulses=None, grid=None,
                   zero_at_nominal=False, positive=False, max_duration=None,
                   weighting=None, engine="closed_form", refine=True,
                   tol=1e-8, maxiter=None, max_refinements=10):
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
        Re-solve with the local maxima of the fine check that the grid
        misses added to it, until the grid's maximum is within 1e-5
        (relative) of the box's (default True).  Either way `max_cost` is
        certified over the whole box and `grid_max_cost` is the grid's.
    tol : float
        Optimizer tolerance (SLSQP ``ftol`` on the objective normalised
        by the current worst cost), finite and > 0.
    maxiter : int, optional
        Maximum iterations of each SLSQP run; default ``100 + 20 m`` for
        m design variables (``2 k - 1``).
    max_refinements : int
        Maximum number of grid enlargements (>= 0).

    Returns
    -------
    MinimaxResult
        With ``shaper``, ``max_cost``, ``grid_max_cost``,
        ``worst_parameters``, ``grid``, ``costs``, ``success``,
        ``limited_by``, ``message``, ``nit``, ``nfev``.

    Raises
    ------
    ValueError
        For an option out of range (`tol`, `maxiter`, `max_refinements`,
        `grid`, `max_duration`) or a ``shapers.*`` default out of range
        (``grid`` >= 1, ``check_grid`` >= 3, ``duration_factor`` >= 1).
    TypeError
        For an option of the wrong type.

    Warns
    -----
    ConvergenceWarning
        If the design does not converge (``success`` is then False and
        ``limited_by`` says why).

    Notes
    -----
    The epigraph problem ``min z  s.t.  w_k^2 F_k^2 / s <= z`` is solved
    on the grid by SLSQP runs confined to a trust region around the
    current point, each restarted from the best admissible iterate of
    the last with the energies re-normalised by the current worst ``s``
    (times are in units of the initial guess's duration): the design
    converges when a run converges inside its trust region, or when no
    run improves the worst cost by more than 1e-6 relative (the precision
    floor, said in ``message``).  The ``shapers.*`` defaults are read once,
    when the call starts.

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
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant")
    modal._refuse_rigid_body(plant, "minimax_design")
    if engine not in ("closed_form", "simulation"):
        raise ValueError(f"engine must be 'closed_form' or 'simulation', got "
                         f"{engine!r}")
    engine_cls = ResidualEngine if engine == "closed_form" else \
        IntegrationEngine
    weights = _weights_for(plant, weighting)
    tol, maxiter, max_refinements = _solver_options(
        tol, maxiter, max_refinements, refine)
    defaults = _read_defaults()
    grid_params = _parameter_grid(plant, grid, default=defaults.grid)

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
        max_duration = defaults.duration_factor * initial.duration
    else:
        max_duration = _validate.positive(max_duration, "max_duration")
        if max_duration < initial.duration:
            raise ValueError(f"max_duration={max_duration} is shorter than "
                             f"the initial guess ({initial.duration:.6g} s)")

    scale = initial.duration
    param = _time_delay_parameterization(k, scale, max_duration, positive)
    x = np.concatenate([initial.amplitudes / initial.amplitudes.sum(),
                        initial.times[1:] / scale])
    if positive:
        x[:k] = np.maximum(x[:k], 0.0)

    if maxiter is None:
        # More variables need more iterations.
        maxiter = 100 + 20 * param.nvars
    x, info = _solve_minimax(param, plant, x, grid_params, weights,
                             engine_cls=engine_cls,
                             zero_at_nominal=zero_at_nominal, tol=tol,
                             maxiter=maxiter, refine=refine,
                             max_refinements=max_refinements,
                             check_num=_check_num(plant,
                                                  defaults.check_grid))
    amps, times = param.steps(x)
    name = "minimax" + (" (zero at nominal)" if zero_at_nominal else "")
    if not info["success"]:
        warnings.warn(f"minimax_design did not converge: {info['message']}",
                      ConvergenceWarning, stacklevel=2)
    return MinimaxResult(shaper=Shaper(amps, times, name=name),
                         initial=initial, **info)


def worst_residual(plant, design):
    """Worst residual energy of a design (shaper, profile or result) over
    the whole box of `plant` (:func:`worst_case`, closed form).

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The uncertain plant; a fixed plant has one residual energy, its
        "worst" (returned with an empty parameter array).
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
    if not isinstance(plant, UncertainPlant):
        if not isinstance(plant, (MechanicalSystem, ct.StateSpace,
                                  ct.TransferFunction)):
            raise TypeError(
                "plant must be an UncertainPlant, a MechanicalSystem or a "
                f"python-control StateSpace/TransferFunction, got "
                f"{type(plant).__name__}")
        energy = ResidualEngine(plant).energy_squared(steps.amplitudes,
                                                      steps.times)
        return float(np.sqrt(max(float(energy[0]), 0.0))), np.zeros(0)

    def cost(params):
        engine = ResidualEngine(plant, params)
        return np.sqrt(np.maximum(engine.energy_squared(steps.amplitudes,
                                                steps.times), 0.0))
    return worst_case(plant, cost)
