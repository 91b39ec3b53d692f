"""The minimax designer on the paper's Example A and beyond."""

import warnings

import control as ct
import numpy as np
import pytest

import control_shapers as cs
from control_shapers import paper
from control_shapers.design.minimax import _parameter_grid
from control_shapers.plants._matrices import _independent_rows


@pytest.fixture(scope="module")
def plant():
    return paper.spring_mass_dashpot()


def worst(plant, shaper):
    return cs.worst_case(plant,
                         lambda p: cs.residual_energy(plant, shaper, p))[0]


@pytest.fixture(scope="module")
def eq41(plant):
    return cs.minimax_design(plant)


@pytest.fixture(scope="module")
def eq43(plant):
    return cs.minimax_design(plant, zero_at_nominal=True)


def test_eq39_and_eq40_initial_guesses():
    amps, times = paper.PRINTED["eq39"]
    zv = cs.TimeDelayFilter(1.0, 0.1)
    np.testing.assert_allclose(zv.amplitudes, amps, atol=5e-5)
    np.testing.assert_allclose(zv.times, times, atol=5e-5)
    robust = zv.cascade(2)
    amps, times = paper.PRINTED["eq40"]
    np.testing.assert_allclose(robust.amplitudes[:2], amps[:2], atol=5e-5)
    np.testing.assert_allclose(robust.times, times, atol=5e-5)
    # The printed last amplitude 0.1788 is a misprint: the exact cascade
    # gives 0.1778, and the printed amplitudes sum to 1.0009.
    assert round(robust.amplitudes[2], 4) == 0.1778
    assert abs(sum(amps) - 1) > 5e-4


def test_default_initial_guess_is_the_cascade(eq41, eq43):
    assert eq41.initial.allclose(cs.TimeDelayFilter(1.0, 0.1, order=2))
    assert eq43.initial.allclose(cs.TimeDelayFilter(1.0, 0.1, order=3))


def test_eq41_minimax(plant, eq41):
    assert eq41.success
    shaper = eq41.shaper
    printed = cs.Shaper(*paper.PRINTED["eq41"])
    # Same amplitudes as the paper to about 1e-4, same first delay to
    # 2e-3 s, but the second delay is near 6.34 s, not 6.2060 s ...
    np.testing.assert_allclose(shaper.amplitudes, printed.amplitudes,
                               atol=3e-4)
    assert abs(shaper.times[1] - printed.times[1]) < 2e-3
    assert abs(shaper.times[2] - 6.34) < 5e-3
    # ... and the worst case is far lower than the printed filter's.
    assert eq41.max_cost < 0.65 * worst(plant, printed)
    assert eq41.max_cost < 0.55 * worst(plant, eq41.initial)
    # The printed delay 6.2060 looks like a misprint of 6.3406: with it,
    # the printed filter is within 0.3 % of our worst case.
    fixed = cs.Shaper(printed.amplitudes, [0.0, printed.times[1], 6.3406])
    assert worst(plant, fixed) == pytest.approx(eq41.max_cost, rel=3e-3)


def test_eq41_equiripple(plant, eq41):
    # A minimax optimum levels its peaks: the residual energy reaches the
    # same worst value at both ends of the box and at an interior peak.
    k = np.linspace(0.7, 1.3, 2001)
    F = cs.residual_energy(plant, eq41.shaper, k)
    inner = np.flatnonzero((F[1:-1] > F[:-2]) & (F[1:-1] > F[2:])) + 1
    peaks = np.concatenate([[F[0]], F[inner], [F[-1]]])
    assert peaks.size == 3
    np.testing.assert_allclose(peaks, eq41.max_cost, rtol=1e-5)


def test_max_cost_is_the_true_worst_case(plant, eq41, eq43):
    k = np.linspace(0.7, 1.3, 20001)
    for result in (eq41, eq43):
        dense = cs.residual_energy(plant, result.shaper, k).max()
        assert dense <= result.max_cost * (1 + 1e-9)
        assert dense >= result.max_cost * (1 - 1e-6)
        k_worst = result.worst_params["k"]
        np.testing.assert_allclose(
            cs.residual_energy(plant, result.shaper, [k_worst])[0],
            result.max_cost, rtol=1e-12)
        np.testing.assert_allclose(
            result.costs, cs.residual_energy(plant, result.shaper,
                                             result.grid), rtol=1e-12)


@pytest.mark.parametrize("num", [3, 5, 11, 41, 81])
def test_grid_size_does_not_change_eq41(plant, eq41, num):
    # The paper: 3, 5, 11, 41 and 81 points all gave the same solution.
    # With the worst-case refinement that holds to 1e-6.
    result = cs.minimax_design(plant, grid=num)
    assert result.shaper.allclose(eq41.shaper, rtol=1e-6, atol=1e-6)


def test_eq43_zero_at_nominal(plant, eq43):
    assert eq43.success
    assert eq43.nominal_cost < 1e-10
    np.testing.assert_allclose(cs.residual_energy(plant, eq43.shaper), 0,
                               atol=1e-10)
    printed = cs.Shaper(*paper.PRINTED["eq43"])
    cascade = cs.TimeDelayFilter(1.0, 0.1, order=3)
    assert eq43.max_cost < 0.7 * worst(plant, printed)
    assert eq43.max_cost < 0.3 * worst(plant, cascade)
    assert worst(plant, printed) < worst(plant, cascade)


def test_eq43_printed_matches_three_point_grid(plant, eq43):
    # On 3 points (k = 0.7, 1, 1.3) the problem degenerates: four impulses
    # can zero the residual at all three, and the optimizer stops there.
    # That solution has the printed amplitudes (to 6e-4); the worst case
    # over the box is then 60 % above the refined design's.
    coarse = cs.minimax_design(plant, zero_at_nominal=True, grid=3,
                               refine=False)
    assert coarse.grid_max_cost < 1e-6
    # Without refinement max_cost is still the certified worst of the box.
    assert coarse.max_cost == pytest.approx(worst(plant, coarse.shaper),
                                            rel=1e-9)
    printed = cs.Shaper(*paper.PRINTED["eq43"])
    np.testing.assert_allclose(coarse.shaper.amplitudes, printed.amplitudes,
                               atol=6e-4)
    assert worst(plant, coarse.shaper) > 1.5 * eq43.max_cost
    refined = cs.minimax_design(plant, zero_at_nominal=True, grid=3)
    assert refined.refinements >= 1
    assert refined.shaper.allclose(eq43.shaper, rtol=1e-5, atol=1e-5)


@pytest.mark.slow
def test_simulation_engine_gives_same_design(plant):
    closed = cs.minimax_design(plant, grid=3, refine=False)
    simulated = cs.minimax_design(plant, grid=3, refine=False,
                                  engine="simulation")
    assert simulated.shaper.allclose(closed.shaper, rtol=1e-4, atol=1e-4)


def test_duration_bound(plant, eq41):
    assert eq41.shaper.duration <= 1.2 * eq41.initial.duration + 1e-9
    tight = cs.minimax_design(plant, max_duration=6.4)
    assert tight.shaper.duration <= 6.4 + 1e-9
    ct.set_defaults("shapers", duration_factor=1.0)
    at_guess = cs.minimax_design(plant)
    assert at_guess.shaper.duration <= at_guess.initial.duration + 1e-9
    assert at_guess.max_cost >= eq41.max_cost * (1 - 1e-9)


def test_positive_amplitudes(plant):
    result = cs.minimax_design(plant, num_impulses=5, positive=True)
    assert np.all(result.shaper.amplitudes >= -1e-10)
    assert result.shaper.amplitudes.sum() == pytest.approx(1.0, abs=1e-10)


def test_two_uncertain_parameters():
    plant = cs.UncertainPlant(
        lambda k, c: cs.MechanicalSystem(1.0, c, k, k),
        {"k": (0.7, 1.3), "c": (0.1, 0.3)}, nominal={"k": 1.0, "c": 0.2},
        vectorized=True)
    result = cs.minimax_design(plant, grid=(9, 5))
    assert result.success
    dense = plant.grid((121, 41))
    F = cs.residual_energy(plant, result.shaper, dense)
    assert F.max() <= result.max_cost * (1 + 1e-6)
    initial = cs.residual_energy(plant, result.initial, dense).max()
    assert result.max_cost < 0.6 * initial


def test_gaussian_weighting(plant):
    weighted = cs.UncertainPlant(
        plant.build, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
        distribution=cs.Gaussian(0.01), vectorized=True)
    uniform = cs.minimax_design(weighted, weighting="uniform")
    gauss = cs.minimax_design(weighted)
    k = np.linspace(0.7, 1.3, 4001)
    w = weighted.weights(k)
    wF = w * cs.residual_energy(weighted, gauss.shaper, k)
    assert wF.max() <= gauss.max_cost * (1 + 1e-6)
    # Weighting the nominal more lowers the residual near it.
    assert (cs.residual_energy(weighted, gauss.shaper)
            < cs.residual_energy(weighted, uniform.shaper))
    with pytest.raises(ValueError, match="needs an UncertainPlant"):
        cs.minimax_design(plant, weighting="gaussian")


def test_multimode_state_space_plant():
    # A StateSpace plant with two flexible modes: its cost is the default
    # modal weight of its lightly damped modes.
    def build(k):
        return ct.tf([k], [1, 0.1, k]) * ct.tf([9.0], [1, 0.3, 9.0])
    plant = cs.UncertainPlant(build, {"k": (0.8, 1.2)}, nominal={"k": 1.0})
    result = cs.minimax_design(plant, grid=11)
    assert result.success
    assert result.max_cost < worst(plant, result.initial)


def test_non_convergence_warns(plant):
    with pytest.warns(cs.ConvergenceWarning, match="did not converge"):
        # One iteration per SLSQP run: the restarts cannot finish.
        result = cs.minimax_design(plant, num_impulses=5, maxiter=1)
    assert not result.success
    assert result.limited_by == "iteration limit"
    assert "Iteration limit" in result.message


def test_independent_rows():
    jac = np.array([[1.0, 0.0, 1.0], [2.0, 0.0, 2.0], [0.0, 1.0, 0.0],
                    [0.0, 0.0, 0.0]])
    rows = _independent_rows(jac)
    assert rows.size == 2
    assert np.linalg.matrix_rank(jac[rows]) == 2


def test_errors(plant):
    with pytest.raises(TypeError, match="UncertainPlant"):
        cs.minimax_design(cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0))
    with pytest.raises(ValueError, match="engine must be"):
        cs.minimax_design(plant, engine="ode")
    with pytest.raises(ct.ControlArgument, match="conflicts"):
        cs.minimax_design(plant, initial=cs.ZVD(1.0, 0.1), num_impulses=4)
    with pytest.raises(ValueError, match="shorter than the initial"):
        cs.minimax_design(plant, initial=cs.ZVD(1.0, 0.1), max_duration=1.0)
    with pytest.raises(ValueError, match="num_impulses must be >= 2"):
        cs.minimax_design(plant, num_impulses=1)
    with pytest.raises(TypeError, match="unexpected keyword"):
        cs.minimax_design(plant, gird=41)
    with pytest.raises(TypeError, match="initial must be"):
        cs.minimax_design(plant, initial=[1.0])
    with pytest.raises(ValueError, match="no underdamped mode"):
        cs.minimax_design(cs.UncertainPlant(
            lambda k: cs.MechanicalSystem(1.0, 5.0, k, k), {"k": (1, 2)}))
    with pytest.warns(cs.ConvergenceWarning):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            cs.minimax_design(plant, maxiter=1)


@pytest.mark.slow
def test_multimode_default_initial_cancels_every_mode():
    def build(k):
        return ct.tf([k], [1, 0.1, k]) * ct.tf([9.0], [1, 0.3, 9.0])
    plant = cs.UncertainPlant(build, {"k": (0.9, 1.1)}, nominal={"k": 1.0})
    result = cs.minimax_design(plant, num_impulses=5, grid=7)
    poles = ct.poles(build(1.0))
    # Zeros of multiplicity 2 at both modes of the nominal plant.
    np.testing.assert_allclose(result.initial(poles), 0, atol=1e-9)
    assert result.success
    assert result.max_cost < worst(plant, result.initial)


def test_grid_argument_forms(plant):
    np.testing.assert_allclose(_parameter_grid(plant, [5]), plant.grid(5))
    np.testing.assert_allclose(_parameter_grid(plant, 3), plant.grid(3))
    np.testing.assert_allclose(_parameter_grid(plant, [0.7, 1.0, 1.3]),
                               [[0.7], [1.0], [1.3]])
    with pytest.raises(ValueError, match="inside the bounds"):
        cs.minimax_design(plant, grid=[41.0], refine=False)
    with pytest.raises(TypeError, match="integer count"):
        cs.minimax_design(plant, grid=41.0)


def test_state_space_plant_with_its_own_weight():
    # An undamped plant has no default weight: the plant's Q must reach
    # the default initial guess too.
    plant = cs.UncertainPlant(
        lambda k: ct.ss([[0, 1], [-k, 0]], [[0], [k]], [[1, 0]], [[0]]),
        {"k": (0.8, 1.2)}, nominal={"k": 1.0}, Q=np.eye(2))
    result = cs.minimax_design(plant, grid=9)
    assert result.success
    assert result.max_cost < worst(plant, result.initial)


def test_repeated_modes_count_once():
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(np.eye(2), 0.1 * np.eye(2),
                                      np.diag([k, k]), [1.0, 1.0]),
        {"k": (0.8, 1.2)}, nominal={"k": 1.0})
    result = cs.minimax_design(plant, grid=9)
    assert len(result.initial) == 3 and result.success


def test_nonsymmetric_weight_is_rejected():
    sys = ct.tf([1.0], [1, 0.2, 1.0])
    with pytest.raises(ValueError, match="Q must be symmetric"):
        cs.residual_energy(sys, cs.ZV(1.0), Q=[[1, 2], [0, 1]])


def test_initial_summing_to_zero_is_rejected(plant):
    with pytest.raises(ValueError, match="must not sum to zero"):
        cs.minimax_design(plant, initial=cs.Shaper([1.0, -1.0], [0.0, 3.0]))
