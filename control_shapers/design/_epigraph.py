"""The epigraph solve of the minimax designers, with worst-case refinement.

``min z  s.t.  w_k^2 F_k^2 / s <= z`` on a grid of the box, for any
:class:`~control_shapers.StepParameterization` (the minimax time-delay
filter and the bang-bang designer share it).  What makes it converge on
several modes and many impulses:

* scaling: the design variables are of order 1 (times in units of the
  initial guess's duration), and every solve normalises the energies by
  the current worst ``s``, so that the epigraph variable starts at 1;
* restarts with a trust region: each SLSQP run is confined to a box of
  radius ``r`` around the current point and restarted from the best
  admissible iterate it visited (SLSQP returns its last iterate, which
  after a failed line search can be far worse); ``r`` shrinks when a run
  brings no progress and grows when the best step reached the box;
* a convergence rule that says what limited a design: SLSQP's own
  convergence inside the trust region, or no restart improving the worst
  cost by more than 1e-6 relative (the precision floor); otherwise the
  iteration limit, the line-search precision, an infeasible zero
  constraint or the refinement budget is reported in ``limited_by``;
* refinement by exchange: every local maximum of the fine check that the
  grid misses by more than 1e-5 relative is added at once.
"""

import numpy as np
from scipy.optimize import minimize

from ..plants._box import _local_maxima
from ..plants._matrices import _energy_root, _independent_rows
from ..residual.engine import ResidualEngine

__all__ = []

# Most SLSQP runs (restarts) per grid; relative gains below _FLOOR count
# as no progress, and _STALLS runs without progress end the solve.
_MAX_RUNS, _FLOOR, _STALLS = 40, 1e-6, 4
# The grid represents the box when the fine check's worst exceeds the
# grid's maximum by at most this (relative).
_REFINE_RTOL = 1e-5
# Trust-region radius in the (order-1) design variables.
_RADIUS0, _RADIUS_MAX = 0.5, 1.0

# What an SLSQP exit status means for the design.
_LIMITS = {9: "iteration limit", 8: "line-search precision",
           4: "incompatible constraints", 3: "singular subproblem",
           5: "singular subproblem", 6: "singular subproblem",
           7: "singular subproblem", 2: "singular subproblem"}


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

    def worst(self, x):
        """Largest scaled cost at design variables `x`."""
        self._evaluate(x)
        return float(np.max(self._J))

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


def _limits(param):
    lo = np.array([-np.inf if b[0] is None else b[0] for b in param.bounds])
    hi = np.array([np.inf if b[1] is None else b[1] for b in param.bounds])
    return lo, hi


class _Admissible:
    """The constraints other than the epigraph's, to rounding: linear
    inequalities and equalities, bounds, and the zero at the nominal."""

    def __init__(self, param, problem_zero):
        self.G, self.h = param.ineq
        self.E, self.f = param.eq
        self.lo, self.hi = _limits(param)
        self.zero = problem_zero

    def __call__(self, x, zero_tol):
        ok = (np.all(self.G @ x - self.h >= -1e-10)
              and np.all(np.abs(self.E @ x - self.f) <= 1e-10)
              and np.all(x >= self.lo - 1e-12)
              and np.all(x <= self.hi + 1e-12))
        if ok and self.zero is not None:
            ok = bool(np.all(np.abs(self.zero(np.append(x, 0.0)))
                             <= zero_tol))
        return bool(ok)


def _zero_setup(param, plant, x0, zero_at_nominal):
    """The engine, independent rows and energy root of the terminal
    equations ``L^T e = 0`` at the nominal (energy coordinates, so that
    every row has the scale of the energy)."""
    if not zero_at_nominal:
        return None, np.zeros(0, dtype=int), None
    zero_engine = ResidualEngine(plant, None)
    root = _energy_root(zero_engine.Q[0])
    _, de = param.error(zero_engine, x0)
    return zero_engine, _independent_rows(root @ de[0]), root


def _run(problem, x, radius, lo, hi, tol, maxiter, admissible, zero_tol):
    """One SLSQP run in the trust region; returns the result, the best
    admissible iterate (or None) with its scaled worst, and whether the
    best step reached the trust region's boundary."""
    tr_lo, tr_hi = np.maximum(lo, x - radius), np.minimum(hi, x + radius)
    bounds = [(a if np.isfinite(a) else None, b if np.isfinite(b) else None)
              for a, b in zip(tr_lo, tr_hi)] + [(0.0, None)]
    best = {"x": None, "v": problem.worst(x)}

    def track(xz):
        xi = np.asarray(xz[:-1], dtype=float)
        value = problem.worst(xi)
        if value < best["v"] and admissible(xi, zero_tol):
            best.update(x=xi.copy(), v=value)

    res = minimize(problem.objective, np.append(x, best["v"]), jac=True,
                   method="SLSQP", bounds=bounds, callback=track,
                   constraints=problem.constraints(),
                   options={"maxiter": maxiter, "ftol": tol})
    track(res.x)
    hit = False
    if best["x"] is not None:
        boxed = (tr_lo > lo) | (tr_hi < hi)
        hit = bool(np.any((np.abs(best["x"] - x) >= radius * (1 - 1e-6))
                          & boxed))
    return res, best["x"], best["v"], hit


def _solve(param, plant, grid_params, weights, x0, *, engine_cls,
           zero_at_nominal, tol, maxiter):
    """Solve the epigraph problem on `grid_params` from `x0` (restarts in
    a trust region, see the module notes).

    Returns
    -------
    x : ndarray
        The best design variables found.
    info : dict
        ``success``, ``limited_by`` (None when converged), ``message``,
        ``nit``, ``nfev``, ``njev`` and ``runs`` (SLSQP runs).
    """
    engine = engine_cls(plant, grid_params)
    w2 = weights(grid_params) ** 2
    zero_engine, rows, root = _zero_setup(param, plant, x0, zero_at_nominal)
    lo, hi = _limits(param)
    x = np.asarray(x0, dtype=float)
    worst = float(np.max(w2 * param.energy_squared(engine, x)))
    radius = _RADIUS0
    nit = nfev = njev = stalls = 0
    limited_by, message = "iteration limit", ""
    zero_tol = np.inf
    runs = 0
    for _ in range(_MAX_RUNS):
        runs += 1
        scale = worst if worst > 0 else 1.0
        problem = _Problem(param, engine, w2, scale, zero_engine, rows, root)
        admissible = _Admissible(param, problem.zero_eq if len(rows)
                                 else None)
        if len(rows) and not np.isfinite(zero_tol):
            # The zero must hold as well as the start holds it, at least
            # to 1e-9 of the energy scale.
            zero_tol = max(1e-9, float(np.max(np.abs(
                problem.zero_eq(np.append(x, 0.0))), initial=0.0)))
        res, x_best, value, hit = _run(problem, x, radius, lo, hi, tol,
                                       maxiter, admissible, zero_tol)
        nit += int(res.nit)
        nfev += problem.nfev
        njev += problem.njev
        message = str(res.message)
        gain = 1.0 - value
        if x_best is not None:
            x, worst = x_best, value * scale
            if len(rows):
                zero_tol = max(1e-9, float(np.max(np.abs(
                    problem.zero_eq(np.append(x, 0.0))), initial=0.0)))
        if res.status == 0 and not hit and (value > 1e-2 or gain <= 10 * tol):
            # Converged inside the trust region on a problem whose worst
            # is of order 1 (else re-normalise and polish).
            limited_by = None
            break
        limited_by = _LIMITS.get(res.status, message)
        if zero_at_nominal and res.status in (4, 6, 7) and x_best is None:
            limited_by = "infeasible zero constraint"
        if gain <= _FLOOR:
            stalls += 1
            radius /= 4
            if stalls >= _STALLS:
                if res.status == 9 or limited_by == \
                        "infeasible zero constraint":
                    # No progress within the iterations allowed per run
                    # is no precision floor.
                    break
                limited_by = None
                message = (f"{message}; converged to the precision floor "
                           f"(no restart improves the worst cost by "
                           f"{_FLOOR:g} relative)")
                break
        else:
            stalls = 0
            if hit:
                radius = min(2 * radius, _RADIUS_MAX)
    if limited_by is not None and not message.startswith(limited_by):
        message = f"{limited_by}: {message}"
    return x, dict(success=limited_by is None, limited_by=limited_by,
                   message=message, nit=nit, nfev=nfev, njev=njev, runs=runs)


def _add_point(plant, grid_params, point, original):
    """Add `point` to the grid; return the grid and how many of its first
    rows are points of the original grid.  Original points much closer to
    the new one than the grid spacing are dropped (nearly equal
    constraints make SLSQP's subproblems degenerate); points added before
    are dropped only when nearly equal to it, so that refinement cannot
    cycle by swapping two neighbouring maxima in and out."""
    span = plant.upper - plant.lower
    scaled = (grid_params - plant.lower) / span
    p = (point - plant.lower) / span
    # The finest spacing of the original grid along any axis (sorting, not
    # pairs: tensor grids have tens of thousands of points).
    spacing = 1.0
    for column in scaled[:original].T:
        gaps = np.diff(np.unique(column))
        gaps = gaps[gaps > 1e-12]
        if gaps.size:
            spacing = min(spacing, float(gaps.min()))
    distance = np.max(np.abs(scaled - p), axis=1)
    limit = np.where(np.arange(len(grid_params)) < original, spacing / 4,
                     spacing * 1e-3)
    keep = distance >= limit
    return (np.vstack([grid_params[keep], point]),
            int(np.count_nonzero(keep[:original])))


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


def _engine(plant, params, engines):
    """The closed-form engine of `params`, kept in the dict `engines`
    (None: not kept) for batches of several samples, so that the fine
    check of every refinement round factors its samples once."""
    if engines is None or params.shape[0] == 1:
        return ResidualEngine(plant, params)
    key = params.tobytes()
    engine = engines.get(key)
    if engine is None:
        engine = engines[key] = ResidualEngine(plant, params)
    return engine


def _weighted_residual(param, plant, weights, x, engines=None):
    """``cost(params)``: the weighted residual energy ``w(p) F(p)`` of the
    design variables `x` at (N, nparams) parameter samples (engines of
    batches kept in the dict `engines`, if given)."""
    def cost(params):
        engine = _engine(plant, params, engines)
        return weights(params) * np.sqrt(np.maximum(
            param.energy_squared(engine, x), 0.0))
    return cost


def _design_report(param, plant, x, grid_params, weights, check_num,
                   maxima=None, engines=None):
    """The reported costs of a design: on the grid (``grid_max_cost``),
    at the nominal point, and the worst case over the whole box
    (``max_cost``, always certified by the fine check of `check_num`
    points per parameter).

    Returns
    -------
    dict
        ``max_cost``, ``grid_max_cost``, ``worst_params`` (dict),
        ``grid``, ``costs`` and ``nominal_cost``.
    """
    cost = _weighted_residual(param, plant, weights, x, engines)
    costs = cost(grid_params)
    if maxima is None:
        maxima = _local_maxima(plant, cost, check_num)
    worst, where = maxima[0]
    nominal = ResidualEngine(plant, None)
    return dict(
        max_cost=float(max(worst, costs.max())),
        grid_max_cost=float(costs.max()),
        worst_params=dict(zip(plant.names, np.atleast_1d(where)
                                  .astype(float).tolist())),
        grid=grid_params, costs=costs,
        nominal_cost=float(np.sqrt(max(param.energy_squared(nominal, x)[0],
                                       0.0))))


def _solve_minimax(param, plant, x, grid_params, weights, *, engine_cls,
                   zero_at_nominal, tol, maxiter, refine, max_refinements,
                   check_num):
    """The minimax solve with worst-case refinement, for any
    :class:`StepParameterization`.

    Solves the epigraph problem on `grid_params` from `x`; then certifies
    the worst case over the whole box (every local maximum of a fine
    check, polished) and, if `refine` and the grid missed worse points by
    more than 1e-5 relative, adds them all and solves again, up to
    `max_refinements` times.

    Returns
    -------
    x : ndarray
        The design variables.
    info : dict
        ``max_cost``, ``grid_max_cost``, ``worst_params``, ``grid``,
        ``costs``, ``nominal_cost``, ``success``, ``limited_by``,
        ``message``, ``nit``, ``nfev``, ``njev``, ``refinements`` and
        ``x`` (fields of the :class:`~control_shapers.DesignResult`).
    """
    nit = nfev = njev = 0
    refinements = 0
    original = len(grid_params)
    engines = {}
    while True:
        x, sol = _solve(param, plant, grid_params, weights, x,
                        engine_cls=engine_cls,
                        zero_at_nominal=zero_at_nominal, tol=tol,
                        maxiter=maxiter)
        nit += sol["nit"]
        nfev += sol["nfev"]
        njev += sol["njev"]
        cost = _weighted_residual(param, plant, weights, x, engines)
        grid_max = float(np.max(cost(grid_params)))
        maxima = _local_maxima(plant, cost, check_num)
        missing = [p for v, p in maxima
                   if v > grid_max * (1 + _REFINE_RTOL) + 1e-300]
        if not refine or not missing or refinements >= max_refinements:
            break
        for point in missing:
            grid_params, original = _add_point(plant, grid_params,
                                               np.atleast_1d(point), original)
        refinements += 1
    report = _design_report(param, plant, x, grid_params, weights,
                            check_num, maxima, engines)
    success, limited_by = sol["success"], sol["limited_by"]
    message = sol["message"]
    if refine and missing:
        success = False
        limited_by = limited_by or "refinement budget"
        message += (f"; refinement budget: after {refinements} grid "
                    "enlargements the worst-case check still finds points "
                    f"worse than the grid by more than {_REFINE_RTOL:g}")
    info = dict(report, success=success, limited_by=limited_by,
                message=message, nit=nit, nfev=nfev, njev=njev,
                refinements=refinements, x=x)
    return x, info
