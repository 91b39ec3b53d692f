"""The uncertain box: design grids, the defaults of a design, and the
certification of a worst case (fine check with every local maximum
polished).  Shared by the minimax, bang-bang and tolerance designers;
it imports no designer, so that every designer can import it."""

import numbers
from typing import NamedTuple

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from .. import _validate, config

__all__ = []


class _Defaults(NamedTuple):
    """The ``shapers.*`` defaults of one design, read once at its start
    (python-control's model: a ``ct.set_defaults`` in another thread does
    not change a running design)."""

    grid: int
    check_grid: int
    duration_factor: float


def _read_defaults():
    """Read and check the defaults a design uses."""
    grid = config._get("grid")
    if not (isinstance(grid, numbers.Integral) and not isinstance(grid, bool)):
        raise TypeError(f"shapers.grid must be an integer, got "
                        f"{type(grid).__name__}")
    grid = _validate.count(grid, "shapers.grid", minimum=1)
    check_grid = _validate.count(config._get("check_grid"),
                                 "shapers.check_grid", minimum=3)
    factor = _validate.real_scalar(config._get("duration_factor"),
                                   "shapers.duration_factor")
    if factor < 1:
        raise ValueError(f"shapers.duration_factor must be >= 1 (a bound on "
                         f"the duration relative to the initial guess), got "
                         f"{factor}")
    return _Defaults(grid, check_grid, factor)


def _check_num(plant, total):
    """Points per parameter of the fine check: `total` for one parameter,
    about as many in total for several, at least 11 per axis while that
    stays within 64x the total (up to four parameters; memory)."""
    d = plant.nparams
    if d == 1:
        return total
    return max(int(round(total ** (1.0 / d))),
               min(11, int((64 * total) ** (1.0 / d) + 1e-9)), 2)


def _parameter_grid(plant, grid, default=None):
    """The (N, nparams) design points that a `grid` argument means.

    None, an integer, or one integer per parameter: a uniform (tensor)
    grid with that many points per parameter (None: `default`, or
    ``shapers.grid``).  Anything else: explicit points ((N, nparams)
    array, a dict of arrays, or an (N,) array for one parameter), which
    must lie in the box.
    """
    if grid is None:
        grid = config._get("grid") if default is None else default
        # The default shrinks with the number of parameters (about 1e5
        # points at most, see UncertainPlant.grid).
        grid = plant._default_counts(grid)
    if isinstance(grid, (bool, np.bool_)):
        raise TypeError(f"grid must be an integer count or parameter points, "
                        f"got {grid!r}")
    counts = isinstance(grid, numbers.Integral) or (
        np.ndim(grid) == 1 and len(grid) == plant.nparams
        and all(isinstance(g, numbers.Integral) for g in grid))
    if counts:
        for g in np.atleast_1d(grid):
            _validate.count(int(g), "grid", minimum=1)
        return plant.grid(grid)
    if isinstance(grid, numbers.Real):
        raise TypeError(f"grid must be an integer count or parameter "
                        f"points, got {grid!r}")
    if not isinstance(grid, dict) and np.size(grid) == 0:
        # Before as_params, whose error would name params.
        raise ValueError("grid must hold at least one parameter point")
    points = plant.as_params(grid)
    if points.shape[0] == 0:
        raise ValueError("grid must hold at least one parameter point")
    outside = np.any((points < plant.lower) | (points > plant.upper), axis=1)
    if np.any(outside):
        raise ValueError(
            f"grid points must lie inside the bounds; "
            f"{np.count_nonzero(outside)} do not, e.g. "
            f"{dict(zip(plant.names, points[outside][0].tolist()))}")
    return points


def _values(cost, params):
    """``cost(params)`` as N finite floats, else a ValueError naming it."""
    # Named "the value of cost" (a string return is read by numpy as text).
    values = _validate.real_array(cost(params), "the value of cost").reshape(-1)
    if values.size != params.shape[0]:
        raise ValueError(f"cost must return one value per parameter sample "
                         f"({params.shape[0]}), got {values.size}")
    if not np.all(np.isfinite(values)):
        bad = params[~np.isfinite(values)][0]
        raise ValueError(f"cost returned a non-finite value at "
                         f"{bad.tolist()} (it must be finite over the box)")
    return values


def _local_maxima(plant, cost, num):
    """Every local maximum of `cost` on a fine grid of the box (`num`
    points per parameter), polished: Brent's method on each interior
    maximum of one parameter; L-BFGS-B from the 5 worst points of
    several.  Returns a list of (value, params) with the global maximum
    first."""
    fine = plant.grid(num)
    values = _values(cost, fine)
    found = [(float(values[i]), fine[i]) for i in range(values.size)
             if i == int(np.argmax(values))]
    if plant.nparams == 1:
        p = fine[:, 0]
        interior = np.flatnonzero((values[1:-1] >= values[:-2])
                                  & (values[1:-1] >= values[2:])) + 1
        for end, inner in ((0, 1), (-1, -2)):
            if values[end] >= values[inner]:
                found.append((float(values[end]), fine[end]))
        for i in interior:
            res = minimize_scalar(
                lambda q: -float(_values(cost, np.array([[q]]))[0]),
                bounds=(p[i - 1], p[i + 1]), method="bounded",
                options={"xatol": 1e-12 * max(1.0, abs(p[i]))})
            if -res.fun > values[i]:
                found.append((float(-res.fun), np.array([res.x])))
            else:
                found.append((float(values[i]), fine[i]))
    else:
        span = plant.upper - plant.lower
        for i in np.argsort(values)[::-1][:5]:
            res = minimize(
                lambda q: -float(_values(cost, q[np.newaxis] * span
                                         + plant.lower)[0]),
                (fine[i] - plant.lower) / span, method="L-BFGS-B",
                bounds=[(0.0, 1.0)] * plant.nparams)
            if -res.fun > values[i]:
                found.append((float(-res.fun), res.x * span + plant.lower))
            else:
                found.append((float(values[i]), fine[i]))
    found.sort(key=lambda item: -item[0])
    return found


def _worst_case(plant, cost, num):
    """The largest of :func:`_local_maxima`: (value, params)."""
    value, where = _local_maxima(plant, cost, num)[0]
    return value, np.atleast_1d(np.asarray(where, dtype=float))
