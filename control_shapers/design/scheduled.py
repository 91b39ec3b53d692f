"""Scheduled shapers: one certified shaper per cell of a scheduling variable.

A plant whose modes move with a variable ``s`` that the controller knows
at run time (a rope length, a payload) is an
:class:`~control_shapers.UncertainPlant` with ``s`` as one of its
parameters.  :func:`scheduled_design` splits the range of ``s`` into
cells and designs each cell's shaper with
:func:`~control_shapers.tolerance_design` over the cell, widened by the
measurement error of ``s``, times the box of the other uncertain
parameters; each cell is certified by that design's fine check of its
box.  More cells make narrower boxes and shorter shapers.
"""

import numpy as np

from .. import _validate, config
from .._threads import single_blas_thread
from ..plants.uncertain import UncertainPlant
from ..shapers.scheduled import ScheduledShaper
from .result import DesignResult, _status, _worst_by_mode
from .tolerance import mode_samples, tolerance_design

__all__ = ["scheduled_design"]

# Default number of cells when neither num_cells nor max_delay is given.
_NUM_CELLS = 4
# Largest number of cells (num_cells, max_cells).
_MAX_CELLS = 32
# Points of s at which the nominal slowest mode places the edges.
_EDGE_GRID = 201


def _check_args(plant, schedule, num_cells, max_delay, s_error):
    """The validated arguments (num_cells None when max_delay is given)."""
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be an UncertainPlant with the "
                        "scheduling variable as one of its parameters, got "
                        f"{type(plant).__name__}")
    if not isinstance(schedule, str):
        raise TypeError("schedule must be the name of a parameter of the "
                        f"plant, got {type(schedule).__name__}")
    if schedule not in plant.names:
        raise ValueError(f"schedule must be one of the plant's parameters "
                         f"{list(plant.names)}, got {schedule!r}")
    if num_cells is not None and max_delay is not None:
        raise ValueError("give num_cells or max_delay, not both")
    if num_cells is not None:
        num_cells = _validate.count(num_cells, "num_cells", minimum=1)
        if num_cells > _MAX_CELLS:
            raise ValueError(f"num_cells must be <= {_MAX_CELLS}, got "
                             f"{num_cells}")
    if max_delay is not None:
        max_delay = _validate.positive(max_delay, "max_delay")
    elif num_cells is None:
        num_cells = _NUM_CELLS
    s_error = _validate.nonnegative(s_error, "s_error")
    return num_cells, max_delay, s_error


def _edges(plant, index, num_cells):
    """Cell edges at equal steps of the logarithm of the slowest mode's
    undamped natural frequency (other parameters nominal) when it is
    monotone in s, else at equal steps of s."""
    lo, hi = float(plant.lower[index]), float(plant.upper[index])
    s = np.linspace(lo, hi, _EDGE_GRID)
    params = np.tile(plant.nominal, (s.size, 1))
    params[:, index] = s
    wn, _ = mode_samples(plant, params)
    level = np.log(wn[:, 0])
    step = np.diff(level)
    if np.all(step > 0) or np.all(step < 0):
        sign = 1.0 if step[0] > 0 else -1.0
        targets = np.linspace(level[0], level[-1], num_cells + 1)
        edges = np.interp(sign * targets, sign * level, s)
    else:
        edges = np.linspace(lo, hi, num_cells + 1)
    edges[0], edges[-1] = lo, hi
    return edges


def _design_cells(plant, schedule, edges, s_error, design):
    """Per cell: the design over its range of s (widened by `s_error`,
    inside the plant's bounds) and that range."""
    index = plant.names.index(schedule)
    lo, hi = float(plant.lower[index]), float(plant.upper[index])
    results, ranges = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        cell = (max(lo, float(a) - s_error), min(hi, float(b) + s_error))
        bounds = {k: (float(plant.lower[j]), float(plant.upper[j]))
                  for j, k in enumerate(plant.names)}
        bounds[schedule] = cell
        nominal = dict(zip(plant.names, plant.nominal.tolist()))
        nominal[schedule] = 0.5 * (cell[0] + cell[1])
        results.append(design(plant.with_bounds(bounds, nominal)))
        ranges.append(cell)
    return results, np.asarray(ranges, dtype=float)


def _summary(cells):
    """max_cost, worst_params and the per-mode fields (worst_vibration,
    worst_modes, worst_vibration_params, limiting_mode) over cells."""
    worst = int(np.argmax([c.max_cost for c in cells]))
    vib = [np.asarray(c.worst_vibration, dtype=float) for c in cells]
    if len({v.shape for v in vib}) == 1 and vib[0].size:
        stack = np.stack(vib)
        k = np.argmax(stack, axis=0)
        modes = np.stack([np.asarray(cells[i].worst_modes)[j]
                          for j, i in enumerate(k)])
        per_mode = stack.max(axis=0)
    else:
        per_mode = vib[worst]
        modes = np.asarray(cells[worst].worst_modes)
        k = [worst] * per_mode.size
    fields = _worst_by_mode(per_mode, modes, [()] * per_mode.size, ())
    # Where each mode's worst is: the cell's own point for that mode when
    # its design reports one, else the cell's worst point.
    points = []
    for j, i in enumerate(k):
        per = cells[i].get("worst_vibration_params")
        points.append(dict(per[j]) if per is not None and len(per) > j
                      else dict(cells[i].worst_params))
    fields["worst_vibration_params"] = points
    return float(cells[worst].max_cost), dict(cells[worst].worst_params), \
        fields


@single_blas_thread
def scheduled_design(plant, schedule, *, vtol=None, num_cells=None,
                     max_delay=None, max_cells=16, s_error=0.0,
                     cell_design=None, name=None):
    r"""Scheduled shaper: a certified shaper per cell of a scheduling
    variable.

    The range of the scheduling parameter `schedule` of `plant` (its
    bounds) is split into cells; each cell gets the shortest positive
    filter with ``V <= vtol`` on every selected mode over the cell,
    widened on both sides by the measurement error `s_error` (and
    clipped to the bounds), times the box of the other uncertain
    parameters (:func:`~control_shapers.tolerance_design`, certified on
    its fine check).  Narrower cells give shorter shapers: give
    `num_cells`, or `max_delay` to use the fewest cells of 1, 2, 4, ...,
    `max_cells` whose shapers are all at most that long.

    Parameters
    ----------
    plant : UncertainPlant
        The plant; one of its parameters is the scheduling variable,
        known at run time, the others are uncertain.
    schedule : str
        Name of the scheduling parameter of `plant`.
    vtol : float, optional
        Tolerable residual vibration ratio in [0.001, 1); default
        ``shapers.vtol`` (0.05).
    num_cells : int, optional
        Number of cells (1 to 32); default 4 unless `max_delay` is given.
    max_delay : float, optional
        Longest shaper duration allowed, in seconds (> 0).
    max_cells : int, optional
        Most cells the `max_delay` search tries (1 to 32, default 16).
    s_error : float, optional
        Largest error of the measured scheduling variable, in its units
        (>= 0, default 0): the cell of a measured ``s`` is certified for
        every true value within `s_error` of it.
    cell_design : callable, optional
        ``cell_design(cell_plant, vtol)`` returns the
        :class:`DesignResult` of one cell (its ``shaper``, ``success``,
        ``max_cost``, ``worst_*`` fields); default
        ``tolerance_design(cell_plant, vtol=vtol)``.
    name : str, optional
        Name of the scheduled shaper (default ``'scheduled SI'``).

    Returns
    -------
    DesignResult
        The common fields, with ``shaper`` the :class:`ScheduledShaper`,
        ``max_cost`` the worst certified V over every cell,
        ``worst_params`` where it is reached, ``worst_vibration``,
        ``worst_modes`` and ``worst_vibration_params`` the worst V of
        each selected mode over the cells and where, ``limiting_mode``
        the position of the mode with the largest, ``bounds`` with
        ``vtol``, ``positive`` (True), ``num_cells``, ``max_delay``,
        ``s_error`` and ``schedule``; also
        ``cells`` (the DesignResult of each cell), ``cell_ranges``
        ((ncells, 2): the true values of s each cell is certified for)
        and ``durations`` (each cell's shaper duration, s).  ``success``
        is True only if every cell is certified and, with `max_delay`,
        every shaper is at most that long; the message says which cell
        or bound limited the design.

    Raises
    ------
    TypeError
        If `plant` is not an UncertainPlant or `schedule` not a string.
    ValueError
        If `schedule` is not a parameter of `plant`, both `num_cells` and
        `max_delay` are given, or an argument is out of range.

    Examples
    --------
    A pendulum of length L in [0.8, 1.6] m (undamped natural frequency
    :math:`\sqrt{g / L}`), driven through its pivot acceleration:

    >>> import control as ct
    >>> import control_shapers as cs
    >>> def pendulum(L):
    ...     return ct.tf([-1 / L], [1, 0.0, 9.81 / L])
    >>> plant = cs.UncertainPlant(pendulum, {'L': (0.8, 1.6)})
    >>> result = cs.scheduled_design(plant, 'L', vtol=0.05, num_cells=2)
    >>> result.success, result.shaper.num_cells
    (True, 2)
    >>> result.shaper.edges.round(3).tolist()     # equal ratios of wn
    [0.8, 1.131, 1.6]
    >>> bool(result.max_cost <= 0.05 * (1 + 1e-6))
    True
    """
    num_cells, max_delay, s_error = _check_args(plant, schedule, num_cells,
                                                max_delay, s_error)
    max_cells = _validate.count(max_cells, "max_cells", minimum=1)
    if max_cells > _MAX_CELLS:
        raise ValueError(f"max_cells must be <= {_MAX_CELLS}, got "
                         f"{max_cells}")
    vtol = _validate.tolerance(config._get("vtol", vtol), "vtol",
                               design=True)
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    if cell_design is None:
        def cell_design(cell_plant, vtol):
            return tolerance_design(cell_plant, vtol=vtol)
    elif not callable(cell_design):
        raise TypeError("cell_design must be callable: cell_design(plant, "
                        "vtol) -> DesignResult")
    index = plant.names.index(schedule)
    counts = [num_cells] if max_delay is None else sorted(
        {min(2 ** k, max_cells) for k in range(int(np.log2(max_cells)) + 2)})
    for n in counts:
        edges = _edges(plant, index, n)
        cells, ranges = _design_cells(plant, schedule, edges, s_error,
                                      lambda p: cell_design(p, vtol))
        durations = np.array([float(c.shaper.duration) for c in cells])
        if max_delay is None or durations.max() <= max_delay:
            break
    return _result(plant, schedule, edges, cells, ranges, durations, dict(
        vtol=vtol, positive=True, num_cells=len(cells), max_delay=max_delay,
        s_error=s_error, schedule=schedule),
        "scheduled SI" if name is None else name)


def _result(plant, schedule, edges, cells, ranges, durations, bounds, name):
    """The DesignResult of a scheduled design."""
    vtol, max_delay = bounds["vtol"], bounds["max_delay"]
    failed = [m for m, c in enumerate(cells) if not c.success]
    too_long = max_delay is not None and durations.max() > max_delay
    limits = []
    if failed:
        m = failed[0]
        limits.append(f"cell {m} ({schedule} in [{ranges[m, 0]:.6g}, "
                      f"{ranges[m, 1]:.6g}]) is not certified: "
                      f"{cells[m].message}")
    if too_long:
        limits.append(
            f"with {len(cells)} cells (the most tried) the longest shaper "
            f"is {durations.max():.6g} s > max_delay={max_delay:g} s; the "
            f"measurement error of {schedule} or the other parameters' box "
            "limits it")
    if limits:
        message = "; ".join(limits)
    else:
        message = (f"V <= vtol={vtol:g} over every cell of {schedule} in "
                   f"[{edges[0]:.6g}, {edges[-1]:.6g}] ({len(cells)} cells,"
                   f" longest shaper {durations.max():.6g} s)")
    success = not failed and not too_long
    max_cost, worst_params, by_mode = _summary(cells)

    def total(key):
        values = [c.get(key) for c in cells]
        return None if any(v is None for v in values) else int(sum(values))

    return DesignResult(
        shaper=ScheduledShaper(edges, [c.shaper for c in cells], name=name),
        profile=None, success=success, status=_status(success),
        message=message, nit=total("nit"), nfev=total("nfev"),
        max_cost=max_cost, worst_params=worst_params,
        **by_mode, bounds=bounds,
        cells=list(cells), cell_ranges=ranges, durations=durations)
