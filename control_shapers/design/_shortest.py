"""The shortest-filter solver on mode points (private, shared by the
designers; :mod:`control_shapers.design.tolerance` is its main user): the
SLSQP problem ``min t_{k-1}`` subject to ``V <= vtol`` at the points, its
trust-region loop, the starts (SI shapers of each mode's band, ZV-D^n),
the refinement against a check that may hold more points than the
constraints, and the residual vibration ratio of a design at points."""

import warnings

import numpy as np

from .. import families as _families
from ..exceptions import ConvergenceWarning
from ..families.insensitive import _SIProblem
from ..shapers._vibration import _vibration_phasor
from ..shapers.shaper import Shaper

__all__ = []

# A design succeeds if max V <= vtol (1 + _RTOL) on the check; the
# constraints aim slightly inside so that rounding does not spoil it.
_RTOL, _MARGIN = 1e-6, 1e-7
# Refinement rounds, and points added per round.
_MAX_REFINE, _ADD_MAX = 25, 24


def _spread(amps, times, k):
    """`k` impulses from a start with fewer (split the last one)."""
    if amps.size >= k:
        return amps, times
    extra = k - amps.size
    dt = max(times[-1], 1e-300) * 0.01
    return (np.concatenate([amps[:-1], np.full(extra + 1,
                                               amps[-1] / (extra + 1))]),
            np.concatenate([times[:-1], times[-1] + dt * np.arange(extra + 1)]))


def _solve_k(amps0, times0, w, z, limit, maxiter, counts):
    """Shortest `len(amps0)` impulses with V <= limit at (w, z), from a
    start; returns amplitudes, times (s) and whether the points hold.
    `counts` accumulates SLSQP's ``nit`` and ``nfev``."""
    k = amps0.size
    tscale = float(times0[-1])
    if not (np.isfinite(tscale) and tscale > 0 and amps0.sum() > 0):
        return amps0, times0, np.inf
    x = np.concatenate([amps0 / amps0.sum(), times0[1:] / tscale])
    # SI's problem (one SLSQP formulation for both), frequencies scaled
    # so that the times are of order 1.
    problem = _SIProblem(k, w * tscale, z, limit)
    tmax = 4.0 * x[-1]
    feasible = np.min(problem.vibration_ineq(x)) > -1e-6
    restarts = 0
    # Shorten by at most 25 % per solve (a trust region on the duration):
    # far inside the constraints their linearisation is useless, and a
    # long jump lands on a worse local minimum.
    for _ in range(60):
        res = problem.solve(x, tmax, 0.75 * x[-1] if feasible else 0.0,
                            maxiter=maxiter, ftol=1e-12)
        counts["nit"] += int(res.nit)
        counts["nfev"] += int(res.nfev)
        ok = np.min(problem.vibration_ineq(res.x)) > -1e-6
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
    excess = max(0.0, -float(np.min(problem.vibration_ineq(x))))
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
        si = _families.SI((low, high), float(np.mean(z)), vtol=vtol)
    return Shaper(si.amplitudes, si.times)


class _PointSolver:
    """Shortest filter on a set of constraint points per mode, refined
    against a check that may hold more points than the constraints."""

    def __init__(self, vtol, maxiter=300):
        self.vtol = vtol
        self.limit = vtol * (1 - _MARGIN)
        self.maxiter = maxiter
        # SLSQP iterations and evaluations over every solve.
        self.counts = {"nit": 0, "nfev": 0}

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
                                           self.maxiter, self.counts)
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
