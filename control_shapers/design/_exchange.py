"""The minimax epigraph solve by exchange (a working set of the box).

``min over x  max over p  w(p) F(p; x)`` is solved by SLSQP
(:func:`control_shapers.design._epigraph._solve`) on a small working set of
parameter points instead of the whole design grid:

* the working set starts as a coarse grid of the box (``2 m + 1`` points
  for m design variables, fewer per axis for several parameters) and the
  peaks of the fine check at the start;
* after each solve the user's grid and the fine check (every local
  maximum, polished) are evaluated; the points that exceed the working
  set's worst by more than 1e-8 relative join it, and the solve restarts
  from the last point; it ends when no point of the grid or of the fine
  check does;
* each solve is in variables re-centred on the current point and scaled
  so that a unit step changes the worst energy by about ten times
  itself: near the optimum the relative curvature of ``F**2`` is large
  (``F`` is small), and SLSQP, whose quasi-Newton matrix starts at the
  identity, otherwise spends tens of iterations and line searches
  learning that scale, differently for every grid (the scale is at
  least a tenth of the last solve's move, in case it was too fine);
* each SLSQP run is capped (``50 + 10 m`` iterations): near the optimum
  a run can stall in failed line searches at the same worst cost, and
  the solve restarts from the run's best point instead.

So the work hardly depends on the size of the user's grid, while the
result is the minimax over the user's grid and the fine check (to 1e-5
relative at worst, the tolerance of the refinement).  Used by the
bang-bang designer.
"""

import numpy as np

from ..plants._box import _local_maxima
from ..residual.engine import ResidualEngine
from ._epigraph import _REFINE_RTOL, _design_report, _solve, _weighted_residual
from .steps import StepParameterization

__all__ = []

# A unit step of the scaled variables changes the worst energy by about
# this many times itself (measured on the floating oscillator, 3 to 11
# switches, and the three-mass chain: 30 does about as well, 3 is slow
# with 9 switches, 100 or no scaling brings back erratic iteration
# counts).
_STEP_GAIN = 10.0
# A point joins the working set when it exceeds the set's worst by more
# than this (relative): tighter than the refinement's tolerance, which
# the result must meet, at hardly any cost (the exchange converges fast).
_JOIN_RTOL = 1e-8
# Iterations of one SLSQP run at most: this many plus 10 per variable
# (and the caller's maxiter); see the module notes.
_RUN_ITERATIONS = 50
# The variable scale of a solve is at least this fraction of the last
# solve's move (max norm): a solve that had to go far, through many
# trust-region restarts of the scaled variables, was scaled too finely
# (11 switches: 3 s instead of 0.9 s).
_MOVE_FRACTION = 0.1


def _recentred(param, centre, step):
    """`param` in the variables ``y = (x - centre) / step``."""
    A, T = param.amp_matrix, param.time_matrix
    G, h = param.ineq
    E, f = param.eq
    bounds = [(None if lo is None else (lo - c) / step,
               None if hi is None else (hi - c) / step)
              for (lo, hi), c in zip(param.bounds, centre)]
    return StepParameterization(A * step, param.amp_offset + A @ centre,
                                T * step, param.time_offset + T @ centre,
                                bounds, (G * step, h - G @ centre),
                                (E * step, f - E @ centre))


def _step_scale(param, plant, points, weights, x):
    """Variable scale (<= 1) at which a unit step changes the worst
    weighted energy of `points` by about `_STEP_GAIN` times itself."""
    J, dJ = param.energy_squared(ResidualEngine(plant, points), x,
                                 gradient=True)
    w2 = weights(points) ** 2
    k = int(np.argmax(w2 * J))
    worst, slope = w2[k] * J[k], w2[k] * float(np.linalg.norm(dJ[k]))
    if not worst > 0 or slope <= _STEP_GAIN * worst:
        return 1.0
    return _STEP_GAIN * worst / slope


def _solve_round(param, plant, working, weights, x, floor, **options):
    """One epigraph solve on the working set, in re-centred variables
    scaled by at least `floor`; returns the new point and the solve's
    report."""
    step = min(1.0, max(floor, _step_scale(param, plant, working, weights,
                                           x)))
    options["maxiter"] = min(options["maxiter"],
                             _RUN_ITERATIONS + 10 * param.nvars)
    y, sol = _solve(_recentred(param, x, step), plant, working, weights,
                    np.zeros(param.nvars), **options)
    return x + step * y, sol


def _tensor_shape(points):
    """Shape of `points` as a tensor grid (last parameter fastest, as
    ``UncertainPlant.grid`` orders it), or None."""
    axes = [np.unique(column) for column in points.T]
    shape = tuple(a.size for a in axes)
    if int(np.prod(shape)) != points.shape[0]:
        return None
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(
        points.shape)
    return shape if np.array_equal(mesh, points) else None


def _tensor_peaks(values, shape):
    """Mask of the points of a tensor grid at least as high as their
    neighbours along every axis."""
    v = values.reshape(shape)
    peak = np.ones(shape, dtype=bool)
    for axis in range(len(shape)):
        w, p = np.moveaxis(v, axis, 0), np.moveaxis(peak, axis, 0)
        p[1:] &= w[1:] >= w[:-1]
        p[:-1] &= w[:-1] >= w[1:]
    return peak.reshape(-1)


def _peaks(plant, points, values, above, cap, shape):
    """Indices of up to `cap` of `points` with values above `above`,
    worst first, one per peak: the discrete local maxima of a tensor grid
    (`shape`), else points at least 2% of the box apart (max norm)."""
    if shape is not None:
        index = np.flatnonzero(_tensor_peaks(values, shape)
                               & (values > above))
        return index[np.argsort(-values[index], kind="stable")][:cap]
    scaled = (points - plant.lower) / (plant.upper - plant.lower)
    left = values > above
    taken = []
    while len(taken) < cap and left.any():
        i = int(np.argmax(np.where(left, values, -np.inf)))
        taken.append(i)
        left &= np.max(np.abs(scaled - scaled[i]), axis=1) > 0.02
    return np.array(taken, dtype=int)


def _merge(plant, working, new):
    """`working` with the rows of `new` that it does not hold already."""
    span = plant.upper - plant.lower
    for point in new:
        if np.min(np.max(np.abs(working - point) / span, axis=1)) > 1e-12:
            working = np.vstack([working, point])
    return working


def _seed(param, plant, x, weights, check_num):
    """The first working set: a coarse grid of the box and the peaks of
    the fine check at `x`."""
    d = plant.nparams
    total = 2 * param.nvars + 1
    per_axis = total if d == 1 else max(2, int(np.ceil(total ** (1.0 / d))))
    fine = plant.grid(check_num)
    values = _weighted_residual(param, plant, weights, x)(fine)
    top = _peaks(plant, fine, values, -np.inf, param.nvars + 1,
                 _tensor_shape(fine))
    return _merge(plant, plant.grid(per_axis), fine[top])


def _exchange_minimax(param, plant, x, grid_params, weights, *,
                      zero_at_nominal, tol, maxiter, max_refinements,
                      check_num):
    """The minimax over `grid_params` and the fine check, by exchange.

    Returns
    -------
    x : ndarray
        The design variables.
    info : dict
        As :func:`control_shapers.design._epigraph._solve_minimax`; ``grid`` is
        the user's grid followed by the working-set points it does not
        hold, ``refinements`` the number of working-set enlargements.
    """
    x = np.asarray(x, dtype=float)
    working = _seed(param, plant, x, weights, check_num)
    shape = _tensor_shape(grid_params)
    # The user's grid is evaluated every round: build its plants once.
    grid_engine = ResidualEngine(plant, grid_params)
    grid_weights = weights(grid_params)
    counts = dict(nit=0, nfev=0, njev=0)
    refinements = 0
    floor = 0.0
    while True:
        x_prev = x
        x, sol = _solve_round(param, plant, working, weights, x, floor,
                              engine_cls=ResidualEngine,
                              zero_at_nominal=zero_at_nominal, tol=tol,
                              maxiter=maxiter)
        for key in counts:
            counts[key] += sol[key]
        floor = _MOVE_FRACTION * float(np.max(np.abs(x - x_prev)))
        cost = _weighted_residual(param, plant, weights, x)
        top = float(np.max(cost(working)))
        above = top * (1 + _JOIN_RTOL) + 1e-300
        maxima = _local_maxima(plant, cost, check_num)
        values = grid_weights * np.sqrt(np.maximum(
            param.energy_squared(grid_engine, x), 0.0))
        new = [(v, np.atleast_1d(p)) for v, p in maxima if v > above]
        new.extend((values[i], grid_params[i]) for i in _peaks(
            plant, grid_params, values, above, 2 * (param.nvars + 1), shape))
        if not new or refinements >= max_refinements:
            break
        working = _merge(plant, working, [p for _, p in new])
        refinements += 1
    span = plant.upper - plant.lower
    extra = [p for p in working if np.min(np.max(
        np.abs(grid_params - p) / span, axis=1)) > 1e-12]
    reported = np.vstack([grid_params] + extra) if extra else grid_params
    report = _design_report(param, plant, x, reported, weights, check_num,
                            maxima)
    success, limited_by = sol["success"], sol["limited_by"]
    message = sol["message"]
    missed = max(maxima[0][0], float(np.max(values)))
    if missed > top * (1 + _REFINE_RTOL) + 1e-300:
        success = False
        limited_by = limited_by or "refinement budget"
        message += (f"; refinement budget: after {refinements} working-set "
                    "enlargements the grid or the worst-case check still "
                    f"finds points worse than the working set by more "
                    f"than {_REFINE_RTOL:g}")
    return x, dict(report, success=success, limited_by=limited_by,
                   message=message, refinements=refinements, x=x, **counts)
