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
* :func:`tolerance_design` (also ``SI.from_plant``) takes an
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

import numbers
import warnings

import numpy as np
from scipy.optimize import minimize

from . import _validate, config
from . import families as _families
from ._box import _check_num, _parameter_grid, _worst_case
from .exceptions import ConvergenceWarning
from .plant import MechanicalSystem, UncertainPlant, residual_model
from .shaper import Shaper, _vibration_phasor

__all__ = ["shortest_filter", "tolerance_design", "ToleranceShaper",
           "mode_samples"]

# A design succeeds if max V <= vtol (1 + _RTOL) on the check; the
# constraints aim slightly inside so that rounding does not spoil it.
_RTOL, _MARGIN = 1e-6, 1e-7
# Most constraint points per mode in one SLSQP solve (the check still
# looks at every point), refinement rounds, points added per round.
_DESIGN_MAX, _MAX_REFINE, _ADD_MAX = 400, 25, 24
# Default largest number of impulses.
_MAX_IMPULSES = 16
# A pole this close to the origin (relative to the largest) is a rigid
# body: no filter brings such a plant to rest by itself.
_RIGID_RTOL = 1e-9


class ToleranceShaper(Shaper):
    """A shaper designed by :func:`tolerance_design` or
    :func:`shortest_filter`: the shortest positive filter found with
    ``V <= vtol`` on every selected mode.

    Attributes
    ----------
    vtol : float
        The tolerance on the residual vibration ratio.
    max_vibration : float
        Largest residual vibration ratio over every selected mode and the
        whole box (the certified worst case of the fine check), or over
        the given points for :func:`shortest_filter`.
    mode_vibration : ndarray (nmodes,)
        The same, per selected mode.
    worst_parameters : dict or None
        Parameter values where `max_vibration` is attained (None for a
        fixed plant or for :func:`shortest_filter`).
    modes : tuple of int
        Indices of the selected modes (in order of increasing undamped
        natural frequency at the nominal parameters).
    success : bool
        True if ``max_vibration <= vtol * (1 + 1e-6)``.
    message : str
        What was done, or what limited the design.
    refinements : int
        Worst-case rounds that added points.
    """

    def __init__(self, amplitudes, times, *, vtol, mode_vibration,
                 worst_parameters=None, modes=(), success, message,
                 refinements=0, name=None):
        super().__init__(amplitudes, times, name=name)
        self._vtol = float(vtol)
        self._mode_vibration = np.asarray(mode_vibration, dtype=float)
        self._mode_vibration.setflags(write=False)
        self._worst_parameters = worst_parameters
        self._modes = tuple(int(m) for m in modes)
        self._success = bool(success)
        self._message = str(message)
        self._refinements = int(refinements)

    vtol = property(lambda self: self._vtol,
                    doc="Tolerance on the residual vibration ratio.")
    mode_vibration = property(
        lambda self: self._mode_vibration.view(),
        doc="Largest residual vibration ratio of each selected mode.")
    max_vibration = property(
        lambda self: float(self._mode_vibration.max()),
        doc="Largest residual vibration ratio over every selected mode.")
    worst_parameters = property(
        lambda self: None if self._worst_parameters is None
        else dict(self._worst_parameters),
        doc="Parameters where the worst residual vibration is attained.")
    modes = property(lambda self: self._modes,
                     doc="Indices of the selected modes.")
    success = property(lambda self: self._success,
                       doc="True if the tolerance holds on the check.")
    message = property(lambda self: self._message,
                       doc="What was done, or what limited the design.")
    refinements = property(lambda self: self._refinements,
                           doc="Worst-case rounds that added points.")


# -- points ------------------------------------------------------------------

def _mode_points(wn_points, zeta_points):
    """Per-mode (wn, zeta) float arrays from the user's points."""
    def as_modes(values, name):
        if isinstance(values, (list, tuple)) and values and all(
                np.ndim(v) >= 1 for v in values):
            return [np.asarray(_validate._real_array(v, name),
                               dtype=float).reshape(-1) for v in values]
        arr = _validate._real_array(values, name)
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


# -- the SLSQP problem ---------------------------------------------------------

class _Problem:
    """``min t_{k-1}`` subject to ``V(w, zeta)**2 <= limit**2`` at the
    points, ``A_i >= 0``, ``sum A_i = 1`` and increasing times.

    Variables ``x = [A_0..A_{k-1}, t_1..t_{k-1}]`` with times in units of
    `tscale` seconds (so that they are of order 1); `w` in rad/s.
    """

    def __init__(self, k, w, zeta, limit, tscale):
        self.k, self.w, self.zeta = k, w * tscale, zeta
        self.limit2, self.tscale = limit ** 2, tscale

    def unpack(self, x):
        return x[:self.k], np.concatenate(([0.0], x[self.k:]))

    def ineq(self, x):
        amps, times = self.unpack(x)
        value = _vibration_phasor(amps, times, self.w, self.zeta)[0]
        return 1 - np.abs(value) ** 2 / self.limit2

    def ineq_jac(self, x):
        amps, times = self.unpack(x)
        value, _, d_amps, d_times = _vibration_phasor(
            amps, times, self.w, self.zeta, parameters=True)
        conj = np.conj(value)[:, np.newaxis]
        grad = np.hstack([(conj * d_amps).real, (conj * d_times[:, 1:]).real])
        return -2 * grad / self.limit2

    def solve(self, x0, tmin, tmax, maxiter):
        k = self.k
        order = np.zeros((max(k - 2, 0), 2 * k - 1))
        for i in range(k - 2):
            order[i, k + i], order[i, k + i + 1] = -1.0, 1.0
        sum_row = np.concatenate([np.ones(k), np.zeros(k - 1)])
        grad = np.zeros(2 * k - 1)
        grad[-1] = 1.0
        cons = [{"type": "ineq", "fun": self.ineq, "jac": self.ineq_jac},
                {"type": "eq", "fun": lambda x: sum_row @ x - 1,
                 "jac": lambda x: sum_row[np.newaxis]}]
        if k > 2:
            cons.append({"type": "ineq", "fun": lambda x: order @ x,
                         "jac": lambda x: order})
        bounds = [(0.0, 1.0)] * k + [(0.0, tmax)] * (k - 2) + [(tmin, tmax)]
        return minimize(lambda x: (x[-1], grad), x0, jac=True,
                        method="SLSQP", bounds=bounds, constraints=cons,
                        options={"maxiter": maxiter, "ftol": 1e-12})


def _spread(amps, times, k):
    """`k` impulses from a start with fewer (split the last one)."""
    if amps.size >= k:
        return amps, times
    extra = k - amps.size
    dt = max(times[-1], 1e-300) * 0.01
    return (np.concatenate([amps[:-1], np.full(extra + 1,
                                               amps[-1] / (extra + 1))]),
            np.concatenate([times[:-1], times[-1] + dt * np.arange(extra + 1)]))


def _solve_k(amps0, times0, w, z, limit, maxiter):
    """Shortest `len(amps0)` impulses with V <= limit at (w, z), from a
    start; returns amplitudes, times (s) and whether the points hold."""
    k = amps0.size
    tscale = float(times0[-1])
    if not (np.isfinite(tscale) and tscale > 0 and amps0.sum() > 0):
        return amps0, times0, np.inf
    x = np.concatenate([amps0 / amps0.sum(), times0[1:] / tscale])
    problem = _Problem(k, w, z, limit, tscale)
    tmax = 4.0 * x[-1]
    feasible = np.min(problem.ineq(x)) > -1e-6
    restarts = 0
    # Shorten by at most 25 % per solve (a trust region on the duration):
    # far inside the constraints their linearisation is useless, and a
    # long jump lands on a worse local minimum.
    for _ in range(60):
        res = problem.solve(x, 0.75 * x[-1] if feasible else 0.0, tmax,
                            maxiter)
        ok = np.min(problem.ineq(res.x)) > -1e-6
        if not ok:
            if feasible:
                break
            # From an infeasible start SLSQP may need a few restarts to
            # reach the constraints.
            x, restarts = res.x, restarts + 1
            if restarts >= 4 or not np.all(np.isfinite(x)):
                break
            continue
        at_bound = feasible and res.x[-1] <= 0.75 * x[-1] * (1 + 1e-9)
        x, feasible = res.x, True
        if not at_bound:
            break
    amps, times = problem.unpack(x)
    amps = np.maximum(amps, 0.0)
    if not (np.all(np.isfinite(x)) and amps.sum() > 0):
        return amps0, times0, np.inf
    # How far the points are violated (in 1 - V**2 / limit**2).
    excess = max(0.0, -float(np.min(problem.ineq(x))))
    return amps / amps.sum(), times * tscale, excess


def _clean(amps, times):
    """Drop vanishing impulses, merge coinciding ones (SLSQP leaves
    times equal to rounding) and restart the times at 0."""
    keep = amps > 1e-10 * amps.max()
    amps, times = amps[keep] / amps[keep].sum(), times[keep]
    times = times - times[0]
    new = np.concatenate(([True], np.diff(times) > 1e-9 * max(times[-1],
                                                               1e-300)))
    starts = np.flatnonzero(new)
    return np.add.reduceat(amps, starts), times[starts]


def _vibration(amps, times, w, z):
    return np.abs(_vibration_phasor(amps, times, w, z)[0])


def _zv_start(points, k):
    """``ZV**(k - 1)`` at the geometric centre of the points' band (the
    ZV-D^(k-2) shaper), from the closed form."""
    w, z = points
    centre = float(np.sqrt(w.min() * w.max()))
    zeta = float(np.mean(z))
    K = np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2))
    zv = Shaper([1 / (1 + K), K / (1 + K)],
                [0.0, np.pi / (centre * np.sqrt(1 - zeta ** 2))])
    return zv ** (k - 1) if k > 2 else zv


def _si_start(points, vtol):
    """The SI shaper of one mode's band at its mean damping ratio: the
    one-mode shortest filter, a start for the points' own problem."""
    w, z = points
    low, high = float(w.min()), float(w.max())
    if high <= low * (1 + 1e-9):          # one frequency (a fixed plant)
        low, high = low * (1 - 1e-6), high * (1 + 1e-6)
    with warnings.catch_warnings():
        # An SI that misses its band is still a start.
        warnings.simplefilter("ignore", ConvergenceWarning)
        si = _families.SI((low, high), float(np.mean(z)), vtol)
    return Shaper(si.amplitudes, si.times)


class _PointSolver:
    """Shortest filter on a set of constraint points per mode, refined
    against a check that may hold more points than the constraints."""

    def __init__(self, vtol, maxiter=300):
        self.vtol = vtol
        self.limit = vtol * (1 - _MARGIN)
        self.maxiter = maxiter

    def design(self, start, k, design_pts, check):
        """Solve from `start` with `k` impulses on `design_pts` ((w, z)
        flat arrays); `check(amps, times)` returns (worst, new points).
        Returns (violation, duration, amps, times, worst, rounds)."""
        w, z = design_pts
        amps, times = _spread(np.asarray(start.amplitudes, dtype=float),
                              np.asarray(start.times, dtype=float), k)
        rounds = 0
        for _ in range(_MAX_REFINE):
            amps, times, excess = _solve_k(amps, times, w, z, self.limit,
                                           self.maxiter)
            if excess > 1e-3:
                # Infeasible on its own points: more points cannot help.
                break
            worst, (w_new, z_new) = check(amps, times)
            if worst <= self.vtol * (1 + _RTOL) or w_new.size == 0:
                break
            w, z = np.concatenate([w, w_new]), np.concatenate([z, z_new])
            rounds += 1
        amps_c, times_c = _clean(amps, times)
        worst = check(amps_c, times_c)[0]
        violation = max(0.0, worst - self.vtol * (1 + _RTOL))
        return (violation, float(times_c[-1]), amps_c, times_c, worst,
                rounds, (w, z))

    def best(self, counts, starts, design_pts, check):
        """The shortest design over the impulse counts and the starts of
        each count (``starts(k, best)`` with the best design so far):
        more impulses are tried while one more still shortens it."""
        best, feasible_k = None, None
        for k in counts:
            found = None
            for start in starts(k, best):
                design = self.design(start, k, design_pts, check)
                if found is None or design[:2] < found[:2]:
                    found = design
            improved = best is None or found[:2] < best[:2] and (
                best[0] > 0 or found[1] < best[1] * (1 - 1e-4))
            if best is None or found[:2] < best[:2]:
                best = found
            if found[0] == 0 and feasible_k is None:
                feasible_k = k
            if feasible_k is not None and k > feasible_k and not improved:
                break
        return best


def _points_check(modes_pts, vtol):
    """A check on the given points: the worst V and the worst violators
    (at most _ADD_MAX, spread over the modes)."""
    w_all = np.concatenate([w for w, _ in modes_pts])
    z_all = np.concatenate([z for _, z in modes_pts])

    def check(amps, times):
        v = _vibration(amps, times, w_all, z_all)
        bad = np.flatnonzero(v > vtol * (1 - _MARGIN))
        bad = bad[np.argsort(v[bad])[::-1][:_ADD_MAX]]
        return float(v.max()), (w_all[bad], z_all[bad])
    return check


def _starts_from(first, points):
    """Starts of k impulses: `first` with its own count, then the best
    design so far with its last impulse split."""
    def starts(k, best):
        if k < len(first):
            # Fewer impulses than the start: the ZV-D^(k-2) shaper of
            # the slowest mode.
            return [_zv_start(points, k)]
        if best is None or k == len(first):
            return [first]
        return [Shaper(*_spread(best[2], best[3], k))]
    return starts


def _read_defaults(vtol):
    """The tolerance, read once from ``shapers.vtol`` if not given."""
    return _validate.tolerance(config._get("vtol", vtol), "vtol")


def _design_points(modes_pts, solver, num_impulses, max_impulses, check,
                   design_pts):
    """The best design from the starts: for one mode ZV-D^n shapers with
    2, 3, ... impulses; for several the cascade of per-mode filters with
    its impulse count and up to two more."""
    cap = _MAX_IMPULSES if max_impulses is None else max_impulses
    # One mode: the SI shaper of its band; several: the cascade of the
    # modes' SI shapers (feasible at the mean damping: V of a cascade is
    # the product of its factors', each <= 1).
    first = _si_start(modes_pts[0], solver.vtol)
    for pts in modes_pts[1:]:
        first = first * _si_start(pts, solver.vtol)
    starts = _starts_from(first, modes_pts[0])
    counts = range(min(len(first), cap), min(len(first) + 1, cap) + 1)
    if num_impulses is not None:
        counts = [num_impulses]
    return solver.best(counts, starts, design_pts, check)


def shortest_filter(wn_points, zeta_points=0.0, vtol=None, *,
                    num_impulses=None, max_impulses=None, name=None):
    """Shortest positive filter with ``V <= vtol`` at given mode points.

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
        Tolerable residual vibration ratio, in (0, 1); default
        ``shapers.vtol`` (0.05).
    num_impulses : int, optional
        Use exactly this many impulses (>= 2) instead of choosing.
    max_impulses : int, optional
        Largest number of impulses tried (default 16).
    name : str, optional
        Name of the shaper (default ``'shortest filter'``).

    Returns
    -------
    ToleranceShaper
        The filter, with ``max_vibration`` (the largest V over the points),
        ``mode_vibration``, ``success`` and ``message``.

    Warns
    -----
    ConvergenceWarning
        If no design meets the tolerance at every point (the least
        violating one is returned, ``success`` False).

    Notes
    -----
    SLSQP minimises the last impulse time subject to ``V**2 <= vtol**2``
    at (up to 400 per mode) of the points, with the closed-form
    derivatives of the residual phasor, with a trust region of 25 % on
    the duration per solve.  The points it violates are added and the
    problem solved again until every point holds to ``vtol (1 + 1e-6)``.
    Starts: for one mode the ZV-D^n shapers at the band's geometric
    centre, with 2, 3, ... impulses while one more still shortens it; for
    several modes the cascade of each mode's shortest filter (feasible by
    construction, since ``V`` of a cascade is the product of the factors'
    and a positive filter has ``V <= 1``), re-optimised with all its
    impulses free.  A local method: the result is the shortest of the
    local minima reached from these starts, never longer than the
    cascade.

    Examples
    --------
    One mode over a band of +-20 % (the SI shaper):

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> f = cs.shortest_filter(np.linspace(0.8, 1.2, 41), 0.0, 0.05)
    >>> f.success, len(f)
    (True, 3)
    >>> bool(f.residual_vibration(np.linspace(0.8, 1.2, 401)).max()
    ...      <= 0.05 * (1 + 1e-6))
    True
    """
    vtol = _read_defaults(vtol)
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    if max_impulses is not None:
        max_impulses = _validate.count(max_impulses, "max_impulses",
                                       minimum=2)
    if num_impulses is not None:
        num_impulses = _validate.count(num_impulses, "num_impulses",
                                       minimum=2)
    modes_pts = _mode_points(wn_points, zeta_points)
    solver = _PointSolver(vtol)
    design_pts = tuple(np.concatenate(a) for a in zip(
        *[_subsample(w, z, _DESIGN_MAX) for w, z in modes_pts]))
    check = _points_check(modes_pts, vtol)
    best = _design_points(modes_pts, solver, num_impulses, max_impulses,
                          check, design_pts)
    violation, _, amps, times, _, rounds, _ = best
    per_mode = [float(_vibration(amps, times, w, z).max())
                for w, z in modes_pts]
    return _result(amps, times, vtol, per_mode, None,
                   tuple(range(len(modes_pts))), violation, rounds,
                   "shortest filter" if name is None else name, "points")


def _result(amps, times, vtol, per_mode, worst_parameters, modes,
            violation, rounds, name, where):
    success = violation == 0
    if success:
        message = (f"V <= vtol={vtol:g} on every selected mode over the "
                   f"{where} ({len(amps)} impulses)")
    else:
        message = (f"no filter found with V <= vtol={vtol:g} over the "
                   f"{where} (max V = {max(per_mode):.4g}); returning the "
                   "least violating design")
        warnings.warn(message, ConvergenceWarning, stacklevel=3)
    return ToleranceShaper(amps, times, vtol=vtol, mode_vibration=per_mode,
                           worst_parameters=worst_parameters, modes=modes,
                           success=success, message=message,
                           refinements=rounds, name=name)


# -- modes of a plant -------------------------------------------------------

def _state_matrices(plant, params):
    """(N, n, n) state matrices of the samples of an uncertain plant."""
    return np.asarray(plant.residual_models(params)[0])


def _oscillatory(A, where):
    """wn, zeta (N, m) of the oscillatory pole pairs of every sample,
    sorted by wn; refuses rigid bodies, unstable modes and a changing
    number of modes."""
    lam = np.linalg.eigvals(A)
    mag = np.abs(lam)
    scale = np.maximum(mag.max(axis=-1, keepdims=True), 1e-300)
    if np.any(mag <= _RIGID_RTOL * scale):
        raise ValueError(
            f"the plant has a pole at the origin (a rigid-body mode) at "
            f"{where}: no filter brings it to rest by itself; shape the "
            "reference of a closed loop, or use bangbang_design for an "
            "open-loop move")
    # Undamped modes (real part zero up to rounding) are allowed.
    if np.any(lam.real > 1e-12 * scale):
        raise ValueError(
            f"the plant is unstable at {where} (a pole with positive real "
            "part): the residual vibration ratio is defined for stable "
            "and undamped modes only")
    upper = lam.imag > 1e-9 * np.maximum(1.0, mag)
    counts = upper.sum(axis=-1)
    if counts.min() == 0:
        raise ValueError(f"the plant has no underdamped mode at {where} "
                         "(no complex pole pair)")
    if counts.min() != counts.max():
        raise ValueError(
            "the number of underdamped modes changes over the box (from "
            f"{counts.min()} to {counts.max()}): narrow the bounds so that "
            "every sample has the same modes")
    key = np.where(upper, mag, np.inf)
    order = np.argsort(key, axis=-1, kind="stable")[:, :counts[0]]
    wn = np.take_along_axis(mag, order, axis=-1)
    zeta = -np.take_along_axis(lam.real, order, axis=-1) / wn
    return wn, np.clip(zeta, 0.0, None)


def _select(modes, available):
    if modes is None:
        return tuple(range(available))
    if isinstance(modes, numbers.Integral) and not isinstance(modes, bool):
        modes = [modes]
    try:
        picked = [_validate.count(m, "modes", minimum=0) for m in modes]
    except TypeError:
        raise TypeError("modes must be None, a mode index or a sequence of "
                        "mode indices") from None
    if not picked:
        raise ValueError("modes must select at least one mode")
    bad = [m for m in picked if m >= available]
    if bad:
        raise ValueError(f"modes must be in [0, {available - 1}] (the plant "
                         f"has {available} underdamped mode(s)), got {bad}")
    return tuple(sorted(set(picked)))


def mode_samples(plant, params=None, modes=None):
    """Undamped natural frequencies and damping ratios of a plant's modes
    at parameter samples (one vectorised eigenvalue call).

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The plant (continuous time, one input).
    params : array_like, optional
        (N, nparams) samples of an uncertain plant (default its nominal
        parameters); ignored for a fixed plant.
    modes : int or sequence of int, optional
        Indices of the oscillatory modes in order of increasing undamped
        natural frequency (at each sample); default every one.

    Returns
    -------
    wn, zeta : ndarray (N, nmodes)
        Undamped natural frequencies (rad/s) and damping ratios.

    Raises
    ------
    ValueError
        For a rigid-body mode (pole at the origin), an unstable pole, no
        or a changing number of underdamped modes, or a bad mode index.

    Examples
    --------
    >>> import control as ct
    >>> import control_shapers as cs
    >>> wn, zeta = cs.mode_samples(ct.tf([4], [1, 0.4, 4]))
    >>> float(wn[0, 0]), round(float(zeta[0, 0]), 12)
    (2.0, 0.1)
    """
    if isinstance(plant, UncertainPlant):
        params = plant.as_params(params)
        A = _state_matrices(plant, params)
        where = "some parameter values"
    else:
        if isinstance(plant, MechanicalSystem):
            A = np.asarray(residual_model(plant)[0], dtype=float)
        else:
            sys = _validate.statespace(plant, "plant")
            if not sys.isctime():
                raise ValueError("plant must be a continuous-time system")
            A = np.asarray(sys.A, dtype=float)
        A = A.reshape((-1,) + A.shape[-2:])
        where = "the plant"
    wn, zeta = _oscillatory(A, where)
    picked = _select(modes, wn.shape[1])
    return wn[:, picked], zeta[:, picked]


# -- the design over an uncertain box ---------------------------------------

def _box_check(plant, modes, vtol, design_params):
    """A check over the whole box: every mode on the fine grid of
    :func:`worst_case` (its local maxima polished); returns the worst V
    and the (wn, zeta) points of the worst violating samples."""
    total = _validate.count(config._get("check_grid"), "shapers.check_grid",
                            minimum=3)
    num = _check_num(plant, total)
    fine = plant.grid(num)
    wn_f, z_f = mode_samples(plant, fine, modes)
    state = {}

    def modes_at(params):
        # The fine grid is built once; polishing points are not cached
        # (they would push the fine grid out of the plant's cache).
        if params.shape == fine.shape and np.array_equal(params, fine):
            return wn_f, z_f
        A = np.asarray(plant.residual_models(params, cache=False)[0])
        wn, zeta = _oscillatory(A, "some parameter values")
        return wn[:, modes], zeta[:, modes]

    def check(amps, times):
        v = _vibration(amps, times, wn_f, z_f)              # (N, m)

        def cost(params):
            w, z = modes_at(params)
            return _vibration(amps, times, w, z).max(axis=-1)

        worst, where = _worst_case(plant, cost, num)
        state.update(worst=worst, where=where,
                     per_mode=np.maximum(v.max(axis=0), 0.0))
        flat = v.ravel()
        bad = np.flatnonzero(flat > vtol * (1 - _MARGIN))
        bad = bad[np.argsort(flat[bad])[::-1][:_ADD_MAX]]
        w_new, z_new = wn_f.ravel()[bad], z_f.ravel()[bad]
        if worst > vtol * (1 - _MARGIN):
            w_p, z_p = modes_at(np.atleast_2d(where))
            w_new = np.concatenate([w_new, w_p[0]])
            z_new = np.concatenate([z_new, z_p[0]])
        return worst, (w_new, z_new)
    return check, state, num


def tolerance_design(plant, vtol=None, modes=None, *, grid=None,
                     num_impulses=None, max_impulses=None, name=None):
    """Shortest positive filter with ``V <= vtol`` on every selected mode
    over the whole uncertain box (also ``SI.from_plant``).

    Each sample of a grid of the box is built, its modes' undamped natural
    frequencies and damping ratios are read from the poles of its state
    matrix (one vectorised eigenvalue call), and
    :func:`shortest_filter` finds the shortest filter (amplitudes >= 0,
    summing to 1) whose residual vibration ratio ``V`` stays at or below
    `vtol` at every sample of every selected mode.  The worst case is
    then certified on a fine check of the box (``shapers.check_grid``
    points, every local maximum polished as
    :func:`~control_shapers.worst_case` does); the worst points are added
    and the problem solved again until ``V <= vtol (1 + 1e-6)`` holds on
    the check.

    Parameters
    ----------
    plant : UncertainPlant, MechanicalSystem, StateSpace or TransferFunction
        The plant (continuous time, one input, stable, no pole at the
        origin).  A fixed plant gives the shortest filter with
        ``V <= vtol`` at its exact modes.
    vtol : float, optional
        Tolerable residual vibration ratio, in (0, 1); default
        ``shapers.vtol`` (0.05).
    modes : int or sequence of int, optional
        Indices of the oscillatory modes (in order of increasing undamped
        natural frequency at each sample) that must meet the tolerance;
        default every oscillatory mode.
    grid : int, sequence of int or array_like, optional
        Parameter points of the constraints (points per parameter,
        default ``shapers.grid`` = 41, or an (N, nparams) array); the fine
        check adds the points they miss.
    num_impulses : int, optional
        Use exactly this many impulses (>= 2) instead of choosing.
    max_impulses : int, optional
        Largest number of impulses tried (default 16).
    name : str, optional
        Name of the shaper (default ``'SI'``).

    Returns
    -------
    ToleranceShaper
        The filter with ``max_vibration`` (the certified worst V over the
        box and the selected modes), ``mode_vibration``,
        ``worst_parameters``, ``success`` and ``message``.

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
    >>> si = cs.SI.from_plant(plant, vtol=0.05)
    >>> si.success, bool(si.duration < 3.5)
    (True, True)
    """
    vtol = _read_defaults(vtol)
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name must be a string, got {type(name).__name__}")
    if max_impulses is not None:
        max_impulses = _validate.count(max_impulses, "max_impulses",
                                       minimum=2)
    if num_impulses is not None:
        num_impulses = _validate.count(num_impulses, "num_impulses",
                                       minimum=2)
    name = "SI" if name is None else name
    if not isinstance(plant, UncertainPlant):
        wn, zeta = mode_samples(plant, None, modes)
        picked = _select(modes, mode_samples(plant)[0].shape[1])
        f = shortest_filter(list(wn.T), list(zeta.T), vtol,
                            num_impulses=num_impulses,
                            max_impulses=max_impulses, name=name)
        return ToleranceShaper(
            f.amplitudes, f.times, vtol=vtol, mode_vibration=f.mode_vibration,
            modes=picked, success=f.success,
            message=f.message.replace("points", "plant's modes"), name=name)
    # Mode indices are checked against the nominal plant.
    picked = _select(modes, mode_samples(plant)[0].shape[1])
    design_params = _parameter_grid(plant, grid)
    wn_d, z_d = mode_samples(plant, design_params, picked)
    modes_pts = [(wn_d[:, j], z_d[:, j]) for j in range(wn_d.shape[1])]
    solver = _PointSolver(vtol)
    design_pts = tuple(np.concatenate(a) for a in zip(
        *[_subsample(w, z, _DESIGN_MAX) for w, z in modes_pts]))
    check, state, _ = _box_check(plant, picked, vtol, design_params)
    best = _design_points(modes_pts, solver, num_impulses, max_impulses,
                          check, design_pts)
    violation, _, amps, times, _, rounds, _ = best
    check(amps, times)                  # the report of the returned design
    per_mode = np.maximum(state["per_mode"], 0.0)
    # The polished worst case may exceed the fine grid's: it belongs to
    # the mode that attains it.
    w_p, z_p = mode_samples(plant, np.atleast_2d(state["where"]), picked)
    v_p = _vibration(amps, times, w_p, z_p)[0]
    per_mode = np.maximum(per_mode, v_p)
    violation = max(0.0, float(per_mode.max()) - vtol * (1 + _RTOL))
    worst_parameters = dict(zip(plant.names, np.atleast_1d(
        state["where"]).astype(float).tolist()))
    return _result(amps, times, vtol, per_mode, worst_parameters, picked,
                   violation, rounds, name, "box")
