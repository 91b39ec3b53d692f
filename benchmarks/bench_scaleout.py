"""Scale-out: a design sweep on a local Dask cluster against the serial run.

A minimax time-delay filter for a crane at each of `--points` cable
lengths (each length uncertain by +-10 %), run serially and with
``design_sweep(..., executor=client.get_executor())`` on local clusters of
1 and 2 worker processes on loopback, alternating.  Prints the median
times, the speed-ups and whether the designs agree with the serial run.
This machine has 2 cores, so 2 workers are the most that can help.

Usage::

    python benchmarks/bench_scaleout.py [--points 40] [--repeat 3]
"""

import argparse
import statistics
import time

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
    times = {"serial": [], 1: [], 2: []}
    agree = True
    try:
        for _ in range(args.repeat):
            start = time.perf_counter()
            cs.design_sweep(crane_design, lengths)
            times["serial"].append(time.perf_counter() - start)
            for workers, (_, client) in clusters.items():
                executor = client.get_executor()
                start = time.perf_counter()
                out = cs.design_sweep(crane_design, lengths,
                                      executor=executor, chunksize=4)
                times[workers].append(time.perf_counter() - start)
                agree &= all(a.allclose(b, rtol=1e-6, atol=1e-7)
                             for a, b in zip(out, serial))
    finally:
        for cluster, client in clusters.values():
            client.close()
            cluster.close()
    base = statistics.median(times["serial"])
    print(f"design_sweep of {args.points} crane minimax designs "
          f"(zero at nominal), median of {args.repeat}")
    print(f"{'run':<22}{'time [s]':>10}{'speed-up':>10}")
    print(f"{'serial':<22}{base:>10.3f}{1.0:>10.2f}")
    for workers in (1, 2):
        t = statistics.median(times[workers])
        print(f"{f'Dask, {workers} worker(s)':<22}{t:>10.3f}{base / t:>10.2f}")
    print(f"designs agree with the serial run (1e-6): {agree}")


if __name__ == "__main__":
    main()
