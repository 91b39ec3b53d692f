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
from ..exceptions import ConvergenceWarning, _warn
from ..families import ZV
from ..plants import modes as modal
from ..plants._box import (
    _check_num,
    _parameter_grid,
    _read_defaults,
    _worst_case,
)
from ..plants.mechanical import MechanicalSystem
from ..plants.uncertain import UncertainPlant
from ..residual.engine import IntegrationEngine, ResidualEngine
from ..shapers.shaper import Shaper, _as_steps
from ..shapers.smoother import Smoother
from ._cascade import _multimode_filter, _robust_cascade
from ._certify import certify_against_unshaped
from ._epigraph import _solve_minimax, _weights_for
from ._shortest import _vibration
from .result import DesignResult, _by_mode, _status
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


def _ringing_upper(plant):
    """The nominal poles (one per mode, by wn) of the modes the default
    start and the default duration bound are built on."""
    # The plant's own A and weight at the nominal parameters.
    A, _, Q = (a[0] for a in plant.residual_models(None)[:3])
    upper = modal._nominal_ringing_poles(A, Q, plant.mode_selection)
    if upper.size == 0:
        raise ValueError("the nominal plant has no underdamped mode that "
                         "the residual weight sees; give an initial shaper")
    return upper


def _reference_duration(upper, zero_at_nominal):
    """The default duration bound before the factor: the duration of the
    cascade of one ZVD shaper per mode (one damped period each), of one
    ZVDD shaper per mode (1.5 periods) with `zero_at_nominal`."""
    periods = 2 * np.pi / upper.imag
    return float((1.5 if zero_at_nominal else 1.0) * periods.sum())


def _guess(plant, upper, k, bound=np.inf):
    """The documented start with `k` impulses (see :func:`_default_initial`)
    and the warning text when the multi-mode filter has no positive
    solution (else None); (None, None) when the multi-mode filter cannot
    last at most `bound`."""
    m = upper.size
    slow = upper[0]
    note = None
    if m > 1 and (k - 1) % m == 0:
        order = (k - 1) // m
        # No positive filter with an r-fold zero at a mode is shorter than
        # r half-periods of it (the ZV^r shaper): no use solving for it.
        if order * np.pi / slow.imag > bound * (1 + 1e-12):
            return None, None
        tdf = _multimode_filter(upper, order)
        if tdf is not None:
            return tdf.with_name(f"multi-mode {_zvd_name(order - 1)}"), None
        note = (f"no positive multi-mode filter with {k} impulses (zeros "
                f"of multiplicity {order} at the {m} modes) was found")
        cascade = _robust_cascade(plant, k)
        if cascade is not None:
            return cascade.with_name(f"robust cascade of {m} modes"), note
    wn = float(np.abs(slow))
    return (ZV(wn, float(-slow.real / wn)) ** (k - 1)).with_name(
        _zvd_name(k - 2)), note


def _zvd_name(n):
    """The name of ZV^(n+1), a zero of multiplicity n + 1: ZVD^n, named as
    the ZVDn family names it (ZV, ZVD, ZVDD, ZVDDD, ZVD^4, ...)."""
    return "ZV" + "D" * n if n <= 3 else f"ZVD^{n}"


def _split(shaper, k):
    """`shaper` with `k` impulses: its last impulse split into equal
    parts just before it, so that the duration is kept."""
    amps, times = np.asarray(shaper.amplitudes), np.asarray(shaper.times)
    extra = k - amps.size
    if extra <= 0:
        return shaper
    gap = 0.01 * (times[-1] - times[-2])
    return Shaper(np.concatenate([amps[:-1], np.full(extra + 1, amps[-1]
                                                     / (extra + 1))]),
                  np.concatenate([times[:-1], times[-1] - gap * np.arange(
                      extra, -1, -1)]),
                  name=f"{shaper.name} split to {k} impulses")


def _compressed(shaper, bound):
    """`shaper` with its times scaled to last `bound`."""
    return Shaper(shaper.amplitudes, shaper.times * (bound / shaper.duration),
                  name=f"{shaper.name} compressed to {bound:.6g} s")


def _default_initial(plant, upper, k, bound, zero_at_nominal, worst):
    """The start with `k` impulses for the nominal plant, built on the
    modes that ring, no longer than `bound`.

    The modes are those that ring by the rule of
    :func:`~control_shapers.ringing_modes` (with the plant's
    ``mode_selection``) among the oscillatory modes the residual weight
    sees (all of those it sees if the rule selects none), so that a
    closed loop's well-damped servo pair is not what the guess cancels.
    One such mode (or `k - 1` not a multiple of their number m): the
    ``(k-1)``-fold cascade of the Singh-Vadali filter (ZV) of the
    slowest of them.  Several modes with :math:`k - 1 = r m`: the multi-mode
    filter whose zeros of multiplicity r cancel every one (Eq. 7); where
    no positive such filter exists, the robust cascade of one ZV-D^n
    shaper per mode over the box (with a ConvergenceWarning).  Where that
    start is longer than `bound`: of that start with its times scaled
    to `bound` and the start with the default number of impulses (3, or
    4 with `zero_at_nominal`) with its last impulse split to reach `k`,
    the one of smaller worst cost on the design grid (`worst(shaper)`).

    Returns
    -------
    Shaper
        The start (its name says which).
    """
    guess, note = _guess(plant, upper, k, bound)
    if note is not None:
        _warn(f"minimax_design: {note}; starting from the "
              f"{guess.name}", ConvergenceWarning)
    if guess is not None and guess.duration <= bound * (1 + 1e-12):
        return guess
    options = [] if guess is None else [_compressed(guess, bound)]
    if guess is None:
        cascade = _robust_cascade(plant, k)
        if cascade is not None:
            options.append(_compressed(cascade.with_name(
                f"robust cascade of {upper.size} modes"), bound))
    k0 = min(k, 4 if zero_at_nominal else 3)
    if k0 < k:
        with warnings.catch_warnings():
            # Only the documented start's failure is worth a warning.
            warnings.simplefilter("ignore", ConvergenceWarning)
            short, _ = _guess(plant, upper, k0)
        if short.duration <= bound * (1 + 1e-12):
            options.append(_split(short, k))
    if not options:
        raise ValueError(f"max_duration={bound:.6g} is shorter than any "
                         f"initial guess with {k} impulses; give a longer "
                         "max_duration or an initial shaper")
    return min(options, key=worst)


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


def _refuse_other_target(plant):
    """Raise ValueError if the nominal plant's target is not the
    equilibrium of the unit command (a filter whose amplitudes sum to 1
    brings the plant to that equilibrium, nowhere else)."""
    A, B, _, x_f, scaled = plant.residual_models(None)[:5]
    if scaled:
        return
    A, B, x_f = A[0], B[0], x_f[0]
    equilibrium = np.linalg.solve(A, -B)
    scale = max(float(np.abs(equilibrium).max(initial=0.0)), 1e-300)
    if np.abs(x_f - equilibrium).max(initial=0.0) > 1e-9 * scale:
        raise ValueError(
            "minimax_design: the target is not the equilibrium of the unit "
            "command, where every filter whose amplitudes sum to 1 brings "
            "the plant: the equilibrium state is "
            f"{np.array2string(equilibrium + 0.0, precision=6)} at the "
            "nominal parameters (leave target= out to use it); for a move "
            "to another state, shape the reference of a closed loop or use "
            "bangbang_design")


def _grid_worst(plant, grid_params, weights):
    """``worst(shaper)``: the largest weighted squared residual energy of
    a shaper on the design grid."""
    engine = ResidualEngine(plant, grid_params)
    w2 = weights(grid_params) ** 2

    def worst(shaper):
        return float(np.max(w2 * engine.energy_squared(shaper.amplitudes,
                                                       shaper.times)))
    return worst


def _check_initial(initial, num_impulses):
    """The number of impulses of a given initial guess, checked."""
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
    return k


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
                   zero_at_nominal=False, positive=True, max_duration=None,
                   weighting=None, engine="closed_form", refine=True,
                   tol=1e-8, maxiter=None, max_refinements=10):
    r"""Minimax robust time-delay filter for an uncertain plant.

    Finds the amplitudes and times of :math:`A_0 + \sum_i A_i e^{-s T_i}`
    that minimise the worst (optionally Gaussian-weighted) residual energy
    over the uncertain box, with :math:`\sum_i A_i = 1` (T. Singh, "Minimax Design of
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
        (ZV shaper) for its slowest mode that rings, which has ``k``
        impulses.  A plant with m > 1 such modes and :math:`k - 1 = r m`
        starts instead from the positive multi-mode filter of
        :func:`~control_shapers.from_poles` with zeros of multiplicity r
        at every mode (its equations solved from all starts at once);
        where none is found, from the robust cascade of one ZV-D^n shaper
        per mode over the box, with a ConvergenceWarning.  A start
        longer than `max_duration` is replaced by the better (smaller
        worst cost on the grid) of itself with its times scaled to
        `max_duration` and the default start with 3 impulses (4 with
        `zero_at_nominal`) whose last impulse is split to reach ``k``.
        The result's ``start`` names the start used.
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
        Require non-negative amplitudes (default True): the shaped step
        then never exceeds its final value.  With False, the message and
        ``peak_overshoot`` state how far the shaped step overshoots.
    max_duration : float, optional
        Upper bound on the filter's duration in seconds.  Default
        ``shapers.duration_factor`` (1.2) times the sum over the modes
        that ring of one nominal damped period :math:`2\pi / \omega_d` each (the
        duration of the cascade of one ZVD shaper per mode; 1.5 periods
        each, a ZVDD shaper, with `zero_at_nominal`), or times the given
        `initial`'s duration if that is longer.  It does not depend on
        `num_impulses`.  Without a bound the residual energy of a damped
        plant keeps falling as the last impulse moves later.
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
        Maximum iterations of each SLSQP run; default :math:`100 + 20 m`
        for :math:`m` design variables (:math:`2k - 1`).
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
        vibration ratio of every mode that rings (closed form on each
        sample's modes over the fine check grid; empty if the number of
        modes changes over the box), ``worst_modes`` the (wn, zeta)
        and ``worst_vibration_params`` the parameter values where each
        is reached, ``limiting_mode`` the index of the mode with the
        largest, and ``bounds`` with ``max_duration`` (s, the bound in
        force), ``positive``, ``num_impulses`` and ``zero_at_nominal``.
        Also:

        * ``start``: ``'initial'`` for a given initial guess, else the
          name of the default start used (see `initial`);
        * ``peak_overshoot``: how far the shaped unit step (the running
          sum of the amplitudes) exceeds its final value 1 (0 with
          `positive`);
        * ``unshaped_cost``: the worst (weighted) residual energy of the
          unshaped command over the fine grid; a design above it is
          never a success (``limited_by`` ``'worse than unshaped'``);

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
          constraints'``, ``'singular subproblem'``, ``'refinement
          budget'`` or ``'worse than unshaped'``;
        * ``njev`` (gradient evaluations), ``refinements`` (grid
          enlargements) and ``x`` (the design variables).

    Raises
    ------
    ValueError
        For an option out of range (`tol`, `maxiter`, `max_refinements`,
        `grid`, `max_duration`) or a ``shapers.*`` default out of range
        (``grid`` >= 1, ``check_grid`` >= 3, ``duration_factor`` >= 1);
        for a plant with a rigid-body mode (shape the reference of a
        closed loop, or use :func:`~control_shapers.bangbang_design`) or
        with a fixed target that is not the equilibrium of the unit
        command (the message gives the equilibrium).
    TypeError
        For an option of the wrong type.

    Warns
    -----
    ConvergenceWarning
        If the design does not converge (``success`` is then False and
        ``limited_by`` says why), or the documented multi-mode start has
        no positive solution and another start is used.

    Notes
    -----
    The epigraph problem
    :math:`\min z \ \text{s.t.}\ w_k^2 F_k^2 / s \le z` is solved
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
    _refuse_other_target(plant)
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

    _validate.boolean(positive, "positive")
    if initial is not None:
        k = _check_initial(initial, num_impulses)
    elif num_impulses is not None:
        k = _validate.count(num_impulses, "num_impulses", minimum=2)
    else:
        k = 4 if zero_at_nominal else 3
    upper = _ringing_upper(plant)
    if max_duration is None:
        reference = _reference_duration(upper, zero_at_nominal)
        if initial is not None:
            reference = max(reference, initial.duration)
        max_duration = defaults.duration_factor * reference
    else:
        max_duration = _validate.positive(max_duration, "max_duration")
        if initial is not None and max_duration < initial.duration:
            raise ValueError(f"max_duration={max_duration} is shorter than "
                             f"the initial guess ({initial.duration:.6g} s)")
    start = "initial"
    if initial is None:
        initial = _default_initial(
            plant, upper, k, max_duration, zero_at_nominal,
            _grid_worst(plant, grid_params, weights))
        start = initial.name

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
    shaper = Shaper(amps, times, name=name)
    num = _check_num(plant, defaults.check_grid)
    certify_against_unshaped(plant, info, num, weights)
    overshoot = float(max(np.max(np.cumsum(shaper.amplitudes)) - 1.0, 0.0))
    if not positive:
        info["message"] += (f"; the shaped step peaks at "
                            f"{1 + overshoot:.6g} times its final value")
    if not info["success"]:
        _warn(f"minimax_design did not converge: {info['message']}",
              ConvergenceWarning)
    by_mode = _box_vibration(plant, upper, shaper, num)
    bounds = dict(max_duration=float(max_duration), positive=bool(positive),
                  num_impulses=k, zero_at_nominal=bool(zero_at_nominal))
    return DesignResult(shaper=shaper, profile=None,
                        status=_status(info["success"]), bounds=bounds,
                        initial=initial, start=start,
                        peak_overshoot=overshoot, **by_mode, **info)


def _box_vibration(plant, upper, shaper, num):
    """The worst residual vibration ratio of every selected mode (the
    modes that ring at the nominal parameters, `upper`, by the rule of
    :func:`~control_shapers.ringing_modes` with the plant's
    ``mode_selection``), from the closed form on each sample's modes over
    the fine grid of the box (`num` points per parameter): the fields
    ``worst_vibration``, ``worst_modes``, ``worst_vibration_params`` and
    ``limiting_mode``; empty where the ratio is not defined over the box
    (the number of modes changes)."""
    params = plant.grid(num)
    try:
        wn, zeta = mode_samples(plant, params)
        wn0, _ = mode_samples(plant)
    except ValueError:
        return _by_mode(None, None, None, params, plant.names)
    # The oscillatory modes at the nominal that are the selected ones.
    picked = sorted({int(np.argmin(np.abs(wn0[0] - abs(p)))) for p in upper})
    wn, zeta = wn[:, picked], zeta[:, picked]
    v = _vibration(np.asarray(shaper.amplitudes), np.asarray(shaper.times),
                   wn, zeta)                                  # (N, m)
    return _by_mode(v, wn, zeta, params, plant.names)


@single_blas_thread
def worst_residual(plant, design):
    """Worst residual energy of a design (shaper, profile or result) over
    the whole box of `plant` (:func:`worst_case`, closed form).

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The uncertain plant; a fixed plant has one residual energy, its
        "worst" (returned with an empty parameter array).
    design : Shaper, BangBang, Smoother or design result
        A shaper, anything with ``to_shaper()`` (a bang-bang profile), a
        smoother (a unit step through it, exact:
        :meth:`ResidualEngine.smoother_energy`) or a result with a
        ``shaper``, ``profile`` or ``smoother`` field.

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
    smoother = design.get("smoother") if isinstance(design, dict) \
        else design
    if isinstance(smoother, Smoother):
        return _worst_smoother_residual(plant, smoother)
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


def _worst_smoother_residual(plant, smoother):
    """:func:`worst_residual` of a smoother's command."""
    if not isinstance(plant, UncertainPlant):
        F = ResidualEngine(plant).smoother_energy(smoother)
        return float(F[0]), np.zeros(0)
    return worst_case(plant, lambda params: ResidualEngine(
        plant, params).smoother_energy(smoother))
