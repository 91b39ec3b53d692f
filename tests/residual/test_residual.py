"""The closed-form engine against matrix exponentials, simulation and
finite differences."""

import control as ct
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from reference import expm_state, fd_gradient

import control_shapers as cs
from control_shapers import paper
from control_shapers.residual.engine import IntegrationEngine, ResidualEngine


def chain(num_masses=10, k=1.0, c=0.02):
    """A chain of unit masses with springs k and dampers c to the wall."""
    n = num_masses
    K = np.diag(np.full(n, 2 * k)) - np.diag(np.full(n - 1, k), 1) \
        - np.diag(np.full(n - 1, k), -1)
    K[-1, -1] = k
    C = c * K + 0.01 * np.eye(n)
    D = np.zeros(n)
    D[0] = 1.0
    return cs.MechanicalSystem(np.eye(n), C, K, D)


STEPS = ([0.4, -0.3, 0.9, 0.2], [0.0, 1.3, 2.9, 4.1])


@pytest.mark.parametrize("plant", [
    cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0),
    cs.MechanicalSystem(2.0, 0.0, 3.0, 1.5),
    chain(10),
], ids=["spring-mass-dashpot", "undamped", "20-state chain"])
@pytest.mark.parametrize("t_final", [None, 5.0])
def test_state_matches_matrix_exponential(plant, t_final):
    amps, times = STEPS
    A, B, _, _, _ = cs.residual_model(plant)
    engine = ResidualEngine(plant)
    tf = times[-1] if t_final is None else t_final
    reference = expm_state(A, B, amps, times, tf)
    np.testing.assert_allclose(engine.state(amps, times, t_final)[0],
                               reference, rtol=1e-10,
                               atol=1e-10 * np.abs(reference).max())


def test_rigid_body_plant_matches_matrix_exponential():
    plant = paper.floating_oscillator()
    engine = ResidualEngine(plant, plant.grid(5))
    # A has a defective double eigenvalue at 0 (the rigid-body mode), so
    # the plain eigendecomposition path cannot serve it.
    assert not engine._modal.any()
    amps, times = [1, -2, 2, -2, 1], [0, 1.0027, 2.1089, 3.2151, 4.2178]
    for s in range(5):
        ref = expm_state(engine.A[s], engine.B[s], amps, times, times[-1])
        np.testing.assert_allclose(engine.state(amps, times)[s], ref,
                                   rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("zeta", [1 - 1e-7, 1 - 1e-9, 1.0, 1 + 1e-7])
def test_nearly_defective_plant(zeta):
    plant = cs.MechanicalSystem(1.0, 2 * zeta, 1.0, 1.0)
    A, B, _, _, _ = cs.residual_model(plant)
    amps, times = STEPS
    reference = expm_state(A, B, amps, times, times[-1])
    state = ResidualEngine(plant).state(amps, times)[0]
    np.testing.assert_allclose(state, reference, rtol=1e-10,
                               atol=1e-10 * np.abs(reference).max())


def test_terminal_state_matches_forced_response():
    plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    sys = plant.to_ss()
    shaper = cs.Shaper([0.3, 0.5, 0.2], [0.0, 3.0, 6.25])
    dt = 0.05
    timepts = np.arange(0, 6.25 + dt / 2, dt)
    resp = cs.shaped_response(sys, shaper, timepts, return_x=True)
    closed = cs.terminal_state(plant, shaper)
    np.testing.assert_allclose(resp.states[:, -1], closed, rtol=1e-9,
                               atol=1e-12)


def test_general_step_sequence_with_negative_steps():
    plant = cs.MechanicalSystem(1.0, 0.1, 4.0, 4.0)
    A, B, Q, x_f, _ = cs.residual_model(plant)
    steps = cs.Shaper([1.0, -2.0, 2.5], [0.0, 0.7, 1.9])
    state = cs.terminal_state(plant, steps, t_final=3.0)
    np.testing.assert_allclose(
        state, expm_state(A, B, steps.amplitudes, steps.times, 3.0),
        rtol=1e-12)
    # The default target scales with the final level sum(A) = 1.5.
    e = state - 1.5 * x_f
    np.testing.assert_allclose(
        cs.residual_energy(plant, steps, t_final=3.0),
        np.sqrt(0.5 * e @ Q @ e), rtol=1e-12)


@pytest.mark.parametrize("make", [paper.spring_mass_dashpot,
                                  paper.floating_oscillator])
@pytest.mark.parametrize("t_final", [None, 7.0])
def test_gradients_match_finite_differences(make, t_final):
    plant = make()
    engine = ResidualEngine(plant, plant.grid(7))
    amps, times = [0.35, 0.45, 0.2, 0.1], [0.0, 1.9, 3.4, 5.5]
    _, da, dt = engine.energy_squared(amps, times, t_final, gradient=True)
    fa, ft = fd_gradient(engine, amps, times, t_final)
    np.testing.assert_allclose(da, fa, rtol=1e-7, atol=1e-10)
    np.testing.assert_allclose(dt, ft, rtol=1e-7, atol=1e-10)


def test_residual_energy_gradient_of_F():
    plant = paper.spring_mass_dashpot()
    shaper = cs.Shaper([0.3, 0.5, 0.2], [0.0, 3.0, 6.2])
    _F, dFa, dFt = cs.residual_energy_gradient(plant, shaper, plant.grid(5))
    h = 1e-6
    for i in range(3):
        up = cs.Shaper(shaper.amplitudes + h * np.eye(3)[i], shaper.times)
        dn = cs.Shaper(shaper.amplitudes - h * np.eye(3)[i], shaper.times)
        fd = (cs.residual_energy(plant, up, plant.grid(5))
              - cs.residual_energy(plant, dn, plant.grid(5))) / (2 * h)
        np.testing.assert_allclose(dFa[:, i], fd, rtol=1e-7)
    # The last time moves the final time too (Eq. 33).
    later = cs.Shaper(shaper.amplitudes, shaper.times + h * np.eye(3)[2])
    earlier = cs.Shaper(shaper.amplitudes, shaper.times - h * np.eye(3)[2])
    fd = (cs.residual_energy(plant, later, plant.grid(5))
          - cs.residual_energy(plant, earlier, plant.grid(5))) / (2 * h)
    np.testing.assert_allclose(dFt[:, 2], fd, rtol=1e-7)


def test_zero_residual_gradient_is_zero():
    plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    F, dFa, dFt = cs.residual_energy_gradient(plant, cs.ZV(1.0, 0.1))
    assert F < 1e-12
    assert np.all(np.isfinite(dFa)) and np.all(np.isfinite(dFt))


def test_paper_example_a_energy_formula():
    # Eq. 38: F = sqrt(1/2 m y'^2 + 1/2 k (y - 1)^2), from the state.
    plant = paper.spring_mass_dashpot()
    shaper = cs.Shaper(*paper.PRINTED["eq39"])
    k = np.array([0.7, 0.85, 1.3])
    states = cs.terminal_state(plant, shaper, k)
    expected = np.sqrt(0.5 * states[:, 1] ** 2
                       + 0.5 * k * (states[:, 0] - 1) ** 2)
    np.testing.assert_allclose(cs.residual_energy(plant, shaper, k),
                               expected, rtol=1e-12)


def test_state_space_default_weight_is_output_error_integral():
    # F^2 = 1/2 int (y - y_f)^2 dt of the free motion after the move.
    sys = ct.tf([4.0], [1, 0.4, 4.0])
    shaper = cs.Shaper([0.6, 0.4], [0.0, 1.0])
    F = cs.residual_energy(sys, shaper, Q="output")
    dt = 1e-3
    timepts = np.arange(0, 80, dt)
    resp = cs.shaped_response(sys, shaper, timepts)
    after = timepts >= 1.0
    err = resp.outputs[after] - 1.0
    integral = 0.5 * np.sum((err[1:] ** 2 + err[:-1] ** 2) / 2) * dt
    np.testing.assert_allclose(F ** 2, integral, rtol=1e-5)


def test_state_space_needs_weight_when_unstable():
    sys = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], [[0]])
    with pytest.raises(ValueError, match="stable plant; pass Q="):
        cs.residual_energy(sys, cs.Shaper([1.0], [0.0]), Q="output")
    with pytest.raises(ValueError, match="no lightly damped mode.*pass Q="):
        cs.residual_energy(sys, cs.Shaper([1.0], [0.0]))
    with pytest.raises(ValueError, match="target="):
        cs.residual_energy(sys, cs.Shaper([1.0], [0.0]), Q=np.eye(2))


def test_integration_engine_agrees():
    plant = paper.spring_mass_dashpot()
    amps, times = [0.3, 0.5, 0.2], [0.0, 3.0, 6.2]
    closed = ResidualEngine(plant, plant.grid(3))
    simulated = IntegrationEngine(plant, plant.grid(3))
    np.testing.assert_allclose(simulated.energy_squared(amps, times),
                               closed.energy_squared(amps, times), rtol=1e-7)
    _, da, dt = simulated.energy_squared(amps, times, gradient=True)
    _, ca, ct_ = closed.energy_squared(amps, times, gradient=True)
    np.testing.assert_allclose(da, ca, rtol=1e-4, atol=1e-8)
    np.testing.assert_allclose(dt, ct_, rtol=1e-4, atol=1e-8)


def test_integration_engine_stacked_samples_each_as_accurate_as_alone():
    """The samples are integrated as one system: each one's state is as
    accurate as an integration of that sample alone, over a wide box whose
    stiffest sample sets the steps."""
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.02, k, k), {"k": (0.2, 20.0)})
    params = plant.grid(25)
    amps, times = [0.3, 0.5, 0.2], [0.0, 1.1, 2.9]
    exact = ResidualEngine(plant, params).state(amps, times)
    stacked = IntegrationEngine(plant, params, rtol=1e-8, atol=1e-10)
    x = stacked.state(amps, times)
    for s in (0, 12, 24):
        alone = IntegrationEngine(plant, params[s:s + 1], rtol=1e-8,
                                  atol=1e-10).state(amps, times)[0]
        # Without the tolerances shared out, the stiffest sample's error
        # is about twice its error alone.
        assert np.abs(x[s] - exact[s]).max() <= np.abs(alone - exact[s]).max()


def test_mode_residual_vibration_matches_second_order_formula():
    plant = paper.spring_mass_dashpot()
    shaper = cs.ZVD(1.0, 0.1)
    k = np.linspace(0.7, 1.3, 7)
    V = cs.mode_residual_vibration(plant, shaper, k)
    wn = np.sqrt(k)
    zeta = 0.2 / (2 * wn)
    np.testing.assert_allclose(V, shaper.residual_vibration(wn, zeta),
                               rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="mode must be < 1"):
        cs.mode_residual_vibration(plant, shaper, k, mode=1)


@given(st.lists(st.tuples(st.floats(-2, 2), st.floats(0, 8)), min_size=1,
                max_size=5),
       st.floats(-3, 3))
def test_state_is_linear_in_the_steps(steps, scale):
    plant = cs.MechanicalSystem(1.0, 0.3, 2.0, 1.0)
    amps, times = map(np.array, zip(*steps))
    engine = ResidualEngine(plant)
    x = engine.state(amps, times, t_final=9.0)
    np.testing.assert_allclose(engine.state(scale * amps, times, 9.0),
                               scale * x, rtol=1e-9, atol=1e-12)
    parts = sum(engine.state(amps[i:i + 1], times[i:i + 1], 9.0)
                for i in range(amps.size))
    np.testing.assert_allclose(parts, x, rtol=1e-9, atol=1e-12)


def test_errors():
    plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    with pytest.raises(TypeError, match="shaper must be"):
        cs.residual_energy(plant, [1.0])
    with pytest.raises(ct.ControlArgument, match="params are only"):
        cs.residual_energy(plant, cs.ZV(1.0), params=[1.0])
    with pytest.raises(ValueError, match="t_final must be >="):
        cs.residual_energy(plant, cs.ZV(1.0), t_final=1.0)
    with pytest.raises(ct.ControlDimension, match="same nonzero length"):
        ResidualEngine(plant).state([1.0, 2.0], [0.0])
    with pytest.raises(ct.ControlMIMONotImplemented):
        cs.residual_energy(ct.tf([[[1], [1]]], [[[1, 1], [1, 2]]]),
                           cs.ZV(1.0))
    two_inputs = ct.rss(2, 1, 2, strictly_proper=True)
    with pytest.raises(ct.ControlDimension, match="one input"):
        cs.residual_energy(two_inputs, cs.ZV(1.0))


def test_mode_residual_vibration_least_damped():
    # A well-damped slow pair (a servo) and a lightly damped fast mode.
    G = ct.tf([4], [1, 3.2, 4]) * ct.tf([49], [1, 0.28, 49])
    zv = cs.ZV(7.0, 0.02)
    least = cs.mode_residual_vibration(G, zv, mode="least_damped")
    assert least == cs.mode_residual_vibration(G, zv, mode=1)
    assert least < 1e-12
    wn, zeta = 2.0, 0.8
    assert cs.mode_residual_vibration(G, zv) == pytest.approx(
        float(zv.residual_vibration(wn, zeta)), rel=1e-9)
    with pytest.raises(ValueError, match="mode"):
        cs.mode_residual_vibration(G, zv, mode="slowest")
    with pytest.raises(ValueError, match="mode"):
        cs.mode_residual_vibration(G, zv, mode=-1)
    with pytest.raises(TypeError, match="mode"):
        cs.mode_residual_vibration(G, zv, mode=True)


def test_overflowing_residual_raises_naming_the_plant():
    # An unstable pole at +5 rad/s over 1000 s: exp(5000) overflows.
    sys = ct.ss([[5.0, 0, 0], [0, -0.1, -1.0], [0, 1.0, 0]],
                [[1.0], [1.0], [0]], [[1.0, 0, 1.0]], 0)
    with pytest.raises(ValueError, match="residual energy of the plant is "
                                         "not finite"):
        cs.residual_energy(sys, cs.ZV(1.0, 0.05), Q=np.eye(3),
                           t_final=1000.0)
