"""The residual engine on a smoother's command against expm-based
simulation (quadrature of exp(A (T_f - t)) B u(t))."""

import control as ct
import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import quad_vec

import control_shapers as cs


def _smoother():
    return cs.Smoother.from_bspline([0, 1, 3, 2, 1, 0], 1.3, degree=3) \
        * cs.ZV(4.0)


def _plant():
    return cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.2, k, 1.0), {"k": (0.5, 2.0)})


def _simulated_state(A, B, sm, tf):
    def command(t):
        # u(t) = integral_0^t w (the polynomial integrals the FIR taps
        # use, checked against quadrature in tests/shapers).
        return sm._integral_to(np.array([t]))[0]

    edges = np.concatenate([sm.breakpoints, [tf]]) if tf > sm.duration \
        else sm.breakpoints
    return sum(quad_vec(lambda t: scipy.linalg.expm(A * (tf - t)) @ B
                        * command(t), a, b, epsabs=1e-14, epsrel=1e-12)[0]
               for a, b in zip(edges[:-1], edges[1:]))


@pytest.mark.parametrize("t_final", [None, 3.0])
def test_terminal_state_matches_expm_simulation(t_final):
    sm = _smoother()
    plant = _plant()
    params = np.array([[0.5], [1.0], [2.0]])
    x = cs.terminal_state(plant, sm, params, t_final=t_final)
    engine = cs.ResidualEngine(plant, params)
    tf = sm.duration if t_final is None else t_final
    for i in range(3):
        ref = _simulated_state(engine.A[i], engine.B[i], sm, tf)
        np.testing.assert_allclose(x[i], ref, rtol=1e-10, atol=1e-12)


def test_residual_energy_from_the_simulated_state():
    sm = _smoother()
    plant = _plant()
    params = np.array([[0.6], [1.7]])
    F = cs.residual_energy(plant, sm, params)
    engine = cs.ResidualEngine(plant, params)
    for i in range(2):
        e = _simulated_state(engine.A[i], engine.B[i], sm, sm.duration) \
            - sm.dcgain() * engine.target[i]
        assert F[i] == pytest.approx(np.sqrt(0.5 * e @ engine.Q[i] @ e),
                                     rel=1e-9)


def test_state_space_plant_and_vibration():
    w = 3.0
    sys = ct.ss(ct.tf([w ** 2], [1, 2 * 0.05 * w, w ** 2]))
    sm = cs.smoother_design((0.9 * w, 1.1 * w), zeta=0.05).smoother
    x = cs.terminal_state(sys, sm, t_final=sm.duration + 0.5)
    ref = _simulated_state(np.asarray(sys.A), np.asarray(sys.B)[:, 0], sm,
                           sm.duration + 0.5)
    np.testing.assert_allclose(x, ref, rtol=1e-9, atol=1e-12)
    v = cs.mode_residual_vibration(sys, sm)
    assert v == pytest.approx(float(sm.residual_vibration(w, 0.05)),
                              rel=1e-9)
    # A smoother that cancels the mode leaves no residual energy.
    assert cs.residual_energy(sys, sm) < 0.06


def test_residual_response_takes_smoothers_and_results():
    plant = _plant()
    result = cs.smoother_design(plant)
    response = cs.residual_response([result, result.smoother, cs.ZV(1.0)],
                                    plant, num=7)
    assert response.values.shape == (3, 7)
    np.testing.assert_array_equal(response.values[0], response.values[1])
    np.testing.assert_allclose(
        response.values[1], cs.residual_energy(plant, result.smoother,
                                               plant.grid(7)), rtol=1e-12)


def test_bad_smoother_and_final_time():
    engine = cs.ResidualEngine(cs.MechanicalSystem(1.0, 0.1, 1.0, 1.0))
    with pytest.raises(TypeError, match="smoother"):
        engine.smoother_state(cs.ZV(1.0))
    with pytest.raises(ValueError, match="t_final"):
        engine.smoother_state(_smoother(), t_final=0.1)


def test_worst_residual_of_a_smoother():
    plant = _plant()
    sm = _smoother()
    value, where = cs.worst_residual(plant, sm)
    # The worst case over the box is at least every grid sample's.
    grid = plant.grid(41)
    assert value >= cs.residual_energy(plant, sm, grid).max() * (1 - 1e-9)
    assert cs.residual_energy(plant, sm, np.atleast_2d(where))[0] == \
        pytest.approx(value, rel=1e-9)
    fixed = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    f_value, f_where = cs.worst_residual(fixed, {"smoother": sm})
    assert f_where.size == 0
    assert f_value == pytest.approx(float(cs.residual_energy(fixed, sm)))


def test_smoother_state_of_a_balanced_plant_is_in_its_own_coordinates():
    # A realisation with a 1e8 spread of scales is balanced inside the
    # engine; the terminal state still comes back in the plant's own
    # coordinates, as for impulse shapers.
    T = np.diag([1e-4, 1.0, 1e4])
    A0 = np.array([[0.0, 1.0, 0.0], [-4.0, -0.4, 1.0], [0.0, 0.0, -3.0]])
    B0 = np.array([[0.0], [0.0], [3.0]])
    A, B = T @ A0 @ np.linalg.inv(T), T @ B0
    sys = ct.ss(A, B, np.eye(3), 0)
    sm = _smoother()
    x = cs.terminal_state(sys, sm)
    ref = _simulated_state(A, B, sm, sm.duration)
    np.testing.assert_allclose(np.ravel(x), np.ravel(ref), rtol=1e-8,
                               atol=1e-12 * np.abs(ref).max())
