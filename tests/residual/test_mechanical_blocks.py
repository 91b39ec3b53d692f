"""The engine's mechanical-block path.

A :class:`MechanicalSystem` reaches the engine as its blocks ``(M, C, K,
D, R, y_f)``: the modes come from ``M^-1/2 K M^-1/2`` and the energy is
weighed block by block, without the 2n x 2n ``A`` and ``Q``.  Every case
is checked against the public ``residual_model`` tuple (formed the other
way) and the matrix exponential, for shared unit, diagonal and full mass
matrices and stacked ones.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import expm_state

import control_shapers as cs
from control_shapers.residual import engine as engine_module
from control_shapers.residual.engine import ResidualEngine

STEPS = ([0.4, -0.3, 0.9, 0.2], [0.0, 1.3, 2.9, 4.1])


def reference_energy(plant, amps, times):
    """F**2 per sample from residual_model's A, B, Q, x_f and expm."""
    A, B, Q, x_f, scaled = cs.residual_model(plant)
    if A.ndim == 2:
        A, B, Q, x_f = (a[np.newaxis] for a in (A, B, Q, x_f))
    level = np.sum(amps) if scaled else 1.0
    out = []
    for s in range(A.shape[0]):
        e = expm_state(A[s], B[s], amps, times, times[-1]) - level * x_f[s]
        out.append(0.5 * e @ Q[s] @ e)
    return np.array(out)


def spd(rng, n, scale=1.0):
    X = rng.standard_normal((n, n))
    return scale * (X @ X.T + n * np.eye(n))


def chain_blocks(n, k):
    K = np.diag(np.full(n, 2.0)) - np.diag(np.ones(n - 1), 1) \
        - np.diag(np.ones(n - 1), -1)
    K[-1, -1] = 1.0
    return np.asarray(k, float)[..., None, None] * K


@pytest.mark.parametrize("mass", ["unit", "diagonal", "full", "stacked"])
def test_mass_matrices_agree_with_state_space_route(mass):
    rng = np.random.default_rng(3)
    n, N = 6, 40           # N (2n)^2 above the engine's small-Q size
    K = chain_blocks(n, np.linspace(0.8, 1.2, N))
    M = {"unit": np.eye(n), "diagonal": np.diag(rng.uniform(0.5, 2.0, n)),
         "full": spd(rng, n, 0.2),
         "stacked": np.stack([spd(rng, n, 0.2) for _ in range(N)])}[mass]
    C = 0.05 * M + 0.02 * K              # Rayleigh: classical
    D = rng.standard_normal(n)
    plant = cs.MechanicalSystem(M, C, K, D)
    engine = ResidualEngine(plant)
    assert set(engine.paths) == {"second_order"}
    J = engine.energy_squared(*STEPS)
    np.testing.assert_allclose(J, reference_energy(plant, *STEPS),
                               rtol=1e-9, atol=1e-14)
    # The 2n x 2n matrices were not formed for the evaluation.
    assert N * (2 * n) ** 2 > engine_module._SMALL_Q
    assert engine._models._tuple is None


def test_non_classical_and_non_symmetric_samples():
    rng = np.random.default_rng(4)
    n = 4
    K = chain_blocks(n, [1.0, 1.1])
    C = np.zeros((2, n, n))
    C[:, 0, 0] = 0.3                      # a damper on the first mass only
    plant = cs.MechanicalSystem(np.diag([1.0, 2, 1, 3]), C, K, np.eye(n)[0])
    engine = ResidualEngine(plant)
    assert "second_order" not in engine.paths and set(engine.paths) == {"modal"}
    np.testing.assert_allclose(engine.energy_squared(*STEPS),
                               reference_energy(plant, *STEPS), rtol=1e-9)
    # A stiffness symmetric only to 1e-9 (accepted by MechanicalSystem)
    # takes the state-space route.
    Kn = spd(rng, n) + np.triu(np.ones((n, n)), 1) * 1e-9
    plant = cs.MechanicalSystem(np.eye(n), 0.01 * np.eye(n), Kn,
                                np.eye(n)[1])
    engine = ResidualEngine(plant)
    np.testing.assert_allclose(engine.energy_squared(*STEPS),
                               reference_energy(plant, *STEPS), rtol=1e-9)


def test_residual_models_read_as_the_tuple():
    def build(k):
        return cs.MechanicalSystem(np.eye(3), 0.02 * np.eye(3),
                                   chain_blocks(3, k), [1.0, 0, 0])
    plant = cs.UncertainPlant(build, {"k": (0.5, 2.0)}, vectorized=True)
    grid = plant.grid(4)
    A, B, Q, x_f, scaled = plant.residual_models(grid)
    assert scaled and A.shape == (4, 6, 6) and Q.shape == (4, 6, 6)
    for s, (k,) in enumerate(grid):
        ref = cs.residual_model(build(k))
        for got, want in zip((A[s], B[s], Q[s], x_f[s]), ref[:4]):
            np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15)
    assert not A.flags.writeable and not Q.flags.writeable


def test_plain_builder_and_cache_mixes_agree_with_vectorized():
    def build(k):
        return cs.MechanicalSystem(np.diag([1.0, 2.0]), [[0.1, 0], [0, 0.2]],
                                   chain_blocks(2, k), [1.0, 0])
    vec = cs.UncertainPlant(build, {"k": (0.5, 2.0)}, vectorized=True)
    plain = cs.UncertainPlant(lambda k: build(float(k)), {"k": (0.5, 2.0)})
    zvd = cs.ZVD(1.0, 0.05)
    grid = vec.grid(7)
    ref = cs.residual_energy(vec, zvd, grid)
    np.testing.assert_allclose(cs.residual_energy(plain, zvd, grid), ref,
                               rtol=1e-12)
    # Half the points cached, half new, out of order.
    mixed = np.concatenate([grid[::2], vec.grid(5), grid[1::2]])[::-1]
    for p in (vec, plain):
        got = cs.residual_energy(p, zvd, mixed)
        want = np.concatenate([cs.residual_energy(vec, zvd, mixed[i:i + 1])
                               for i in range(mixed.shape[0])])
        np.testing.assert_allclose(got, want, rtol=1e-12)


@settings(deadline=None, max_examples=30)
@given(n=st.integers(1, 5), seed=st.integers(0, 2 ** 16),
       alpha=st.floats(0.0, 0.5), beta=st.floats(0.0, 0.1),
       log_scale=st.floats(-3.0, 3.0), stacked_mass=st.booleans())
def test_random_classical_systems_agree(n, seed, alpha, beta, log_scale,
                                        stacked_mass):
    """Random SPD masses and stiffnesses over six decades of stiffness,
    Rayleigh damping: the block path equals the state-space route."""
    rng = np.random.default_rng(seed)
    N = 3
    K = np.stack([spd(rng, n, 10.0 ** log_scale) for _ in range(N)])
    M = np.stack([spd(rng, n, 0.1) for _ in range(N)]) if stacked_mass \
        else spd(rng, n, 0.1)
    plant = cs.MechanicalSystem(M, alpha * M + beta * K, K,
                                rng.standard_normal(n))
    amps, times = [0.5, 0.3, 0.2], [0.0, 0.37, 0.81]
    J = ResidualEngine(plant).energy_squared(amps, times)
    ref = reference_energy(plant, amps, times)
    np.testing.assert_allclose(J, ref, rtol=1e-7, atol=1e-10 * ref.max())


@pytest.mark.parametrize("n", [1, 2, 3])
def test_overflowing_modal_data_is_an_error_naming_the_point(n):
    # M = 1e-10 passes the mass check, K = 1e300: M^-1 K overflows.
    K1 = chain_blocks(n, 1.0)
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1e-10 * np.eye(n), np.zeros((n, n)),
                                      1e300 * k * K1, np.eye(n)[0]),
        {"k": (0.5, 2.0)})
    with pytest.raises(ValueError, match=r"\{'k': 0.5\} overflows"):
        cs.residual_energy(plant, cs.ZV(1.0, 0.0), plant.grid(3))


def test_coupling_of_two_slow_modes_is_not_hidden_by_a_stiff_one():
    # Two nearly equal slow modes coupled by 9e-9 through the damping,
    # next to a decoupled mode at 1e4 rad/s: the coupling is measured on
    # the pair's own scale, so the sample is not treated as classical
    # and the slow block equals the plant without the stiff mode.
    c, s = np.cos(0.7), np.sin(0.7)
    R = np.array([[c, -s], [s, c]])
    K2 = R @ np.diag([1.0, 1.0 + 1e-9]) @ R.T
    C2 = R @ np.array([[2e-3, 9e-9], [9e-9, 2e-3]]) @ R.T
    D = np.r_[R[:, 0], 0.0]
    shaper = cs.Shaper([0.5, 0.5], [0.0, 40.0])
    K3, C3 = np.zeros((3, 3)), np.zeros((3, 3))
    K3[:2, :2], K3[2, 2] = K2, 1e8
    C3[:2, :2], C3[2, 2] = C2, 200.0
    three = cs.terminal_state(cs.MechanicalSystem(np.eye(3), C3, K3, D),
                              shaper)
    two = cs.terminal_state(cs.MechanicalSystem(np.eye(2), C2, K2, D[:2]),
                            shaper)
    np.testing.assert_allclose(three[[0, 1, 3, 4]], two, rtol=0,
                               atol=1e-12)


def test_construction_errors_name_the_argument():
    with pytest.raises(ValueError, match="virtual_spring must be .* 3 "
                       "stiffnesses"):
        cs.MechanicalSystem(np.eye(3), np.zeros((3, 3)), np.eye(3),
                            [0, 0, 1], target=[1, 1, 1],
                            virtual_spring=[1, 0])
    with pytest.raises(ValueError, match="^K must be symmetric"):
        cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), [[2.0, 1], [0, 2]],
                            [1, 0])
    with pytest.raises(ValueError, match="stiffnesses over 1e12 apart"):
        cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)),
                            np.diag([1.0, 1e13]), [1, 0])


def test_system_arrays_are_read_only_so_cached_models_cannot_change():
    plant = cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)),
                                [[2.0, -1.0], [-1.0, 2.0]], [1.0, 0.0])
    for arr in (plant.M, plant.C, plant.K, plant.D, plant.virtual_spring):
        assert not arr.flags.writeable
    with pytest.raises(ValueError, match="read-only"):
        plant.K[0, 0] = 3.0


def test_equilibrium_target_with_an_ill_conditioned_mass_matrix():
    # The default target K^-1 D is solved, not taken from M^-1/2-scaled
    # modes: F agrees with the explicit target to rounding.
    rng = np.random.default_rng(2)
    for ratio in (1e2, 1e8):
        Q1, _ = np.linalg.qr(rng.normal(size=(4, 4)))
        Q2, _ = np.linalg.qr(rng.normal(size=(4, 4)))
        M = Q1 @ np.diag(np.geomspace(1, 1 / ratio, 4)) @ Q1.T
        K = Q2 @ np.diag(np.geomspace(1, 1e-3, 4)) @ Q2.T
        M, K = (M + M.T) / 2, (K + K.T) / 2
        D = rng.normal(size=4)
        zv = cs.ZV(1.0, 0.0)
        F = cs.residual_energy(cs.MechanicalSystem(M, 0 * M, K, D), zv)
        ref = cs.residual_energy(cs.MechanicalSystem(
            M, 0 * M, K, D, target=np.linalg.solve(K, D)), zv)
        np.testing.assert_allclose(F, ref, rtol=1e-12)


def test_empty_params_and_stacked_targets():
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.1, k, 1.0), {"k": (0.5, 2.0)})
    with pytest.raises(ValueError, match="at least one sample"):
        cs.residual_energy(plant, cs.ZV(1.0), np.zeros((0, 1)))
    # A stack of targets makes a stack of systems ...
    stack = cs.MechanicalSystem(1.0, 0.1, 1.0, 1.0, target=[1.0, 2.0, 3.0])
    assert stack.batch_size == 3
    assert cs.residual_energy(stack, cs.ZV(1.0, 0.1)).shape == (3,)
    # ... of one length with the other stacked blocks.
    with pytest.raises(ValueError, match="target must have one batch"):
        cs.MechanicalSystem([1.0, 2.0], 0.1, 1.0, 1.0,
                            target=[1.0, 2.0, 3.0])


def test_damping_whose_square_overflows_is_an_error():
    with pytest.raises(ValueError, match="overflows"):
        cs.terminal_state(cs.MechanicalSystem(1.0, 1e155, 1e158, 1e158),
                          cs.ZV(1.0, 0.0))
    x = cs.terminal_state(cs.MechanicalSystem(1.0, 1e154, 1e158, 1e158),
                          cs.ZV(1.0, 0.0))
    np.testing.assert_allclose(x, [0.5, 0.0], atol=1e-12)


def test_definiteness_floors_are_relative_to_the_scale():
    # A nano-resonator (kg, N/m) is the unit-scaled system times 1e-15:
    # its energy scales by 1e-15, so F by sqrt(1e-15).
    zv = cs.ZV(1e3 * 1.1, 0.001)
    nano = cs.MechanicalSystem(1e-15, 2e-17, 1e-9, 1e-9)
    unit = cs.MechanicalSystem(1.0, 2e-2, 1e6, 1e6)
    np.testing.assert_allclose(cs.residual_energy(nano, zv) * 10 ** 7.5,
                               cs.residual_energy(unit, zv), rtol=1e-9)
