"""Unity-magnitude (negative) shapers for on-off actuators: UMZV, UMZVD.

Amplitudes alternate ``+1, -1, ..., +1``; the times solve the
residual-vibration conditions exactly, continued in the damping ratio
with the method of the EI family.
"""

import functools

import numpy as np

from .. import _validate
from ..shapers._vibration import _vibration_phasor
from ._modal import _design_frequency, _ModalShaper
from .ei import _SOLVE_TOL, _EIProblem

__all__ = ["UMZV", "UMZVD"]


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

    def __init__(self, wn, zeta, name):
        wn = _design_frequency(wn)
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

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``UMZV.from_hz(fn, ...)``.

    Three impulses of amplitudes ``+1, -1, +1`` at times :math:`0, t_1, t_2`
    chosen so that the residual vibration of the mode is exactly zero.
    Undamped: :math:`t_1 = T/6`, :math:`t_2 = T/3` with
    :math:`T = 2\\pi / \\omega_n` (duration
    a third of the period, against half a damped period for :class:`ZV`).

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.7].  Default 0.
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

    def __init__(self, wn, zeta=0.0, *, name=None):
        super().__init__(wn, zeta, name)


class UMZVD(_UnityMagnitude):
    __doc__ = """Unity-magnitude ZVD shaper: ``+1, -1, +1, -1, +1``, zero slope.

    The mode is given by its undamped natural frequency `wn` in rad/s;
    for one in hertz use ``UMZVD.from_hz(fn, ...)``.

    Five impulses of alternating sign whose times make the residual
    vibration and its derivative with respect to the frequency exactly
    zero at the design mode.  Undamped: times ``[0, 0.0895, 0.3662,
    0.6430, 0.7325] T`` (:math:`T = 2\\pi / \\omega_n`), shorter than :class:`ZVD`'s
    ``T``.

    Parameters
    ----------
    wn : float
        Undamped natural frequency of the mode in rad/s, > 0 (for one in
        hertz, use :meth:`from_hz`), in [1e-100, 1e100] rad/s.
    zeta : float, optional
        Damping ratio of the mode, in [0, 0.5].  Default 0.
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
    >>> um = cs.UMZVD.from_hz(1.0)
    >>> um.times.round(4)
    array([0.    , 0.0895, 0.3662, 0.643 , 0.7325])
    >>> bool(um.duration < cs.ZVD.from_hz(1.0).duration)
    True
    """

    _kind = "UMZVD"

    def __init__(self, wn, zeta=0.0, *, name=None):
        super().__init__(wn, zeta, name)
