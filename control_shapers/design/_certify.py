"""The designers' common sanity check on a certified result: a design
never reports success with a worst cost above the unshaped command's.

The unshaped command (one unit step at time 0) is always a candidate: a
minimax design whose certified worst residual energy exceeds its worst
over the same fine grid has not found a filter at all (an optimizer
stopped on overflowing numbers, an initial guess that made things worse),
whatever the optimizer reported.
"""

import numpy as np

from ..residual.engine import ResidualEngine

__all__ = []

# Relative slack of the comparison (the two worst cases come from the same
# engine on the same grid).
_RTOL = 1e-9


def unshaped_cost(plant, params, weights=None):
    """Worst residual energy ``F`` of the unshaped unit step over the
    samples `params` of an UncertainPlant, times ``weights(params)`` if
    given (the weighting of a minimax design's cost)."""
    J = np.maximum(ResidualEngine(plant, params).energy_squared([1.0], [0.0]),
                   0.0)
    F = np.sqrt(J)
    if weights is not None:
        F = np.asarray(weights(params), dtype=float) * F
    return float(F.max(initial=0.0))


def certify_against_unshaped(plant, info, num, weights=None):
    """Refuse success in `info` (the designer's ``success``, ``message``,
    ``max_cost`` and ``limited_by``) when the certified worst cost is above
    the unshaped command's over the fine grid of `num` points per
    parameter (costs weighted by `weights`, as the design's), and say so;
    record the unshaped command's worst cost as ``unshaped_cost``."""
    reference = unshaped_cost(plant, plant.grid(num), weights)
    info["unshaped_cost"] = reference
    if info["max_cost"] <= reference * (1 + _RTOL):
        return
    info["success"] = False
    info["limited_by"] = info.get("limited_by") or "worse than unshaped"
    info["message"] = (f"{info.get('message', '')}; not certified: the worst "
                       f"cost {float(info['max_cost']):.6g} is above the "
                       f"unshaped command's ({reference:.6g})")
