"""estimate_modes for each kind of data: starts, order selection, fit."""

import warnings

import control as ct
import numpy as np
import scipy.optimize
import scipy.signal

from ..exceptions import ConvergenceWarning, _warn
from . import _fit as fit
from ._data import _input_step
from ._results import ModeEstimates, _package, _peak_gain

__all__ = []

# A mode's damped frequency above this fraction of the Nyquist frequency
# is too close to it to be told from an alias.
_NYQUIST_FRACTION = 0.8
# Candidates with less energy than this fraction of the record's are noise.
_MIN_ENERGY = 1e-8
# Most modes tried by the order selection.
_MAX_CANDIDATES = 8
# Step and free-decay records longer than this are fitted in block means.
_DECIMATE_ABOVE = 8000
# General-input records longer than this start from their cross-spectra.
_SPECTRAL_ABOVE = 16000


def _candidates(wn, zeta, energy, total, nyquist, zeta_max, alias=None):
    """Starting modes: physical, resolvable and not negligible, loudest
    first.  Raises if a loud one sits near the Nyquist frequency and
    ``alias(k)`` says that candidate k alone stands above the noise (no
    `alias`: the energies of an ARX start, fitted with all its nearly
    collinear poles at once, are too unreliable for that)."""
    wd = wn * np.sqrt(1 - zeta ** 2)
    loud = energy > 0.01 * total
    near = wd > _NYQUIST_FRACTION * nyquist
    if alias is not None and any(alias(k)
                                 for k in np.flatnonzero(loud & near)):
        raise ValueError(
            f"data: a mode at {wd[loud & near].max():.4g} rad/s (damped) is "
            f"within {100 * (1 - _NYQUIST_FRACTION):.0f} % of the Nyquist "
            f"frequency {nyquist:.4g} rad/s: the sample rate is too low "
            "(aliasing); sample at least 2.5 times faster than the "
            "highest mode")
    good = (zeta > 0) & (zeta <= zeta_max) & ~near & \
        (energy > _MIN_ENERGY * total)
    idx = np.flatnonzero(good)[np.argsort(energy[good])[::-1]]
    return wn[idx][:_MAX_CANDIDATES], zeta[idx][:_MAX_CANDIDATES]


def _local_noise(residuals, dt, w):
    """Variance per sample of the residuals' noise near frequencies `w`.

    The periodogram ``|FFT r|**2 / n`` (whose mean is the variance for
    white noise) smoothed over 5 % of the band: coloured noise is judged
    against its own level at each mode's frequency.
    """
    n = residuals.size
    spec = np.abs(np.fft.rfft(residuals - residuals.mean())) ** 2 / n
    width = max(5, spec.size // 20)
    kernel = np.ones(width) / width
    # By FFT: the kernel is 5 % of a long spectrum.
    smooth = scipy.signal.fftconvolve(np.pad(spec, width // 2, mode="edge"),
                                      kernel, mode="valid")[:spec.size]
    freqs = np.fft.rfftfreq(n, dt) * 2 * np.pi
    return np.interp(w, freqs, smooth)


def _insignificant(energy, residuals, dt, wd):
    """Modes whose energy is within what noise alone would fit.

    A damped sinusoid fitted to noise of local variance ``s2`` (per
    sample) takes about ``s2`` times a chi-square of 4 degrees of
    freedom, maximised over the record's frequencies: about ``2 log n +
    10`` times ``s2`` at most.
    """
    s2 = _local_noise(residuals, dt, wd)
    limit = (2.0 * np.log(residuals.size) + 10.0) * s2
    return energy < limit


def _time_check(contributions, total, nyquist, zeta_max, dt):
    """Admissibility of fitted time-domain modes (see `_select`)."""
    def check(model, x):
        mwn, mzeta = model.unpack(x)[:2]
        mwd = mwn * np.sqrt(1 - mzeta ** 2)
        parts = contributions(model, x)
        quiet = _insignificant(np.sum(parts ** 2, axis=0),
                               model.residuals(x), dt, mwd)
        if np.any(quiet):
            k = np.flatnonzero(quiet)[0]
            return ((f"data: the mode at {mwd[k]:.4g} rad/s (damped) is "
                     "within the noise"), False)
        near = mwd > _NYQUIST_FRACTION * nyquist
        if np.any(near):
            k = np.flatnonzero(near)[0]
            loud = np.sum(parts[:, k] ** 2) > 0.01 * total
            return ((f"data: a mode at {mwd[k]:.4g} rad/s (damped) is near "
                     f"the Nyquist frequency {nyquist:.4g} rad/s (aliasing); "
                     "sample faster"), bool(loud))
        if np.any(mzeta > zeta_max):
            return ((f"data: a fitted mode has zeta = {mzeta.max():.3g} > "
                     f"zeta_max = {zeta_max:g}"), False)
        return None
    return check


def _check_record(record, mwn, mzeta, what):
    mwd = mwn * np.sqrt(1 - mzeta ** 2)
    period = 2 * np.pi / mwd.min()
    if record < 2 * period:
        raise ValueError(
            f"data: the record {what}({record:.4g} s) is shorter than 2 "
            f"periods of its lowest mode (damped period {period:.4g} s); "
            f"record at least {2 * period:.4g} s")


def _empty(data_kind, method, reason, criteria, offset, confidence, gain):
    """No mode: the result is empty, its model the constant, and
    `reason` says why."""
    d = 0.0 if gain is None or data_kind != "time" else offset / gain
    if data_kind == "frequency":
        d = offset
    model = ct.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)),
                  [[float(d)]], name="estimated modes")
    return ModeEstimates([], method=method, order=0, criterion="MDL",
                         data_kind=data_kind, model=model,
                         confidence=confidence, offset=float(offset),
                         residual_std=float("nan"), criterion_values=criteria,
                         reason=f"data: {reason}")


def _estimate_time(t, y, u, *, method, input_hold, num_modes, max_order,
                   zeta_max, confidence):
    dt = float(np.mean(np.diff(t)))
    k0, height = _input_step(u, t)
    if method is None:
        method = "arx" if k0 is None else "era"
    if method == "era" and k0 is None:
        raise ValueError("method='era' needs a zero input (free decay or "
                         "impulse response) or a step; use method='arx' "
                         "for a general input")
    if method == "arx":
        if u is None or not np.any(u):
            raise ValueError("method='arx' needs a nonzero input (inputs)")
        return _estimate_input(t, y, u, dt, input_hold, num_modes=num_modes,
                               max_order=max_order, zeta_max=zeta_max,
                               confidence=confidence)
    tau = t[k0:] - t[k0]
    ys = y[k0:]
    n = ys.size
    if n < 20:
        raise ValueError("data: fewer than 20 samples after the step")
    # A long record is fitted in block means at the rate of its band: a mean of
    # damped sinusoids is a damped sinusoid at the block's centre, so the
    # model is unchanged and only its amplitudes scale, by `gain` below.
    q = fit.band_decimation(ys, dt) if n > _DECIMATE_ABOVE else 1
    if q > 1:
        ys = fit.block_average(ys, q)
        tau = (np.arange(ys.size) * q + (q - 1) / 2.0) * dt
        dt, n = q * dt, ys.size
    nyquist = np.pi / dt
    z, _ = fit.era_poles(ys, min(max_order or 30, n // 3 - 1))
    p = fit.continuous_poles(z[np.abs(z) > 0], dt)
    wn, zeta = fit.pole_params(p[p.imag > 0])
    # Growing poles overflow the basis; they are spurious anyway.
    ok = (np.abs(zeta) < 1) & (zeta * wn * tau[-1] > -30)
    wn, zeta = wn[ok], zeta[ok]
    a, b, _, _ = fit.time_linear_coefficients(tau, ys, wn, zeta)
    cos_, sin_ = fit.damped_basis(tau, wn, zeta)
    energy = np.sum((cos_ * a + sin_ * b) ** 2, axis=0)
    total = np.sum((ys - ys.mean()) ** 2)

    def alone(k):
        """Candidate k alone (and the offset) fits more than noise."""
        one = slice(k, k + 1)
        a_, b_, _, r_ = fit.time_linear_coefficients(tau, ys, wn[one],
                                                     zeta[one])
        c_, s_ = fit.damped_basis(tau, wn[one], zeta[one])
        e_ = np.sum((c_ * a_ + s_ * b_) ** 2, axis=0)
        wd_ = wn[one] * np.sqrt(1 - zeta[one] ** 2)
        return not _insignificant(e_, r_, dt, wd_)[0]

    cand_wn, cand_zeta = _candidates(wn, zeta, energy, total, nyquist,
                                     zeta_max, alias=alone)

    def build(idx):
        w_, z_ = cand_wn[idx], cand_zeta[idx]
        a_, b_, c0_, _ = fit.time_linear_coefficients(tau, ys, w_, z_)
        model = fit.TimeModel(tau, ys, len(idx))
        return model, model.pack(w_, z_, a_, b_, c0_)

    def contributions(model, x):
        mwn, mzeta, ma, mb, _ = model.unpack(x)
        c_, s_ = fit.damped_basis(tau, mwn, mzeta)
        return c_ * ma + s_ * mb

    null = _null_mdl(total, 1, n, total)
    res, model, criteria, reason = _select(
        build, _time_check(contributions, total, nyquist, zeta_max, dt),
        cand_wn.size, num_modes, nyquist, total, null, frequency_weight=3)
    if res is None:
        return _empty("time", "ERA + NLS", reason, criteria, ys.mean(),
                      confidence, height)
    mwn, mzeta, ma, mb, c0 = model.unpack(res.x)
    _check_record(tau[-1], mwn, mzeta, "after the step " if k0 else "")
    poles = fit.upper_pole(mwn, mzeta)
    # Mean of exp(p tau) over a block, relative to its centre.
    offsets = (np.arange(q) - (q - 1) / 2.0) * (dt / q)
    gain = np.mean(np.exp(np.outer(offsets, poles)), axis=0)
    c = (ma - 1j * mb) / 2.0 / gain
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


def _estimate_input(t, y, u, dt, hold, *, num_modes, max_order, zeta_max,
                    confidence):
    """A general input, the plant at rest at the first sample: ARX start,
    fit of the modal model simulated with the measured input.  A long
    record starts from a fit of its cross-spectral frequency response
    instead (see `_estimate_input_spectral`)."""
    if y.size > _SPECTRAL_ABOVE and np.ptp(u) > 0:
        out = _estimate_input_spectral(
            t, y, u, dt, hold, num_modes=num_modes, zeta_max=zeta_max,
            confidence=confidence)
        if out is not None:
            return out
    nyquist = np.pi / dt
    # An ARX model of a finely sampled record puts its poles near z = 1,
    # badly conditioned: fit it on block averages, at a rate that keeps
    # the output's band (see fit.decimation).
    q = fit.decimation(y, dt)
    yq, uq = fit.block_average(y, q), fit.block_average(u, q)
    order = min(max_order or 20, yq.size // 4)
    p = fit.continuous_poles(fit.arx_poles(yq, uq, order), q * dt)
    wn, zeta = fit.pole_params(p[p.imag > 0])
    ok = (np.abs(zeta) < 1) & (zeta * wn * (t[-1] - t[0]) > -30)
    wn, zeta = wn[ok], zeta[ok]
    total = np.sum((y - y.mean()) ** 2)
    r, d, c0, _ = fit.input_linear_coefficients(u, y, dt, wn, zeta, hold)
    parts = 2 * (fit.first_order_responses(u, dt, fit.upper_pole(wn, zeta),
                                           hold) * r).real
    energy = np.sum(parts ** 2, axis=0)

    cand_wn, cand_zeta = _candidates(wn, zeta, energy, total, nyquist,
                                     zeta_max)
    outside = np.zeros(0)
    general = _input_step(u, t)[0] is None
    if general:
        inside = _excited(u, dt, cand_wn)
        outside = cand_wn[~inside]
        cand_wn, cand_zeta = cand_wn[inside], cand_zeta[inside]
    order_ = fit.forward_selection(u, y, dt, cand_wn, cand_zeta, hold)
    cand_wn, cand_zeta = cand_wn[order_], cand_zeta[order_]

    def build(idx):
        w_, z_ = cand_wn[idx], cand_zeta[idx]
        r_, d_, c0_, _ = fit.input_linear_coefficients(u, y, dt, w_, z_,
                                                       hold)
        model = fit.InputModel(u, y, dt, len(idx), hold, q)
        return model, model.pack(w_, z_, r_, d_, c0_)

    # The fit compares block means (see fit.InputModel): the criteria and
    # the noise are those of the means.
    totalq = np.sum((yq - yq.mean()) ** 2)
    null_basis = np.column_stack([uq] + ([np.ones(uq.size)]
                                         if np.ptp(u) > 0 else []))
    coef0, *_ = np.linalg.lstsq(null_basis, yq, rcond=None)
    null = _null_mdl(np.sum((yq - null_basis @ coef0) ** 2),
                     null_basis.shape[1], yq.size, totalq)
    base_check = _time_check(lambda m_, x_: m_.modes(x_), totalq, nyquist,
                             zeta_max, q * dt)

    def check(model, x):
        verdict = base_check(model, x)
        if verdict is None and general:
            # The fit may move a candidate to where the input has no
            # energy (a mode rung by something else): not reported.
            mwn = model.unpack(x)[0]
            out = ~_excited(u, dt, mwn)
            if np.any(out):
                return ((f"data: the mode at {mwn[out][0]:.4g} rad/s lies "
                         "where the input has no energy (outside its "
                         "band)"), False)
        return verdict

    res, model, criteria, reason = _select(
        build, check, cand_wn.size, num_modes, nyquist, totalq, null,
        frequency_weight=3)
    if res is None:
        if reason == _NO_CANDIDATE and outside.size:
            reason = ("no candidate mode where the input has energy (those "
                      "at " + ", ".join(f"{w_:.4g}" for w_ in outside)
                      + " rad/s are outside the input's band)")
        return _empty("time", "ARX + NLS", reason, criteria,
                      coef0[-1] if np.ptp(u) > 0 else 0.0, confidence,
                      coef0[0])
    return _time_estimates(res, model, t, confidence, criteria, "ARX + NLS")


def _excited(u, dt, wn):
    """Whether the input has energy at each frequency `wn`: its Welch
    spectrum (segments of about n/8 samples, at least 64) there is over
    1e-2 of its peak, as for `_input_frf`.  A mode where a band-limited
    input (a chirp) has none is not the plant's response to it."""
    nperseg = int(min(u.size, max(64, 2 ** np.floor(np.log2(u.size / 8)))))
    f, puu = scipy.signal.welch(u, fs=1.0 / dt, nperseg=nperseg)
    return np.interp(wn, 2 * np.pi * f, puu) > 1e-2 * puu.max()


def _input_frf(y, u, dt):
    """H1 frequency response ``P_uy / P_uu`` of a record (Welch averages
    of segments of about n/8 samples, at most 2**15) on the band where
    the input has energy (``P_uu`` over 1e-2 of its peak, below 80 % of
    the Nyquist frequency), and that band's edges."""
    nperseg = int(2 ** np.clip(np.floor(np.log2(y.size / 8)), 8, 15))
    f, puu = scipy.signal.welch(u, fs=1.0 / dt, nperseg=nperseg)
    _, puy = scipy.signal.csd(u, y, fs=1.0 / dt, nperseg=nperseg)
    w = 2 * np.pi * f
    excited = (puu > 1e-2 * puu.max()) & (w > 0) & (
        w < _NYQUIST_FRACTION * np.pi / dt)
    return w[excited], puy[excited] / puu[excited]


def _polish_budget(n):
    """Evaluations of the time-domain fit started from the spectral fit:
    each simulates the record once, so a long record gets fewer (about
    3e6 simulated samples in all, at least 12)."""
    return int(max(12, min(200, 3e6 / n)))


def _estimate_input_spectral(t, y, u, dt, hold, *, num_modes, zeta_max,
                             confidence):
    """A long general-input record: the modes of its cross-spectral
    frequency response (vector fitting, its own order selection and noise
    checks) start a short fit of the modal model simulated with the
    measured input; None (use the ARX start) if the spectral fit fails.
    A mode the time fit finds within the noise is dropped and the rest
    refitted; the model without a mode wins if its MDL is less."""
    w, h = _input_frf(y, u, dt)
    if w.size < 20:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            start = _estimate_frequency(w, h, "auto", 0, num_modes=num_modes,
                                        max_order=None, zeta_max=zeta_max,
                                        confidence=confidence)
    except ValueError:
        return None
    q = fit.decimation(y, dt)
    yq, uq = fit.block_average(y, q), fit.block_average(u, q)
    totalq = np.sum((yq - yq.mean()) ** 2)
    null_basis = np.column_stack([uq, np.ones(uq.size)])
    coef0, *_ = np.linalg.lstsq(null_basis, yq, rcond=None)
    null = _null_mdl(np.sum((yq - null_basis @ coef0) ** 2), 2, yq.size,
                     totalq)
    if len(start) == 0:
        if num_modes is not None:
            return None
        return _empty("time", "cross-spectrum + NLS",
                      start.reason.removeprefix("data: ") + " (in the "
                      f"input's band {w[0]:.4g}-{w[-1]:.4g} rad/s)",
                      {0: null}, coef0[-1], confidence, coef0[0])
    nyquist = np.pi / dt
    check = _time_check(lambda m_, x_: m_.modes(x_), totalq, nyquist,
                        zeta_max, q * dt)
    wn, zeta = np.asarray(start.wn), np.asarray(start.zeta)
    budget = _polish_budget(y.size)
    while wn.size:
        model = fit.InputModel(u, y, dt, wn.size, hold, q)
        res = fit.solve(model, model.start(wn, zeta), nyquist,
                        max_nfev=budget)
        verdict = check(model, res.x)
        if verdict is None:
            break
        if num_modes is not None or verdict[1]:
            return None
        # Drop the quietest mode (the noise the fit drifted to).
        energy = np.sum(model.modes(res.x) ** 2, axis=0)
        keep = np.argsort(energy)[1:]
        mwn, mzeta = model.unpack(res.x)[:2]
        wn, zeta = mwn[np.sort(keep)], mzeta[np.sort(keep)]
    else:
        return _empty("time", "cross-spectrum + NLS",
                      "every mode of the frequency response is within "
                      "the noise of the record", {0: null}, coef0[-1],
                      confidence, coef0[0])
    value = fit.mdl(res, res.x.size + 2 * model.m, 1e-14 * totalq)
    criteria = {0: null, model.m: value}
    if num_modes is None and null <= value:
        return _empty("time", "cross-spectrum + NLS", _NULL_WINS, criteria,
                      coef0[-1], confidence, coef0[0])
    if not res.success and res.status != 0:
        _warn(f"estimate_modes: the fit did not converge "
              f"({res.message})", ConvergenceWarning)
    return _time_estimates(res, model, t, confidence, criteria,
                           "cross-spectrum + NLS")


def _time_estimates(res, model, t, confidence, criteria, method):
    """The estimates of a time-domain modal fit `res` of `model` over the
    record times `t`, after the record-length check."""
    mwn, mzeta, residues, d, c0 = model.unpack(res.x)
    _check_record(t[-1] - t[0], mwn, mzeta, "")
    poles = fit.upper_pole(mwn, mzeta)
    cov, rcond = fit.covariance(res)
    index = [(4 * k, 4 * k + 1) for k in range(model.m)]
    return _package(res, mwn, mzeta, residues, _peak_gain(residues, poles),
                    cov, rcond, index, d, confidence, data_kind="time",
                    method=method, offset=c0, criteria=criteria)


def _noise_level(h, mag):
    """Noise level ``a + b |H|`` of a measured frequency response.

    The second differences of neighbouring points are mostly noise on a
    grid fine enough to resolve the modes; their magnitudes, smoothed by a
    running median over 9 points, are fitted by ``a + b |H|`` with ``a, b
    >= 0`` (``scipy.optimize.nnls``), leaving out the points 3 times
    above the fit (a resonance's curvature on a coarse grid).  A level is
    kept above 1e-6 of the largest, so that no point gets an unbounded
    weight.
    """
    d2 = np.abs(h[2:] - 2 * h[1:-1] + h[:-2])
    d2 = np.concatenate([[d2[0]], d2, [d2[-1]]])
    return _level_fit(d2, mag)


def _level_fit(scatter, mag):
    """``a + b |H|`` (a, b >= 0) fitted to the running median over 9
    points of `scatter` (see `_noise_level`)."""
    half = 4
    padded = np.pad(scatter, half, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * half + 1)
    scatter = np.median(windows, axis=1)
    basis = np.column_stack([np.ones(mag.size), mag])
    keep = np.ones(mag.size, dtype=bool)
    for _ in range(4):
        # Near a resonance on a coarse grid the differences are the
        # response's own curvature, far above the noise: trimmed out.
        coef, _ = scipy.optimize.nnls(basis[keep], scatter[keep])
        level = basis @ coef
        trimmed = scatter <= 3.0 * level
        if trimmed.sum() < 10 or np.array_equal(trimmed, keep):
            break
        keep = trimmed
    if not np.all(np.isfinite(level)) or level.max() <= 0:
        return np.full(mag.size, np.sqrt(np.mean(mag ** 2)))
    return np.maximum(level, 1e-6 * level.max())


def _refined_weight(s, h, weight, pairs, mag, factor):
    """Weights ``factor / (a + b |H|)`` with the noise level read from the
    residuals of a vector fit (weighted by `weight`) instead of from
    second differences: on a grid that barely resolves a resonance, a
    smooth response's own curvature is proportional to ``|H|`` and would
    read as relative noise.  Two passes, each fit weighted by the level
    of the one before."""
    for _ in range(2):
        poles = fit.vector_fit(s, h, weight, pairs)
        r, d = fit.frequency_residues(s, h, weight, poles)
        model = (fit._pair_basis(s, poles) @ np.column_stack(
            [r.real, r.imag]).ravel()) + d
        level = _variance_fit(np.abs(h - model) * factor, mag)
        if level is None:             # an exact fit: keep the weights
            break
        weight = factor / level
    return weight


def _variance_fit(resid, mag):
    """Noise level ``sqrt(a**2 + b**2 |H|**2)`` from residuals: the
    additive and relative variances add, fitted (``scipy.optimize.nnls``)
    to the squared residuals point by point (a running median would
    smear a relative level across a sharp peak), each point weighted by
    the reciprocal of its variance (the squared residuals scatter as much
    as their mean; iterated from an unweighted fit), leaving out the
    points 10 times above the fit (misfit; noise alone exceeds that with
    a probability of about 5e-5).  Kept above 1e-6 of its largest
    value.  None if the residuals show no noise (all zero, or zero but
    for the points left out): the caller keeps its weights."""
    # In units of the largest residual and magnitude: no overflow.
    r_max, m_max = np.max(resid), np.max(mag)
    if not (np.isfinite(r_max) and r_max > 0 and np.isfinite(m_max)):
        return None
    r2 = (resid / r_max) ** 2
    basis = np.column_stack([np.ones(mag.size),
                             (mag / m_max) ** 2 if m_max > 0
                             else np.zeros(mag.size)])
    keep = np.ones(mag.size, dtype=bool)
    var = np.ones(mag.size)
    for _ in range(6):
        rows = keep / var
        coef, _ = scipy.optimize.nnls(basis * rows[:, None], r2 * rows)
        fitted = basis @ coef
        if not fitted.max() > 0:
            return None
        var = np.maximum(fitted, 1e-12 * fitted.max())
        trimmed = r2 <= 10.0 * var
        if trimmed.sum() < 10:
            break
        keep = trimmed
    level = r_max * np.sqrt(var)
    return np.maximum(level, 1e-6 * level.max())


def _estimate_frequency(omega, h, weighting, power, *, num_modes,
                        max_order, zeta_max, confidence):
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
    elif weighting == "auto":
        weight = 1.0 / _noise_level(h, mag)
    else:
        weight = np.full(omega.size, 1.0 / np.sqrt(np.mean(mag ** 2)))
    # A velocity or acceleration response is (j w)**power times the
    # displacement's: fit the displacement, each point weighted as the
    # measured one (its error divided by the same factor).
    h = h / (1j * omega) ** power
    weight = weight * omega ** power
    pairs = max(1, min((max_order or 24) // 2, omega.size // 6))
    if weighting == "auto":
        weight = _refined_weight(s, h, weight, pairs, mag, omega ** power)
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
        energy = np.sum(np.abs(part * weight[:, None]) ** 2, axis=0)
        # Within the noise: under what a mode fitted to noise alone takes
        # (as for time data; each point holds 2 residuals).
        s2 = np.mean(model.residuals(x) ** 2)
        noise = energy < (2.0 * np.log(omega.size) + 10.0) * 2.0 * s2
        if np.any(noise):
            k = np.flatnonzero(noise)[0]
            return ((f"data: the mode at {mwn[k]:.4g} rad/s is within the "
                     "noise"), False)
        loud = energy > 0.01 * total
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
        # A quiet mode narrower than the grid's spacing rests on one
        # point: an outlier of the noise, not a resonance.
        spacing = np.interp(mwn, omega[1:], np.diff(omega))
        spike = (2 * mzeta * mwn < spacing) & ~loud
        if np.any(spike):
            k = np.flatnonzero(spike)[0]
            return ((f"data: the mode at {mwn[k]:.4g} rad/s is narrower "
                     f"(2 zeta wn = {2 * mzeta[k] * mwn[k]:.3g} rad/s) than "
                     f"the grid's spacing {spacing[k]:.3g} rad/s and quiet: "
                     "noise"), False)
        if np.any(mzeta > zeta_max):
            return ((f"data: a fitted mode has zeta = {mzeta.max():.3g} > "
                    f"zeta_max = {zeta_max:g}"), False)
        return None

    w2 = weight ** 2
    d0 = np.sum(w2 * h.real) / np.sum(w2)
    null = _null_mdl(np.sum(w2 * np.abs(h - d0) ** 2), 1, 2 * omega.size,
                     total)
    res, model, criteria, reason = _select(build, check, cand_wn.size,
                                           num_modes, 10 * omega[-1], total,
                                           null)
    if res is None:
        return _empty("frequency", "vector fitting + NLS", reason, criteria,
                      d0, confidence, 1.0)
    mwn, mzeta, residues, d = model.unpack(res.x)
    poles = fit.upper_pole(mwn, mzeta)
    cov, rcond = fit.covariance(res)
    index = [(4 * k, 4 * k + 1) for k in range(model.m)]
    return _package(res, mwn, mzeta, residues, _peak_gain(residues, poles),
                    cov, rcond, index, d, confidence,
                    data_kind="frequency", method="vector fitting + NLS",
                    offset=d, criteria=criteria)


def _estimate_psd(w, psd, power, *, num_modes, max_order, zeta_max,
                  confidence):
    del max_order                     # no realisation for a spectrum
    starts = fit.half_power_peaks(w, psd, _MAX_CANDIDATES)
    starts = [s_ for s_ in starts if s_[1] <= zeta_max]
    if not starts and num_modes is None:
        return _empty("psd", "half-power + NLS",
                      "no resonance peak found in the spectrum (none "
                      "rising by a factor 2 with a half-power band inside "
                      "the data and zeta <= zeta_max)", {}, 0.0, confidence,
                      None)
    if num_modes is not None:
        if num_modes > len(starts):
            raise ValueError(f"num_modes={num_modes} but only {len(starts)} "
                             "resonance peak(s) found")
        starts = starts[:num_modes]
    cand = np.array(starts, dtype=float)
    spacing = np.median(np.diff(w))
    loud_level = 1e-2 * cand[:, 2].max()

    def resolved(wn_, zeta_, height_):
        """Keep peaks wider than the resolution; a narrower one is a
        noise peak (as wide as the spectral window) if quiet, and an
        unresolved resonance, which raises, if loud (>= 1 % of the
        highest peak)."""
        # 1.01: a fit resting on its lower damping bound (2 bins) counts.
        narrow = 2 * zeta_ * wn_ < 2.02 * spacing
        if np.any(narrow & (height_ >= loud_level)):
            k = np.flatnonzero(narrow & (height_ >= loud_level))[0]
            raise ValueError(
                f"data: the frequency resolution of the spectrum "
                f"({spacing:.3g} rad/s) is too coarse for the peak at "
                f"{wn_[k]:.4g} rad/s (half-power band 2 zeta wn = "
                f"{2 * zeta_[k] * wn_[k]:.3g} rad/s, under 2 bins); use "
                "longer segments (finer resolution)")
        return ~narrow

    cand = cand[resolved(*cand.T)]
    while True:
        wn0, zeta0, height0 = cand.T
        band = fit.psd_bands(w, wn0, zeta0)
        model = fit.PSDModel(w, psd, band, wn0.size, power)
        floor0 = np.array([np.percentile(model.logp[model.band == k], 10)
                           for k in range(model.m)])
        floor0 = np.minimum(np.exp(floor0), 0.5 * height0)
        # The relative signs of the modal gains are not in a spectrum's
        # magnitude: try each pattern (first gain positive) for up to 4
        # modes, keep the best fit.
        signs = [np.ones(model.m)]
        if 1 < model.m <= 4:
            signs = [np.array([1.0] + [1.0 - 2.0 * ((k >> j) & 1)
                                       for j in range(model.m - 1)])
                     for k in range(2 ** (model.m - 1))]
        # Damping bounded below by a 2-bin half-power band: the fit may not
        # collapse into a noise spike.
        model.zeta_min = spacing / wn0
        res = min((fit.solve(model, model.pack(
            wn0, zeta0, sign * np.sqrt(height0 - floor0), floor0),
            10 * w[-1]) for sign in signs), key=lambda r: r.cost)
        mwn, mzeta, heights, floors = model.unpack(res.x)
        # A quiet peak must rise at least 2 times above its background
        # (else the half-power points are the background's) and have its
        # damping determined to better than +-50 % (one standard error),
        # else it is noise; a loud one stays, with its intervals.
        cov, rcond = fit.covariance(res, correlated=True)
        zstd = np.sqrt(np.abs(np.diag(cov)[1::4]))
        keep = resolved(mwn, mzeta, heights) & (mzeta <= zeta_max) & (
            (heights >= loud_level)
            | ((heights >= 2 * floors) & (zstd <= 0.5 * mzeta)))
        if keep.all():
            break
        if not keep.any():
            return _empty("psd", "half-power + NLS",
                          "no resolved resonance peak in the spectrum "
                          "(none 2 times above its background with its "
                          "damping determined to +-50 %)", {}, 0.0,
                          confidence, None)
        cand = cand[keep]
    if not res.success:
        _warn(f"estimate_modes: the fit did not converge "
              f"({res.message})", ConvergenceWarning)
    index = [(4 * k, 4 * k + 1) for k in range(model.m)]
    residues = np.full(model.m, np.nan + 1j * np.nan)
    # Each mode as 2 zeta wn**2 c / (s**2 + 2 zeta wn s + wn**2): the
    # model's squared magnitude is the fitted spectrum less the background.
    gains = 2 * mzeta * mwn ** 2 * model.gains(res.x)
    return _package(res, mwn, mzeta, residues, heights, cov, rcond, index,
                    0.0, confidence, data_kind="psd",
                    method="half-power + NLS", offset=float(np.min(floors)),
                    criteria={}, criterion="prominence",
                    psd_gains=gains / mwn ** power, psd_power=power)


# -- shared steps -------------------------------------------------------------
def _null_mdl(rss, num_params, num_residuals, total):
    """MDL of the model without a mode (`num_params` linear terms)."""
    n = num_residuals
    rss = max(rss, 1e-14 * total, np.finfo(float).tiny)
    return 0.5 * n * np.log(rss / n) + 0.5 * num_params * np.log(n)


_NO_CANDIDATE = ("no lightly damped mode found (none with 0 < zeta <= "
                 "zeta_max and enough energy)")
_NULL_WINS = ("the model without a mode describes the data best (minimum "
              "description length): no resonance above the noise")


def _select(build, check, num_candidates, num_modes, wn_max, total,
            null, frequency_weight=1):
    """Fit 0, 1, 2, ... candidates; keep the admissible fit of least MDL.

    `null` is the MDL of the model without a mode; if it is the least,
    ``(None, None, criteria, reason)`` is returned.  `check(model, x)`
    returns ``(reason, fatal)`` if a fitted set of modes is not
    admissible (a mode over-damped, near Nyquist or with no data in its
    half-power band), else None.  A quiet such mode is noise the fit
    drifted to, and the next number of modes is tried; a loud one
    (`fatal`) that describes the data better than every admissible fit
    means the data cannot resolve it, and raises.
    """
    if num_modes is not None:
        if num_modes > num_candidates:
            raise ValueError(f"num_modes={num_modes} but only "
                             f"{num_candidates} candidate mode(s) found")
        tries, best, criteria = [num_modes], None, {}
    else:
        if num_candidates == 0:
            return None, None, {0: null}, _NO_CANDIDATE
        tries, best, criteria = (range(1, num_candidates + 1),
                                 (null, None, None), {0: null})
    worse, reasons = 0, []
    for m in tries:
        model, x0 = build(np.arange(m))
        # A short budget: a set with a noise mode often wanders; the
        # chosen fit is finished below.
        res = fit.solve(model, x0, wn_max, max_nfev=40)
        # Residuals below 1e-7 of the data's rms are rounding.
        # A frequency fitted to a record of n samples is known to
        # n**-1.5, not n**-0.5: it costs `frequency_weight` (3 for time
        # series) parameters in the code length (Rissanen, Hannan).
        value = fit.mdl(res, x0.size + (frequency_weight - 1) * m,
                        1e-14 * total)
        verdict = check(model, res.x)
        if verdict is not None:
            if verdict[1] and (best is None or value < best[0]):
                raise ValueError(verdict[0])
            reasons.append(verdict[0])
            worse += 1
        else:
            criteria[m] = value
            if best is None or value < best[0]:
                best, worse = (value, res, model), 0
            else:
                worse += 1
        if best is not None and worse == 2:   # two more modes do not pay
            break
    if best is None:
        if num_modes is not None:
            raise ValueError(f"num_modes={num_modes} is more modes than the "
                             f"data support ({reasons[0]}); let the order "
                             "selection choose (num_modes=None)")
        raise ValueError(reasons[0])
    _, res, model = best
    if res is None:
        return None, None, criteria, _NULL_WINS
    if res.status == 0:                       # budget exhausted: finish it
        res = fit.solve(model, res.x, wn_max, max_nfev=400)
    if not res.success:
        _warn(f"estimate_modes: the fit did not converge "
              f"({res.message})", ConvergenceWarning)
    return res, model, criteria, None
