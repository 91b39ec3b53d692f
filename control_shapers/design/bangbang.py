"""Design of switched (bang-bang) profiles for plants with rigid-body modes.

A bang-bang profile (:class:`~control_shapers.BangBang`, in
:mod:`control_shapers.shapers.profile`) is a piecewise-constant command with levels
inside ``|u| <= u_max`` (by default ``+u_max, -u_max, +u_max, ...``, the
time-optimal structure of paper Eqs. 8 and 20), ``u = 0`` after the final
time ``T_f``.  It is a step sequence, so the closed-form engine of
:mod:`control_shapers.residual.engine` gives its terminal state and the analytic
gradients with respect to the switch times (Eqs. 29-33), and the minimax
machinery of :mod:`control_shapers.design.minimax` designs it.

:func:`bangbang_design` designs

* time-optimal rest-to-rest profiles (minimum ``T_f`` subject to the
  terminal conditions at the nominal parameters, Eqs. 9-12), and robust
  time-optimal ones whose terminal state is also insensitive to the
  uncertain parameters (its derivatives with respect to them vanish at the
  nominal point, up to `robust_order`);
* minimax profiles (Sec. VI.B, Eqs. 47-53): minimum worst-case residual
  energy over the uncertain box, optionally with zero residual energy at
  the nominal parameters.

Either uses the antisymmetric parameterization of Eq. 47 (switch times
``T_1..T_n`` and the mid-maneuver time :math:`T_{n+1}`; the profile is
antisymmetric about :math:`T_{n+1}`, which places two zeros of the time-delay
filter at the origin so that the rigid body ends at rest) or a general one
with every switch time and the final time free.
"""


import control as ct
import numpy as np
from scipy.optimize import least_squares, minimize, minimize_scalar

from .. import _validate
from .._threads import single_blas_thread
from ..exceptions import ConvergenceWarning, _warn
from ..plants._box import _check_num, _parameter_grid, _read_defaults
from ..plants._matrices import _energy_root, _independent_rows
from ..plants.uncertain import UncertainPlant
from ..residual.engine import ResidualEngine
from ..shapers.profile import BangBang, _alternating
from ._epigraph import _design_report, _solve_minimax, _weights_for
from ._exchange import _exchange_minimax
from .result import DesignResult, _no_modes, _status, _worst_by_mode
from .steps import StepParameterization

__all__ = ["bangbang_design", "bangbang_parameterization"]

# -- parameterizations ---------------------------------------------------------

def bangbang_parameterization(num_switches, *, antisymmetric=True, u_max=1.0,
                              scale=1.0, max_duration=None):
    r"""Switch times of a bang-bang profile as a StepParameterization.

    Parameters
    ----------
    num_switches : int
        Number of switches k (>= 1; odd for `antisymmetric`).
    antisymmetric : bool
        True: the Eq. 47 parameterization, variables :math:`x = [T_1, ...,
        T_n, T_{n+1}] / \mathrm{scale}` with :math:`n = (k - 1) / 2` and
        :math:`T_{n+1}` the mid-maneuver time; the steps are at :math:`0,
        T_1, ..., T_n, T_{n+1}, 2 T_{n+1} - T_n, ..., 2 T_{n+1} - T_1,
        2 T_{n+1}`.  False: every
        switch free, ``x = [t_1, ..., t_k, T_f] / scale``.
    u_max : float
        Control bound (> 0); the levels alternate ``+u_max, -u_max, ...``.
    scale : float
        Time scale in seconds of the variables (> 0); choose the expected
        duration so that the variables are of order 1.
    max_duration : float, optional
        Upper bound on the final time in seconds (default none).

    Returns
    -------
    StepParameterization
        Times ordered by linear inequalities ``0 <= T_1 <= ... <= T_f``;
        the amplitudes are fixed (``amp_matrix`` is zero).

    Examples
    --------
    >>> import numpy as np
    >>> import control_shapers as cs
    >>> param = cs.bangbang_parameterization(3)
    >>> amplitudes, times = param.steps(np.array([1.0, 2.0]))
    >>> amplitudes, times
    (array([ 1., -2.,  2., -2.,  1.]), array([0., 1., 2., 3., 4.]))
    """
    k = _validate.count(num_switches, "num_switches", minimum=1)
    u_max = _validate.positive(u_max, "u_max")
    scale = _validate.positive(scale, "scale")
    if max_duration is not None:
        max_duration = _validate.positive(max_duration, "max_duration")
    levels = _alternating(k + 1, u_max)
    amps = np.concatenate([[levels[0]], np.diff(levels), [-levels[-1]]])
    if antisymmetric:
        if k % 2 != 1:
            raise ValueError(f"num_switches must be odd for an antisymmetric "
                             f"profile (2 n + 1 switches, Eq. 47), got {k}")
        n = (k - 1) // 2
        m = n + 1
        T = np.zeros((k + 2, m))
        T[1:n + 2, :] = np.eye(m)                  # T_1..T_n, T_{n+1}
        for j in range(n):                         # 2 T_{n+1} - T_i
            T[n + 2 + j, n - 1 - j] = -1.0
            T[n + 2 + j, n] = 2.0
        T[-1, n] = 2.0                             # T_f = 2 T_{n+1}
        upper = None if max_duration is None else max_duration / 2 / scale
    else:
        m = k + 1
        T = np.zeros((k + 2, m))
        T[1:, :] = np.eye(m)
        upper = None if max_duration is None else max_duration / scale
    T *= scale
    # Ordering of the free times: x_0 >= 0, x_{j+1} - x_j >= 0.
    G = np.zeros((m, m))
    G[0, 0] = 1.0
    for j in range(m - 1):
        G[j + 1, j] = -1.0
        G[j + 1, j + 1] = 1.0
    return StepParameterization(np.zeros((k + 2, m)), amps, T,
                                np.zeros(k + 2), [(0.0, upper)] * m,
                                ineq=(G, np.zeros(m)))


def _profile_from(param, x, antisymmetric, u_max, name):
    """The BangBang of design variables `x` (switch times out of order by
    rounding, as SLSQP and least squares leave them, are put in order)."""
    _amps, times = param.steps(x)
    scale = max(float(np.max(np.abs(times))), 1e-300)
    ordered = np.maximum.accumulate(times)
    if np.max(ordered - times) > 1e-8 * scale:
        raise ValueError(
            f"the switch times of the {name} profile are out of order "
            f"({times.round(6).tolist()}): no bang-bang profile with "
            f"{len(times) - 2} switches meets this design; try another "
            "num_switches or target")
    times = ordered
    if antisymmetric:
        m = x.size
        return BangBang.antisymmetric(times[1:m + 1], u_max=u_max, name=name)
    return BangBang(times[1:-1], times[-1], u_max=u_max, name=name)


def _variables_of(profile, antisymmetric, scale):
    """Design variables of a given initial profile."""
    if antisymmetric:
        if not profile.is_antisymmetric(1e-3):
            raise ValueError("initial must be antisymmetric about its "
                             "mid-maneuver time for antisymmetric=True")
        n = (profile.num_switches - 1) // 2
        return np.append(profile.switch_times[:n],
                         profile.t_final / 2) / scale
    return np.append(profile.switch_times, profile.t_final) / scale


# -- terminal equations ----------------------------------------------------------

def _stencil(plant, robust_order):
    """Parameter points and combination weights of the terminal-state
    equations ``d^j e / dp^j = 0`` at the nominal point, ``j <=
    robust_order``, by central differences of the closed form.

    Derivatives are taken with respect to ``p / half_width`` of the box,
    so every equation is dimensionless in the parameters.

    Returns
    -------
    points : ndarray (S, nparams)
    weights : ndarray (R, S)
        Each row gives one derivative (the first row the value itself).
    """
    nom = plant.nominal
    d = nom.size
    half = (plant.upper - plant.lower) / 2
    points = [nom]
    rows = [[1.0]]

    combos = []
    if robust_order >= 1:
        h = 1e-4
        for i in range(d):
            e = np.zeros(d)
            e[i] = h * half[i]
            combos.append(([e, -e], [1 / (2 * h), -1 / (2 * h)], 0.0))
    if robust_order >= 2:
        h = 1e-3
        for i in range(d):
            e = np.zeros(d)
            e[i] = h * half[i]
            combos.append(([e, -e], [1 / h ** 2, 1 / h ** 2], -2 / h ** 2))
            for j in range(i + 1, d):
                f = np.zeros(d)
                f[j] = h * half[j]
                c = 1 / (4 * h * h)
                combos.append(([e + f, e - f, -e + f, -e - f],
                               [c, -c, -c, c], 0.0))
    for offsets, coeffs, centre in combos:
        start = len(points)
        points.extend(nom + off for off in offsets)
        rows.append((centre, start, coeffs))
    S = len(points)
    W = np.zeros((len(rows), S))
    W[0, 0] = 1.0
    for r, (centre, start, coeffs) in enumerate(rows[1:], start=1):
        W[r, 0] = centre
        W[r, start:start + len(coeffs)] = coeffs
    return np.array(points), W


class _Equations:
    """Terminal-state equations at the nominal point and their parameter
    derivatives, in energy coordinates (``L^T e`` with ``Q = L L^T`` at the
    nominal point), as functions of the design variables."""

    def __init__(self, param, plant, robust_order):
        points, self.W = _stencil(plant, robust_order)
        self.param = param
        self.engine = ResidualEngine(plant, points)
        nominal = ResidualEngine(plant, None)
        self.chol = _energy_root(nominal.Q[0])
        self.rows = None
        self._key = None

    def all(self, x):
        """Every equation (R * n,) and its Jacobian (R * n, m)."""
        x = np.asarray(x, dtype=float)
        key = x.tobytes()
        if key != self._key:
            e, de = self.param.error(self.engine, x)
            r = np.einsum("rs,ij,sj->ri", self.W, self.chol, e).reshape(-1)
            dr = np.einsum("rs,ij,sjm->rim", self.W, self.chol,
                           de).reshape(r.size, -1)
            self._key, self._value = key, (r, dr)
        return self._value

    def select(self, x):
        """Keep the linearly independent equations at `x` (QR with column
        pivoting of the Jacobian); returns their number."""
        _, dr = self.all(x)
        self.rows = _independent_rows(dr)
        return self.rows.size

    def fun(self, x):
        return self.all(x)[0][self.rows]

    def jac(self, x):
        return self.all(x)[1][self.rows]


def _project(equations, param, x0):
    """Solve the terminal equations (least squares from `x0`, within the
    bounds); return the point and the residual norm."""
    lower = np.array([b[0] if b[0] is not None else -np.inf
                      for b in param.bounds])
    upper = np.array([b[1] if b[1] is not None else np.inf
                      for b in param.bounds])
    x0 = np.clip(x0, lower, upper)
    res = least_squares(lambda x: equations.all(x)[0], x0,
                        jac=lambda x: equations.all(x)[1],
                        bounds=(lower, upper), xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, max_nfev=200)
    return res.x, float(np.linalg.norm(res.fun)), res.nfev


def _template(param, plant, m):
    """Default initial guess: equally spaced switches scaled in time to
    minimise the nominal residual energy."""
    engine = ResidualEngine(plant, None)
    base = np.arange(1, m + 1, dtype=float) / m      # ends at 1 (T_f or mid)
    amps, times = param.steps(base)
    tau = times[-1] - times              # the delays scale with the time
    level = amps.sum() if engine.scaled_target else 1.0

    def cost(log_t):
        return float(param.energy_squared(engine, base * np.exp(log_t))[0])

    def costs(log_ts):
        # cost() at every scale in one evaluation of the step responses
        # (the scans are most of the template's work).
        taus = np.exp(log_ts)[:, np.newaxis] * tau
        gamma = engine._gamma(taus.reshape(-1))[0][0]
        e = np.einsum("k,jkn->jn", amps, gamma.reshape(*taus.shape, -1)) \
            - level * engine.target[0]
        return 0.5 * np.einsum("jn,nm,jm->j", e, engine.Q[0], e)

    logs = np.log(2.0) * np.arange(-20, 21)
    i = int(np.argmin(costs(logs)))
    res = minimize_scalar(cost, bounds=(logs[max(i - 1, 0)],
                                        logs[min(i + 1, logs.size - 1)]),
                          method="bounded", options={"xatol": 1e-10})
    # Finer scan around the optimum scale: the flexible modes make the
    # cost oscillate, so take the best of a local scan.
    scan = res.x + np.linspace(-0.3, 0.3, 121)
    j = int(np.argmin(costs(scan)))
    res = minimize_scalar(cost, bounds=(scan[max(j - 1, 0)],
                                        scan[min(j + 1, scan.size - 1)]),
                          method="bounded", options={"xatol": 1e-12})
    return base * np.exp(res.x)


def _time_optimal(param, equations, x0, tol, maxiter):
    """Minimise the final time subject to the selected equations."""
    c = param.time_matrix[-1]
    G, h = param.ineq
    cons = [{"type": "eq", "fun": equations.fun, "jac": equations.jac},
            {"type": "ineq", "fun": lambda x: G @ x - h,
             "jac": lambda x: G}]
    scale = float(abs(c @ x0)) or 1.0
    res = minimize(lambda x: (c @ x / scale, c / scale), x0, jac=True,
                   method="SLSQP", bounds=param.bounds, constraints=cons,
                   options={"ftol": tol, "maxiter": maxiter})
    return res


@single_blas_thread
def bangbang_design(plant, num_switches, *, objective="minimax",
                    target=None, zero_at_nominal=None, antisymmetric=True,
                    robust_order=0,
                    u_max=1.0, grid=None, initial=None, max_duration=None,
                    weighting=None, refine=True, tol=1e-10, maxiter=500,
                    max_refinements=10):
    r"""Time-optimal, robust time-optimal or minimax bang-bang profile.

    Designs the switch times of a bang-bang command :math:`|u| = u_{\max}`
    with
    `num_switches` switches for a rest-to-rest maneuver of an uncertain
    plant with rigid-body modes (T. Singh, "Minimax Design of Robust
    Controllers for Flexible Systems", Secs. III and VI.B).

    Parameters
    ----------
    plant : UncertainPlant
        The uncertain plant; its builder fixes the target (e.g. a
        :class:`MechanicalSystem` with ``target=`` and a
        ``virtual_spring=`` on the rigid-body coordinates, Eq. 16).
    num_switches : int
        Number of switches k (odd with `antisymmetric`:
        :math:`k = 2n + 1`).
    objective : {'minimax', 'time'}
        'minimax': minimise the worst residual energy over the box
        (Eqs. 49-53).  'time': minimise the final time subject to the
        terminal conditions at the nominal parameters (Eqs. 9-12) and,
        with `robust_order`, to the vanishing of their derivatives with
        respect to the uncertain parameters.
    target : array_like, optional
        Rest-to-rest target: the final displacements of a
        :class:`MechanicalSystem` (e.g. ``[1, 1]`` for the floating
        oscillator) or the final state of a state-space plant.  Default:
        the target the plant's builder gives.
    zero_at_nominal : bool, optional
        With 'minimax': also require ``F = 0`` at the nominal parameters
        (Eqs. 50 and 52), imposed as the independent equations of the
        terminal state.  Default False for 'minimax'; always True for
        'time' (False then raises).
    antisymmetric : bool
        Use the Eq. 47 parameterization (default): half the switch times
        and the mid-maneuver time are free, the profile is antisymmetric,
        which for an undamped plant brings the rigid body to rest.  False:
        every switch time and the final time are free.
    robust_order : int
        With 'time': highest order (0, 1 or 2) of the derivatives of the
        terminal state with respect to the uncertain parameters (scaled
        by the half-widths of the box) that must vanish at the nominal
        point.  Computed by central differences of the closed form over
        the parameters (step 1e-4 of the half-width for first and 1e-3
        for second derivatives).
    u_max : float
        Control bound (> 0), in the plant's input units.
    grid : int, sequence of int or array_like, optional
        Parameter points of the minimax (points per parameter, default
        ``shapers.grid`` = 41, or an (N, nparams) array): the design's
        worst case over them is minimised (with `refine`, over them and
        the fine check).  For 'time' the grid is used only for the
        reported costs.
    initial : BangBang, optional
        Initial guess with `num_switches` switches (antisymmetric for
        `antisymmetric`).  Default, see Notes.
    max_duration : float, optional
        Upper bound on the final time in seconds (default none: an
        undamped plant's residual energy does not fall with time).
    weighting : {None, 'uniform', 'gaussian'}
        Weighting of the box for 'minimax' (as in
        :func:`~control_shapers.minimax_design`).
    refine : bool
        Check the worst case on a fine evaluation of the box and, for
        'minimax', minimise the worst case over the grid and every local
        maximum of that check (by exchange, see Notes); False: over the
        grid alone (``max_cost`` is certified by the check either way).
    tol : float
        SLSQP ``ftol``.
    maxiter : int
        Maximum optimizer iterations per solve.
    max_refinements : int
        Maximum number of grid enlargements (minimax; 0 solves on the
        grid alone and reports whether the check finds worse points).

    Returns
    -------
    DesignResult
        The common fields, with ``profile`` the designed
        :class:`~control_shapers.BangBang`, ``shaper`` None,
        ``max_cost`` the worst (weighted) residual energy ``F`` over the
        whole box (fine check), ``worst_params`` where it is reached,
        ``worst_vibration`` empty (the steps of a profile sum to zero:
        no vibration ratio) and ``bounds`` with ``max_duration`` (s, or
        None), ``u_max``, ``num_switches``, ``antisymmetric`` and
        ``zero_at_nominal``.  Also:

        * ``t_final``: final time of the profile (s);
        * ``grid`` (N, nparams): parameter points of the minimax (or of
          the cost report of a time-optimal design): the design grid;
          with refinement, followed by the points of the box the
          exchange added to it (see Notes); ``costs`` (N,) the residual
          energy at each; ``grid_max_cost`` their largest;
        * ``nominal_cost``: residual energy at the nominal parameters;
        * ``equations``: number of independent terminal equations
          imposed (0 for a minimax design without `zero_at_nominal`),
          and ``constraint_violation`` their norm at the solution
          (energy units);
        * ``initial``: the initial guess (a BangBang); ``objective``,
          ``robust_order``;
        * ``limited_by``: None when converged, else what limited the
          design (as for :func:`~control_shapers.minimax_design`);
        * ``njev``, ``refinements`` (grid or working-set enlargements)
          and ``x`` (the design variables).

    Raises
    ------
    ValueError
        For an even `num_switches` with `antisymmetric`, a bad
        `objective` or `robust_order`, or an `initial` that does not fit.
    control.ControlArgument
        For ``objective='time'`` with ``zero_at_nominal=False``, or
        `robust_order` with 'minimax'.

    Warns
    -----
    ConvergenceWarning
        If the optimizer does not converge or the terminal equations are
        not met (``success`` is then False).

    Notes
    -----
    Default initial guess: a template with equally spaced switches,
    scaled in time to minimise the nominal residual energy (a coarse
    doubling scan, then a local scan and Brent's method), then moved onto
    the terminal equations by least squares (Levenberg-Marquardt type,
    ``scipy.optimize.least_squares``).  For 'time', if the independent
    equations are as many as the variables (e.g. 3 antisymmetric switches
    with `robust_order` 0, 5 with 1, 7 with 2 for one flexible mode),
    that zero is the answer; otherwise SLSQP minimises the final time
    from it.  For 'minimax' the start is the robust time-optimal profile
    of the highest `robust_order` (2, 1 or 0) whose equations the
    switches determine, as the paper starts its minimax filters from the
    robust time-delay filter; failing that, the zero of the nominal
    equations nearest the template.

    With `refine` (and `max_refinements` > 0) the minimax is solved by
    exchange, so that its work hardly depends on the size of the grid:
    SLSQP minimises the worst case over a small working set (a coarse
    grid of the box, :math:`2m + 1` points for :math:`m` variables and one
    parameter, and the peaks of the fine check at the start), in
    variables re-centred on the current point and scaled to the local
    sensitivity of the worst energy (each run at most
    :math:`\min(\mathtt{maxiter}, 50 + 10m)` iterations, restarted from its
    best point); then every
    point of the grid and every polished local maximum of the fine check
    that exceeds the working set's worst by more than 1e-8 relative
    joins it and the solve restarts from there, until none does.  The
    result's worst case over the grid and the check is then that of the
    working set, to 1e-5 relative at worst (else ``success`` is False,
    ``limited_by`` ``'refinement budget'``); ``grid`` reports the design
    grid and the points the exchange added, ``costs`` the energy at all
    of them.

    The terminal equations are :math:`L^T \partial^j e / \partial p^j = 0`
    at the nominal parameters, with :math:`e` the terminal state error and
    :math:`Q = L L^T` the nominal energy weight (so that
    :math:`\|L^T e\|^2 = 2 F^2`); linearly
    dependent ones are dropped (QR with column pivoting) at a zero of the
    equations, where their rank is that of the zero set.  With the
    antisymmetric profile of the floating oscillator only two of the four
    state equations are independent there (the rigid-body velocity
    vanishes by antisymmetry and the flexible state lies on one line),
    although with five or more switches their Jacobian has rank 3 at a
    generic point (so the rows must be chosen at a zero).

    The residual energy is that of the plant's builder; the paper's
    numbers (Eqs. 50-53) come from Eq. 16's ``1/2`` on the potential
    energy (``MechanicalSystem``'s energy), not from Eq. 49 as printed.

    Examples
    --------
    The time-optimal move of the floating oscillator (Eq. 50):

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> def oscillator(k):
    ...     K = np.array([[k, -k], [-k, k]])
    ...     return cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K,
    ...                                [1, 0], target=[1, 1],
    ...                                virtual_spring=[1, 0])
    >>> plant = cs.UncertainPlant(oscillator, {'k': (0.7, 1.3)},
    ...                           nominal={'k': 1.0})
    >>> result = cs.bangbang_design(plant, 3, objective='time', grid=11)
    >>> result.profile.switch_times.round(4)
    array([1.0027, 2.1089, 3.2152])
    >>> round(result.profile.t_final, 4)
    4.2179
    """
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant")
    if target is not None:
        target = _validate.real_array(target, "target", finite=True)
        plant = plant.with_target(target)
    k = _validate.count(num_switches, "num_switches", minimum=1)
    zero_at_nominal, robust_order = _check_objective(
        objective, zero_at_nominal, robust_order)
    if antisymmetric and k % 2 != 1:
        raise ValueError(f"num_switches must be odd for an antisymmetric "
                         f"profile (2 n + 1 switches, Eq. 47), got {k}")
    u_max = _validate.positive(u_max, "u_max")
    tol = _validate.positive(tol, "tol")
    maxiter = _validate.count(maxiter, "maxiter")
    max_refinements = _validate.count(max_refinements, "max_refinements",
                                      minimum=0)
    _validate.boolean(refine, "refine")
    _check_fixed_target(plant, target)
    weights = _weights_for(plant, weighting)
    defaults = _read_defaults()
    grid_params = _parameter_grid(plant, grid, default=defaults.grid)
    check_num = _check_num(plant, defaults.check_grid)
    if max_duration is not None:
        max_duration = _validate.positive(max_duration, "max_duration")
    if initial is not None:
        _check_initial(initial, k, u_max, max_duration)
    param, x0 = _start(plant, k, antisymmetric, u_max, max_duration, initial)

    # Dispatch on the objective; each returns the solution and its report.
    counts = {"nit": 0, "nfev": 0, "njev": 0}
    if objective == "time":
        x, x0, equations, info = _design_time_optimal(
            param, plant, x0, robust_order, initial is None, grid_params,
            weights, check_num, tol, maxiter, counts)
    else:
        x, x0, equations, info = _design_minimax(
            param, plant, x0, zero_at_nominal, initial is None, grid_params,
            weights, (refine, check_num), tol, maxiter, max_refinements,
            counts)
    success, message = info.pop("success"), info.pop("message")
    count, violation = 0, 0.0
    if zero_at_nominal:
        count, violation = _terminal_violation(equations, x)
        if violation > 1e-7:
            success = False
            info["limited_by"] = info.get("limited_by") or \
                "infeasible zero constraint"
            message += f"; the terminal equations are not met " \
                       f"(residual {violation:.3g})"

    name = _profile_name(objective, robust_order, zero_at_nominal)
    profile = _profile_from(param, x, antisymmetric, u_max, name)
    initial_profile = initial if initial is not None else \
        _profile_from(param, x0, antisymmetric, u_max, "initial")
    if not success:
        _warn(f"bangbang_design did not converge: {message}",
              ConvergenceWarning)
    bounds = dict(max_duration=max_duration, u_max=u_max, num_switches=k,
                  antisymmetric=bool(antisymmetric),
                  zero_at_nominal=bool(zero_at_nominal))
    return DesignResult(profile=profile, shaper=None,
                        t_final=profile.t_final, initial=initial_profile,
                        objective=objective, robust_order=robust_order,
                        equations=count, constraint_violation=violation,
                        success=success, status=_status(success),
                        message=message,
                        **_worst_by_mode(*_no_modes(), [], ()),
                        bounds=bounds, x=x,
                        **counts, **info)


# -- the steps of bangbang_design ------------------------------------------------

def _check_objective(objective, zero_at_nominal, robust_order):
    """Validate the objective's options; return (zero_at_nominal,
    robust_order) with the defaults of the objective applied."""
    if objective not in ("minimax", "time"):
        raise ValueError(f"objective must be 'minimax' or 'time', got "
                         f"{objective!r}")
    robust_order = _validate.count(robust_order, "robust_order", minimum=0)
    if robust_order > 2:
        raise ValueError(f"robust_order must be 0, 1 or 2, got "
                         f"{robust_order}")
    if objective == "time":
        if zero_at_nominal is False:
            raise ct.ControlArgument(
                "objective='time' imposes the terminal conditions at the "
                "nominal parameters; zero_at_nominal=False conflicts")
        return True, robust_order
    if robust_order:
        raise ct.ControlArgument(
            "robust_order applies to objective='time'; a minimax design "
            "is robust by its objective")
    return bool(zero_at_nominal), robust_order


def _check_fixed_target(plant, target):
    """Refuse a plant whose target scales with the final command level: a
    bang-bang command ends at zero, so its "target" would be the start
    (a zero-length move).  Building the nominal plant also checks the
    length of a given `target`."""
    scaled = plant.residual_models(None)[4]
    if scaled:
        raise ValueError(
            "bangbang_design needs a fixed rest-to-rest target: the plant's "
            "target scales with the final command level, which is zero for "
            "a bang-bang command; pass target= (the final displacements of "
            "a MechanicalSystem, or the final state) or build the plant "
            "with one" + ("" if target is None else f" (got {target!r})"))


def _check_initial(initial, k, u_max, max_duration):
    """Validate a user's initial profile against the design's options."""
    if not isinstance(initial, BangBang):
        raise TypeError("initial must be a control_shapers.BangBang")
    if initial.num_switches != k:
        raise ct.ControlArgument(
            f"num_switches={k} conflicts with the "
            f"{initial.num_switches} switches of initial")
    if not np.allclose(initial.levels, _alternating(k + 1, u_max)):
        raise ValueError(f"initial must be bang-bang with levels "
                         f"+-u_max = +-{u_max:g}, starting at +u_max")
    if max_duration is not None and initial.t_final > max_duration:
        raise ValueError(f"max_duration={max_duration:g} is shorter "
                         f"than the initial guess "
                         f"({initial.t_final:.6g} s)")


def _start(plant, k, antisymmetric, u_max, max_duration, initial):
    """The parameterization (time scale from the start) and the start."""
    if initial is not None:
        scale = initial.t_final
    else:
        unit = bangbang_parameterization(k, antisymmetric=antisymmetric,
                                         u_max=u_max)
        m = (k + 1) // 2 if antisymmetric else k + 1
        y = _template(unit, plant, m)
        scale = float(unit.steps(y)[1][-1])
    param = bangbang_parameterization(k, antisymmetric=antisymmetric,
                                      u_max=u_max, scale=scale,
                                      max_duration=max_duration)
    x0 = _variables_of(initial, antisymmetric, scale) if initial is not None \
        else y / scale
    if max_duration is not None and max_duration < scale:
        # A template longer than allowed, compressed in time to end at
        # max_duration (the same switching pattern, a feasible start).
        x0 = x0 * (max_duration / scale)
    return param, x0


def _design_time_optimal(param, plant, x0, robust_order, project, grid_params,
                         weights, check_num, tol, maxiter, counts):
    """Robust time-optimal switch times (Eqs. 9-12); `counts` accumulates
    the optimizer counters."""
    equations = _Equations(param, plant, robust_order)
    if project:
        xs, _, n_ls = _project(equations, param, x0)
        counts["nfev"] += n_ls
        # The projection keeps the bounds only: switch times out of order
        # are no profile (keep the template then).
        G, h = param.ineq
        if np.all(G @ xs - h >= -1e-9):
            x0 = xs
    if equations.select(x0) >= param.nvars:
        # The equations determine the switch times: nothing is left
        # to minimise (e.g. the 3-switch time-optimal profile).
        x, success, message = x0, True, "the terminal equations " \
            "determine the switch times"
        if np.linalg.norm(equations.all(x0)[0]) > 1e-7:
            message = (f"no {param.nvars}-variable switch-time solution of "
                       "the terminal equations was found from the template")
    else:
        res = _time_optimal(param, equations, x0, tol, maxiter)
        x = res.x
        counts["nit"] += int(res.nit)
        counts["nfev"] += int(res.nfev)
        counts["njev"] += int(res.get("njev", 0))
        success, message = bool(res.success), str(res.message)
    info = _design_report(param, plant, x, grid_params, weights, check_num)
    info.update(refinements=0, success=success, message=message,
                limited_by=None if success else "iteration limit"
                if "teration" in message else "line-search precision")
    return x, x0, equations, info


def _design_minimax(param, plant, x0, zero_at_nominal, from_template,
                    grid_params, weights, check, tol, maxiter,
                    max_refinements, counts):
    """Minimax switch times (Sec. VI.B, Eqs. 47-53); `check` is (refine,
    points per parameter of the fine check); `counts` accumulates the
    optimizer counters."""
    refine, check_num = check
    if from_template:
        # Start from the robust time-optimal profile of the highest
        # order that the switches determine, else from a zero of the
        # nominal terminal equations near the template.
        G, h = param.ineq
        for order in (2, 1, 0):
            eqs = _Equations(param, plant, order)
            xs, norm, n_ls = _project(eqs, param, x0)
            counts["nfev"] += n_ls
            # The projection keeps the bounds only: a zero with the switch
            # times out of order is no profile (keep the template then).
            ordered = bool(np.all(G @ xs - h >= -1e-9))
            if norm < 1e-8 and ordered and (
                    order == 0 or eqs.select(xs) >= param.nvars):
                x0 = xs
                break
    equations = _Equations(param, plant, 0)
    if zero_at_nominal and not from_template:
        x0, _, n_ls = _project(equations, param, x0)
        counts["nfev"] += n_ls
    if refine and max_refinements:
        # The grid and the fine check by exchange: the work hardly
        # depends on the size of the grid (see _exchange).
        x, info = _exchange_minimax(param, plant, x0, grid_params, weights,
                                    zero_at_nominal=zero_at_nominal, tol=tol,
                                    maxiter=maxiter,
                                    max_refinements=max_refinements,
                                    check_num=check_num)
    else:
        x, info = _solve_minimax(param, plant, x0, grid_params, weights,
                                 engine_cls=ResidualEngine,
                                 zero_at_nominal=zero_at_nominal, tol=tol,
                                 maxiter=maxiter, refine=refine,
                                 max_refinements=max_refinements,
                                 check_num=check_num)
    for key in counts:
        counts[key] += info.pop(key)
    info.pop("x")
    if zero_at_nominal:
        equations.select(x)
    return x, x0, equations, info


def _terminal_violation(equations, x):
    """Number of independent terminal equations imposed and the norm of
    all of them at `x`."""
    if equations.rows is None:
        equations.select(x)
    return (int(equations.rows.size),
            float(np.linalg.norm(equations.all(x)[0])))


def _profile_name(objective, robust_order, zero_at_nominal):
    if objective == "time":
        return "time-optimal" if robust_order == 0 else \
            f"robust time-optimal (order {robust_order})"
    return "minimax" + (" (zero at nominal)" if zero_at_nominal else "")
