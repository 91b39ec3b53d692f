"""Multi-mode time-delay filters cancelling several pole pairs (Eqs. 6-7).

:func:`from_poles` solves the paper's nonlinear equations for the
shortest filter whose zeros cancel the given poles (with a chosen
multiplicity) and returns a :class:`MultiModeFilter`.
"""

import control as ct
import numpy as np
from scipy.optimize import root
from scipy.stats import qmc

from .. import _validate
from ..plants._poles import STABLE_RTOL, continuous_poles, oscillatory_poles
from ..shapers.shaper import Shaper

__all__ = ["from_poles", "MultiModeFilter"]


# Starts of the multistart search of from_poles (deterministic).
_POLE_STARTS = 256
# |H(s_i)| accepted as a cancellation (relative to sum |A_i|).
_POLE_TOL = 1e-11


def _pole_list(poles):
    """Upper-half-plane stable complex poles from a list or a system."""
    if isinstance(poles, (ct.StateSpace, ct.TransferFunction)):
        candidates = continuous_poles(_validate.statespace(poles, "poles"))
    else:
        try:
            candidates = np.asarray(poles, dtype=complex).reshape(-1)
        except (TypeError, ValueError):
            raise TypeError("poles must be a sequence of complex numbers or "
                            "a control.StateSpace/TransferFunction") from None
        if candidates.size == 0:
            raise ValueError("poles must not be empty")
        if not np.all(np.isfinite(candidates)):
            raise ValueError("poles must be finite")
    scale = np.maximum(1.0, np.abs(candidates))
    unstable = candidates.real > STABLE_RTOL * scale
    if np.any(unstable):
        bad = candidates[unstable]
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

    Parameters
    ----------
    amplitudes, times : array_like
        The impulse amplitudes and times (s), as for :class:`Shaper`.
    poles : array_like of complex
        The cancelled poles (one of each conjugate pair, Im > 0), rad/s.
    multiplicity : int
        Multiplicity of each zero of the filter at the poles.
    name : str, optional
        Name of the filter.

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
    r"""Re/Im of :math:`d^r H / \mathrm{ds}^r (s_i)`, ``r < multiplicity``, every
        pole."""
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
    r"""Multi-mode time-delay filter whose zeros cancel given poles.

    Solves the nonlinear equations of the paper's Eqs. (6)-(7): the filter
    :math:`A_0 + A_1 e^{-s T_1} + \dots + A_{k-1} e^{-s T_{k-1}}` with
    :math:`\sum A_i = 1` must vanish at every pole pair
    :math:`s_i = -\zeta_i \omega_{n,i} \pm j \omega_{n,i} \sqrt{1 - \zeta_i^2}` (and,
    for the
    robust filter, so must its first ``multiplicity - 1`` derivatives with
    respect to ``s``).  With ``m`` pole pairs that is ``2 m r`` real
    equations plus the sum; :math:`k = m r + 1` impulses give as many
    unknowns (``k`` amplitudes, ``k - 1`` free times after ``T_0 = 0``),
    the fewest for which the system is square.

    Parameters
    ----------
    poles : array_like of complex, or control.StateSpace or control.TransferFunction
        The poles to cancel, in rad/s: a list (conjugates optional, each
        pair counted once) or a python-control system, whose poles
        ``ct.poles(sys)`` are used (for a discrete-time system their
        continuous equivalents :math:`\log(z) / \Delta t`; a real :math:`z`, a negative
        one too, is a real pole).  Real poles (:math:`\operatorname{Im} s \le 10^{-9}
        \max(1, |s|)`) are ignored (they do not oscillate); repeated pairs
        (within :math:`10^{-5} |s|`) are counted once, the same rule as
        :func:`from_plant`.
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
        ``wn``, ``zeta`` and ``multiplicity``).  :math:`|H(s_i)|` (and the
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
    filters (:math:`\prod_i` ``TimeDelayFilter(wn_i, zeta_i, order=r)``),
    whose duration is the sum of the single durations, with fewer impulses
    (:math:`m r + 1` instead of :math:`(r + 1)^m`).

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
    _validate.boolean(positive, "positive")
    upper = _pole_list(poles)
    m, r = upper.size, multiplicity
    k = m * r + 1
    # Times in units of 1 / (slowest undamped natural frequency).
    unit = 1.0 / np.abs(upper[0])
    scaled = upper * unit
    cascade = r * np.sum(np.pi / scaled.imag)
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
