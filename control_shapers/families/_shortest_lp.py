r"""The shortest positive filter with ``V <= vtol`` at mode points
(private; one solver for :class:`~control_shapers.SI` and the
shortest-filter designers of :mod:`control_shapers.design`).

For a fixed duration ``T`` and impulses on a time grid of ``[0, T]``,
positive amplitudes summing to 1 with ``V(w_p, zeta_p) <= r`` at every
point ``p`` are a linear feasibility problem: ``V`` is the modulus of a
phasor linear in the amplitudes, and :math:`|P| \le r` is the intersection of
the half-planes :math:`\operatorname{Re}(P e^{-j \theta}) \le r`.  :class:`_GridLP`
minimises
``r`` over a small working set of (point, direction) half-planes and adds
the tangent half-plane of every point the solution violates (cutting
planes; the LP value is a lower bound of the grid's min-max ``V``, the
worst point of its solution an upper bound).  :func:`shortest` searches
the duration (bracketing from the ZV length of the slowest mode, then
regula falsi on ``log r(T)``), keeps the impulses the LP uses, polishes
their times and amplitudes with SLSQP on those few variables, and
certifies the result with the caller's check, adding the points it
violates until the tolerance holds.  "No filter" is said only when the
LP is infeasible at the largest duration searched (a certificate on its
time grid).
"""

import numpy as np
from scipy.optimize import linprog, minimize

from ..shapers._vibration import _vibration_phasor

__all__ = []

# A design succeeds if max V <= vtol (1 + _RTOL) on the check; the
# constraints aim slightly inside so that rounding does not spoil it.
_RTOL, _MARGIN = 1e-6, 1e-7
# Directions of the first half-planes of each working-set point, and most
# points of the working set at the start.
_SIDES, _START_POINTS = 8, 12
# Cutting-plane rounds per duration, and cuts added per round.
_MAX_CUTS, _ADD_CUTS = 40, 24
# Time-grid points: at least _GRID_MIN, and _GRID_PER_HALF_PERIOD per
# half period of the fastest mode (resolves its phase), at most _GRID_MAX.
_GRID_MIN, _GRID_PER_HALF_PERIOD, _GRID_MAX = 60, 6, 600
# The duration search stops when the bracket is this narrow (relative);
# the polish then finds the exact local optimum.
_T_RTOL = 2e-3
# Certification rounds (points added by the check).
_MAX_ROUNDS = 12


def _basis(w, z, t, T):
    r"""Phasor of a unit impulse at each time `t` for each point: (P, n),
    :math:`e^{-z w (T - t)} e^{j w \sqrt{1 - z^2} t}` (exponent <= 0)."""
    wd = w * np.sqrt(1 - z ** 2)
    return np.exp((-(z * w))[:, None] * (T - t)[None, :]
                  + 1j * wd[:, None] * t[None, :])


def _half_planes(P, theta):
    r"""Rows :math:`\operatorname{Re}(P_k e^{-j \theta_k})` of the
    half-planes that keep a phasor linear in the variables inside a
    polygon: phasor rows `P` (..., n) turned by the directions `theta`
    (...), the leading axes broadcast against each other."""
    return (P * np.exp(-1j * theta)[..., None]).real


class _GridLP:
    """Min-max ``V`` over the pool points for impulses on a time grid of
    ``[0, T]``, by cutting planes; the working set is kept across
    durations (its points are the constraining ones at every ``T``)."""

    def __init__(self, w, z, vtol):
        self.w, self.z = w, z
        self.vtol = vtol
        self.limit = vtol * (1 - _MARGIN)
        self.wd_max = float(np.max(w * np.sqrt(1 - z ** 2)))
        step = max(1, w.size // _START_POINTS)
        start = np.arange(0, w.size, step)
        theta = 2 * np.pi * np.arange(_SIDES) / _SIDES
        self.cut_p = np.repeat(start, _SIDES)
        self.cut_theta = np.tile(theta, start.size)
        self.nlp = 0

    def add_points(self, w, z):
        """Add pool points (the working set grows by cuts only)."""
        self.w = np.concatenate([self.w, w])
        self.z = np.concatenate([self.z, z])
        self.wd_max = float(np.max(self.w * np.sqrt(1 - self.z ** 2)))

    def grid(self, T):
        n = int(np.clip(np.ceil(_GRID_PER_HALF_PERIOD * T * self.wd_max
                                / np.pi) + 1, _GRID_MIN, _GRID_MAX))
        return np.linspace(0.0, T, n)

    def _lp(self, C, n):
        rows = _half_planes(C[self.cut_p], self.cut_theta)
        A_ub = np.hstack([rows, -np.ones((rows.shape[0], 1))])
        c = np.zeros(n + 1)
        c[-1] = 1.0
        A_eq = np.concatenate([np.ones(n), [0.0]])[None, :]
        self.nlp += 1
        # Dual simplex without presolve: the LPs are small and dense.
        res = linprog(c, A_ub=A_ub, b_ub=np.zeros(rows.shape[0]),
                      A_eq=A_eq, b_eq=[1.0], bounds=(0, None),
                      method="highs-ds", options={"presolve": False})
        if res.status != 0:
            return None, np.inf
        a = np.maximum(res.x[:n], 0.0)
        return a / a.sum(), float(res.x[-1])

    def solve(self, T, decide=True, t=None):
        """``(state, r_low, v_high, t, a)`` at duration `T`: `state` is
        +1 when the solution holds ``V <= vtol`` at every pool point
        (feasible), -1 when the LP bound exceeds it (infeasible: a
        certificate on the grid), 0 when undecided; `r_low` <= min-max
        ``V`` <= `v_high`.  With `decide` False, iterate to the min-max
        value (within 1e-4) instead of stopping at a decision.  With
        `t`, the impulses are at those times (``T = t[-1]``)."""
        t = self.grid(T) if t is None else t
        C = _basis(self.w, self.z, t, T)
        state, r, v, a = 0, 0.0, np.inf, None
        for _ in range(_MAX_CUTS):
            a, r = self._lp(C, t.size)
            if a is None:
                break
            P = C @ a
            V = np.abs(P)
            v = float(V.max())
            if decide and r > self.limit:
                state = -1
                break
            if v <= r * (1 + 1e-4) + 1e-15:
                state = 1 if v <= self.limit else -1
                break
            if decide and v <= self.limit:
                state = 1
                break
            # The local maxima of V over the pool (in its order) above
            # the LP value: one cut per peak, not a crowd at the worst.
            peak = np.ones(V.size, dtype=bool)
            peak[1:] &= V[1:] >= V[:-1]
            peak[:-1] &= V[:-1] >= V[1:]
            bad = np.flatnonzero(peak & (V > max(r, 0.0) * (1 + 1e-6)))
            if bad.size == 0:
                bad = np.flatnonzero(V > max(r, 0.0) * (1 + 1e-6))
            bad = bad[np.argsort(V[bad])[::-1][:_ADD_CUTS]]
            self.cut_p = np.concatenate([self.cut_p, bad])
            self.cut_theta = np.concatenate([self.cut_theta,
                                             np.angle(P[bad])])
        return state, r, v, t, a


def _search(lp, T0, T_max):
    """Shortest feasible duration within a bracket: ``(T, t, a)`` of the
    shortest feasible LP solution, or ``(None, t, a)`` with the min-max
    solution at `T_max` when the LP is infeasible there."""
    feasible, infeasible = None, None      # (T, log r, t, a)
    T = min(T0, T_max)
    while True:
        state, r, v, t, a = lp.solve(T)
        if state > 0:
            feasible = (T, np.log(max(v, 1e-300)), t, a)
            if infeasible is not None or T <= T_max * 1e-3:
                break
            T = T / 1.4
        else:
            infeasible = (T, np.log(max(r, 1e-300)), t, a)
            if feasible is not None:
                break
            if T >= T_max:
                state, r, v, t, a = lp.solve(T_max, decide=False)
                if state > 0:
                    return T_max, t, a
                return None, t, a
            T = min(T * 1.4, T_max)
    # Regula falsi (Illinois) on log r(T) = log limit.
    target = np.log(lp.limit)
    side = 0
    for _ in range(40):
        (Tf, gf), (Ti, gi) = feasible[:2], infeasible[:2]
        if Tf - Ti <= _T_RTOL * Tf:
            break
        gf_, gi_ = gf - target, gi - target
        T = Tf - gf_ * (Tf - Ti) / (gf_ - gi_) if gi_ != gf_ else \
            0.5 * (Tf + Ti)
        # Keep the step inside the bracket (and off its ends).
        T = float(np.clip(T, Ti + 0.05 * (Tf - Ti), Tf - 0.05 * (Tf - Ti)))
        state, r, v, t, a = lp.solve(T)
        if state > 0:
            feasible = (T, np.log(max(v, 1e-300)), t, a)
            if side == 1:
                infeasible = (infeasible[0], 0.5 * (infeasible[1] - target)
                              + target, *infeasible[2:])
            side = 1
        else:
            infeasible = (T, np.log(max(r, 1e-300)), t, a)
            if side == -1:
                feasible = (feasible[0], 0.5 * (feasible[1] - target)
                            + target, *feasible[2:])
            side = -1
    return feasible[0], feasible[2], feasible[3]


def _impulses(t, a):
    """The impulses an LP solution uses: each run of adjacent grid times
    with positive amplitude is one impulse (its total amplitude at its
    amplitude-weighted time)."""
    used = np.flatnonzero(a > 1e-9)
    if used.size == 0:
        return np.array([1.0]), np.array([0.0])
    groups = np.split(used, np.flatnonzero(np.diff(used) > 1) + 1)
    amps = np.array([a[g].sum() for g in groups])
    times = np.array([a[g] @ t[g] / a[g].sum() for g in groups])
    return amps / amps.sum(), times - times[0]


def _fit_count(amps, times, k):
    """`k` impulses: merge the closest neighbours, or split the last."""
    amps, times = amps.copy(), times.copy()
    while amps.size > k:
        i = int(np.argmin(np.diff(times)))
        total = amps[i] + amps[i + 1]
        times[i] = (amps[i] * times[i] + amps[i + 1] * times[i + 1]) / total
        amps[i] = total
        amps, times = np.delete(amps, i + 1), np.delete(times, i + 1)
    if amps.size < k:
        extra = k - amps.size
        dt = max(times[-1], 1e-3) * 0.01
        amps = np.concatenate([amps[:-1], np.full(extra + 1,
                                                  amps[-1] / (extra + 1))])
        times = np.concatenate([times[:-1],
                                times[-1] + dt * np.arange(extra + 1)])
    return amps, times


def _clean(amps, times):
    """Drop vanishing impulses, merge coinciding ones and restart the
    times at 0."""
    amps = np.maximum(amps, 0.0)
    keep = amps > 1e-10 * amps.max()
    amps, times = amps[keep] / amps[keep].sum(), times[keep]
    order = np.argsort(times, kind="stable")
    amps, times = amps[order], times[order] - times[order][0]
    new = np.concatenate(([True], np.diff(times) > 1e-9 * max(times[-1],
                                                               1e-300)))
    starts = np.flatnonzero(new)
    return np.add.reduceat(amps, starts), times[starts]


def _polish(amps, times, w, z, limit, maxiter=30):
    """SLSQP on the few impulses: minimise the last time subject to
    ``V**2 <= limit**2`` at the points, amplitudes >= 0 summing to 1,
    increasing times (analytic derivatives of the phasor).  Returns the
    amplitudes and times; the caller judges them."""
    k = amps.size
    if k < 2:
        return amps, times

    def unpack(x):
        return x[:k], np.concatenate(([0.0], x[k:]))

    def ineq(x):
        a, t = unpack(x)
        return 1 - np.abs(_vibration_phasor(a, t, w, z)[0]) ** 2 / limit ** 2

    def ineq_jac(x):
        a, t = unpack(x)
        value, _, d_amps, d_times = _vibration_phasor(a, t, w, z,
                                                      parameters=True)
        conj = np.conj(value)[:, None]
        grad = np.hstack([(conj * d_amps).real, (conj * d_times[:, 1:]).real])
        return -2 * grad / limit ** 2

    order = np.zeros((max(k - 2, 0), 2 * k - 1))
    for i in range(k - 2):
        order[i, k + i], order[i, k + i + 1] = -1.0, 1.0
    sum_row = np.concatenate([np.ones(k), np.zeros(k - 1)])
    grad_obj = np.zeros(2 * k - 1)
    grad_obj[-1] = 1.0
    cons = [{"type": "ineq", "fun": ineq, "jac": ineq_jac},
            {"type": "eq", "fun": lambda x: sum_row @ x - 1,
             "jac": lambda x: sum_row[None]}]
    if k > 2:
        cons.append({"type": "ineq", "fun": lambda x: order @ x,
                     "jac": lambda x: order})
    T = float(times[-1])
    bounds = [(0.0, 1.0)] * k + [(0.0, 1.5 * T)] * (k - 1)
    x0 = np.concatenate([amps, times[1:]])
    res = minimize(lambda x: (x[-1], grad_obj), x0, jac=True,
                   method="SLSQP", bounds=bounds, constraints=cons,
                   options={"maxiter": maxiter, "ftol": 1e-11})
    a, t = unpack(res.x)
    if not np.all(np.isfinite(res.x)):
        return amps, times
    return _clean(a, t)


def _vmax(amps, times, w, z):
    return float(np.abs(_vibration_phasor(amps, times, w, z)[0]).max())


def _polish_pool(lp, amps, times):
    """Polish on the pool's points that matter (those near the tolerance
    at the start, then the pool's violators): the impulses if they hold
    ``V <= vtol (1 + 5e-7)`` at every pool point, else None."""
    w, z, limit = lp.w, lp.z, lp.limit
    V = np.abs(_vibration_phasor(amps, times, w, z)[0])
    active = V >= 0.3 * lp.vtol
    for _ in range(4):
        a, t = _polish(amps, times, w[active], z[active], limit)
        V = np.abs(_vibration_phasor(a, t, w, z)[0])
        if V.max() <= lp.vtol * (1 + 0.5 * _RTOL):
            return a, t
        for _ in range(3):
            if V.max() > 1.01 * lp.vtol:
                break
            # Nearly there (SLSQP stops at its iteration limit a little
            # outside): again from there, aiming inside by the excess.
            a, t = _polish(a, t, w[active], z[active],
                           limit * (lp.vtol / V.max()) ** 2)
            V = np.abs(_vibration_phasor(a, t, w, z)[0])
            if V.max() <= lp.vtol * (1 + 0.5 * _RTOL):
                return a, t
        more = V > limit
        if not np.any(more & ~active):
            return None
        active |= more
    return None


def _merged(lp, amps, times):
    """Merge the closest pair of impulses while the polished result
    holds the pool and is no longer (SLSQP moves two impulses together
    but cannot join them)."""
    while amps.size > 2:
        gap = np.diff(times)
        if gap.min() > 0.05 * times[-1]:
            break
        out = _polish_pool(lp, *_fit_count(amps, times, amps.size - 1))
        if out is None or out[1][-1] > times[-1] * (1 + 1e-7):
            break
        amps, times = out
    return amps, times


def _polished(lp, t, a, cap, num_impulses):
    """The impulses of the LP solution `a` on the times `t` polished (and
    close pairs merged); falls back to the LP solution itself (feasible
    at every pool point) when the polish does not hold the pool or is not
    shorter.  With `num_impulses`, that many impulses whatever the
    polish gives."""
    amps, times = _impulses(t, a)
    if amps.size > cap:
        amps, times = _fit_count(amps, times, cap)
    used = a > 1e-12
    raw = (a[used] / a[used].sum(), t[used] - t[used][0])
    if num_impulses is not None:
        amps, times = _fit_count(amps, times, num_impulses)
        out = _polish_pool(lp, amps, times)
        if out is None:
            return _polish(amps, times, lp.w, lp.z, lp.limit)
        return out
    out = _polish_pool(lp, amps, times)
    if out is None and raw[0].size <= 4 * cap:
        # From the LP's own impulses (feasible at the pool points; a few
        # dozen at most), then the close pairs merged.
        out = _polish_pool(lp, *raw)
    if out is None or out[1][-1] > raw[1][-1]:
        return raw if raw[0].size <= cap else (amps, times)
    return _merged(lp, *out)


def shortest(w, z, vtol, check, *, num_impulses=None, max_impulses=16):
    """The shortest positive filter with ``V <= vtol`` at the points
    ``(w, z)`` (flat arrays, rad/s), certified by `check`.

    ``check(amps, times)`` returns ``(worst, (w_new, z_new))``: the
    largest V of the design where it must hold, and points it violates
    (added to the pool).  Returns a dict: ``amps``, ``times`` (s),
    ``worst`` (the check's), ``violation`` (0 when ``worst <= vtol (1 +
    1e-6)``), ``rounds`` (check rounds that added points), ``nlp`` (LP
    solves), ``infeasible`` (True when the LP is infeasible at the
    largest duration searched: a certificate that no filter of at most
    that length exists on its time grid), ``T_max`` (that length, s).
    """
    w = np.asarray(w, dtype=float)
    z = np.asarray(z, dtype=float)
    # Scaled units: the slowest damped frequency is 1.
    scale = float(np.min(w * np.sqrt(1 - z ** 2)))
    lp = _GridLP(w / scale, z, vtol)
    cap = max_impulses if num_impulses is None else max(num_impulses, 2)
    # The ZV length of the slowest mode is a cheap first duration; a
    # cascade of `max_impulses` - 1 ZV shapers of it bounds the search.
    T0, T_max = np.pi, np.pi * max(max_impulses - 1, 2)
    rounds, infeasible, search = 0, False, True
    amps = times = None
    for _ in range(_MAX_ROUNDS):
        if search:
            T, t, a = _search(lp, T0, T_max)
            infeasible = T is None
            if not infeasible:
                amps, times = _polished(lp, t, a, cap, num_impulses)
            else:
                amps, times = _impulses(t, a)
                amps, times = _fit_count(amps, times, min(
                    amps.size, cap) if num_impulses is None
                    else num_impulses)
        worst, (w_new, z_new) = check(amps, times / scale)
        if worst <= vtol * (1 + _RTOL) or infeasible or w_new.size == 0:
            break
        lp.add_points(w_new / scale, z_new)
        rounds += 1
        # Polish again with the new points; search again (the LP on the
        # larger pool) only if that does not hold them.
        out = _polish_pool(lp, amps, times)
        if out is not None and (num_impulses is None
                                or out[0].size == num_impulses):
            amps, times = out
            search = False
        else:
            search, T0 = True, T
    amps, times = _clean(amps, times)
    worst = check(amps, times / scale)[0]
    return dict(amps=amps, times=times / scale, worst=worst,
                violation=max(0.0, worst - vtol * (1 + _RTOL)),
                rounds=rounds, nlp=lp.nlp, infeasible=infeasible,
                T_max=T_max / scale)
