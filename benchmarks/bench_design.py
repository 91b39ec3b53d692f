"""Design latency: the Eq. 41 minimax and the five-switch floating-oscillator
minimax, and how they grow with the grid and the number of parameters.

* Eq. 41: ``cs.minimax_design(paper.spring_mass_dashpot())`` (three
  impulses, 41-point k grid, worst-case refinement on), median of
  ``--repeat`` runs; target < 50 ms.
* Five-switch bang-bang minimax of the floating oscillator:
  ``cs.bangbang_design(paper.floating_oscillator(), 5)``; target
  < 200 ms.
* Growth with the grid size (3 ... 801 points of k) for both.
* Growth with the number of uncertain parameters of the spring-mass-
  dashpot: k; k and c; k, c and m (11 and 41 points per axis, up to
  41^3 = 68921 grid points).

* minimax and ``compare_shapers`` on per-sample (scalar) builders: the
  two-mode minimax with 7 impulses, a crane, ``compare_shapers`` on a
  crane under a PD servo and on the docs' PID closed loop; CPU time of
  each in a fresh interpreter, against a revision given by ``--old``
  (ratio old / new with its range).

Every run builds a fresh plant (no model cache carried over); runs of a
table are interleaved and medians reported.

Usage::

    python benchmarks/bench_design.py [--repeat 11] [--profile]
    git worktree add /tmp/old115 115b0b9
    python benchmarks/bench_design.py --only-minimax --old /tmp/old115
"""

import argparse
import cProfile
import pathlib
import pstats
import statistics
import time
import warnings

import numpy as np

import control_shapers as cs
from control_shapers import paper

GRIDS = [3, 5, 11, 21, 41, 101, 201, 401, 801]


def smd(nparams):
    """The spring-mass-dashpot with 1, 2 or 3 uncertain parameters."""
    bounds = {"k": (0.7, 1.3), "c": (0.15, 0.25), "m": (0.9, 1.1)}
    nominal = {"k": 1.0, "c": 0.2, "m": 1.0}
    names = list(bounds)[:nparams]

    def build(k, c=0.2, m=1.0):
        return cs.MechanicalSystem(m, c, k, k)
    return cs.UncertainPlant(build, {n: bounds[n] for n in names},
                             nominal={n: nominal[n] for n in names},
                             vectorized=True)


def bangbang():
    """The bang-bang designer (a hook to leave it out of the tables)."""
    return cs.bangbang_design


def timed(fn):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        start = time.perf_counter()
        result = fn()
        return time.perf_counter() - start, result


def interleaved(runs, repeat):
    """Median time and last result of each named run, interleaved."""
    times = {name: [] for name in runs}
    results = {}
    for _ in range(repeat):
        for name, fn in runs.items():
            t, results[name] = timed(fn)
            times[name].append(t)
    return {name: (statistics.median(times[name]), results[name])
            for name in runs}


def headline(args, bb):
    runs = {"Eq. 41 minimax (41 points, refine)":
            lambda: cs.minimax_design(paper.spring_mass_dashpot()),
            "Eq. 41 minimax (41 points, no refine)":
            lambda: cs.minimax_design(paper.spring_mass_dashpot(),
                                      refine=False)}
    if bb is not None:
        runs["5-switch bang-bang minimax (floating oscillator)"] = \
            lambda: bb(paper.floating_oscillator(), 5)
    out = interleaved(runs, args.repeat)
    print(f"Design latency, median of {args.repeat} interleaved runs")
    print(f"{'design':<50}{'median [ms]':>12}{'nit':>6}{'nfev':>6}"
          f"{'max F':>11}{'target':>9}")
    for name, (t, r) in out.items():
        target = "< 50" if "Eq. 41" in name else "< 200"
        print(f"{name:<50}{1e3 * t:>12.1f}{r.nit:>6d}{r.nfev:>6d}"
              f"{r.max_cost:>11.3e}{target:>9}")


def grid_growth(args, bb):
    print()
    print("Growth with the grid size (points of k), median "
          f"of {args.grid_repeat}")
    designs = {"Eq. 41": lambda g: cs.minimax_design(
        paper.spring_mass_dashpot(), grid=g)}
    if bb is not None:
        designs["5-switch bang-bang"] = lambda g: bb(
            paper.floating_oscillator(), 5, grid=g)
    for label, design in designs.items():
        runs = {g: (lambda g=g, design=design: design(g)) for g in GRIDS}
        out = interleaved(runs, args.grid_repeat)
        print(f"{label}: {'grid':>6}{'median [ms]':>13}{'x 3 points':>11}"
              f"{'nit':>6}{'nfev':>6}{'max F':>11}")
        base = out[GRIDS[0]][0]
        for g in GRIDS:
            t, r = out[g]
            print(f"{'':<{len(label) + 2}}{g:>6}{1e3 * t:>13.1f}"
                  f"{t / base:>11.2f}{r.nit:>6d}{r.nfev:>6d}"
                  f"{r.max_cost:>11.3e}")


def param_growth(args):
    print()
    print("Growth with the number of uncertain parameters (spring-mass-"
          f"dashpot: k; k, c; k, c, m), median of {args.param_repeat}")
    runs = {}
    for p in (1, 2, 3):
        for per_axis in (11, 41):
            runs[(p, f"{per_axis}/axis")] = (
                lambda p=p, g=per_axis: cs.minimax_design(smd(p), grid=g))
    out = interleaved(runs, args.param_repeat)
    print(f"{'params':>7}{'grid':>10}{'points':>8}{'median [ms]':>13}"
          f"{'nit':>6}{'nfev':>6}{'refinements':>13}{'max F':>11}")
    for (p, kind), (t, r) in out.items():
        print(f"{p:>7}{kind:>10}{r.grid.shape[0]:>8d}{1e3 * t:>13.1f}"
              f"{r.nit:>6d}{r.nfev:>6d}{r.refinements:>13d}"
              f"{r.max_cost:>11.3e}")


def profile(bb):
    def show(label, fn):
        fn()   # warm up (imports, caches of numpy)
        prof = cProfile.Profile()
        prof.enable()
        for _ in range(5):
            fn()
        prof.disable()
        print(f"--- {label} (5 runs)")
        stats = pstats.Stats(prof)
        stats.sort_stats("tottime").print_stats(12)
        stats.sort_stats("cumulative").print_stats(12)
    show("Eq. 41 minimax", lambda: cs.minimax_design(
        paper.spring_mass_dashpot()))
    if bb is not None:
        show("5-switch bang-bang minimax", lambda: bb(
            paper.floating_oscillator(), 5))


# -- minimax and compare_shapers on per-sample builders, against a revision --

# Each case is a snippet run in a fresh interpreter (``PYTHONPATH`` set to
# the revision), which prints the process CPU time of one call: CPU time,
# not wall time, so that the load of a shared machine distorts it less.
# The plants the tests share (tests/example_plants.py), read as text so
# that an old revision runs the same ones.
_PLANTS = (pathlib.Path(__file__).resolve().parents[1] / "tests"
           / "example_plants.py").read_text()
_CASE_SETUP = """
import time, warnings
import numpy as np
import control as ct
import control_shapers as cs
warnings.simplefilter("ignore")
""" + _PLANTS + """

def crane(L):
    return cs.MechanicalSystem(1.0, 0.0, 9.81 / L, 9.81 / L)

def uncertain(build, name, lo, hi, nom):
    return cs.UncertainPlant(build, {name: (lo, hi)}, nominal={name: nom})
"""

MINIMAX_CASES = {
    "minimax two modes, 7 impulses":
        "cs.minimax_design(uncertain(two_modes, 'p', 0.8, 1.2, 1.0), "
        "num_impulses=7)",
    "minimax crane (zero at nominal)":
        "cs.minimax_design(uncertain(crane, 'L', 0.9, 1.1, 1.0), "
        "zero_at_nominal=True)",
    "compare_shapers PD crane":
        "cs.compare_shapers(uncertain(pd_crane, 'L', 0.8, 1.2, 1.0))",
    "compare_shapers closed loop":
        "cs.compare_shapers(uncertain(closed_loop, 'k', 17.5, 32.5, 25.0))",
}


def _cpu_time(statement, path):
    """CPU seconds of one `statement` in a fresh interpreter importing
    control_shapers from `path`."""
    import os  # noqa: PLC0415
    import subprocess  # noqa: PLC0415
    import sys  # noqa: PLC0415
    code = (_CASE_SETUP + "\nprint(cs.__file__)\n"
            + "start = time.process_time()\n" + statement
            + "\nprint(time.process_time() - start)\n")
    env = dict(os.environ, PYTHONPATH=path, OPENBLAS_NUM_THREADS="1")
    # Run from `path`: the current directory comes first on sys.path.
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                         cwd=path, capture_output=True, text=True)
    lines = out.stdout.strip().splitlines()
    if not os.path.abspath(lines[-2]).startswith(os.path.abspath(path)):
        raise RuntimeError(f"imported {lines[-2]}, not the one in {path}")
    return float(lines[-1])


def minimax_against(args):
    """CPU time of the MINIMAX_CASES here and at the revision checked out
    at ``--old`` (e.g. ``git worktree add /tmp/old115 115b0b9``), runs
    interleaved; the median of each and of the ratio, with the ratio's
    range."""
    import os  # noqa: PLC0415
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    print()
    print(f"minimax and compare_shapers, CPU s, {args.minimax_repeat} "
          f"interleaved runs each, new vs {args.old}")
    print(f"{'case':<36}{'new':>8}{'old':>8}{'old/new':>9}{'range':>15}")
    for name, statement in MINIMAX_CASES.items():
        new, old = [], []
        for _ in range(args.minimax_repeat):
            new.append(_cpu_time(statement, here))
            if args.old:
                old.append(_cpu_time(statement, args.old))
        if not old:
            print(f"{name:<36}{statistics.median(new):>8.2f}")
            continue
        ratios = [o / n for o, n in zip(old, new)]
        print(f"{name:<36}{statistics.median(new):>8.2f}"
              f"{statistics.median(old):>8.2f}"
              f"{statistics.median(ratios):>9.2f}"
              f"{min(ratios):>7.2f}-{max(ratios):<7.2f}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=11)
    parser.add_argument("--minimax-repeat", type=int, default=3)
    parser.add_argument("--old", default="",
                        help="a checkout of the revision to compare with "
                        "(git worktree add /tmp/old115 115b0b9)")
    parser.add_argument("--only-minimax", action="store_true",
                        help="only the minimax / compare_shapers rows")
    parser.add_argument("--grid-repeat", type=int, default=3)
    parser.add_argument("--param-repeat", type=int, default=3)
    parser.add_argument("--profile", action="store_true",
                        help="print a cProfile summary instead of tables")
    args = parser.parse_args(argv)
    bb = bangbang()
    if args.profile:
        profile(bb)
        return
    np.seterr(all="ignore")
    if args.only_minimax:
        minimax_against(args)
        return
    headline(args, bb)
    grid_growth(args, bb)
    param_growth(args)
    minimax_against(args)


if __name__ == "__main__":
    main()
