"""Specified-insensitivity (SI) shapers: the shortest positive shaper
with residual vibration below a tolerance over a whole band.
"""


import numpy as np
from scipy.optimize import minimize_scalar

from .. import _validate, config
from .._threads import single_blas_thread
from ..exceptions import ConvergenceWarning, _warn
from ..shapers._vibration import _vibration_phasor
from ..shapers.shaper import Shaper
from . import _shortest_lp
from ._modal import _WN_RANGE, _hz_to_rad

__all__ = ["SI"]


# Points of the band (per damping value) in the design pool and damping
# values of a damping range; damping values of the check.
_SI_DESIGN_NUM, _SI_ZETA_NUM = 121, 5
_SI_CHECK_ZETA = 21
# The check samples V(w) at _SI_CHECK_PER_PERIOD points per period of its
# fastest oscillation in w (2 pi / T), between _SI_CHECK_MIN and
# _SI_CHECK_MAX points, and polishes every local maximum near vtol.
_SI_CHECK_PER_PERIOD, _SI_CHECK_MIN, _SI_CHECK_MAX = 16, 201, 20001
# The result must satisfy V <= vtol (1 + _SI_RTOL) on the check; the
# constraints aim slightly inside.
_SI_RTOL, _SI_MARGIN = _shortest_lp._RTOL, _shortest_lp._MARGIN


def _negative_vibration(w, amplitudes, times, zeta):
    """``-V(w, zeta)``, the objective that polishes a maximum of V."""
    return -abs(_vibration_phasor(amplitudes, times, w, zeta)[0])


def _check_num(w_band, duration):
    """Frequencies of the check: enough per period of V(w)."""
    span = (w_band[1] - w_band[0]) * max(duration, 0.0) / (2 * np.pi)
    return int(np.clip(np.ceil(_SI_CHECK_PER_PERIOD * span) + 1,
                       _SI_CHECK_MIN, _SI_CHECK_MAX))


def _si_check(amplitudes, times, w_band, zetas, vtol=None):
    """Largest V over the band (a grid sized to the duration, the local
    maxima polished) and the (w, zeta, V) of the local maxima; with
    `vtol`, only maxima above 0.9 vtol are polished (a grid of 16 points
    per period is within about 2 % of a maximum)."""
    w_fine = np.linspace(w_band[0], w_band[1],
                         _check_num(w_band, times[-1]))
    value = np.abs(_vibration_phasor(amplitudes, times, w_fine[None, :],
                                     np.asarray(zetas)[:, None])[0])
    worst, points = 0.0, []
    for z, row in zip(zetas, value):
        peaks = np.flatnonzero((row[1:-1] >= row[:-2])
                               & (row[1:-1] >= row[2:])) + 1
        for i in np.concatenate(([0, w_fine.size - 1], peaks)):
            w_peak, v_peak = w_fine[i], row[i]
            if 0 < i < w_fine.size - 1 and (vtol is None
                                            or v_peak > 0.9 * vtol):
                res = minimize_scalar(
                    _negative_vibration, args=(amplitudes, times, z),
                    bounds=(w_fine[i - 1], w_fine[i + 1]), method="bounded",
                    options={"xatol": 1e-12})
                if -res.fun > v_peak:
                    w_peak, v_peak = float(res.x), float(-res.fun)
            points.append((w_peak, z, v_peak))
            worst = max(worst, v_peak)
    return worst, points


# Small LPs and phasor sums: one BLAS thread (threads cost more than
# they save on such matrices).
@single_blas_thread
def _shortest_insensitive(band, zetas, zetas_fine, vtol, counts):
    r"""The shortest-filter solve of :class:`SI` (the LP of
    :mod:`._shortest_lp`) on the band normalised to its geometric centre
    1 (times come back in units of 1 / centre).

    `counts` are the numbers of impulses allowed: one value fixes it,
    else the largest is the cap.  Returns ``(violation, amplitudes,
    times, worst, infeasible)``: ``violation`` 0 when :math:`\max V \le
    \mathrm{vtol} (1 + 10^{-6})` on the check, ``worst`` the check's largest ``V``,
    ``infeasible`` True when the LP proves that no positive filter of at
    most the searched length exists.
    """
    w_grid = np.linspace(band[0], band[1], _SI_DESIGN_NUM)
    w_pts = np.tile(w_grid, zetas.size)
    z_pts = np.repeat(zetas, w_grid.size)

    def check(amps, times):
        worst, points = _si_check(amps, times, band, zetas_fine, vtol)
        bad = sorted([(v, w, z) for w, z, v in points
                      if v > vtol * (1 - _SI_MARGIN)], reverse=True)[:8]
        return worst, (np.array([w for _, w, _ in bad]),
                       np.array([z for _, _, z in bad]))

    out = _shortest_lp.shortest(
        w_pts, z_pts, vtol, check,
        num_impulses=counts[0] if len(counts) == 1 else None,
        max_impulses=counts[-1])
    return (out["violation"], out["amps"], out["times"], out["worst"],
            out["infeasible"])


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


class SI(Shaper):
    r"""Specified-insensitivity (SI) shaper: shortest positive shaper with
    ``V <= vtol`` over a whole frequency band.

    The band is in rad/s (undamped natural frequencies); for a band in
    hertz use ``SI.from_hz((f_low, f_high), ...)``.

    Finds the impulse amplitudes (>= 0, summing to 1) and times that
    minimise the duration subject to the residual vibration
    ``V(w, zeta) <= vtol`` for every undamped natural frequency ``w`` in
    `wn_range` (and every damping ratio in `zeta` if a range is given).
    The number of impulses is chosen too: those of the shortest filter
    (at most `max_impulses`).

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
        Largest number of impulses, default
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
    varies), evaluated in closed form.  For a duration ``T`` and impulses
    on a time grid of ``[0, T]``, positive amplitudes with ``V <= vtol``
    at 121 frequencies of the band (times 5 damping ratios for a range)
    are a linear program: each :math:`|P| \le v_\mathrm{tol}` is the
    intersection of the half-planes
    :math:`\mathrm{Re}(P e^{-j\theta}) \le v_\mathrm{tol}`, added as
    cutting planes where the solution violates them (HiGHS).  The duration is searched
    from the ZV length of the band's low end (bracketing, then regula
    falsi); the impulses the shortest feasible LP uses are polished with
    SLSQP (their times and amplitudes free, analytic derivatives).  The
    result is checked on a grid of the band sized to its duration (16
    points per period of ``V(w)``, at least 201, times 21 damping ratios
    for a range), every local maximum near the tolerance polished by
    Brent's method; the points that fail are added and the problem solved
    again until :math:`\max V \le \mathrm{vtol} (1 + 10^{-6})`.  The LP is global on its
    time grid, so the duration is the shortest of that grid up to the
    polish; the search is bounded by ``max_impulses - 1`` times the ZV
    length of the low end (a design is refused with a warning only when
    the LP is infeasible there, or the check fails).  The number of
    impulses is the LP's (at most `max_impulses`).

    The work is bounded for every accepted input: at most 12
    certification rounds, each a duration search of at most about 50 LP
    solves (each at most 40 cutting-plane rounds on at most 600 grid
    times) and a few SLSQP polishes of at most 30 iterations.  A
    tolerance below 0.001 is refused up front (``ValueError``): the
    filters it needs grow long and many-impulsed, beyond what the
    fixed-size time grid and the check are sized to certify.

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
        violation, amplitudes, times, worst, infeasible = \
            _shortest_insensitive((low / center, high / center), zetas,
                                  zetas_fine, vtol, counts)
        super().__init__(amplitudes, times / center,
                         name="SI" if name is None else name)
        self._wn_range = (low, high)
        self._zeta = zeta_value
        self._vtol = vtol
        self._max_vibration = worst
        self._success = violation == 0
        if not self._success:
            why = ("the LP is infeasible at the longest duration searched"
                   if infeasible else "the certification check fails")
            _warn(
                f"SI found no shaper with at most {counts[-1]} impulses "
                f"meeting vtol={vtol:g} over the band (max V = "
                f"{worst:.4g}; {why}); returning the least violating "
                "design", ConvergenceWarning)

    @classmethod
    def from_hz(cls, fn_range, *args, **kwargs):
        """Design an SI shaper for a band of natural frequencies in hertz.

        ``SI.from_hz((f_low, f_high), ...)`` is
        ``SI((2 * np.pi * f_low, 2 * np.pi * f_high), ...)``: the constructor takes the
        band in rad/s.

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
