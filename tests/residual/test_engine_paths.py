"""Every evaluation path of the residual engine against matrix exponentials.

The engine splits the samples of a plant between three paths (its
``paths`` attribute): independent second-order modes with closed forms
(``'second_order'``: classically damped mechanical systems, rigid-body
modes included), an eigendecomposition of ``A`` (``'modal'``) and the
matrix exponential of the augmented Van Loan matrix (``'expm'``).  Each path is checked
against ``scipy.linalg.expm`` to 1e-10 relative, its gradients against
finite differences, and chunked evaluation against one engine.
"""

import control as ct
import numpy as np
import pytest
import scipy.linalg
from reference import expm_state, fd_gradient

import control_shapers as cs
from control_shapers import paper
from control_shapers.plants._matrices import _smallest_eigenvalue
from control_shapers.residual import engine as engine_module
from control_shapers.residual.engine import ResidualEngine, _mode_responses

STEPS = ([0.4, -0.3, 0.9, 0.2], [0.0, 1.3, 2.9, 4.1])


def expm_exp_b(A, B, tau):
    """Reference ``exp(A tau) B``."""
    return scipy.linalg.expm(A * tau) @ B


def check_against_expm(engine, amps, times, t_final=None, rtol=1e-10):
    tf = times[-1] if t_final is None else t_final
    states = engine.state(amps, times, t_final)
    for s in range(engine.nsamples):
        ref = expm_state(engine.A[s], engine.B[s], amps, times, tf)
        np.testing.assert_allclose(states[s], ref, rtol=rtol,
                                   atol=rtol * np.abs(ref).max())
    # exp(A tau) B, used by the gradients.
    tau = tf - np.asarray(times, float)
    _, expb = engine._gamma(tau)
    for s in range(engine.nsamples):
        for j, t in enumerate(tau):
            ref = expm_exp_b(engine.A[s], engine.B[s], t)
            np.testing.assert_allclose(expb[s, j], ref, rtol=rtol,
                                       atol=rtol * max(np.abs(ref).max(),
                                                       1e-300))


def check_gradients(engine, t_final=None):
    amps, times = [0.35, 0.45, 0.2, 0.1], [0.0, 1.9, 3.4, 5.5]
    _, da, dt = engine.energy_squared(amps, times, t_final, gradient=True)
    fa, ft = fd_gradient(engine, amps, times, t_final)
    scale = max(np.abs(fa).max(), np.abs(ft).max())
    np.testing.assert_allclose(da, fa, rtol=1e-6, atol=1e-8 * scale)
    np.testing.assert_allclose(dt, ft, rtol=1e-6, atol=1e-8 * scale)


def chain(num_masses, k=1.0, alpha=0.01, beta=0.02, masses=None):
    """Chain of masses with springs k (first one to the wall) and Rayleigh
    damping ``C = alpha M + beta K`` (classical)."""
    n = num_masses
    K = np.diag(np.full(n, 2 * k)) - np.diag(np.full(n - 1, k), 1) \
        - np.diag(np.full(n - 1, k), -1)
    K[-1, -1] = k
    M = np.eye(n) if masses is None else np.diag(masses)
    D = np.zeros(n)
    D[0] = 1.0
    return cs.MechanicalSystem(M, alpha * M + beta * K, K, D)


# -- the scalar mode responses -------------------------------------------------
def test_mode_responses_against_expm():
    # Underdamped, overdamped, critical, nearly critical, rigid, nearly
    # rigid, negative damping and stiffness, tiny and long delays; both
    # sides of every switch between formulas (|z| = 1, close roots).
    cases = []
    for w2 in [0.0, 1e-300, 1e-12, 1e-6, 0.25, 1.0, 4.0, 100.0, -1e-3, -2.0]:
        for c in [0.0, 1e-9, 0.2, 1.0, 2.0, 2 + 1e-8, 2 - 1e-8, 5.0, 50.0,
                  400.0, -0.3]:
            for tau in [0.0, 1e-9, 1e-3, 0.3, 0.999, 1.0, 1.001, 3.1, 10.0,
                        40.0]:
                cases.append((w2, c, tau))
    for wn in [0.01, 1.0, 30.0]:
        for dz in [0, 1e-12, -1e-12, 1e-6, -1e-6, 0.2, -0.2]:
            for tau in [0.01, 0.5, 2.0, 30.0]:
                cases.append((wn ** 2, 2 * wn * (1 + dz), tau))
    w2, c, tau = map(np.array, zip(*cases))
    g, h, hp = _mode_responses(w2, c, tau)
    for i, (a, b, t) in enumerate(cases):
        E = scipy.linalg.expm(np.array([[0, 1, 0], [-a, -b, 1],
                                        [0, 0, 0]]) * t)
        ref = np.array([E[0, 2], E[1, 2], E[1, 1]])
        got = np.array([g[i], h[i], hp[i]])
        np.testing.assert_allclose(got, ref, rtol=1e-10,
                                   atol=1e-10 * np.abs(ref).max(),
                                   err_msg=f"w2={a}, c={b}, tau={t}")


# -- second-order modal path ---------------------------------------------------
@pytest.mark.parametrize("zeta", [0.0, 0.1, 0.7, 1 - 1e-9, 1 - 1e-7, 1.0,
                                  1 + 1e-7, 1.5, 20.0],
                         ids=lambda z: f"zeta={z!r}")
@pytest.mark.parametrize("t_final", [None, 6.0])
def test_two_state_plants(zeta, t_final):
    plant = cs.MechanicalSystem(1.0, 2 * zeta * 1.3, 1.69, 1.69)
    engine = ResidualEngine(plant)
    assert set(engine.paths) == {"second_order"}
    check_against_expm(engine, *STEPS, t_final)


def test_two_state_batch_of_damping_ratios():
    zeta = np.array([0.05, 0.999999, 1.0, 1.000001, 3.0])
    plant = cs.MechanicalSystem(2.0, 2 * zeta * 2.0, 2.0, 1.0)
    engine = ResidualEngine(plant)
    assert set(engine.paths) == {"second_order"}
    check_against_expm(engine, *STEPS)
    check_gradients(engine)
    check_gradients(engine, t_final=7.0)


def test_single_rigid_mass():
    # y'' = u: a defective double eigenvalue 0 of A, no defect here.
    plant = cs.MechanicalSystem(1.0, 0.0, 0.0, 1.0, target=[1.0],
                                virtual_spring=1.0)
    engine = ResidualEngine(plant)
    assert set(engine.paths) == {"second_order"}
    amps, times = [1.0, -2.0, 1.0], [0.0, 1.0, 2.0]
    check_against_expm(engine, amps, times)
    np.testing.assert_allclose(engine.state(amps, times)[0], [1.0, 0.0],
                               atol=1e-14)


@pytest.mark.parametrize("t_final", [None, 7.0])
def test_floating_oscillator_uses_second_order_path(t_final):
    plant = paper.floating_oscillator()
    engine = ResidualEngine(plant, plant.grid(5))
    assert set(engine.paths) == {"second_order"} and "expm" not in engine.paths
    amps, times = [1, -2, 2, -2, 1], [0, 1.0027, 2.1089, 3.2151, 4.2178]
    check_against_expm(engine, amps, times, t_final)
    check_gradients(engine, t_final)


@pytest.mark.parametrize("masses", [None, np.linspace(1.0, 2.0, 10)],
                         ids=["unit masses", "unequal masses"])
def test_twenty_state_chain_with_classical_damping(masses):
    # Unequal masses make M^-1 K non-symmetric (general eig of the modes).
    plant = chain(10, masses=masses)
    engine = ResidualEngine(plant)
    assert set(engine.paths) == {"second_order"}
    check_against_expm(engine, *STEPS)
    check_against_expm(engine, *STEPS, t_final=6.0)
    check_gradients(engine)


def test_non_classical_damping_uses_eig_path():
    # A damper on the first mass only: Phi^T C Phi is not diagonal.
    plant = chain(10)
    C = np.zeros((10, 10))
    C[0, 0] = 0.3
    plant = cs.MechanicalSystem(plant.M, C, plant.K, plant.D)
    engine = ResidualEngine(plant)
    assert "second_order" not in engine.paths and set(engine.paths) == {"modal"}
    check_against_expm(engine, *STEPS)
    check_gradients(engine)


def three_masses(c, g):
    """Three unit masses in a row, springs 1 between them, a spring g from
    mass 3 to the wall and a damper c between masses 1 and 2 (stacked)."""
    c, g = np.broadcast_arrays(np.asarray(c, float), np.asarray(g, float))
    Kc = np.array([[1.0, -1, 0], [-1, 2, -1], [0, -1, 1]])
    Cc = np.array([[1.0, -1, 0], [-1, 1, 0], [0, 0, 0]])
    K = Kc + g[:, None, None] * np.diag([0.0, 0, 1])
    C = c[:, None, None] * Cc
    return cs.MechanicalSystem(np.eye(3), C, K, [1.0, 0, 0],
                               target=[1.0, 1, 1], virtual_spring=[1.0, 0, 0])


def test_mixed_paths_in_one_batch():
    # (c, g) = (0, 0): rigid and undamped (second-order path);
    # (0.2, 0.5): non-classical, no rigid mode (eig path);
    # (0.2, 0): non-classical with a rigid mode, A defective (expm);
    # (0, 0.5): undamped, no rigid mode (second-order path).
    plant = three_masses([0.0, 0.2, 0.2, 0.0], [0.0, 0.5, 0.0, 0.5])
    engine = ResidualEngine(plant)
    assert engine.paths.tolist() == ["second_order", "modal", "expm",
                                     "second_order"]
    check_against_expm(engine, *STEPS)
    check_against_expm(engine, *STEPS, t_final=5.0)
    check_gradients(engine)
    check_gradients(engine, t_final=6.5)
    # The same samples one at a time give the same numbers.
    together = engine.state(*STEPS)
    for s, (c, g) in enumerate([(0.0, 0.0), (0.2, 0.5), (0.2, 0.0),
                                (0.0, 0.5)]):
        alone = ResidualEngine(three_masses([c], [g])).state(*STEPS)[0]
        np.testing.assert_allclose(together[s], alone, rtol=1e-13,
                                   atol=1e-15)


def test_state_space_plant_uses_first_order_paths():
    # A transfer function realisation is not in [y, y'] coordinates.
    sys = ct.tf([4.0], [1, 0.4, 4.0])
    engine = ResidualEngine(sys)
    assert "second_order" not in engine.paths and set(engine.paths) == {"modal"}
    check_against_expm(engine, *STEPS)
    # A double integrator with the state [y', y]: A is defective, so the
    # matrix exponential fallback.
    rigid = ct.ss([[0, 0], [1, 0]], [[1], [0]], [[0, 1]], [[0]])
    engine = ResidualEngine(rigid, Q=np.eye(2), target=[0, 1])
    assert set(engine.paths) == {"expm"}
    check_against_expm(engine, *STEPS)
    check_gradients(engine)
    # In [y, y'] coordinates the same plant is one rigid mode.
    swapped = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], [[0]])
    engine = ResidualEngine(swapped, Q=np.eye(2), target=[1, 0])
    assert set(engine.paths) == {"second_order"}
    check_against_expm(engine, *STEPS)


# -- chunks --------------------------------------------------------------------
@pytest.mark.parametrize("make", [paper.spring_mass_dashpot,
                                  paper.floating_oscillator])
def test_chunked_evaluation_equals_one_engine(make, monkeypatch):
    plant = make()
    params = plant.samples(1024, seed=1)
    shaper = cs.Shaper([0.35, 0.45, 0.2], [0.0, 2.9, 6.1])
    engine = ResidualEngine(plant, params)
    F = engine.residual_energy(shaper.amplitudes, shaper.times)
    x = engine.state(shaper.amplitudes, shaper.times, 7.0)
    _J, dJa, dJt = engine.energy_squared(shaper.amplitudes, shaper.times,
                                gradient=True)
    monkeypatch.setattr(engine_module, "_CHUNK", 100)
    monkeypatch.setattr(engine_module, "_CHUNK_ELEMENTS", 100 * 16)
    fresh = make()   # an empty model cache
    np.testing.assert_allclose(cs.residual_energy(fresh, shaper, params), F,
                               rtol=1e-14, atol=1e-16)
    np.testing.assert_allclose(
        cs.terminal_state(fresh, shaper, params, t_final=7.0), x,
        rtol=1e-14, atol=1e-16)
    Fg, dFa, dFt = cs.residual_energy_gradient(fresh, shaper, params)
    np.testing.assert_allclose(Fg, F, rtol=1e-14, atol=1e-16)
    scale = np.divide(0.5, F, out=np.zeros_like(F), where=F > 0)[:, None]
    np.testing.assert_allclose(dFa, scale * dJa, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(dFt, scale * dJt, rtol=1e-12, atol=1e-15)
    # Chunks bypass the model cache (it would hold every chunk).
    assert not fresh._model_cache


# -- plant validation shortcuts ------------------------------------------------
def test_closed_form_smallest_eigenvalue():
    rng = np.random.default_rng(3)
    for n in (1, 2, 3):
        S = rng.normal(size=(200, n, n))
        S = S + np.swapaxes(S, 1, 2)
        np.testing.assert_allclose(_smallest_eigenvalue(S),
                                   np.linalg.eigvalsh(S)[:, 0], rtol=1e-12,
                                   atol=1e-12)


def test_stacked_validation_errors_unchanged():
    k = np.array([1.0, 0.5, -0.1])
    K = np.stack([np.stack([k, -k], -1), np.stack([-k, k], -1)], -2)
    with pytest.raises(ValueError, match="K is singular"):
        cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K, [1.0, 0.0])
    with pytest.raises(ValueError, match="K \\+ virtual_spring must be "
                       "positive definite"):
        cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K, [1.0, 0.0],
                            target=[1, 1], virtual_spring=[1.0, 0.0])
    M = np.stack([np.eye(2), [[1.0, 2.0], [2.0, 1.0]]])
    with pytest.raises(ValueError, match="M must be positive definite"):
        cs.MechanicalSystem(M, np.zeros((2, 2)), np.eye(2), [1.0, 0.0])
    with pytest.raises(ValueError, match="M must be symmetric"):
        cs.MechanicalSystem([[1.0, 0.1], [0.0, 1.0]], np.zeros((2, 2)),
                            np.eye(2), [1.0, 0.0])
    with pytest.raises(ValueError, match="M must be positive definite"):
        cs.MechanicalSystem(np.array([1.0, -1.0]), 0.1, 1.0, 1.0)


def test_state_matrices_with_shared_and_stacked_mass():
    # One factorisation of a shared M equals a solve per sample.
    rng = np.random.default_rng(4)
    M = np.array([[2.0, 0.3, 0], [0.3, 1.5, 0.2], [0, 0.2, 1.0]])
    K = np.array([np.diag(rng.uniform(1, 2, 3)) for _ in range(5)])
    plant = cs.MechanicalSystem(M, 0.1 * K, K, [1.0, 0.0, 0.5])
    stacked = cs.MechanicalSystem(np.broadcast_to(M, (5, 3, 3)), 0.1 * K, K,
                                  [1.0, 0.0, 0.5])
    A1, B1 = plant._state_matrices()
    A2, B2 = stacked._state_matrices()
    np.testing.assert_allclose(A1, A2, rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(B1, B2, rtol=1e-14, atol=1e-15)
    x1 = cs.residual_model(plant)[3]
    x2 = cs.residual_model(stacked)[3]
    np.testing.assert_allclose(x1, x2, rtol=1e-14, atol=1e-15)
