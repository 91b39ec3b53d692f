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
:class:`~control_shapers.StepParameterization`.
"""

import warnings

import control as ct
import numpy as np

from .. import _validate, config
from .._threads import single_blas_thread
from ..exceptions import ConvergenceWarning
from ..families import ZV, from_poles
from ..plants import modes as modal
from ..plants._box import _check_num, _parameter_grid, _read_defaults, _worst_case
from ..plants.mechanical import MechanicalSystem
from ..plants.uncertain import UncertainPlant
from ..residual.engine import IntegrationEngine, ResidualEngine
from ..shapers.shaper import Shaper, _as_steps
from ._cascade import _robust_cascade
from ._epigraph import _solve_minimax, _weights_for
from ._shortest import _vibration
from .result import DesignResult, _no_modes, _status
from .steps import StepParameterization
from .tolerance import mode_samples

__all__ = ["minimax_design", "worst_case", "worst_residual"]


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


@single_blas_thread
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


@single_blas_thread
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
    DesignResult
        The common fields, with ``shaper`` the designed filter,
        ``profile`` None, ``max_cost`` the worst (weighted) residual
        energy ``F`` over the whole box, certified by the fine check
        after the solve (``shapers.check_grid`` points, every local
        maximum polished), with or without `refine`; ``worst_params``
        where it is reached; ``worst_vibration`` the worst residual
        vibration ratio of every oscillatory mode on the fine check
        grid (empty if the number of modes changes over the box), and
        ``bounds`` with ``max_duration`` (s), ``positive``,
        ``num_impulses`` and ``zero_at_nominal``.  Also:

        * ``grid_max_cost``: the largest (weighted) residual energy on
          the design grid (below `max_cost` by at most 1e-5 relative
          when the refinement converged);
        * ``grid`` (N, nparams): the parameter points of the final solve
          (the initial grid and the points the check added), and
          ``costs`` (N,) the weighted residual energy at each;
        * ``nominal_cost``: the residual energy at the nominal
          parameters;
        * ``initial``: the initial guess (a Shaper);
        * ``limited_by``: None when converged, else what limited the
          design: ``'iteration limit'``, ``'line-search precision'``,
          ``'infeasible zero constraint'``, ``'incompatible
          constraints'``, ``'singular subproblem'`` or ``'refinement
          budget'``;
        * ``njev`` (gradient evaluations), ``refinements`` (grid
          enlargements) and ``x`` (the design variables).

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
    shaper = Shaper(amps, times, name=name)
    worst_vibration, worst_modes = _box_vibration(
        plant, shaper, _check_num(plant, defaults.check_grid))
    bounds = dict(max_duration=float(max_duration), positive=bool(positive),
                  num_impulses=k, zero_at_nominal=bool(zero_at_nominal))
    return DesignResult(shaper=shaper, profile=None,
                        status=_status(info["success"]),
                        worst_vibration=worst_vibration,
                        worst_modes=worst_modes, bounds=bounds,
                        initial=initial, **info)


def _box_vibration(plant, shaper, num):
    """Worst residual vibration ratio of every oscillatory mode of `plant`
    on the fine grid of its box (`num` points per parameter), and the
    (wn, zeta) where each is reached; empty where the ratio is not
    defined over the box (the number of modes changes)."""
    try:
        wn, zeta = mode_samples(plant, plant.grid(num))
    except ValueError:
        return _no_modes()
    v = _vibration(np.asarray(shaper.amplitudes), np.asarray(shaper.times),
                   wn, zeta)                                  # (N, m)
    k = np.argmax(v, axis=0)
    m = np.arange(v.shape[1])
    return v[k, m], np.column_stack([wn[k, m], zeta[k, m]])


@single_blas_thread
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
