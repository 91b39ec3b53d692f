"""The extra-insensitive family: EI, TwoHumpEI and ThreeHumpEI.

Each shaper is defined by exact conditions on its residual vibration
(zeros and humps of height ``vtol``), solved numerically from the
undamped closed form and continued in the damping ratio (no curve fits).
:class:`_EIProblem` and its continuation are reused by the
unity-magnitude shapers.
"""

import functools

import numpy as np
from scipy.optimize import root

from .. import _validate, config
from ..shapers._vibration import _vibration_phasor
from ._modal import _design_frequency, _ModalShaper

__all__ = ["EI", "TwoHumpEI", "ThreeHumpEI"]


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
# The hump heights the constructors accept: the undamped closed forms
# and their continuation are checked on this range (tests/test_families).
_VTOL_RANGE = (1e-3, 0.3)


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
        for feature, w in zip(self.features, frequencies, strict=True):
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
        if turning.size < len(self.features):
            raise ValueError(
                f"vtol={self.vtol:g} is too small to locate the design's "
                f"features; vtol must be in [{_VTOL_RANGE[0]:g}, "
                f"{_VTOL_RANGE[1]:g}]")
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
        for feature, w in zip(self.features, frequencies, strict=True):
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

    def __init__(self, wn, zeta, vtol, name):
        wn = _design_frequency(wn)
        zeta = _validate.damping_ratio(zeta)
        vtol = _validate.tolerance(config._get("vtol", vtol))
        kind = type(self)._kind
        if not _VTOL_RANGE[0] <= vtol <= _VTOL_RANGE[1]:
            raise ValueError(
                f"vtol must be in [{_VTOL_RANGE[0]:g}, {_VTOL_RANGE[1]:g}] "
                f"for {kind}, got {vtol}")
        max_zeta = _EI_KINDS[kind][3]
        if zeta > max_zeta:
            raise ValueError(
                f"zeta must be in [0, {max_zeta:g}] for {kind} (the range "
                f"where its exact design is verified), got {zeta}")
        amplitudes, times, frequencies, features, converged, message = \
            _solve_ei(kind, zeta, vtol)
        if not converged:
            # Never an unconverged shaper: past the end of the solution
            # branch the outer upper zero escapes to high frequency.
            raise ValueError(
                f"no {kind} exists for zeta={zeta:g} with vtol={vtol:g}: "
                f"{message}; the upper zero escapes to high frequency there "
                f"(see the verified ranges in the {kind} docstring: use a "
                "smaller zeta or vtol)")
        super().__init__(amplitudes, times / wn, wn, zeta,
                         name=kind if name is None else name)
        self._vtol = vtol
        located = list(zip(features, frequencies, strict=True))
        self._zeros = tuple(float(w * wn) for f, w in located if f == "Z")
        self._humps = tuple(float(w * wn) for f, w in located if f == "H")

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
    system singular: asymmetric amplitude changes do not move :math:`|V|`
    at first order, and the damped solution does not tend to the
    closed form.)  A zero is two real equations
    (:math:`\\operatorname{Re} P = \\operatorname{Im} P = 0` for the phasor
    ``P`` whose modulus is ``V``) and a hump two
    (:math:`V = v_\\mathrm{tol}`, :math:`\\mathrm{d}V/\\mathrm{d}\\omega = 0`); each
    feature off ``wn`` adds its
    frequency as an unknown.  Non-convergence raises
    ``ValueError`` naming the damping where the continuation stopped:
    no unconverged shaper is ever returned.  `vtol` must be in
    [0.001, 0.3].
"""


class EI(_ExtraInsensitive):
    __doc__ = """Extra-insensitive (EI) shaper: three impulses, exact at any damping.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``EI.from_hz(fn, ...)``.

    The residual vibration equals `vtol` at the design mode, where it is a
    local maximum, and is exactly zero at one frequency on each side,
    which widens the band where it stays below `vtol` far beyond ZVD's.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.5].  Default 0.
    vtol : float, optional
        Tolerable residual vibration ratio, in (0, 1); default
        ``ct.config.defaults['shapers.vtol']`` (0.05).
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
        If `zeta` is above 0.5, `vtol` outside [0.001, 0.3], another
        argument is out of range, or no design exists for this `zeta` and
        `vtol` (see Notes).

    Notes
    -----
    Undamped: amplitudes ``[(1+V)/4, (1-V)/2, (1+V)/4]`` at times
    ``[0, T/2, T]``, :math:`T = 2\\pi / \\omega_n`.  Unknowns (6): two amplitudes, two
    times, the two zero frequencies; equations (6):
    :math:`V(\\omega_n) = v_\\mathrm{tol}`,
    :math:`\\mathrm{d}V/\\mathrm{d}\\omega(\\omega_n) = 0`, real and imaginary parts of
    the phasor at each
    zero.  Verified (humps equal to `vtol`, zeros exact, on a grid; see
    ``tests/test_families.py``) for ``zeta`` in [0, 0.5] with ``vtol`` in
    [0.01, 0.15], and ``zeta`` in [0, 0.45] with ``vtol`` up to 0.2.
    Beyond (``zeta`` about 0.46 for ``vtol = 0.2``) the upper zero
    escapes to high frequency as the last two impulses merge, the system
    has no solution and the constructor raises ``ValueError``.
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

    def __init__(self, wn, zeta=0.0, *, vtol=None, name=None):
        super().__init__(wn, zeta, vtol, name)


class TwoHumpEI(_ExtraInsensitive):
    __doc__ = """Two-hump extra-insensitive shaper: four impulses, exact at any damping.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``TwoHumpEI.from_hz(fn, ...)``.

    The residual vibration is zero at the design mode and has two humps
    (local maxima) of exactly `vtol`, one on each side, with an exact
    zero beyond each hump.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.4].  Default 0.
    vtol : float, optional
        Hump height (tolerable residual vibration ratio), in (0, 1);
        default ``ct.config.defaults['shapers.vtol']`` (0.05).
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
        If `zeta` is above 0.4, `vtol` outside [0.001, 0.3], another
        argument is out of range, or no design exists for this `zeta` and
        `vtol` (see Notes).

    Notes
    -----
    Undamped: :math:`X = (V^2 (\\sqrt{1 - V^2} + 1))^{1/3}`,
    :math:`A_1 = (3 X^2 + 2 X + 3 V^2) / (16 X)`, ``A2 = 1/2 - A1``,
    amplitudes ``[A1, A2, A2, A1]`` at ``[0, 0.5, 1, 1.5] T``,
    :math:`T = 2\\pi / \\omega_n`.  Unknowns (10): three amplitudes, three times, two
    hump and two outer-zero frequencies; equations (10): phasor zero at
    ``wn`` and at the two outer zeros (2 each), :math:`V = v_\\mathrm{tol}`
    and :math:`\\mathrm{d}V/\\mathrm{d}\\omega = 0` at each hump.  Verified (humps equal
    to `vtol`, zeros
    exact, on a grid; see ``tests/test_families.py``) for ``zeta`` in
    [0, 0.4] with ``vtol`` in [0.01, 0.05], ``zeta`` in [0, 0.25] with
    ``vtol`` up to 0.1, and ``zeta`` in [0, 0.2] with ``vtol`` up to 0.2.
    Beyond (``zeta`` about 0.29 for ``vtol = 0.1``, 0.24 for 0.15, 0.2
    for 0.2) the upper outer zero escapes to high frequency as the last
    two impulses merge, the system has no solution and the constructor
    raises ``ValueError``.
    """ + _EI_NOTES + """
    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.TwoHumpEI(1.0).amplitudes.round(4)
    array([0.1598, 0.3402, 0.3402, 0.1598])
    """

    _kind = "TwoHumpEI"

    def __init__(self, wn, zeta=0.0, *, vtol=None, name=None):
        super().__init__(wn, zeta, vtol, name)


class ThreeHumpEI(_ExtraInsensitive):
    __doc__ = """Three-hump extra-insensitive shaper: five impulses, exact with damping.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``ThreeHumpEI.from_hz(fn, ...)``.

    The residual vibration equals `vtol` at the design mode (the middle
    hump, a local maximum) and has two more humps of exactly `vtol`, one
    on each side; it is exactly zero between adjacent humps and below the
    lower hump (and, for ``zeta <= 0.25``, above the upper hump).

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.3].  Default 0.
    vtol : float, optional
        Hump height (tolerable residual vibration ratio), in (0, 1);
        default ``ct.config.defaults['shapers.vtol']`` (0.05).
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
        If `zeta` is above 0.3, `vtol` outside [0.001, 0.3], another
        argument is out of range, or no design exists for this `zeta` and
        `vtol` (see Notes).

    Notes
    -----
    Undamped: :math:`A_1 = (1 + 3V + 2 \\sqrt{2V (V + 1)}) / 16`,
    ``A2 = (1 - V) / 4``, ``A3 = 1 - 2 (A1 + A2)``, amplitudes
    ``[A1, A2, A3, A2, A1]`` at ``[0, 0.5, 1, 1.5, 2] T``,
    :math:`T = 2\\pi / \\omega_n`.

    For ``zeta <= 0.25``: unknowns (14): four amplitudes, four times, two
    side-hump and four zero frequencies; equations (14):
    :math:`V = v_\\mathrm{tol}` and
    :math:`\\mathrm{d}V/\\mathrm{d}\\omega = 0` at the three humps, the phasor zero at
    the four zeros.
    This system has no solution beyond ``zeta`` of about 0.28 (0.2 for
    ``vtol = 0.1``): the outermost upper zero escapes to high frequency
    while the last two impulses close up into a pair that cancels there.

    For ``zeta > 0.25`` the continuation stops at ``zeta = 0.25`` exactly
    and switches: the outer upper zero and its frequency are dropped and
    the last impulse spacing ``T_4 - T_3`` is held at its value at
    ``zeta = 0.25``.  Unknowns (13): four amplitudes, four times, two
    side-hump and three zero frequencies; equations (13): the hump
    conditions, the phasor zero at the three remaining zeros and
    :math:`T_4 - T_3 = (T_4 - T_3)|_{\\zeta=0.25}`.  The design is continuous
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
    for 0.2) and the constructor raises ``ValueError``.
    """ + _EI_NOTES + """
    Examples
    --------
    >>> import control_shapers as cs
    >>> cs.ThreeHumpEI(1.0).amplitudes.round(4)
    array([0.1124, 0.2375, 0.3002, 0.2375, 0.1124])
    """

    _kind = "ThreeHumpEI"

    def __init__(self, wn, zeta=0.0, *, vtol=None, name=None):
        super().__init__(wn, zeta, vtol, name)
