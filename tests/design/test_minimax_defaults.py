"""The minimax designer's defaults explain themselves: positive amplitudes,
a duration bound that does not depend on the number of impulses, the start
it used, the worst residual vibration per mode with its box point, targets
other than the unit command's equilibrium refused, and no success above
the unshaped command's worst cost.

The judge is independent of the designer: the modes of every plant sample
from the eigenvalues of its state matrix, the classic residual vibration
formula written out here, and the shaped step sampled on a fine grid."""

import warnings

import control as ct
import numpy as np
import pytest
from example_plants import W, Z
from fuzzlib import fuzz_settings
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.design import minimax as minimax_module


@pytest.fixture(scope="module")
def two_mode_design(two_mode_plant):
    with warnings.catch_warnings():
        warnings.simplefilter("error", cs.ConvergenceWarning)
        return cs.minimax_design(two_mode_plant, num_impulses=7)


def sample_modes(A):
    """(wn, zeta) (N, m) of the oscillatory poles of state matrices."""
    lam = np.linalg.eigvals(A)
    out_w, out_z = [], []
    for row in lam:
        upper = row[row.imag > 1e-9]
        order = np.argsort(np.abs(upper))
        upper = upper[order]
        out_w.append(np.abs(upper))
        out_z.append(-upper.real / np.abs(upper))
    return np.array(out_w), np.array(out_z)


def vibration(shaper, wn, zeta):
    """V = exp(-zeta wn T) |sum A_i exp(zeta wn t_i) exp(j wd t_i)|."""
    a, t = np.asarray(shaper.amplitudes), np.asarray(shaper.times)
    wn = np.asarray(wn, dtype=float)[..., None]
    zeta = np.asarray(zeta, dtype=float)[..., None]
    wd = wn * np.sqrt(1 - zeta ** 2)
    return np.abs(np.sum(a * np.exp(zeta * wn * (t - t[-1]) + 1j * wd * t),
                         axis=-1))


def two_mode_matrices(ps):
    """State matrices of the two-mode plant, written out (modal form)."""
    A = np.zeros((ps.size, 4, 4))
    for i, p in enumerate(ps):
        w = W * p
        A[i, :2, 2:] = np.eye(2)
        A[i, 2:, :2] = -np.diag(w ** 2)
        A[i, 2:, 2:] = -np.diag(2 * Z * w)
    return A


def step_peak(shaper):
    """The largest value of the shaped unit step on a fine time grid."""
    t = np.linspace(0, shaper.duration * 1.1, 200001)
    return float(np.max(shaper.shape(t)))


# -- positive amplitudes -------------------------------------------------

@pytest.mark.slow
def test_positive_amplitudes_by_default(two_mode_design):
    result = two_mode_design
    assert result.bounds["positive"] is True
    assert np.all(result.shaper.amplitudes >= 0)
    assert result.peak_overshoot == 0.0
    # The shaped step never exceeds its final value.
    assert step_peak(result.shaper) <= 1 + 1e-12


def test_negative_amplitudes_state_the_peak(example_a):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cs.ConvergenceWarning)
        result = cs.minimax_design(example_a, num_impulses=5, positive=False)
    peak = step_peak(result.shaper)
    assert result.peak_overshoot == pytest.approx(max(peak - 1, 0.0),
                                                  abs=1e-9)
    assert f"peaks at {1 + result.peak_overshoot:.6g}" in result.message


# -- the duration bound ----------------------------------------------------

def test_duration_bound_does_not_depend_on_num_impulses(example_a):
    # One mode, wn = 1, zeta = 0.1: 1.2 damped periods (1.5 with the zero
    # at the nominal).
    period = 2 * np.pi / np.sqrt(1 - 0.1 ** 2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cs.ConvergenceWarning)
        results = [cs.minimax_design(example_a, num_impulses=k, grid=11)
                   for k in (3, 5, 7)]
    for result in results:
        assert result.bounds["max_duration"] == pytest.approx(1.2 * period,
                                                              rel=1e-12)
        assert result.shaper.duration <= result.bounds["max_duration"] * (
            1 + 1e-12)
        assert result.initial.duration <= result.bounds["max_duration"] * (
            1 + 1e-12)
    zero = cs.minimax_design(example_a, zero_at_nominal=True, grid=11)
    assert zero.bounds["max_duration"] == pytest.approx(1.8 * period,
                                                        rel=1e-12)


@pytest.mark.slow
def test_two_mode_bound_is_the_zvd_cascade(two_mode_plant, two_mode_design):
    wd = W * np.sqrt(1 - Z ** 2)
    bound = 1.2 * np.sum(2 * np.pi / wd)
    assert two_mode_design.bounds["max_duration"] == pytest.approx(
        bound, rel=1e-9)
    assert two_mode_design.shaper.duration <= bound * (1 + 1e-12)
    assert two_mode_design.success


def test_given_initial_sets_the_bound_when_longer(example_a):
    initial = cs.ZV(1.0, 0.1) ** 4
    result = cs.minimax_design(example_a, initial=initial, grid=11)
    assert result.start == "initial"
    assert result.bounds["max_duration"] == pytest.approx(
        1.2 * initial.duration, rel=1e-12)


# -- the start -------------------------------------------------------------

def test_start_is_named(example_a):
    result = cs.minimax_design(example_a, grid=11)
    # ZV x ZV is ZVD: the start is named as the text names it.
    assert result.start == "ZVD"
    assert result.initial.allclose(cs.ZVD(1.0, 0.1))
    assert result.initial.allclose(cs.TimeDelayFilter(1.0, 0.1, order=2))
    # Seven impulses do not fit the bound as ZV^6: another start, named.
    seven = cs.minimax_design(example_a, num_impulses=7, grid=11)
    assert seven.start != "ZVD^5"
    assert seven.start == seven.initial.name
    assert len(seven.initial) == 7


def test_multimode_start_is_named_as_the_zv_family(two_mode_plant,
                                                   two_mode_design):
    # 5 impulses on 2 modes: zeros of multiplicity 2 at both, a ZVD of each.
    result = cs.minimax_design(two_mode_plant, num_impulses=5, grid=7,
                               refine=False)
    assert result.start == result.initial.name == "multi-mode ZVD"
    A, t = result.initial.amplitudes, result.initial.times
    # The nominal poles in closed form: the filter and its derivative in s
    # vanish at both.
    for s in -Z * W + 1j * W * np.sqrt(1 - Z ** 2):
        terms = A * np.exp(-s * t)
        assert abs(terms.sum()) < 1e-8 and abs((t * terms).sum()) < 1e-7
    # 7 impulses: multiplicity 3, a ZVDD of each.
    assert two_mode_design.start.startswith("multi-mode ZVDD")


def test_warns_when_the_multimode_start_cannot_be_built(two_mode_plant,
                                                        monkeypatch):
    # As if no positive multi-mode filter existed.
    monkeypatch.setattr(minimax_module, "_multimode_filter",
                        lambda upper, order: None)
    with pytest.warns(cs.ConvergenceWarning,
                      match="no positive multi-mode filter"):
        result = cs.minimax_design(two_mode_plant, num_impulses=5, grid=7,
                                   refine=False)
    assert "robust cascade" in result.start
    assert np.all(result.initial.amplitudes >= 0)


# -- worst residual vibration per mode -------------------------------------

@pytest.mark.slow
def test_worst_vibration_per_mode_is_the_box_worst(two_mode_plant,
                                                   two_mode_design):
    result = two_mode_design
    ps = np.linspace(0.8, 1.2, 4001)
    wn, zeta = sample_modes(two_mode_matrices(ps))
    V = vibration(result.shaper, wn, zeta)                      # (N, 2)
    dense = V.max(axis=0)
    assert result.worst_vibration.shape == (2,)
    np.testing.assert_allclose(result.worst_vibration, dense, rtol=2e-3)
    assert np.all(result.worst_vibration <= dense * (1 + 1e-9))
    assert result.limiting_mode == int(np.argmax(dense))
    for j, where in enumerate(result.worst_vibration_params):
        p = where["p"]
        w, z = sample_modes(two_mode_matrices(np.array([p])))
        assert vibration(result.shaper, w[0, j], z[0, j]) == pytest.approx(
            result.worst_vibration[j], rel=1e-9)
        np.testing.assert_allclose(result.worst_modes[j], [w[0, j], z[0, j]],
                                   rtol=1e-9)


def test_servo_pair_is_not_a_selected_mode():
    # A lightly damped mode at 1 rad/s and a well-damped pair (zeta 0.7).
    def build(k):
        return ct.tf([k], [1, 0.1, k]) * ct.tf([100.0], [1, 14.0, 100.0])
    plant = cs.UncertainPlant(build, {"k": (0.9, 1.1)}, nominal={"k": 1.0})
    result = cs.minimax_design(plant, grid=7)
    assert result.worst_vibration.shape == (1,)
    ks = np.linspace(0.9, 1.1, 2001)
    V = [vibration(result.shaper, np.sqrt(k), 0.05 / np.sqrt(k))
         for k in ks]
    assert result.worst_vibration[0] == pytest.approx(max(V), rel=2e-3)
    assert result.limiting_mode == 0


# -- certification against the unshaped command ----------------------------

def test_never_success_above_the_unshaped_command(example_a):
    # A start far worse than the unshaped step (V about 3) and no room to
    # move: the design cannot beat the unshaped command.
    bad = cs.Shaper([2.0, -1.0], [0.0, 0.1])
    with pytest.warns(cs.ConvergenceWarning):
        result = cs.minimax_design(example_a, initial=bad, positive=False,
                                   max_duration=0.1, grid=5, refine=False,
                                   maxiter=1)
    ks = np.linspace(0.7, 1.3, 2001)
    unshaped = cs.residual_energy(example_a, cs.Shaper([1.0], [0.0]),
                                  ks[:, None]).max()
    assert result.unshaped_cost == pytest.approx(unshaped, rel=1e-6)
    assert result.max_cost > unshaped
    assert not result.success
    assert "unshaped" in result.message


def test_a_good_design_is_below_the_unshaped_command(example_a):
    result = cs.minimax_design(example_a, grid=11)
    assert result.success
    assert result.max_cost < result.unshaped_cost


# -- targets ---------------------------------------------------------------

def test_target_other_than_the_equilibrium_is_refused():
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.2, k, k, target=[2.0]),
        {"k": (0.7, 1.3)}, nominal={"k": 1.0})
    with pytest.raises(ValueError, match=r"equilibrium state is \[1\.? +0\.?\]"):
        cs.minimax_design(plant)
    # The equilibrium itself is accepted.
    same = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.2, k, k, target=[1.0]),
        {"k": (0.7, 1.3)}, nominal={"k": 1.0})
    assert cs.minimax_design(same, grid=11).success


def test_rigid_body_points_to_bangbang_or_a_closed_loop():
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)),
                                      k * np.array([[1.0, -1.0], [-1.0, 1.0]]),
                                      [1.0, 0.0], target=[1.0, 1.0],
                                      virtual_spring=[1.0, 0.0]),
        {"k": (0.8, 1.2)}, nominal={"k": 1.0})
    with pytest.raises(ValueError, match="bangbang_design") as info:
        cs.minimax_design(plant)
    assert "closed loop" in str(info.value)


@fuzz_settings()
@given(st.floats(-1e6, 1e6, allow_nan=False).filter(
    lambda y: abs(y - 1.0) > 1e-6))
def test_fuzz_targets_are_refused_with_the_equilibrium(y):
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.2, k, k, target=[y]),
        {"k": (0.7, 1.3)}, nominal={"k": 1.0})
    with pytest.raises(ValueError, match="equilibrium") as info:
        cs.minimax_design(plant)
    assert "target" in str(info.value)
