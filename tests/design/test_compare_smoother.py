"""compare_shapers with the 'smoother' candidate: smoother_design on the
same modes, scored with its exact V (checked by quadrature of the
kernel), its time centroid and no step."""

import numpy as np
import pytest
import scipy.integrate

import control_shapers as cs
from control_shapers.design.compare import compare_shapers
from control_shapers.plants.from_modes import ModeBand


def _quad(f, smoother):
    """integral_0^T f(t) w(t) dt by quadrature, piece by piece."""
    b = smoother.breakpoints
    return sum(scipy.integrate.quad(
        lambda t: f(t) * float(smoother.kernel(np.array([t]))[0]), lo, hi,
        epsabs=1e-14, epsrel=1e-12, limit=200, complex_func=True)[0]
        for lo, hi in zip(b[:-1], b[1:]))


def _vibration(smoother, wn, zeta):
    """V of a continuous kernel: the impulse formula with A_i -> w dt."""
    wd = wn * np.sqrt(1 - zeta ** 2)
    total = _quad(lambda t: np.exp((zeta * wn + 1j * wd) * t), smoother)
    return abs(total) * np.exp(-zeta * wn * smoother.duration)


def _check_row(row, vtol):
    smoother = row.shaper
    assert isinstance(smoother, cs.Smoother) and smoother.name == "smoother"
    assert row.duration == smoother.duration
    np.testing.assert_allclose(
        row.worst_vibration, _vibration(smoother, row.worst_wn,
                                        row.worst_zeta), rtol=1e-9)
    np.testing.assert_allclose(row.lag, _quad(lambda t: t, smoother),
                               rtol=1e-10)
    assert row.peak_jerk == 0.0
    assert row.meets_vtol == (row.worst_vibration <= vtol * (1 + 1e-6))


def test_a_smoother_candidate_on_mode_estimates():
    band = ModeBand(2.0, 0.02, (1.6, 2.4), (0.01, 0.03), 1.0)
    result = compare_shapers([band], ["ZV", "SI", "smoother"], vtol=0.05,
                             zeta_uncertain=True)
    assert [r.name for r in result] == ["ZV", "SI", "smoother"]
    row = result["smoother"]
    _check_row(row, 0.05)
    assert row.meets_vtol
    # Its worst V is the largest over the band's grid (by quadrature at a
    # few points; the exact V everywhere).
    wn = np.linspace(1.6, 2.4, 9)
    for zeta in (0.01, 0.03):
        v = [_vibration(row.shaper, w, zeta) for w in wn]
        assert max(v) <= row.worst_vibration * (1 + 1e-9)
    assert "smoother" in str(result)
    line = next(x for x in str(result).splitlines() if "smoother" in x)
    assert line.split()[1] == "-"            # no impulses
    np.testing.assert_allclose(
        result.curves[2], row.shaper.residual_vibration(result.omega,
                                                        result.curve_zeta))


@pytest.mark.slow
def test_a_smoother_candidate_on_an_uncertain_plant():
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.02, k, k), {"k": (0.7, 1.3)},
        nominal={"k": 1.0}, vectorized=True)
    result = compare_shapers(plant, ["ZVD", "smoother"], vtol=0.05)
    row = result["smoother"]
    _check_row(row, 0.05)
    # The box's modes, by their closed form: wn = sqrt(k), zeta =
    # 0.01 / sqrt(k); the worst over a dense grid is the row's.
    k = np.linspace(0.7, 1.3, 2001)
    v = row.shaper.residual_vibration(np.sqrt(k), 0.01 / np.sqrt(k))
    np.testing.assert_allclose(row.worst_vibration, v.max(), rtol=1e-6)
    assert row.meets_vtol


def test_the_smoother_is_not_a_default_candidate():
    band = ModeBand(2.0, 0.02, (1.8, 2.2), (0.02, 0.02), 1.0)
    assert "smoother" not in [r.name for r in compare_shapers([band])]
