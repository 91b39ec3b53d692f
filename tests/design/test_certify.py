"""No designer reports success with a worst cost above the unshaped
command's (design/_certify.py), checked on the closed form of a one-mode
plant."""

import numpy as np
import pytest

import control_shapers as cs
from control_shapers.design._certify import not_worse_than_unshaped, unshaped_cost


def plant():
    return cs.UncertainPlant(lambda k: cs.MechanicalSystem(1.0, 0.1, k, k),
                             {"k": (0.8, 1.2)})


def test_unshaped_cost_is_the_energy_of_the_equilibrium():
    # A unit step at t = 0 leaves e = -x_f = [-1, 0]: F = sqrt(k / 2).
    p = plant()
    assert unshaped_cost(p, p.grid(5)) == pytest.approx(np.sqrt(1.2 / 2),
                                                        rel=1e-12)
    weights = lambda params: np.full(len(params), 0.5)       # noqa: E731
    assert unshaped_cost(p, p.grid(5), weights) == pytest.approx(
        0.5 * np.sqrt(1.2 / 2), rel=1e-12)


def test_a_success_worse_than_unshaped_is_refused():
    p = plant()
    info = {"success": True, "message": "Optimization terminated",
            "max_cost": 5.8e6}
    out = not_worse_than_unshaped(p, info, 5)
    assert out["success"] is False
    assert "above the unshaped command's" in out["message"]
    assert "Optimization terminated" in out["message"]
    assert info["success"] is True            # not modified in place
    good = dict(info, max_cost=0.1)
    assert not_worse_than_unshaped(p, good, 5) is good
    failed = dict(info, success=False)
    assert not_worse_than_unshaped(p, failed, 5) is failed


def test_minimax_success_is_below_unshaped():
    p = plant()
    res = cs.minimax_design(p, num_impulses=3)
    assert res.success
    assert res.max_cost < unshaped_cost(p, p.grid(41))
