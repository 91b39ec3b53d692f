"""Batched residual evaluation: closed-form engine against expm and the
analytic formula.

Times ``cs.residual_energy(plant, shaper, params)`` on N parameter samples
(building the N plants included: a fresh ``UncertainPlant`` every time,
so its model cache never helps) for

* the spring-mass-dashpot of Example A (2 states, the Eq. 41 filter),
* the floating oscillator of Example B (4 states, a rigid-body mode; the
  Eq. 50 bang-bang profile as steps),
* a chain of 10 masses with Rayleigh damping (20 states, a three-impulse
  filter),

against (a) a Python loop of ``scipy.linalg.expm`` per sample (the
augmented Van Loan matrix, one exponential per step; measured on at most
``--loop-samples`` samples and reported per sample, the plants prebuilt,
which favours the loop) and (b) for the 2-state plant the analytic
second-order step response in NumPy.  Repetitions are interleaved
(engine, loop, formula, engine, ...) and medians reported.  Also the
growth with the number of states (chains of 1 ... 32 masses at fixed N)
and the peak memory of 10^7 samples of the 2-state plant (in a separate
process).

Usage::

    python benchmarks/bench_residual.py [--repeat 5] [--max-n 1000000]
        [--chain-max-n 100000] [--loop-samples 300] [--no-memory]
        [--only-memory] [--profile]
"""

import argparse
import cProfile
import pstats
import statistics
import subprocess
import sys
import textwrap
import time

import bench_ratios as ratios
import numpy as np

import control_shapers as cs
from control_shapers import paper

EQ50 = [1.0027, 2.1089, 3.2151, 4.2178]


def chain_plant(num_masses=10, alpha=0.01, beta=0.02):
    """Chain of unit masses, springs k (uncertain, [0.7, 1.3]) with the
    first one to the wall, Rayleigh damping ``alpha M + beta K``, force on
    the first mass; vectorised over k."""
    n = num_masses
    K1 = np.diag(np.full(n, 2.0)) - np.diag(np.ones(n - 1), 1) \
        - np.diag(np.ones(n - 1), -1)
    K1[-1, -1] = 1.0
    D = np.zeros(n)
    D[0] = 1.0

    def build(k):
        K = np.asarray(k, float)[:, None, None] * K1
        return cs.MechanicalSystem(np.eye(n), alpha * np.eye(n) + beta * K,
                                   K, D, name=f"chain of {n}")
    return cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                             vectorized=True)


def cases():
    eq41 = cs.Shaper(*paper.PRINTED["eq41"], name="Eq. 41")
    bang = cs.Shaper([1.0, -2.0, 2.0, -2.0, 1.0], [0.0] + EQ50,
                     name="Eq. 50 steps")
    chain_filter = cs.Shaper([0.3, 0.45, 0.25], [0.0, 2.0, 4.1])
    return [("spring-mass-dashpot", 2, paper.spring_mass_dashpot, eq41),
            ("floating oscillator", 4, paper.floating_oscillator, bang),
            ("chain of 10 masses", 20, chain_plant, chain_filter)]


def engine_run(make, shaper, params):
    plant = make()
    start = time.perf_counter()
    F = cs.residual_energy(plant, shaper, params)
    return time.perf_counter() - start, F


def expm_loop(make, shaper, params):
    """F by one scipy.linalg.expm per step and sample, in a Python loop
    (``bench_ratios.expm_loop``; the plants are built before the clock
    starts, which favours the loop)."""
    plant = make()
    tuple(plant.residual_models(params))       # build and form A, B, Q
    start = time.perf_counter()
    F = ratios.expm_loop(plant, shaper, params)
    return time.perf_counter() - start, F


def analytic_smd(k, shaper):
    """Eq. 38 with the textbook underdamped step response
    (``bench_ratios.smd_floor``), timed."""
    start = time.perf_counter()
    F = ratios.smd_floor(k, shaper)
    return time.perf_counter() - start, F


def rel_diff(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def table_rates(args):
    print("Residual energy F over N samples: samples per second (median of "
          f"{args.repeat} interleaved runs, build included for the engine)")
    head = (f"{'plant':<22}{'states':>7}{'N':>10}{'engine/s':>12}"
            f"{'expm loop/s':>13}{'x loop':>9}{'formula/s':>12}"
            f"{'formula/eng':>12}{'max rel diff':>14}")
    print(head)
    print("-" * len(head))
    results = {}
    for name, n, make, shaper in cases():
        max_n = args.chain_max_n if n > 4 else args.max_n
        sizes = [N for N in (10 ** 3, 10 ** 4, 10 ** 5, 10 ** 6, 10 ** 7)
                 if N <= max_n]
        for N in sizes:
            params = np.linspace(0.7, 1.3, N)[:, np.newaxis]
            loop_params = params[np.linspace(0, N - 1, min(
                N, args.loop_samples)).astype(int)]
            te, tl, ta = [], [], []
            for _ in range(args.repeat):
                t, F = engine_run(make, shaper, params)
                te.append(t)
                if N == sizes[0] or len(tl) < 2:
                    t, Fl = expm_loop(make, shaper, loop_params)
                    tl.append(t / loop_params.shape[0])
                if n == 2:
                    t, Fa = analytic_smd(params[:, 0], shaper)
                    ta.append(t)
            # Accuracy against the loop on its samples (and the formula).
            _, Fsub = engine_run(make, shaper, loop_params)
            diff = rel_diff(Fsub, Fl)
            eng_rate = N / statistics.median(te)
            loop_rate = 1 / statistics.median(tl)
            line = (f"{name:<22}{n:>7}{N:>10.0e}{eng_rate:>12.3g}"
                    f"{loop_rate:>13.3g}{eng_rate / loop_rate:>9.0f}")
            if n == 2:
                form_rate = N / statistics.median(ta)
                diff = max(diff, rel_diff(F, Fa))
                line += f"{form_rate:>12.3g}{form_rate / eng_rate:>12.2f}"
            else:
                line += f"{'-':>12}{'-':>12}"
            print(line + f"{diff:>14.1e}")
            results[(name, N)] = eng_rate
    print()
    print("Targets: 2 states >= 1e6/s and within 3x of the formula; "
          "4 states >= 1e5/s.")
    return results


def table_states(args):
    N = args.states_n
    print(f"Growth with the number of states: chains, N = {N:.0e}, "
          "3-impulse filter, median per-sample time")
    shaper = cs.Shaper([0.3, 0.45, 0.25], [0.0, 2.0, 4.1])
    params = np.linspace(0.7, 1.3, N)[:, np.newaxis]
    masses = [1, 2, 4, 8, 16, 32]
    times = {m: [] for m in masses}
    for _ in range(args.repeat):
        for m in masses:
            t, _ = engine_run(lambda m=m: chain_plant(m), shaper, params)
            times[m].append(t / N)
    print(f"{'states':>7}{'us/sample':>11}{'ratio to previous':>19}"
          f"{'local exponent':>16}")
    prev = None
    for m in masses:
        t = statistics.median(times[m])
        if prev is None:
            print(f"{2 * m:>7}{t * 1e6:>11.2f}")
        else:
            print(f"{2 * m:>7}{t * 1e6:>11.2f}{t / prev:>19.2f}"
                  f"{np.log2(t / prev):>16.2f}")
        prev = t
    print("(exponent = log2 of the ratio per doubling of states; cubic "
          "would be 3)")


MEMORY_CHILD = textwrap.dedent("""
    import resource, sys, time
    import numpy as np

    def peak_mb():
        # VmHWM is this process's own high-water mark; ru_maxrss after
        # exec may report the parent's peak.
        try:
            with open("/proc/self/status") as f:
                for line in f:
                    if line.startswith("VmHWM:"):
                        return int(line.split()[1]) / 1024
        except OSError:
            pass
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024

    import control_shapers as cs
    from control_shapers import paper
    N = int(sys.argv[1])
    plant = paper.spring_mass_dashpot()
    shaper = cs.Shaper(*paper.PRINTED["eq41"])
    k = np.linspace(0.7, 1.3, N)
    cs.residual_energy(plant, shaper, k[:1000])
    base = peak_mb()
    start = time.perf_counter()
    F = cs.residual_energy(plant, shaper, k)
    t = time.perf_counter() - start
    peak = peak_mb()
    print(base, peak, t, F.shape[0])
""")


def memory(args):
    N = args.memory_n
    out = subprocess.run([sys.executable, "-c", MEMORY_CHILD, str(N)],
                         capture_output=True, text=True, check=True)
    base, peak, t, count = out.stdout.split()
    base, peak = float(base), float(peak)
    print(f"Memory: {int(count):.0e} samples of the spring-mass-dashpot in "
          f"one residual_energy call: {float(t):.2f} s "
          f"({int(count) / float(t):.3g}/s), peak RSS {peak:.0f} MB "
          f"(before the call {base:.0f} MB: inputs k and output F are "
          f"{2 * 8 * int(count) / 2 ** 20:.0f} MB); target < 1024 MB")


def profile():
    print("Profile: residual_energy on 1e5 samples of each plant "
          "(cProfile, by internal time)")
    for name, n, make, shaper in cases():
        params = np.linspace(0.7, 1.3, 10 ** 5 if n <= 4 else 10 ** 4)
        plant = make()
        prof = cProfile.Profile()
        prof.enable()
        cs.residual_energy(plant, shaper, params)
        prof.disable()
        print(f"--- {name} ({n} states, N = {params.size:.0e})")
        pstats.Stats(prof).sort_stats("tottime").print_stats(8)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--max-n", type=int, default=10 ** 6)
    parser.add_argument("--chain-max-n", type=int, default=10 ** 5)
    parser.add_argument("--loop-samples", type=int, default=300)
    parser.add_argument("--states-n", type=int, default=10 ** 4)
    parser.add_argument("--memory-n", type=int, default=10 ** 7)
    parser.add_argument("--no-memory", action="store_true")
    parser.add_argument("--only-memory", action="store_true")
    parser.add_argument("--profile", action="store_true",
                        help="print a cProfile summary instead of tables")
    args = parser.parse_args(argv)
    if args.profile:
        profile()
        return
    if args.only_memory:
        memory(args)
        return
    table_rates(args)
    print()
    table_states(args)
    if not args.no_memory:
        print()
        memory(args)


if __name__ == "__main__":
    main()
