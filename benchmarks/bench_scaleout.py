"""Scale-out: a design sweep on a local Dask cluster against the serial run.

A minimax time-delay filter for a crane at each of `--points` cable
lengths (each length uncertain by +-10 %), run serially and with
``design_sweep(..., executor=client.get_executor())`` on local clusters of
1 and 2 worker processes on loopback, alternating, with ``chunksize=4``
and with the automatic chunking (where this process computes too with
1 worker, and stands by with 2, which fill the cores).  Prints the
median times, the speed-ups, the slower-than-serial warnings of the
automatic runs and whether the designs agree with the serial run.  This
machine has 2 cores, so 2 workers are the most that can help.

Usage::

    python benchmarks/bench_scaleout.py [--points 40] [--repeat 3]
"""

import argparse
import statistics
import time
import warnings

import numpy as np

import control_shapers as cs


def crane(length, spread=0.1, g=9.81):
    def build(L):
        w2 = g / np.asarray(L, dtype=float)
        return cs.MechanicalSystem(1.0, 0.0, w2, w2)
    return cs.UncertainPlant(build, {"L": (length * (1 - spread),
                                           length * (1 + spread))},
                             nominal={"L": length}, vectorized=True)


def crane_design(length):
    return cs.minimax_design(crane(length), zero_at_nominal=True).shaper


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=40)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    import distributed  # noqa: PLC0415 (optional: the dask extra)
    lengths = list(np.linspace(2.0, 20.0, args.points))
    serial = cs.design_sweep(crane_design, lengths)
    clusters = {}
    for workers in (1, 2):
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True,
            host="127.0.0.1", dashboard_address=None)
        clusters[workers] = (cluster, distributed.Client(cluster))
    runs = [(workers, chunksize) for chunksize in (4, None)
            for workers in (1, 2)]
    times = {run: [] for run in ["serial", *runs]}
    warned = {run: 0 for run in runs}
    agree = True
    try:
        for _ in range(args.repeat):
            start = time.perf_counter()
            cs.design_sweep(crane_design, lengths)
            times["serial"].append(time.perf_counter() - start)
            for workers, chunksize in runs:
                executor = clusters[workers][1].get_executor()
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    start = time.perf_counter()
                    out = cs.design_sweep(crane_design, lengths,
                                          executor=executor,
                                          chunksize=chunksize)
                    times[workers, chunksize].append(
                        time.perf_counter() - start)
                warned[workers, chunksize] += any(
                    "executor took" in str(w.message) for w in caught)
                agree &= all(a.allclose(b, rtol=1e-6, atol=1e-7)
                             for a, b in zip(out, serial))
    finally:
        for cluster, client in clusters.values():
            client.close()
            cluster.close()
    base = statistics.median(times["serial"])
    print(f"design_sweep of {args.points} crane minimax designs "
          f"(zero at nominal), median of {args.repeat}")
    print(f"{'run':<34}{'time [s]':>10}{'speed-up':>10}{'warned':>8}")
    print(f"{'serial':<34}{base:>10.3f}{1.0:>10.2f}")
    for workers, chunksize in runs:
        t = statistics.median(times[workers, chunksize])
        name = (f"Dask, {workers} worker(s), "
                f"{f'chunksize {chunksize}' if chunksize else 'automatic'}")
        count = (f"{warned[workers, chunksize]}/{args.repeat}"
                 if chunksize is None else "")
        print(f"{name:<34}{t:>10.3f}{base / t:>10.2f}{count:>8}")
    print(f"designs agree with the serial run (1e-6): {agree}")

if __name__ == "__main__":
    main()
