"""Shortest-filter designs: time of each design now, against the same
design by a baseline revision of the package and against a plain LP lower
bound (the LP feasibility problem alone at the design's own duration).

Cases (one BLAS thread):

* ``si_band``: ``cs.SI((2.48, 3.50), 0.004)`` (one mode, budget < 0.1 s);
* ``si_hz``: ``cs.SI.from_hz((0.8, 1.2))`` (one mode, budget < 0.1 s);
* ``two_modes``: the two-mode ``tolerance_design`` of its docstring;
* ``crane``: a cart under a stiff PD servo with a payload on a rope of
  uncertain length 0.8-1.2 m (budget < 0.3 s);
* ``closed_loop``: ``examples/closed_loop.py``'s PID-closed motor with a
  flexible load, shaft stiffness +-30 % (budget < 0.3 s);
* ``chain``: five masses in a chain, tip mass uncertain 0.5-1.5 kg
  (budget < 1.5 s);
* ``modes``: ``cs.si_from_modes`` on two estimated modes;
* ``smd3``: ``tolerance_design`` of the spring-mass-dashpot with k, c and
  m uncertain (budget about 1 s);
* ``cmp_crane``, ``cmp_loop``: ``cs.compare_shapers`` with its default
  candidates on the crane and the closed loop (budget < 5 s);
* ``minimax2``: ``cs.minimax_design(two_modes, num_impulses=7)``.

A case that raises in a tree is reported as its error.  The header gives
the machine, the load and the BLAS threads of the runs (one).

The baseline is another source tree of the package (for example the
revision before the LP solver, extracted with ``git archive <rev> | tar
-x -C /tmp/base``), run in a subprocess with that tree first on
``PYTHONPATH``; runs of the two alternate.  Times are CPU seconds
(``time.process_time``), median and spread (min-max) of ``--repeat``
runs.

Usage::

    python benchmarks/bench_shortest.py [--baseline /tmp/base] [--repeat 3]
        [--cases crane,chain]
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import time
import warnings

import control as ct
import numpy as np
from scipy.optimize import linprog

import control_shapers as cs

# The plants the design tests share (tests/example_plants.py).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))), "tests"))
import example_plants  # noqa: E402

G = 9.81


def crane_plant():
    """Cart (10 kg) under a PD position servo (about 20 rad/s), payload
    1 kg on a rope of length L in [0.8, 1.2] m; output the payload's
    horizontal position."""
    mc, mp, kp, kd = 10.0, 1.0, 4000.0, 400.0

    def build(L):
        # States x, theta, x', theta'; the force F = kp (r - x) - kd x'.
        M = np.array([[mc + mp, mp * L], [1.0, L]])
        Kq = np.array([[kp, 0.0], [0.0, G]])
        Cq = np.array([[kd, 0.0], [0.0, 0.0]])
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((2, 2)), np.eye(2)],
                      [-Minv @ Kq, -Minv @ Cq]])
        B = np.concatenate([[0.0, 0.0], Minv @ [kp, 0.0]])[:, None]
        return ct.ss(A, B, [[1.0, L, 0.0, 0.0]], 0)
    return cs.UncertainPlant(build, {"L": (0.8, 1.2)}, nominal={"L": 1.0})


def closed_loop_plant():
    """examples/closed_loop.py's closed loop, shaft stiffness +-30 %."""
    Jm, Jl, c, k_nom = 0.05, 0.01, 0.002, 25.0
    s = ct.tf("s")
    J, wc = Jm + Jl, 10.0
    pid = ct.ss(J * wc ** 2 + J * wc ** 3 / 10 / s
                + 2 * 0.7 * wc * J * s / (s / 200 + 1),
                inputs="e", outputs="tau", name="pid")
    error = ct.summing_junction(["r", "-theta_m"], "e", name="error")

    def build(k):
        A = [[0, 0, 1, 0], [0, 0, 0, 1],
             [-k / Jm, k / Jm, -c / Jm, c / Jm],
             [k / Jl, -k / Jl, c / Jl, -c / Jl]]
        motor = ct.ss(A, [[0], [0], [1 / Jm], [0]],
                      [[1, 0, 0, 0], [0, 1, 0, 0]], 0, inputs="tau",
                      outputs=["theta_m", "theta_l"], name="motor_load")
        return ct.interconnect([motor, pid, error], inputs="r",
                               outputs="theta_l", name="closed_loop")
    return cs.UncertainPlant(build, {"k": (0.7 * k_nom, 1.3 * k_nom)},
                             nominal={"k": k_nom})


def chain_plant(n=5):
    """`n` unit masses in a chain from the ground (springs 100 N/m, light
    damping), force on the first mass; tip mass in [0.5, 1.5] kg."""
    k = 100.0

    def build(m_tip):
        K = np.zeros((n, n))
        for i in range(n):
            K[i, i] += k
            if i + 1 < n:
                K[i, i] += k
                K[i, i + 1] = K[i + 1, i] = -k
        M = np.eye(n)
        M[-1, -1] = m_tip
        C = 0.002 * K + 0.01 * M
        D = np.zeros(n)
        D[0] = 1.0
        return cs.MechanicalSystem(M, C, K, D)
    return cs.UncertainPlant(build, {"m_tip": (0.5, 1.5)},
                             nominal={"m_tip": 1.0})


def two_mode_plant():
    return cs.UncertainPlant(example_plants.two_modes, {"p": (0.8, 1.2)})


smd3_plant = example_plants.smd3


CASES = {
    "si_band": (lambda: cs.SI((2.48, 3.50), 0.004), 0.1),
    "si_hz": (lambda: cs.SI.from_hz((0.8, 1.2)), 0.1),
    "two_modes": (lambda: cs.tolerance_design(two_mode_plant(), vtol=0.05),
                  None),
    "crane": (lambda: cs.tolerance_design(crane_plant(), vtol=0.05), 0.3),
    "closed_loop": (lambda: cs.tolerance_design(closed_loop_plant(),
                                                vtol=0.05), 0.3),
    "chain": (lambda: cs.tolerance_design(chain_plant(), vtol=0.05), 1.5),
    "modes": (lambda: cs.si_from_modes([((1.6, 2.4), 0.02),
                                        ((5.6, 8.4), 0.05)], vtol=0.05),
              None),
    "smd3": (lambda: cs.tolerance_design(smd3_plant(), vtol=0.05), 1.0),
    "cmp_crane": (lambda: cs.compare_shapers(crane_plant()), 5.0),
    "cmp_loop": (lambda: cs.compare_shapers(closed_loop_plant()), 5.0),
    "minimax2": (lambda: cs.minimax_design(two_mode_plant(),
                                           num_impulses=7), None),
}
# Cases without a shortest-filter LP to bound them.
NO_LP = {"cmp_crane", "cmp_loop", "minimax2"}


def _shaper(out):
    if hasattr(out, "recommended"):        # a compare_shapers table
        return out.recommended.shaper
    return getattr(out, "shaper", out)


def _success(out):
    if hasattr(out, "recommended"):
        return bool(out.recommended.meets_vtol)
    return bool(out.success)


def run_case(name):
    """(CPU seconds, duration, impulses, success) of one case, or
    (CPU seconds, None, 0, error message) when it raises."""
    fn = CASES[name][0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        start = time.process_time()
        try:
            out = fn()
        except Exception as exc:  # noqa: BLE001 - reported, not hidden
            return (time.process_time() - start, None, 0,
                    f"{type(exc).__name__}: {str(exc)[:60]}")
        elapsed = time.process_time() - start
    f = _shaper(out)
    return elapsed, float(f.duration), len(f), _success(out)


def _machine():
    """The machine and the BLAS threads in force (one in the runs)."""
    import threadpoolctl  # noqa: PLC0415 - only for the header
    with threadpoolctl.threadpool_limits(limits=1, user_api="blas"):
        blas = sorted({(i["internal_api"], i["num_threads"]) for i in
                       threadpoolctl.threadpool_info()
                       if i["user_api"] == "blas"})
    return (f"{platform.machine()} {platform.processor() or ''} "
            f"{os.cpu_count()} CPUs, {platform.python_implementation()} "
            f"{platform.python_version()}, numpy {np.__version__}; BLAS "
            f"(library, threads) in the runs: {blas}, "
            f"OPENBLAS_NUM_THREADS=1")


def lp_bound(name, duration):
    """CPU time of the plain LP at the design's duration: every (mode,
    sample) point of the design grid times 16 polygon sides, amplitudes
    on 200 times, one HiGHS solve: the plain LP formulation, what a
    design solving every constraint at once costs at least (the
    cutting-plane designs solve far fewer rows, and on a box of several
    parameters beat it)."""
    out = CASES[name][0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = out()
    if isinstance(result, cs.SI):
        lo, hi = result.wn_range
        w = np.linspace(lo, hi, 61)
        z = np.full_like(w, np.mean(result.zeta))
    elif getattr(result, "modes", None) and hasattr(result.modes[0],
                                                    "wn_interval"):
        w = np.concatenate([np.linspace(*m.wn_interval, 61)
                            for m in result.modes])
        z = np.concatenate([np.full(61, m.zeta) for m in result.modes])
    else:
        plant = {"two_modes": two_mode_plant, "crane": crane_plant,
                 "closed_loop": closed_loop_plant, "chain": chain_plant,
                 "smd3": smd3_plant}[name]()
        wn, zeta = cs.mode_samples(
            plant, plant.grid(41 if plant.nparams == 1 else 11),
            result.modes)
        w, z = wn.ravel(), zeta.ravel()
    start = time.process_time()
    t = np.linspace(0, duration, 200)
    wd = w * np.sqrt(1 - z ** 2)
    c = np.exp(-z[:, None] * w[:, None] * (duration - t)) * np.exp(
        1j * wd[:, None] * t)
    theta = 2 * np.pi * np.arange(16) / 16
    rows = np.concatenate([(c * np.exp(-1j * th)).real for th in theta])
    vtol = 0.05
    linprog(np.zeros(t.size), A_ub=rows, b_ub=np.full(rows.shape[0], vtol),
            A_eq=np.ones((1, t.size)), b_eq=[1.0], bounds=(0, None),
            method="highs")
    return time.process_time() - start


def _child(names, repeat):
    out = {}
    for name in names:
        out[name] = [run_case(name) for _ in range(repeat)]
    print(json.dumps(out))


def _run_tree(tree, names, repeat):
    env = dict(os.environ, PYTHONPATH=tree, OPENBLAS_NUM_THREADS="1",
               OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    # Run in the tree (``python -c`` puts the working directory first on
    # the path) and check that the package imported is the tree's.
    code = ("import sys; sys.path.insert(0, %r); import control_shapers;"
            " assert control_shapers.__file__.startswith(%r), "
            "control_shapers.__file__; import bench_shortest as b;"
            " b._child(%r, %d)" % (os.path.dirname(os.path.abspath(
                __file__)), os.path.abspath(tree), names, repeat))
    proc = subprocess.run([sys.executable, "-c", code], env=env, cwd=tree,
                          capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _stats(values):
    return (statistics.median(values), min(values), max(values))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="source tree of the baseline")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cases", default=",".join(CASES))
    args = parser.parse_args(argv)
    names = args.cases.split(",")
    # This checkout (not whatever control_shapers is installed).
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    new = {n: [] for n in names}
    old = {n: [] for n in names}
    for _ in range(args.repeat):
        # Alternate the trees so that both see the same load.
        for name, runs in _run_tree(here, names, 1).items():
            new[name] += runs
        if args.baseline:
            for name, runs in _run_tree(args.baseline, names, 1).items():
                old[name] += runs
    print(f"CPU seconds, median [min-max] of {args.repeat}; load "
          f"{os.getloadavg()[0]:.1f}; new: {here}; baseline: "
          f"{args.baseline}")
    print(f"machine: {_machine()}")
    print(f"{'case':<12}{'new [s]':>22}{'baseline [s]':>22}{'ratio':>7}"
          f"{'LP [s]':>8}{'budget':>7}{'T new':>10}{'T base':>10}"
          f"{'k':>4}{'k0':>4}{'ok':>4}")
    errors = []
    for name in names:
        print(_row(name, new[name], old[name], errors))
    for error in errors:
        print(error)


def _row(name, new, old, errors):
    """One line of the table; a tree's error goes to `errors`."""
    t_new = _stats([r[0] for r in new])
    T, k, ok = new[-1][1:]
    budget = CASES[name][1]
    line = f"{name:<12}{t_new[0]:>8.3f} [{t_new[1]:.3f}-{t_new[2]:.3f}]"
    T0 = k0 = None
    if old and old[-1][1] is None:
        errors.append(f"{name}: baseline raised {old[-1][3]}")
        line += f"{'error':>22}{'':>7}"
    elif old:
        t_old = _stats([r[0] for r in old])
        T0, k0, _ = old[-1][1:]
        line += (f"{t_old[0]:>9.3f} [{t_old[1]:.3f}-{t_old[2]:.3f}]"
                 f"{t_old[0] / t_new[0]:>7.1f}")
    else:
        line += f"{'':>29}"
    if T is None:
        errors.append(f"{name}: new raised {ok}")
        return line + f"{'':>8}{budget or '':>7}{'error':>10}"
    lp = "-" if name in NO_LP else f"{lp_bound(name, T):.3f}"
    line += f"{lp:>8}{budget if budget else '':>7}{T:>10.6f}"
    line += f"{T0:>10.6f}" if T0 is not None else f"{'':>10}"
    line += f"{k:>4d}" + (f"{k0:>4d}" if k0 is not None else "    ")
    return line + f"{'y' if ok else 'n':>4}"


if __name__ == "__main__":
    main()
