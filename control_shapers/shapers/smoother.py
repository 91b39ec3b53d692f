r"""The smoother: a continuous, piecewise-polynomial command kernel.

A smoother is the filter :math:`H(s) = \int w(t) e^{-s t} \,\mathrm{d}t` of a kernel
``w(t)`` that is a polynomial on each piece :math:`[t_k, t_{k+1}]` of its
support.  It plays the part of a :class:`~control_shapers.Shaper` whose
impulses are spread over time: a step through it is the smooth command
:math:`u(t) = \int_0^t w`, without steps, and its frequency response falls
off at high frequencies where an impulse sequence's does not.

Everything is exact: the residual vibration and the frequency response
are sums of closed-form integrals of a polynomial times an exponential
(no quadrature); the cascade with a shaper or another smoother is again a
piecewise polynomial; the FIR filter of a sampled, zero-order-held command
has the exact integrals of the kernel over the sample intervals as taps.
"""

import math
import numbers

import control as ct
import numpy as np
from scipy.interpolate import BSpline

from .. import _validate
from ._export import (
    _check_c_name,
    _smoother_from_json,
    _smoother_to_json,
    _to_c,
)
from ._impulses import _sampled_command
from ._lti import _LTIProtocol
from ._value import _ValueType
from .shaper import Shaper

__all__ = ["Smoother"]

# Breakpoints closer than this (relative to the duration) are one: cascades
# produce equal breakpoints up to rounding.
_BREAK_RTOL = 1e-12
# Evaluation points per block of the closed-form integrals.
_BLOCK = 4096



# -- closed-form integrals ---------------------------------------------------
def _moments(z, degree):
    r""":math:`J_j(z) = \int_0^1 u^j e^{z u} \,\mathrm{d}u` for ``j = 0..degree``.

    A power series for small :math:`|z|` (its terms stay below :math:`e^{|z|}`)
    and the forward recurrence :math:`J_j = (e^{z} - j J_{j-1}) / z` beyond
    ``R``: the recurrence multiplies rounding errors by :math:`j / |z|` per
    step, at most :math:`\mathrm{degree}! / R^{\mathrm{degree}}` in all, kept of order
    one by
    ``R >= 0.4 (degree + 1)``.  Returns shape ``z.shape + (degree + 1,)``.
    """
    z = np.asarray(z, dtype=complex)
    out = np.empty(z.shape + (degree + 1,), dtype=complex)
    radius = max(4.0, 0.4 * (degree + 1))
    small = np.abs(z) < radius
    if np.any(small):
        zs = z[small]
        # R**m / m! < 1e-19 beyond this many terms.
        nterms = int(np.ceil(np.e * radius)) + 26
        m = np.arange(nterms)
        powers = np.cumprod(np.concatenate(
            [np.ones(zs.shape + (1,), dtype=complex),
             np.broadcast_to(zs[..., None], zs.shape + (nterms - 1,))
             / m[1:]], axis=-1), axis=-1)
        j = np.arange(degree + 1)
        weights = 1.0 / (j[:, None] + m[None, :] + 1.0)
        out[small] = powers @ weights.T
    big = ~small
    if np.any(big):
        zb = z[big]
        with np.errstate(over="ignore", invalid="ignore"):
            ez = np.exp(zb)
            acc = (ez - 1.0) / zb
            cols = [acc]
            for j in range(1, degree + 1):
                acc = (ez - j * acc) / zb
                cols.append(acc)
        out[big] = np.stack(cols, axis=-1)
    return out


def _reflect_matrix(degree):
    r"""``R`` with :math:`p(1 - v) = \sum_i (R b)_i v^i` for :math:`p(u) = \sum_j
    b_j u^j`."""
    out = np.zeros((degree + 1, degree + 1))
    for j in range(degree + 1):
        for i in range(j + 1):
            out[i, j] = math.comb(j, i) * (-1.0) ** i
    return out


def _piece_phasors(breaks, coefficients, rate, decay_to=None):
    r"""Per-piece integrals :math:`\int_{\mathrm{piece}} w(t) e^{\mathrm{rate} t}
        \,\mathrm{d}t` (summed).

    ``rate`` is a complex array (any shape).  With ``decay_to`` (a time
    ``T``), the integrand is :math:`w(t) e^{\mathrm{rate} (t - T)}` and every piece's
    exponent is taken relative to its own right end, so that for
    ``Re(rate) >= 0`` no exponential exceeds 1 (the residual vibration).
    """
    rate = np.asarray(rate, dtype=complex)
    shape = rate.shape
    flat = rate.reshape(-1)
    degree = coefficients.shape[1] - 1
    h = np.diff(breaks)
    left = breaks[:-1]
    out = np.zeros(flat.size, dtype=complex)
    if decay_to is not None:
        reflected = coefficients @ _reflect_matrix(degree).T
    for start in range(0, flat.size, _BLOCK):
        r = flat[start:start + _BLOCK, None]
        if decay_to is None:
            # integral_0^h p(x/h) exp(r (t_k + x)) dx
            with np.errstate(over="ignore", invalid="ignore"):
                moments = _moments(r * h, degree)
                terms = np.einsum("pkj,kj->pk", moments, coefficients)
                out[start:start + _BLOCK] = (
                    np.exp(r * left) * h * terms).sum(axis=1)
        else:
            # exp(r (t_{k+1} - T)) integral_0^1 p(1 - v) exp(-r h v) h dv
            right = breaks[1:]
            moments = _moments(-r * h, degree)
            terms = np.einsum("pkj,kj->pk", moments, reflected)
            out[start:start + _BLOCK] = (
                np.exp(r * (right - decay_to)) * h * terms).sum(axis=1)
    return out.reshape(shape)


# -- piecewise-polynomial algebra ---------------------------------------------
def _merge_breaks(points, scale):
    """Sorted distinct breakpoints, merging those within rounding."""
    points = np.sort(np.asarray(points, dtype=float))
    tol = _BREAK_RTOL * max(scale, np.finfo(float).tiny)
    keep = np.concatenate(([True], np.diff(points) > tol))
    return points[keep]


def _local_on(breaks, coefficients, lo, hi):
    """Local coefficients (powers of ``(t - lo)/(hi - lo)``) of the kernel
    on ``[lo, hi]``, which lies inside one piece (zero outside the
    support)."""
    degree = coefficients.shape[1] - 1
    mid = 0.5 * (lo + hi)
    if mid <= breaks[0] or mid >= breaks[-1]:
        return np.zeros(degree + 1)
    k = int(np.clip(np.searchsorted(breaks, mid, side="right") - 1, 0,
                    breaks.size - 2))
    h = breaks[k + 1] - breaks[k]
    # u = a + b v with v in [0, 1].
    a = (lo - breaks[k]) / h
    b = (hi - lo) / h
    poly = np.polynomial.Polynomial(coefficients[k])
    return _padded(poly(np.polynomial.Polynomial([a, b])).coef, degree)


def _padded(coef, degree):
    out = np.zeros(degree + 1)
    coef = np.asarray(coef, dtype=float)[:degree + 1]
    out[:coef.size] = coef
    return out


def _resample(pieces, scale):
    """Sum kernels given as ``(breaks, coefficients, weight, shift)`` on
    one common set of breakpoints (exact: each is a polynomial there)."""
    degree = max(c.shape[1] for _, c, _, _ in pieces) - 1
    points = np.concatenate([b + shift for b, _, _, shift in pieces])
    breaks = _merge_breaks(points, scale)
    coefficients = np.zeros((breaks.size - 1, degree + 1))
    for b, c, weight, shift in pieces:
        for k in range(breaks.size - 1):
            lo, hi = breaks[k] - shift, breaks[k + 1] - shift
            if hi <= b[0] or lo >= b[-1]:
                continue
            coefficients[k] += weight * _padded(_local_on(b, c, lo, hi),
                                                degree)
    return breaks, coefficients


def _convolve_pieces(p, h1, q, h2):
    """The convolution of ``p(x / h1)`` on ``[0, h1]`` with ``q(y / h2)`` on
    ``[0, h2]``: a list of ``(lo, hi, Polynomial in t)`` on ``[0, h1 + h2]``.
    """
    P = np.polynomial.Polynomial
    a = P(p)(P([0.0, 1.0 / h1]))  # p in powers of x
    b = P(q)(P([0.0, 1.0 / h2]))  # q in powers of y
    t = P([0.0, 1.0])
    lo_edge, hi_edge = sorted((h1, h2))
    out = []
    # On each sub-interval the limits of x are 0 or t - h2, and h1 or t.
    for lo, hi in ((0.0, lo_edge), (lo_edge, hi_edge), (hi_edge, h1 + h2)):
        if hi - lo <= 0:
            continue
        mid = 0.5 * (lo + hi)
        lower = P([0.0]) if mid <= h2 else t - h2
        upper = t if mid <= h1 else P([h1])
        total = P([0.0])
        # integral a(x) b(t - x) dx = sum_ij a_i b_j integral x^i (t-x)^j
        for i, ai in enumerate(a.coef):
            for j, bj in enumerate(b.coef):
                if ai == 0 or bj == 0:
                    continue
                for m in range(j + 1):
                    n = i + m + 1
                    term = (math.comb(j, m) * (-1.0) ** m * ai * bj / n
                            * t ** (j - m))
                    total = total + term * (upper ** n - lower ** n)
        out.append((lo, hi, total))
    return out


class Smoother(_LTIProtocol, _ValueType):
    r"""Piecewise-polynomial kernel ``w(t)``: a continuous command filter.

    :math:`H(s) = \int w(t) e^{-s t} dt` with :math:`w` a polynomial on
    each piece :math:`[t_k, t_{k+1}]` and zero outside :math:`[t_0, t_n]`.

    Parameters
    ----------
    breakpoints : array_like
        Piece edges ``t_0 < t_1 < ... < t_n`` in seconds, finite, ``t_0 >=
        0`` (at least two).
    coefficients : array_like
        Array ``(n, d + 1)``: row ``k`` holds the coefficients of
        :math:`w(t_k + u (t_{k+1} - t_k))` in increasing powers of the local
        variable ``u`` in [0, 1], in 1/s (the kernel's unit).
    name : str, optional
        Name used in printouts and plot legends.

    Attributes
    ----------
    breakpoints : ndarray
        Piece edges in seconds (read-only, increasing).
    coefficients : ndarray
        Local polynomial coefficients per piece (read-only).
    degree : int
        Polynomial degree of the pieces.
    duration : float
        End of the support in seconds (the delay the smoother adds).
    name : str or None
        The smoother's name.
    sysname : str
        Name shown in python-control's plot legends.
    omega, frdata, magnitude, phase : ndarray
        python-control's frequency-response data of the smoother: the
        frequencies (rad/s), the exact response, its magnitude and phase
        (rad).
    input_labels, output_labels : list of str
        The signal names python-control gives a SISO element.
    dt, ninputs, noutputs, plot_phase, squeeze, title
        python-control's attributes of a continuous-time SISO element
        (0, 1, 1 and None for its plot defaults).

    Notes
    -----
    The area ``integral w`` is the DC gain (1 for a smoother built by
    :meth:`from_bspline`; the constructor does not normalise).  A step
    through the smoother is :math:`u(t) = \int_0^t w`; its slope is ``w``.
    ``a * b`` cascades a smoother with a :class:`Shaper` or another
    smoother (exact: a shifted sum, or the convolution of the pieces) and
    ``c * a`` scales by a number.  ``ct.frequency_response(smoother,
    omega)`` and ``ct.bode_plot(smoother)`` give the exact response.
    The residual vibration, the frequency response and the FIR taps are
    closed-form integrals of polynomials times exponentials.

    Examples
    --------
    The triangle on [0, 2] s (two ramps), unit area:

    >>> import control_shapers as cs
    >>> tri = cs.Smoother([0.0, 1.0, 2.0], [[0.0, 1.0], [1.0, -1.0]])
    >>> tri.duration, round(tri.dcgain(), 12)
    (2.0, 1.0)
    >>> round(float(tri.residual_vibration(6.283185307179586)), 12)
    0.0
    """

    def __init__(self, breakpoints, coefficients, *, name=None):
        breaks = _validate.real_array(breakpoints, "breakpoints",
                                      finite=True)
        if breaks.ndim != 1 or breaks.size < 2:
            raise ValueError("breakpoints must be a 1-D array of at least "
                             "two times (seconds)")
        if breaks[0] < 0:
            raise ValueError("breakpoints must be >= 0")
        if np.any(np.diff(breaks) <= 0):
            raise ValueError("breakpoints must be strictly increasing")
        coef = _validate.real_array(coefficients, "coefficients",
                                    finite=True)
        if coef.ndim != 2 or coef.shape[0] != breaks.size - 1 \
                or coef.shape[1] < 1:
            raise ValueError(
                f"coefficients must have shape (len(breakpoints) - 1, "
                f"degree + 1) = ({breaks.size - 1}, d + 1), got "
                f"{coef.shape}")
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name must be a string, got {type(name).__name__}")
        with np.errstate(over="ignore"):
            area = float(np.sum(np.diff(breaks)
                                * (coef / np.arange(1, coef.shape[1] + 1))
                                .sum(axis=1)))
        if not math.isfinite(area):
            raise ValueError("the kernel's area is not a finite number: "
                             "coefficients or breakpoints too large")
        breaks.setflags(write=False)
        coef.setflags(write=False)
        self._breaks = breaks
        self._coef = coef
        self._name = name

    # -- constructors ------------------------------------------------------
    @classmethod
    def from_bspline(cls, coefficients, duration, *, degree=3, name=None):
        r"""Positive smoother from B-spline coefficients on uniform knots.

        :math:`w(t) = c \sum_i a_i B_i(t)` with the clamped B-spline basis
        ``B_i`` of `degree` on ``len(coefficients) - degree`` equal pieces
        of ``[0, duration]``, and ``c`` the factor that makes the area 1.
        Each ``B_i >= 0``, so ``a_i >= 0`` makes the kernel positive;
        :math:`w(0) = a_0 c` and :math:`w(\mathrm{duration}) = a_\mathrm{last} c`.

        Parameters
        ----------
        coefficients : array_like
            B-spline coefficients ``a_i >= 0``, finite, not all zero; at
            least ``degree + 1`` of them.
        duration : float
            Length of the support in seconds (> 0).
        degree : int, optional
            Polynomial degree of each piece, 0 to 12 (default 3).
        name : str, optional
            Name of the smoother.

        Returns
        -------
        Smoother
            Unit area, support ``[0, duration]``.

        Raises
        ------
        ValueError
            For a negative, non-finite or all-zero coefficient, too few
            coefficients, or a bad `duration` or `degree`.

        Examples
        --------
        >>> import control_shapers as cs
        >>> sm = cs.Smoother.from_bspline([0, 1, 1, 0], 1.0, degree=3)
        >>> len(sm.breakpoints) - 1, round(sm.dcgain(), 12)
        (1, 1.0)
        """
        degree = _validate.count(degree, "degree", minimum=0)
        if degree > 12:
            raise ValueError(f"degree must be <= 12, got {degree}")
        duration = _validate.positive(duration, "duration")
        a = _validate.real_array(coefficients, "coefficients", finite=True)
        if a.ndim != 1 or a.size < degree + 1:
            raise ValueError(f"coefficients must be a 1-D array of at least "
                             f"degree + 1 = {degree + 1} numbers")
        if np.any(a < 0):
            raise ValueError("coefficients must be >= 0 (a positive kernel)")
        if not np.any(a > 0):
            raise ValueError("coefficients must not all be zero")
        breaks, coef = _bspline_pieces(a.size - degree, degree)
        coef = np.tensordot(a, coef, axes=1)
        area = float(np.sum(np.diff(breaks)
                            * (coef / np.arange(1, degree + 2)).sum(axis=1)))
        return cls(breaks * duration, coef / (area * duration), name=name)

    @classmethod
    def from_polynomial(cls, coefficients, duration, *, name=None):
        r"""Single-piece smoother :math:`w(t) = \sum_j c_j (t / \mathrm{duration})^j`.

        Parameters
        ----------
        coefficients : array_like
            Coefficients ``c_j`` in 1/s, increasing powers of the
            normalised time ``t / duration`` in [0, 1]; finite.
        duration : float
            Length of the support in seconds (> 0).
        name : str, optional
            Name of the smoother.

        Returns
        -------
        Smoother
            The kernel on ``[0, duration]`` (not normalised: its area is
            :meth:`dcgain`).

        Examples
        --------
        >>> import control_shapers as cs
        >>> box = cs.Smoother.from_polynomial([2.0], 0.5)
        >>> round(box.dcgain(), 12)
        1.0
        """
        duration = _validate.positive(duration, "duration")
        coef = _validate.real_array(coefficients, "coefficients",
                                    finite=True)
        if coef.ndim != 1 or coef.size < 1:
            raise ValueError("coefficients must be a non-empty 1-D array")
        return cls([0.0, duration], coef[None, :], name=name)

    # -- data --------------------------------------------------------------
    @property
    def breakpoints(self):
        """Piece edges in seconds (read-only array, increasing)."""
        return self._breaks.view()

    @property
    def coefficients(self):
        """Local polynomial coefficients per piece (read-only, ``(n, d+1)``,
        increasing powers of the local variable in [0, 1], 1/s)."""
        return self._coef.view()

    @property
    def name(self):
        """Name of the smoother (str or None)."""
        return self._name

    @property
    def degree(self):
        """Polynomial degree of the pieces (int)."""
        return self._coef.shape[1] - 1

    @property
    def duration(self):
        """End of the support in seconds (the delay the smoother adds)."""
        return float(self._breaks[-1])

    def __len__(self):
        return self._coef.shape[0]

    def with_name(self, name):
        """Return the same kernel under another name.

        Parameters
        ----------
        name : str or None
            The new name.

        Returns
        -------
        Smoother
            Same breakpoints and coefficients, new name.
        """
        return Smoother(self._breaks, self._coef, name=name)

    def __repr__(self):
        name = f", name={self._name!r}" if self._name is not None else ""
        return (f"Smoother({len(self)} piece(s) of degree {self.degree}, "
                f"duration {self.duration:.6g} s{name})")

    __str__ = __repr__

    def kernel(self, timepts):
        """The kernel ``w(t)`` (1/s) at times `timepts` (seconds).

        Parameters
        ----------
        timepts : array_like
            Times in seconds (any shape), finite.

        Returns
        -------
        ndarray
            ``w`` at each time; 0 outside the support (a piece includes
            its left end).

        Examples
        --------
        >>> import control_shapers as cs
        >>> tri = cs.Smoother([0.0, 1.0, 2.0], [[0.0, 1.0], [1.0, -1.0]])
        >>> tri.kernel([0.5, 1.0, 1.5, 3.0])
        array([0.5, 1. , 0.5, 0. ])
        """
        t = _validate.real_array(timepts, "timepts", finite=True)
        k = np.clip(np.searchsorted(self._breaks, t, side="right") - 1, 0,
                    len(self) - 1)
        h = np.diff(self._breaks)[k]
        u = (t - self._breaks[k]) / h
        value = np.zeros(t.shape)
        for j in range(self.degree, -1, -1):
            value = value * u + self._coef[k, j]
        inside = (t >= self._breaks[0]) & (t < self._breaks[-1])
        return np.where(inside, value, 0.0)

    # -- comparison and algebra -------------------------------------------
    def allclose(self, other, rtol=1e-9, atol=1e-12):
        """True if `other` has the same pieces within tolerance.

        Parameters
        ----------
        other : Smoother
            The smoother to compare with.
        rtol, atol : float
            Tolerances of :func:`numpy.allclose` on breakpoints and
            coefficients.

        Returns
        -------
        bool
            False for a non-smoother or different numbers of pieces or
            degrees.
        """
        return self._allclose(other, rtol, atol)

    def _compared(self):
        # The coefficients' shape fixes the breakpoints' (pieces + 1).
        return self._coef, self._breaks

    def __mul__(self, other):
        if isinstance(other, Smoother):
            return self._convolve(other)
        if isinstance(other, Shaper):
            return self._shifted_sum(other)
        if isinstance(other, ct.InputOutputSystem):
            return self._series(other, shaper_first=False)
        if isinstance(other, numbers.Real) and not isinstance(
                other, (bool, np.bool_)):
            return Smoother(self._breaks, float(other) * self._coef,
                            name=self._name)
        return NotImplemented

    def _shifted_sum(self, shaper):
        pieces = [(self._breaks, self._coef, amp, time)
                  for amp, time in shaper]
        scale = self.duration + shaper.duration
        breaks, coef = _resample(pieces, scale)
        return Smoother(breaks, coef, name=self._joined_name(shaper))

    def _convolve(self, other):
        P = np.polynomial.Polynomial
        h1, h2 = np.diff(self._breaks), np.diff(other._breaks)
        parts = []
        for i in range(len(self)):
            for j in range(len(other)):
                shift = self._breaks[i] + other._breaks[j]
                for lo, hi, poly in _convolve_pieces(
                        self._coef[i], h1[i], other._coef[j], h2[j]):
                    # In powers of the local variable of [lo, hi].
                    local = poly(P([lo, hi - lo])).coef
                    parts.append((shift + lo, shift + hi, local))
        degree = self.degree + other.degree + 1
        scale = self.duration + other.duration
        breaks = _merge_breaks(
            [x for lo, hi, _ in parts for x in (lo, hi)], scale)
        coef = np.zeros((breaks.size - 1, degree + 1))
        for lo, hi, local in parts:
            sub = (np.array([lo, hi]), _padded(local, degree)[None, :])
            for k in range(breaks.size - 1):
                if breaks[k + 1] <= lo or breaks[k] >= hi:
                    continue
                coef[k] += _local_on(sub[0], sub[1], breaks[k],
                                     breaks[k + 1])
        return Smoother(breaks, coef, name=self._joined_name(other))

    # -- frequency domain --------------------------------------------------
    def __call__(self, s, squeeze=None, warn_infinite=True):
        r"""Evaluate :math:`H(s) = \int w(t) e^{-s t} \,\mathrm{d}t` at complex `s`.

        Parameters
        ----------
        s : complex or array_like
            Laplace variable in rad/s (any shape), finite.
        squeeze : bool, optional
            False gives the shape ``(1, 1) + s.shape``; None or True the
            shape of `s`.
        warn_infinite : bool, optional
            Ignored (python-control's signature).

        Returns
        -------
        complex or ndarray
            ``H(s)``, exact (closed-form integrals).  For very negative
            ``Re s`` the value can overflow to a complex infinity.

        Examples
        --------
        >>> import control_shapers as cs
        >>> box = cs.Smoother.from_polynomial([1.0], 1.0)
        >>> complex(box(0.0))
        (1+0j)
        """
        return self._at_points(s, squeeze, lambda s: _piece_phasors(
            self._breaks, self._coef, -s))

    def to_frd(self, omega, *, name=None):
        """Exact frequency response as a ``ct.FrequencyResponseData``.

        Parameters
        ----------
        omega : array_like
            Frequencies in rad/s (> 0).
        name : str, optional
            System name; defaults to the smoother's name.

        Returns
        -------
        control.FrequencyResponseData
            The response ``H(j omega)``.

        Examples
        --------
        >>> import control_shapers as cs
        >>> box = cs.Smoother.from_polynomial([1.0], 1.0, name='box')
        >>> import numpy as np
        >>> float(np.ravel(box.to_frd([1e-9]).magnitude)[0])
        1.0
        """
        return self._frd(omega, name or self._name or "smoother")

    def dcgain(self):
        """DC gain ``H(0)``: the kernel's area.

        Returns
        -------
        float
            ``integral w(t) dt``.
        """
        h = np.diff(self._breaks)
        return float(np.sum(h * (self._coef / np.arange(
            1, self.degree + 2)).sum(axis=1)))

    def _isstatic(self):
        return False

    def default_omega(self, omega_num=None):
        r"""Default frequency grid of the smoother's Bode plot, rad/s.

        From a decade below :math:`\pi / T` (:math:`T` the duration) to two
        decades above
        :math:`2\pi / h` (:math:`h` the shortest piece), whole decades.

        Parameters
        ----------
        omega_num : int, optional
            Number of points; default
            ``ct.config.defaults['freqplot.number_of_samples']``.

        Returns
        -------
        ndarray
            Increasing frequencies in rad/s.
        """
        if omega_num is None:
            omega_num = ct.config.defaults["freqplot.number_of_samples"]
        omega_num = _validate.grid_count(omega_num, "omega_num")
        length = self.duration - float(self._breaks[0])
        shortest = float(np.diff(self._breaks).min())
        low = np.floor(np.log10(np.pi / length) - 1)
        high = np.ceil(np.log10(2 * np.pi / shortest) + 1)
        return np.logspace(low, high, int(omega_num))

    # -- residual vibration ------------------------------------------------
    def residual_vibration(self, wn, zeta=0.0):
        r"""Residual vibration ratio of a second-order mode, exact.

        For a unit step through the smoother into the mode
        :math:`\omega_n^2 / (s^2 + 2 \zeta \omega_n s + \omega_n^2)`, the amplitude of
        the
        vibration left after the kernel ends (``t >= duration``) relative
        to that of the unshaped step:
        :math:`V = |\int w(t) e^{-\zeta \omega_n (T - t)} e^{j \omega_d t}
        \,\mathrm{d}t|`, with
        ``T`` the duration and :math:`\omega_d = \omega_n \sqrt{1 - \zeta^2}` (the
        continuous form of :meth:`Shaper.residual_vibration`).

        Parameters
        ----------
        wn : float or array_like
            Undamped natural frequency, rad/s.
        zeta : float or array_like
            Damping ratio in [0, 1); broadcasts against `wn`.

        Returns
        -------
        float or ndarray
            ``V`` (1.0 = 100 %), broadcast shape of `wn` and `zeta`.

        Examples
        --------
        >>> import numpy as np
        >>> import control_shapers as cs
        >>> box = cs.Smoother.from_polynomial([1.0], 1.0)
        >>> float(box.residual_vibration(2 * np.pi)) < 1e-15
        True
        """
        wn = _validate.frequency_array(wn, "wn")
        zeta = _validate.damping_array(zeta, "zeta")
        try:
            wn, zeta = np.broadcast_arrays(wn, zeta)
        except ValueError:
            raise ct.ControlDimension(
                f"wn (shape {wn.shape}) and zeta (shape {zeta.shape}) must "
                "broadcast together") from None
        rate = wn * (zeta + 1j * np.sqrt(1 - zeta ** 2))
        value = np.abs(_piece_phasors(self._breaks, self._coef, rate,
                                      decay_to=self.duration))
        return value[()] if value.ndim == 0 else value

    # -- sampling ----------------------------------------------------------
    def taps(self, dt):
        r"""FIR taps of a zero-order-held command sampled at `dt`, exact.

        A command held at :math:`u[k]` over :math:`[k \Delta t, (k + 1) \Delta t)`
        gives,
        through the smoother, :math:`y(n \Delta t) = \sum_m c_m u[n - m]` with
        :math:`c_m = \int_{(m-1) \Delta t}^{m \Delta t} w(t) \,\mathrm{d}t` (``m >=
        1``): the
        exact samples of the continuous smoothed command.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0).

        Returns
        -------
        delays : ndarray of int
            ``1, 2, ..., ceil(duration / dt)`` (every sample the kernel
            touches, zero taps included).
        coefficients : ndarray
            ``c_m``, summing to :meth:`dcgain`.

        Examples
        --------
        >>> import control_shapers as cs
        >>> box = cs.Smoother.from_polynomial([1.0], 1.0)
        >>> box.taps(0.5)
        (array([1, 2]), array([0.5, 0.5]))
        """
        dt = _validate.positive(dt, "dt")
        count = self.duration / dt
        if not count <= 2 ** 31 - 2:
            raise ValueError(f"dt={dt!r} s gives {count:.3g} taps: use a "
                             "larger dt")
        last = max(1, int(math.ceil(count - 1e-9)))
        edges = np.arange(last + 1) * dt
        cumulative = self._integral_to(edges)
        return np.arange(1, last + 1), np.diff(cumulative)

    def _integral_to(self, t):
        r""":math:`\int_0^t w` at sorted times `t` (exact polynomial
        integrals)."""
        h = np.diff(self._breaks)
        j = np.arange(1, self.degree + 2)
        piece_area = h * (self._coef / j).sum(axis=1)
        before = np.concatenate(([0.0], np.cumsum(piece_area)))
        k = np.clip(np.searchsorted(self._breaks, t, side="right") - 1, 0,
                    len(self) - 1)
        u = np.clip((t - self._breaks[k]) / h[k], 0.0, 1.0)
        partial = h[k] * ((self._coef[k] / j) * u[:, None] ** j).sum(axis=1)
        out = before[k] + partial
        out = np.where(t <= self._breaks[0], 0.0, out)
        return np.where(t >= self._breaks[-1], before[-1], out)

    def digitize(self, dt, *, name=None):
        """The exact FIR filter at sample time `dt`, as a :class:`Shaper`.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0).
        name : str, optional
            Name of the result; default the smoother's name.

        Returns
        -------
        Shaper
            Impulses ``c_m`` at ``m dt`` (see :meth:`taps`): on the grid,
            so :class:`~control_shapers.deploy.StreamingShaper`,
            :meth:`Shaper.to_tf` and :meth:`Shaper.to_c` take it as is.

        Examples
        --------
        >>> import control_shapers as cs
        >>> box = cs.Smoother.from_polynomial([1.0], 1.0)
        >>> box.digitize(0.5)
        Shaper([0.5, 0.5], [0.5, 1. ])
        """
        delays, coefficients = self.taps(dt)
        return Shaper(coefficients, delays * dt,
                      name=self._name if name is None else name)

    def to_tf(self, dt, *, name=None, inputs=None, outputs=None):
        r"""Discrete FIR ``ct.TransferFunction`` of the sampled smoother.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0).
        name : str, optional
            System name (default the smoother's name).
        inputs, outputs : str, optional
            Signal names, as in :meth:`Shaper.to_tf`.

        Returns
        -------
        control.TransferFunction
            :math:`\sum_m c_m z^{-m}` with the taps of :meth:`taps`: the exact
            samples of the smoothed zero-order-held command.

        Examples
        --------
        >>> import control_shapers as cs
        >>> H = cs.Smoother.from_polynomial([1.0], 1.0).to_tf(0.5)
        >>> H.dt, round(float(H.dcgain()), 12)
        (0.5, 1.0)
        """
        return self.digitize(dt).to_tf(
            dt, name=name or self._name, inputs=inputs, outputs=outputs)

    # -- time domain -------------------------------------------------------
    def shape(self, timepts, inputs=1.0):
        r"""Smooth a sampled, zero-order-held command (exact samples).

        The command holds ``inputs[k]`` over :math:`[t_k, t_{k+1})` (zero
        before ``timepts[0]``); the result is the continuous smoothed
        command at ``timepts``, :math:`y[n] = \sum_m c_m u[n - m]` with the
        taps of :meth:`taps` (the output of
        :class:`~control_shapers.deploy.StreamingShaper`).

        Parameters
        ----------
        timepts : array_like
            Uniform, increasing time grid in seconds.
        inputs : float or array_like
            A number (a step from ``timepts[0]``) or an array whose last
            axis has ``len(timepts)`` samples.

        Returns
        -------
        ndarray
            The smoothed command, shape of `inputs` broadcast to the grid.

        Examples
        --------
        >>> import numpy as np
        >>> import control_shapers as cs
        >>> box = cs.Smoother.from_polynomial([1.0], 1.0)
        >>> box.shape(np.arange(4) * 0.5, 1.0)
        array([0. , 0.5, 1. , 1. ])
        """
        dt, inputs = _sampled_command(timepts, inputs, finite_times=True)
        delays, coefficients = self.taps(float(dt))
        n = inputs.shape[-1]
        out = np.zeros(inputs.shape)
        # The taps in increasing delay, as StreamingShaper sums them.
        for c, d in zip(coefficients.tolist(), delays.tolist()):
            if d < n:
                out[..., d:] += c * inputs[..., :n - d]
        return out

    # -- files -------------------------------------------------------------
    def to_json(self, *, indent=None):
        """The smoother as a JSON document that :meth:`from_json` reads.

        Parameters
        ----------
        indent : int, optional
            Indentation (as in :func:`json.dumps`); default one line.

        Returns
        -------
        str
            A JSON object with ``format`` (``"control_shapers.Smoother"``),
            ``version`` (1), ``name``, ``breakpoints`` (seconds) and
            ``coefficients`` (one list per piece); numbers are printed
            exactly (shortest round-trip decimals).

        Examples
        --------
        >>> import control_shapers as cs
        >>> sm = cs.Smoother.from_bspline([0, 1, 2, 1, 0], 0.3, name='s')
        >>> back = cs.Smoother.from_json(sm.to_json())
        >>> bool((back.coefficients == sm.coefficients).all())
        True
        """
        return _smoother_to_json(self._breaks, self._coef, self._name,
                                 indent)

    @classmethod
    def from_json(cls, text):
        """Read a smoother written by :meth:`to_json`.

        Parameters
        ----------
        text : str
            The JSON document.

        Returns
        -------
        Smoother
            Bit-identical to the smoother that wrote it.

        Raises
        ------
        ValueError
            If `text` is not JSON, a key is missing, unknown or of the
            wrong type, or the format or version is not this release's.
        TypeError
            If `text` is not a string.

        Examples
        --------
        >>> import control_shapers as cs
        >>> text = cs.Smoother.from_polynomial([1.0], 1.0).to_json()
        >>> cs.Smoother.from_json(text).duration
        1.0
        """
        breaks, coef, name = _smoother_from_json(text)
        return cls(breaks, coef, name=name)

    def to_c(self, dt, name="smoother"):
        """A C99 header running the smoother's FIR filter at `dt`.

        The filter of :meth:`digitize` written by :meth:`Shaper.to_c`: it
        reproduces :class:`~control_shapers.deploy.StreamingShaper` of
        the smoother bit for bit.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0).
        name : str, optional
            C identifier prefixed to every name in the header.

        Returns
        -------
        str
            The header's text.

        Examples
        --------
        >>> import control_shapers as cs
        >>> sm = cs.Smoother.from_polynomial([1.0], 1.0)
        >>> "#define SM_NTAPS 2" in sm.to_c(0.5, name="sm")
        True
        """
        name = _check_c_name(name)
        fir = self.digitize(dt)
        return _to_c(fir.amplitudes, fir.times, dt, name,
                     title=self._name or "smoother")


def _bspline_pieces(npieces, degree):
    """Local coefficients of the clamped uniform B-spline basis on [0, 1]:
    breakpoints ``(npieces + 1,)`` and an array ``(nbasis, npieces,
    degree + 1)`` (increasing powers of each piece's local variable), from
    the derivatives at each piece's left end (``BSpline`` evaluates any
    degree; FITPACK's conversions stop at 5)."""
    inner = np.linspace(0.0, 1.0, npieces + 1)
    knots = np.concatenate([np.zeros(degree), inner, np.ones(degree)])
    nbasis = npieces + degree
    h = 1.0 / npieces
    left = inner[:-1]
    scale = h ** np.arange(degree + 1) / np.array(
        [math.factorial(m) for m in range(degree + 1)])
    out = np.zeros((nbasis, npieces, degree + 1))
    for i in range(nbasis):
        unit = np.zeros(nbasis)
        unit[i] = 1.0
        spline = BSpline(knots, unit, degree)
        for m in range(degree + 1):
            out[i, :, m] = spline(left, nu=m) * scale[m]
    return inner, out
