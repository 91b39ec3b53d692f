"""The shortest filter within a tolerance: judged independently of the
designer (poles of every plant sample by ``numpy.linalg.eigvals`` of
``to_ss()``, the residual vibration ratio by its own formula here)."""

import control as ct
import numpy as np
import pytest
from example_plants import W, Z, smd3, two_modes
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.design import _cascade, tolerance
from control_shapers.exceptions import ConvergenceWarning

VTOL = 0.05


def independent_v(shaper, wn, zeta):
    """V = exp(-zeta wn T_n) |sum A_i exp(zeta wn t_i + j wd t_i)|, written
    out here (not the package's phasor)."""
    a = np.asarray(shaper.amplitudes)
    t = np.asarray(shaper.times)
    wn = np.asarray(wn, dtype=float)[..., None]
    zeta = np.asarray(zeta, dtype=float)[..., None]
    wd = wn * np.sqrt(1 - zeta ** 2)
    c = np.sum(a * np.exp(zeta * wn * (t - t[-1])) * np.cos(wd * t), axis=-1)
    s = np.sum(a * np.exp(zeta * wn * (t - t[-1])) * np.sin(wd * t), axis=-1)
    return np.hypot(c, s)


def sample_modes(build, ps):
    """(wn, zeta) of the upper-half-plane poles of each sample, by wn."""
    wn, zeta = [], []
    for p in ps:
        lam = np.linalg.eigvals(build(p).to_ss().A)
        lam = lam[lam.imag > 0]
        lam = lam[np.argsort(np.abs(lam))]
        wn.append(np.abs(lam))
        zeta.append(-lam.real / np.abs(lam))
    return np.array(wn), np.array(zeta)


@pytest.fixture(scope="module")
def two_mode_design(two_mode_plant):
    return cs.tolerance_design(two_mode_plant, vtol=VTOL)


@pytest.mark.slow
def test_two_mode_design_meets_the_acceptance(two_mode_design):
    f = two_mode_design.shaper
    assert two_mode_design.success
    assert f.duration <= 3.5
    assert np.all(f.amplitudes >= 0)
    assert f.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    ps = np.linspace(0.8, 1.2, 4001)
    wn, zeta = sample_modes(two_modes, ps)
    v = independent_v(f, wn, zeta)                       # (N, 2)
    assert v.max(axis=0) == pytest.approx(two_mode_design.worst_vibration,
                                          rel=1e-5)
    assert np.all(v <= VTOL * (1 + 1e-6))
    # The tolerance is active on both modes (a shortest filter).
    assert np.all(v.max(axis=0) >= VTOL * (1 - 1e-3))


def test_two_mode_design_is_shorter_than_the_si_cascade(two_mode_design):
    cascade = cs.SI((1.6, 2.4), 0.02, vtol=VTOL) * cs.SI((5.6, 8.4), 0.05, vtol=VTOL)
    assert two_mode_design.shaper.duration < 0.9 * cascade.duration


def test_worst_case_of_the_box_is_reported(two_mode_design):
    assert two_mode_design.worst_params.keys() == {"p"}
    p = two_mode_design.worst_params["p"]
    wn, zeta = sample_modes(two_modes, [p])
    assert independent_v(two_mode_design.shaper, wn[0], zeta[0]).max() == \
        pytest.approx(two_mode_design.max_cost, rel=1e-6)


@pytest.mark.parametrize("zeta", [0.02, 0.05])
def test_one_mode_band_agrees_with_si(zeta):
    def build(p):
        # wn = p exactly, zeta fixed.
        return cs.MechanicalSystem(1 / p ** 2, 2 * zeta / p, 1.0, 1.0)
    plant = cs.UncertainPlant(build, {"p": (0.8, 1.2)}, nominal={"p": 1.0})
    result = cs.tolerance_design(plant, vtol=VTOL)
    si = cs.SI((0.8, 1.2), zeta, vtol=VTOL)
    assert result.success and si.success
    assert result.shaper.duration == pytest.approx(si.duration, rel=1e-6)


def test_shortest_filter_on_points_of_one_mode_is_si():
    f = cs.shortest_filter(np.linspace(0.8, 1.2, 81), 0.05, vtol=VTOL).shaper
    si = cs.SI((0.8, 1.2), 0.05, vtol=VTOL)
    # The points constrain less than SI's whole band: a little shorter.
    assert si.duration * (1 - 1e-4) <= f.duration <= si.duration * (1 + 1e-6)
    assert independent_v(f, np.linspace(0.8, 1.2, 81), 0.05).max() <= \
        VTOL * (1 + 1e-6)


def test_shortest_filter_on_points_of_two_modes():
    wn = [np.linspace(1.6, 2.4, 41), np.linspace(5.6, 8.4, 41)]
    result = cs.shortest_filter(wn, [0.02, 0.05], vtol=VTOL)
    assert result.success
    assert result.worst_vibration.shape == (2,)
    for j, (w, z) in enumerate(zip(wn, Z)):
        v = independent_v(result.shaper, w, z)
        assert v.max() <= VTOL * (1 + 1e-6)
        assert v.max() == pytest.approx(result.worst_vibration[j], rel=1e-9)
        np.testing.assert_allclose(result.worst_modes[j],
                                   [w[np.argmax(v)], z], rtol=1e-12)


def test_fixed_plant_is_shorter_than_zv_at_its_mode():
    sys = ct.tf([4.0], [1, 0.4, 4.0])
    result = cs.tolerance_design(sys, vtol=VTOL)
    f = result.shaper
    zv = cs.ZV(2.0, 0.1)
    assert result.success
    assert f.duration < zv.duration
    assert independent_v(f, 2.0, 0.1) <= VTOL * (1 + 1e-6)
    assert result.worst_params == {}


def test_mode_samples_from_poles():
    wn, zeta = cs.mode_samples(ct.tf([4.0], [1, 0.4, 4.0]) * ct.tf(
        [49.0], [1, 0.7, 49.0]))
    np.testing.assert_allclose(wn, [[2.0, 7.0]], rtol=1e-12)
    np.testing.assert_allclose(zeta, [[0.1, 0.05]], rtol=1e-10)
    plant = cs.UncertainPlant(two_modes, {"p": (0.8, 1.2)})
    wn, zeta = cs.mode_samples(plant, [[0.8], [1.2]], modes=[1])
    np.testing.assert_allclose(wn, [[5.6], [8.4]], rtol=1e-12)
    np.testing.assert_allclose(zeta, [[0.05], [0.05]], rtol=1e-10)


def test_selected_mode_only():
    plant = cs.UncertainPlant(two_modes, {"p": (0.8, 1.2)})
    result = cs.tolerance_design(plant, vtol=VTOL, modes=1)
    assert result.modes == (1,)
    f = result.shaper
    ps = np.linspace(0.8, 1.2, 1001)
    wn, zeta = sample_modes(two_modes, ps)
    assert independent_v(f, wn[:, 1], zeta[:, 1]).max() <= VTOL * (1 + 1e-6)
    # Shorter than needed for mode 0, which it does not meet.
    assert independent_v(f, wn[:, 0], zeta[:, 0]).max() > VTOL


def test_default_vtol_read_from_config():
    ct.set_defaults("shapers", vtol=0.1)
    f = cs.shortest_filter(np.linspace(0.9, 1.1, 21))
    assert f.bounds["vtol"] == 0.1
    ct.set_defaults("shapers", vtol=2.0)
    with pytest.raises(ValueError, match="vtol"):
        cs.shortest_filter(np.linspace(0.9, 1.1, 21))


def floating(k):
    K = np.array([[k, -k], [-k, k]])
    return cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K, [1, 0],
                               target=[1, 1], virtual_spring=[1, 0])


@pytest.mark.parametrize("plant, match", [
    (cs.UncertainPlant(floating, {"k": (0.7, 1.3)}), "bangbang_design"),
    (ct.tf([1], [1, 0]) * ct.tf([1], [1, 0.1, 1]), "rigid-body"),
    (ct.tf([1], [1, -0.2, 1]), "unstable"),
    (ct.tf([1], [1, 3, 2]), "no underdamped mode"),
])
def test_plants_refused(plant, match):
    with pytest.raises(ValueError, match=match):
        cs.tolerance_design(plant, vtol=VTOL)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(vtol=0.0), ValueError, "vtol"),
    (dict(vtol=float("nan")), ValueError, "vtol"),
    (dict(vtol="0.1"), TypeError, "vtol"),
    (dict(modes=2), ValueError, "modes"),
    (dict(modes=[]), ValueError, "modes"),
    (dict(modes="a"), TypeError, "modes"),
    (dict(num_impulses=1), ValueError, "num_impulses"),
    (dict(max_impulses=2.5), TypeError, "max_impulses"),
    (dict(name=3), TypeError, "name"),
])
def test_bad_arguments(kwargs, error, match):
    sys = ct.tf([4.0], [1, 0.4, 4.0])
    with pytest.raises(error, match=match):
        cs.tolerance_design(sys, **kwargs)


@pytest.mark.parametrize("wn, zeta, match", [
    ([1.0, -1.0], 0.0, "wn_points"),
    ([1.0, np.nan], 0.0, "wn_points"),
    ([1.0, 2.0], [0.1, 0.2, 0.3], "zeta_points"),
    ([1.0, 2.0], 1.0, "zeta_points"),
    ([[1.0, 2.0], [3.0, 4.0]], [[0.1, 0.1, 0.1]], "zeta_points"),
    ([], 0.0, "wn_points"),
])
def test_bad_points(wn, zeta, match):
    with pytest.raises(ValueError, match=match):
        cs.shortest_filter(wn, zeta, vtol=VTOL)


def test_bad_plant_type():
    with pytest.raises(TypeError, match="plant"):
        cs.tolerance_design("plant", vtol=VTOL)


def test_vtol_is_keyword_only():
    with pytest.raises(TypeError, match="positional"):
        cs.tolerance_design(ct.tf([4.0], [1, 0.4, 4.0]), VTOL)
    with pytest.raises(TypeError, match="positional"):
        cs.shortest_filter([1.0, 1.1], 0.0, VTOL)


def test_infeasible_count_warns():
    with pytest.warns(ConvergenceWarning, match="vtol"):
        f = cs.shortest_filter(np.linspace(0.8, 1.2, 41), 0.05, vtol=0.01,
                               num_impulses=2)
    assert not f.success and f.status != 0
    assert f.max_cost > 0.01


@pytest.mark.slow
@settings(deadline=None, max_examples=15)
@given(low=st.floats(0.3, 3.0), width=st.floats(0.02, 0.4),
       zeta=st.floats(0.0, 0.3), vtol=st.floats(0.02, 0.2))
def test_shortest_filter_law(low, width, zeta, vtol):
    """For every band: positive amplitudes summing to 1 and V <= vtol on
    a denser grid than the points (independent formula)."""
    wn = np.linspace(low, low * (1 + width), 31)
    result = cs.shortest_filter(wn, zeta, vtol=vtol)
    assert result.success
    f = result.shaper
    assert np.all(f.amplitudes >= 0)
    assert f.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    dense = np.linspace(wn[0], wn[-1], 301)
    # Between the points V may rise a little above the tolerance.
    assert independent_v(f, wn, zeta).max() <= vtol * (1 + 1e-6)
    assert independent_v(f, dense, zeta).max() <= vtol * 1.05


@pytest.mark.parametrize("k, counts, exact", [(4, "ZV-D^0 x ZV-D^0", True),
                                              (7, "ZV-D^1 x ZV-D^0", False),
                                              (9, "ZV-D^1 x ZV-D^1", True)])
def test_robust_cascade_fits_the_impulse_count(two_mode_plant, k, counts,
                                               exact):
    init = _cascade._robust_cascade(two_mode_plant, k)
    assert len(init) == k
    assert counts in init.name
    assert np.all(init.amplitudes > 0)
    assert init.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    # ZV at the band centres: V vanishes at the centre of each band
    # (nearly, when the last impulse was split to reach k).
    centre = np.sqrt(0.8 * 1.2)
    assert independent_v(init, W * centre, Z).max() < (1e-9 if exact
                                                       else 0.05)


def test_robust_cascade_is_a_converging_minimax_start(two_mode_plant):
    init = _cascade._robust_cascade(two_mode_plant, 7)
    result = cs.minimax_design(two_mode_plant, initial=init, grid=21)
    assert result.success
    assert cs.worst_residual(two_mode_plant, result.shaper)[0] < \
        cs.worst_residual(two_mode_plant, init)[0]


def test_robust_cascade_needs_one_zv_per_mode(two_mode_plant):
    assert _cascade._robust_cascade(two_mode_plant, 3) is None


def test_tolerance_module_all():
    assert set(tolerance.__all__) == {"shortest_filter", "tolerance_design",
                                      "mode_samples"}


def test_default_modes_are_the_ringing_ones():
    """A servo pair (zeta 0.6) is left out by default (shapers.ring_zeta)."""
    sys = ct.tf([4.0], [1, 2.4, 4.0]) * ct.tf([49.0], [1, 0.7, 49.0])
    f = cs.tolerance_design(sys, vtol=VTOL)
    assert f.modes == (1,)
    assert independent_v(f.shaper, 7.0, 0.05) <= VTOL * (1 + 1e-6)
    both = cs.tolerance_design(sys, vtol=VTOL, modes=[0, 1])
    assert both.modes == (0, 1)
    assert both.shaper.duration > f.shaper.duration


def three_modes(p):
    """Modes at 1.5, 4 and 11 rad/s (zeta 0.01, 0.03, 0.05), all scaled by
    p: the SI cascade has 3**3 = 27 impulses, more than the search adds."""
    w = np.array([1.5, 4.0, 11.0]) * p
    zeta = np.array([0.01, 0.03, 0.05])
    return cs.MechanicalSystem(np.diag(1 / w ** 2), np.diag(2 * zeta / w),
                               np.eye(3), [1, 1, 1])


@pytest.mark.slow
def test_three_modes_shorter_than_the_si_cascade():
    plant = cs.UncertainPlant(three_modes, {"p": (0.85, 1.15)})
    result = cs.tolerance_design(plant, vtol=VTOL)
    design = result.shaper
    cascade = (cs.SI((1.275, 1.725), 0.01, vtol=VTOL)
               * cs.SI((3.4, 4.6), 0.03, vtol=VTOL)
               * cs.SI((9.35, 12.65), 0.05, vtol=VTOL))
    assert result.success
    assert design.duration < 0.9 * cascade.duration
    ps = np.linspace(0.85, 1.15, 301)
    wn, zeta = sample_modes(three_modes, ps)
    assert independent_v(design, wn, zeta).max() <= VTOL * (1 + 1e-6)


def test_three_parameters_certified_on_the_true_modes():
    result = cs.tolerance_design(smd3(), vtol=0.05)
    assert result.success
    # The closed form on the exact modes of a dense grid of the box:
    # wn = sqrt(k / m), zeta = c / (2 sqrt(k m)).
    k, c, m = np.meshgrid(np.linspace(0.7, 1.3, 61),
                          np.linspace(0.15, 0.25, 21),
                          np.linspace(0.9, 1.1, 21), indexing="ij")
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    v = independent_v(result.shaper, wn.ravel(), zeta.ravel())
    assert v.max() <= 0.05 * (1 + 1e-6)
    assert result.max_cost == pytest.approx(v.max(), rel=1e-3)
    # The reported worst point is the closed form at its true mode.
    point = result.worst_vibration_params[0]
    w0 = np.sqrt(point["k"] / point["m"])
    z0 = point["c"] / (2 * np.sqrt(point["k"] * point["m"]))
    assert result.worst_vibration[0] == pytest.approx(
        independent_v(result.shaper, w0, z0), rel=1e-9)
    # As short as the shortest filter on the dense grid's exact modes.
    ref = cs.shortest_filter(wn.ravel(), zeta.ravel(), vtol=0.05)
    assert ref.success
    assert result.shaper.duration == pytest.approx(ref.shaper.duration,
                                                   rel=1e-3)
