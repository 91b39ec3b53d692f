"""Switched (bang-bang) profiles for plants with rigid-body modes.

A bang-bang profile is the piecewise-constant command

    u(t) = L_j  for  t_j <= t < t_{j+1},   t_0 = 0,  t_{k+1} = T_f,

with levels ``L_j`` inside ``|u| <= u_max`` (by default ``+u_max, -u_max,
+u_max, ...``, the time-optimal structure of paper Eqs. 8 and 20) and
``u = 0`` after the final time ``T_f``.  It is a step sequence
``u = sum_i A_i H(t - T_i)`` (steps ``L_0`` at 0, ``L_j - L_{j-1}`` at the
switch times and ``-L_k`` at ``T_f``), so the closed-form engine of
:mod:`control_shapers.residual` gives its terminal state and the analytic
gradients with respect to the switch times (Eqs. 29-33), and the minimax
machinery of :mod:`control_shapers.minimax` designs it.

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
``T_1..T_n`` and the mid-maneuver time ``T_{n+1}``; the profile is
antisymmetric about ``T_{n+1}``, which places two zeros of the time-delay
filter at the origin so that the rigid body ends at rest) or a general one
with every switch time and the final time free.
"""

import warnings

import numpy as np
from scipy.optimize import least_squares, minimize, minimize_scalar

import control as ct

from . import _validate
from .exceptions import ConvergenceWarning
from .minimax import (MinimaxResult, StepParameterization, _independent_rows,
                      _weights_for, design_report, energy_root,
                      parameter_grid, solve_minimax)
from .plant import MechanicalSystem, UncertainPlant
from .residual import ResidualEngine
from .shaper import Shaper

__all__ = ["BangBang", "BangBangResult", "bangbang_design",
           "bangbang_parameterization", "bangbang_response"]

# Relative tolerance of the level and ordering checks (rounding of
# optimizer output must not make a valid profile invalid).
_TOL = 1e-12


def _alternating(num_levels, u_max):
    """``u_max * (+1, -1, +1, ...)`` of length `num_levels`."""
    return u_max * (1.0 - 2.0 * (np.arange(num_levels) % 2))


class BangBang:
    """Piecewise-constant (bang-bang) command with switch times.

    The command is ``u(t) = levels[j]`` on ``[t_j, t_{j+1})`` with
    ``t_0 = 0``, ``t_1..t_k`` the switch times and ``t_{k+1} = t_final``;
    ``u = 0`` before 0 and from `t_final` on.

    Parameters
    ----------
    switch_times : array_like
        Switch times ``t_1 <= ... <= t_k`` in seconds, inside
        ``[0, t_final]`` (may be empty).
    t_final : float
        Final time ``T_f`` in seconds (> 0), where the command returns to
        0: the end of the maneuver.
    u_max : float
        Control bound (> 0), in the units of the plant input (e.g. N).
    levels : array_like, optional
        The ``k + 1`` control levels (units of `u_max`), each with
        ``|level| <= u_max``.  Default: the bang-bang levels ``+u_max,
        -u_max, +u_max, ...`` (Eqs. 8 and 20).
    name : str, optional
        Name used in printouts and plot legends.

    Attributes
    ----------
    switch_times : ndarray
        Read-only switch times (s).
    t_final : float
        Final time (s).
    levels : ndarray
        Read-only control levels (units of `u_max`).
    u_max : float
        The control bound.
    name : str or None

    Raises
    ------
    ValueError
        If the switch times are not finite, sorted and inside
        ``[0, t_final]``, `t_final` or `u_max` is not positive, or
        `levels` has the wrong length or leaves ``|u| <= u_max``.

    Examples
    --------
    The rigid-body time-optimal move of a unit mass by 1 (switch at 1 s):

    >>> import control_shapers as cs
    >>> profile = cs.BangBang([1.0], 2.0)
    >>> profile.levels
    array([ 1., -1.])
    >>> amplitudes, times = profile.steps()
    >>> amplitudes, times
    (array([ 1., -2.,  1.]), array([0., 1., 2.]))
    >>> profile.sample([0.0, 0.5, 1.5, 2.5])
    array([ 1.,  1., -1.,  0.])
    """

    def __init__(self, switch_times, t_final, *, u_max=1.0, levels=None,
                 name=None):
        try:
            times = np.array(switch_times, dtype=float)
        except (TypeError, ValueError):
            raise TypeError("switch_times must be an array of real numbers")
        if times.ndim > 1:
            raise ValueError("switch_times must be one-dimensional")
        times = times.reshape(-1)
        t_final = _validate.positive(t_final, "t_final")
        u_max = _validate.positive(u_max, "u_max")
        if not np.all(np.isfinite(times)):
            raise ValueError("switch_times must be finite")
        slack = _TOL * max(1.0, t_final)
        if np.any(np.diff(times) < -slack):
            raise ValueError("switch_times must be sorted (non-decreasing)")
        if times.size and (times[0] < -slack or times[-1] > t_final + slack):
            raise ValueError(f"switch_times must lie in [0, t_final] = "
                             f"[0, {t_final:g}] s, got [{times[0]:g}, "
                             f"{times[-1]:g}]")
        times = np.clip(np.maximum.accumulate(times), 0.0, t_final) \
            if times.size else times
        if levels is None:
            levels = _alternating(times.size + 1, u_max)
        else:
            try:
                levels = np.array(levels, dtype=float).reshape(-1)
            except (TypeError, ValueError):
                raise TypeError("levels must be an array of real numbers")
            if levels.size != times.size + 1:
                raise ValueError(f"levels must have len(switch_times) + 1 = "
                                 f"{times.size + 1} entries, got "
                                 f"{levels.size}")
            if not np.all(np.isfinite(levels)):
                raise ValueError("levels must be finite")
            if np.any(np.abs(levels) > u_max * (1 + 1e-9)):
                raise ValueError(f"levels must satisfy |level| <= u_max = "
                                 f"{u_max:g}, got max |level| = "
                                 f"{np.abs(levels).max():g}")
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name must be a string, got {type(name).__name__}")
        times.setflags(write=False)
        levels.setflags(write=False)
        self._switch_times = times
        self._levels = levels
        self._t_final = t_final
        self._u_max = u_max
        self._name = name

    @classmethod
    def antisymmetric(cls, switch_times, *, u_max=1.0, levels=None,
                      name=None):
        """Profile antisymmetric about the mid-maneuver time (Eq. 47).

        Parameters
        ----------
        switch_times : array_like
            ``T_1 <= ... <= T_n <= T_{n+1}`` in seconds: the switch times
            of the first half and, last, the mid-maneuver time
            ``T_{n+1}`` (> 0).  The profile has ``2 n + 1`` switches,
            ``T_1..T_n, T_{n+1}, 2 T_{n+1} - T_n, ..., 2 T_{n+1} - T_1``,
            and ends at ``T_f = 2 T_{n+1}``.
        u_max : float
            Control bound (> 0), units of the plant input.
        levels : array_like, optional
            The ``n + 1`` levels of the first half (default ``+u_max,
            -u_max, ...``); the second half is their negated mirror
            image, ``u(T_f - t) = -u(t)``.
        name : str, optional

        Returns
        -------
        BangBang

        Examples
        --------
        Eq. 50 of the paper (time-optimal floating-oscillator move):

        >>> import control_shapers as cs
        >>> profile = cs.BangBang.antisymmetric([1.0027, 2.1089])
        >>> profile.switch_times.round(4)
        array([1.0027, 2.1089, 3.2151])
        >>> profile.t_final
        4.2178
        """
        half = np.array(switch_times, dtype=float).reshape(-1)
        if half.size < 1:
            raise ValueError("switch_times must give at least the "
                             "mid-maneuver time")
        if not np.all(np.isfinite(half)):
            raise ValueError("switch_times must be finite")
        mid = half[-1]
        if not mid > 0:
            raise ValueError(f"the mid-maneuver time switch_times[-1] must "
                             f"be > 0, got {mid:g}")
        first = half[:-1]
        full = np.concatenate([first, [mid], (2 * mid - first)[::-1]])
        u_max = _validate.positive(u_max, "u_max")
        if levels is None:
            levels = _alternating(first.size + 1, u_max)
        else:
            levels = np.array(levels, dtype=float).reshape(-1)
            if levels.size != first.size + 1:
                raise ValueError(f"levels must have len(switch_times) = "
                                 f"{first.size + 1} entries (the first "
                                 f"half), got {levels.size}")
        all_levels = np.concatenate([levels, -levels[::-1]])
        return cls(full, 2 * mid, u_max=u_max, levels=all_levels, name=name)

    # -- data --------------------------------------------------------------
    @property
    def switch_times(self):
        """Switch times in seconds (read-only array)."""
        return self._switch_times

    @property
    def t_final(self):
        """Final time in seconds."""
        return self._t_final

    @property
    def duration(self):
        """Duration of the maneuver in seconds (= `t_final`)."""
        return self._t_final

    @property
    def levels(self):
        """Control levels on the ``k + 1`` intervals (read-only array)."""
        return self._levels

    @property
    def u_max(self):
        """The control bound."""
        return self._u_max

    @property
    def name(self):
        """Name of the profile (str or None)."""
        return self._name

    @property
    def num_switches(self):
        """Number of switch times k."""
        return self._switch_times.size

    def is_antisymmetric(self, rtol=1e-9):
        """True if ``u(T_f - t) = -u(t)`` (within `rtol` of `t_final`)."""
        tol = rtol * self._t_final
        return bool(np.allclose(self._switch_times,
                                self._t_final - self._switch_times[::-1],
                                rtol=0, atol=tol)
                    and np.allclose(self._levels, -self._levels[::-1],
                                    rtol=0, atol=rtol * self._u_max))

    def with_name(self, name):
        """The same profile under another name."""
        return BangBang(self._switch_times, self._t_final, u_max=self._u_max,
                        levels=self._levels, name=name)

    # -- conversions -------------------------------------------------------
    def steps(self):
        """The step sequence ``u = sum_i A_i H(t - T_i)``.

        Returns
        -------
        amplitudes : ndarray (k + 2,)
            ``L_0, L_1 - L_0, ..., L_k - L_{k-1}, -L_k`` (units of `u_max`).
        times : ndarray (k + 2,)
            ``0, t_1, ..., t_k, T_f`` in seconds.  The last step returns
            the command to 0 at the final time.
        """
        lv = self._levels
        amplitudes = np.concatenate([[lv[0]], np.diff(lv), [-lv[-1]]])
        times = np.concatenate([[0.0], self._switch_times, [self._t_final]])
        return amplitudes, times

    def to_shaper(self, *, name=None):
        """The step sequence as a :class:`~control_shapers.Shaper`.

        A unit step through the returned shaper is this profile, so
        ``shaped_response(sys, profile.to_shaper(), inputs=1.0)`` and the
        residual engine take it.  Coinciding times are merged.
        """
        amplitudes, times = self.steps()
        return Shaper(amplitudes, times, name=name or self._name)

    def sample(self, timepts):
        """The command ``u(t)`` at the times `timepts` (seconds).

        The command is right-continuous: at a switch time it has the new
        level, and it is 0 before 0 and from `t_final` on.

        Returns
        -------
        ndarray
            ``u`` (units of `u_max`), same shape as `timepts`.
        """
        t = np.asarray(timepts, dtype=float)
        edges = np.concatenate([[0.0], self._switch_times])
        index = np.searchsorted(edges, t, side="right") - 1
        values = self._levels[np.clip(index, 0, self._levels.size - 1)]
        return np.where((t < 0) | (t >= self._t_final), 0.0, values)

    # -- printing and comparison ---------------------------------------------
    def allclose(self, other, rtol=1e-9, atol=1e-12):
        """True if `other` has the same switch times, final time and
        levels within tolerance (seconds and units of `u_max`)."""
        return (isinstance(other, BangBang)
                and other.num_switches == self.num_switches
                and np.allclose(self._switch_times, other._switch_times,
                                rtol=rtol, atol=atol)
                and np.isclose(self._t_final, other._t_final, rtol=rtol,
                               atol=atol)
                and np.allclose(self._levels, other._levels, rtol=rtol,
                                atol=atol))

    def __eq__(self, other):
        if not isinstance(other, BangBang):
            return NotImplemented
        return self.allclose(other)

    __hash__ = None

    def __repr__(self):
        times = np.array2string(self._switch_times, precision=6,
                                separator=", ")
        default = np.array_equal(self._levels,
                                 _alternating(self._levels.size, self._u_max))
        extra = "" if default else ", levels=" + np.array2string(
            self._levels, precision=6, separator=", ")
        extra += f", u_max={self._u_max:g}" if self._u_max != 1 else ""
        extra += f", name={self._name!r}" if self._name is not None else ""
        return f"BangBang({times}, {self._t_final:.6g}{extra})"

    def __str__(self):
        title = self._name or "BangBang"
        lines = [f"{title}: {self.num_switches} switch(es), final time "
                 f"{self._t_final:.6g} s, |u| <= {self._u_max:g}",
                 f"{'from [s]':>12}  {'to [s]':>12}  {'level':>10}"]
        edges = np.concatenate([[0.0], self._switch_times, [self._t_final]])
        for lo, hi, lv in zip(edges[:-1], edges[1:], self._levels):
            lines.append(f"{lo:>12.6f}  {hi:>12.6f}  {lv:>10.6g}")
        return "\n".join(lines)


# -- parameterizations ---------------------------------------------------------

def bangbang_parameterization(num_switches, *, antisymmetric=True, u_max=1.0,
                              scale=1.0, max_duration=None):
    """Switch times of a bang-bang profile as a StepParameterization.

    Parameters
    ----------
    num_switches : int
        Number of switches k (>= 1; odd for `antisymmetric`).
    antisymmetric : bool
        True: the Eq. 47 parameterization, variables ``x = [T_1, ...,
        T_n, T_{n+1}] / scale`` with ``n = (k - 1) / 2`` and ``T_{n+1}``
        the mid-maneuver time; the steps are at ``0, T_1..T_n, T_{n+1},
        2 T_{n+1} - T_n, ..., 2 T_{n+1} - T_1, 2 T_{n+1}``.  False: every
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
    """The BangBang of design variables `x`."""
    amps, times = param.steps(x)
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
        self.chol = energy_root(nominal.Q[0])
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

    def cost(log_t):
        return float(param.energy(engine, base * np.exp(log_t))[0])

    logs = np.log(2.0) * np.arange(-20, 21)
    vals = np.array([cost(v) for v in logs])
    i = int(np.argmin(vals))
    res = minimize_scalar(cost, bounds=(logs[max(i - 1, 0)],
                                        logs[min(i + 1, logs.size - 1)]),
                          method="bounded", options={"xatol": 1e-10})
    # Finer scan around the optimum scale: the flexible modes make the
    # cost oscillate, so take the best of a local scan.
    scan = res.x + np.linspace(-0.3, 0.3, 121)
    vals = np.array([cost(v) for v in scan])
    j = int(np.argmin(vals))
    res = minimize_scalar(cost, bounds=(scan[max(j - 1, 0)],
                                        scan[min(j + 1, scan.size - 1)]),
                          method="bounded", options={"xatol": 1e-12})
    return base * np.exp(res.x)


class BangBangResult(MinimaxResult):
    """Result of :func:`bangbang_design` (a ``scipy.optimize.OptimizeResult``).

    Attributes
    ----------
    profile : BangBang
        The designed profile.
    shaper : Shaper
        Its step sequence (``profile.to_shaper()``).
    t_final : float
        Final time of the profile (s).
    max_cost : float
        Worst residual energy over the whole box (fine check).
    worst_parameters : dict
        Where `max_cost` is attained.
    grid : ndarray (N, nparams)
        Parameter points of the minimax (or of the cost report of a
        time-optimal design).
    costs : ndarray (N,)
        Residual energy at every grid point.
    nominal_cost : float
        Residual energy at the nominal parameters.
    equations : int
        Number of independent terminal equations imposed (0 for a minimax
        design without `zero_at_nominal`).
    constraint_violation : float
        Norm of those equations at the solution (energy units).
    initial : BangBang
        The initial guess.
    objective : str
    robust_order : int
    success, message, nit, nfev, njev, refinements, x
        As for :class:`~control_shapers.MinimaxResult`.
    """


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


def bangbang_design(plant, num_switches, *, objective="minimax",
                    target=None, zero_at_nominal=None, antisymmetric=True,
                    robust_order=0,
                    u_max=1.0, grid=None, initial=None, max_duration=None,
                    weighting=None, refine=True, tol=1e-10, maxiter=500,
                    max_refinements=10, **kwargs):
    """Time-optimal, robust time-optimal or minimax bang-bang profile.

    Designs the switch times of a bang-bang command ``|u| = u_max`` with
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
        Number of switches k (odd with `antisymmetric`: ``k = 2 n + 1``).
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
        ``shapers.grid`` = 41, or an (N, nparams) array).  For 'time' the
        grid is used only for the reported costs.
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
        'minimax', re-solve with any missed worst point added to the grid.
    tol : float
        SLSQP ``ftol``.
    maxiter : int
        Maximum optimizer iterations per solve.
    max_refinements : int
        Maximum number of grid enlargements (minimax).

    Returns
    -------
    BangBangResult
        With ``profile``, ``max_cost``, ``worst_parameters``, ``grid``,
        ``costs``, ``success``, ``message``, ``nit``, ``nfev``.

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

    The terminal equations are ``L^T d^j e / dp^j = 0`` at the nominal
    parameters, with ``e`` the terminal state error and ``Q = L L^T`` the
    nominal energy weight (so that ``||L^T e||^2 = 2 F^2``); linearly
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
    _validate.check_kwargs(kwargs)
    if not isinstance(plant, UncertainPlant):
        raise TypeError("plant must be a control_shapers.UncertainPlant")
    if target is not None:
        plant = plant.with_target(target)
    k = _validate.count(num_switches, "num_switches", minimum=1)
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
        zero_at_nominal = True
    else:
        zero_at_nominal = bool(zero_at_nominal)
        if robust_order:
            raise ct.ControlArgument(
                "robust_order applies to objective='time'; a minimax design "
                "is robust by its objective")
    if antisymmetric and k % 2 != 1:
        raise ValueError(f"num_switches must be odd for an antisymmetric "
                         f"profile (2 n + 1 switches, Eq. 47), got {k}")
    u_max = _validate.positive(u_max, "u_max")
    maxiter = _validate.count(maxiter, "maxiter")
    max_refinements = _validate.count(max_refinements, "max_refinements",
                                      minimum=0)
    weights = _weights_for(plant, weighting)
    grid_params = parameter_grid(plant, grid)
    if max_duration is not None:
        max_duration = _validate.positive(max_duration, "max_duration")
    m = (k + 1) // 2 if antisymmetric else k + 1

    if initial is not None:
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
        scale = initial.t_final
        param = bangbang_parameterization(k, antisymmetric=antisymmetric,
                                          u_max=u_max, scale=scale,
                                          max_duration=max_duration)
        x0 = _variables_of(initial, antisymmetric, scale)
    else:
        unit = bangbang_parameterization(k, antisymmetric=antisymmetric,
                                         u_max=u_max)
        y = _template(unit, plant, m)
        scale = float(unit.steps(y)[1][-1])
        param = bangbang_parameterization(k, antisymmetric=antisymmetric,
                                          u_max=u_max, scale=scale,
                                          max_duration=max_duration)
        x0 = y / scale
    nit = nfev = njev = 0

    if objective == "time":
        equations = _Equations(param, plant, robust_order)
        if initial is None:
            x0, _, n_ls = _project(equations, param, x0)
            nfev += n_ls
        if equations.select(x0) >= m:
            # The equations determine the switch times: nothing is left
            # to minimise (e.g. the 3-switch time-optimal profile).
            x, success, message = x0, True, "the terminal equations " \
                "determine the switch times"
        else:
            res = _time_optimal(param, equations, x0, tol, maxiter)
            x = res.x
            nit, nfev = nit + int(res.nit), nfev + int(res.nfev)
            njev += int(res.get("njev", 0))
            success, message = bool(res.success), str(res.message)
        info = design_report(param, plant, x, grid_params, weights, refine)
        info.pop("worst_point")
        info.update(refinements=0)
    else:
        if initial is None:
            # Start from the robust time-optimal profile of the highest
            # order that the switches determine, else from a zero of the
            # nominal terminal equations near the template.
            for order in (2, 1, 0):
                eqs = _Equations(param, plant, order)
                xs, norm, n_ls = _project(eqs, param, x0)
                nfev += n_ls
                if norm < 1e-8 and (order == 0 or eqs.select(xs) >= m):
                    x0 = xs
                    break
        equations = _Equations(param, plant, 0)
        if zero_at_nominal and initial is not None:
            x0, _, n_ls = _project(equations, param, x0)
            nfev += n_ls
        x, info = solve_minimax(param, plant, x0, grid_params, weights,
                                engine_cls=ResidualEngine,
                                zero_at_nominal=zero_at_nominal, tol=tol,
                                maxiter=maxiter, method="SLSQP",
                                refine=refine,
                                max_refinements=max_refinements)
        nit += info.pop("nit")
        nfev += info.pop("nfev")
        njev += info.pop("njev")
        success, message = info.pop("success"), info.pop("message")
        info.pop("x")
        if zero_at_nominal:
            equations.select(x)
    violation = 0.0
    count = 0
    if zero_at_nominal:
        if equations.rows is None:
            equations.select(x)
        count = int(equations.rows.size)
        violation = float(np.linalg.norm(equations.all(x)[0]))
        if violation > 1e-7:
            success = False
            message += f"; the terminal equations are not met " \
                       f"(residual {violation:.3g})"

    name = {"time": "time-optimal" if robust_order == 0 else
            f"robust time-optimal (order {robust_order})",
            "minimax": "minimax" + (" (zero at nominal)"
                                    if zero_at_nominal else "")}[objective]
    profile = _profile_from(param, x, antisymmetric, u_max, name)
    initial_profile = initial if initial is not None else \
        _profile_from(param, x0, antisymmetric, u_max, "initial")
    if not success:
        warnings.warn(f"bangbang_design did not converge: {message}",
                      ConvergenceWarning, stacklevel=2)
    return BangBangResult(profile=profile, shaper=profile.to_shaper(),
                          t_final=profile.t_final, initial=initial_profile,
                          objective=objective, robust_order=robust_order,
                          equations=count, constraint_violation=violation,
                          success=success, message=message, nit=nit,
                          nfev=nfev, njev=njev, x=x, **info)


# -- validation by simulation --------------------------------------------------

def bangbang_response(sys, profile, *, samples_per_segment=20, tail=0.0,
                      initial_state=0, return_x=None, squeeze=None):
    """Simulate a plant driven by a bang-bang profile, exactly.

    Every constant segment of the profile (and an optional tail at rest
    input after the final time) is simulated with ``ct.forced_response``
    of the plant ZOH-discretised (``ct.sample_system(sys, dt, 'zoh')``) at
    a sample time ``dt`` that divides the segment, so the switch times lie
    on the grid and the result is exact (to rounding) for any switch
    times; the segments are joined into one response.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or MechanicalSystem
        Continuous-time plant with one input (a MechanicalSystem is
        converted with ``to_ss()``; its outputs are the displacements).
    profile : BangBang
        The command.
    samples_per_segment : int
        Samples of each constant segment (>= 1).
    tail : float
        Seconds simulated after the final time with ``u = 0`` (>= 0).
    initial_state : float or array_like
        Initial state (default rest).
    return_x, squeeze : bool, optional
        As for ``ct.forced_response``.

    Returns
    -------
    control.TimeResponseData
        Increasing times (uniform within each segment, switch times and
        the final time included), outputs, states and the input (right-
        continuous: at a switch time it has the new level, and 0 at the
        end).

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> import control_shapers as cs
    >>> mass = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0)
    >>> resp = cs.bangbang_response(mass, cs.BangBang([1.0], 2.0))
    >>> np.round(resp.states[:, -1], 12) + 0.0
    array([1., 0.])
    """
    if isinstance(sys, MechanicalSystem):
        sys = sys.to_ss()
    sys = _validate.statespace(sys, "sys")
    if not sys.isctime():
        raise ValueError("sys must be a continuous-time system")
    if sys.ninputs != 1:
        raise ct.ControlDimension(f"sys must have one input, got "
                                  f"{sys.ninputs}")
    if not isinstance(profile, BangBang):
        raise TypeError("profile must be a control_shapers.BangBang")
    nseg = _validate.count(samples_per_segment, "samples_per_segment")
    tail = _validate.nonnegative(tail, "tail")
    edges = np.concatenate([[0.0], profile.switch_times, [profile.t_final]])
    levels = list(profile.levels)
    if tail > 0:
        edges = np.append(edges, profile.t_final + tail)
        levels.append(0.0)
    x = np.broadcast_to(np.asarray(initial_state, dtype=float),
                        (sys.nstates,)).copy()
    times, outs, states, inputs = [], [], [], []
    for lo, hi, lv in zip(edges[:-1], edges[1:], levels):
        if hi - lo <= 1e-14 * max(1.0, profile.t_final):
            continue
        dt = (hi - lo) / nseg
        dsys = ct.sample_system(sys, dt, "zoh", name=sys.name)
        t = np.arange(nseg + 1) * dt
        resp = ct.forced_response(dsys, t, np.full(t.size, lv), x,
                                  return_x=True, squeeze=False)
        # Keep the segment's end point only as the next segment's start
        # (the same state, with the new level: u is right-continuous).
        times.append(lo + t[:-1])
        outs.append(resp.outputs[:, :-1])
        states.append(resp.states[:, :-1])
        inputs.append(np.full((1, nseg), lv))
        x = resp.states[:, -1]
    # The last point: the end of the simulation, input 0 after T_f.
    last = np.asarray(dsys.C) @ x
    times.append([edges[-1]])
    outs.append(np.asarray(last, dtype=float).reshape(-1, 1))
    states.append(x.reshape(-1, 1))
    inputs.append(np.zeros((1, 1)))
    data = ct.TimeResponseData(
        np.concatenate(times), np.concatenate(outs, axis=1),
        np.concatenate(states, axis=1), np.concatenate(inputs, axis=1),
        sysname=sys.name, title=f"Bang-bang response of {sys.name}"
        + (f" with {profile.name}" if profile.name else ""),
        return_x=return_x, squeeze=squeeze, plot_inputs=True,
        output_labels=sys.output_labels, state_labels=sys.state_labels,
        input_labels=sys.input_labels)
    data.profile = profile
    return data
