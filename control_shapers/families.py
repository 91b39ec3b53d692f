"""The classic input-shaper families, designed for one vibration mode.

Every class here is a :class:`~control_shapers.Shaper` whose constructor
designs it for a mode with undamped natural frequency ``wn`` (rad/s, or
hertz with ``Hz=True``) and damping ratio ``zeta``:

* pole cancellation: :class:`ZV`, :class:`ZVD`, :class:`ZVDD`,
  :class:`ZVDDD`, the general :class:`ZVDn`, the Singh-Vadali
  :class:`TimeDelayFilter` and the shorter :class:`MZV`;
* extra insensitive: :class:`EI`, :class:`TwoHumpEI`,
  :class:`ThreeHumpEI`, defined by exact residual-vibration conditions
  solved numerically (no curve fits).
* specified insensitivity: :class:`SI`, the shortest positive shaper
  with ``V <= vtol`` over a whole band (optionally a damping range);
* unity-magnitude (negative) shapers for on-off actuators: :class:`UMZV`,
  :class:`UMZVD`;
* multi-mode time-delay filters cancelling several pole pairs
  (paper Eqs. 6-7): :func:`from_poles`, returning a
  :class:`MultiModeFilter`.

:func:`from_plant` (also ``ZV.from_plant`` etc.) designs a shaper for a
mode of a python-control system found with ``ct.damp``.

All shapers have amplitudes summing to 1 and their first impulse at 0 s.
"""

import functools
import warnings

import numpy as np
from scipy.optimize import root

import control as ct

from . import _validate
from . import config
from .exceptions import ConvergenceWarning
from ._modes import SAME_MODE_RTOL, oscillatory_poles
from .shaper import Shaper, _vibration_phasor

__all__ = ["ZV", "ZVD", "ZVDD", "ZVDDD", "ZVDn", "MZV", "TimeDelayFilter",
           "EI", "TwoHumpEI", "ThreeHumpEI", "from_plant", "UMZV", "UMZVD",
           "SI", "from_poles", "MultiModeFilter"]


def _damped_half_period_and_ratio(wn, zeta):
    """Half the damped period ``pi / wd`` (s) and the decay over it.

    The ratio ``K = exp(-zeta pi / sqrt(1 - zeta**2))`` is how much the
    mode's free vibration shrinks in half a damped period.
    """
    root_1mz2 = np.sqrt(1 - zeta ** 2)
    return np.pi / (wn * root_1mz2), np.exp(-zeta * np.pi / root_1mz2)


class _ModalShaper(Shaper):
    """A shaper designed for one mode; holds its design parameters."""

    def __init__(self, amplitudes, times, wn, zeta, *, name):
        super().__init__(amplitudes, times, name=name)
        self._wn = wn
        self._zeta = zeta
        self._zeros_at = np.array(
            [complex(-zeta * wn, wn * np.sqrt(1 - zeta ** 2))])

    @property
    def wn(self):
        """Undamped natural frequency of the design mode, rad/s."""
        return self._wn

    @property
    def zeta(self):
        """Damping ratio of the design mode."""
        return self._zeta

    @classmethod
    def from_plant(cls, sys, mode=0, **kwargs):
        """Design this shaper for an underdamped mode of `sys`.

        Same as ``from_plant(sys, shaper=cls, mode=mode, **kwargs)``; see
        :func:`from_plant`.
        """
        return from_plant(sys, shaper=cls, mode=mode, **kwargs)


# -- pole cancellation (ZV family, time-delay filters) ----------------------

class ZVDn(_ModalShaper):
    """Zero-vibration shaper with `n` zero derivatives (ZV-D^n).

    The ``n + 1``-fold cascade of :class:`ZV`: residual vibration and its
    first `n` derivatives with respect to the frequency vanish at the
    design mode.  Amplitudes ``binom(n+1, i) K**i`` (normalised to sum 1)
    at times ``i Td / 2``, ``i = 0 .. n+1``, with
    ``K = exp(-zeta pi / sqrt(1 - zeta**2))``.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    n : int, optional
        Number of zero derivatives, >= 0 (0 gives :class:`ZV`).  Default 1.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'ZVD^n'``-style.

    Attributes
    ----------
    wn : float
        Undamped natural frequency, rad/s.
    zeta : float
        Damping ratio.
    n : int
        Number of zero derivatives.

    Notes
    -----
    ``Td = 2 pi / wd`` is the damped period, ``wd = wn sqrt(1 - zeta**2)``
    the damped natural frequency; the duration is ``(n + 1) Td / 2``.

    Examples
    --------
    >>> import control_shapers as cs
    >>> zvdd = cs.ZVDn(1.0, n=2)
    >>> zvdd.amplitudes
    array([0.125, 0.375, 0.375, 0.125])
    >>> zvdd == cs.ZV(1.0) ** 3
    True
    """

    def __init__(self, wn, zeta=0.0, n=1, *, Hz=False, name=None):
        wn = _validate.natural_frequency(wn, Hz)
        zeta = _validate.damping_ratio(zeta)
        n = _validate.count(n, "n", minimum=0)
        half_period, ratio = _damped_half_period_and_ratio(wn, zeta)
        index = np.arange(n + 2)
        # Binomial coefficients C(n+1, i), exact in floating point.
        binomial = np.ones(n + 2)
        for i in range(1, n + 2):
            binomial[i] = binomial[i - 1] * (n + 2 - i) / i
        weights = binomial * ratio ** index
        default = "ZV" if n == 0 else "ZV" + "D" * n if n <= 3 else f"ZVD^{n}"
        super().__init__(weights / weights.sum(), index * half_period, wn,
                         zeta, name=default if name is None else name)
        self._n = n

    @property
    def n(self):
        """Number of zero derivatives of the residual vibration."""
        return self._n


class ZV(ZVDn):
    """Zero-vibration (ZV) shaper: two impulses half a damped period apart.

    Amplitudes ``[1, K] / (1 + K)`` with
    ``K = exp(-zeta pi / sqrt(1 - zeta**2))`` at times ``[0, Td / 2]``,
    ``Td = 2 pi / wd`` the damped period, ``wd = wn sqrt(1 - zeta**2)``.
    The residual vibration of the design mode is zero.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'ZV'``.

    See Also
    --------
    TimeDelayFilter : the same filter as Singh and Vadali derive it.

    Examples
    --------
    The nonrobust filter of Singh's spring-mass-dashpot example
    (``wn = 1`` rad/s, ``zeta = 0.1``), Eq. (39):
    ``0.5783 + 0.4217 exp(-3.1574 s)``.

    >>> import control_shapers as cs
    >>> zv = cs.ZV(1.0, 0.1)
    >>> zv.amplitudes.round(4), zv.times.round(4)
    (array([0.5783, 0.4217]), array([0.    , 3.1574]))
    """

    def __init__(self, wn, zeta=0.0, *, Hz=False, name=None):
        super().__init__(wn, zeta, n=0, Hz=Hz, name=name)


class ZVD(ZVDn):
    """ZVD shaper: three impulses, zero vibration and zero slope.

    Equal to ``ZV(wn, zeta) ** 2``: amplitudes ``[1, 2K, K**2]``
    normalised, at times ``[0, Td/2, Td]`` (``Td`` damped period); see
    :class:`ZVDn`.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'ZVD'``.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ZVD(1.0).amplitudes
    array([0.25, 0.5 , 0.25])
    """

    def __init__(self, wn, zeta=0.0, *, Hz=False, name=None):
        super().__init__(wn, zeta, n=1, Hz=Hz, name=name)


class ZVDD(ZVDn):
    """ZVDD shaper: four impulses, ``ZV(wn, zeta) ** 3``; see :class:`ZVDn`.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'ZVDD'``.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ZVDD(1.0, Hz=True).duration
    1.5
    """

    def __init__(self, wn, zeta=0.0, *, Hz=False, name=None):
        super().__init__(wn, zeta, n=2, Hz=Hz, name=name)


class ZVDDD(ZVDn):
    """ZVDDD shaper: five impulses, ``ZV(wn, zeta) ** 4``; see :class:`ZVDn`.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'ZVDDD'``.

    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ZVDDD(1.0).amplitudes * 16
    array([1., 4., 6., 4., 1.])
    """

    def __init__(self, wn, zeta=0.0, *, Hz=False, name=None):
        super().__init__(wn, zeta, n=3, Hz=Hz, name=name)


class TimeDelayFilter(ZVDn):
    """Singh-Vadali time-delay filter and its `order`-fold cascade.

    The single filter (paper Eqs. 1-5) cancels the mode's poles
    ``s = -zeta wn +- j wn sqrt(1 - zeta**2)``:

    ``(A0 + exp(-s T)) / (A0 + 1)``, ``A0 = exp(zeta pi / sqrt(1 - zeta**2))``,
    ``T = pi / (wn sqrt(1 - zeta**2))`` (half the damped period).

    ``order`` cascaded copies are the robust filter (``order=2``: zero
    residual vibration and zero derivative, paper Eq. 40).  The filter of
    order ``m`` equals ``ZVDn(wn, zeta, n=m-1)``.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    order : int, optional
        Number of cascaded single filters, >= 1.  Default 1.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'TDF'`` or
        ``'TDF^order'``.

    Attributes
    ----------
    wn : float
        Undamped natural frequency, rad/s.
    zeta : float
        Damping ratio.
    delay : float
        The single filter's delay ``T`` in seconds.
    order : int
        Number of cascaded single filters.

    Notes
    -----
    The paper prints Eq. (40) as ``0.3344 + 0.4877 exp(-3.1574 s) +
    0.1788 exp(-6.3148 s)``; those amplitudes sum to 1.0009.  The exact
    cascade of Eq. (39) with itself has last amplitude
    ``0.4217**2 = 0.1778`` (0.17783), which is what this class returns.

    Examples
    --------
    >>> import control_shapers as cs
    >>> tdf = cs.TimeDelayFilter(1.0, 0.1, order=2)
    >>> tdf.amplitudes.round(4), tdf.times.round(4)
    (array([0.3344, 0.4877, 0.1778]), array([0.    , 3.1574, 6.3148]))
    >>> tdf.cascade(2).order
    4
    """

    def __init__(self, wn, zeta=0.0, *, order=1, Hz=False, name=None):
        order = _validate.count(order, "order", minimum=1)
        default = "TDF" if order == 1 else f"TDF^{order}"
        super().__init__(wn, zeta, n=order - 1, Hz=Hz,
                         name=default if name is None else name)
        self._order = order
        self._delay, _ = _damped_half_period_and_ratio(self.wn, self.zeta)

    @property
    def delay(self):
        """Delay ``T`` of the single filter in seconds (half damped period)."""
        return self._delay

    @property
    def order(self):
        """Number of cascaded single filters."""
        return self._order

    def cascade(self, n):
        """Return `n` copies of this filter in cascade.

        Parameters
        ----------
        n : int
            Number of copies, >= 1.

        Returns
        -------
        TimeDelayFilter
            The filter of order ``n * self.order`` for the same mode.
        """
        n = _validate.count(n, "n", minimum=1)
        return TimeDelayFilter(self.wn, self.zeta, order=n * self.order)


class MZV(_ModalShaper):
    """Modified zero-vibration (MZV) shaper: impulses 3/8 damped period apart.

    Three impulses at times ``[0, 3 Td / 8, 3 Td / 4]`` (``Td = 2 pi / wd``
    damped period, ``wd = wn sqrt(1 - zeta**2)``), shorter than ZVD's
    ``Td``.  Amplitudes ``[1 - 1/sqrt2, sqrt2 - 1, 1 - 1/sqrt2]`` weighted
    by ``K**0, K**1, K**2`` with ``K = exp(-0.75 zeta pi / sqrt(1 -
    zeta**2))`` and normalised, which makes the residual vibration of the
    design mode exactly zero at any damping.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 1).  Default 0.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'MZV'``.

    Notes
    -----
    ``K`` is the decay of the free vibration over one impulse spacing
    ``3 Td / 8``; the weights make the decay-compensated impulse vectors
    those of the undamped shaper, whose phasors ``3 pi / 4`` apart sum
    to zero.

    Examples
    --------
    >>> import control_shapers as cs
    >>> mzv = cs.MZV(1.0)
    >>> mzv.amplitudes.round(4), mzv.times.round(4)
    (array([0.2929, 0.4142, 0.2929]), array([0.    , 2.3562, 4.7124]))
    """

    def __init__(self, wn, zeta=0.0, *, Hz=False, name=None):
        wn = _validate.natural_frequency(wn, Hz)
        zeta = _validate.damping_ratio(zeta)
        half_period, _ = _damped_half_period_and_ratio(wn, zeta)
        ratio = np.exp(-0.75 * zeta * np.pi / np.sqrt(1 - zeta ** 2))
        undamped = np.array([1 - 1 / np.sqrt(2), np.sqrt(2) - 1,
                             1 - 1 / np.sqrt(2)])
        weights = undamped * ratio ** np.arange(3)
        times = np.array([0.0, 0.75, 1.5]) * half_period
        super().__init__(weights / weights.sum(), times, wn, zeta,
                         name="MZV" if name is None else name)


# -- extra-insensitive family ------------------------------------------------

# The undamped closed forms (times in periods 2 pi / wn) and the pattern of
# residual-vibration features, by increasing frequency, that define each
# shaper: 'Z' an exact zero, 'H' a hump (local maximum) of exactly vtol.
# ``pinned`` is the feature at the design frequency wn.
def _ei_undamped(vtol):
    return ([(1 + vtol) / 4, (1 - vtol) / 2, (1 + vtol) / 4], [0, 0.5, 1])


def _two_hump_undamped(vtol):
    x = (vtol ** 2 * (np.sqrt(1 - vtol ** 2) + 1)) ** (1 / 3)
    a1 = (3 * x ** 2 + 2 * x + 3 * vtol ** 2) / (16 * x)
    return [a1, 0.5 - a1, 0.5 - a1, a1], [0, 0.5, 1, 1.5]


def _three_hump_undamped(vtol):
    a1 = (1 + 3 * vtol + 2 * np.sqrt(2 * vtol * (vtol + 1))) / 16
    a2 = (1 - vtol) / 4
    return [a1, a2, 1 - 2 * (a1 + a2), a2, a1], [0, 0.5, 1, 1.5, 2]


_EI_KINDS = {
    # kind: (undamped closed form, features, pinned index, max zeta)
    "EI": (_ei_undamped, "ZHZ", 1, 0.5),
    "TwoHumpEI": (_two_hump_undamped, "ZHZHZ", 2, 0.4),
    "ThreeHumpEI": (_three_hump_undamped, "ZHZHZHZ", 3, 0.3),
}

# Beyond these dampings the outermost upper zero of a kind stops being
# imposed: it runs off to high frequency (the last two impulses merge into
# a pair that cancels there) and has no solution a little further on.  In
# its place the last impulse spacing ``T_n - T_{n-1}`` is held at its value
# at the switch, which keeps the system square and the design continuous.
_EI_SWITCH = {"ThreeHumpEI": 0.25}

# Largest continuation step in zeta and the smallest before giving up.
_MAX_STEP, _MIN_STEP = 0.05, 1e-4
# Residual of the design equations accepted as a solution.
_SOLVE_TOL = 1e-11


class _EIProblem:
    """Design equations of one EI-family shaper, normalised to wn = 1.

    Unknowns ``x``: the amplitudes but the last (which makes the sum 1),
    the times but the first (0), then the frequencies of the features
    other than the pinned one.  Times are in units of 1/wn, frequencies
    in units of wn.

    After :meth:`switch` (kinds in ``_EI_SWITCH``, dampings above the
    switch) the last feature, the outermost upper zero, is dropped with
    its frequency, and the last equation instead holds the last impulse
    spacing at ``last_spacing``.
    """

    switch_zeta = None      # no switch (subclasses and kinds without one)

    def __init__(self, kind, vtol):
        closed_form, self.features, self.pinned, self.max_zeta = \
            _EI_KINDS[kind]
        self.switch_zeta = _EI_SWITCH.get(kind)
        self.last_spacing = None
        self.vtol = vtol
        amplitudes, periods = closed_form(vtol)
        self.undamped_amplitudes = np.array(amplitudes, dtype=float)
        self.undamped_times = 2 * np.pi * np.array(periods, dtype=float)
        self.impulses = self.undamped_amplitudes.size

    def switch(self, x):
        """Drop the outer upper zero at solution `x`; return the new `x`."""
        self.last_spacing = x[2 * self.impulses - 3] - x[2 * self.impulses - 4]
        self.features = self.features[:-1]
        return x[:-1].copy()

    def unpack(self, x):
        k = self.impulses - 1
        amplitudes = np.append(x[:k], 1 - x[:k].sum())
        times = np.concatenate(([0.0], x[k:2 * k]))
        frequencies = np.insert(x[2 * k:], self.pinned, 1.0)
        return amplitudes, times, frequencies

    def equations(self, x, zeta):
        amplitudes, times, frequencies = self.unpack(x)
        out = []
        for feature, w in zip(self.features, frequencies):
            value, slope = _vibration_phasor(amplitudes, times, w, zeta)
            if feature == "Z":
                out += [value.real, value.imag]
            else:
                vibration = abs(value)
                out += [vibration - self.vtol,
                        (np.conj(value) * slope).real / vibration]
        if self.last_spacing is not None:
            out.append(times[-1] - times[-2] - self.last_spacing)
        return np.array(out)

    def undamped_start(self):
        """Unknowns of the closed form, features located on a fine grid."""
        amplitudes, times = self.undamped_amplitudes, self.undamped_times
        grid = np.linspace(0.2, 2.5, 23001)
        vibration = np.abs(np.exp(np.multiply.outer(grid, 1j * times))
                           @ amplitudes)
        turning = np.flatnonzero(np.diff(np.sign(np.diff(vibration)))) + 1
        nearest = np.sort(grid[turning[np.argsort(
            np.abs(grid[turning] - 1))[:len(self.features)]]])
        free = np.delete(nearest, self.pinned)
        return np.concatenate((amplitudes[:-1], times[1:], free))

    def acceptable(self, x, zeta):
        """True if `x` solves the equations and is a shaper of this kind."""
        residual = np.max(np.abs(self.equations(x, zeta)))
        amplitudes, times, frequencies = self.unpack(x)
        if not (residual < _SOLVE_TOL and np.all(amplitudes > 0)
                and np.all(np.diff(times) > 0)
                and np.all(np.diff(frequencies) > 0)
                and frequencies[0] > 0):
            return False
        # Humps must be local maxima, not minima or inflections.
        for feature, w in zip(self.features, frequencies):
            if feature == "H":
                side = [abs(_vibration_phasor(amplitudes, times, w * f,
                                              zeta)[0])
                        for f in (1 - 1e-3, 1 + 1e-3)]
                if max(side) >= self.vtol:
                    return False
        return True

    def solve(self, zeta):
        """Continue the undamped closed form to damping `zeta`.

        Returns ``(x, converged, message)``.  With a switch below `zeta`
        the continuation lands on the switch exactly, switches, and goes
        on with the new equations.
        """
        x = self.undamped_start()
        x = root(self.equations, x, args=(0.0,), method="hybr",
                 options={"xtol": 1e-14}).x
        reached, step = 0.0, min(_MAX_STEP, zeta)
        switch = self.switch_zeta if self.switch_zeta is not None and \
            self.switch_zeta < zeta else None
        while reached < zeta:
            end = zeta if switch is None else switch
            target = min(end, reached + step)
            result = root(self.equations, x, args=(target,), method="hybr",
                          options={"xtol": 1e-14})
            if self.acceptable(result.x, target):
                x, reached = result.x, target
                step = min(_MAX_STEP, 2 * step)
                if switch is not None and reached == switch:
                    x, switch = self.switch(x), None
            elif step > _MIN_STEP:
                step /= 2
            else:
                residual = np.max(np.abs(self.equations(result.x, target)))
                return result.x, False, (
                    f"continuation in zeta stalled at zeta={reached:.4g} "
                    f"(residual {residual:.2e} at zeta={target:.4g})")
        return x, True, "converged"


@functools.lru_cache(maxsize=256)
def _solve_ei(kind, zeta, vtol):
    """Normalised (wn = 1) amplitudes, times, feature frequencies and the
    features they are the frequencies of."""
    problem = _EIProblem(kind, vtol)
    x, converged, message = problem.solve(zeta)
    amplitudes, times, frequencies = problem.unpack(x)
    for array in (amplitudes, times, frequencies):
        array.setflags(write=False)
    return (amplitudes, times, frequencies, problem.features, converged,
            message)


class _ExtraInsensitive(_ModalShaper):
    """Common constructor of the EI family (see :class:`EI`)."""

    def __init__(self, wn, zeta, vtol, Hz, name):
        wn = _validate.natural_frequency(wn, Hz)
        zeta = _validate.damping_ratio(zeta)
        vtol = _validate.tolerance(config.get("vtol", vtol))
        kind = type(self)._kind
        max_zeta = _EI_KINDS[kind][3]
        if zeta > max_zeta:
            raise ValueError(
                f"zeta must be in [0, {max_zeta:g}] for {kind} (the range "
                f"where its exact design is verified), got {zeta}")
        amplitudes, times, frequencies, features, converged, message = \
            _solve_ei(kind, zeta, vtol)
        if not converged:
            warnings.warn(f"{kind} design for zeta={zeta:g}, vtol={vtol:g} "
                          f"did not converge: {message}",
                          ConvergenceWarning, stacklevel=3)
        super().__init__(amplitudes, times / wn, wn, zeta,
                         name=kind if name is None else name)
        self._vtol = vtol
        self._zeros = tuple(float(w * wn) for f, w in
                            zip(features, frequencies) if f == "Z")
        self._humps = tuple(float(w * wn) for f, w in
                            zip(features, frequencies) if f == "H")

    @property
    def vtol(self):
        """Tolerable residual vibration ratio the shaper is designed for."""
        return self._vtol

    @property
    def zero_frequencies(self):
        """Undamped natural frequencies (rad/s) where the residual is 0."""
        return self._zeros

    @property
    def hump_frequencies(self):
        """Undamped natural frequencies (rad/s) of the humps (= vtol)."""
        return self._humps


_EI_NOTES = """
    The residual vibration ``V(w)`` is that of
    :meth:`Shaper.residual_vibration`: the damping ratio stays at the
    design value ``zeta`` while the undamped natural frequency ``w``
    varies.  The shaper is defined by exact conditions on ``V``, solved
    with :func:`scipy.optimize.root` (MINPACK hybrid method,
    finite-difference Jacobian) from the undamped closed form and
    continued in ``zeta`` by steps of at most 0.05, each step checked
    (residual < 1e-11, positive amplitudes, increasing times, humps that
    are local maxima).  Times and amplitudes are all free; every zero of
    ``V`` that the undamped closed form has near ``wn`` is kept exact,
    which makes the system square and regular down to ``zeta = 0``
    (:class:`ThreeHumpEI` drops its outer upper zero above
    ``zeta = 0.25``, see there).
    (Fixing the times to an equal spacing instead leaves the undamped
    system singular: asymmetric amplitude changes do not move ``|V|``
    at first order, and the damped solution does not tend to the
    closed form.)  A zero is two real equations (``Re P = Im P = 0`` for
    the phasor ``P`` whose modulus is ``V``) and a hump two
    (``V = vtol``, ``dV/dw = 0``); each feature off ``wn`` adds its
    frequency as an unknown.  Non-convergence issues a
    :class:`ConvergenceWarning`; the (unconverged) shaper is still
    returned.
"""


class EI(_ExtraInsensitive):
    __doc__ = """Extra-insensitive (EI) shaper: three impulses, exact at any damping.

    The residual vibration equals `vtol` at the design mode, where it is a
    local maximum, and is exactly zero at one frequency on each side,
    which widens the band where it stays below `vtol` far beyond ZVD's.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.5].  Default 0.
    vtol : float, optional
        Tolerable residual vibration ratio, in (0, 1); default
        ``ct.config.defaults['shapers.vtol']`` (0.05).
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'EI'``.

    Attributes
    ----------
    wn, zeta, vtol : float
        Design frequency (rad/s), damping ratio and tolerance.
    zero_frequencies : tuple of float
        The two undamped natural frequencies (rad/s) with zero residual
        vibration, below and above `wn`.
    hump_frequencies : tuple of float
        ``(wn,)``.

    Raises
    ------
    ValueError
        If `zeta` is above 0.5 or an argument is out of range.

    Notes
    -----
    Undamped: amplitudes ``[(1+V)/4, (1-V)/2, (1+V)/4]`` at times
    ``[0, T/2, T]``, ``T = 2 pi / wn``.  Unknowns (6): two amplitudes, two
    times, the two zero frequencies; equations (6): ``V(wn) = vtol``,
    ``dV/dw(wn) = 0``, real and imaginary parts of the phasor at each
    zero.  Verified for ``zeta`` in [0, 0.5] and ``vtol`` in [0.01, 0.2];
    the solve continues to about 0.6.
    """ + _EI_NOTES + """
    Examples
    --------
    >>> import control_shapers as cs
    >>> ei = cs.EI(1.0, vtol=0.05)
    >>> ei.amplitudes
    array([0.2625, 0.475 , 0.2625])
    >>> round(float(cs.EI(1.0, 0.1).residual_vibration(1.0, 0.1)), 9)
    0.05
    """

    _kind = "EI"

    def __init__(self, wn, zeta=0.0, vtol=None, *, Hz=False, name=None):
        super().__init__(wn, zeta, vtol, Hz, name)


class TwoHumpEI(_ExtraInsensitive):
    __doc__ = """Two-hump extra-insensitive shaper: four impulses, exact at any damping.

    The residual vibration is zero at the design mode and has two humps
    (local maxima) of exactly `vtol`, one on each side, with an exact
    zero beyond each hump.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.4].  Default 0.
    vtol : float, optional
        Hump height (tolerable residual vibration ratio), in (0, 1);
        default ``ct.config.defaults['shapers.vtol']`` (0.05).
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'TwoHumpEI'``.

    Attributes
    ----------
    wn, zeta, vtol : float
        Design frequency (rad/s), damping ratio and tolerance.
    zero_frequencies : tuple of float
        The three undamped natural frequencies (rad/s) with zero residual
        vibration; the middle one is `wn`.
    hump_frequencies : tuple of float
        The two hump frequencies (rad/s).

    Raises
    ------
    ValueError
        If `zeta` is above 0.4 or an argument is out of range.

    Notes
    -----
    Undamped: ``X = (V**2 (sqrt(1 - V**2) + 1))**(1/3)``,
    ``A1 = (3 X**2 + 2 X + 3 V**2) / (16 X)``, ``A2 = 1/2 - A1``,
    amplitudes ``[A1, A2, A2, A1]`` at ``[0, 0.5, 1, 1.5] T``,
    ``T = 2 pi / wn``.  Unknowns (10): three amplitudes, three times, two
    hump and two outer-zero frequencies; equations (10): phasor zero at
    ``wn`` and at the two outer zeros (2 each), ``V = vtol`` and
    ``dV/dw = 0`` at each hump.  Verified for ``zeta`` in [0, 0.4] and
    ``vtol`` in [0.01, 0.2]; beyond about 0.45 the upper outer zero
    escapes to high frequency and the system has no solution.
    """ + _EI_NOTES + """
    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.TwoHumpEI(1.0).amplitudes.round(4)
    array([0.1598, 0.3402, 0.3402, 0.1598])
    """

    _kind = "TwoHumpEI"

    def __init__(self, wn, zeta=0.0, vtol=None, *, Hz=False, name=None):
        super().__init__(wn, zeta, vtol, Hz, name)


class ThreeHumpEI(_ExtraInsensitive):
    __doc__ = """Three-hump extra-insensitive shaper: five impulses, exact with damping.

    The residual vibration equals `vtol` at the design mode (the middle
    hump, a local maximum) and has two more humps of exactly `vtol`, one
    on each side; it is exactly zero between adjacent humps and below the
    lower hump (and, for ``zeta <= 0.25``, above the upper hump).

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.3].  Default 0.
    vtol : float, optional
        Hump height (tolerable residual vibration ratio), in (0, 1);
        default ``ct.config.defaults['shapers.vtol']`` (0.05).
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'ThreeHumpEI'``.

    Attributes
    ----------
    wn, zeta, vtol : float
        Design frequency (rad/s), damping ratio and tolerance.
    zero_frequencies : tuple of float
        The undamped natural frequencies (rad/s) with zero residual
        vibration: four for ``zeta <= 0.25``, three (the outer upper
        zero dropped, see Notes) above.
    hump_frequencies : tuple of float
        The three hump frequencies (rad/s); the middle one is `wn`.

    Raises
    ------
    ValueError
        If `zeta` is above 0.3 or an argument is out of range.

    Notes
    -----
    Undamped: ``A1 = (1 + 3V + 2 sqrt(2V (V + 1))) / 16``,
    ``A2 = (1 - V) / 4``, ``A3 = 1 - 2 (A1 + A2)``, amplitudes
    ``[A1, A2, A3, A2, A1]`` at ``[0, 0.5, 1, 1.5, 2] T``,
    ``T = 2 pi / wn``.

    For ``zeta <= 0.25``: unknowns (14): four amplitudes, four times, two
    side-hump and four zero frequencies; equations (14): ``V = vtol`` and
    ``dV/dw = 0`` at the three humps, the phasor zero at the four zeros.
    This system has no solution beyond ``zeta`` of about 0.28 (0.2 for
    ``vtol = 0.1``): the outermost upper zero escapes to high frequency
    while the last two impulses close up into a pair that cancels there.

    For ``zeta > 0.25`` the continuation stops at ``zeta = 0.25`` exactly
    and switches: the outer upper zero and its frequency are dropped and
    the last impulse spacing ``T_4 - T_3`` is held at its value at
    ``zeta = 0.25``.  Unknowns (13): four amplitudes, four times, two
    side-hump and three zero frequencies; equations (13): the hump
    conditions, the phasor zero at the three remaining zeros and
    ``T_4 - T_3 = (T_4 - T_3)|_{zeta=0.25}``.  The design is continuous
    in ``zeta`` (identical to the 14-equation one up to 0.25) and the
    Jacobian stays regular (condition number about 1e3).  Above the
    upper hump ``V`` falls to a local minimum, no longer zero, and the
    band ends where it climbs back to `vtol` (for ``vtol >= 0.05`` it
    never does: ``V`` tends to the last amplitude, below `vtol`).

    Verified (all three humps exactly `vtol` and local maxima, ``V <=
    vtol`` over the band on a 20001-point grid) for ``zeta`` in [0, 0.3]
    and ``vtol`` in [0.01, 0.05].  The 13-equation system degenerates
    (the fourth amplitude tends to 0) near ``zeta = 0.32`` for
    ``vtol = 0.05`` and 0.355 for ``vtol = 0.01``.  For larger `vtol` the
    design stops earlier (about ``zeta = 0.2`` for ``vtol = 0.1``, 0.13
    for 0.2) with a :class:`ConvergenceWarning`.
    """ + _EI_NOTES + """
    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ThreeHumpEI(1.0).amplitudes.round(4)
    array([0.1124, 0.2375, 0.3002, 0.2375, 0.1124])
    """

    _kind = "ThreeHumpEI"

    def __init__(self, wn, zeta=0.0, vtol=None, *, Hz=False, name=None):
        super().__init__(wn, zeta, vtol, Hz, name)


# -- design from a plant -----------------------------------------------------

# Repeated poles come out of the eigenvalue solver split by about
# eps**(1/multiplicity); pairs this close (relative) are one mode.
_SAME_MODE_RTOL = SAME_MODE_RTOL


def _underdamped_modes(sys):
    """Distinct ``(wn, zeta)`` of the oscillatory pole pairs, by wn."""
    wn, zeta, poles = ct.damp(sys, doprint=False)
    # One pole of each conjugate pair (positive imaginary part); for a
    # discrete system ct.damp maps the poles to the continuous plane, so
    # the sign of the imaginary part of the z-plane pole still pairs them.
    keep = (np.imag(poles) > 0) & (zeta < 1) & (wn > 0)
    modes = []
    for w, z in sorted(zip(wn[keep], np.maximum(zeta[keep], 0.0))):
        if (modes and w - modes[-1][0] <= _SAME_MODE_RTOL * w
                and abs(z - modes[-1][1]) <= _SAME_MODE_RTOL):
            continue
        modes.append((float(w), float(z)))
    return modes


def from_plant(sys, shaper=ZV, mode=0, **kwargs):
    """Design a shaper for an underdamped mode of a python-control system.

    The modes come from ``ct.damp(sys)``: every complex pole pair with
    damping ratio in [0, 1) (undamped oscillatory poles included),
    repeated pairs counted once, sorted by undamped natural frequency.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        The plant; transfer functions must be SISO.  For a discrete-time
        system the modes are the continuous-time equivalents ``ct.damp``
        returns (``s = log(z) / dt``).
    shaper : type, optional
        The shaper class, called as ``shaper(wn, zeta, **kwargs)``;
        default :class:`ZV`.
    mode : int, optional
        Index of the mode in order of increasing undamped natural
        frequency; default 0 (the slowest).
    **kwargs
        Further arguments of the shaper class (``vtol``, ``n``, ``name``,
        ...).

    Returns
    -------
    Shaper
        ``shaper(wn, zeta, **kwargs)`` for the chosen mode (`wn` in rad/s).

    Raises
    ------
    TypeError
        If `sys` is not a StateSpace or TransferFunction, or `mode` is not
        an integer.
    control.ControlMIMONotImplemented
        If `sys` is a MIMO transfer function (pass a StateSpace).
    ValueError
        If `sys` has no underdamped mode or `mode` is out of range.

    Examples
    --------
    >>> import control as ct
    >>> import control_shapers as cs
    >>> plant = ct.tf([1], [1, 0.2, 1])
    >>> zv = cs.from_plant(plant)
    >>> zv.wn, round(zv.zeta, 12)
    (1.0, 0.1)
    >>> cs.ZVD.from_plant(plant).name
    'ZVD'
    """
    if "Hz" in kwargs:
        raise TypeError("unrecognized keyword(s): Hz (from_plant uses the "
                        "plant's frequencies in rad/s)")
    sys = _validate.statespace(sys)
    mode = _validate.count(mode, "mode", minimum=0)
    modes = _underdamped_modes(sys)
    if not modes:
        raise ValueError("sys has no underdamped mode (no complex pole pair "
                         "with damping ratio in [0, 1))")
    if mode >= len(modes):
        raise ValueError(f"mode must be in [0, {len(modes) - 1}] (sys has "
                         f"{len(modes)} underdamped mode(s)), got {mode}")
    wn, zeta = modes[mode]
    return shaper(wn, zeta, **kwargs)


# -- unity-magnitude (negative) shapers ---------------------------------------

class _UnityMagnitudeProblem(_EIProblem):
    """Design equations of a unity-magnitude shaper (wn = 1).

    Amplitudes alternate ``+1, -1, ..., +1`` (fixed); the unknowns are the
    times but the first (0).  ``derivatives`` zero derivatives of the
    residual phasor with respect to the frequency are imposed at
    ``w = 1`` besides the zero itself.  The continuation in ``zeta`` is
    that of the EI family (:meth:`_EIProblem.solve`).
    """

    def __init__(self, undamped_periods, derivatives, max_zeta):
        self.undamped_times = 2 * np.pi * np.asarray(undamped_periods, float)
        self.impulses = self.undamped_times.size
        self.amplitudes = (-1.0) ** np.arange(self.impulses)
        self.derivatives = derivatives
        self.max_zeta = max_zeta

    def unpack(self, x):
        return self.amplitudes, np.concatenate(([0.0], x)), np.ones(1)

    def equations(self, x, zeta):
        _, times, _ = self.unpack(x)
        value, slope = _vibration_phasor(self.amplitudes, times, 1.0, zeta)
        out = [value.real, value.imag]
        if self.derivatives:
            out += [slope.real, slope.imag]
        return np.array(out)

    def undamped_start(self):
        return self.undamped_times[1:].copy()

    def acceptable(self, x, zeta):
        residual = np.max(np.abs(self.equations(x, zeta)))
        times = self.unpack(x)[1]
        return bool(residual < _SOLVE_TOL and np.all(np.diff(times) > 0))


# Undamped solutions (times in periods 2 pi / wn).  UMZV: 1 - e^{j pi/3}
# + e^{j 2 pi/3} = 0.  UMZVD: the shortest solution of V = dV/dw = 0 with
# amplitudes +1 -1 +1 -1 +1, found by a multistart search and polished
# to 1e-14 by the solver (it is symmetric: t4 - t3 = t1).
_UM_KINDS = {
    # kind: (undamped times in periods, zero derivatives, max zeta)
    "UMZV": ((0.0, 1 / 6, 1 / 3), False, 0.7),
    "UMZVD": ((0.0, 0.089513, 0.366234, 0.642955, 0.732468), True, 0.5),
}


@functools.lru_cache(maxsize=256)
def _solve_unity_magnitude(kind, zeta):
    """Normalised (wn = 1) times of a unity-magnitude shaper."""
    periods, derivatives, max_zeta = _UM_KINDS[kind]
    problem = _UnityMagnitudeProblem(periods, derivatives, max_zeta)
    x, converged, message = problem.solve(zeta)
    times = problem.unpack(x)[1]
    times.setflags(write=False)
    return times, converged, message


class _UnityMagnitude(_ModalShaper):
    """Common constructor of :class:`UMZV` and :class:`UMZVD`."""

    def __init__(self, wn, zeta, Hz, name):
        wn = _validate.natural_frequency(wn, Hz)
        zeta = _validate.real_scalar(zeta, "zeta")
        kind = type(self)._kind
        max_zeta = _UM_KINDS[kind][2]
        if not 0 <= zeta <= max_zeta:
            raise ValueError(
                f"zeta must be in [0, {max_zeta:g}] for {kind}, got {zeta}: "
                f"no usable {kind} design exists beyond (its on/off pulses "
                "shrink towards zero width and the design equations become "
                "singular)")
        times, converged, message = _solve_unity_magnitude(kind, zeta)
        if not converged:
            raise ValueError(f"no {kind} design found for zeta={zeta:g}: "
                             f"{message}")
        amplitudes = (-1.0) ** np.arange(times.size)
        super().__init__(amplitudes, times / wn, wn, zeta,
                         name=kind if name is None else name)


_UM_NOTES = """
    The amplitudes are fixed to alternate ``+1, -1, +1, ...`` (they sum to
    1), so a step through the shaper is an on-off command for an actuator
    that has only the levels 0 and 1 (or ``-1, 0, 1`` for a bang-bang
    move).  The times solve the residual-vibration conditions exactly with
    :func:`scipy.optimize.root`, continued in ``zeta`` from the undamped
    solution (the method of the EI family, see :class:`EI`).  The
    frequencies are undamped natural frequencies; the damping ratio is held
    at ``zeta`` when the residual vibration is evaluated at other
    frequencies (:meth:`Shaper.residual_vibration`).

    Designs exist mathematically for larger damping too, but as ``zeta``
    grows the last on/off pulses shrink towards zero width (the two
    impulses of a pulse merge) and the equations become singular; the
    supported range stops before the shortest pulse falls below about
    0.5 % of the damped period (a pulse an actuator can still produce;
    the continuation itself reaches about ``zeta = 0.97``).  Negative
    impulses excite
    unmodelled high-frequency modes more than positive shapers do.
"""


class UMZV(_UnityMagnitude):
    __doc__ = """Unity-magnitude zero-vibration shaper (negative ZV): ``+1, -1, +1``.

    Three impulses of amplitudes ``+1, -1, +1`` at times ``0, t1, t2``
    chosen so that the residual vibration of the mode is exactly zero.
    Undamped: ``t1 = T/6``, ``t2 = T/3`` with ``T = 2 pi / wn`` (duration
    a third of the period, against half a damped period for :class:`ZV`).

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.7].  Default 0.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'UMZV'``.

    Attributes
    ----------
    wn, zeta : float
        Design frequency (rad/s) and damping ratio.

    Raises
    ------
    ValueError
        If `zeta` is outside [0, 0.7] or `wn` is not > 0.

    Notes
    -----""" + _UM_NOTES + """
    For UMZV the limit is ``zeta = 0.7``, where the last pulse is 1.1 %
    of the damped period (0.34 % at 0.8, 0.03 % at 0.9); the duration in
    damped periods grows from 1/3 (``zeta = 0``) to 0.379 there, always
    shorter than ZV's 1/2.

    Examples
    --------
    >>> import numpy as np
    >>> import control_shapers as cs
    >>> um = cs.UMZV(2 * np.pi)
    >>> um.amplitudes, um.times.round(6)
    (array([ 1., -1.,  1.]), array([0.      , 0.166667, 0.333333]))
    >>> bool(cs.UMZV(1.0, 0.2).residual_vibration(1.0, 0.2) < 1e-10)
    True
    """

    _kind = "UMZV"

    def __init__(self, wn, zeta=0.0, *, Hz=False, name=None):
        super().__init__(wn, zeta, Hz, name)


class UMZVD(_UnityMagnitude):
    __doc__ = """Unity-magnitude ZVD shaper: ``+1, -1, +1, -1, +1``, zero slope.

    Five impulses of alternating sign whose times make the residual
    vibration and its derivative with respect to the frequency exactly
    zero at the design mode.  Undamped: times ``[0, 0.0895, 0.3662,
    0.6430, 0.7325] T`` (``T = 2 pi / wn``), shorter than :class:`ZVD`'s
    ``T``.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.5].  Default 0.
    Hz : bool, optional
        If True, `wn` is in hertz.
    name : str, optional
        Name for printouts and legends; default ``'UMZVD'``.

    Attributes
    ----------
    wn, zeta : float
        Design frequency (rad/s) and damping ratio.

    Raises
    ------
    ValueError
        If `zeta` is outside [0, 0.5] or `wn` is not > 0.

    Notes
    -----""" + _UM_NOTES + """
    For UMZVD the limit is ``zeta = 0.5``, where the shortest pulse is
    0.66 % of the damped period (0.24 % at 0.6, 0.006 % at 0.8).  The
    duration in damped periods grows from 0.7325 to 0.791 at
    ``zeta = 0.5``, always shorter than ZVD's 1.

    Examples
    --------
    >>> import control_shapers as cs
    >>> um = cs.UMZVD(1.0, Hz=True)
    >>> um.times.round(4)
    array([0.    , 0.0895, 0.3662, 0.643 , 0.7325])
    >>> bool(um.duration < cs.ZVD(1.0, Hz=True).duration)
    True
    """

    _kind = "UMZVD"

    def __init__(self, wn, zeta=0.0, *, Hz=False, name=None):
        super().__init__(wn, zeta, Hz, name)


# -- multi-mode time-delay filters from poles (paper Eqs. 6-7) ----------------

# Starts of the multistart search of from_poles (deterministic).
_POLE_STARTS = 256
# |H(s_i)| accepted as a cancellation (relative to sum |A_i|).
_POLE_TOL = 1e-11


def _pole_list(poles):
    """Upper-half-plane stable complex poles from a list or a system."""
    if isinstance(poles, (ct.StateSpace, ct.TransferFunction)):
        sys = _validate.statespace(poles, "poles")
        found = ct.poles(sys)
        if sys.isdtime(strict=True):
            found = np.log(found.astype(complex)) / sys.dt
        candidates = found
    else:
        try:
            candidates = np.asarray(poles, dtype=complex).reshape(-1)
        except (TypeError, ValueError):
            raise TypeError("poles must be a sequence of complex numbers or "
                            "a control.StateSpace/TransferFunction")
        if candidates.size == 0:
            raise ValueError("poles must not be empty")
        if not np.all(np.isfinite(candidates)):
            raise ValueError("poles must be finite")
    scale = np.maximum(1.0, np.abs(candidates))
    if np.any(candidates.real > 1e-12 * scale):
        bad = candidates[candidates.real > 1e-12 * scale]
        raise ValueError(f"poles must be stable (real part <= 0), got {bad}; "
                         "a time-delay filter cannot cancel unstable poles")
    distinct = [complex(min(p.real, 0.0), p.imag)
                for p in oscillatory_poles(candidates)]
    if not distinct:
        raise ValueError("poles has no complex (oscillatory) pole; real "
                         "poles need no cancellation")
    return np.array(distinct)


class MultiModeFilter(Shaper):
    """Time-delay filter cancelling several pole pairs (paper Eqs. 6-7).

    Made by :func:`from_poles`; see there.

    Attributes
    ----------
    poles : ndarray of complex
        The cancelled poles (one of each conjugate pair, Im > 0), rad/s.
    wn, zeta : ndarray
        Undamped natural frequencies (rad/s) and damping ratios of the
        cancelled modes, by increasing frequency (as ``ct.damp`` returns
        them); :meth:`Shaper.digitize` keeps all of them cancelled.
    multiplicity : int
        Multiplicity of each zero of the filter at the poles.
    """

    def __init__(self, amplitudes, times, poles, multiplicity, *, name=None):
        super().__init__(amplitudes, times, name=name)
        self._poles = np.array(poles)
        self._poles.setflags(write=False)
        self._zeros_at = self._poles.astype(complex)
        self._multiplicity = multiplicity

    @property
    def poles(self):
        """Cancelled poles, one per conjugate pair (Im > 0), rad/s."""
        return self._poles

    @property
    def wn(self):
        """Undamped natural frequencies of the cancelled modes, rad/s."""
        return np.abs(self._poles)

    @property
    def zeta(self):
        """Damping ratios of the cancelled modes."""
        return -self._poles.real / np.abs(self._poles)

    @property
    def multiplicity(self):
        """Multiplicity of the filter's zeros at the poles."""
        return self._multiplicity


def _pole_equations(x, poles, multiplicity, k):
    """Re/Im of ``d^r H / ds^r (s_i)``, ``r < multiplicity``, every pole."""
    amplitudes = np.append(x[:k - 1], 1 - x[:k - 1].sum())
    times = np.concatenate(([0.0], x[k - 1:]))
    terms = amplitudes * np.exp(-np.multiply.outer(poles, times))
    out = []
    for order in range(multiplicity):
        value = (terms * (-times) ** order).sum(axis=-1)
        out.append(value.real)
        out.append(value.imag)
    return np.concatenate(out)


def from_poles(poles, *, multiplicity=1, positive=True, name=None):
    """Multi-mode time-delay filter whose zeros cancel given poles.

    Solves the nonlinear equations of the paper's Eqs. (6)-(7): the filter
    ``A_0 + A_1 exp(-s T_1) + ... + A_{k-1} exp(-s T_{k-1})`` with
    ``sum A_i = 1`` must vanish at every pole pair
    ``s_i = -zeta_i wn_i +- j wn_i sqrt(1 - zeta_i**2)`` (and, for the
    robust filter, so must its first ``multiplicity - 1`` derivatives with
    respect to ``s``).  With ``m`` pole pairs that is ``2 m r`` real
    equations plus the sum; ``k = m r + 1`` impulses give as many
    unknowns (``k`` amplitudes, ``k - 1`` free times after ``T_0 = 0``),
    the fewest for which the system is square.

    Parameters
    ----------
    poles : array_like of complex, or control.StateSpace or control.TransferFunction
        The poles to cancel, in rad/s: a list (conjugates optional, each
        pair counted once) or a python-control system, whose poles
        ``ct.poles(sys)`` are used (for a discrete-time system their
        continuous equivalents ``log(z) / dt``).  Real poles are ignored
        (they do not oscillate); repeated pairs are counted once.
    multiplicity : int, optional
        Multiplicity ``r`` of the filter's zero at each pole, >= 1.
        ``r = 2`` makes the residual vibration of each mode insensitive
        to first order to errors in its frequency and damping (the
        multi-mode analogue of the ZVD shaper / two cascaded time-delay
        filters).  Default 1.
    positive : bool, optional
        Keep only solutions with non-negative amplitudes (default True);
        False accepts negative amplitudes, which can be shorter.
    name : str, optional
        Name of the filter; default ``'TDF(m modes)'`` or
        ``'TDF^r(m modes)'``.

    Returns
    -------
    MultiModeFilter
        The shortest solution found (a :class:`Shaper` with ``poles``,
        ``wn``, ``zeta`` and ``multiplicity``).  ``|H(s_i)|`` (and the
        derivatives) are zero to 1e-11.

    Raises
    ------
    ValueError
        If a pole is unstable (positive real part), no pole is complex,
        or the search finds no solution (e.g. with ``positive=True``;
        try ``positive=False`` or cascade single-mode filters).
    TypeError
        If `poles` is neither numbers nor a python-control system.

    Notes
    -----
    The equations are solved with :func:`scipy.optimize.root` (MINPACK
    hybrid method) from a deterministic set of 256 starting points (equal
    spacings and scrambled Sobol points of times up to 1.2 times the
    duration of the cascade of single-mode time-delay filters, amplitudes
    equal), keeping solutions with increasing times; of these the
    shortest is returned.  This is a multistart search: it returns the
    shortest solution it finds, which is not proven globally shortest.
    For one pole pair it reproduces :class:`TimeDelayFilter`.

    The filter is usually shorter than the cascade of single-mode
    filters (``prod_i TimeDelayFilter(wn_i, zeta_i, order=r)``), whose
    duration is the sum of the single durations, with fewer impulses
    (``m r + 1`` instead of ``(r + 1)**m``).

    Examples
    --------
    Two modes, at 1 and 2.5 rad/s:

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> poles = [-0.05 + 1j * np.sqrt(1 - 0.05**2),
    ...          2.5 * (-0.02 + 1j * np.sqrt(1 - 0.02**2))]
    >>> tdf = cs.from_poles(poles)
    >>> len(tdf), round(tdf.duration, 4)
    (3, 3.5922)
    >>> cascade = cs.TimeDelayFilter(1, 0.05) * cs.TimeDelayFilter(2.5, 0.02)
    >>> round(cascade.duration, 4)
    4.4024
    >>> bool(np.abs(tdf(np.array(poles))).max() < 1e-10)
    True
    """
    multiplicity = _validate.count(multiplicity, "multiplicity", minimum=1)
    if not isinstance(positive, (bool, np.bool_)):
        raise TypeError("positive must be True or False")
    upper = _pole_list(poles)
    m, r = upper.size, multiplicity
    k = m * r + 1
    # Times in units of 1 / (slowest undamped natural frequency).
    unit = 1.0 / np.abs(upper[0])
    scaled = upper * unit
    cascade = r * np.sum(np.pi / scaled.imag)
    from scipy.stats import qmc
    unit_cube = qmc.Sobol(k - 1, scramble=True, seed=12345).random(
        _POLE_STARTS)
    starts = [np.linspace(0, c * cascade, k)[1:]
              for c in np.linspace(0.3, 1.2, 32)]
    starts += list(np.sort(unit_cube, axis=1) * 1.2 * cascade)
    best = None
    for times0 in starts:
        x0 = np.concatenate([np.full(k - 1, 1.0 / k), times0])
        with np.errstate(over="ignore", invalid="ignore"):
            sol = root(_pole_equations, x0, args=(scaled, r, k),
                       method="hybr", options={"xtol": 1e-14})
            x = sol.x
            residual = np.max(np.abs(_pole_equations(x, scaled, r, k)))
        if not np.isfinite(residual):
            continue
        amplitudes = np.append(x[:k - 1], 1 - x[:k - 1].sum())
        times = np.concatenate(([0.0], x[k - 1:]))
        if not (residual < _POLE_TOL * np.abs(amplitudes).sum()
                and np.all(np.diff(times) > 1e-9 * times[-1])):
            continue
        if positive and np.any(amplitudes < 0):
            continue
        if best is None or times[-1] < best[1][-1] * (1 - 1e-12):
            best = (amplitudes, times)
    if best is None:
        raise ValueError(
            f"from_poles found no {'positive ' if positive else ''}filter "
            f"with {k} impulses cancelling the poles {upper} with "
            f"multiplicity={r}" + ("; try positive=False" if positive
                                   else ""))
    default = (f"TDF({m} mode{'s' if m > 1 else ''})" if r == 1 else
               f"TDF^{r}({m} mode{'s' if m > 1 else ''})")
    return MultiModeFilter(best[0], best[1] * unit, upper, r,
                           name=default if name is None else name)


# -- specified insensitivity ----------------------------------------------------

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

    def solve(self, x0, tmax, tmin=0.0):
        k = self.k
        order = np.zeros((k - 2, 2 * k - 1))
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
        from scipy.optimize import minimize
        return minimize(lambda x: (x[-1], objective_grad), x0, jac=True,
                        method="SLSQP", bounds=bounds, constraints=cons,
                        options={"maxiter": 300, "ftol": 1e-11})


def _si_check(amplitudes, times, w_band, zetas):
    """Largest V over the band (fine grid, maxima polished) and the
    (w, zeta) points where V exceeds its neighbours."""
    from scipy.optimize import minimize_scalar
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
                    lambda q: -abs(_vibration_phasor(amplitudes, times, q,
                                                     z)[0]),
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
    starts = [ZVDn(center, zeta_mid, n=k - 2)]
    family = {3: EI, 4: TwoHumpEI, 5: ThreeHumpEI}.get(k)
    if family is not None:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                unit = family(1.0, zeta_mid, vtol)
                lo, hi = unit.insensitivity(1.0, zeta_mid, vtol)
            # Scale the EI-family shaper so its band is centred on ours.
            wn = np.sqrt(w_band[0] * w_band[1] / (lo * hi))
            starts.insert(0, family(wn, zeta_mid, vtol))
        except ValueError:
            pass
    return starts


class SI(Shaper):
    """Specified-insensitivity (SI) shaper: shortest positive shaper with
    ``V <= vtol`` over a whole frequency band.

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
        (hertz if ``Hz=True``), ``0 < low < high``.
    zeta : float or (float, float), optional
        Damping ratio of the mode in [0, 1), or a range ``(low, high)``
        of damping ratios the tolerance must hold over.  Default 0.
    vtol : float, optional
        Tolerable residual vibration ratio, in (0, 1); default
        ``ct.config.defaults['shapers.vtol']`` (0.05).
    num_impulses : int, optional
        Use exactly this many impulses (>= 2) instead of choosing.
    max_impulses : int, optional
        Largest number of impulses tried, default 10.
    Hz : bool, optional
        If True, `wn_range` is in hertz.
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
    the problem ``min T_{k-1}`` subject to ``V**2 <= vtol**2`` on 61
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

    >>> import control_shapers as cs
    >>> si = cs.SI((0.8, 1.2), vtol=0.05, Hz=True)
    >>> si.success, len(si)
    (True, 4)
    >>> bool(si.residual_vibration([0.8, 1.0, 1.2], Hz=True).max() <= 0.05 * (1 + 1e-6))
    True
    """

    def __init__(self, wn_range, zeta=0.0, vtol=None, *, num_impulses=None,
                 max_impulses=10, Hz=False, name=None):
        try:
            low, high = (float(v) for v in wn_range)
        except (TypeError, ValueError):
            raise ValueError("wn_range must be a pair (low, high) of "
                             "frequencies")
        if not (np.isfinite(low) and np.isfinite(high) and 0 < low < high):
            raise ValueError(f"wn_range must satisfy 0 < low < high, got "
                             f"{tuple(wn_range)}")
        if Hz:
            low, high = 2 * np.pi * low, 2 * np.pi * high
        if np.ndim(zeta) == 0:
            zeta_value = _validate.damping_ratio(zeta)
            zetas = np.array([zeta_value])
            zetas_fine = zetas
        else:
            try:
                zlo, zhi = (float(v) for v in zeta)
            except (TypeError, ValueError):
                raise ValueError("zeta must be a damping ratio or a pair "
                                 "(low, high)")
            zlo = _validate.damping_ratio(zlo, "zeta[0]")
            zhi = _validate.damping_ratio(zhi, "zeta[1]")
            if zhi < zlo:
                raise ValueError(f"zeta range must have low <= high, got "
                                 f"{tuple(zeta)}")
            zeta_value = (zlo, zhi)
            zetas = np.linspace(zlo, zhi, _SI_ZETA_NUM)
            zetas_fine = np.linspace(zlo, zhi, _SI_CHECK_ZETA)
        vtol = _validate.tolerance(config.get("vtol", vtol))
        max_impulses = _validate.count(max_impulses, "max_impulses",
                                       minimum=2)
        if num_impulses is not None:
            num_impulses = _validate.count(num_impulses, "num_impulses",
                                           minimum=2)
            counts = [num_impulses]
        else:
            counts = list(range(2, max_impulses + 1))

        center = np.sqrt(low * high)
        band = (low / center, high / center)
        zeta_mid = float(np.mean(zetas))
        best = None         # (violation, duration, amplitudes, times)
        feasible_k = None
        for k in counts:
            found = None
            for start in _si_starts(k, band, zeta_mid, vtol):
                design = self._design(k, start, band, zetas, zetas_fine,
                                      vtol)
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
        violation, duration, amplitudes, times, worst = best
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

    @staticmethod
    def _design(k, start, band, zetas, zetas_fine, vtol):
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
