"""Modal parameters with confidence intervals from measured responses.

:func:`estimate_modes` fits the lightly damped modes of a measured step,
impulse or free-decay record, of a measured complex frequency response or
of a power spectrum, and returns a :class:`ModeEstimates` sequence of
:class:`ModeEstimate` objects: undamped natural frequency ``wn`` (rad/s),
damping ratio ``zeta``, residue, amplitude and confidence intervals from the
covariance of a nonlinear least-squares fit.

The numerical core is in ``_fit`` (models, ERA, vector fitting,
covariance), the data checks in ``_data``, the steps for each kind of data
in ``_estimators`` and the result types in ``_results``.
"""

import control as ct

from .. import _validate
from .._threads import single_blas_thread
from ._data import _frequency_arrays, _infer_kind, _psd_arrays, _time_arrays
from ._estimators import _estimate_frequency, _estimate_psd, _estimate_time
from ._files import read_measurement_csv
from ._results import ModeEstimate, ModeEstimates

__all__ = ["ModeEstimate", "ModeEstimates", "estimate_modes",
           "read_measurement_csv"]

_KINDS = ("time", "frequency", "psd")
_OUTPUTS = {"displacement": 0, "velocity": 1, "acceleration": 2}


@single_blas_thread
def estimate_modes(data, *, inputs=None, timepts=None, kind=None,
                   num_modes=None, max_order=None, zeta_max=0.2,
                   confidence=0.95, method=None, weighting="auto",
                   frequency_unit="rad/s", psd_damping="half_power",
                   input_hold="linear", output="displacement"):
    r"""Estimate the lightly damped modes of a measured response.

    A modal fit, not peak picking: a realisation (time data), a rational
    fit (frequency data) or half-power estimates (spectrum) give starting
    modes; spurious ones are rejected; the number of modes is chosen by
    Rissanen's minimum description length (MDL); and a nonlinear
    least-squares fit of a continuous modal model to the data refines
    them and gives their covariance.

    Parameters
    ----------
    data : control.TimeResponseData, control.FrequencyResponseData, tuple
        The measurement (single input, single output):

        * ``ct.TimeResponseData`` of a step, impulse or free-decay test
          (the input in ``data.inputs``; zero or absent for a free decay
          or ``ct.impulse_response``), or of any other input, the plant
          at rest at the first sample;
        * ``(t, y)`` or ``(t, y, u)`` arrays: time in s on a uniform grid,
          output, optional input;
        * ``ct.FrequencyResponseData``: complex frequency response at
          ``omega`` in rad/s;
        * ``(w, psd)`` with ``kind='psd'``: a power spectrum (e.g. of an
          accelerometer) at frequencies `w` in `frequency_unit`.
    inputs : array_like, optional
        Input samples for ``(t, y)`` data (instead of a third element).
    timepts : array_like, optional
        Sample times in s, if `data` is the output array alone.
    kind : {'time', 'frequency', 'psd'}, optional
        Data kind; inferred from the type of `data` except for a spectrum,
        which needs ``kind='psd'``.
    num_modes : int, optional
        Number of modes to fit (the most energetic candidates); default:
        chosen by MDL among up to 8 candidates.
    max_order : int, optional
        Order of the over-fitted starting realisation (time data, default
        30) or twice the number of vector-fitting pole pairs (frequency
        data, default 24).  Larger values find weak modes among noise.
    zeta_max : float, optional
        Modes more damped than this are rejected as spurious; in (0, 1),
        default 0.2.
    confidence : float, optional
        Confidence level of the intervals, in (0, 1), default 0.95.
    method : str, optional
        Time data: ``'era'`` (default for a zero or step input) or
        ``'arx'`` (default for any other input; also works for a step).
        Frequency data: ``'vector_fitting'``; spectrum: ``'half_power'``.
    weighting : {'auto', 'relative', 'uniform'}, optional
        Frequency data: ``'auto'`` (default) weights each point by the
        reciprocal of a noise level :math:`\sqrt{a^2 + b^2 |H|^2}` whose
        additive part ``a`` and relative part ``b`` are read from the
        data (non-negative fits: first of the scatter of the response's
        second differences, then twice of the squared residuals of a
        vector fit weighted by the level before), so that additive and
        multiplicative noise are both weighted right, also on a grid
        that barely resolves a resonance; ``'relative'`` weights by
        :math:`1/|H|` (errors a
        fraction of the magnitude), ``'uniform'`` uniformly (additive
        noise).
    frequency_unit : {'rad/s', 'Hz'}, optional
        Unit of the frequencies of a spectrum (``kind='psd'``); the
        results are always in rad/s.
    input_hold : {'linear', 'zoh'}, optional
        How a general input (``method='arx'``) behaves between samples:
        ``'linear'`` interpolation (default, as ``ct.forced_response``
        simulates a continuous system) or held (``'zoh'``, a DAC or
        ``ct.sample_system(sys, dt, 'zoh')``).
    output : {'displacement', 'velocity', 'acceleration'}, optional
        The measured quantity of a frequency response or a spectrum (an
        accelerometer measures acceleration).  The resonance model is
        :math:`(j\omega)^k` times the displacement's (:math:`k = 0, 1, 2`):
        the fitted modes, residues and ``.model`` are the displacement's
        per unit input for a frequency response (its data divided by
        :math:`(j\omega)^k`, each point weighted as measured), and
        :math:`|\mathrm{model}(j\omega)|^2` is the measured quantity's
        spectrum less its background for a spectrum.
        Time data: the modal model holds for every quantity (the
        derivative of a modal response is modal), and `output` changes
        nothing.  Default ``'displacement'``.
    psd_damping : {'half_power'}, optional
        Spectrum: the damping starts from the half-power bandwidth,
        :math:`\zeta = (\omega_2 - \omega_1) / (2 \omega_p)` with
        :math:`P(\omega_1) = P(\omega_2) = P(\omega_p)/2`,
        and is refined by the fit of the modal spectrum (see Notes).

    Returns
    -------
    ModeEstimates
        The modes sorted by ``wn``, with ``.model``: a ``ct.StateSpace``
        :math:`\sum_k \bigl(r_k/(s - p_k) + \bar r_k/(s - \bar p_k)\bigr)
        + D`.  For a step test its step
        response (times the step height) fits the record; for a free
        decay its impulse response does (plus ``.offset``); for
        frequency data it is the fitted frequency response; for a
        spectrum :math:`|\mathrm{model}(j\omega)|^2` is the fitted
        spectrum less its
        background (up to the signs of the modal gains, which a spectrum
        does not show).  Empty, with ``.reason`` saying why, if the data
        show no mode: the model without a mode has the least MDL, no
        candidate is lightly damped, or every mode is within the noise.

    Raises
    ------
    ValueError
        NaN or inf in the data; a non-uniform or non-increasing time
        grid; a record shorter than 2 periods of its lowest mode; a mode
        within 80 % of the Nyquist frequency or a frequency grid too
        coarse to resolve a mode's half-power band; clipping (repeated
        samples at the record's maximum or minimum); an input and output
        that look swapped; a record longer than 2,000,000 samples
        (decimate it); `num_modes` larger than the candidates found; an
        argument out of range.
    control.ControlDimension
        If arrays of different lengths are given.
    control.ControlMIMONotImplemented
        For MIMO data.
    TypeError
        For data of an unsupported type.

    Warns
    -----
    ConvergenceWarning
        If the fit does not converge or its covariance is singular (the
        intervals are then ``nan``), or the record has under 100 samples.
    ShaperWarning
        If a time record looks clipped within its noise: two or more
        flat runs (no curvature, scatter of the noise) on one level at
        its maximum or minimum.

    Notes
    -----
    Time data (a uniform grid is required): the record from the step (the
    first sample at the final input level) on is the free response of the
    plant plus a constant,
    :math:`y = c_0 + \sum_k e^{-\zeta_k \omega_{n,k} \tau} (a_k \cos
    \omega_{d,k} \tau + b_k \sin \omega_{d,k} \tau)`.  The eigensystem
    realisation algorithm (ERA) on the record's Hankel matrix gives discrete
    poles :math:`z`, converted by :math:`\log(z) / \Delta t`.  A general
    input: a least-squares ARX model of block averages of the record gives
    the starting poles, and the modal model is simulated with the measured
    input (exact recursions for the input hold).  Frequency data: vector
    fitting with relocated poles.  Spectrum: half-power estimates of the
    peaks.

    Candidates with ``zeta <= 0`` or ``zeta > zeta_max``, outside the band
    (frequency data; for a general input, where its Welch spectrum is
    under 1e-2 of its peak), near the Nyquist frequency or with
    negligible energy are rejected.  For 1, 2, ... candidates (loudest
    first) the modal model is fitted by ``scipy.optimize.least_squares``
    (analytic Jacobian), and the number with the smallest
    :math:`\mathrm{MDL} = \frac{n}{2} \log(\mathrm{RSS}/n) + \frac{k}{2}
    \log n` (:math:`n` residuals, :math:`k` parameters; for time data each
    mode's frequency counts 3 times, as it is resolved to
    :math:`n^{-1.5}`) is kept; the model without a
    mode is one of the candidates.  A time-domain mode whose energy is
    under :math:`2 \log n + 10` times the residuals' local noise variance at
    its frequency is noise.  Step and free-decay records over 8000 samples
    are fitted in block means at the rate of their band; a general
    input's model is simulated at the record's rate and compared in block
    means; a general-input record over 16,000 samples starts from its
    frequency response :math:`P_{uy} / P_{uu}` (Welch cross-spectra) on
    the band where the input has energy (:math:`P_{uu}` over 1e-2 of its
    peak), fitted
    as frequency data (vector fitting, order selection, noise checks),
    and the time-domain fit from there takes a few iterations (method
    ``'cross-spectrum + NLS'``; the ARX start if the spectral fit
    fails).  A spectrum's modes
    are its peaks that rise by a factor 2 and by 6 scatters of the
    smoothed log-spectrum (``criterion='prominence'``); the log of
    :math:`|\sum_k c_k H_k(\omega)|^2 + b` with
    :math:`H_k = 2 \zeta_k \omega_{n,k}^2 / (\omega_{n,k}^2 - \omega^2
    + 2j \zeta_k \omega_{n,k} \omega)` (unit peak; real signed gains
    :math:`c_k`, each
    sign pattern tried for up to 4 modes) is fitted around the peaks, and
    quiet peaks that are unresolved, under 2 times their background or
    with their damping undetermined (+-50 %) are dropped as noise.

    Standard errors are from :math:`s^2 (J^T J)^{-1}` with
    :math:`s^2 = \mathrm{RSS}/(n - k)`, which assumes white residuals (for
    a spectrum, whose neighbouring bins are correlated, :math:`s^2` is
    inflated by the residuals' autocorrelation).  The interval of ``wn``
    is :math:`\omega_n \pm z \, \mathrm{std}` with
    ``z = norm.ppf((1 + confidence)/2)``; that of ``zeta`` is the same
    interval on :math:`\log(\zeta / (1 - \zeta))` mapped back, so it stays
    inside (0, 1).
    A mode above the Nyquist frequency folds to an alias the samples cannot
    tell from a real mode.
    Real (non-oscillatory) poles and rigid-body modes are not modelled.

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> from control_shapers.identify import estimate_modes
    >>> plant = ct.tf([4.0], [1.0, 0.08, 4.0])       # wn = 2 rad/s, zeta = 0.02
    >>> t = np.linspace(0, 30, 1501)
    >>> y = ct.step_response(plant, t).outputs
    >>> y = y + 0.01 * np.std(y) * np.random.default_rng(0).standard_normal(t.size)
    >>> modes = estimate_modes((t, y, np.ones_like(t)))
    >>> len(modes), round(modes[0].wn, 2), round(modes[0].zeta, 3)
    (1, 2.0, 0.02)
    >>> lo, hi = modes[0].wn_interval
    >>> bool(lo < 2.0 < hi)
    True
    """
    zeta_max = _validate.real_scalar(zeta_max, "zeta_max")
    if not 0 < zeta_max < 1:
        raise ValueError(f"zeta_max must be in (0, 1), got {zeta_max}")
    confidence = _validate.real_scalar(confidence, "confidence")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    if num_modes is not None:
        num_modes = _validate.count(num_modes, "num_modes")
    if max_order is not None:
        max_order = _validate.count(max_order, "max_order", minimum=2)
    if weighting not in ("auto", "relative", "uniform"):
        raise ValueError("weighting must be 'auto', 'relative' or "
                         f"'uniform', got {weighting!r}")
    if frequency_unit not in ("rad/s", "Hz"):
        raise ValueError("frequency_unit must be 'rad/s' or 'Hz', "
                         f"got {frequency_unit!r}")
    if input_hold not in ("linear", "zoh"):
        raise ValueError("input_hold must be 'linear' or 'zoh', "
                         f"got {input_hold!r}")
    if psd_damping != "half_power":
        raise ValueError(f"psd_damping must be 'half_power', got {psd_damping!r}")
    if output not in _OUTPUTS:
        raise ValueError(f"output must be one of {tuple(_OUTPUTS)}, got "
                         f"{output!r}")
    if kind is not None and kind not in _KINDS:
        raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")

    kind = _infer_kind(data, kind)
    methods = {"time": ("era", "arx"), "frequency": ("vector_fitting",),
               "psd": ("half_power",)}[kind]
    if method is not None and method not in methods:
        raise ValueError(f"method for {kind} data must be one of "
                         f"{methods}, got {method!r}")
    opts = {"num_modes": num_modes, "max_order": max_order,
            "zeta_max": zeta_max, "confidence": confidence}
    if kind == "time":
        t, y, u = _time_arrays(data, inputs, timepts)
        return _estimate_time(t, y, u, method=method, input_hold=input_hold,
                              **opts)
    if inputs is not None or timepts is not None:
        raise ct.ControlArgument(
            f"inputs and timepts apply to time data, not to {kind} data")
    if kind == "frequency":
        omega, h = _frequency_arrays(data)
        return _estimate_frequency(omega, h, weighting, _OUTPUTS[output],
                                   **opts)
    w, psd = _psd_arrays(data, frequency_unit)
    return _estimate_psd(w, psd, _OUTPUTS[output], **opts)
