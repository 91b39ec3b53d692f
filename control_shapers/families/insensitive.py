"""Specified-insensitivity (SI) shapers: the shortest positive shaper
with residual vibration below a tolerance over a whole band.
"""

import warnings

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from .. import _validate, config
from ..exceptions import ConvergenceWarning
from ..shapers._vibration import _vibration_phasor
from ..shapers.shaper import Shaper
from ._modal import _WN_RANGE, _hz_to_rad
from .ei import EI, ThreeHumpEI, TwoHumpEI
from .zv import ZVDn

__all__ = ["SI"]


# Points of the band (per damping value) in the SLSQP constraints, damping
# values of a damping range, and the fine check of the result.
_SI_DESIGN_NUM, _SI_ZETA_NUM = 61, 5
_SI_CHECK_NUM, _SI_CHECK_ZETA = 20001, 21
# The result must satisfy V <= vtol (1 + _SI_RTOL) on the fine check;
# the constraints aim slightly inside.
_SI_RTOL, _SI_MARGIN = 1e-6, 1e-7
_SI_MAX_REFINE = 25


class _SIProblem:
    """The SLSQP problem of :class:`SI` for `k` impulses (band centre 1).

    Variables ``x = [A_0..A_{k-1}, t_1..t_{k-1}]`` (times in units of
    1 / wc, ``t_0 = 0``); minimise ``t_{k-1}`` subject to
    ``V(w, zeta)**2 <= limit**2`` on the points, ``A_i >= 0``,
    ``sum A_i = 1`` and increasing times.
    """

    def __init__(self, k, w, zeta, limit):
        self.k, self.w, self.zeta, self.limit2 = k, w, zeta, limit ** 2

    def unpack(self, x):
        return x[:self.k], np.concatenate(([0.0], x[self.k:]))

    def vibration_ineq(self, x):
        amps, times = self.unpack(x)
        value = _vibration_phasor(amps, times, self.w, self.zeta)[0]
        return 1 - np.abs(value) ** 2 / self.limit2

    def vibration_jac(self, x):
        amps, times = self.unpack(x)
        value, _, d_amps, d_times = _vibration_phasor(
            amps, times, self.w, self.zeta, parameters=True)
        conj = np.conj(value)[:, np.newaxis]
        grad = np.hstack([(conj * d_amps).real, (conj * d_times[:, 1:]).real])
        return -2 * grad / self.limit2

    def solve(self, x0, tmax, tmin=0.0, *, maxiter=300, ftol=1e-11):
        k = self.k
        order = np.zeros((max(k - 2, 0), 2 * k - 1))
        for i in range(k - 2):
            order[i, k + i], order[i, k + i + 1] = -1.0, 1.0
        sum_row = np.concatenate([np.ones(k), np.zeros(k - 1)])
        objective_grad = np.zeros(2 * k - 1)
        objective_grad[-1] = 1.0
        cons = [{"type": "ineq", "fun": self.vibration_ineq,
                 "jac": self.vibration_jac},
                {"type": "eq", "fun": lambda x: sum_row @ x - 1,
                 "jac": lambda x: sum_row[np.newaxis]}]
        if k > 2:
            cons.append({"type": "ineq", "fun": lambda x: order @ x,
                         "jac": lambda x: order})
        bounds = [(0.0, 1.0)] * k + [(0.0, tmax)] * (k - 2) + [(tmin, tmax)]
        return minimize(lambda x: (x[-1], objective_grad), x0, jac=True,
                        method="SLSQP", bounds=bounds, constraints=cons,
                        options={"maxiter": maxiter, "ftol": ftol})


def _negative_vibration(w, amplitudes, times, zeta):
    """``-V(w, zeta)``, the objective that polishes a maximum of V."""
    return -abs(_vibration_phasor(amplitudes, times, w, zeta)[0])


def _si_check(amplitudes, times, w_band, zetas):
    """Largest V over the band (fine grid, maxima polished) and the
    (w, zeta) points where V exceeds its neighbours."""
    w_fine = np.linspace(w_band[0], w_band[1], _SI_CHECK_NUM)
    worst, points = 0.0, []
    for z in zetas:
        value = np.abs(_vibration_phasor(amplitudes, times, w_fine, z)[0])
        peaks = np.flatnonzero((value[1:-1] >= value[:-2])
                               & (value[1:-1] >= value[2:])) + 1
        peaks = np.concatenate(([0, w_fine.size - 1], peaks))
        for i in peaks:
            w_peak, v_peak = w_fine[i], value[i]
            if 0 < i < w_fine.size - 1:
                res = minimize_scalar(
                    _negative_vibration, args=(amplitudes, times, z),
                    bounds=(w_fine[i - 1], w_fine[i + 1]), method="bounded",
                    options={"xatol": 1e-12})
                if -res.fun > v_peak:
                    w_peak, v_peak = float(res.x), float(-res.fun)
            points.append((w_peak, z, v_peak))
            worst = max(worst, v_peak)
    return worst, points


def _si_starts(k, w_band, zeta_mid, vtol):
    """Starting shapers (wn = 1 units) for `k` impulses."""
    center = np.sqrt(w_band[0] * w_band[1])
    starts = [ZVDn(center, zeta_mid, num_derivatives=k - 2)]
    family = {3: EI, 4: TwoHumpEI, 5: ThreeHumpEI}.get(k)
    if family is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                unit = family(1.0, zeta_mid, vtol=vtol)
                lo, hi = unit.insensitivity(1.0, zeta_mid, vtol=vtol)
            # Scale the EI-family shaper so its band is centred on ours.
            wn = np.sqrt(w_band[0] * w_band[1] / (lo * hi))
            starts.insert(0, family(wn, zeta_mid, vtol=vtol))
        except ValueError:
            pass
    return starts


def _si_design(k, start, band, zetas, zetas_fine, vtol):
    """Solve for `k` impulses from `start`, refine, check."""
    center = np.sqrt(band[0] * band[1])
    amps0 = np.asarray(start.amplitudes, dtype=float)
    times0 = np.asarray(start.times, dtype=float)
    if amps0.size < k:      # a merged start: spread the last impulse
        extra = k - amps0.size
        amps0 = np.concatenate([amps0[:-1], np.full(extra + 1,
                                amps0[-1] / (extra + 1))])
        times0 = np.concatenate([times0[:-1], times0[-1] * (
            1 + 0.01 * np.arange(extra + 1))])
    x = np.concatenate([amps0 / amps0.sum(), times0[1:] / center])
    w_grid = np.linspace(band[0], band[1], _SI_DESIGN_NUM)
    w_pts = np.tile(w_grid, zetas.size)
    z_pts = np.repeat(zetas, w_grid.size)
    limit = vtol * (1 - _SI_MARGIN)
    tmax = 4 * max(x[-1], 2 * np.pi * k)
    for _ in range(_SI_MAX_REFINE):
        problem = _SIProblem(k, w_pts, z_pts, limit)
        # Shorten by at most 25 % per solve (a trust region on the
        # duration): a long jump from a start far inside the
        # constraints lands where their linearisation is useless.
        for _ in range(40):
            tmin = 0.75 * x[-1]
            res = problem.solve(x, tmax, tmin)
            step_ok = np.min(problem.vibration_ineq(res.x)) > -1e-6
            if not step_ok:
                break
            shrinking = res.x[-1] <= tmin * (1 + 1e-9) + 1e-12
            x = res.x
            if not shrinking:
                break
        if not step_ok:
            x = res.x if np.min(problem.vibration_ineq(x)) < -1e-6 \
                else x
        amps, times = problem.unpack(x)
        amps = np.maximum(amps, 0.0)
        amps = amps / amps.sum()
        worst, points = _si_check(amps, times, band, zetas_fine)
        if worst <= vtol * (1 + _SI_RTOL):
            break
        bad = sorted([(v, w, z) for w, z, v in points if v > limit],
                     reverse=True)[:8]
        bad = [(w, z) for _, w, z in bad]
        w_pts = np.concatenate([w_pts, [w for w, _ in bad]])
        z_pts = np.concatenate([z_pts, [z for _, z in bad]])
    keep = amps > 1e-12
    amps, times = amps[keep] / amps[keep].sum(), times[keep]
    times = times - times[0]
    worst = _si_check(amps, times, band, zetas_fine)[0]
    violation = max(0.0, worst - vtol * (1 + _SI_RTOL))
    return violation, float(times[-1]), amps, times, worst


def _si_dampings(zeta):
    """The damping of an SI design: the value kept (float or pair), the
    damping ratios of the constraints and those of the fine check."""
    if np.ndim(zeta) == 0:
        zeta_value = _validate.damping_ratio(zeta)
        zetas = np.array([zeta_value])
        return zeta_value, zetas, zetas
    zlo, zhi = _validate.interval(zeta, "zeta", closed=True)
    zeta_value = (_validate.damping_ratio(zlo, "zeta[0]"),
                  _validate.damping_ratio(zhi, "zeta[1]"))
    return (zeta_value, np.linspace(zlo, zhi, _SI_ZETA_NUM),
            np.linspace(zlo, zhi, _SI_CHECK_ZETA))


def _shortest_insensitive(band, zetas, zetas_fine, vtol, counts):
    """The search of :class:`SI` over the numbers of impulses `counts`.

    `band` is normalised to its geometric centre 1 (times come back in
    units of 1 / centre).  For each ``k`` in `counts` the best design over
    the starts of :func:`_si_starts` is kept; the search stops once a
    design is feasible and one more impulse no longer shortens it by
    0.1 %.  Returns ``(violation, amplitudes, times, worst)`` of the best
    design: ``violation`` 0 when ``max V <= vtol (1 + 1e-6)``, ``worst``
    the largest ``V`` of the fine check.
    """
    zeta_mid = float(np.mean(zetas))
    best = None         # (violation, duration, amplitudes, times, worst)
    feasible_k = None
    for k in counts:
        found = None
        for start in _si_starts(k, band, zeta_mid, vtol):
            design = _si_design(k, start, band, zetas, zetas_fine, vtol)
            if found is None or design[:2] < found[:2]:
                found = design
        if best is None or found[:2] < best[:2]:
            improved = (best is None or best[0] > 0
                        or found[1] < best[1] * (1 - 1e-3))
            best = found
        else:
            improved = False
        if found[0] == 0 and feasible_k is None:
            feasible_k = k
        # Stop once feasible and one more impulse no longer helps.
        if feasible_k is not None and (k > feasible_k and not improved):
            break
    violation, _, amplitudes, times, worst = best
    return violation, amplitudes, times, worst


class SI(Shaper):
    r"""Specified-insensitivity (SI) shaper: shortest positive shaper with
    ``V <= vtol`` over a whole frequency band.

    The band is in rad/s (undamped natural frequencies); for a band in
    hertz use ``SI.from_hz((f_low, f_high), ...)``.

    Finds the impulse amplitudes (>= 0, summing to 1) and times that
    minimise the duration subject to the residual vibration
    ``V(w, zeta) <= vtol`` for every undamped natural frequency ``w`` in
    `wn_range` (and every damping ratio in `zeta` if a range is given).
    The number of impulses is chosen too: from 2 up, until a design is
    feasible (and then more while that shortens it).

    Parameters
    ----------
    wn_range : (float, float)
        The band ``(low, high)`` of undamped natural frequencies, rad/s
        ``0 < low < high`` (for a band in hertz, use :meth:`from_hz`).
    zeta : float or (float, float), optional
        Damping ratio of the mode in [0, 1), or a range ``(low, high)``
        of damping ratios the tolerance must hold over.  Default 0.
    vtol : float, optional
        Tolerable residual vibration ratio, in [0.001, 1); default
        ``ct.config.defaults['shapers.vtol']`` (0.05).
    num_impulses : int, optional
        Use exactly this many impulses (>= 2) instead of choosing.
    max_impulses : int, optional
        Largest number of impulses tried, default
        ``ct.config.defaults['shapers.max_impulses']`` (16).
    name : str, optional
        Name for printouts and legends; default ``'SI'``.

    Attributes
    ----------
    wn_range : tuple of float
        The band in rad/s.
    zeta : float or tuple of float
        The damping ratio or range.
    vtol : float
        The tolerance.
    max_vibration : float
        Largest residual vibration over the band on the fine check
        (<= ``vtol * (1 + 1e-6)`` for a successful design).
    success : bool
        Whether the tolerance is met.

    Warns
    -----
    ConvergenceWarning
        If no design with at most `max_impulses` impulses meets the
        tolerance; the least violating design is returned.

    Raises
    ------
    ValueError
        If an argument is out of range.

    Notes
    -----
    The residual vibration is that of :meth:`Shaper.residual_vibration`
    (the damping ratio held fixed while the undamped natural frequency
    varies), evaluated in closed form.  For each number of impulses ``k``
    the problem :math:`\min T_{k-1}` subject to ``V**2 <= vtol**2`` on 61
    frequencies of the band (times 5 damping ratios for a range) is
    solved with SLSQP and analytic gradients of ``V**2`` (the derivatives
    of the residual phasor with respect to ``A_i`` and ``T_i`` are
    closed-form), from the ZV-D^(k-2) shaper at the band's geometric
    centre and from the EI-family member with ``k`` impulses scaled to the
    band.  The result is then checked on 20001 frequencies (times 21
    damping ratios), every local maximum polished by Brent's method, and
    the worst points are added to the constraints and the problem solved
    again until ``max V <= vtol (1 + 1e-6)``.  SLSQP finds a local
    minimum; the returned design is the shortest over the starts and the
    numbers of impulses tried, which is never longer than the EI-family
    member scaled to meet the same band (a start).

    Examples
    --------
    A shaper for a mode anywhere between 0.8 and 1.2 Hz:

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> si = cs.SI.from_hz((0.8, 1.2), vtol=0.05)
    >>> si.success, len(si)
    (True, 4)
    >>> wn = 2 * np.pi * np.array([0.8, 1.0, 1.2])
    >>> bool(si.residual_vibration(wn).max() <= 0.05 * (1 + 1e-6))
    True
    """

    def __init__(self, wn_range, zeta=0.0, *, vtol=None, num_impulses=None,
                 max_impulses=None, name=None):
        low, high = _validate.interval(wn_range, "wn_range", positive=True)
        if not (_WN_RANGE[0] <= low and high <= _WN_RANGE[1]):
            raise ValueError(
                f"wn_range must lie in [{_WN_RANGE[0]:g}, {_WN_RANGE[1]:g}] "
                f"rad/s, got {(low, high)}")
        zeta_value, zetas, zetas_fine = _si_dampings(zeta)
        vtol = _validate.tolerance(config._get("vtol", vtol), design=True)
        max_impulses = _validate.count(
            config._get("max_impulses", max_impulses),
            "max_impulses" if max_impulses is not None
            else "shapers.max_impulses", minimum=2)
        if num_impulses is not None:
            num_impulses = _validate.count(num_impulses, "num_impulses",
                                           minimum=2)
            counts = [num_impulses]
        else:
            counts = list(range(2, max_impulses + 1))
        center = np.sqrt(low * high)
        violation, amplitudes, times, worst = _shortest_insensitive(
            (low / center, high / center), zetas, zetas_fine, vtol, counts)
        super().__init__(amplitudes, times / center,
                         name="SI" if name is None else name)
        self._wn_range = (low, high)
        self._zeta = zeta_value
        self._vtol = vtol
        self._max_vibration = worst
        self._success = violation == 0
        if not self._success:
            warnings.warn(
                f"SI found no shaper with at most {counts[-1]} impulses "
                f"meeting vtol={vtol:g} over the band (max V = "
                f"{worst:.4g}); returning the least violating design",
                ConvergenceWarning, stacklevel=2)

    @classmethod
    def from_hz(cls, fn_range, *args, **kwargs):
        """Design an SI shaper for a band of natural frequencies in hertz.

        ``SI.from_hz((f_low, f_high), ...)`` is ``SI((2 pi f_low, 2 pi
        f_high), ...)``: the constructor takes the band in rad/s.

        Parameters
        ----------
        fn_range : (float, float)
            The band ``(low, high)`` of undamped natural frequencies in
            hertz, ``0 < low < high``.
        *args, **kwargs
            The constructor's other arguments (``zeta``, ``vtol``,
            ``num_impulses``, ``name``, ...).

        Returns
        -------
        SI
            The shaper; its :attr:`wn_range` is in rad/s.

        Examples
        --------
        >>> import control_shapers as cs
        >>> si = cs.SI.from_hz((0.8, 1.2))
        >>> [round(w, 4) for w in si.wn_range]
        [5.0265, 7.5398]
        """
        _validate.check_kwargs(kwargs, cls)
        low, high = _validate.interval(fn_range, "fn_range", positive=True)
        return cls((_hz_to_rad(low, "fn_range[0]"),
                    _hz_to_rad(high, "fn_range[1]")), *args, **kwargs)

    @property
    def wn_range(self):
        """The band ``(low, high)`` of undamped natural frequencies, rad/s."""
        return self._wn_range

    @property
    def zeta(self):
        """Damping ratio (float) or damping range (tuple) of the design."""
        return self._zeta

    @property
    def vtol(self):
        """Tolerable residual vibration ratio over the band."""
        return self._vtol

    @property
    def max_vibration(self):
        """Largest residual vibration ratio over the band (fine check)."""
        return self._max_vibration

    @property
    def success(self):
        """True if ``max_vibration <= vtol * (1 + 1e-6)``."""
        return self._success
