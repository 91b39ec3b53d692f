"""Pieces of the shortest-filter designs shared by the designers
(private): the residual vibration ratio of a design at points, the check
on given points, and the ZV-D^n start and impulse splitting of the robust
cascade.  The solver itself is :mod:`control_shapers.families._shortest_lp`
(one LP solver for ``SI`` and the designers)."""

import numpy as np

from ..families._shortest_lp import _MARGIN
from ..shapers._vibration import _vibration_phasor
from ..shapers.shaper import Shaper

__all__ = []

# Points added per check round.
_ADD_MAX = 24


def _spread(amps, times, k):
    """`k` impulses from a start with fewer (split the last one)."""
    if amps.size >= k:
        return amps, times
    extra = k - amps.size
    dt = max(times[-1], 1e-300) * 0.01
    return (np.concatenate([amps[:-1], np.full(extra + 1,
                                               amps[-1] / (extra + 1))]),
            np.concatenate([times[:-1], times[-1] + dt * np.arange(extra + 1)]))


def _vibration(amps, times, w, z):
    return np.abs(_vibration_phasor(amps, times, w, z)[0])


def _zv_start(points, k):
    """``ZV**(k - 1)`` at the geometric centre of the points' band (the
    ZV-D^(k-2) shaper), from the closed form."""
    w, z = points
    centre = float(np.sqrt(w.min() * w.max()))
    zeta = float(np.mean(z))
    K = np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2))
    zv = Shaper([1 / (1 + K), K / (1 + K)],
                [0.0, np.pi / (centre * np.sqrt(1 - zeta ** 2))])
    return zv ** (k - 1) if k > 2 else zv


def _points_check(modes_pts, vtol):
    """A check on the given points: the worst V and the worst violators
    (at most _ADD_MAX)."""
    w_all = np.concatenate([w for w, _ in modes_pts])
    z_all = np.concatenate([z for _, z in modes_pts])

    def check(amps, times):
        v = _vibration(amps, times, w_all, z_all)
        bad = np.flatnonzero(v > vtol * (1 - _MARGIN))
        bad = bad[np.argsort(v[bad])[::-1][:_ADD_MAX]]
        return float(v.max()), (w_all[bad], z_all[bad])
    return check
