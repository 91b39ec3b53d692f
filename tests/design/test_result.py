"""Every designer returns a DesignResult with the same common fields; the
worst cases it reports are checked against the residual vibration ratio
written out here and against dense evaluations of the box."""

import warnings

import control as ct
import numpy as np
import pytest
from scipy.optimize import OptimizeResult

import control_shapers as cs
from control_shapers import paper

VTOL = 0.05
COMMON = ("shaper", "profile", "success", "status", "message", "nit", "nfev",
          "max_cost", "worst_params", "worst_vibration", "worst_modes",
          "worst_vibration_params", "limiting_mode", "bounds")


def independent_v(shaper, wn, zeta):
    """V = exp(-zeta wn T_n) |sum A_i exp(zeta wn t_i + j wd t_i)|."""
    a = np.asarray(shaper.amplitudes)
    t = np.asarray(shaper.times)
    wn = np.asarray(wn, dtype=float)[..., None]
    zeta = np.asarray(zeta, dtype=float)[..., None]
    wd = wn * np.sqrt(1 - zeta ** 2)
    phasor = np.sum(a * np.exp(zeta * wn * (t - t[-1]) + 1j * wd * t),
                    axis=-1)
    return np.abs(phasor)


def smd_modes(k):
    """wn and zeta of the paper's spring-mass-dashpot, m = 1, c = 0.2."""
    wn = np.sqrt(k)
    return wn, 0.1 / wn


def quiet(designer, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cs.ConvergenceWarning)
        return designer(*args, **kwargs)


def designs():
    """(label, result, plant or None) for every designer, small cases."""
    smd = paper.spring_mass_dashpot()
    return [
        ("minimax", cs.minimax_design(smd, num_impulses=3, grid=11), smd),
        ("bangbang", cs.bangbang_design(paper.floating_oscillator(), 3,
                                        objective="time", grid=11),
         paper.floating_oscillator()),
        ("tolerance", cs.tolerance_design(smd, vtol=VTOL, grid=11), smd),
        ("tolerance, fixed plant",
         cs.tolerance_design(ct.tf([4.0], [1, 0.4, 4.0]), vtol=VTOL), None),
        ("shortest_filter",
         cs.shortest_filter(np.linspace(0.8, 1.2, 21), 0.05, vtol=VTOL),
         None),
        ("si_from_modes",
         cs.si_from_modes([((1.8, 2.2), 0.02)], vtol=VTOL), None),
        ("smoother", cs.smoother_design(smd, vtol=VTOL, grid=11), smd),
        ("smoother, band", cs.smoother_design((1.8, 2.2), vtol=VTOL), None),
        ("scheduled", cs.scheduled_design(smd, "k", vtol=VTOL, num_cells=2),
         smd),
    ]


@pytest.fixture(scope="module")
def results():
    return {label: (result, plant) for label, result, plant in designs()}


def check_common_fields(result, plant):
    assert isinstance(result, cs.DesignResult)
    assert isinstance(result, OptimizeResult)
    for field in COMMON:
        assert field in result, field
    # Exactly one of the shaper and the profile.
    if "smoother" in result:
        assert result.shaper is None and result.profile is None
        assert isinstance(result.smoother, cs.Smoother)
    else:
        assert (result.shaper is None) != (result.profile is None)
    if result.shaper is not None:
        assert isinstance(result.shaper, (cs.Shaper, cs.ScheduledShaper))
    elif result.profile is not None:
        assert isinstance(result.profile, cs.BangBang)
    assert isinstance(result.success, bool)
    assert isinstance(result.status, int)
    assert (result.status == 0) == result.success
    assert isinstance(result.message, str) and result.message
    for count in (result.nit, result.nfev):
        assert count is None or (isinstance(count, int) and count >= 0)
    assert isinstance(result.max_cost, float)
    assert np.isfinite(result.max_cost) and result.max_cost >= 0
    assert isinstance(result.worst_params, dict)
    names = () if plant is None or not isinstance(
        plant, cs.UncertainPlant) else plant.names
    assert set(result.worst_params) == set(names)
    assert isinstance(result.worst_vibration, np.ndarray)
    assert result.worst_vibration.ndim == 1
    assert isinstance(result.worst_modes, np.ndarray)
    assert result.worst_modes.shape == (result.worst_vibration.size, 2)
    # Where each mode's worst is reached, and the mode that limits.
    points = result.worst_vibration_params
    assert isinstance(points, list)
    assert len(points) == result.worst_vibration.size
    for point in points:
        assert isinstance(point, dict) and set(point) == set(names)
    if result.worst_vibration.size:
        assert result.limiting_mode == int(np.argmax(result.worst_vibration))
        assert isinstance(result.limiting_mode, int)
    else:
        assert result.limiting_mode is None
    assert isinstance(result.bounds, dict) and result.bounds
    # The summary names the design and its outcome.
    text = repr(result)
    assert text.startswith("DesignResult(") and "success" in text


@pytest.mark.parametrize("label", [
    "minimax", "bangbang", "tolerance", "tolerance, fixed plant",
    "shortest_filter", "si_from_modes", "smoother", "smoother, band",
    "scheduled"])
def test_common_fields(results, label):
    result, plant = results[label]
    check_common_fields(result, plant)
    assert result.success


def test_counts_where_the_designer_counts(results):
    for label in ("minimax", "tolerance", "shortest_filter"):
        result = results[label][0]
        assert result.nit > 0 and result.nfev > 0, label
    assert results["si_from_modes"][0].nit is None


def test_bounds_in_force(results):
    minimax = results["minimax"][0]
    assert minimax.bounds["num_impulses"] == len(minimax.shaper) == 3
    # Positive amplitudes are the default.
    assert minimax.bounds["positive"] is True
    assert np.all(minimax.shaper.amplitudes >= 0)
    assert minimax.shaper.duration <= minimax.bounds["max_duration"] * (
        1 + 1e-9)
    bang = results["bangbang"][0]
    assert bang.bounds["num_switches"] == bang.profile.num_switches == 3
    assert bang.bounds["max_duration"] is None
    assert bang.worst_vibration.size == 0
    for label in ("tolerance", "shortest_filter", "si_from_modes"):
        result = results[label][0]
        assert result.bounds["vtol"] == VTOL and result.bounds["positive"]
        assert np.all(result.shaper.amplitudes >= 0)
    assert results["tolerance"][0].bounds["max_impulses"] == \
        ct.config.defaults["shapers.max_impulses"] == 16


def test_tolerance_worst_case_against_the_formula(results):
    result, _ = results["tolerance"]
    k = np.linspace(0.7, 1.3, 6001)
    v = independent_v(result.shaper, *smd_modes(k))
    # The certified worst case: at least the dense grid's, and reached.
    assert result.max_cost >= v.max() * (1 - 1e-9)
    assert result.max_cost == pytest.approx(v.max(), rel=1e-5)
    assert result.worst_vibration == pytest.approx([result.max_cost])
    # Where: the worst parameter value and the mode point agree.
    wn, zeta = smd_modes(result.worst_params["k"])
    assert independent_v(result.shaper, wn, zeta) == pytest.approx(
        result.max_cost, rel=1e-9)
    np.testing.assert_allclose(result.worst_modes[0], [wn, zeta], rtol=1e-9)


@pytest.mark.parametrize("label", ["tolerance", "minimax"])
def test_worst_vibration_params_against_the_formula(results, label):
    # Each mode's worst V is the closed form at the true mode of the
    # sample it names.
    result, _ = results[label]
    (point,) = result.worst_vibration_params
    wn, zeta = smd_modes(point["k"])
    assert result.worst_vibration[0] == pytest.approx(
        independent_v(result.shaper, wn, zeta), rel=1e-9)
    np.testing.assert_allclose(result.worst_modes[0], [wn, zeta], rtol=1e-9)
    assert result.limiting_mode == 0


def test_scheduled_worst_vibration_params_against_the_formula(results):
    # The worst V of the mode is the closed form, at the sample it names,
    # of the cell's shaper that covers that sample.
    result, _ = results["scheduled"]
    (point,) = result.worst_vibration_params
    wn, zeta = smd_modes(point["k"])
    cell = int(np.argmax([c.max_cost for c in result.cells]))
    assert result.worst_vibration[0] == pytest.approx(
        independent_v(result.cells[cell].shaper, wn, zeta), rel=1e-9)
    np.testing.assert_allclose(result.worst_modes[0], [wn, zeta], rtol=1e-9)


def test_smoother_worst_vibration_params_against_the_smoother(results):
    result, _ = results["smoother"]
    (point,) = result.worst_vibration_params
    assert point == result.worst_params
    wn, zeta = smd_modes(point["k"])
    assert result.worst_vibration[0] == pytest.approx(
        float(result.smoother.residual_vibration(wn, zeta)), rel=1e-9)
    k = np.linspace(0.7, 1.3, 6001)
    v = result.smoother.residual_vibration(*smd_modes(k))
    assert result.worst_vibration[0] == pytest.approx(v.max(), rel=1e-3)
    assert v.max() <= VTOL * (1 + 1e-3)


def test_minimax_worst_vibration_against_the_formula(results):
    result, plant = results["minimax"]
    k = np.linspace(0.7, 1.3, 6001)
    v = independent_v(result.shaper, *smd_modes(k))
    # On the fine check grid (1001 points): within its resolution.
    assert result.worst_vibration == pytest.approx([v.max()], rel=1e-4)
    wn, zeta = result.worst_modes[0]
    assert zeta == pytest.approx(0.1 / wn, rel=1e-9)
    # max_cost is the worst residual energy over the box.
    dense = cs.residual_energy(plant, result.shaper, {"k": k})
    assert result.max_cost >= dense.max() * (1 - 1e-9)
    assert result.max_cost == pytest.approx(dense.max(), rel=1e-6)


def test_point_designs_report_mode_points(results):
    result, _ = results["shortest_filter"]
    w = np.linspace(0.8, 1.2, 21)
    v = independent_v(result.shaper, w, 0.05)
    assert result.max_cost == pytest.approx(v.max(), rel=1e-12)
    np.testing.assert_allclose(result.worst_modes, [[w[np.argmax(v)], 0.05]])
    si, _ = results["si_from_modes"]
    wn, zeta = si.worst_modes[0]
    assert 1.8 <= wn <= 2.2 and zeta == 0.02
    assert independent_v(si.shaper, wn, zeta) == pytest.approx(si.max_cost,
                                                               rel=1e-9)


# -- designs that cannot be certified ----------------------------------------
def failures():
    smd = paper.spring_mass_dashpot()
    return {
        "minimax": lambda: cs.minimax_design(smd, num_impulses=3, grid=11,
                                             maxiter=1),
        "bangbang": lambda: cs.bangbang_design(
            paper.floating_oscillator(), 3, objective="time", grid=11,
            max_duration=3.0),
        "tolerance": lambda: cs.tolerance_design(smd, vtol=0.001, grid=11,
                                                 max_impulses=2),
        "shortest_filter": lambda: cs.shortest_filter(
            np.linspace(0.8, 1.2, 41), 0.05, vtol=0.01, num_impulses=2),
    }


@pytest.mark.parametrize("label", sorted(failures()))
def test_success_false_when_not_certified(label):
    with pytest.warns(cs.ConvergenceWarning):
        result = failures()[label]()
    check_common_fields(result, None if label == "shortest_filter" else
                        (paper.floating_oscillator() if label == "bangbang"
                         else paper.spring_mass_dashpot()))
    assert result.success is False and result.status == 1
    assert result.message


def test_si_from_modes_not_certified_with_too_few_impulses():
    ct.set_defaults("shapers", max_impulses=2)
    try:
        result = quiet(cs.si_from_modes, [((1.0, 3.0), 0.0)], vtol=0.01)
    finally:
        cs.reset_defaults()
    check_common_fields(result, None)
    assert result.success is False and "no shaper" in result.message
    assert len(result.shaper) == 2
    w = np.linspace(1.0, 3.0, 2001)
    assert independent_v(result.shaper, w, 0.0).max() == pytest.approx(
        result.max_cost, rel=1e-6)
    assert result.max_cost > 0.01


def test_removed_names():
    for name in ("MinimaxResult", "BangBangResult", "ToleranceShaper",
                 "MultiModeSI"):
        assert not hasattr(cs, name)
    assert not hasattr(cs.SI, "from_plant")
    assert not hasattr(cs.SI, "from_modes")
    assert not hasattr(cs.UncertainPlant, "from_modes")
