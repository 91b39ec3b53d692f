"""No designer reports success with a worst cost above the unshaped
command's (design/_certify.py), checked on the closed form of a one-mode
plant."""

import numpy as np
import pytest

import control_shapers as cs
from control_shapers.design._certify import certify_against_unshaped, unshaped_cost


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
            "max_cost": 5.8e6, "limited_by": None}
    certify_against_unshaped(p, info, 5)
    assert info["success"] is False
    assert info["limited_by"] == "worse than unshaped"
    assert "above the unshaped command's" in info["message"]
    assert "Optimization terminated" in info["message"]
    assert info["unshaped_cost"] == pytest.approx(unshaped_cost(p, p.grid(5)))
    good = {"success": True, "message": "ok", "max_cost": 0.1,
            "limited_by": None}
    certify_against_unshaped(p, good, 5)
    assert good["success"] is True and good["message"] == "ok"


def test_minimax_success_is_below_unshaped():
    p = plant()
    res = cs.minimax_design(p, num_impulses=3)
    assert res.success
    assert res.max_cost < unshaped_cost(p, p.grid(41))
