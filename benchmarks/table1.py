"""Table 1 of the paper: closed form against simulation, same optimizer.

Runs the Eq. 41 minimax design (spring-mass-dashpot, k in [0.7, 1.3],
three impulses from the Eq. 40 guess) with ``engine='closed_form'`` and
``engine='simulation'`` side by side, alternating, and prints the median
times and their ratio.  The paper reports 1.31 s against 37.8 s (a ratio
of 29) on 1999 hardware.  The worst-case refinement is switched off on
both sides so that only the optimizer is timed.

Usage::

    python benchmarks/table1.py [--grid 11] [--repeat 5]
"""

import argparse
import statistics
import time

import control_shapers as cs
from control_shapers import paper


def design(engine, grid):
    plant = paper.spring_mass_dashpot()
    start = time.perf_counter()
    result = cs.minimax_design(plant, grid=grid, engine=engine, refine=False)
    return time.perf_counter() - start, result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=11,
                        help="points of the k grid (default 11)")
    parser.add_argument("--repeat", type=int, default=5,
                        help="closed-form runs per simulation run (default 5)")
    parser.add_argument("--simulations", type=int, default=1,
                        help="simulation runs (default 1; each takes seconds)")
    args = parser.parse_args(argv)
    closed, simulated = [], []
    for _ in range(args.simulations):
        for _ in range(args.repeat):
            t, closed_result = design("closed_form", args.grid)
            closed.append(t)
        t, sim_result = design("simulation", args.grid)
        simulated.append(t)
    tc, ts = statistics.median(closed), statistics.median(simulated)
    print(f"Eq. 41 minimax design on {args.grid} grid points (SLSQP)")
    print(f"{'engine':<14}{'median time [s]':>16}{'iterations':>12}"
          f"{'cost evals':>12}  filter")
    for name, t, r in (("closed form", tc, closed_result),
                       ("simulation", ts, sim_result)):
        filt = " + ".join(f"{a:.4f}e^-{tt:.4f}s" for a, tt in
                          zip(r.shaper.amplitudes, r.shaper.times))
        print(f"{name:<14}{t:>16.4f}{r.nit:>12d}{r.nfev:>12d}  {filt}")
    print(f"ratio simulation / closed form: {ts / tc:.0f} "
          f"(paper: 37.8023 / 1.3071 = {37.8023 / 1.3071:.0f})")
    same = closed_result.shaper.allclose(sim_result.shaper, rtol=1e-4,
                                         atol=1e-4)
    print(f"same design from both engines (1e-4): {same}")


if __name__ == "__main__":
    main()
