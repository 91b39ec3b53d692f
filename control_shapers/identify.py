"""Modal parameters with confidence intervals from measured responses.

:func:`estimate_modes` fits the lightly damped modes of a measured step,
impulse or free-decay record, of a measured complex frequency response or
of a power spectrum, and returns a :class:`ModeEstimates` sequence of
:class:`ModeEstimate` objects: undamped natural frequency ``wn`` (rad/s),
damping ratio ``zeta``, residue, amplitude and confidence intervals from the
covariance of a nonlinear least-squares fit.
"""

import dataclasses
import warnings

import control as ct
import numpy as np
import scipy.stats

from . import _identify_fit as fit
from . import _validate
from .exceptions import ConvergenceWarning

__all__ = ["ModeEstimate", "ModeEstimates", "estimate_modes"]

_KINDS = ("time", "frequency", "psd")
# A mode's damped frequency above this fraction of the Nyquist frequency
# is too close to it to be told from an alias.
_NYQUIST_FRACTION = 0.8
# Candidates with less energy than this fraction of the record's are noise.
_MIN_ENERGY = 1e-8
# Most modes tried by the order selection.
_MAX_CANDIDATES = 8


@dataclasses.dataclass(frozen=True, repr=False)
class ModeEstimate:
    """One estimated mode: ``wn``, ``zeta`` and their confidence intervals.

    Attributes
    ----------
    wn : float
        Undamped natural frequency, rad/s.
    zeta : float
        Damping ratio, in (0, 1).
    residue : complex
        Residue ``r`` of the upper pole ``p`` in the fitted model
        ``sum_k r_k/(s - p_k) + conj(r_k)/(s - conj(p_k)) + d``: for
        frequency data and step tests the transfer function's (output per
        unit input); for a zero or absent input (free decay, or
        ``ct.impulse_response``, whose recorded input is zero) that of the
        response's Laplace transform, which is the transfer function's for
        a unit impulse test.  ``nan`` for a power spectrum (no phase).
    amplitude : float
        Peak gain of the mode's term ``r/(s - p) + conj(r)/(s - conj(p))``,
        its magnitude at ``s = j wd`` (output per unit input; per unit
        impulse area for a free decay).  For a power spectrum, the fitted
        peak height of the mode's resonance in the spectrum's units.
    wn_interval : (float, float)
        Confidence interval of `wn`, rad/s.
    zeta_interval : (float, float)
        Confidence interval of `zeta`, inside (0, 1).
    wn_std, zeta_std : float
        Standard errors from the fit's covariance.
    confidence : float
        Confidence level of the intervals (default 0.95).
    """

    wn: float
    zeta: float
    residue: complex
    amplitude: float
    wn_interval: tuple
    zeta_interval: tuple
    wn_std: float
    zeta_std: float
    confidence: float = 0.95

    @property
    def pole(self):
        """Upper continuous pole ``-zeta wn + j wn sqrt(1 - zeta**2)``, 1/s."""
        return complex(self.wn * (-self.zeta + 1j * np.sqrt(1 - self.zeta ** 2)))

    @property
    def wd(self):
        """Damped natural frequency ``wn sqrt(1 - zeta**2)``, rad/s."""
        return float(self.wn * np.sqrt(1 - self.zeta ** 2))

    def __repr__(self):
        pct = f"{100 * self.confidence:g}%"
        lo, hi = self.wn_interval
        zlo, zhi = self.zeta_interval
        return (f"ModeEstimate(wn={self.wn:.6g} rad/s [{lo:.6g}, {hi:.6g}], "
                f"zeta={self.zeta:.4g} [{zlo:.4g}, {zhi:.4g}], {pct})")


class ModeEstimates(tuple):
    """Estimated modes, a tuple of :class:`ModeEstimate` sorted by ``wn``.

    Attributes
    ----------
    method : str
        How the modes were found, e.g. ``'ERA + NLS'``.
    order : int
        Number of states of the selected modal model (2 per mode).
    criterion : str
        The order-selection criterion, ``'MDL'``.
    data_kind : str
        ``'time'``, ``'frequency'`` or ``'psd'``.
    model : control.StateSpace
        The fitted model (see :func:`estimate_modes`).
    confidence : float
        Confidence level of the intervals.
    offset : float
        Fitted constant: final value for a step test, sensor offset for a
        free decay, feedthrough for frequency data, noise floor for a
        spectrum.
    residual_std : float
        Standard deviation of the fit residuals (data units; for a
        spectrum, of the natural log of the spectrum).
    criterion_values : dict
        Criterion value for each number of modes tried.
    """

    def __new__(cls, modes, **info):
        self = super().__new__(cls, sorted(modes, key=lambda m: m.wn))
        for key in ("method", "order", "criterion", "data_kind", "model",
                    "confidence", "offset", "residual_std",
                    "criterion_values"):
            setattr(self, key, info.pop(key, None))
        _validate.check_kwargs(info)
        return self

    @property
    def wn(self):
        """Undamped natural frequencies, rad/s (array)."""
        return np.array([m.wn for m in self])

    @property
    def zeta(self):
        """Damping ratios (array)."""
        return np.array([m.zeta for m in self])

    def __repr__(self):
        head = (f"ModeEstimates({self.data_kind}, {self.method}, "
                f"{len(self)} mode(s), order {self.order} by "
                f"{self.criterion})")
        lines = [head]
        lines += ["  " + repr(m) for m in self]
        return "\n".join(lines)



def estimate_modes(data, *, inputs=None, timepts=None, kind=None,
                   num_modes=None, max_order=None, zeta_max=0.2,
                   confidence=0.95, method=None, weighting="relative",
                   frequency_unit="rad/s", psd_damping="half_power"):
    """Estimate the lightly damped modes of a measured response.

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
          or ``ct.impulse_response``);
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
        ``'era'`` (time), ``'vector_fitting'`` (frequency) or
        ``'half_power'`` (psd); default and only choice for each kind.
    weighting : {'relative', 'uniform'}, optional
        Frequency data: weight each point by ``1/|H|`` (relative errors,
        the default, as for a measured transfer function whose error is a
        fraction of its magnitude) or uniformly (additive noise).
    frequency_unit : {'rad/s', 'Hz'}, optional
        Unit of the frequencies of a spectrum (``kind='psd'``); the
        results are always in rad/s.
    psd_damping : {'half_power'}, optional
        Spectrum: the damping starts from the half-power bandwidth,
        ``zeta = (w2 - w1) / (2 wp)`` with ``P(w1) = P(w2) = P(wp)/2``,
        and is refined by the fit of the resonance shapes.

    Returns
    -------
    ModeEstimates
        The modes sorted by ``wn``, with ``.model``: a ``ct.StateSpace``
        ``sum_k (r_k/(s-p_k) + conj) + D``.  For a step test its step
        response (times the step height) fits the record; for a free
        decay its impulse response does (plus ``.offset``); for
        frequency data it is the fitted frequency response; for a
        spectrum ``|model(j w)|**2`` gives each mode's fitted resonance
        (cross terms between modes, not fitted, are not excluded).

    Raises
    ------
    ValueError
        NaN or inf in the data; a non-uniform or non-increasing time
        grid; a record shorter than 2 periods of its lowest mode; a mode
        within 80 % of the Nyquist frequency or a frequency grid too
        coarse to resolve a mode's half-power band; clipping (repeated
        samples at the record's maximum or minimum); no mode found; an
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
        intervals are then ``nan``).

    Notes
    -----
    Time data (a uniform grid is required): the record from the step (the
    first sample at the final input level) on is the free response of the
    plant plus a constant, ``y = c0 + sum_k exp(-zeta_k wn_k tau)(a_k
    cos(wd_k tau) + b_k sin(wd_k tau))``.  The eigensystem realisation
    algorithm (ERA) on the record's Hankel matrix gives discrete poles
    ``z``, converted by ``log(z)/dt``.  Frequency data: vector fitting
    with relocated poles.  Candidates with ``zeta <= 0`` or ``zeta >
    zeta_max``, outside the band (frequency data), near the Nyquist
    frequency or with negligible energy are rejected.  For 1, 2, ...
    candidates (by energy) the modal model is fitted by
    ``scipy.optimize.least_squares`` with an analytic Jacobian, and the
    number with the smallest ``MDL = n/2 log(RSS/n) + k/2 log(n)`` (n
    residuals, k parameters) is kept.  Standard errors are from
    ``s**2 (J^T J)^-1`` with ``s**2 = RSS/(n - k)``, which assumes white
    residuals.  The interval of ``wn`` is ``wn +- z std`` with ``z =
    norm.ppf((1 + confidence)/2)``; that of ``zeta`` is the same interval
    on ``log(zeta/(1 - zeta))`` mapped back, so it stays inside (0, 1).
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
    if weighting not in ("relative", "uniform"):
        raise ValueError("weighting must be 'relative' or 'uniform', "
                         f"got {weighting!r}")
    if frequency_unit not in ("rad/s", "Hz"):
        raise ValueError("frequency_unit must be 'rad/s' or 'Hz', "
                         f"got {frequency_unit!r}")
    if psd_damping != "half_power":
        raise ValueError(f"psd_damping must be 'half_power', got {psd_damping!r}")
    if kind is not None and kind not in _KINDS:
        raise ValueError(f"kind must be one of {_KINDS}, got {kind!r}")

    kind = _infer_kind(data, kind)
    default_method = {"time": "era", "frequency": "vector_fitting",
                      "psd": "half_power"}[kind]
    if method is not None and method != default_method:
        raise ValueError(f"method for {kind} data must be "
                         f"{default_method!r}, got {method!r}")
    opts = {"num_modes": num_modes, "max_order": max_order,
            "zeta_max": zeta_max, "confidence": confidence}
    if kind == "time":
        t, y, u = _time_arrays(data, inputs, timepts)
        return _estimate_time(t, y, u, **opts)
    if inputs is not None or timepts is not None:
        raise ct.ControlArgument(
            f"inputs and timepts apply to time data, not to {kind} data")
    if kind == "frequency":
        omega, h = _frequency_arrays(data)
        return _estimate_frequency(omega, h, weighting, **opts)
    w, psd = _psd_arrays(data, frequency_unit)
    return _estimate_psd(w, psd, **opts)


# -- data parsing and checks ---------------------------------------------
def _infer_kind(data, kind):
    if isinstance(data, ct.TimeResponseData):
        found = "time"
    elif isinstance(data, ct.FrequencyResponseData):
        found = "frequency"
    elif isinstance(data, (tuple, list, np.ndarray)):
        found = kind or "time"
        if found == "frequency":
            raise TypeError("frequency data must be a "
                            "control.FrequencyResponseData")
    else:
        raise TypeError("data must be a control.TimeResponseData, a "
                        "control.FrequencyResponseData or a tuple of "
                        f"arrays, got {type(data).__name__}")
    if kind is not None and kind != found:
        raise ct.ControlArgument(f"kind={kind!r} does not match data of "
                                 f"type {type(data).__name__}")
    return found


def _real_vector(value, name):
    arr = np.asarray(value)
    if arr.dtype.kind == "O":
        # ct.impulse_response records its (zero) input as objects.
        try:
            arr = arr.astype(float)
        except (TypeError, ValueError):
            pass
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must be real numbers, got dtype {arr.dtype}")
    arr = np.squeeze(arr.astype(float))
    if arr.ndim != 1:
        raise ct.ControlMIMONotImplemented(
            f"{name} must be a 1-D signal (single input, single output), "
            f"got shape {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return arr


def _time_arrays(data, inputs, timepts):
    if isinstance(data, ct.TimeResponseData):
        if data.ninputs > 1 or data.noutputs > 1 or data.ntraces > 1:
            raise ct.ControlMIMONotImplemented(
                "data: only single-input single-output responses (one "
                f"trace) are supported, got {data.ninputs} input(s), "
                f"{data.noutputs} output(s), {data.ntraces} trace(s)")
        if inputs is not None or timepts is not None:
            raise ct.ControlArgument("inputs and timepts are taken from the "
                                     "TimeResponseData; do not pass them")
        t, y, u = data.time, data.outputs, data.inputs
    elif isinstance(data, np.ndarray) and data.dtype.kind != "O":
        if timepts is None:
            raise ct.ControlArgument("timepts is needed when data is an "
                                     "array of outputs")
        t, y, u = timepts, data, inputs
    else:
        if len(data) not in (2, 3):
            raise ValueError("data must be (t, y) or (t, y, u), got a "
                             f"sequence of length {len(data)}")
        t, y = data[0], data[1]
        u = data[2] if len(data) == 3 else None
        if u is not None and inputs is not None:
            raise ct.ControlArgument("inputs given twice (in data and as "
                                     "inputs=)")
        u = inputs if u is None else u
        if timepts is not None:
            raise ct.ControlArgument("timepts given twice (in data and as "
                                     "timepts=)")
    t = _real_vector(t, "timepts")
    y = _real_vector(y, "outputs")
    if u is not None:
        u = _real_vector(u, "inputs")
    for name, arr in (("outputs", y), ("inputs", u)):
        if arr is not None and arr.size != t.size:
            raise ct.ControlDimension(
                f"{name} has {arr.size} samples but timepts has {t.size}")
    if t.size < 20:
        raise ValueError(f"data: at least 20 samples are needed, got {t.size}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("timepts must be strictly increasing")
    if np.ptp(dt) > 1e-6 * np.mean(dt):
        raise ValueError("timepts must be a uniform grid (spread of the "
                         f"steps {np.ptp(dt):.3g} s for a mean step "
                         f"{np.mean(dt):.3g} s); resample the record")
    _check_clipping(y)
    return t, y, u


def _check_clipping(y):
    """Raise if the record sits repeatedly on its maximum or minimum.

    A saturated sensor or amplifier flattens every peak beyond its range:
    runs of >= 3 equal samples at the extreme value, at two or more places
    (a run at the record's start, rest before a test, does not count), or
    one run longer than 2 % of the record.
    """
    for extreme, label in ((y.max(), "maximum"), (y.min(), "minimum")):
        at = np.concatenate([[False], y == extreme, [False]])
        edges = np.flatnonzero(np.diff(at.astype(np.int8)))
        starts, ends = edges[0::2], edges[1::2]
        lengths = ends - starts
        runs = (lengths >= 3) & (starts > 0)
        if runs.sum() >= 2 or np.any(lengths[runs] > 0.02 * y.size):
            raise ValueError(
                f"outputs look clipped: {int(lengths[runs].sum())} samples "
                f"sit at the {label} {extreme:.6g} in {int(runs.sum())} "
                "flat run(s); fit an unsaturated record")


def _frequency_arrays(data):
    if data.ninputs > 1 or data.noutputs > 1:
        raise ct.ControlMIMONotImplemented(
            "data: only single-input single-output frequency responses "
            f"are supported, got {data.ninputs} input(s), {data.noutputs} "
            "output(s)")
    omega = np.asarray(data.omega, dtype=float)
    h = np.asarray(data.frdata, dtype=complex).reshape(-1)
    if not np.all(np.isfinite(h)):
        raise ValueError("data: the frequency response contains NaN or inf")
    if not np.all(np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("data: omega must be finite and > 0 rad/s")
    if omega.size < 10:
        raise ValueError("data: at least 10 frequencies are needed, got "
                         f"{omega.size}")
    return omega, h


def _psd_arrays(data, frequency_unit):
    if isinstance(data, np.ndarray) or len(data) != 2:
        raise ValueError("data must be a pair (w, psd) for kind='psd'")
    w = _real_vector(data[0], "data[0] (frequencies)")
    psd = _real_vector(data[1], "data[1] (psd)")
    if w.size != psd.size:
        raise ct.ControlDimension(f"psd has {psd.size} values but the "
                                  f"frequencies have {w.size}")
    if np.any(psd <= 0):
        raise ValueError("data[1] (psd) must be > 0")
    if np.any(w < 0) or np.any(np.diff(w) <= 0):
        raise ValueError("data[0] (frequencies) must be >= 0 and strictly "
                         "increasing")
    if w.size < 10:
        raise ValueError(f"data: at least 10 frequencies are needed, got "
                         f"{w.size}")
    keep = w > 0
    w, psd = w[keep], psd[keep]
    if frequency_unit == "Hz":
        w = 2 * np.pi * w
    return w, psd


def _input_step(u, t):
    """(index of the step, step height) of a step input; None if zero."""
    if u is None or not np.any(u):
        return 0, None
    final = u[-1]
    # The first sample at the final level after the last one away from it.
    away = np.flatnonzero(np.abs(u - final) > 1e-9 * max(1.0, abs(final)))
    k0 = away[-1] + 1 if away.size else 0
    before = u[0] if k0 > 0 else 0.0
    if k0 > 0 and np.any(np.abs(u[:k0 - 1] - before) >
                         1e-9 * max(1.0, abs(before))):
        raise ValueError(
            "inputs must be zero (free decay or impulse response) or a step "
            "(constant before and after one change); general inputs are not "
            "supported: fit the free response after the input ends")
    height = final - before
    if height == 0:
        return 0, None
    return k0, height


# -- estimation by kind ----------------------------------------------------
def _estimate_time(t, y, u, *, num_modes, max_order, zeta_max, confidence):
    dt = float(np.mean(np.diff(t)))
    k0, height = _input_step(u, t)
    tau = t[k0:] - t[k0]
    ys = y[k0:]
    n = ys.size
    if n < 20:
        raise ValueError("data: fewer than 20 samples after the step")
    nyquist = np.pi / dt
    order = max_order or 30
    z, _ = fit.era_poles(ys, min(order, n // 3 - 1))
    p = fit.continuous_poles(z[np.abs(z) > 0], dt)
    p = p[p.imag > 0]
    wn, zeta = fit.pole_params(p)
    # Growing poles overflow the basis; they are spurious anyway.
    ok = (np.abs(zeta) < 1) & (zeta * wn * tau[-1] > -30)
    wn, zeta = wn[ok], zeta[ok]
    a, b, _, _ = fit.time_linear_coefficients(tau, ys, wn, zeta)
    cos_, sin_ = fit.damped_basis(tau, wn, zeta)
    energy = np.sum((cos_ * a + sin_ * b) ** 2, axis=0)
    total = np.sum((ys - ys.mean()) ** 2)
    wd = wn * np.sqrt(1 - zeta ** 2)
    loud = energy > 0.01 * total
    near = wd > _NYQUIST_FRACTION * nyquist
    if np.any(loud & near):
        raise ValueError(
            f"data: a mode at {wd[loud & near].max():.4g} rad/s (damped) is "
            f"within {100 * (1 - _NYQUIST_FRACTION):.0f} % of the Nyquist "
            f"frequency {nyquist:.4g} rad/s: the sample rate is too low "
            "(aliasing); sample at least 2.5 times faster than the "
            "highest mode")
    good = (zeta > 0) & (zeta <= zeta_max) & ~near & \
        (energy > _MIN_ENERGY * total)
    order_idx = np.flatnonzero(good)[np.argsort(energy[good])[::-1]]
    cand_wn = wn[order_idx][:_MAX_CANDIDATES]
    cand_zeta = zeta[order_idx][:_MAX_CANDIDATES]

    def build(idx):
        w_, z_ = cand_wn[idx], cand_zeta[idx]
        a_, b_, c0_, _ = fit.time_linear_coefficients(tau, ys, w_, z_)
        model = fit.TimeModel(tau, ys, len(idx))
        return model, model.pack(w_, z_, a_, b_, c0_)

    def check(model, x):
        mwn, mzeta, ma, mb, _ = model.unpack(x)
        mwd = mwn * np.sqrt(1 - mzeta ** 2)
        cos_, sin_ = fit.damped_basis(tau, mwn, mzeta)
        loud = np.sum((cos_ * ma + sin_ * mb) ** 2, axis=0) > 0.01 * total
        near = mwd > _NYQUIST_FRACTION * nyquist
        if np.any(near):
            k = np.flatnonzero(near)[0]
            return ((f"data: a mode at {mwd[k]:.4g} rad/s (damped) is near the "
                    f"Nyquist frequency {nyquist:.4g} rad/s (aliasing); "
                    "sample faster"), bool(loud[k]))
        if np.any(mzeta > zeta_max):
            return ((f"data: a fitted mode has zeta = {mzeta.max():.3g} > "
                    f"zeta_max = {zeta_max:g}"), False)
        return None

    res, model, criteria = _select(build, check, cand_wn.size, num_modes,
                                   nyquist)
    mwn, mzeta, ma, mb, c0 = model.unpack(res.x)
    mwd = mwn * np.sqrt(1 - mzeta ** 2)
    record = tau[-1]
    if record < 2 * 2 * np.pi / mwd.min():
        raise ValueError(
            f"data: the record after the step ({record:.4g} s) is shorter "
            f"than 2 periods of its lowest mode (damped period "
            f"{2 * np.pi / mwd.min():.4g} s); record at least "
            f"{4 * np.pi / mwd.min():.4g} s")
    c = (ma - 1j * mb) / 2.0
    poles = fit.upper_pole(mwn, mzeta)
    if height is None:
        residues, feedthrough = c, 0.0
    else:
        residues = c * poles / height
        feedthrough = c0 / height + np.sum(2 * (residues / poles).real)
    cov, rcond = fit.covariance(res)
    index = [(4 * k, 4 * k + 1) for k in range(model.m)]
    return _package(res, mwn, mzeta, residues, _peak_gain(residues, poles),
                    cov, rcond, index, feedthrough, confidence,
                    data_kind="time", method="ERA + NLS", offset=c0,
                    criteria=criteria)


def _estimate_frequency(omega, h, weighting, *, num_modes, max_order,
                        zeta_max, confidence):
    order = np.argsort(omega)
    omega, h = omega[order], h[order]
    if np.any(np.diff(omega) <= 0):
        raise ValueError("data: omega has repeated frequencies")
    s = 1j * omega
    mag = np.abs(h)
    if weighting == "relative":
        if np.any(mag == 0):
            raise ValueError("data: relative weighting needs a nonzero "
                             "frequency response; use weighting='uniform'")
        weight = 1.0 / mag
    else:
        weight = np.full(omega.size, 1.0 / np.sqrt(np.mean(mag ** 2)))
    pairs = max(1, min((max_order or 24) // 2, omega.size // 6))
    poles = fit.vector_fit(s, h, weight, pairs)
    wn, zeta = fit.pole_params(poles)
    r, _ = fit.frequency_residues(s, h, weight, poles)
    contrib = (r / (s[:, None] - poles) + r.conj() / (s[:, None] - poles.conj()))
    energy = np.sum(np.abs(contrib * weight[:, None]) ** 2, axis=0)
    total = np.sum(np.abs(h * weight) ** 2)
    good = (zeta > 0) & (zeta <= zeta_max) & (wn >= omega[0]) & \
        (wn <= omega[-1]) & (energy > _MIN_ENERGY * total)
    order_idx = np.flatnonzero(good)[np.argsort(energy[good])[::-1]]
    cand_wn = wn[order_idx][:_MAX_CANDIDATES]
    cand_zeta = zeta[order_idx][:_MAX_CANDIDATES]

    def build(idx):
        w_, z_ = cand_wn[idx], cand_zeta[idx]
        r_, d_ = fit.frequency_residues(s, h, weight, fit.upper_pole(w_, z_))
        model = fit.FrequencyModel(s, h, weight, len(idx))
        return model, model.pack(w_, z_, r_, d_)

    def check(model, x):
        mwn, mzeta, mr, _ = model.unpack(x)
        p_ = fit.upper_pole(mwn, mzeta)
        part = mr / (s[:, None] - p_) + mr.conj() / (s[:, None] - p_.conj())
        loud = np.sum(np.abs(part * weight[:, None]) ** 2, axis=0) > \
            0.01 * total
        # No measured frequency in the half-power band wn (1 +- zeta): the
        # peak itself is not observed.
        count = (np.searchsorted(omega, mwn * (1 + mzeta))
                 - np.searchsorted(omega, mwn * (1 - mzeta)))
        if np.any(count == 0):
            k = np.flatnonzero(count == 0)[0]
            spacing = np.interp(mwn[k], omega[1:], np.diff(omega))
            return ((f"data: no frequency of the grid (spacing {spacing:.3g} "
                    f"rad/s near {mwn[k]:.4g} rad/s) lies in the mode's "
                    f"half-power band wn (1 +- zeta) = [{mwn[k] * (1 - mzeta[k]):.4g}, "
                    f"{mwn[k] * (1 + mzeta[k]):.4g}] rad/s; measure more "
                    "frequencies around the resonance"), bool(loud[k]))
        if np.any(mzeta > zeta_max):
            return ((f"data: a fitted mode has zeta = {mzeta.max():.3g} > "
                    f"zeta_max = {zeta_max:g}"), False)
        return None

    res, model, criteria = _select(build, check, cand_wn.size, num_modes,
                                   10 * omega[-1])
    mwn, mzeta, residues, d = model.unpack(res.x)
    poles = fit.upper_pole(mwn, mzeta)
    cov, rcond = fit.covariance(res)
    index = [(4 * k, 4 * k + 1) for k in range(model.m)]
    return _package(res, mwn, mzeta, residues, _peak_gain(residues, poles),
                    cov, rcond, index, d, confidence,
                    data_kind="frequency", method="vector fitting + NLS",
                    offset=d, criteria=criteria)


def _estimate_psd(w, psd, *, num_modes, max_order, zeta_max, confidence):
    del max_order                     # no realisation for a spectrum
    starts = fit.half_power_peaks(w, psd, _MAX_CANDIDATES)
    starts = [s_ for s_ in starts if s_[1] <= zeta_max]
    if not starts:
        raise ValueError("data: no resonance peak found in the spectrum "
                         "(none rising by a factor 2 with a half-power "
                         "band inside the data and zeta <= zeta_max)")
    if num_modes is not None:
        if num_modes > len(starts):
            raise ValueError(f"num_modes={num_modes} but only {len(starts)} "
                             "resonance peak(s) found")
        starts = starts[:num_modes]
    cand = np.array(starts, dtype=float)
    wn0, zeta0, height0 = cand.T
    band = fit.psd_bands(w, wn0, zeta0)
    model = fit.PSDModel(w, psd, band, wn0.size)
    floor0 = np.array([np.percentile(model.logp[model.band == k], 10)
                       for k in range(model.m)])
    floor0 = np.minimum(np.exp(floor0), 0.5 * height0)
    x0 = model.pack(wn0, zeta0, height0 - floor0, floor0)
    res = fit.solve(model, x0, 10 * w[-1])
    if not res.success:
        warnings.warn(f"estimate_modes: the fit did not converge "
                      f"({res.message})", ConvergenceWarning, stacklevel=3)
    mwn, mzeta, heights, floors = model.unpack(res.x)
    spacing = np.interp(mwn, w[1:], np.diff(w))
    if np.any(2 * mzeta * mwn < spacing):
        raise ValueError("data: the frequency resolution of the spectrum is "
                         "coarser than a mode's half-power band 2 zeta wn; "
                         "use longer segments (finer resolution)")
    cov, rcond = fit.covariance(res, correlated=True)
    index = [(4 * k, 4 * k + 1) for k in range(model.m)]
    residues = np.full(model.m, np.nan + 1j * np.nan)
    # Each mode as 2 zeta wn**2 sqrt(h) / (s**2 + 2 zeta wn s + wn**2),
    # whose squared magnitude is h g(w).
    gains = 2 * mzeta * mwn ** 2 * np.sqrt(heights)
    return _package(res, mwn, mzeta, residues, heights, cov, rcond, index,
                    0.0, confidence, data_kind="psd",
                    method="half-power + NLS", offset=float(np.min(floors)),
                    criteria={}, criterion="prominence", psd_gains=gains)


# -- shared steps -------------------------------------------------------------
def _select(build, check, num_candidates, num_modes, wn_max):
    """Fit 1, 2, ... candidates; keep the admissible fit of least MDL.

    `check(model, x)` returns ``(reason, fatal)`` if a fitted set of
    modes is not admissible (a mode over-damped, near Nyquist or with no
    data in its half-power band), else None.  A quiet such mode is noise
    the fit drifted to, and the next number of modes is tried; a loud one
    (`fatal`) means the data cannot resolve it, and raises.
    """
    if num_candidates == 0:
        raise ValueError("data: no lightly damped mode found (none with "
                         "0 < zeta <= zeta_max and enough energy)")
    if num_modes is not None:
        if num_modes > num_candidates:
            raise ValueError(f"num_modes={num_modes} but only "
                             f"{num_candidates} candidate mode(s) found")
        tries = [num_modes]
    else:
        tries = range(1, num_candidates + 1)
    best, criteria, worse, reasons = None, {}, 0, []
    for m in tries:
        model, x0 = build(np.arange(m))
        res = fit.solve(model, x0, wn_max)
        verdict = check(model, res.x)
        if verdict is not None:
            if verdict[1]:
                raise ValueError(verdict[0])
            reasons.append(verdict[0])
            worse += 1
        else:
            value = fit.mdl(res, x0.size)
            criteria[m] = value
            if best is None or value < best[0]:
                best, worse = (value, res, model), 0
            else:
                worse += 1
        if best is not None and worse == 2:   # two more modes do not pay
            break
    if best is None:
        raise ValueError(reasons[0])
    _, res, model = best
    if not res.success:
        warnings.warn(f"estimate_modes: the fit did not converge "
                      f"({res.message})", ConvergenceWarning, stacklevel=3)
    return res, model, criteria


def _peak_gain(residues, poles):
    wd = poles.imag
    s = 1j * wd
    return np.abs(residues / (s - poles) + residues.conj() / (s - poles.conj()))


def _package(res, wn, zeta, residues, amplitude, cov, rcond, index, d,
             confidence, *, data_kind, method, offset, criteria,
             criterion="MDL", psd_gains=None):
    zq = scipy.stats.norm.ppf(0.5 + confidence / 2)
    if rcond < 1e-12:
        warnings.warn("estimate_modes: the fit's covariance is singular "
                      "(modes not identifiable from these data); the "
                      "intervals are nan", ConvergenceWarning, stacklevel=3)
        cov = np.full_like(cov, np.nan)
    modes = []
    for k, (iw, iz) in enumerate(index):
        sw, sz = np.sqrt(cov[iw, iw]), np.sqrt(cov[iz, iz])
        z = zeta[k]
        logit = np.log(z / (1 - z))
        half = zq * sz / (z * (1 - z))
        zint = tuple(float(1 / (1 + np.exp(-v)))
                     for v in (logit - half, logit + half))
        wint = (float(max(wn[k] - zq * sw, 0.0)), float(wn[k] + zq * sw))
        modes.append(ModeEstimate(
            wn=float(wn[k]), zeta=float(z), residue=complex(residues[k]),
            amplitude=float(amplitude[k]), wn_interval=wint,
            zeta_interval=zint, wn_std=float(sw), zeta_std=float(sz),
            confidence=confidence))
    order = np.argsort(wn)
    if psd_gains is None:
        model = _modal_statespace(wn[order], zeta[order], residues[order], d)
    else:
        model = _modal_statespace(wn[order], zeta[order], None, 0.0,
                                  gains=psd_gains[order])
    dof = max(res.fun.size - res.x.size, 1)
    return ModeEstimates(
        modes, method=method, order=2 * len(modes), criterion=criterion,
        data_kind=data_kind, model=model, confidence=confidence,
        offset=float(offset), residual_std=float(np.sqrt(2 * res.cost / dof)),
        criterion_values=criteria)


def _modal_statespace(wn, zeta, residues, d, gains=None):
    """Block-diagonal modal ``StateSpace`` of ``sum r/(s-p) + conj + d``.

    With `gains`, mode k is ``gains[k] / (s**2 + 2 zeta wn s + wn**2)``.
    """
    m = wn.size
    a = np.zeros((2 * m, 2 * m))
    b = np.zeros((2 * m, 1))
    c = np.zeros((1, 2 * m))
    p = fit.upper_pole(wn, zeta)
    for k in range(m):            # a few modes: a loop over modes is fine
        a[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [
            [0, 1], [-wn[k] ** 2, -2 * zeta[k] * wn[k]]]
        b[2 * k + 1, 0] = 1.0
        # (2 Re r s - 2 Re(r conj p)) / (s**2 + 2 zeta wn s + wn**2)
        c[0, 2 * k:2 * k + 2] = (
            [gains[k], 0.0] if gains is not None else
            [-2 * (residues[k] * p[k].conj()).real, 2 * residues[k].real])
    return ct.ss(a, b, c, [[float(d)]], name="estimated modes")
