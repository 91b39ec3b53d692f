"""Plants, their residual weights and the uncertain box."""

import control as ct
import numpy as np
import pytest

import control_shapers as cs
from control_shapers import paper


def test_mechanical_system_state_space():
    M = np.diag([2.0, 1.0])
    C = np.array([[0.3, -0.1], [-0.1, 0.1]])
    K = np.array([[3.0, -1.0], [-1.0, 1.0]])
    sys = cs.MechanicalSystem(M, C, K, [1.0, 0.0], name="two").to_ss()
    assert sys.name == "two" and sys.nstates == 4 and sys.noutputs == 2
    Minv = np.linalg.inv(M)
    np.testing.assert_allclose(sys.A[2:, :2], -Minv @ K)
    np.testing.assert_allclose(sys.A[2:, 2:], -Minv @ C)
    np.testing.assert_allclose(sys.B[2:, 0], Minv @ [1.0, 0.0])
    # The static gain is the default target K^-1 D.
    np.testing.assert_allclose(ct.dcgain(sys).ravel(),
                               np.linalg.solve(K, [1.0, 0.0]))


def test_energy_is_kinetic_plus_potential_plus_virtual_spring():
    plant = cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)),
                                [[1, -1], [-1, 1]], [1, 0], target=[1, 1],
                                virtual_spring=[1, 0])
    _A, _B, Q, x_f, scaled = cs.residual_model(plant)
    assert not scaled
    np.testing.assert_allclose(x_f, [1, 1, 0, 0])
    y, v = np.array([0.2, 0.5]), np.array([0.3, -0.1])
    e = np.concatenate([y, v]) - x_f
    K = np.array([[1, -1], [-1, 1]])
    expected = (0.5 * v @ v + 0.5 * (y - 1) @ K @ (y - 1)
                + 0.5 * (y[0] - 1) ** 2)
    np.testing.assert_allclose(0.5 * e @ Q @ e, expected)


def test_stacked_systems_equal_single_ones():
    k = np.array([0.7, 1.0, 1.3])
    stack = cs.MechanicalSystem(1.0, 0.2, k, k)
    assert stack.batch_size == 3
    A, B, Q, x_f, _ = cs.residual_model(stack)
    for i, ki in enumerate(k):
        single = cs.residual_model(cs.MechanicalSystem(1.0, 0.2, ki, ki))
        for got, want in zip((A[i], B[i], Q[i], x_f[i]), single[:4]):
            np.testing.assert_allclose(got, want)
    with pytest.raises(ValueError, match="single system"):
        stack.to_ss()


def test_mechanical_system_errors():
    with pytest.raises(ValueError, match="K is singular.*target="):
        cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), [[1, -1], [-1, 1]],
                            [1, 0])
    with pytest.raises(ValueError, match="K \\+ virtual_spring must be "
                       "positive definite"):
        cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), [[1, -1], [-1, 1]],
                            [1, 0], target=[1, 1])
    with pytest.raises(ValueError, match="M must be positive definite"):
        cs.MechanicalSystem(-1.0, 0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="M must be symmetric"):
        cs.MechanicalSystem([[1, 1], [0, 1]], np.zeros((2, 2)), np.eye(2),
                            [1, 0])
    with pytest.raises(ct.ControlDimension, match="C must be 2x2"):
        cs.MechanicalSystem(np.eye(2), np.zeros((3, 3)), np.eye(2), [1, 0])
    with pytest.raises(ct.ControlDimension, match="D must have 2 entries"):
        cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), np.eye(2), [1, 0, 0])
    with pytest.raises(ValueError, match="K must be finite"):
        cs.MechanicalSystem(1.0, 0.0, np.nan, 1.0)
    for i, name in enumerate("MCKD"):
        args = [1.0, 0.0, 1.0, 1.0]
        args[i] = []
        with pytest.raises(ValueError, match=f"{name} must not be empty"):
            cs.MechanicalSystem(*args)
    with pytest.raises(ct.ControlDimension, match="one batch length"):
        cs.MechanicalSystem([1.0, 2.0], 0.0, [1.0, 2.0, 3.0], 1.0)


def test_uncertain_plant_grid_and_samples():
    plant = cs.UncertainPlant(
        lambda k, c: cs.MechanicalSystem(1.0, c, k, k),
        {"k": (0.7, 1.3), "c": (0.1, 0.3)})
    np.testing.assert_allclose(plant.nominal, [1.0, 0.2])
    grid = plant.grid((3, 2))
    assert grid.shape == (6, 2)
    np.testing.assert_allclose(np.unique(grid[:, 0]), [0.7, 1.0, 1.3])
    np.testing.assert_allclose(plant.grid((3, 1))[:, 1], 0.2)
    assert plant.grid().shape == (41 ** 2, 2)
    for method in ("sobol", "halton", "random"):
        s = plant.samples(64, method=method, seed=1)
        assert s.shape == (64, 2)
        assert np.all((s >= plant.lower) & (s <= plant.upper))
        np.testing.assert_array_equal(s, plant.samples(64, method=method,
                                                       seed=1))
    as_dict = plant.as_params({"k": [0.8, 0.9], "c": 0.2})
    np.testing.assert_allclose(as_dict, [[0.8, 0.2], [0.9, 0.2]])


def test_default_grid_follows_package_default():
    plant = paper.spring_mass_dashpot()
    ct.set_defaults("shapers", grid=5)
    assert plant.grid().shape == (5, 1)
    cs.reset_defaults()
    assert plant.grid().shape == (41, 1)


def test_gaussian_weight_is_eq_17():
    cov = np.array([[0.004, 0.0004], [0.0004, 0.0004]])
    plant = cs.UncertainPlant(
        lambda k, c: cs.MechanicalSystem(1.0, c, k, k),
        {"k": (0.7, 1.3), "c": (0.1, 0.3)}, distribution=cs.Gaussian(cov))
    p = np.array([[0.8, 0.25], [1.0, 0.2]])
    d = p - plant.nominal
    expected = np.exp(-np.einsum("ni,ij,nj->n", d, np.linalg.inv(cov), d))
    np.testing.assert_allclose(plant.weights(p), expected)
    assert plant.weights(p)[1] == 1.0
    draws = plant.samples(4000, method="gaussian", seed=0)
    assert np.all((draws >= plant.lower) & (draws <= plant.upper))
    # Eq. 17's weight is the density of N(p_nom, cov / 2).
    np.testing.assert_allclose(np.cov(draws.T), cov / 2, rtol=0.1,
                               atol=1e-5)


def test_uncertain_plant_errors():
    build = lambda k: cs.MechanicalSystem(1.0, 0.2, k, k)  # noqa: E731
    with pytest.raises(ValueError, match="lower < upper"):
        cs.UncertainPlant(build, {"k": (1.3, 0.7)})
    with pytest.raises(ValueError, match="lower < upper"):
        cs.UncertainPlant(build, {"k": (np.nan, 0.7)})
    with pytest.raises(ValueError, match="outside its bounds"):
        cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"k": 2.0})
    with pytest.raises(ValueError, match="exactly the parameters"):
        cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"m": 1.0})
    with pytest.raises(TypeError, match="callable"):
        cs.UncertainPlant(None, {"k": (0.7, 1.3)})
    with pytest.raises(TypeError, match="non-empty dict"):
        cs.UncertainPlant(build, [])
    with pytest.raises(TypeError, match="distribution must be"):
        cs.UncertainPlant(build, {"k": (0.7, 1.3)}, distribution="normal")
    plant = cs.UncertainPlant(build, {"k": (0.7, 1.3)})
    with pytest.raises(ValueError, match="method must be"):
        plant.samples(3, method="grid")
    with pytest.raises(ValueError, match="needs a Gaussian"):
        plant.samples(3, method="gaussian")
    with pytest.raises(ct.ControlDimension, match="shape \\(N, 1\\)"):
        plant.as_params(np.ones((3, 2)))
    with pytest.raises(ValueError, match="symmetric positive definite"):
        cs.UncertainPlant(build, {"k": (0.7, 1.3)},
                          distribution=cs.Gaussian(-1.0))


def test_vectorized_build_must_return_mechanical_system():
    plant = cs.UncertainPlant(lambda k: ct.tf([1], [1, 0.1, 1]),
                              {"k": (0.7, 1.3)}, vectorized=True)
    with pytest.raises(TypeError, match="vectorized build must return"):
        plant.residual_models(plant.grid(3))


def test_transfer_function_plants():
    plant = cs.UncertainPlant(
        lambda wn: ct.tf([wn ** 2], [1, 0.2 * wn, wn ** 2]),
        {"wn": (0.8, 1.2)})
    A, _B, _Q, _x_f, scaled = plant.residual_models(plant.grid(3))
    assert A.shape == (3, 2, 2) and scaled
    # Observability Gramian: A^T Q + Q A + C^T C = 0.
    sys = ct.ss(ct.tf([1.0], [1, 0.2, 1.0]))
    Q1 = cs.residual_model(sys, Q="output")[2]
    C = sys.C
    np.testing.assert_allclose(sys.A.T @ Q1 + Q1 @ sys.A, -C.T @ C,
                               atol=1e-12)


def test_gaussian_mean_must_be_inside_the_box():
    build = lambda k: cs.MechanicalSystem(1.0, 0.2, k, k)  # noqa: E731
    with pytest.raises(ValueError, match="mean must lie inside"):
        cs.UncertainPlant(build, {"k": (0.7, 1.3)},
                          distribution=cs.Gaussian(1e-4, mean={"k": 5.0}))
    with pytest.raises(ct.ControlArgument, match="Q is for state-space"):
        cs.UncertainPlant(build, {"k": (0.7, 1.3)}, Q=np.eye(2),
                          vectorized=True)
