"""Numerical core of :func:`control_shapers.estimate_modes`.

Three modal models, each with a start-value generator and an analytic (or
finite-difference) Jacobian for ``scipy.optimize.least_squares``:

* time: ``y(tau) = c0 + sum_k exp(-sigma_k tau) (a_k cos(wd_k tau) +
  b_k sin(wd_k tau))``, started from an ERA realisation of the record;
* frequency: ``H(s) = d + sum_k r_k/(s - p_k) + conj(r_k)/(s - conj(p_k))``,
  started from vector fitting;
* PSD: ``P(w) = b + |sum_k c_k H_k(w)|**2`` (b per mode's band) with the
  unit-peak resonance ``H_k = 2 zeta_k wn_k**2 / (wn_k**2 - w**2 + 2j
  zeta_k wn_k w)`` and real signed gains, started from half-power
  estimates of the peaks.

The nonlinear parameters are ``(wn_k, zeta_k)`` per mode, the undamped
natural frequency in rad/s and the damping ratio, so the covariance of the
fit is the covariance of what is reported.
"""

import numpy as np
import scipy.linalg
import scipy.optimize
import scipy.signal

__all__ = []

# Damping is kept strictly inside (0, 1) in the fits (the logit interval
# of the public module needs 0 < zeta < 1).
ZETA_BOUNDS = (1e-7, 0.999)


def _sqrt1m(zeta):
    return np.sqrt(1.0 - zeta ** 2)


def continuous_poles(z, dt):
    """Continuous poles ``log(z)/dt`` (principal branch) of discrete poles."""
    z = np.asarray(z, dtype=complex)
    with np.errstate(divide="ignore"):
        return np.log(z) / dt


def pole_params(p):
    """(wn, zeta) of continuous poles with positive imaginary part."""
    wn = np.abs(p)
    return wn, -p.real / wn


# -- ERA (eigensystem realisation) on a response record ------------------
def era_poles(y, order, rows=None):
    """Discrete poles of an ERA realisation of order `order` of `y`.

    `y` is read as the Markov parameters (impulse or free response) of a
    system: the shift-invariance of its Hankel matrix gives the poles.
    A step response is the free response of the plant augmented with a
    pole at z = 1, so it works there too.  Returns the poles and the
    singular values of the Hankel matrix.
    """
    n = y.size
    if rows is None:
        rows = min(n // 3, 300)
    rows = max(rows, order + 1)
    cols = n - rows
    # Hankel matrix without copying: a strided view, then one shift.
    hank = np.lib.stride_tricks.sliding_window_view(y, cols)
    h0, h1 = hank[:rows], hank[1:rows + 1]
    # The left singular vectors from the small Gram matrix (rows x rows):
    # much cheaper than an SVD of the full (rows x cols) matrix.
    gram = h0 @ h0.T
    evals, evecs = scipy.linalg.eigh(gram)
    idx = np.argsort(evals)[::-1]
    sv = np.sqrt(np.maximum(evals[idx], 0.0))
    u = evecs[:, idx[:order]]
    s = sv[:order]
    keep = s > s[0] * 1e-13
    u, s = u[:, keep], s[keep]
    # h0 = U S V^T  =>  V = h0^T U / S; A = S^-1/2 U^T h1 V S^-1/2.
    v = (h0.T @ u) / s
    a = (u.T @ (h1 @ v)) / np.sqrt(s)[:, None] / np.sqrt(s)[None, :]
    return np.linalg.eigvals(a), sv


def damped_basis(tau, wn, zeta):
    """Columns exp(-sigma tau) cos(wd tau), ... sin(wd tau) per mode."""
    sigma = zeta * wn
    wd = wn * _sqrt1m(zeta)
    env = np.exp(-np.outer(tau, sigma))
    arg = np.outer(tau, wd)
    return env * np.cos(arg), env * np.sin(arg)


def time_linear_coefficients(tau, y, wn, zeta, offset=True):
    """Linear least squares of the amplitudes for fixed modes."""
    cos_, sin_ = damped_basis(tau, wn, zeta)
    cols = [cos_, sin_] + ([np.ones((tau.size, 1))] if offset else [])
    basis = np.hstack(cols)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    m = wn.size
    a, b = coef[:m], coef[m:2 * m]
    c0 = coef[2 * m] if offset else 0.0
    return a, b, c0, y - basis @ coef


class TimeModel:
    """Sum of damped sinusoids plus a constant, x = [wn, zeta, a, b]*m + c0."""

    def __init__(self, tau, y, m):
        self.tau, self.y, self.m = tau, y, m
        self._cache = (None, None)

    def pack(self, wn, zeta, a, b, c0):
        return np.concatenate([np.column_stack([wn, zeta, a, b]).ravel(),
                               [c0]])

    def unpack(self, x):
        q = x[:-1].reshape(self.m, 4)
        return q[:, 0], q[:, 1], q[:, 2], q[:, 3], x[-1]

    def bounds(self, wn_max):
        lo = np.tile([1e-12, ZETA_BOUNDS[0], -np.inf, -np.inf], self.m)
        hi = np.tile([wn_max, ZETA_BOUNDS[1], np.inf, np.inf], self.m)
        return np.append(lo, -np.inf), np.append(hi, np.inf)

    def _parts(self, x):
        wn, zeta, a, b, c0 = self.unpack(x)
        # least_squares evaluates the Jacobian at the point whose residuals
        # it just computed: keep the basis of the last (wn, zeta).
        key = x[:-1].reshape(self.m, 4)[:, :2].tobytes()
        if self._cache[0] != key:
            self._cache = (key, damped_basis(self.tau, wn, zeta))
        cos_, sin_ = self._cache[1]
        return wn, zeta, a, b, c0, cos_, sin_

    def residuals(self, x):
        _, _, a, b, c0, cos_, sin_ = self._parts(x)
        return cos_ @ a + sin_ @ b + c0 - self.y

    def jacobian(self, x):
        wn, zeta, a, b, _, cos_, sin_ = self._parts(x)
        tau = self.tau[:, None]
        f = cos_ * a + sin_ * b                 # each mode's contribution
        df_dsigma = -tau * f
        df_dwd = tau * (-sin_ * a + cos_ * b)
        rt = _sqrt1m(zeta)
        jac = np.empty((self.tau.size, 4 * self.m + 1))
        jac[:, 0:-1:4] = df_dsigma * zeta + df_dwd * rt
        jac[:, 1:-1:4] = df_dsigma * wn - df_dwd * wn * zeta / rt
        jac[:, 2:-1:4] = cos_
        jac[:, 3:-1:4] = sin_
        jac[:, -1] = 1.0
        return jac


# -- frequency response ---------------------------------------------------
def upper_pole(wn, zeta):
    return wn * (-zeta + 1j * _sqrt1m(zeta))


def vector_fit(s, h, weight, num_pairs, iterations=12):
    """Poles of a rational fit of `h` at `s` by vector fitting.

    Real-valued formulation with complex-conjugate starting poles
    log-spaced over the band, a constant term, and stable-pole flipping.
    Returns the complex poles with positive imaginary part.
    """
    w = np.abs(s)
    beta = np.geomspace(w.min(), w.max(), num_pairs)
    poles = -0.01 * beta + 1j * beta
    for _ in range(iterations):
        phi = _pair_basis(s, poles)                        # (N, 2n)
        lhs = np.hstack([phi, np.ones((s.size, 1)), -h[:, None] * phi])
        lhs = lhs * weight[:, None]
        rhs = h * weight
        a_ = np.vstack([lhs.real, lhs.imag])
        b_ = np.concatenate([rhs.real, rhs.imag])
        scale = np.linalg.norm(a_, axis=0)
        scale[scale == 0] = 1.0
        sol, *_ = np.linalg.lstsq(a_ / scale, b_, rcond=None)
        sol = sol / scale
        ctil = sol[2 * num_pairs + 1:]
        # New poles: zeros of sigma(s) = 1 + sum ctil phi, the eigenvalues
        # of A - b ctil^T in the real block form.
        blocks = [np.array([[p.real, p.imag], [-p.imag, p.real]])
                  for p in poles]
        amat = scipy.linalg.block_diag(*blocks)
        bvec = np.tile([2.0, 0.0], num_pairs)
        eig = np.linalg.eigvals(amat - np.outer(bvec, ctil))
        eig = np.where(eig.real > 0, -eig.conj(), eig)     # flip unstable
        upper = eig[eig.imag > 0]
        if upper.size == 0:
            break
        poles = upper
        num_pairs = poles.size
    return poles


def _pair_basis(s, poles):
    """Real basis 1/(s-p) + 1/(s-conj p), j/(s-p) - j/(s-conj p)."""
    g1 = 1.0 / (s[:, None] - poles[None, :])
    g2 = 1.0 / (s[:, None] - poles.conj()[None, :])
    out = np.empty((s.size, 2 * poles.size), dtype=complex)
    out[:, 0::2] = g1 + g2
    out[:, 1::2] = 1j * (g1 - g2)
    return out


def frequency_residues(s, h, weight, poles):
    """Residues and constant term of the modal fit for fixed poles."""
    phi = np.hstack([_pair_basis(s, poles), np.ones((s.size, 1))])
    a_ = phi * weight[:, None]
    b_ = h * weight
    sol, *_ = np.linalg.lstsq(np.vstack([a_.real, a_.imag]),
                              np.concatenate([b_.real, b_.imag]), rcond=None)
    r = sol[0:-1:2] + 1j * sol[1:-1:2]
    return r, sol[-1]


class FrequencyModel:
    """Modal sum plus a constant, x = [wn, zeta, Re r, Im r]*m + d."""

    def __init__(self, s, h, weight, m):
        self.s, self.h, self.weight, self.m = s, h, weight, m

    def pack(self, wn, zeta, r, d):
        return np.concatenate([np.column_stack(
            [wn, zeta, r.real, r.imag]).ravel(), [d]])

    def unpack(self, x):
        q = x[:-1].reshape(self.m, 4)
        return q[:, 0], q[:, 1], q[:, 2] + 1j * q[:, 3], x[-1]

    def bounds(self, wn_max):
        lo = np.tile([1e-12, ZETA_BOUNDS[0], -np.inf, -np.inf], self.m)
        hi = np.tile([wn_max, ZETA_BOUNDS[1], np.inf, np.inf], self.m)
        return np.append(lo, -np.inf), np.append(hi, np.inf)

    def evaluate(self, x, s=None):
        s = self.s if s is None else s
        wn, zeta, r, d = self.unpack(x)
        p = upper_pole(wn, zeta)
        g1 = 1.0 / (s[:, None] - p)
        g2 = 1.0 / (s[:, None] - p.conj())
        return (g1 @ r + g2 @ r.conj()) + d

    def residuals(self, x):
        err = (self.evaluate(x) - self.h) * self.weight
        return np.concatenate([err.real, err.imag])

    def jacobian(self, x):
        wn, zeta, r, _ = self.unpack(x)
        s = self.s[:, None]
        p = upper_pole(wn, zeta)
        g1 = 1.0 / (s - p)
        g2 = 1.0 / (s - p.conj())
        dp_dwn = p / wn
        dp_dzeta = wn * (-1.0 - 1j * zeta / _sqrt1m(zeta))
        dh_dp = r * g1 ** 2
        dh_dpc = r.conj() * g2 ** 2
        jac = np.empty((self.s.size, 4 * self.m + 1), dtype=complex)
        jac[:, 0:-1:4] = dh_dp * dp_dwn + dh_dpc * dp_dwn.conj()
        jac[:, 1:-1:4] = dh_dp * dp_dzeta + dh_dpc * dp_dzeta.conj()
        jac[:, 2:-1:4] = g1 + g2
        jac[:, 3:-1:4] = 1j * (g1 - g2)
        jac[:, -1] = 1.0
        jac *= self.weight[:, None]
        return np.vstack([jac.real, jac.imag])


# -- power spectrum -------------------------------------------------------
def _smooth(x, width):
    kernel = np.ones(width) / width
    pad = np.pad(x, width // 2, mode="edge")
    return np.convolve(pad, kernel, mode="valid")[:x.size]


def half_power_peaks(w, psd, max_peaks, smooth=5):
    """Start values (wn, zeta, height) of the most prominent peaks.

    Peaks of the spectrum smoothed over `smooth` bins (a moving average of
    its logarithm, which tames the scatter of a Welch estimate) that rise
    above their surroundings by a factor of 2 and by 6 times the scatter
    of the smoothed log-spectrum.  The damping is the
    half-power estimate ``zeta = (w2 - w1) / (2 wp)`` where ``w1 < wp <
    w2`` are the frequencies (linearly interpolated) at which the smoothed
    spectrum falls to half its peak value ``P(wp)``.
    """
    log_sm = _smooth(np.log(psd), smooth)
    sm = np.exp(log_sm)
    # Scatter of the smoothed log-spectrum from differences `smooth` bins
    # apart (nearly independent); a peak must stand 6 of them above it.
    diff = log_sm[smooth:] - log_sm[:-smooth]
    scatter = 1.4826 * np.median(np.abs(diff - np.median(diff))) / np.sqrt(2)
    peaks, props = scipy.signal.find_peaks(
        log_sm, prominence=max(np.log(2.0), 6.0 * scatter))
    order = np.argsort(props["prominences"])[::-1][:max_peaks]
    out = []
    for k in peaks[order]:
        half = sm[k] / 2.0
        below = np.flatnonzero(sm[:k] <= half)
        above = np.flatnonzero(sm[k:] <= half)
        if below.size == 0 or above.size == 0:
            continue                    # the half-power band is cut off
        lo, hi = below[-1], k + above[0]
        w1 = np.interp(half, [sm[lo], sm[lo + 1]], [w[lo], w[lo + 1]])
        w2 = np.interp(half, [sm[hi], sm[hi - 1]], [w[hi], w[hi - 1]])
        zeta = max((w2 - w1) / (2.0 * w[k]), 1e-4)
        out.append((w[k], min(zeta, 0.5), sm[k]))
    return out


def psd_bands(w, wn, zeta):
    """Index of the nearest mode's band for each bin, -1 outside all.

    Each mode is fitted on ``|w - wn| <= max(10 zeta wn, 20 bins)``, at
    most ``0.3 wn``: the peak and its flanks, where the resonance shape
    dominates (far tails are shaped by the other modes and the sensor).
    """
    step = np.median(np.diff(w))
    half = np.minimum(np.maximum(10.0 * zeta * wn, 20.0 * step), 0.3 * wn)
    dist = np.abs(w[:, None] - wn[None, :])
    inside = dist <= half[None, :]
    nearest = np.argmin(np.where(inside, dist, np.inf), axis=1)
    return np.where(inside.any(axis=1), nearest, -1)


class PSDModel:
    """log of |sum_k c_k H_k|**2 + b_band, x = [wn, zeta, c, log b]*m.

    ``H_k = 2 zeta_k wn_k**2 / (wn_k**2 - w**2 + 2j zeta_k wn_k w)`` has
    unit peak magnitude, so ``c_k**2`` is the mode's peak height.  The
    modes add coherently with real signed gains ``c_k`` (real modal
    residues, as for proportional damping): near one peak the others'
    tails add to or subtract from it, which shifts the apparent peak.
    Each mode's band (see :func:`psd_bands`) has its own background
    level ``b_band`` (sensor noise).
    """

    def __init__(self, w, psd, band, m, power=0):
        keep = band >= 0
        self.w, self.logp, self.band, self.m = (w[keep], np.log(psd[keep]),
                                                band[keep], m)
        self.zeta_min = np.full(m, ZETA_BOUNDS[0])
        # Velocity (1) or acceleration (2) of the resonance: H_k (w/wn)**k.
        self.power = power

    def pack(self, wn, zeta, gain, floor):
        return np.column_stack([wn, zeta, gain, np.log(floor)]).ravel()

    def unpack(self, x):
        """(wn, zeta, peak height c**2, background b) per mode."""
        q = x.reshape(self.m, 4)
        return q[:, 0], q[:, 1], q[:, 2] ** 2, np.exp(q[:, 3])

    def gains(self, x):
        return x.reshape(self.m, 4)[:, 2].copy()

    def bounds(self, wn_max):
        lo = np.tile([1e-12, ZETA_BOUNDS[0], -np.inf, -np.inf], self.m)
        lo[1::4] = np.maximum(self.zeta_min, ZETA_BOUNDS[0])
        hi = np.tile([wn_max, ZETA_BOUNDS[1], np.inf, np.inf], self.m)
        return lo, hi

    def _parts(self, x):
        wn, zeta, _, floor = self.unpack(x)
        w = self.w[:, None]
        den = wn ** 2 - w ** 2 + 2j * zeta * wn * w
        h = 2 * zeta * wn ** 2 / den * (w / wn) ** self.power
        c = self.gains(x)
        total = h @ c
        return wn, zeta, c, floor, w, den, h, total

    def evaluate(self, x):
        *_, floor, _, _, _, total = self._parts(x)
        return np.abs(total) ** 2 + floor[self.band]

    def residuals(self, x):
        return np.log(self.evaluate(x)) - self.logp

    def jacobian(self, x):
        wn, zeta, c, floor, w, den, h, total = self._parts(x)
        model = np.abs(total) ** 2 + floor[self.band]
        shape = (w / wn) ** self.power
        dh_dwn = (4 * zeta * wn * den
                  - 2 * zeta * wn ** 2 * (2 * wn + 2j * zeta * w)) / den ** 2
        dh_dwn = dh_dwn * shape - self.power * h / wn
        dh_dz = (2 * wn ** 2 * den
                 - 2 * zeta * wn ** 2 * (2j * wn * w)) / den ** 2 * shape
        conj = 2 * total.conj()[:, None]
        jac = np.empty((self.w.size, 4 * self.m))
        jac[:, 0::4] = (conj * c * dh_dwn).real
        jac[:, 1::4] = (conj * c * dh_dz).real
        jac[:, 2::4] = (conj * h).real
        jac[:, 3::4] = (self.band[:, None] == np.arange(self.m)) * floor
        return jac / model[:, None]


# -- fitting and statistics -----------------------------------------------
def solve(model, x0, wn_max, max_nfev=200):
    """Bounded nonlinear least squares of `model` from `x0`."""
    lo, hi = model.bounds(wn_max)
    # Strictly inside the bounds (trf's requirement); inf bounds stay inf.
    with np.errstate(invalid="ignore"):
        inner_lo = np.where(np.isfinite(lo), lo + 1e-9 * np.abs(lo), lo)
        inner_hi = np.where(np.isfinite(hi), hi - 1e-9 * np.abs(hi), hi)
    x0 = np.clip(x0, inner_lo, inner_hi)
    # trf's trust-region step divides by zero on exactly flat directions
    # (harmless: the step is then taken along the others).
    # The tolerances on the gradient are absolute: solve on residuals of
    # unit size at the start, so that a record in nanometres stops where
    # the same record in metres does; the result is given back in the
    # data's units.
    scale = float(np.sqrt(np.mean(model.residuals(x0) ** 2)))
    if not np.isfinite(scale) or scale <= 0:
        scale = 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        res = scipy.optimize.least_squares(
            lambda x: model.residuals(x) / scale, x0,
            jac=lambda x: model.jacobian(x) / scale, bounds=(lo, hi),
            method="trf", x_scale="jac", xtol=1e-10, ftol=1e-10,
            gtol=1e-10, max_nfev=max_nfev)
    res.fun = res.fun * scale
    res.jac = res.jac * scale
    res.cost = res.cost * scale ** 2
    return res


def covariance(result, correlated=False):
    """``s**2 (J^T J)^-1`` at the solution, and the reciprocal condition.

    With `correlated`, ``s**2`` is inflated by ``1 + 2 sum_k rho_k`` over
    the positive lag-k autocorrelations of the residuals (up to the first
    non-positive one): neighbouring bins of a windowed spectrum estimate
    are correlated, which white-noise formulas ignore.
    """
    jac = result.jac
    n, k = jac.shape
    dof = max(n - k, 1)
    s2 = 2.0 * result.cost / dof
    if correlated:
        r = result.fun - result.fun.mean()
        denom = r @ r
        factor = 1.0
        for lag in range(1, min(20, n // 4)):
            rho = (r[:-lag] @ r[lag:]) / denom if denom > 0 else 0.0
            if rho <= 0:
                break
            factor += 2.0 * rho
        s2 *= factor
    # Column scaling makes the condition number meaningful.
    scale = np.linalg.norm(jac, axis=0)
    scale[scale == 0] = 1.0
    js = jac / scale
    _, sv, vt = np.linalg.svd(js, full_matrices=False)
    rcond = sv[-1] / sv[0] if sv[0] > 0 else 0.0
    inv = (vt.T / np.maximum(sv, sv[0] * 1e-15) ** 2) @ vt
    return s2 * inv / np.outer(scale, scale), rcond


def mdl(result, num_params, rss_floor=0.0):
    """Rissanen's MDL (= BIC/2) of a Gaussian least-squares fit.

    The residual sum of squares is floored at `rss_floor`: on noise-free
    data the rounding errors would otherwise pay for any extra mode.
    """
    n = result.fun.size
    rss = max(2.0 * result.cost, rss_floor, np.finfo(float).tiny)
    return 0.5 * n * np.log(rss / n) + 0.5 * num_params * np.log(n)


# -- general input: ARX start, simulated modal model ----------------------
def arx_poles(y, u, order):
    """Discrete poles of a least-squares ARX model of order `order`.

    ``y[k] + a_1 y[k-1] + ... + a_n y[k-n] = b_0 u[k] + ... + b_n u[k-n]``
    (equation error, biased by output noise: only a start for the fit).
    """
    past_y = np.lib.stride_tricks.sliding_window_view(y[:-1], order)[:, ::-1]
    past_u = np.lib.stride_tricks.sliding_window_view(u, order + 1)[:, ::-1]
    phi = np.hstack([-past_y, past_u])
    coef, *_ = np.linalg.lstsq(phi, y[order:], rcond=None)
    return np.roots(np.concatenate([[1.0], coef[:order]]))


def decimation(y, dt, margin=4.0, fraction=0.99):
    """Block length q for a start fit on averages of q samples.

    The band of the output is taken as the frequency below which
    `fraction` of the power of its (mean-removed) periodogram lies; the
    averaged record's Nyquist frequency is kept `margin` times above it,
    and at least 200 averages remain.
    """
    spec = np.abs(np.fft.rfft(y - y.mean())) ** 2
    cum = np.cumsum(spec)
    if cum[-1] <= 0:
        return 1
    w = np.fft.rfftfreq(y.size, dt) * 2 * np.pi
    band = w[np.searchsorted(cum, fraction * cum[-1])]
    q = int(np.pi / (margin * max(band, 1e-300) * dt))
    return max(1, min(q, y.size // 200))


def band_decimation(x, dt, margin=4.0, min_blocks=2000):
    """Block length q for fitting in block means: the averaged record's
    Nyquist frequency `margin` times above the highest frequency where
    the smoothed, windowed periodogram of `x` stands 10 times above its
    noise floor
    (the median of its upper half), with at least `min_blocks` means.
    1 if the signal fills the band."""
    # A Hann window: the record's ends (a step's edge) leak as w**-6, not
    # as w**-2 (which would hide the noise floor).
    spec = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size))) ** 2
    # Means of 8 bins: noise exceeds 10 times its mean there with a
    # probability of about 1e-22, a resonance's peak stays in one piece.
    smooth = np.convolve(spec, np.ones(8) / 8, mode="same")
    floor = np.median(smooth[smooth.size // 2:])
    above = np.flatnonzero(smooth > 10.0 * floor)
    if floor <= 0 or above.size == 0:
        return 1
    band = np.fft.rfftfreq(x.size, dt)[above[-1]] * 2 * np.pi
    q = int(np.pi / (margin * max(band, 1e-300) * dt))
    return max(1, min(q, x.size // min_blocks))


def block_average(x, q):
    """Means of consecutive blocks of q samples (the tail dropped)."""
    n = x.size // q * q
    return x[:n].reshape(-1, q).mean(axis=1)


def first_order_responses(u, dt, poles, hold="linear"):
    """Responses of ``1/(s - p)`` from rest at the first sample to `u`, one
    column per pole.

    ``hold='linear'``: the input is interpolated linearly between samples,
    as ``ct.forced_response`` does for a continuous system; the exact
    recursion is ``x[k+1] = E x[k] + g0 u[k] + g1 u[k+1]`` with ``E =
    exp(p dt)``, ``g1 = (E - 1 - p dt)/(p**2 dt)``, ``g0 = (E - 1)/p - g1``.
    ``hold='zoh'``: the input is held over each sample (a DAC),
    ``x[k+1] = E x[k] + (E - 1)/p u[k]``.
    """
    out = np.empty((u.size, poles.size), dtype=complex)
    for k, p in enumerate(poles):     # one C-level filter per mode
        e = np.exp(p * dt)
        if hold == "zoh":
            out[:, k] = scipy.signal.lfilter([0.0, (e - 1.0) / p],
                                             [1.0, -e], u)
            continue
        g1 = (e - 1.0 - p * dt) / (p ** 2 * dt)
        g0 = (e - 1.0) / p - g1
        # x[k] = E x[k-1] + g0 u[k-1] + g1 u[k], and x[0] = 0: the
        # initial filter state cancels the g1 u[0] term.
        out[:, k] = scipy.signal.lfilter([g1, g0], [1.0, -e], u,
                                         zi=[-g1 * u[0]])[0]
    return out


def input_linear_coefficients(u, y, dt, wn, zeta, hold):
    """Residues, feedthrough and offset by linear least squares for fixed
    modes, and the fit residual.  A constant input cannot tell the
    feedthrough from a sensor offset: the offset is then 0."""
    x = first_order_responses(u, dt, upper_pole(wn, zeta), hold)
    # 2 Re(r x) = 2 Re r Re x - 2 Im r Im x
    cols = [2 * x.real, -2 * x.imag, u[:, None]]
    if np.ptp(u) > 0:
        cols.append(np.ones((u.size, 1)))
    basis = np.hstack(cols)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    m = wn.size
    c0 = coef[2 * m + 1] if np.ptp(u) > 0 else 0.0
    return (coef[:m] + 1j * coef[m:2 * m], coef[2 * m], c0,
            y - basis @ coef)


def forward_selection(u, y, dt, wn, zeta, hold):
    """Order of the candidate modes by greedy forward selection.

    Each step adds the mode whose linear fit (residues, feedthrough and
    offset, with the modes already chosen) leaves the smallest residual:
    the energies of a fit with all the ARX poles at once are unreliable,
    their responses being nearly collinear.
    """
    x = first_order_responses(u, dt, upper_pole(wn, zeta), hold)
    extra = [u[:, None]] + ([np.ones((u.size, 1))] if np.ptp(u) > 0 else [])
    chosen, left = [], list(range(wn.size))
    while left:
        rss = []
        for k in left:
            cols = chosen + [k]
            basis = np.hstack([x[:, cols].real, x[:, cols].imag] + extra)
            coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
            rss.append(np.sum((y - basis @ coef) ** 2))
        chosen.append(left.pop(int(np.argmin(rss))))
    return np.array(chosen, dtype=int)


def first_order_derivatives(u, dt, poles, x, hold="linear"):
    """Derivatives with respect to each pole ``p`` of the responses `x` of
    :func:`first_order_responses` (exact for the sampled recursions).

    Differentiating ``x[k] = E x[k-1] + g0 u[k-1] + g1 u[k]`` gives the
    same recursion driven by ``E' x[k-1] + g0' u[k-1] + g1' u[k]``, with
    ``E' = dt E``, ``g1' = (E - 1)/p**2 - 2 g1/p`` and ``g0' = dt E/p -
    (E - 1)/p**2 - g1'`` (``hold='zoh'``: ``h = (E - 1)/p``, ``h' = dt
    E/p - (E - 1)/p**2``): one filter pass per pole.
    """
    out = np.empty((u.size, poles.size), dtype=complex)
    for k, p in enumerate(poles):
        e = np.exp(p * dt)
        de = dt * e
        dh = dt * e / p - (e - 1.0) / p ** 2
        drive = np.zeros(u.size, dtype=complex)
        if hold == "zoh":
            drive[1:] = de * x[:-1, k] + dh * u[:-1]
        else:
            g1 = (e - 1.0 - p * dt) / (p ** 2 * dt)
            dg1 = (e - 1.0) / p ** 2 - 2.0 * g1 / p
            drive[1:] = de * x[:-1, k] + (dh - dg1) * u[:-1] + dg1 * u[1:]
        out[:, k] = scipy.signal.lfilter([1.0], [1.0, -e], drive)
    return out


def _blocks(x, q):
    """Means of blocks of q samples along the first axis (tail dropped)."""
    n = x.shape[0] // q * q
    if q > 64:
        return x[:n].reshape(-1, q, *x.shape[1:]).mean(axis=1)
    # A sum of q strided slices: several times faster than a mean over
    # the middle axis of a long (n/q, q, m) array.
    out = x[0:n:q].copy()
    for j in range(1, q):
        out += x[j:n:q]
    return out / q


class InputModel:
    """Modal model driven by the measured input, from rest, plus a sensor
    offset: x = [wn, zeta, Re r, Im r]*m + [d, c0].

    The model is simulated at the record's rate and compared with it in
    means of blocks of `q` samples (the same linear operator on both, so
    the fit is unbiased and its residuals stay white): ``q`` times fewer
    residuals, the band of the modes kept.
    """

    def __init__(self, u, y, dt, m, hold, q=1):
        self.u, self.y, self.dt, self.m, self.hold = u, y, dt, m, hold
        self.q = q
        self.yq, self.uq = _blocks(y, q), _blocks(u, q)
        # A constant input: no separate offset (see input_linear_coefficients).
        self.extra = 2 if np.ptp(u) > 0 else 1

    def pack(self, wn, zeta, r, d, c0):
        return np.concatenate([np.column_stack(
            [wn, zeta, r.real, r.imag]).ravel(), [d, c0][:self.extra]])

    def unpack(self, x):
        q = x[:4 * self.m].reshape(self.m, 4)
        c0 = x[4 * self.m + 1] if self.extra == 2 else 0.0
        return q[:, 0], q[:, 1], q[:, 2] + 1j * q[:, 3], x[4 * self.m], c0

    def bounds(self, wn_max):
        lo = np.tile([1e-12, ZETA_BOUNDS[0], -np.inf, -np.inf], self.m)
        hi = np.tile([wn_max, ZETA_BOUNDS[1], np.inf, np.inf], self.m)
        return (np.append(lo, [-np.inf] * self.extra),
                np.append(hi, [np.inf] * self.extra))

    def _responses(self, x):
        # least_squares asks for the Jacobian at the point whose residuals
        # it just computed: keep the responses of the last (wn, zeta).
        wn, zeta = self.unpack(x)[:2]
        key = np.concatenate([wn, zeta]).tobytes()
        if getattr(self, "_cache", (None,))[0] != key:
            xs = first_order_responses(self.u, self.dt, upper_pole(wn, zeta),
                                       self.hold)
            # Block means are linear: those of the responses serve every
            # set of residues.
            self._cache = (key, xs, _blocks(xs, self.q))
        return self._cache[1]

    def start(self, wn, zeta):
        """Parameters for the modes `wn`, `zeta` with the residues,
        feedthrough and offset of least squares on the block means."""
        x0 = self.pack(wn, zeta, np.zeros(wn.size, dtype=complex), 0.0, 0.0)
        self._responses(x0)
        xq = self._cache[2]
        cols = [2 * xq.real, -2 * xq.imag, self.uq[:, None]]
        if self.extra == 2:
            cols.append(np.ones((self.uq.size, 1)))
        coef, *_ = np.linalg.lstsq(np.hstack(cols), self.yq, rcond=None)
        m = wn.size
        return self.pack(wn, zeta, coef[:m] + 1j * coef[m:2 * m],
                         coef[2 * m], coef[2 * m + 1] if self.extra == 2
                         else 0.0)

    def modes(self, x):
        """Each mode's contribution (columns, block means)."""
        r = self.unpack(x)[2]
        self._responses(x)
        return 2 * (self._cache[2] * r).real

    def residuals(self, x):
        *_, d, c0 = self.unpack(x)
        return self.modes(x).sum(axis=1) + d * self.uq + c0 - self.yq

    def jacobian(self, x):
        # Exact: the responses' derivatives in the pole (one filter pass
        # per mode), chained to (wn, zeta).
        wn, zeta, r, _, _ = self.unpack(x)
        p = upper_pole(wn, zeta)
        xs = self._responses(x)
        dxs = first_order_derivatives(self.u, self.dt, p, xs, self.hold)
        xs, dxs = self._cache[2], _blocks(dxs, self.q)
        m4 = 4 * self.m
        jac = np.empty((self.uq.size, m4 + self.extra))
        jac[:, 2:m4:4] = 2 * xs.real
        jac[:, 3:m4:4] = -2 * xs.imag
        jac[:, m4] = self.uq
        if self.extra == 2:
            jac[:, m4 + 1] = 1.0
        dp_dwn = p / wn
        dp_dzeta = wn * (-1.0 - 1j * zeta / _sqrt1m(zeta))
        jac[:, 0:m4:4] = 2 * (r * dxs * dp_dwn).real
        jac[:, 1:m4:4] = 2 * (r * dxs * dp_dzeta).real
        return jac
