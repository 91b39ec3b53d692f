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


def not_worse_than_unshaped(plant, info, num, weights=None):
    """`info` (the designer's ``success``, ``message`` and ``max_cost``)
    with ``success`` False and the reason in ``message`` when the
    certified worst cost exceeds the unshaped command's on the fine grid
    of `num` points per parameter (costs weighted by `weights`, as the
    design's); unchanged otherwise."""
    if not info.get("success"):
        return info
    reference = unshaped_cost(plant, plant.grid(num), weights)
    worst = float(info["max_cost"])
    if worst <= reference * (1 + _RTOL):
        return info
    return dict(info, success=False, message=(
        f"not certified: the worst residual energy {worst:.6g} is above "
        f"the unshaped command's ({reference:.6g}) over the box; "
        f"optimizer: {info.get('message', '')}"))
