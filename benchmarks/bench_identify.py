"""Estimation time of ``estimate_modes`` next to two baselines.

Records with known truth, each estimated by ``estimate_modes`` and, on the
same record, by two baselines a user might write instead:

* ``welch+peaks``: ``scipy.signal.welch`` of the record (of its
  increments for a step), ``scipy.signal.find_peaks`` and the half-power
  damping; no intervals;
* ``curve_fit``: ``scipy.optimize.curve_fit`` of the modal model (the
  damped-sinusoid sum of a step record; the squared magnitude of the modal
  sum on the H1 frequency response of a chirp record), started from the
  peak picking (on every k-th sample of a record over 20,000 samples).

The records:

* ``step 19200``: a step test of a two-mode plant (wn = 2 and 7 rad/s,
  zeta = 0.02 and 0.05), 1 % sensor noise, dt = 5 ms;
* ``chirp 19200``: an accelerometer on a printer axis (41.3 Hz zeta 0.071,
  63.8 Hz zeta 0.105) driven by a commanded 10-120 Hz chirp, 3200 Hz,
  2 % noise;
* ``step 1e6``: the step test with 10^6 samples (dt = 0.1 ms);
* ``chirp 1e6``: the chirp record with 10^6 samples (a 312 s sweep).

A general-input record over 16,000 samples starts from its cross-spectral
frequency response; the row ``estimate_modes/ARX`` times the ARX start on
the same record (the route of shorter records), for the ratio.

Each call is repeated ``--repeat`` times, interleaved, and the median and
the spread (min-max) are printed.  The threads table times
``estimate_modes`` with the process's default BLAS threads and inside
``threadpoolctl.threadpool_limits(1)``, interleaved in the same run, and
prints the ratio (median, min-max over the repeats).  Do not set
OPENBLAS_NUM_THREADS for it: the default is what it measures.

Usage::

    python benchmarks/bench_identify.py [--repeat 5] [--no-big]
"""

import argparse
import statistics
import time

import control as ct
import numpy as np
import scipy.optimize
import scipy.signal
import threadpoolctl

from control_shapers.identify import _estimators, estimate_modes

STEP_WN, STEP_ZETA = np.array([2.0, 7.0]), np.array([0.02, 0.05])
AXIS_WN = 2 * np.pi * np.array([41.3, 63.8])
AXIS_ZETA = np.array([0.071, 0.105])


def step_record(n, dt, seed=0):
    sys = ct.ss(ct.tf([4.0], [1.0, 0.08, 4.0]) + ct.tf([24.5], [1.0, 0.7, 49.0]))
    t = np.arange(n) * dt
    y = ct.step_response(sys, t).outputs
    y = y + 0.01 * np.std(y) * np.random.default_rng(seed).standard_normal(n)
    return t, y, np.ones(n)


def axis_plant():
    s = ct.tf("s")
    g = sum(ct.tf([w ** 2], [1.0, 2 * z * w, w ** 2])
            for w, z in zip(AXIS_WN, AXIS_ZETA))
    return ct.ss(s * s * g)                  # acceleration per commanded m


def chirp_record(n=19200, fs=3200.0, seed=0):
    t = np.arange(n) / fs
    u = 1e-3 * scipy.signal.chirp(t, 10.0, t[-1], 120.0)
    y = ct.forced_response(axis_plant(), t, u).outputs
    y = y + 0.02 * np.std(y) * np.random.default_rng(seed).standard_normal(n)
    return t, y, u


def half_power(f, p, k):
    half = p[k] / 2
    lo = np.flatnonzero(p[:k] <= half)
    hi = np.flatnonzero(p[k:] <= half)
    if lo.size == 0 or hi.size == 0:
        return np.nan
    return (f[k + hi[0]] - f[lo[-1]]) / (2 * f[k])


def welch_peaks(x, fs, num, nperseg=4096):
    f, p = scipy.signal.welch(x, fs=fs, nperseg=min(nperseg, x.size))
    # Prominence on the log-spectrum: a resonance stands out by a factor,
    # a noise ripple by a few per cent.
    peaks, props = scipy.signal.find_peaks(np.log(p), prominence=0)
    top = peaks[np.argsort(props["prominences"])[::-1][:num]]
    top = np.sort(top)
    return 2 * np.pi * f[top], np.array([half_power(f, p, k) for k in top])


def step_baselines(t, y):
    fs = 1 / (t[1] - t[0])
    wn0, z0 = welch_peaks(y - y[-1], fs, 2, nperseg=4096)
    z0 = np.where(np.isfinite(z0), z0, 0.05)

    def model(tt, *x):
        out = np.full(tt.size, x[-1])
        for k in range(2):
            w, z, a, b = x[4 * k:4 * k + 4]
            wd = w * np.sqrt(1 - z ** 2)
            out += np.exp(-z * w * tt) * (a * np.cos(wd * tt) + b * np.sin(wd * tt))
        return out

    # On a long record the curve fit takes every k-th sample (20,000 in
    # all): on all 10^6 it runs for minutes.
    k = max(1, t.size // 20000)

    def fit():
        x0 = np.concatenate([np.ravel([[w, z, -0.5, 0.0] for w, z in zip(wn0, z0)]),
                             [y[-1]]])
        x, _ = scipy.optimize.curve_fit(model, t[::k], y[::k], p0=x0,
                                        maxfev=4000)
        return x[0::4][:2], x[1::4][:2]
    return (lambda: welch_peaks(y - y[-1], fs, 2, nperseg=4096)), fit


def chirp_baselines(t, y, u):
    fs = 1 / (t[1] - t[0])

    def h1():
        f, puu = scipy.signal.welch(u, fs=fs, nperseg=2048)
        _, puy = scipy.signal.csd(u, y, fs=fs, nperseg=2048)
        band = (f > 12) & (f < 115)
        return 2 * np.pi * f[band], np.abs(puy[band] / puu[band])

    def model(w, *x):
        s = 1j * w
        h = sum(x[k + 4] * s ** 2 * x[2 * k] ** 2
                / (s ** 2 + 2 * x[2 * k + 1] * x[2 * k] * s + x[2 * k] ** 2)
                for k in range(2))
        return np.abs(h)

    def fit():
        w, mag = h1()
        wn0, z0 = welch_peaks(y, fs, 2)
        z0 = np.where(np.isfinite(z0), z0, 0.08)
        x0 = [wn0[0], z0[0], wn0[1], z0[1], 1.0, 1.0]
        x, _ = scipy.optimize.curve_fit(model, w, mag, p0=x0, maxfev=4000)
        return x[[0, 2]], x[[1, 3]]
    return (lambda: welch_peaks(y, fs, 2)), fit


def timed(fn, repeat):
    out, times = fn(), []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return out, times


def spread(ts):
    ms = 1e3 * np.array(ts)
    return f"{statistics.median(ms):9.1f} [{ms.min():.1f}-{ms.max():.1f}]"


def error(wn, truth):
    wn = np.sort(np.asarray(wn, dtype=float))
    if wn.size != truth.size:
        return f"{wn.size} modes"
    return f"{np.max(np.abs(wn / truth - 1)):.1e}"


def arx_start(t, y, u):
    """estimate_modes with the ARX start of shorter records."""
    limit = _estimators._SPECTRAL_ABOVE
    _estimators._SPECTRAL_ABOVE = y.size + 1
    try:
        return estimate_modes((t, y, u)).wn
    finally:
        _estimators._SPECTRAL_ABOVE = limit


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--no-big", action="store_true",
                        help="skip the 10^6-sample record")
    args = parser.parse_args(argv)
    records = {"step 19200": (step_record(19200, 0.005), STEP_WN, "step"),
               "chirp 19200": (chirp_record(), AXIS_WN, "chirp")}
    if not args.no_big:
        records["step 1e6"] = (step_record(10 ** 6, 1e-4), STEP_WN, "step")
        records["chirp 1e6"] = (chirp_record(10 ** 6), AXIS_WN, "chirp")
    print("times in ms: median [min-max] over", args.repeat, "runs")
    print(f"{'record':<14}{'method':<20}{'time [ms]':>26}{'max wn error':>14}")
    for name, ((t, y, u), truth, kind) in records.items():
        peaks, cfit = (step_baselines(t, y) if kind == "step"
                       else chirp_baselines(t, y, u))
        calls = {"estimate_modes": lambda t=t, y=y, u=u: estimate_modes(
                     (t, y, u)).wn,
                 "welch+peaks": lambda peaks=peaks: peaks()[0],
                 "curve_fit": lambda cfit=cfit: cfit()[0]}
        if name == "chirp 19200":
            calls["estimate_modes/ARX"] = lambda t=t, y=y, u=u: arx_start(
                t, y, u)
        for label, fn in calls.items():
            try:
                wn, ts = timed(fn, args.repeat)
                print(f"{name:<14}{label:<20}{spread(ts):>26}"
                      f"{error(wn, truth):>14}")
            except (RuntimeError, ValueError) as err:
                print(f"{name:<14}{label:<20}{'failed':>26}  {err}"[:100])

    print()
    print("BLAS threads: estimate_modes with the default setting "
          f"({threadpoolctl.threadpool_info()[0]['num_threads']} threads) "
          "and with threadpool_limits(1), interleaved")
    print(f"{'record':<14}{'default [ms]':>26}{'1 thread [ms]':>26}"
          f"{'ratio':>22}")
    for name in ("step 19200", "chirp 19200"):
        (t, y, u), _, _ = records[name]
        default, one = [], []
        estimate_modes((t, y, u))
        for _ in range(args.repeat):
            start = time.perf_counter()
            estimate_modes((t, y, u))
            default.append(time.perf_counter() - start)
            with threadpoolctl.threadpool_limits(limits=1, user_api="blas"):
                start = time.perf_counter()
                estimate_modes((t, y, u))
                one.append(time.perf_counter() - start)
        ratios = np.array(default) / np.array(one)
        print(f"{name:<14}{spread(default):>26}{spread(one):>26}"
              f"{np.median(ratios):>10.2f} [{ratios.min():.2f}-"
              f"{ratios.max():.2f}]")


if __name__ == "__main__":
    main()
