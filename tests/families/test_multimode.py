"""Multi-mode time-delay filters from poles (paper Eqs. 6-7) and the
minimax designer on a plant with two flexible modes."""

import control as ct
import numpy as np
import pytest

import control_shapers as cs
from control_shapers.plants._poles import underdamped_modes


def pole(wn, zeta):
    return -zeta * wn + 1j * wn * np.sqrt(1 - zeta ** 2)


TWO = [pole(1.0, 0.05), pole(2.5, 0.02)]
THREE = [pole(1.0, 0.05), pole(1.7, 0.02), pole(4.1, 0.03)]


def cascade(poles, order):
    out = None
    for p in poles:
        f = cs.TimeDelayFilter(abs(p), -p.real / abs(p), order=order)
        out = f if out is None else out * f
    return out


@pytest.mark.parametrize("poles", [TWO, THREE])
@pytest.mark.parametrize("multiplicity", [1, 2])
def test_from_poles_cancels_and_is_shorter_than_cascade(poles, multiplicity):
    tdf = cs.from_poles(poles, multiplicity=multiplicity)
    s = np.array(poles)
    k = len(poles) * multiplicity + 1
    assert len(tdf) == k
    np.testing.assert_allclose(tdf.amplitudes.sum(), 1.0, rtol=1e-12)
    assert np.all(tdf.amplitudes > 0) and tdf.times[0] == 0
    assert np.abs(tdf(s)).max() < 1e-10
    assert np.abs(tdf(np.conj(s))).max() < 1e-10
    if multiplicity == 2:
        dH = (tdf.amplitudes * -tdf.times * np.exp(-np.multiply.outer(
            s, tdf.times))).sum(axis=-1)
        assert np.abs(dH).max() < 1e-10
    ref = cascade(poles, multiplicity)
    assert tdf.duration < ref.duration
    assert len(tdf) < len(ref)
    # Zero residual vibration of every mode, like the cascade.
    for p in poles:
        wn, zeta = abs(p), -p.real / abs(p)
        assert tdf.residual_vibration(wn, zeta) < 1e-10
        assert ref.residual_vibration(wn, zeta) < 1e-10
    np.testing.assert_allclose(tdf.wn, np.abs(s))


def test_from_poles_one_mode_is_time_delay_filter():
    assert cs.from_poles([pole(1.0, 0.1)]) == cs.TimeDelayFilter(1.0, 0.1)
    assert cs.from_poles([pole(1.0, 0.1)], multiplicity=2) == \
        cs.TimeDelayFilter(1.0, 0.1, order=2)


def test_from_poles_of_system_ignores_real_poles_and_conjugates():
    sys = ct.tf([1], [1, 0.1, 1]) * ct.tf([6.25], [1, 0.1, 6.25]) * \
        ct.tf([1], [1, 3])
    tdf = cs.from_poles(sys)
    assert tdf.poles.size == 2
    listed = cs.from_poles(list(ct.poles(sys)))
    assert listed == tdf
    assert np.abs(tdf(ct.poles(sys)[np.abs(ct.poles(sys).imag) > 0])).max() \
        < 1e-10


def test_from_poles_errors():
    with pytest.raises(ValueError, match="stable"):
        cs.from_poles([0.1 + 1j])
    with pytest.raises(ValueError, match="no complex"):
        cs.from_poles([-1.0, -2.0])
    with pytest.raises(ValueError, match="must not be empty"):
        cs.from_poles([])
    with pytest.raises(TypeError, match="poles must be"):
        cs.from_poles(["a"])
    with pytest.raises(ValueError, match="multiplicity must be >= 1"):
        cs.from_poles(TWO, multiplicity=0)


# -- minimax on a chain with two flexible modes -------------------------------
def chain(k1, k2=1.5, c=0.02):
    """Three unit masses in a chain: mass 1 is position-driven (its
    position is the command), masses 2 and 3 hang on springs k1, k2 with
    dampers; outputs the positions of masses 2 and 3."""
    M = np.eye(2)
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    C = c * np.array([[2.0, -1.0], [-1.0, 1.0]])
    return cs.MechanicalSystem(M, C, K, [k1, 0.0])


def test_minimax_two_mode_chain_beats_cascade():
    plant = cs.UncertainPlant(chain, {"k1": (0.8, 1.2)}, nominal={"k1": 1.0})
    sys = plant.plant().to_ss()
    modes = underdamped_modes(sys)
    assert len(modes) == 2
    cascade_zvd = cs.ZVD(*modes[0]) * cs.ZVD(*modes[1])
    robust = cs.from_poles(sys, multiplicity=2)
    result = cs.minimax_design(plant, initial=robust)
    assert result.success
    box = plant.grid(801)
    worst_cascade = cs.residual_energy(plant, cascade_zvd, box).max()
    worst_minimax = cs.residual_energy(plant, result.shaper, box).max()
    np.testing.assert_allclose(worst_minimax, result.max_cost, rtol=1e-4)
    assert worst_minimax < 0.7 * worst_cascade
    assert result.shaper.duration < cascade_zvd.duration
