"""Every performance ratio of the package, measured side by side.

Each ratio compares two runs that are interleaved (A, B, A, B, ...) in one
process, ``--repeat`` times; the table gives the median ratio and its
spread (the lowest and highest ratio of the paired runs), so that a
loaded machine shows as a wide spread rather than a wrong figure.  Every
floor is written out below as plain NumPy/SciPy code.

Ratios (goal in brackets):

1. ``states``: per-sample cost of ``cs.residual_energy`` on the 4-state
   floating oscillator (Example B, Eq. 50 bang-bang steps) over the
   2-state spring-mass-dashpot (Example A, Eq. 41 filter), N = 1e5 samples,
   vectorized builders, building included [<= 3].
2. ``floor4``: the 4-state engine over its analytic floor, the modal
   closed form of the floating oscillator in NumPy (rigid-body mode plus
   one oscillator, :func:`floating_oscillator_floor`) [<= 3]; and
   ``floor2``, the 2-state engine over the textbook step response
   (:func:`smd_floor`).
3. ``expm64``: a per-sample ``scipy.linalg.expm`` loop (one augmented Van
   Loan exponential per step, plants prebuilt, which favours the loop)
   over the engine on a 32-mass chain (64 states) [>= 5].
4. ``vibration``: ``Shaper.residual_vibration`` at 1e5 frequencies over
   the plain NumPy formula of its docstring (:func:`vibration_floor`)
   [<= 1.25].
5. ``one-sample``: one evaluation of the squared residual energy with its
   gradient on one sample (a design loop's inner call), microseconds
   [< 100 us].
6. ``bang-bang grid``: ``cs.bangbang_design(floating_oscillator, 5)``
   time at design grids 21, 41 and 101 over the time at 41 [flat: ~1].
7. ``plain/vectorized``: the plain builder ``lambda k:
   cs.MechanicalSystem(1.0, 0.2, k, k)`` over the same builder with
   ``vectorized=True``, for ``residual_energy`` at N = 1e5 and for the
   Eq. 41 ``minimax_design`` (fresh plants every run; builder calls
   reported) [<= 3].
8. ``sweep``: ``design_sweep`` of crane minimax designs on an executor
   with 2 workers (Dask if ``distributed`` is installed, else processes)
   over the serial sweep [<= 1, or a warning]: each parallel run is
   paired with the serial run after it and keeps its own warnings; the
   script prints how many runs warned, how many took over 1.1x their
   serial run and how many of those warned.

Times are CPU times of the benchmark process by default (``--clock
wall`` for wall time): on a shared machine the wall time of a run depends
on the other jobs.  The sweep is timed by the wall clock (its work runs in
other processes).

Usage::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_ratios.py [--repeat 7]
        [--quick] [--no-sweep] [--clock {cpu,wall}]
"""

import argparse
import concurrent.futures
import os
import platform
import statistics
import sys
import time
import warnings

import numpy as np
import scipy.linalg

import control_shapers as cs
from control_shapers import paper

EQ50 = [1.0027, 2.1089, 3.2151, 4.2178]


# -- the floors ------------------------------------------------------------------
def smd_floor(k, shaper, m=1.0, c=0.2):
    """F of Example A by the underdamped step response (Eq. 38)."""
    amps, times = shaper.amplitudes, shaper.times
    tau = (times[-1] - times)[np.newaxis, :]
    wn = np.sqrt(k / m)[:, np.newaxis]
    sigma = c / (2 * m)
    wd = np.sqrt(wn * wn - sigma * sigma)
    decay = np.exp(-sigma * tau)
    cos, sin = np.cos(wd * tau), np.sin(wd * tau)
    y = (1 - decay * (cos + (sigma / wd) * sin)) @ amps
    v = ((wn * wn / wd) * decay * sin) @ amps
    return np.sqrt(0.5 * m * v * v + 0.5 * k * (y - amps.sum()) ** 2)


def floating_oscillator_floor(k, shaper, target=1.0):
    """F of Example B in modal closed form (unit masses, force on mass 1).

    Rigid mode q0 = (y1 + y2)/2 with q0'' = u/2; flexible mode
    r = y1 - y2 with r'' + 2k r = u.  Step responses: q0 = tau^2/4,
    r = (1 - cos(w tau)) / w^2, w = sqrt(2k); then y1 = q0 + r/2,
    y2 = q0 - r/2 and Eq. 16 with the unit virtual spring on mass 1.
    """
    amps, times = shaper.amplitudes, shaper.times
    tau = times[-1] - times
    w = np.sqrt(2 * k)[:, np.newaxis]
    wt = w * tau
    q = 0.25 * tau * tau @ amps
    dq = 0.5 * tau @ amps
    r = ((1 - np.cos(wt)) / (w * w)) @ amps
    dr = (np.sin(wt) / w) @ amps
    y1, y2 = q + r / 2 - target, q - r / 2 - target
    v1, v2 = dq + dr / 2, dq - dr / 2
    return np.sqrt(0.5 * (v1 * v1 + v2 * v2) + 0.5 * k * (y1 - y2) ** 2
                   + 0.5 * y1 * y1)


def expm_loop(plant, shaper, params):
    """F by one scipy.linalg.expm per step and sample (prebuilt plants)."""
    A, B, Q, xf, scaled = plant.residual_models(params)
    amps, tau = shaper.amplitudes, shaper.times[-1] - shaper.times
    level = amps.sum() if scaled else 1.0
    n = A.shape[-1]
    F = np.empty(params.shape[0])
    for s in range(params.shape[0]):
        P = np.zeros((n + 1, n + 1))
        P[:n, :n], P[:n, n] = A[s], B[s]
        x = np.zeros(n)
        for a, t in zip(amps, tau):
            x += a * scipy.linalg.expm(P * t)[:n, n]
        e = x - level * xf[s]
        F[s] = np.sqrt(max(0.5 * e @ Q[s] @ e, 0.0))
    return F


def vibration_floor(shaper, wn, zeta):
    """The docstring formula of ``Shaper.residual_vibration`` in NumPy."""
    A, T = shaper.amplitudes, shaper.times
    W = wn[:, np.newaxis]
    wd = W * np.sqrt(1 - zeta ** 2)
    e = A * np.exp(zeta * W * T)
    return np.exp(-zeta * wn * T[-1]) * np.hypot(
        (e * np.cos(wd * T)).sum(1), (e * np.sin(wd * T)).sum(1))


# -- the plants -------------------------------------------------------------------
def chain_plant(num_masses):
    """Chain of unit masses, springs k in [0.7, 1.3] (first to the wall),
    Rayleigh damping 0.01 M + 0.02 K, force on the first mass."""
    n = num_masses
    K1 = np.diag(np.full(n, 2.0)) - np.diag(np.ones(n - 1), 1) \
        - np.diag(np.ones(n - 1), -1)
    K1[-1, -1] = 1.0
    D = np.zeros(n)
    D[0] = 1.0

    def build(k):
        K = np.asarray(k, float)[:, None, None] * K1
        return cs.MechanicalSystem(np.eye(n), 0.01 * np.eye(n) + 0.02 * K,
                                   K, D)
    return cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                             vectorized=True)


def smd_plant(vectorized):
    return cs.UncertainPlant(lambda k: cs.MechanicalSystem(1.0, 0.2, k, k),
                             {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                             vectorized=vectorized)


def crane_design(length):
    """Minimax filter of a crane at one cable length (module level)."""
    def build(L):
        w2 = 9.81 / np.asarray(L, dtype=float)
        return cs.MechanicalSystem(1.0, 0.0, w2, w2)
    plant = cs.UncertainPlant(build, {"L": (0.9 * length, 1.1 * length)},
                              nominal={"L": length}, vectorized=True)
    return cs.minimax_design(plant, grid=11).shaper


# -- measuring --------------------------------------------------------------------
# The clock of the single-process ratios: CPU time of this process by
# default (the machine is shared: wall time there depends on the other
# jobs), wall time with --clock wall.  The sweep always uses wall time.
CLOCK = {"cpu": time.process_time, "wall": time.perf_counter}
clock = CLOCK["cpu"]


def timed(fn, quiet=True, wall=False):
    tick = time.perf_counter if wall else clock
    with warnings.catch_warnings():
        if quiet:
            warnings.simplefilter("ignore")
        start = tick()
        out = fn()
        return tick() - start, out


def paired(a, b, repeat, quiet=True, wall=False):
    """Interleaved runs of `a` and `b`: the median time of each and the
    median, lowest and highest of the paired ratios ``a / b``."""
    ta, tb = [], []
    for _ in range(repeat):
        ta.append(timed(a, quiet, wall)[0])
        tb.append(timed(b, quiet, wall)[0])
    ratios = [x / y for x, y in zip(ta, tb)]
    return (statistics.median(ta), statistics.median(tb),
            statistics.median(ratios), min(ratios), max(ratios))


def row(name, what, tA, tB, r, lo, hi, goal):
    print(f"{name:<18}{what:<44}{tA * 1e3:>10.3f}{tB * 1e3:>10.3f}"
          f"{r:>9.2f}  [{lo:.2f}, {hi:.2f}]  {goal}")


def machine():
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return (f"machine: {model}, {os.cpu_count()} cores, load average "
            f"{load:.1f}; OPENBLAS_NUM_THREADS="
            f"{os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, "
            f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', 'unset')}"
            f"; numpy {np.__version__}, python {platform.python_version()}")


def energy_call(engine):
    method = getattr(engine, "energy_squared", None) or engine.energy
    return method


def states(k, eq41, bang, repeat):
    """Ratios 1-2: states and floors (fresh plants: building included)."""
    F4 = cs.residual_energy(paper.floating_oscillator(), bang, k)
    assert np.allclose(F4, floating_oscillator_floor(k, bang), rtol=1e-9,
                       atol=1e-12)
    F2 = cs.residual_energy(paper.spring_mass_dashpot(), eq41, k)
    assert np.allclose(F2, smd_floor(k, eq41), rtol=1e-9, atol=1e-12)

    def four():
        return cs.residual_energy(paper.floating_oscillator(), bang, k)

    def two():
        return cs.residual_energy(paper.spring_mass_dashpot(), eq41, k)
    row("states", f"4-state / 2-state engine, N = {k.size:.0e}",
        *paired(four, two, repeat), "<= 3")
    row("floor4", "4-state engine / modal NumPy closed form",
        *paired(four, lambda: floating_oscillator_floor(k, bang), repeat),
        "<= 3")
    row("floor2", "2-state engine / textbook step response",
        *paired(two, lambda: smd_floor(k, eq41), repeat), "<= 3")


def expm64(quick, repeat):
    """Ratio 3: 64 states against the expm loop, per sample."""
    chain = chain_plant(32)
    filt = cs.Shaper([0.3, 0.45, 0.25], [0.0, 2.0, 4.1])
    kc = np.linspace(0.7, 1.3, 64 if quick else 256)[:, np.newaxis]
    kl = kc[::8]
    assert np.allclose(cs.residual_energy(chain, filt, kl),
                       expm_loop(chain, filt, kl), rtol=1e-8)
    tl, te, r, lo, hi = paired(
        lambda: expm_loop(chain, filt, kl),
        lambda: cs.residual_energy(chain_plant(32), filt, kc), repeat)
    scale = kc.shape[0] / kl.shape[0]
    row("expm64", "expm loop / engine per sample, 64 states",
        tl / kl.shape[0], te / kc.shape[0], r * scale, lo * scale,
        hi * scale, ">= 5")


def vibration(N, repeat):
    """Ratio 4: residual vibration at N frequencies."""
    wn = np.linspace(0.1, 20.0, N) * 2 * np.pi
    for shaper, zeta in ((cs.ZVD(2 * np.pi * 5, 0.05), 0.05),
                         (cs.EI(2 * np.pi * 5, 0.0), 0.0)):
        assert np.allclose(shaper.residual_vibration(wn, zeta),
                           vibration_floor(shaper, wn, zeta), atol=1e-12)
        row("vibration", f"{shaper.name} residual_vibration / formula, "
            f"zeta={zeta}",
            *paired(lambda s=shaper, z=zeta: s.residual_vibration(wn, z),
                    lambda s=shaper, z=zeta: vibration_floor(s, wn, z),
                    repeat), "<= 1.25")


def one_sample(eq41, bang):
    """Ratio 5: one-sample evaluations (median of 200 calls, us)."""
    for name, make, steps in (("2-state", paper.spring_mass_dashpot, eq41),
                              ("4-state", paper.floating_oscillator, bang)):
        engine = cs.ResidualEngine(make(), [[1.0]])
        method = energy_call(engine)
        calls = []
        for _ in range(200):
            calls.append(timed(lambda m=method, s=steps: m(
                s.amplitudes, s.times, gradient=True))[0])
        us = statistics.median(calls) * 1e6
        q1, q3 = np.percentile(calls, [25, 75]) * 1e6
        print(f"{'one-sample':<18}{name + ' F^2 and gradient, 1 sample':<44}"
              f"{us / 1e3:>10.3f}{'':>10}{'':>9}  [{q1:.0f}, {q3:.0f}] us"
              "  < 100 us")


def bangbang_grid(repeat):
    """Ratio 6: bang-bang design time against the grid."""
    grids = (21, 41, 101)
    times = {g: [] for g in grids}
    for _ in range(max(3, repeat // 2)):
        for g in grids:
            times[g].append(timed(lambda g=g: cs.bangbang_design(
                paper.floating_oscillator(), 5, grid=g))[0])
    base = statistics.median(times[41])
    for g in (21, 101):
        ratios = [a / b for a, b in zip(times[g], times[41])]
        row("bang-bang grid", f"5-switch design, grid {g} / grid 41",
            statistics.median(times[g]), base, statistics.median(ratios),
            min(ratios), max(ratios), "~1 (flat)")


def plain_builders(k, eq41, repeat):
    """Ratio 7: plain against vectorized builders."""
    def energy_plain():
        return cs.residual_energy(smd_plant(False), eq41, k)

    def energy_vec():
        return cs.residual_energy(smd_plant(True), eq41, k)
    assert np.array_equal(energy_plain(), energy_vec())
    row("plain/vectorized", f"residual_energy N = {k.size:.0e}, plain / vect.",
        *paired(energy_plain, energy_vec, repeat), "<= 3")
    calls = {}

    def design(vectorized):
        plant = smd_plant(vectorized)
        result = cs.minimax_design(plant)
        calls[vectorized] = plant.build_calls
        return result
    row("plain/vectorized", "Eq. 41 minimax_design, plain / vectorized",
        *paired(lambda: design(False), lambda: design(True), repeat), "<= 3")
    print(f"{'':<18}builder calls per design: plain {calls[False]}, "
          f"vectorized {calls[True]}")


def sweep(quick, repeat):
    """Ratio 8: design_sweep on an executor against serial (wall time).

    Each parallel run is paired with the serial run after it and its own
    warnings are kept, so the table says how many runs were slower than
    their serial partner and how many of those were warned about."""
    points = list(np.linspace(2.0, 12.0, 8 if quick else 24))
    try:
        import distributed  # noqa: PLC0415 (optional; only this benchmark)
    except ImportError:
        distributed = None
    if distributed is not None:
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                           processes=True, host="127.0.0.1",
                                           dashboard_address=None)
        client = distributed.Client(cluster)
        executor, kind = client.get_executor(), "Dask, 2 workers"
    else:
        executor = concurrent.futures.ProcessPoolExecutor(2)
        kind = "2 processes (no Dask installed)"
    try:
        cs.design_sweep(crane_design, points[:2], executor=executor)  # warm
        ta, tb, warned = [], [], []
        for _ in range(max(3, repeat // 2)):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                ta.append(timed(lambda: cs.design_sweep(
                    crane_design, points, executor=executor), False, True)[0])
            warned.append(any("executor took" in str(w.message)
                              for w in caught))
            tb.append(timed(lambda: cs.design_sweep(crane_design, points),
                            True, True)[0])
        ratios = [a / b for a, b in zip(ta, tb)]
        row("sweep", f"{len(points)} crane designs, {kind} / serial",
            statistics.median(ta), statistics.median(tb),
            statistics.median(ratios), min(ratios), max(ratios),
            "<= 1 (or a warning)")
        # 1.1: the factor map_chunks allows before it warns.
        slower = [w for r, w in zip(ratios, warned) if r > 1.1]
        print(f"{'':<18}slower-than-serial warnings: {sum(warned)} of "
              f"{len(ratios)} runs; runs over 1.1x their serial run: "
              f"{len(slower)}, of them warned: {sum(slower)}")
    finally:
        executor.shutdown()
        if distributed is not None:
            client.close()
            cluster.close()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument("--quick", action="store_true",
                        help="N = 1e4 and 3 repeats (a smoke run)")
    parser.add_argument("--no-sweep", action="store_true")
    parser.add_argument("--clock", choices=sorted(CLOCK), default="cpu",
                        help="clock of the single-process ratios")
    args = parser.parse_args(argv)
    global clock
    clock = CLOCK[args.clock]
    repeat = 3 if args.quick else args.repeat
    N = 10 ** 4 if args.quick else 10 ** 5
    print(machine())
    print(f"median of {repeat} interleaved pairs; {args.clock} time in ms "
          "(the sweep: wall time); ratio = A / B with [lowest, highest] "
          "paired ratio")
    print(f"{'ratio':<18}{'A / B':<44}{'A ms':>10}{'B ms':>10}{'ratio':>9}"
          "  spread        goal")
    k = np.linspace(0.7, 1.3, N)
    eq41 = cs.Shaper(*paper.PRINTED["eq41"], name="Eq. 41")
    bang = cs.Shaper([1.0, -2.0, 2.0, -2.0, 1.0], [0.0] + EQ50)
    states(k, eq41, bang, repeat)
    expm64(args.quick, repeat)
    vibration(N, repeat)
    one_sample(eq41, bang)
    bangbang_grid(repeat)
    plain_builders(k, eq41, repeat)
    if not args.no_sweep:
        sweep(args.quick, repeat)


if __name__ == "__main__":
    sys.exit(main())
