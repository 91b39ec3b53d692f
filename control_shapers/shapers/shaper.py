"""The impulse sequence: the one value type every other module builds on.

A shaper (time-delay filter) is the transfer function

    H(s) = sum_i A_i exp(-s T_i),

an impulse sequence with amplitudes ``A_i`` and times ``T_i`` in seconds.
It is not a python-control LTI system (python-control has no exact
delays); it converts to one with :meth:`Shaper.to_frd` (exact frequency
response) and :meth:`Shaper.to_tf` (discrete FIR filter), and it offers
the part of python-control's system interface that frequency analysis
uses (``ct.frequency_response(shaper, omega)``, ``ct.bode_plot(shaper)``;
see the private module ``control_shapers.shapers._lti``).
"""

import math
import numbers

import control as ct
import numpy as np

from .. import _validate, config
from ._export import _ExportMixin
from ._impulses import (
    _CHUNK_ELEMENTS,
    _MAX_TAPS,
    _band_edges,
    _check_nyquist,
    _delay_sum,
    _distinct_poles,
    _merge,
    _place_on_grid,
    _sample_indices,
    _sampled_command,
    _split_poles,
)
from ._lti import _LTIProtocol
from ._value import _ValueType
from ._vibration import vibration_ratio

__all__ = ["Shaper"]

# Slack on ``V <= vtol`` so that shapers defined by ``V(wn) = vtol`` (EI)
# count their design point as inside their band.
_VTOL_SLACK = 1e-9


class Shaper(_LTIProtocol, _ExportMixin, _ValueType):
    r"""Impulse sequence (time-delay filter) :math:`\sum_i A_i e^{-s T_i}`.

    Parameters
    ----------
    amplitudes : array_like
        Impulse amplitudes ``A_i`` (dimensionless), finite.
    times : array_like
        Impulse times ``T_i`` in seconds, finite and >= 0, same length as
        `amplitudes`.  They are sorted, and impulses at equal times are
        merged (their amplitudes summed).
    name : str, optional
        Name used in printouts and plot legends.

    Attributes
    ----------
    amplitudes : ndarray
        Read-only amplitudes, sorted by time.
    times : ndarray
        Read-only impulse times in seconds, increasing.
    name : str or None
        The shaper's name.
    duration : float
        Time of the last impulse in seconds (the delay the shaper adds).
    design_poles : ndarray
        Poles of the modes the shaper was designed for (rad/s).
    sysname : str
        Name shown in python-control's plot legends.
    omega, frdata, magnitude, phase : ndarray
        python-control's frequency-response data of the shaper: the
        frequencies (rad/s), the exact response, its magnitude and phase
        (rad).
    input_labels, output_labels : list of str
        The signal names python-control gives a SISO element.
    dt, ninputs, noutputs, plot_phase, squeeze, title
        python-control's attributes of a continuous-time SISO element
        (0, 1, 1 and None for its plot defaults).

    Notes
    -----
    A step through the shaper is the staircase command
    :math:`u(t) = \sum_i A_i H(t - T_i)`.  Shapers are immutable; ``a * b``
    cascades two shapers (convolution of the impulse sequences) and
    ``c * a`` scales the amplitudes by a number ``c``.
    ``ct.frequency_response(shaper, omega)`` and ``ct.bode_plot(shaper)``
    (alone or in a list with python-control systems) give the exact
    frequency response; a series connection with a python-control system
    raises a ``TypeError`` pointing to :meth:`to_frd` and :meth:`to_tf`.
    Equality
    (``==``) compares amplitudes and times within the tolerances of
    :meth:`allclose` and ignores the names; equality within a tolerance is
    not transitive, so shapers are unhashable (no sets or dict keys).

    Examples
    --------
    >>> import control_shapers as cs
    >>> zv = cs.Shaper([0.5, 0.5], [0.0, 1.0], name='half-half')
    >>> zv.duration
    1.0
    >>> (zv * zv).amplitudes
    array([0.25, 0.5 , 0.25])
    """

    def __init__(self, amplitudes, times, *, name=None):
        amplitudes = self._as_vector(amplitudes, "amplitudes")
        times = self._as_vector(times, "times")
        if amplitudes.shape != times.shape:
            raise ValueError(
                f"amplitudes and times must have the same length, got "
                f"{amplitudes.size} and {times.size}")
        if np.any(times < 0):
            raise ValueError("times must be >= 0")
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name must be a string, got {type(name).__name__}")
        amplitudes, times = _merge(amplitudes, times)
        amplitudes.setflags(write=False)
        times.setflags(write=False)
        self._amplitudes = amplitudes
        self._times = times
        self._name = name
        # Poles (Im > 0, rad/s) of the modes the shaper was designed for:
        # set by the families, kept by renaming, scaling and cascading;
        # digitize() keeps the filter's value there.
        self._zeros_at = np.zeros(0, dtype=complex)

    @staticmethod
    def _as_vector(values, argname):
        try:
            np.asarray(values)
        except ValueError:
            # Ragged: not an array of real numbers (a TypeError here).
            values = np.asarray(values, dtype=object)
        arr = _validate.real_array(values, argname)
        if arr.ndim > 1:
            raise ValueError(f"{argname} must be one-dimensional")
        arr = arr.reshape(-1)
        if arr.size < 1:
            raise ValueError(f"{argname} must hold at least one impulse")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{argname} must be finite")
        return arr

    # -- data ------------------------------------------------------------
    @property
    def amplitudes(self):
        """Impulse amplitudes (read-only array)."""
        # A view of a read-only array cannot be made writeable again.
        return self._amplitudes.view()

    @property
    def times(self):
        """Impulse times in seconds (read-only array, increasing)."""
        return self._times.view()

    @property
    def name(self):
        """Name of the shaper (str or None)."""
        return self._name

    @property
    def duration(self):
        """Time of the last impulse in seconds (the delay the shaper adds)."""
        return float(self._times[-1])

    def __len__(self):
        return self._amplitudes.size

    def __iter__(self):
        """Iterate over ``(amplitude, time)`` pairs."""
        return iter(zip(self._amplitudes.tolist(), self._times.tolist()))

    @property
    def design_poles(self):
        r"""Poles of the modes the shaper was designed for (rad/s).

        One pole :math:`-\zeta \omega_n + j \omega_n \sqrt{1 - \zeta^2}` per design mode
        (undamped natural frequency ``wn``), set by the shaper families and
        :func:`~control_shapers.from_poles`, kept by :meth:`with_name`,
        scaling, :meth:`normalized`, ``**`` and cascades (the union of both
        factors'); empty for a plain impulse sequence.  :meth:`digitize`
        keeps a zero of the filter at these poles exactly (the
        zero-vibration families); a nonzero value (the hump ``vtol`` of
        :class:`EI`) only approximately (see there).
        """
        return self._zeros_at.copy()

    # The design poles are read-only as the other arrays of a value are
    # (pickling and copying keep the flag; see _value._ValueType); they
    # stay in __dict__ under their own name for the field comparisons.
    @property
    def _zeros_at(self):
        return self.__dict__["_zeros_at"]

    @_zeros_at.setter
    def _zeros_at(self, value):
        poles = np.array(value, dtype=complex).reshape(-1)
        poles.setflags(write=False)
        self.__dict__["_zeros_at"] = poles

    @staticmethod
    def _plain(amplitudes, times, name, zeros_at):
        """A plain Shaper with exactly these design poles (as read back,
        not re-merged: a JSON round trip is exact)."""
        out = Shaper(amplitudes, times, name=name)
        out._zeros_at = zeros_at
        return out

    def _derived(self, amplitudes, times, name, zeros_at=None):
        """A plain Shaper that keeps this one's known zeros."""
        out = Shaper(amplitudes, times, name=name)
        zeros = self._zeros_at if zeros_at is None else zeros_at
        out._zeros_at = _distinct_poles(zeros)
        return out

    def with_name(self, name):
        """Return the same impulse sequence under another name.

        Parameters
        ----------
        name : str or None
            The new name.

        Returns
        -------
        Shaper
            Same amplitudes and times (and design modes), new name.
        """
        return self._derived(self._amplitudes, self._times, name)

    def __repr__(self):
        amps = np.array2string(self._amplitudes, precision=6, separator=", ")
        times = np.array2string(self._times, precision=6, separator=", ")
        name = f", name={self._name!r}" if self._name is not None else ""
        return f"Shaper({amps}, {times}{name})"

    def __str__(self):
        title = self._name or "Shaper"
        lines = [f"{title}: {len(self)} impulse(s), duration "
                 f"{self.duration:.6g} s",
                 f"{'i':>3}  {'time [s]':>12}  {'amplitude':>12}"]
        for i, (amp, time) in enumerate(self):
            lines.append(f"{i:>3}  {time:>12.6f}  {amp:>12.6f}")
        return "\n".join(lines)

    # -- comparison and algebra --------------------------------------------
    def allclose(self, other, rtol=1e-9, atol=1e-12):
        """True if `other` has the same impulses within tolerance.

        Parameters
        ----------
        other : Shaper
            The shaper to compare with.
        rtol, atol : float
            Relative and absolute tolerances of :func:`numpy.allclose`,
            applied to amplitudes and to times (seconds); finite and
            >= 0.

        Returns
        -------
        bool
            False for a non-shaper or a different number of impulses.

        Raises
        ------
        TypeError, ValueError
            If `rtol` or `atol` is not a finite real number >= 0.
        """
        return self._allclose(other, rtol, atol)

    def _compared(self):
        return self._amplitudes, self._times

    def __mul__(self, other):
        if isinstance(other, ct.InputOutputSystem):
            return self._series(other, shaper_first=False)
        if isinstance(other, Shaper):
            amps = np.multiply.outer(self._amplitudes, other._amplitudes)
            times = np.add.outer(self._times, other._times)
            return self._derived(
                amps.ravel(), times.ravel(), self._joined_name(other),
                np.concatenate([self._zeros_at, other._zeros_at]))
        if isinstance(other, numbers.Real) and not isinstance(
                other, (bool, np.bool_)):
            return self._derived(float(other) * self._amplitudes,
                                 self._times, self._name)
        if isinstance(other, np.ndarray):
            raise TypeError("other must be a real number, a Shaper or a "
                            "python-control system, got ndarray")
        return NotImplemented

    def __pow__(self, n):
        """``shaper ** n`` cascades `n` copies (``n >= 1``)."""
        n = _validate.count(n, "n", minimum=1)
        result = self
        for _ in range(n - 1):
            result = result * self
        name = f"({self._name})^{n}" if self._name and n > 1 else self._name
        return result.with_name(name)

    def normalized(self):
        """Return the shaper with amplitudes scaled to sum to 1.

        Returns
        -------
        Shaper
            Same times and name, amplitudes divided by their sum.

        Raises
        ------
        ValueError
            If the amplitudes sum to zero.
        """
        total = self._amplitudes.sum()
        if abs(total) <= 1e-15 * np.abs(self._amplitudes).sum():
            raise ValueError("amplitudes sum to zero; cannot normalize")
        return self._derived(self._amplitudes / total, self._times,
                             self._name)

    # -- frequency domain --------------------------------------------------
    def __call__(self, s, squeeze=None, warn_infinite=True):
        r"""Evaluate :math:`H(s) = \sum_i A_i e^{-s T_i}` at complex `s`.

        Parameters
        ----------
        s : complex or array_like
            Laplace variable in rad/s (any shape), finite.
        squeeze : bool, optional
            As for a python-control system: False gives the shape
            ``(1, 1) + s.shape`` (outputs, inputs, points); None or True
            the shape of `s`.
        warn_infinite : bool, optional
            Ignored (``H`` is finite everywhere); python-control's
            signature.

        Returns
        -------
        complex or ndarray
            ``H(s)`` with the shape of `s`.  Where :math:`|H(s)|` exceeds the
            float range (``Re s`` very negative: :math:`e^{-s T_i}` grows
            without bound) the entry is a complex infinity (inf or nan
            parts), without a warning.

        Raises
        ------
        TypeError
            If `s` is not numeric.
        ValueError
            If `s` is not finite.

        Examples
        --------
        >>> import control_shapers as cs
        >>> complex(cs.Shaper([0.5, 0.5], [0.0, 1.0])(0.0))
        (1+0j)
        """
        return self._at_points(s, squeeze, self._sum_of_delays)

    def _sum_of_delays(self, s):
        value = np.empty(s.shape, dtype=complex)
        flat, out = s.reshape(-1), value.reshape(-1)
        # Chunks of points: a (points x impulses) array, bounded.
        step = max(1, _CHUNK_ELEMENTS // len(self))
        # H is entire but grows like exp(-Re(s) T): an overflow is the
        # true value (documented), not an error.
        with np.errstate(over="ignore", invalid="ignore"):
            for start in range(0, flat.size, step):
                part = slice(start, start + step)
                out[part] = np.exp(-flat[part, np.newaxis] * self._times) \
                    @ self._amplitudes
        return value

    def to_frd(self, omega, *, name=None):
        """Exact frequency response as a ``ct.FrequencyResponseData``.

        Parameters
        ----------
        omega : array_like
            Frequencies in rad/s (> 0).
        name : str, optional
            System name; defaults to the shaper's name, else
            python-control's generic ``sys[k]``.

        Returns
        -------
        control.FrequencyResponseData
            The response ``H(j omega)``.
        """
        name = name or self._name
        if name is None:
            # python-control's generic name for a new system.
            name = ct.frd([1.0], [1.0]).name
        return self._frd(omega, name)

    def to_tf(self, dt, *, rounding=None, name=None, inputs=None,
              outputs=None):
        r"""Discrete FIR transfer function of the shaper at sample time `dt`.

        :math:`H(z) = \sum_i A_i z^{-k_i}` with :math:`k_i = T_i / dt`.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0).
        rounding : {None, 'nearest'}, optional
            With None (default) every impulse time must be a multiple of
            `dt` (to 1e-9 of a sample), else ``ValueError``.  With
            ``'nearest'`` off-grid times are rounded to the nearest sample
            and a :class:`RoundingWarning` is issued; see
            :meth:`digitize` for a rounding that keeps zero vibration.
        name : str, optional
            System name; defaults to the shaper's name.
        inputs, outputs : str or list of str, optional
            Signal names of the filter's input and output, as in
            :func:`control.tf` (default python-control's ``u[0]`` and
            ``y[0]``), so that it connects by name in
            :func:`control.interconnect`.

        Returns
        -------
        control.TransferFunction
            Discrete-time SISO FIR filter with sample time `dt`.

        Raises
        ------
        ValueError
            If `dt` is not > 0, an impulse time is off the grid (without
            `rounding`), or the filter would have more than 10**7 taps
            (``duration / dt``; the message gives the estimate).

        Examples
        --------
        >>> import control as ct
        >>> import control_shapers as cs
        >>> H = cs.Shaper([0.5, 0.5], [0.0, 0.3]).to_tf(0.1)
        >>> H.dt
        0.1

        The FIR filter in front of a discrete plant, connected by names:

        >>> plant = ct.tf([0.1], [1, -0.9], 0.1, inputs='v', outputs='y')
        >>> fir = cs.Shaper([0.5, 0.5], [0.0, 0.3]).to_tf(
        ...     0.1, inputs='r', outputs='v', name='fir')
        >>> loop = ct.interconnect([fir, plant], inputs='r', outputs='y')
        >>> round(float(loop.dcgain()), 12)
        1.0
        """
        dt = _validate.positive(dt, "dt")
        # Before any allocation: the dense numerator has duration/dt taps.
        taps = self.duration / dt + 1
        if not taps <= _MAX_TAPS:
            raise ValueError(
                f"dt={dt:g} s gives an FIR filter of about {taps:.3g} taps "
                f"(duration {self.duration:g} s / dt), more than "
                f"{_MAX_TAPS:.0e}; use a larger dt")
        steps = _sample_indices(self._times, dt, rounding)
        num = np.zeros(steps[-1] + 1)
        np.add.at(num, steps, self._amplitudes)
        den = np.zeros(steps[-1] + 1)
        den[0] = 1.0
        kwargs = {"name": name or self._name} if (name or self._name) else {}
        for key, value in (("inputs", inputs), ("outputs", outputs)):
            if value is not None:
                if isinstance(value, str):
                    value = [value]
                if not (isinstance(value, (list, tuple)) and len(value) == 1
                        and isinstance(value[0], str)):
                    raise TypeError(f"{key} must be a string or a list of "
                                    f"one string, got {value!r}")
                kwargs[key] = list(value)
        return ct.tf(num, den, dt, **kwargs)

    def digitize(self, dt, method="split", *, wn=None, zeta=None,
                 name=None):
        r"""Put every impulse on the sample grid ``k dt``.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0).
        method : {'split', 'nearest', 'linear'}, optional
            How an off-grid impulse :math:`A` at :math:`t = (k + f) \Delta t`
            (:math:`0 < f < 1`, :math:`\Delta t` = `dt`) is moved:

            ``'split'`` (default)
                Over neighbouring samples so that the filter's value at
                every design pole is unchanged (after Murphy and
                Watanabe): for one mode, :math:`a_\mathrm{lo}` at
                :math:`k \Delta t` and :math:`a_\mathrm{hi}` at
                :math:`(k + 1) \Delta t` with :math:`a_\mathrm{lo} e^{-s k \Delta t}
                + a_\mathrm{hi} e^{-s (k + 1) \Delta t} = A e^{-s t}` at
                :math:`s = -\zeta \omega_n + j \omega_n \sqrt{1 - \zeta^2}` (two
                real equations, two unknowns); for :math:`m` modes over
                :math:`2m` neighbouring
                samples.  The amplitudes are then scaled by one common
                factor so that their sum (the DC gain) is unchanged.
                Exactly kept: the DC gain, and a zero of the filter at a
                design pole (the zero-vibration families keep zero
                residual vibration).  Not kept exactly: a nonzero value
                there, such as the hump ``vtol`` an :class:`EI` has at
                ``wn``; it is scaled by the common factor and, for a
                damped mode, by :math:`e^{-\zeta \omega_n \Delta T}` where
                :math:`\Delta T` is the shift of the last impulse (the
                residual vibration is measured from it):
                ``EI.from_hz(45, 0.05)`` at 1 kHz goes from 0.05 to 0.0493.
                Check
                ``result.residual_vibration(wn, zeta)``.  The design
                modes are `wn` and `zeta`, by default the shaper's
                :attr:`design_poles` (the families set them, and
                renaming, scaling and cascading keep them); without any,
                ``'split'`` falls back to ``'linear'``.  Every design mode
                must lie below the Nyquist frequency:
                :math:`\Delta t < \pi / \omega_d`, half the shortest damped
                period :math:`2\pi / \omega_d` (:math:`\omega_d
                = \omega_n \sqrt{1 - \zeta^2}`), else ``ValueError``: a coarser grid
                aliases the mode (the split can cancel an impulse).
                Below it, one undamped mode gets positive amplitudes.
            ``'linear'``
                :math:`a_\mathrm{lo} = A (1 - f)`, :math:`a_\mathrm{hi} = A f`,
                which keeps the
                sum (DC gain) and the first moment :math:`\sum_i A_i T_i` of
                the amplitudes, but not the zeros.
            ``'nearest'``
                To the nearest sample (amplitude unchanged, so the DC
                gain is kept), which leaves residual vibration at the
                design mode.
        wn : float or array_like, optional
            Undamped natural frequencies of the design modes, rad/s, for
            ``method='split'``.  Default: those of :attr:`design_poles`.
        zeta : float or array_like, optional
            Damping ratios of the design modes, in [0, 1).  Default: those
            of :attr:`design_poles` if neither `wn` nor `zeta` is given,
            else 0.
        name : str, optional
            Name of the result; default the shaper's name.

        Returns
        -------
        Shaper
            A plain :class:`Shaper` whose impulse times are multiples of
            `dt` (``result.to_tf(dt)`` needs no rounding), with the same
            DC gain (every method).  Impulses already on the grid (to
            1e-9 of a sample) keep their time and amplitude; impulses
            landing on the same sample are merged.
            The residual vibration left at the design mode is
            ``result.residual_vibration(wn, zeta)``;
            :func:`~control_shapers.digitize_residuals` tabulates it for
            every method.

        Raises
        ------
        ValueError
            For an unknown `method`, a bad `dt`, or a ``'split'`` with
            a design mode at or above the Nyquist frequency
            :math:`\pi / \Delta t`
            (the message gives the largest `dt` that works).

        Examples
        --------
        A 45 Hz ZV shaper at 1 kHz: its second impulse is at 11.11 ms.

        >>> import numpy as np
        >>> import control_shapers as cs
        >>> zv = cs.ZV.from_hz(45.0)
        >>> near = zv.digitize(1e-3, method='nearest')
        >>> round(float(near.residual_vibration(2 * np.pi * 45.0)), 4)
        0.0157
        >>> split = zv.digitize(1e-3)
        >>> split.times * 1e3
        array([ 0., 11., 12.])
        >>> bool(split.residual_vibration(2 * np.pi * 45.0) < 1e-12)
        True
        >>> float(split.amplitudes.sum())
        1.0

        A grid too coarse for the mode is refused:

        >>> cs.ZV(1.0, 0.1).digitize(5.0)  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        ValueError: dt=5 s is too coarse ... use dt < pi/wd = 3.157 s ...
        """
        dt = _validate.positive(dt, "dt")
        # A subnormal dt puts the impulses past the largest float index.
        if not math.isfinite(float(self.duration) / dt):
            raise ValueError(f"dt={dt:g} s is too small: the duration "
                             f"{self.duration:g} s is not a finite number "
                             "of samples")
        if method not in ("split", "nearest", "linear"):
            raise ValueError("method must be 'split', 'nearest' or 'linear', "
                             f"got {method!r}")
        poles = np.zeros(0, dtype=complex)
        if method == "split":
            poles = _split_poles(self._zeros_at, wn, zeta)
            if poles.size == 0:
                method = "linear"
        if poles.size:
            _check_nyquist(poles, dt)
        amps, times = _place_on_grid(self._amplitudes, self._times, dt,
                                     method, poles)
        kept = poles if method == "split" else np.zeros(0, dtype=complex)
        return self._derived(amps, times,
                             self._name if name is None else name, kept)

    # -- time domain -------------------------------------------------------
    def shape(self, timepts, inputs=1.0):
        r"""Shape a sampled command by discrete convolution.

        :math:`y(t) = \sum_i A_i u(t - T_i)`, with the command taken as zero
        before ``timepts[0]`` and linearly interpolated between samples
        where an impulse time is not a multiple of the sample time (the
        result is exact when every impulse time lies on the grid).

        Parameters
        ----------
        timepts : array_like
            Uniform, increasing time grid in seconds.
        inputs : float or array_like
            The command: a number (a constant command from
            ``timepts[0]`` on, i.e. a step) or an array whose last axis
            has ``len(timepts)`` samples (several channels allowed).

        Returns
        -------
        ndarray
            The shaped command, same shape as `inputs` broadcast to the
            grid.

        Examples
        --------
        >>> import numpy as np
        >>> import control_shapers as cs
        >>> t = np.arange(5) * 0.5
        >>> cs.Shaper([0.5, 0.5], [0.0, 1.0]).shape(t, 1.0)
        array([0.5, 0.5, 1. , 1. , 1. ])
        """
        dt, inputs = _sampled_command(timepts, inputs)
        return _delay_sum(self._amplitudes, self._times, inputs, dt)

    # -- classic residual vibration ---------------------------------------
    def residual_vibration(self, wn, zeta=0.0):
        r"""Classic residual vibration ratio of a second-order mode.

        For a unit step (or impulse) through the shaper into the mode
        :math:`\omega_n^2 / (s^2 + 2 \zeta \omega_n s + \omega_n^2)`, the amplitude of
        the
        vibration left after the last impulse relative to that of the
        unshaped command:

        :math:`V = e^{-\zeta \omega_n T_n} \sqrt{C^2 + S^2}`, with
        :math:`C = \sum_i A_i e^{\zeta \omega_n T_i} \cos(\omega_d T_i)`,
        :math:`S = \sum_i A_i e^{\zeta \omega_n T_i} \sin(\omega_d T_i)` and the damped
        frequency :math:`\omega_d = \omega_n \sqrt{1 - \zeta^2}`.

        Parameters
        ----------
        wn : float or array_like
            Undamped natural frequency of the mode, rad/s.
        zeta : float or array_like
            Damping ratio in [0, 1); broadcasts against `wn`.

        Returns
        -------
        float or ndarray
            ``V`` as a ratio (1.0 = 100 %), broadcast shape of `wn` and
            `zeta`.

        Examples
        --------
        >>> import control_shapers as cs
        >>> zv = cs.ZV(1.0)
        >>> float(round(zv.residual_vibration(1.0), 12))
        0.0
        """
        wn = _validate.frequency_array(wn, "wn")
        zeta = _validate.damping_array(zeta, "zeta")
        try:
            np.broadcast_shapes(wn.shape, zeta.shape)
        except ValueError:
            raise ct.ControlDimension(
                f"wn (shape {wn.shape}) and zeta (shape {zeta.shape}) must "
                "broadcast together") from None
        # Blocks of frequencies and impulses (bounded memory), without
        # the d/domega term of the phasor.
        value = vibration_ratio(self._amplitudes, self._times, wn,
                                         zeta)
        return value[()] if value.ndim == 0 else value

    def insensitivity(self, wn, zeta=0.0, *, vtol=None):
        """Frequency band around `wn` where the residual vibration <= vtol.

        The band is the connected interval containing `wn` on which
        :meth:`residual_vibration` stays at or below `vtol`; its edges are
        found by a scan followed by Brent's method to 1e-10 relative.

        Parameters
        ----------
        wn : float
            Undamped natural frequency the band is centred on, rad/s; the
            residual vibration at `wn` must be <= `vtol`.
        zeta : float
            Damping ratio of the mode, in [0, 1).
        vtol : float, optional
            Tolerable residual vibration ratio, in (0, 1); default
            ``shapers.vtol`` (0.05).

        Returns
        -------
        low, high : float
            Band edges (undamped natural frequencies, rad/s);
            ``high`` is ``inf`` if no crossing is found below ``100 wn``.

        Examples
        --------
        >>> import control_shapers as cs
        >>> low, high = cs.ZV(1.0).insensitivity(1.0)
        >>> round(high - low, 4)
        0.0637
        """
        wn = _validate.natural_frequency(wn)
        zeta = _validate.damping_ratio(zeta)
        vtol = _validate.tolerance(config._get("vtol", vtol))
        limit = vtol * (1 + _VTOL_SLACK)

        def excess(w):
            return self.residual_vibration(w, zeta) - limit

        if excess(wn) > 0:
            raise ValueError(
                f"the residual vibration at wn={wn:g} rad/s is "
                f"{self.residual_vibration(wn, zeta):.4g} > vtol={vtol:g}")
        return _band_edges(excess, wn)


def _as_steps(design):
    """The step sequence (a :class:`Shaper`) of a design.

    Accepts a :class:`Shaper`, anything with a ``to_shaper()`` method (a
    bang-bang profile) and design results with a ``shaper`` or ``profile``
    field.
    """
    if isinstance(design, Shaper):
        return design
    for field in ("shaper", "profile"):
        inner = design.get(field) if isinstance(design, dict) else None
        if inner is not None:
            return _as_steps(inner)
    if hasattr(design, "to_shaper"):
        return design.to_shaper()
    raise TypeError("a design must be a Shaper, a profile with to_shaper() "
                    f"or a design result, got {type(design).__name__}")
