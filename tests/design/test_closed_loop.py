"""Acceptance on a user's closed loop: a PID-closed motor with a
flexible load, shaft stiffness uncertain by +-30 %.

The judge is independent of the designer: the flexible mode's undamped
natural frequency and damping from the poles of every plant sample of a
dense grid of the box, and the classic residual vibration formula
written out here.
"""

import control as ct
import numpy as np
import pytest
from example_plants import closed_loop

import control_shapers as cs

K_NOM = 25.0


def flexible_mode(k):
    """(wn, zeta) of the least damped oscillatory pole pair."""
    poles = np.linalg.eigvals(closed_loop(k).A)
    upper = poles[poles.imag > 0]
    zeta = -upper.real / np.abs(upper)
    p = upper[np.argmin(zeta)]
    return abs(p), -p.real / abs(p)


def vibration(shaper, wn, zeta):
    wd = wn * np.sqrt(1 - zeta ** 2)
    a, t = shaper.amplitudes, shaper.times
    e = np.exp(zeta * wn * t)
    return np.exp(-zeta * wn * t[-1]) * np.hypot(
        np.sum(a * e * np.cos(wd * t)), np.sum(a * e * np.sin(wd * t)))


BOX = np.linspace(0.7 * K_NOM, 1.3 * K_NOM, 241)


@pytest.fixture(scope="module")
def modes():
    return [flexible_mode(k) for k in BOX]


@pytest.fixture(scope="module")
def design():
    plant = cs.UncertainPlant(closed_loop, {"k": (0.7 * K_NOM, 1.3 * K_NOM)},
                              nominal={"k": K_NOM})
    return plant, cs.minimax_design(plant)


def test_model_has_a_servo_pair_and_a_ringing_mode():
    wn, zeta = ct.damp(closed_loop(K_NOM), doprint=False)[:2]
    osc = zeta < 1
    assert np.any(osc & (zeta > 0.6)) and np.any(osc & (zeta < 0.05))
    np.testing.assert_allclose(cs.ringing_modes(closed_loop(K_NOM))[0],
                               [flexible_mode(K_NOM)[0]], rtol=1e-9)


@pytest.mark.slow
def test_default_minimax_beats_zvd_on_the_flexible_mode(design, modes):
    plant, result = design
    assert result.success
    wn0, zeta0 = flexible_mode(K_NOM)
    zvd = cs.ZVD(wn0, zeta0)
    V = np.array([vibration(result.shaper, w, z) for w, z in modes])
    V_zvd = np.array([vibration(zvd, w, z) for w, z in modes])
    # < 4 % of the flexible mode's vibration over the whole box ...
    assert V.max() < 0.04
    # ... where ZVD leaves more, at no more than 1.5x its duration.
    assert V.max() < V_zvd.max()
    assert result.shaper.duration <= 1.5 * zvd.duration
    # The initial guess cancelled the flexible mode, not the servo pair.
    np.testing.assert_allclose(result.initial.times,
                               (cs.ZV(wn0, zeta0) ** 2).times, rtol=1e-9)


@pytest.mark.slow
def test_closed_form_residual_matches_forced_response(design):
    """The state at the end of the shaped move, by ZOH simulation on a grid
    holding every impulse time, equals the closed form; the residual F is
    the ringing amplitude of the flexible mode over sqrt(2)."""
    plant, result = design
    worst = plant.plant(result.worst_params)
    dt = result.shaper.duration / 500
    shaper = result.shaper.digitize(dt)
    timepts = np.arange(0, shaper.duration + 0.6, dt)
    resp = cs.shaped_response(worst, shaper, timepts, return_x=True)
    i_end = int(round(shaper.duration / dt))
    x_sim = resp.states[:, i_end]
    np.testing.assert_allclose(x_sim, cs.terminal_state(worst, shaper),
                               rtol=1e-8, atol=1e-10)
    # The flexible mode's amplitude: F sqrt(2) = a_unshaped V.
    wn, zeta = flexible_mode(result.worst_params["k"])
    F_step = cs.residual_energy(worst, cs.Shaper([1.0], [0.0]))
    np.testing.assert_allclose(cs.residual_energy(worst, shaper),
                               F_step * vibration(shaper, wn, zeta),
                               rtol=1e-8)
