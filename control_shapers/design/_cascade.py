"""The robust cascade: a start for the minimax designer built from the
per-mode ZV-D^n shapers of the tolerance machinery (shared by the
designers, private)."""

import numpy as np

from ..plants.uncertain import UncertainPlant
from ..shapers.shaper import Shaper
from ._shortest import _spread, _zv_start
from .tolerance import mode_samples

__all__ = []


def _robust_cascade(plant, k, modes=None, *, num=21):
    """A robust initial guess with exactly `k` impulses for a minimax
    design: the cascade of one ZV-D^n shaper per mode, each at the
    geometric centre of its mode's band over the box (`num` points per
    parameter) and at its mean damping ratio.  Every mode gets a ZV (2
    impulses); then, in turns, the mode with the fewest impulses (the
    widest relative band first) gets one more (ZVD, ZVDD, ...) while the
    product of the counts stays <= k; the last impulse is split to reach
    k.  None if k < 2**m for m
    modes (not one ZV per mode)."""
    params = plant.grid(num) if isinstance(plant, UncertainPlant) else None
    wn, zeta = mode_samples(plant, params, modes)
    m = wn.shape[1]
    if 2 ** m > k:
        return None
    counts = [2] * m
    # Widest relative band first; equal bands (to rounding): slowest first.
    width = np.round(wn.max(axis=0) / wn.min(axis=0), 9)
    order = np.argsort(-width, kind="stable")
    grown = True
    while grown:
        grown = False
        # One more impulse to the mode with the fewest that still fits.
        for j in sorted(order, key=lambda i: counts[i]):
            trial = list(counts)
            trial[j] += 1
            if np.prod(trial) <= k:
                counts, grown = trial, True
                break
    out = _zv_start((wn[:, 0], zeta[:, 0]), counts[0])
    for j in range(1, m):
        out = out * _zv_start((wn[:, j], zeta[:, j]), counts[j])
    amps, times = _spread(np.asarray(out.amplitudes), np.asarray(out.times),
                          k)
    return Shaper(amps, times, name="robust cascade (" + " x ".join(
        f"ZV-D^{c - 2}" for c in counts) + ")")
