"""Smoother design latency: ``cs.smoother_design`` for one mode.

* One mode: the shortest positive smoother with V <= 5 % over a +-10 %
  band of a 40 Hz mode at damping 0.05 (degree 4, 8 pieces, zero ends);
  target < 0.5 s with one BLAS thread.
* The same over a damping range [0, 0.1] and a +-20 % band.
* An uncertain spring-mass plant (stiffness +-20 %), every mode of the box.

The baseline is one HiGHS LP of the same design at the designed length
(``scipy.optimize.linprog(method='highs')`` on the design points): the
ratio says how many such LPs the whole design (bisection, certification
on the fine grid, cutting planes) costs.  Runs are interleaved; medians
and the spread (min - max) of ``--repeat`` runs are printed, wall-clock
and CPU time.

Usage::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_smoother.py [--repeat 7]
"""

import argparse
import os
import statistics
import time

import numpy as np

import control_shapers as cs
from control_shapers.design import smoother as design

W = 2 * np.pi * 40.0


def _plant():
    return cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 2 * 0.02 * np.sqrt(k), k, 1.0),
        {"k": (0.8 * W ** 2, 1.2 * W ** 2)})


CASES = {
    "one mode, +-10 %, zeta 0.05": lambda: cs.smoother_design(
        (0.9 * W, 1.1 * W), zeta=0.05),
    "band +-20 %, zeta [0, 0.1]": lambda: cs.smoother_design(
        (0.8 * W, 1.25 * W), zeta=(0.0, 0.1)),
    "uncertain plant, k +-20 %": lambda: cs.smoother_design(_plant()),
}


def baseline(result):
    """One LP at the designed length on the band's design points."""
    bounds = result.bounds
    band, zeta = bounds["band"], bounds["zeta"]
    basis = design._Basis(bounds["pieces"], bounds["degree"])
    points = design._band_points(band, zeta, design._BAND_POINTS)
    T = result.smoother.duration
    return lambda: design._feasible(basis, points, T, bounds["vtol"],
                                    bounds["zero_ends"], None, None)


def timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def spread(values):
    return (f"{statistics.median(values) * 1e3:8.1f} ms "
            f"[{min(values) * 1e3:.1f} - {max(values) * 1e3:.1f}]")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    repeat = parser.parse_args().repeat
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}, "
          f"load average {os.getloadavg()[0]:.2f}")
    for label, case in CASES.items():
        result = case()
        print(f"{label}: {result.message}")
        lp = baseline(result) if "band" in result.bounds else None
        runs = {"design": [], "design cpu": [], "one LP": [], "ratio": []}
        for _ in range(repeat):
            wall, cpu = timed(case)
            runs["design"].append(wall)
            runs["design cpu"].append(cpu)
            if lp is not None:
                lp_wall, _ = timed(lp)
                runs["one LP"].append(lp_wall)
                runs["ratio"].append(wall / lp_wall)
        print(f"  design       {spread(runs['design'])}")
        print(f"  design (cpu) {spread(runs['design cpu'])}")
        if lp is not None:
            print(f"  one LP       {spread(runs['one LP'])}")
            r = runs["ratio"]
            print(f"  ratio design / one LP: median {statistics.median(r):.1f}"
                  f" [{min(r):.1f} - {max(r):.1f}]")


if __name__ == "__main__":
    main()
