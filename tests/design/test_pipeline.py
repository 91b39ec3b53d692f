"""From a measurement to a robust shaper, end to end: estimate_modes on a
simulated test, then si_from_modes, uncertain_plant_from_modes with
minimax_design, and compare_shapers, each judged on the TRUE plant with the
classic residual vibration written out here."""

import control as ct
import numpy as np
import pytest

import control_shapers as cs

W1, Z1, W2, Z2 = 2.0, 0.02, 7.0, 0.05
VTOL = 0.05


def true_vibration(shaper, wn, zeta):
    """|sum A_i exp(zeta wn t_i) exp(j wd t_i)| exp(-zeta wn t_n) / sum A_i."""
    amps = np.asarray(shaper.amplitudes)
    times = np.asarray(shaper.times)
    wd = wn * np.sqrt(1 - zeta ** 2)
    phasor = np.sum(amps * np.exp(zeta * wn * (times - times[-1])
                                  + 1j * wd * times))
    return abs(phasor) / abs(amps.sum())


@pytest.fixture(scope="module")
def measured_modes():
    """Modes of a step test of the two-mode plant, 1 % noise, quantised."""
    plant = (ct.tf([W1 ** 2], [1, 2 * Z1 * W1, W1 ** 2])
             * ct.tf([W2 ** 2], [1, 2 * Z2 * W2, W2 ** 2]))
    t = np.arange(0.0, 60.0, 0.05)
    y = ct.step_response(plant, t).outputs
    rng = np.random.default_rng(7)
    y = y + 0.01 * np.std(y) * rng.standard_normal(t.size)
    y = np.round(y / 1e-4) * 1e-4            # a sensor's LSB
    return cs.estimate_modes((t, y, np.ones_like(t)))


def test_estimated_modes_bracket_the_truth(measured_modes):
    assert len(measured_modes) == 2
    for mode, wn, zeta in zip(measured_modes, (W1, W2), (Z1, Z2)):
        assert abs(mode.wn - wn) <= 0.01 * wn
        assert abs(mode.zeta - zeta) <= 0.2 * zeta


@pytest.mark.slow
def test_si_from_modes_holds_on_the_true_plant(measured_modes):
    # The damping intervals too: the tolerance must hold for the true
    # damping, which is only known to lie in its interval.
    result = cs.si_from_modes(measured_modes, vtol=VTOL, widen=2.0,
                              zeta_uncertain=True)
    assert result.success
    si = result.shaper
    for wn, zeta in ((W1, Z1), (W2, Z2)):
        assert true_vibration(si, wn, zeta) <= VTOL * (1 + 1e-6)
    # Shorter than the cascade of one SI per mode.
    assert si.duration <= result.cascade.duration * (1 + 1e-9)


def test_uncertain_plant_from_modes_feeds_minimax(measured_modes):
    # By default the damping intervals are parameters too.
    assert cs.uncertain_plant_from_modes(measured_modes).names == (
        "wn0", "wn1", "zeta0", "zeta1")
    plant = cs.uncertain_plant_from_modes(measured_modes, widen=3.0,
                                          zeta_uncertain=False)
    assert plant.names == ("wn0", "wn1")
    for k, mode in enumerate(measured_modes):
        assert plant.lower[k] < mode.wn < plant.upper[k]
    result = cs.minimax_design(plant, num_impulses=5, grid=7)
    assert np.isfinite(result.max_cost)
    # The design cancels both modes of the true plant far better than an
    # unshaped step does (V = 1).
    for wn, zeta in ((W1, Z1), (W2, Z2)):
        assert true_vibration(result.shaper, wn, zeta) < 0.1


def test_compare_shapers_on_estimates(measured_modes):
    table = cs.compare_shapers(measured_modes, ["ZV", "ZVD", "EI"],
                               vtol=VTOL, widen=3.0)
    assert [row.name for row in table] == ["ZV", "ZVD", "EI"]
    assert table.recommended.meets_vtol
    for row in table:
        # The table's worst V over the bands bounds the true plant's V
        # (the true frequencies are inside the bands).
        truth = max(true_vibration(row.shaper, W1, Z1),
                    true_vibration(row.shaper, W2, Z2))
        assert truth <= row.worst_vibration * (1 + 0.05) + 1e-3
