"""Large studies: one design per operating point (docs: Large studies).

A minimax shaper for a crane at 12 cable lengths (each uncertain by
+-10 %), serially and on a thread pool; the same call takes a process pool
or a Dask cluster's client.get_executor().  Writes design_sweep.png.
"""

from concurrent.futures import ThreadPoolExecutor

import matplotlib.pyplot as plt
import numpy as np
from _common import output_dir, save

import control_shapers as cs


def crane(length, g=9.81, spread=0.1):
    """Minimax shaper of a pendulum whose length is known to +-spread."""
    plant = cs.UncertainPlant(
        # L theta'' + g theta = g r
        lambda L: cs.MechanicalSystem(L, 0.0, g, g),
        {"L": (length * (1 - spread), length * (1 + spread))},
        nominal={"L": length}, vectorized=True)
    return cs.minimax_design(plant, grid=11).shaper


if __name__ == "__main__":
    out = output_dir(__doc__)
    lengths = np.linspace(2.0, 20.0, 12)
    serial = cs.design_sweep(crane, lengths)
    with ThreadPoolExecutor(max_workers=2) as pool:
        parallel = cs.design_sweep(crane, lengths, executor=pool, chunksize=3)
    # The same shapers, to the optimizer's tolerance: threads sharing a
    # multi-threaded BLAS may round a few sums differently.
    assert all(len(a) == len(b) and np.allclose(a.times, b.times, rtol=1e-6)
               and np.allclose(a.amplitudes, b.amplitudes, atol=1e-6)
               for a, b in zip(serial, parallel))
    for L, s in zip(lengths, serial):
        print(f"L = {L:5.2f} m: {len(s)} impulses, "
              f"duration {s.duration:.3f} s")

    fig, ax = plt.subplots()
    ax.plot(lengths, [s.duration for s in serial], "o-")
    ax.set_xlabel("Cable length [m]")
    ax.set_ylabel("Shaper duration [s]")
    ax.set_title("Minimax crane shapers (cable length known to \u00b110 %)")
    save(fig, out, "design_sweep.png")
