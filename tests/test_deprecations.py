"""The deprecated names of issue 13: each warns and still gives the new
name's result (removed in the next release)."""

import numpy as np
import pytest

import control_shapers as cs
from control_shapers import paper
from control_shapers.bangbang import bangbang_parameterization


@pytest.fixture(scope="module")
def plant():
    return paper.spring_mass_dashpot()


def test_response_plot_alias():
    sys = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0).to_ss()
    resp = cs.shaped_response(sys, cs.ZV(1.0, 0.1))
    with pytest.warns(DeprecationWarning, match="shaped_response_plot"):
        cplt = cs.response_plot(resp)
    new = cs.shaped_response_plot(resp)
    assert isinstance(cplt, type(new))
    np.testing.assert_array_equal(cplt.lines[0, 0][0].get_ydata(),
                                  new.lines[0, 0][0].get_ydata())


def test_residual_plot_alias(plant):
    with pytest.warns(DeprecationWarning, match="residual_response_plot"):
        cplt = cs.residual_plot(cs.ZV(1.0, 0.1), plant)
    new = cs.residual_response_plot(cs.ZV(1.0, 0.1), plant)
    np.testing.assert_array_equal(cplt.lines.flat[0][0].get_ydata(),
                                  new.lines.flat[0][0].get_ydata())


def test_engine_energy_alias(plant):
    engine = cs.ResidualEngine(plant, plant.grid(5))
    zv = cs.ZV(0.9, 0.1)
    with pytest.warns(DeprecationWarning, match="energy_squared"):
        J, dJa, dJt = engine.energy(zv.amplitudes, zv.times, gradient=True)
    new = engine.energy_squared(zv.amplitudes, zv.times, gradient=True)
    for old, ref in zip((J, dJa, dJt), new):
        np.testing.assert_array_equal(old, ref)
    np.testing.assert_allclose(np.sqrt(J), cs.residual_energy(
        plant, zv, plant.grid(5)), rtol=1e-12)


def test_parameterization_energy_alias():
    param = bangbang_parameterization(3)
    plant = paper.floating_oscillator()
    engine = cs.ResidualEngine(plant, plant.grid(3))
    x = np.array([1.0, 2.1, 3.2, 4.2])[:param.nvars]
    with pytest.warns(DeprecationWarning, match="energy_squared"):
        old = param.energy(engine, x)
    np.testing.assert_array_equal(old, param.energy_squared(engine, x))


def test_monte_carlo_n_alias(plant):
    with pytest.warns(DeprecationWarning, match="num="):
        old = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), n=64, seed=0)
    new = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=64, seed=0)
    assert old.nsamples == 64
    np.testing.assert_array_equal(old.costs, new.costs)


def test_minimax_method_argument(plant):
    with pytest.warns(DeprecationWarning, match="SLSQP is the only"):
        old = cs.minimax_design(plant, grid=5, refine=False, method="SLSQP")
    new = cs.minimax_design(plant, grid=5, refine=False)
    assert old.shaper.allclose(new.shaper)
    with pytest.raises(ValueError, match="method must be 'SLSQP'"):
        cs.minimax_design(plant, method="trust-constr")


def test_paper_worst_residual_alias(plant):
    zvd = cs.ZVD(1.0, 0.1)
    with pytest.warns(DeprecationWarning, match="control_shapers.worst_resid"):
        value = paper.worst_residual(plant, zvd)
    assert value == cs.worst_residual(plant, zvd)[0]
    assert "worst_residual" not in paper.__all__
