r"""The part of python-control's LTI interface a Shaper implements (private).

A shaper :math:`H(s) = \sum_i A_i e^{-s T_i}` is not a python-control system
(python-control has no exact delays), but it has an exact frequency
response.  :class:`_LTIProtocol` gives :class:`~control_shapers.Shaper`
what python-control's frequency analysis calls on a system:
``ct.frequency_response(shaper, omega)`` (``frequency_response``,
``isdtime``, ``isctime``, ``ninputs``, ``noutputs``, ``__call__``),
``ct.bode_plot([shaper, plant])`` (the same, plus ``poles``/``zeros`` for
the default frequency range: a shaper has no finite set of poles and
zeros, so python-control takes the range from the other systems of the
list; pass ``omega`` or ``omega_limits`` to choose it) and
``ct.bode_plot(shaper)``, which reads a
lone non-StateSpace/TransferFunction argument as response data
(``frdata``, ``magnitude``, ``phase``, ``omega``, ``plot_phase``,
``sysname``, ...): the shaper then offers its exact response on its
default grid.  Checked on python-control 0.10.1 and 0.10.2.

Series connections with python-control systems are refused with an error
that names :meth:`~control_shapers.Shaper.to_frd` and
:meth:`~control_shapers.Shaper.to_tf` (an exact delay has no state-space
form); ``shaper * frd`` is the exact product.  (``frd * shaper`` and
``ct.series(shaper, frd)`` go through python-control's FRD conversion,
which only takes its own systems: use ``shaper.to_frd(frd.omega)``.)
"""

import control as ct
import numpy as np

from .. import _validate

__all__ = []

# Decades of frequency shown beyond the shaper's features (as
# python-control's freqplot.feature_periphery_decades).
_PERIPHERY_DECADES = 1


def _series_error(other):
    return TypeError(
        f"a Shaper (exact time delays) cannot be connected in series with a "
        f"{type(other).__name__}: python-control has no exact delays; use "
        "shaper.to_frd(omega) * sys for the exact frequency response, or "
        "shaper.to_tf(dt) for a discrete FIR filter")


class _LTIProtocol:
    """python-control's frequency-analysis interface (a SISO, continuous-time
    element); see the module notes."""

    # Not attributes of a TimeResponse: a continuous-time SISO element.
    #: Sample time, 0: continuous time, as python-control marks a system.
    dt = 0
    #: Number of inputs, 1 (python-control's ``ninputs``).
    ninputs = 1
    #: Number of outputs, 1 (python-control's ``noutputs``).
    noutputs = 1
    # bode_plot reads these from response data.
    #: None: ``ct.bode_plot`` chooses whether to draw the phase.
    plot_phase = None
    #: None: python-control's default squeezing of responses.
    squeeze = None
    #: None: ``ct.bode_plot`` makes its default title.
    title = None

    @property
    def input_labels(self):
        """Input signal name, as python-control labels it (``['u[0]']``)."""
        return ["u[0]"]

    @property
    def output_labels(self):
        """Output signal name, as python-control labels it (``['y[0]']``)."""
        return ["y[0]"]

    @property
    def sysname(self):
        """Name shown in python-control's plot legends (the shaper's name,
        else its class name)."""
        return self.name or type(self).__name__

    def isctime(self, strict=False):
        """True: a shaper is a continuous-time element.

        Parameters
        ----------
        strict : bool, optional
            Ignored (python-control's signature).

        Returns
        -------
        bool
            Always True.
        """
        return True

    def isdtime(self, strict=False):
        """False: a shaper is a continuous-time element.

        Parameters
        ----------
        strict : bool, optional
            Ignored (python-control's signature).

        Returns
        -------
        bool
            Always False.
        """
        return False

    def issiso(self):
        """True: a shaper has one input and one output.

        Returns
        -------
        bool
            Always True.
        """
        return True

    def _isstatic(self):
        # A single impulse at t = 0 is a pure gain.
        return len(self) == 1 and self.duration == 0

    def poles(self):
        """Poles of ``H(s)``: none (an entire function of `s`).

        Returns
        -------
        ndarray
            An empty complex array.
        """
        return np.zeros(0, dtype=complex)

    def zeros(self):
        """Not available: ``H(s)`` has infinitely many zeros.

        Returns
        -------
        ndarray
            Never returns.

        Raises
        ------
        NotImplementedError
            Always; python-control's default frequency range skips a
            system that raises it.
        """
        raise NotImplementedError(
            "a shaper has infinitely many zeros; see residual_vibration "
            "and design_poles")

    def dcgain(self):
        r"""DC gain :math:`H(0) = \sum_i A_i`.

        Returns
        -------
        float
            The sum of the amplitudes.
        """
        return float(self._amplitudes.sum())

    def default_omega(self, omega_num=None):
        r"""Default frequency grid of the shaper's Bode plot, rad/s.

        Logarithmic, from a decade below :math:`\pi / T` (:math:`T` the
        duration; the lowest frequency the impulse spacing acts on: a ZV
        shaper's damped design frequency) to a decade above
        :math:`\pi / d_\mathrm{min}` (:math:`d_\mathrm{min}` the shortest
        impulse spacing), both rounded to whole decades as python-control
        rounds its default range; 0.1 to 10 rad/s for a single impulse
        at 0.

        Parameters
        ----------
        omega_num : int, optional
            Number of points; default
            ``ct.config.defaults['freqplot.number_of_samples']``.

        Returns
        -------
        ndarray
            Increasing frequencies in rad/s.

        Examples
        --------
        >>> import control_shapers as cs
        >>> w = cs.ZV(1.0).default_omega()
        >>> float(w[0]), float(w[-1])
        (0.1, 10.0)
        """
        if omega_num is None:
            omega_num = ct.config.defaults["freqplot.number_of_samples"]
        omega_num = _validate.grid_count(omega_num, "omega_num")
        times = self._times
        if self.duration == 0:
            features = np.array([1.0])
        else:
            spacing = np.diff(times)
            spacing = spacing[spacing > 0]
            shortest = spacing.min() if spacing.size else self.duration
            features = np.pi / np.array([self.duration, shortest])
        low = np.rint(np.log10(features.min()) - _PERIPHERY_DECADES)
        high = np.rint(np.log10(features.max()) + _PERIPHERY_DECADES)
        return np.logspace(low, high, int(omega_num))

    def frequency_response(self, omega=None, squeeze=None):
        r"""Exact frequency response, as python-control systems return it.

        Parameters
        ----------
        omega : array_like, optional
            Frequencies in rad/s (> 0), sorted before evaluation; default
            :meth:`default_omega`.
        squeeze : bool, optional
            As in :func:`control.frequency_response`.

        Returns
        -------
        control.FrequencyResponseData
            :math:`H(j \omega) = \sum_i A_i e^{-j \omega T_i}` (no
            approximation of the delays).

        Examples
        --------
        >>> import numpy as np
        >>> import control as ct
        >>> import control_shapers as cs
        >>> resp = ct.frequency_response(cs.ZV(1.0), [1.0, 2.0, 3.0])
        >>> np.squeeze(resp.magnitude).round(12)
        array([0., 1., 0.])
        """
        if omega is None:
            omega = self.default_omega()
        omega = _validate.frequency_vector(omega, "omega")
        return ct.FrequencyResponseData(
            self(1j * omega).reshape(1, 1, -1), omega, squeeze=squeeze,
            name=self.sysname, plot_type="bode")

    def _at_points(self, s, squeeze, evaluate):
        """``evaluate(s)`` at the finite complex points `s`, shaped as a
        python-control system's ``__call__`` shapes its value."""
        try:
            s = np.asarray(s, dtype=complex)
        except (TypeError, ValueError):
            raise TypeError(f"s must be complex numbers, got "
                            f"{type(s).__name__}") from None
        if not np.all(np.isfinite(s)):
            raise ValueError("s must be finite")
        value = evaluate(s)
        if squeeze is False:
            return value.reshape((1, 1) + s.shape)
        return value[()] if value.ndim == 0 else value

    def _frd(self, omega, name):
        """The exact response on `omega` as an FRD named `name` (never
        None: python-control 0.10.1 cannot plot an FRD built without one)."""
        omega = _validate.frequency_vector(omega, "omega")
        return ct.frd(self(1j * omega), omega, name=name)

    # ct.bode_plot(shaper) reads a lone argument as response data.
    @property
    def omega(self):
        """The frequencies of :attr:`frdata`: :meth:`default_omega` (rad/s)."""
        return self.default_omega()

    @property
    def frdata(self):
        """Exact response ``H(j omega)`` on :attr:`omega`, shape (1, 1, n)."""
        return self(1j * self.default_omega()).reshape(1, 1, -1)

    @property
    def magnitude(self):
        r""":math:`|H(j \omega)|` on :attr:`omega`, shape (1, 1, n)."""
        return np.abs(self.frdata)

    @property
    def phase(self):
        """Phase of ``H(j omega)`` on :attr:`omega` (rad), shape (1, 1, n)."""
        return np.angle(self.frdata)

    # -- series connections ------------------------------------------------
    # numpy defers to __mul__/__rmul__ instead of broadcasting over the
    # shaper (an object array of shapers).
    __array_ufunc__ = None

    def __rmul__(self, other):
        # Cascades of linear filters commute: scaling by a number or
        # ``sys * shaper``.
        if isinstance(other, ct.InputOutputSystem):
            return self._series(other, shaper_first=True)
        return self.__mul__(other)

    def _joined_name(self, other):
        """Name of a cascade: both names joined by ``*``, else None."""
        names = [n for n in (self.name, other.name) if n]
        return "*".join(names) if len(names) == 2 else None

    def _series(self, other, shaper_first):
        if isinstance(other, ct.FrequencyResponseData):
            mine = self.to_frd(other.omega)
            return other * mine if shaper_first else mine * other
        if isinstance(other, ct.InputOutputSystem):
            raise _series_error(other)
        return NotImplemented
