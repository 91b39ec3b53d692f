"""The shortest filter within a residual-vibration tolerance.

The dual of the minimax design: instead of the smallest worst residual
for a given number of impulses and duration, find the *shortest* positive
time-delay filter (amplitudes >= 0, summing to 1) whose residual
vibration ratio ``V`` stays at or below a tolerance ``vtol`` for every
selected mode of a plant, over the whole uncertain box.  It is the
specified-insensitivity (SI) shaper generalised to several modes whose
undamped natural frequencies and damping ratios come from the poles of
each plant sample.

Two levels:

* :func:`shortest_filter` takes sample points ``(wn, zeta)`` of each mode
  and returns the shortest filter with ``V <= vtol`` at every point;
* :func:`tolerance_design` takes an
  :class:`~control_shapers.UncertainPlant` (or a fixed plant), reads the
  modes from the poles of every sample of a grid of the box, designs with
  :func:`shortest_filter` and certifies the worst case on a fine check of
  the box (every local maximum polished, as
  :func:`~control_shapers.worst_case` does), adding the worst points and
  solving again until the tolerance holds over the box.

``V`` is the closed-form residual vibration ratio of
:meth:`Shaper.residual_vibration` (one shared phasor, with its analytic
derivatives with respect to the amplitudes and times).
"""


import numpy as np

from .. import _validate, config
from .._threads import single_blas_thread
from ..exceptions import ConvergenceWarning, ShaperWarning, _warn
from ..families._shortest_lp import _RTOL, shortest
from ..plants import modes as _modal
from ..plants._adapt import as_state_matrices
from ..plants._box import _parameter_grid
from ..plants.uncertain import UncertainPlant
from ..shapers.shaper import Shaper
from ._box_modes import BoxModes, _tracked_modes, _walk_points
from ._shortest import _points_check, _vibration
from .result import DesignResult, _status, _worst_by_mode

__all__ = ["shortest_filter", "tolerance_design", "mode_samples"]

# Most constraint points per mode in one SLSQP solve (the check still
# looks at every point).
_DESIGN_MAX = 400
# Default design samples of a box of several parameters.
_SEVERAL_SAMPLES = 2000
# A pole this close to the origin (relative to the largest) is a rigid
# body: no filter brings such a plant to rest by itself.
_RIGID_RTOL = 1e-9


# -- points ------------------------------------------------------------------

def _mode_points(wn_points, zeta_points):
    """Per-mode (wn, zeta) float arrays from the user's points."""
    def as_modes(values, name):
        if isinstance(values, (list, tuple)) and values and all(
                np.ndim(v) >= 1 for v in values):
            return [np.asarray(_validate.real_array(v, name),
                               dtype=float).reshape(-1) for v in values]
        arr = _validate.real_array(values, name)
        if arr.ndim == 0:
            return [arr.reshape(1)]
        if arr.ndim == 1:
            return [arr]
        if arr.ndim == 2:
            return list(arr)
        raise ValueError(f"{name} must be one array per mode (1-D for one "
                         f"mode, 2-D (modes, samples)), got shape "
                         f"{arr.shape}")

    wn = as_modes(wn_points, "wn_points")
    zeta = as_modes(zeta_points, "zeta_points")
    if len(wn) > 1 and len(zeta) == 1 and zeta[0].size in (1, len(wn)):
        # One damping ratio for every mode, or one per mode.
        zeta = list(np.broadcast_to(zeta[0], (len(wn),))[:, np.newaxis])
    if len(zeta) != len(wn):
        raise ValueError(f"zeta_points must give one array per mode of "
                         f"wn_points ({len(wn)}), got {len(zeta)}")
    out = []
    for j, (w, z) in enumerate(zip(wn, zeta)):
        if w.size == 0:
            raise ValueError(f"wn_points[{j}] is empty")
        try:
            w, z = np.broadcast_arrays(w, z)
        except ValueError:
            raise ValueError(
                f"zeta_points[{j}] must have one value or as many as "
                f"wn_points[{j}] ({w.size}), got {z.size}") from None
        w = _validate.frequency_array(w, f"wn_points[{j}]")
        z = _validate.damping_array(z, f"zeta_points[{j}]")
        out.append((w.copy(), z.copy()))
    return out


def _subsample(w, z, num):
    """At most `num` of the points, spread over the sorted frequencies."""
    if w.size <= num:
        return w, z
    order = np.argsort(w, kind="stable")
    keep = order[np.unique(np.linspace(0, w.size - 1, num).round()
                           .astype(int))]
    return w[keep], z[keep]


def _read_defaults(vtol):
    """The tolerance, read once from ``shapers.vtol`` if not given."""
    return _validate.tolerance(config._get("vtol", vtol), "vtol",
                              design=True)


def _counts(num_impulses, max_impulses):
    """Validated `num_impulses` (or None) and the cap on the impulses
    (`max_impulses`, default ``shapers.max_impulses``)."""
    if num_impulses is not None:
        num_impulses = _validate.count(num_impulses, "num_impulses",
                                       minimum=2)
    if max_impulses is None:
        cap = _validate.count(config._get("max_impulses"),
                              "shapers.max_impulses", minimum=2)
    else:
        cap = _validate.count(max_impulses, "max_impulses", minimum=2)
    return num_impulses, cap


def _design_points(design_pts, vtol, num_impulses, cap, check):
    """The shortest filter on the design points, certified by `check`
    (the LP solver of :mod:`control_shapers.families._shortest_lp`)."""
    return shortest(design_pts[0], design_pts[1], vtol, check,
                    num_impulses=num_impulses, max_impulses=cap)


@single_blas_thread
def shortest_filter(wn_points, zeta_points=0.0, *, vtol=None,
                    num_impulses=None, max_impulses=None, name=None):
    r"""Shortest positive filter with ``V <= vtol`` at given mode points.

    Finds the amplitudes (>= 0, summing to 1) and times of a time-delay
    filter that minimise its duration subject to the residual vibration
    ratio ``V(wn, zeta) <= vtol`` at every point ``(wn, zeta)`` of every
    mode.  With the points of one mode over a band it is the SI shaper;
    with the points of several modes it is the multi-mode SI shaper.

    Parameters
    ----------
    wn_points : array_like or sequence of array_like
        Undamped natural frequencies (rad/s, > 0) of the sample points:
        a 1-D array for one mode, a 2-D array (modes, samples), or a
        sequence of 1-D arrays (one per mode, any lengths).
    zeta_points : float or array_like or sequence of array_like
        Damping ratios in [0, 1) of the same points (one value per mode
        is broadcast).  Default 0.
    vtol : float, optional
        Tolerable residual vibration ratio, in [0.001, 1); default
        ``shapers.vtol`` (0.05).
    num_impulses : int, optional
        Use exactly this many impulses (>= 2) instead of choosing.
    max_impulses : int, optional
        Largest number of impulses tried (default
        ``shapers.max_impulses`` = 16).
    name : str, optional
        Name of the shaper (default ``'shortest filter'``).

    Returns
    -------
    DesignResult
        The common fields, with ``shaper`` the filter, ``max_cost`` the
        largest V over the points, ``worst_vibration`` the largest V of
        each mode and ``worst_modes`` the point where it is reached,
        ``limiting_mode`` the position of the mode with the largest,
        ``worst_params`` empty (and ``worst_vibration_params`` a list of
        empty dicts), and ``bounds`` with ``vtol``,
        ``positive`` (True), ``num_impulses`` (None when chosen) and
        ``max_impulses``; ``success`` is True if ``max_cost <= vtol (1 +
        1e-6)``.  Also ``modes`` (the mode indices) and ``refinements``
        (rounds that added points).

    Warns
    -----
    ConvergenceWarning
        If no design meets the tolerance at every point (the least
        violating one is returned, ``success`` False).

    Notes
    -----
    For a duration ``T`` and impulses on a time grid of ``[0, T]``,
    positive amplitudes with ``V <= vtol`` at the points (up to 400 per
    mode) are a linear program: each :math:`|P| \le v_\mathrm{tol}` is the
    intersection
    of half-planes of the residual phasor ``P``, added as cutting planes
    where the LP's solution violates them (HiGHS).  The duration is
    searched from the ZV length of the slowest mode (bracketing, then
    regula falsi), the impulses the shortest feasible LP uses are
    polished by SLSQP (their times and amplitudes free, closed-form
    derivatives of the phasor), and the points the result violates are
    added until every point holds to ``vtol (1 + 1e-6)``.  The LP is
    global on its time grid, so the result is the shortest filter of
    that grid up to the polish.  The search is bounded by
    ``max_impulses - 1`` times the ZV length of the slowest mode; "no
    filter exists" is reported only when the LP is infeasible there.

    Examples
    --------
    One mode (damping ratio 0.05) over a band of +-20 % (the SI shaper):

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> result = cs.shortest_filter(np.linspace(0.8, 1.2, 41), 0.05,
    ...                             vtol=0.05)
    >>> f = result.shaper
    >>> result.success, len(f)
    (True, 3)
    >>> bool(f.residual_vibration(np.linspace(0.8, 1.2, 41), 0.05).max()
    ...      <= 0.05 * (1 + 1e-6))
    True
    """
    vtol = _read_defaults(vtol)
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    num_impulses, cap = _counts(num_impulses, max_impulses)
    modes_pts = _mode_points(wn_points, zeta_points)
    design_pts = tuple(np.concatenate(a) for a in zip(
        *[_subsample(w, z, _DESIGN_MAX) for w, z in modes_pts]))
    check = _points_check(modes_pts, vtol)
    best = _design_points(design_pts, vtol, num_impulses, cap, check)
    amps, times = best["amps"], best["times"]
    per_mode, at = [], []
    for w, z in modes_pts:
        v = _vibration(amps, times, w, z)
        k = int(np.argmax(v))
        per_mode.append(float(v[k]))
        at.append((float(w[k]), float(z[k])))
    bounds = dict(vtol=vtol, positive=True, num_impulses=num_impulses,
                  max_impulses=cap)
    return _result(amps, times, per_mode, at, {},
                   tuple(range(len(modes_pts))), best,
                   "shortest filter" if name is None else name,
                   "at every given point", bounds)


def _result(amps, times, per_mode, at, worst_params, modes, best, name,
            where, bounds, located=None):
    """The DesignResult of a tolerance design: the filter, its worst V
    per mode (`per_mode`) and where (`at`, (wn, zeta) per mode; `located`,
    the parameter names and the (m, nparams) point of each, None without
    parameters); `best` is the solver's report (rounds, LP solves,
    infeasibility)."""
    vtol = bounds["vtol"]
    per_mode = np.asarray(per_mode, dtype=float)
    success = float(per_mode.max()) <= vtol * (1 + _RTOL)
    if success:
        message = (f"V <= vtol={vtol:g} on every selected mode {where} "
                   f"({len(amps)} impulses)")
    elif best["infeasible"]:
        message = (f"no filter exists with V <= vtol={vtol:g} {where} "
                   f"within {best['T_max']:.4g} s (the LP on its time "
                   f"grid is infeasible there; max V = "
                   f"{per_mode.max():.4g}); returning the least violating "
                   "design")
    else:
        message = (f"not certified: max V = {per_mode.max():.4g} > "
                   f"vtol={vtol:g} {where} on the check; returning the "
                   "least violating design")
    if not success:
        _warn(message, ConvergenceWarning)
    return DesignResult(
        shaper=Shaper(amps, times, name=name), profile=None,
        success=success, status=_status(success), message=message,
        nit=int(best["nlp"]), nfev=int(best["nlp"]),
        max_cost=float(per_mode.max()), worst_params=dict(worst_params),
        **_worst_by_mode(per_mode, at, [()] * per_mode.size if located is
                         None else located[1], () if located is None
                         else located[0]),
        bounds=bounds, modes=tuple(int(m) for m in modes),
        refinements=int(best["rounds"]))


# -- modes of a plant -------------------------------------------------------

def _refuse_rigid(A, where):
    """Refuse a pole at the origin in any of the state matrices `A`: no
    filter brings such a plant to rest by itself (the shortest-filter
    designs promise a plant at rest)."""
    mag = np.abs(np.linalg.eigvals(A))
    scale = np.maximum(mag.max(axis=-1, keepdims=True), 1e-300)
    if np.any(mag <= _RIGID_RTOL * scale):
        raise ValueError(
            f"the plant has a pole at the origin (a rigid-body mode) at "
            f"{where}: no filter brings it to rest by itself; shape the "
            "reference of a closed loop, or use bangbang_design for an "
            "open-loop move")


def _default_modes(plant, modes):
    """The selected mode indices: `modes`, or the modes that ring at the
    nominal parameters (the rule of :func:`~control_shapers.ringing_modes`
    with the plant's own mode selection)."""
    wn, zeta = mode_samples(plant)
    selection = plant.mode_selection if isinstance(plant, UncertainPlant) \
        else {}
    if modes is not None:
        selection = {"modes": modes}
    return tuple(int(j) for j in _modal._plant_ringing_index(
        plant, wn[0], zeta[0], **selection))


@single_blas_thread
def mode_samples(plant, params=None, modes=None):
    """Undamped natural frequencies and damping ratios of a plant's modes
    at parameter samples, each mode followed across the samples.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The plant (continuous time, one input).
    params : array_like, optional
        (N, nparams) samples of an uncertain plant, inside its bounds
        (default its nominal parameters); ignored for a fixed plant.
    modes : int or sequence of int, optional
        Indices of the oscillatory modes in order of increasing undamped
        natural frequency at the nominal parameters; default every one.

    Returns
    -------
    wn, zeta : ndarray (N, nmodes)
        Undamped natural frequencies (rad/s) and damping ratios.  Column
        j is the same mode at every sample: the nominal plant's j-th
        mode, followed across the box by the continuity of its
        eigenvector (for one parameter along a grid of the box through
        the samples), so that a mode keeps its column where its
        frequency crosses another's.

    Raises
    ------
    ValueError
        For an unstable pole, no or a changing number of underdamped
        modes, or a bad mode index (a pole at the origin is no mode: it
        is left out).

    Examples
    --------
    >>> import control as ct
    >>> import control_shapers as cs
    >>> wn, zeta = cs.mode_samples(ct.tf([4], [1, 0.4, 4]))
    >>> float(wn[0, 0]), round(float(zeta[0, 0]), 12)
    (2.0, 0.1)
    """
    if isinstance(plant, UncertainPlant) and params is not None:
        params = _box_params(plant, params)
        points, skip = _walk_points(plant, params)
        A = as_state_matrices(plant, points)
        _modal._mode_table(A, "some parameter values")
        wn, zeta = _tracked_modes(A, points, plant.lower,
                                  plant.upper - plant.lower)
        nominal = (wn[0], zeta[0])
        wn, zeta = wn[skip:], zeta[skip:]
    else:
        where = ("some parameter values" if isinstance(plant, UncertainPlant)
                 else "the plant")
        wn, zeta = _modal._mode_table(as_state_matrices(plant), where)
        nominal = (wn[0], zeta[0])
    if modes is not None:
        modes = _modal._ringing_index(*nominal, modes=modes)
    return (wn, zeta) if modes is None else (wn[:, modes], zeta[:, modes])


def _design_grid(plant, grid):
    """The `grid` argument, or for several parameters by default at most
    about ``_SEVERAL_SAMPLES`` design samples (the check between them
    interpolates the modes and builds its worst points exactly)."""
    if grid is not None or plant.nparams == 1:
        return grid
    per_axis = int(_SEVERAL_SAMPLES ** (1.0 / plant.nparams) + 1e-9)
    default = plant._default_counts(config._get("grid"))
    if not isinstance(default, list):
        return None                # a bad shapers.grid: refused as such
    return [int(min(max(per_axis, 5), c)) for c in default]


def _box_params(plant, params):
    """Samples of an uncertain plant, refused outside its box."""
    params = plant.as_params(params)
    if params.shape[0] == 0:
        raise ValueError("params must hold at least one sample")
    # The modes of the box only: outside it the builder may not give a
    # valid plant (and its error would not name params).
    span = plant.upper - plant.lower
    outside = np.any((params < plant.lower - 1e-12 * span)
                     | (params > plant.upper + 1e-12 * span), axis=1)
    if np.any(outside):
        box = dict(zip(plant.names, zip(plant.lower.tolist(),
                                        plant.upper.tolist())))
        raise ValueError(f"params must lie inside the bounds {box}, got "
                         f"{params[outside][0].tolist()}")
    return params


# -- the design over an uncertain box ---------------------------------------

@single_blas_thread
def tolerance_design(plant, *, vtol=None, modes=None, grid=None,
                     num_impulses=None, max_impulses=None, name=None):
    """Shortest positive filter with ``V <= vtol`` on every selected mode
    over the whole uncertain box.

    Each sample of a grid of the box is built once, its modes' undamped
    natural frequencies and damping ratios are read from the eigenvalues
    of its state matrix, and each mode is followed across the box by the
    continuity of its eigenvector (so a mode keeps its identity where its
    frequency crosses another's; mode indices are those of the nominal
    plant).  The shortest filter (amplitudes >= 0, summing to 1) whose
    residual vibration ratio ``V`` stays at or below `vtol` at every
    sample of every selected mode is then found as
    :func:`shortest_filter` finds it, and certified over the box: for one
    parameter, the modes are interpolated between the samples on a grid
    sized to the filter's duration (16 points per period of ``V``), and
    every local maximum near the tolerance is polished, built and
    evaluated exactly; for several parameters on a tensor grid (the
    default), the modes are interpolated (multilinearly) between the
    samples on a grid of the box sized to the filter's duration and each
    parameter's spread of frequencies (16 points per period of ``V``, 11
    to 201 per parameter, at most 2e5 points), and its worst points and
    their L-BFGS-B polish on the interpolant are built and evaluated
    exactly; for other point sets, on the fine check of the box
    (``shapers.check_grid`` points, the worst polished by L-BFGS-B).
    The worst points are added and the problem solved again until ``V <=
    vtol (1 + 1e-6)`` holds.  What is certified is ``V`` computed
    exactly (from each sample's own eigenvalues) at every design sample
    and at every point the check built; between them the check relies on
    the interpolated modes, which is why it builds every worst point it
    finds.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The plant (continuous time, one input, stable, no pole at the
        origin).  A fixed plant gives the shortest filter with
        ``V <= vtol`` at its exact modes only (with a
        :class:`~control_shapers.ShaperWarning`: it is not robust to a
        change of the plant).
    vtol : float, optional
        Tolerable residual vibration ratio, in [0.001, 1); default
        ``shapers.vtol`` (0.05).
    modes : int or sequence of int, optional
        Indices of the oscillatory modes (in order of increasing undamped
        natural frequency at the nominal parameters; each is followed
        across the box) that must meet the tolerance;
        default the modes that ring at the nominal parameters (damping
        ratio <= ``shapers.ring_zeta`` = 0.3, or every oscillatory mode
        if none is that lightly damped: the rule of
        :func:`~control_shapers.ringing_modes`, with an UncertainPlant's
        ``mode_selection``).
    grid : int, sequence of int or array_like, optional
        Parameter points of the constraints (points per parameter,
        default ``shapers.grid`` = 41, for several parameters at most
        about 2000 samples in all (12 per parameter for three), or an
        (N, nparams) array); the fine check adds the points they miss.
    num_impulses : int, optional
        Use exactly this many impulses (>= 2) instead of choosing.
    max_impulses : int, optional
        Largest number of impulses tried (default
        ``shapers.max_impulses`` = 16).
    name : str, optional
        Name of the shaper (default ``'SI'``).

    Returns
    -------
    DesignResult
        The common fields, with ``shaper`` the filter, ``max_cost`` the
        certified worst V over the box and the selected modes,
        ``worst_params`` where it is reached (empty for a fixed plant),
        ``worst_vibration`` the worst V of each selected mode,
        ``worst_modes`` the (wn, zeta) and ``worst_vibration_params`` the
        parameter values (a dict per mode) where it is reached,
        ``limiting_mode`` the position (in ``modes``) of the mode with
        the largest, and
        ``bounds`` with ``vtol``, ``positive`` (True), ``num_impulses``
        (None when chosen) and ``max_impulses``; ``success`` is True if
        ``max_cost <= vtol (1 + 1e-6)`` on the fine check.  Also
        ``modes`` (the selected mode indices) and ``refinements``
        (worst-case rounds that added points).

    Raises
    ------
    ValueError
        For a rigid-body mode (a pole at the origin: shape the reference
        of a closed loop, or use ``bangbang_design``), an unstable pole,
        no or a changing number of underdamped modes, a bad mode index or
        `vtol` outside (0, 1).
    TypeError
        If `plant` is not a plant.

    Warns
    -----
    ConvergenceWarning
        If the tolerance is not met over the box (``success`` False).
    ShaperWarning
        For a fixed plant: the design holds only at its exact modes; an
        :class:`~control_shapers.UncertainPlant` or ``SI(band, zeta)``
        gives a filter that holds over a box or a band.

    Examples
    --------
    Two modes (2 and 7 rad/s) whose frequencies both scale by p in
    [0.8, 1.2]:

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> def build(p):
    ...     w = p * np.array([2.0, 7.0])
    ...     return cs.MechanicalSystem(np.diag(1 / w**2),
    ...                                np.diag(2 * np.array([0.02, 0.05]) / w),
    ...                                np.eye(2), [1, 1])
    >>> plant = cs.UncertainPlant(build, {'p': (0.8, 1.2)})
    >>> result = cs.tolerance_design(plant, vtol=0.05)
    >>> result.success, bool(result.shaper.duration < 3.5)
    (True, True)
    """
    vtol = _read_defaults(vtol)
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    num_impulses, cap = _counts(num_impulses, max_impulses)
    name = "SI" if name is None else name
    if isinstance(plant, UncertainPlant):
        _modal._refuse_rigid_body(plant, "tolerance_design")
    # Mode indices are checked against the nominal plant; by default the
    # modes that ring (damping ratio <= shapers.ring_zeta, else all).
    _refuse_rigid(as_state_matrices(plant), "the nominal parameters"
                  if isinstance(plant, UncertainPlant) else "the plant")
    picked = _default_modes(plant, modes)
    if not isinstance(plant, UncertainPlant):
        _warn(
            "tolerance_design on a fixed plant: the filter holds V <= "
            "vtol only at the plant's exact modes, not for a plant that "
            "differs from it; for a robust filter give an UncertainPlant "
            "(the box of parameters it must hold over) or use SI(band, "
            "zeta) for a band of frequencies", ShaperWarning)
        wn, zeta = mode_samples(plant, None, picked)
        result = shortest_filter(list(wn.T), list(zeta.T), vtol=vtol,
                                 num_impulses=num_impulses,
                                 max_impulses=max_impulses, name=name)
        result.update(modes=picked, message=result.message.replace(
            "at every given point", "of the plant"))
        return result
    design_params = _parameter_grid(plant, _design_grid(plant, grid))
    # The modes of the design samples, read once and tracked across the
    # box from the nominal (mode indices are the nominal plant's).
    box = BoxModes(plant, design_params, picked)
    modes_pts = [(box.wn[:, j], box.zeta[:, j])
                 for j in range(box.wn.shape[1])]
    design_pts = tuple(np.concatenate(a) for a in zip(
        *[_subsample(w, z, _DESIGN_MAX) for w, z in modes_pts]))
    state = {}
    check = box.check(vtol, state)
    best = _design_points(design_pts, vtol, num_impulses, cap, check)
    amps, times = best["amps"], best["times"]
    check(amps, times)                  # the report of the returned design
    per_mode = np.maximum(state["per_mode"], 0.0)
    at = state["at"]
    worst_params = dict(zip(plant.names, np.atleast_1d(
        state["where"]).astype(float).tolist()))
    bounds = dict(vtol=vtol, positive=True, num_impulses=num_impulses,
                  max_impulses=cap)
    return _result(amps, times, per_mode, at, worst_params, picked, best,
                   name, "over the whole box", bounds,
                   located=(plant.names, state["per_mode_params"]))
