"""Estimation time of ``estimate_modes`` for a 10^4-sample record.

A two-mode plant (wn = 2 and 7 rad/s, zeta = 0.02 and 0.05), 1 % sensor
noise, records of ``--samples`` samples (default 10^4):

* a step test (ERA start, closed-form modal model; dt = 5 ms, 50 s),
* a general input, random steps held 0.2 s (ARX start, modal model
  simulated with the input),
* a measured frequency response with 1 % complex noise at ``--samples``
  frequencies (vector fitting start),
* a Welch power spectrum of a random-excitation record of ``--samples``
  samples (half-power start; the spectrum has 2049 bins).

Each estimate is repeated ``--repeat`` times, interleaved across the cases
(case A, B, C, D, A, ...), and the median, the interquartile range and the
extremes are printed with the estimation error of the lowest mode.  One
BLAS thread by default (as the test suite): on a shared machine more only
adds contention; set OPENBLAS_NUM_THREADS to override.

Usage::

    python benchmarks/bench_identify.py [--samples 10000] [--repeat 7]
"""

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import statistics
import time

import control as ct
import numpy as np
import scipy.signal

from control_shapers.identify import estimate_modes

WN = np.array([2.0, 7.0])
ZETA = np.array([0.02, 0.05])


def plant():
    return ct.ss(ct.tf([4.0], [1.0, 0.08, 4.0])
                 + ct.tf([24.5], [1.0, 0.7, 49.0]))


def cases(n, rng):
    sys = plant()
    dt = 0.005
    t = np.arange(n) * dt
    y = ct.step_response(sys, t).outputs
    step = (t, y + 0.01 * np.std(y) * rng.standard_normal(n), np.ones(n))

    levels = rng.standard_normal(n // 40 + 1)
    u = np.repeat(levels, 40)[:n]
    y = ct.forced_response(sys, t, u).outputs
    general = (t, y + 0.01 * np.std(y) * rng.standard_normal(n), u)

    omega = np.linspace(0.5, 12.0, n)
    h = ct.frequency_response(sys, omega).complex
    e = (rng.standard_normal(n) + 1j * rng.standard_normal(n)) / np.sqrt(2)
    frd = ct.frd(h * (1 + 0.01 * e), omega, name="measured")

    disc = ct.sample_system(sys, 0.1, "zoh")
    accel = ct.forced_response(disc, np.arange(n) * 0.1,
                               rng.standard_normal(n)).outputs
    f, psd = scipy.signal.welch(accel, fs=10.0, nperseg=4096)

    return {
        f"step test, {n} samples (ERA)": lambda: estimate_modes(step),
        f"general input, {n} samples (ARX)": lambda: estimate_modes(general),
        f"frequency response, {n} points (VF)": lambda: estimate_modes(frd),
        f"PSD of {n} samples, {psd.size} bins": lambda: estimate_modes(
            (f, psd), kind="psd", frequency_unit="Hz"),
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args(argv)
    runs = cases(args.samples, np.random.default_rng(0))
    times = {name: [] for name in runs}
    results = {}
    for name, fn in runs.items():        # warm-up (imports, caches)
        results[name] = fn()
    for _ in range(args.repeat):
        for name, fn in runs.items():
            start = time.perf_counter()
            fn()
            times[name].append(time.perf_counter() - start)
    print(f"estimate_modes, {args.repeat} interleaved runs per case "
          f"(OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']})")
    print(f"{'case':<42}{'median':>9}{'IQR':>9}{'min':>9}{'max':>9}"
          f"{'modes':>7}{'wn1 err':>10}")
    print(f"{'':<42}{'[ms]':>9}{'[ms]':>9}{'[ms]':>9}{'[ms]':>9}")
    for name, ts in times.items():
        ms = 1e3 * np.array(ts)
        q1, q3 = np.percentile(ms, [25, 75])
        modes = results[name]
        err = abs(modes[0].wn / WN[0] - 1)
        print(f"{name:<42}{statistics.median(ms):>9.1f}{q3 - q1:>9.1f}"
              f"{ms.min():>9.1f}{ms.max():>9.1f}{len(modes):>7d}"
              f"{err:>10.1e}")


if __name__ == "__main__":
    main()
