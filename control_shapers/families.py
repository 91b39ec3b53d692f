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
from .shaper import Shaper

__all__ = ["ZV", "ZVD", "ZVDD", "ZVDDD", "ZVDn", "MZV", "TimeDelayFilter",
           "EI", "TwoHumpEI", "ThreeHumpEI", "from_plant"]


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

def _vibration_phasor(amplitudes, times, w, zeta):
    """Residual-vibration phasor ``P(w)`` and its derivative ``dP/dw``.

    ``P = sum_i A_i exp(-zeta w (T_n - t_i)) exp(j w sqrt(1-zeta**2) t_i)``
    is the complex number whose modulus
    :meth:`Shaper.residual_vibration` returns, with the damping ratio held
    fixed while the undamped frequency `w` (rad/s) varies.  The design
    conditions need it complex (a zero is ``Re P = Im P = 0``) and need
    ``dV/dw = Re(conj(P) dP/dw) / |P|``.
    """
    exponent_rate = (-zeta * (times[-1] - times)
                     + 1j * np.sqrt(1 - zeta ** 2) * times)
    terms = amplitudes * np.exp(w * exponent_rate)
    return terms.sum(), (terms * exponent_rate).sum()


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
    "ThreeHumpEI": (_three_hump_undamped, "ZHZHZHZ", 3, 0.25),
}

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
    """

    def __init__(self, kind, vtol):
        closed_form, self.features, self.pinned, self.max_zeta = \
            _EI_KINDS[kind]
        self.vtol = vtol
        amplitudes, periods = closed_form(vtol)
        self.undamped_amplitudes = np.array(amplitudes, dtype=float)
        self.undamped_times = 2 * np.pi * np.array(periods, dtype=float)
        self.impulses = self.undamped_amplitudes.size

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

        Returns ``(x, converged, message)``.
        """
        x = self.undamped_start()
        x = root(self.equations, x, args=(0.0,), method="hybr",
                 options={"xtol": 1e-14}).x
        reached, step = 0.0, min(_MAX_STEP, zeta)
        while reached < zeta:
            target = min(zeta, reached + step)
            result = root(self.equations, x, args=(target,), method="hybr",
                          options={"xtol": 1e-14})
            if self.acceptable(result.x, target):
                x, reached = result.x, target
                step = min(_MAX_STEP, 2 * step)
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
    """Normalised (wn = 1) amplitudes, times and feature frequencies."""
    problem = _EIProblem(kind, vtol)
    x, converged, message = problem.solve(zeta)
    amplitudes, times, frequencies = problem.unpack(x)
    for array in (amplitudes, times, frequencies):
        array.setflags(write=False)
    return amplitudes, times, frequencies, converged, message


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
        amplitudes, times, frequencies, converged, message = _solve_ei(
            kind, zeta, vtol)
        if not converged:
            warnings.warn(f"{kind} design for zeta={zeta:g}, vtol={vtol:g} "
                          f"did not converge: {message}",
                          ConvergenceWarning, stacklevel=3)
        super().__init__(amplitudes, times / wn, wn, zeta,
                         name=kind if name is None else name)
        self._vtol = vtol
        features = _EI_KINDS[kind][1]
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
    which makes the system square and regular down to ``zeta = 0``.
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
    """Extra-insensitive (EI) shaper: three impulses, exact at any damping.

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
    """Two-hump extra-insensitive shaper: four impulses, exact at any damping.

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
    """Three-hump extra-insensitive shaper: five impulses, exact with damping.

    The residual vibration equals `vtol` at the design mode (the middle
    hump, a local maximum) and has two more humps of exactly `vtol`, one
    on each side; it is exactly zero between adjacent humps and beyond
    each outer hump.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s (hertz if
        ``Hz=True``), > 0.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.25].  Default 0.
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
        The four undamped natural frequencies (rad/s) with zero residual
        vibration.
    hump_frequencies : tuple of float
        The three hump frequencies (rad/s); the middle one is `wn`.

    Raises
    ------
    ValueError
        If `zeta` is above 0.25 or an argument is out of range.

    Notes
    -----
    Undamped: ``A1 = (1 + 3V + 2 sqrt(2V (V + 1))) / 16``,
    ``A2 = (1 - V) / 4``, ``A3 = 1 - 2 (A1 + A2)``, amplitudes
    ``[A1, A2, A3, A2, A1]`` at ``[0, 0.5, 1, 1.5, 2] T``,
    ``T = 2 pi / wn``.  Unknowns (14): four amplitudes, four times, two
    side-hump and four zero frequencies; equations (14): ``V = vtol`` and
    ``dV/dw = 0`` at the three humps, the phasor zero at the four zeros.
    Verified for ``zeta`` in [0, 0.25] and ``vtol`` in [0.01, 0.2]; near
    ``zeta = 0.28`` the outermost upper zero escapes to high frequency
    and the system has no solution.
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
_SAME_MODE_RTOL = 1e-5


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
