"""The LP shortest-filter solver behind SI, shortest_filter and
tolerance_design: judged by the closed-form residual vibration ratio
written out here, on dense grids of the true modes of every sample."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.exceptions import ConvergenceWarning, ShaperWarning

RTOL = 1e-6


def closed_form_v(shaper, wn, zeta):
    """V = |sum a_i exp(-zeta wn (T - t_i)) exp(j wd t_i)| / sum a_i."""
    a = np.asarray(shaper.amplitudes)
    t = np.asarray(shaper.times)
    wn = np.asarray(wn, dtype=float)[..., None]
    zeta = np.broadcast_to(np.asarray(zeta, dtype=float)[..., None],
                           wn.shape)
    wd = wn * np.sqrt(1 - zeta ** 2)
    phasor = a * np.exp(-zeta * wn * (t[-1] - t)) * np.exp(1j * wd * t)
    return np.abs(phasor.sum(axis=-1)) / a.sum()


# -- a light mode crossing a heavy one inside the box ------------------------

W_HEAVY, Z_HEAVY, Z_LIGHT = 2.0, 0.5, 0.01


def crossing(p):
    """Light mode (zeta 0.01) at 2 p rad/s, heavy mode (zeta 0.5, does
    not ring) at 2 rad/s: they cross at p = 1."""
    w = np.array([2.0 * p, W_HEAVY])
    z = np.array([Z_LIGHT, Z_HEAVY])
    return cs.MechanicalSystem(np.eye(2), np.diag(2 * z * w),
                               np.diag(w ** 2), [1.0, 1.0])


def test_a_light_mode_crossing_a_heavy_one_is_kept():
    plant = cs.UncertainPlant(crossing, {"p": (0.8, 1.2)},
                              nominal={"p": 0.85})
    result = cs.tolerance_design(plant, vtol=0.05)
    # At the nominal the light mode is the slower one: mode 0 rings.
    assert result.modes == (0,)
    assert result.success
    # The light mode's true frequency over the whole box, past the
    # crossing too.
    p = np.linspace(0.8, 1.2, 4001)
    v = closed_form_v(result.shaper, 2.0 * p, Z_LIGHT)
    assert v.max() <= 0.05 * (1 + RTOL)
    assert result.max_cost == pytest.approx(v.max(), rel=1e-4, abs=1e-9)
    # The worst point is on the light mode (its damping is reported).
    assert result.worst_modes[0, 1] == pytest.approx(Z_LIGHT)
    # It is the filter of the light mode's band (the heavy mode does not
    # constrain it): SI over 1.6-2.4 rad/s is no shorter.
    si = cs.SI((1.6, 2.4), Z_LIGHT, vtol=0.05)
    assert result.shaper.duration <= si.duration * (1 + 1e-3)


# -- monotone in vtol, and bounded tolerances --------------------------------

VTOLS = [0.02, 0.05, 0.1, 0.2, 0.5, 0.9, 0.999]


@pytest.fixture(scope="module")
def si_by_vtol():
    return [cs.SI((1.0, 2.0), 0.0, vtol=v) for v in VTOLS]


def test_si_duration_is_monotone_in_vtol(si_by_vtol):
    durations = [si.duration for si in si_by_vtol]
    for longer, shorter in zip(durations[:-1], durations[1:]):
        assert shorter <= longer * (1 + 1e-6)
    w = np.linspace(1.0, 2.0, 20001)
    for si, vtol in zip(si_by_vtol, VTOLS):
        assert si.success
        assert closed_form_v(si, w, 0.0).max() <= vtol * (1 + RTOL)


def test_vtol_near_one_is_a_short_filter(si_by_vtol):
    # vtol = 0.999 is met by the vtol = 0.5 design, so it is no longer.
    assert si_by_vtol[-1].duration <= si_by_vtol[VTOLS.index(0.5)].duration
    assert len(si_by_vtol[-1]) >= 2


@pytest.mark.parametrize("vtol", [1e-4, 1e-9])
def test_tolerance_below_the_certification_is_refused_up_front(vtol):
    match = r"vtol must be in \[0.001, 1\) for a shortest-filter design"
    with pytest.raises(ValueError, match=match):
        cs.SI((1.0, 2.0), 0.0, vtol=vtol)
    with pytest.raises(ValueError, match=match):
        cs.shortest_filter(np.linspace(1.0, 2.0, 11), vtol=vtol)


def test_tightest_tolerance_is_certified():
    si = cs.SI((1.0, 2.0), 0.0, vtol=1e-3)
    assert si.success
    w = np.linspace(1.0, 2.0, 20001)
    assert closed_form_v(si, w, 0.0).max() <= 1e-3 * (1 + RTOL)


# -- "no filter" only with a certificate -------------------------------------

def test_no_filter_only_with_an_infeasibility_certificate():
    # Two impulses bound the search at twice the ZV length of the low
    # end: no positive filter that short holds 1 % over 1-3 rad/s.
    with pytest.warns(ConvergenceWarning, match="LP is infeasible"):
        si = cs.SI((1.0, 3.0), 0.0, vtol=0.01, max_impulses=2)
    assert not si.success
    with pytest.warns(ConvergenceWarning, match="no filter exists"):
        result = cs.shortest_filter(np.linspace(1.0, 3.0, 41), vtol=0.01,
                                    max_impulses=2)
    assert not result.success
    # A fixed count that cannot meet the tolerance is not "no filter":
    # a longer, free design exists.
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fixed = cs.shortest_filter(np.linspace(0.8, 1.2, 41), 0.05,
                                   vtol=0.01, num_impulses=2)
    assert not fixed.success
    assert "no filter exists" not in fixed.message
    assert any(issubclass(w.category, ConvergenceWarning) for w in caught)


# -- fixed plants --------------------------------------------------------------

def test_fixed_plant_warns_that_the_design_is_not_robust():
    plant = cs.MechanicalSystem(1.0, 0.04, 4.0, 4.0)
    with pytest.warns(ShaperWarning, match="UncertainPlant") as caught:
        result = cs.tolerance_design(plant, vtol=0.05)
    assert "SI(band" in str(caught[0].message)
    assert result.success
    assert closed_form_v(result.shaper, 2.0, 0.01) <= 0.05 * (1 + RTOL)


# -- the LP design against the independent formula ---------------------------

@settings(deadline=None, max_examples=12)
@given(low=st.floats(0.2, 50.0), ratio=st.floats(1.01, 2.5),
       zeta=st.floats(0.0, 0.3), vtol=st.floats(0.01, 0.5))
def test_si_law(low, ratio, zeta, vtol):
    si = cs.SI((low, low * ratio), zeta, vtol=vtol)
    assert si.success
    assert np.all(si.amplitudes >= 0)
    assert si.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    w = np.linspace(low, low * ratio, 20001)
    assert closed_form_v(si, w, zeta).max() <= vtol * (1 + RTOL)


@settings(deadline=None, max_examples=10)
@given(w0=st.floats(0.5, 5.0), gap=st.floats(1.5, 6.0),
       width=st.floats(0.0, 0.3), zeta=st.floats(0.0, 0.1),
       vtol=st.floats(0.02, 0.3))
def test_shortest_filter_law_two_modes(w0, gap, width, zeta, vtol):
    """Two modes, hostile spacings (one point each when width is 0):
    positive amplitudes and V <= vtol at every point."""
    a = np.linspace(w0, w0 * (1 + width), 21)
    b = a * gap
    result = cs.shortest_filter([a, b], zeta, vtol=vtol)
    assert result.success
    f = result.shaper
    assert np.all(f.amplitudes >= 0)
    v = closed_form_v(f, np.concatenate([a, b]), zeta)
    assert v.max() <= vtol * (1 + RTOL)


# -- every designer reads the crossing modes through the tracked path -------

P_DENSE = np.linspace(0.8, 1.2, 4001)


@pytest.fixture(scope="module")
def crossing_plant():
    return cs.UncertainPlant(crossing, {"p": (0.8, 1.2)},
                             nominal={"p": 0.85})


def test_mode_samples_follow_the_crossing_mode(crossing_plant):
    # Samples on both sides of the crossing, far apart: column 0 is the
    # light mode at every one of them.
    wn, zeta = cs.mode_samples(crossing_plant, [[0.8], [1.2], [1.0], [0.9]])
    np.testing.assert_allclose(wn[:, 0], [1.6, 2.4, 2.0, 1.8], rtol=1e-9)
    np.testing.assert_allclose(zeta[:, 0], Z_LIGHT, rtol=1e-9)
    np.testing.assert_allclose(wn[:, 1], W_HEAVY, rtol=1e-9)
    np.testing.assert_allclose(zeta[:, 1], Z_HEAVY, rtol=1e-9)


def test_minimax_reports_the_light_mode_past_the_crossing(crossing_plant):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        result = cs.minimax_design(crossing_plant)
    v = closed_form_v(result.shaper, 2.0 * P_DENSE, Z_LIGHT)
    # The light mode's worst V is past the crossing (p > 1), where sorting
    # by frequency would have read the heavy mode instead.
    assert P_DENSE[np.argmax(v)] > 1.0
    assert result.worst_vibration.shape == (1,)
    p_star = result.worst_vibration_params[0]["p"]
    assert result.worst_vibration[0] == pytest.approx(
        closed_form_v(result.shaper, 2.0 * p_star, Z_LIGHT), rel=1e-9)
    assert result.worst_vibration[0] == pytest.approx(v.max(), rel=1e-3)
    np.testing.assert_allclose(result.worst_modes[0], [2.0 * p_star, Z_LIGHT],
                               rtol=1e-9)


def test_compare_shapers_scores_the_light_mode_past_the_crossing(
        crossing_plant):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        table = cs.compare_shapers(crossing_plant)
    for row in table:
        v = closed_form_v(row.shaper, 2.0 * P_DENSE, Z_LIGHT)
        assert row.worst_vibration == pytest.approx(v.max(), rel=1e-3), \
            row.name
        assert row.worst_vibration <= v.max() * (1 + 1e-9), row.name
        if row.meets_vtol:
            assert v.max() <= 0.05 * (1 + 1e-4), row.name
    # SI meets the tolerance on the light mode over the whole box.
    assert any(row.meets_vtol for row in table if row.name == "SI")


def test_smoother_design_holds_on_the_light_mode_past_the_crossing(
        crossing_plant):
    result = cs.smoother_design(crossing_plant, vtol=0.05)
    assert result.success
    v = result.smoother.residual_vibration(2.0 * P_DENSE, Z_LIGHT)
    assert v.max() <= 0.05 * (1 + 1e-3)
    assert result.worst_vibration[0] == pytest.approx(v.max(), rel=1e-3)
    assert result.worst_modes[0, 1] == pytest.approx(Z_LIGHT)


@settings(deadline=None, max_examples=15)
@given(ps=st.lists(st.floats(0.8, 1.2), min_size=1, max_size=6),
       nominal=st.floats(0.8, 1.2).filter(lambda p: abs(p - 1.0) > 1e-3))
def test_mode_samples_law_across_the_crossing(ps, nominal):
    # Whatever the samples and the nominal (either side of the crossing),
    # a column is one mode: the light one is where it is at the nominal.
    plant = cs.UncertainPlant(crossing, {"p": (0.8, 1.2)},
                              nominal={"p": nominal})
    wn, zeta = cs.mode_samples(plant, np.array(ps)[:, None])
    light = 0 if 2.0 * nominal < W_HEAVY else 1
    np.testing.assert_allclose(wn[:, light], 2.0 * np.array(ps), rtol=1e-9)
    np.testing.assert_allclose(zeta[:, light], Z_LIGHT, rtol=1e-9)
    np.testing.assert_allclose(wn[:, 1 - light], W_HEAVY, rtol=1e-9)
