"""Plants as users build them: a crane under a stiff PD servo (through
ct.interconnect), the same behind a 15th-order Pade delay, a PID-closed
motor with a flexible load, and their ct.c2d versions.  The residual
engine balances ill-conditioned realisations and reads sampled plants as
their continuous-time equivalents; the ringing-mode rule ignores modes
that hardly ring in the output; a box with an unstable sample is refused
with the sample.  Values are checked against simulation
(ct.forced_response) and the closed-form residual vibration."""

import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.plants._adapt import as_state_matrices
from control_shapers.plants.modes import _mode_table, _plant_share, _ringing_index

G = 9.81


def crane_open(L):
    """Cart (10 kg, force input) with a 1 kg load on a rope of length L;
    outputs the cart and the load positions."""
    M, m = 10.0, 1.0
    A = [[0, 1, 0, 0], [0, 0, m * G / M, 0], [0, 0, 0, 1],
         [0, 0, -(M + m) * G / (M * L), 0]]
    B = [[0], [1 / M], [0], [-1 / (M * L)]]
    C = [[1, 0, 0, 0], [1, 0, L, 0]]
    return ct.ss(A, B, C, 0, inputs="u", outputs=["x", "y"])


def crane(L=1.0):
    """Reference -> load position, cart under a stiff filtered PD."""
    K = ct.ss(ct.tf([400.0, 4000.0], [0.005, 1]))
    K = ct.ss(K.A, K.B, K.C, K.D, inputs="e", outputs="u")
    err = ct.summing_junction(inputs=["r", "-x"], output="e")
    return ct.interconnect([crane_open(L), K, err], inputs="r", outputs="y")


def pade_crane(L=1.0, tau=0.1):
    return ct.series(ct.ss(ct.tf(*ct.pade(tau, 15))), crane(L))


def motor(k=400.0):
    """Motor (J 1) driving a load (J 0.5) through a shaft of stiffness k,
    PID on the motor angle; output the load angle."""
    J1, J2, c = 1.0, 0.5, 0.2
    A = [[0, 1, 0, 0], [-k / J1, -c / J1, k / J1, c / J1], [0, 0, 0, 1],
         [k / J2, c / J2, -k / J2, -c / J2]]
    P = ct.ss(A, [[0], [1 / J1], [0], [0]], [[1, 0, 0, 0], [0, 0, 1, 0]], 0,
              inputs="u", outputs=["th1", "th2"])
    K = ct.ss(ct.tf([10.0, 50.0, 20.0], [0.01, 1, 0]))
    K = ct.ss(K.A, K.B, K.C, K.D, inputs="e", outputs="u")
    err = ct.summing_junction(inputs=["r", "-th1"], output="e")
    return ct.interconnect([P, K, err], inputs="r", outputs="th2")


def crane_mode(L=1.0):
    """The rope mode (wn, zeta) of the closed loop, from its poles."""
    p = ct.poles(crane(L))
    p = p[(p.imag > 0) & (np.abs(p) < 10)]
    return float(np.abs(p[0])), float(-p[0].real / np.abs(p[0]))


def closed_form_v(shaper, wn, zeta):
    """|sum a_i exp(-zeta wn (T - t_i)) exp(j wd t_i)| / sum a_i."""
    a, t = np.asarray(shaper.amplitudes), np.asarray(shaper.times)
    wd = wn * np.sqrt(1 - zeta ** 2)
    return abs(np.sum(a * np.exp(-zeta * wn * (t[-1] - t) + 1j * wd * t))) \
        / a.sum()


def simulated_ring_amplitude(sys, wn, zeta, t0=5.0, t1=25.0):
    """Amplitude at t = 0 of the ringing of the unit step response of
    `sys` at the mode (wn, zeta), fitted on [t0, t1] after the fast
    dynamics have died out (ct.forced_response)."""
    t = np.linspace(0.0, t1, 20001)
    y = ct.forced_response(sys, t, np.ones_like(t)).outputs
    keep = t >= t0
    sigma, wd = zeta * wn, wn * np.sqrt(1 - zeta ** 2)
    tt = t[keep]
    basis = np.column_stack([np.exp(-sigma * tt) * np.cos(wd * tt),
                             np.exp(-sigma * tt) * np.sin(wd * tt),
                             np.ones_like(tt)])
    coef = np.linalg.lstsq(basis, y[keep], rcond=None)[0]
    return float(np.hypot(coef[0], coef[1]))


# -- ill-conditioned realisations ---------------------------------------------

def test_pade_crane_realisation_is_ill_conditioned():
    sys = pade_crane()
    assert np.abs(sys.A).max() > 1e30


def test_pade_crane_residual_energy_matches_simulation_and_closed_form():
    wn, zeta = crane_mode()
    shaper = cs.ZV(0.9 * wn, zeta)          # detuned: leaves a residual
    V = closed_form_v(shaper, wn, zeta)
    a0 = simulated_ring_amplitude(crane(), wn, zeta)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        F = cs.residual_energy(pade_crane(), shaper)
        worst, _ = cs.worst_residual(pade_crane(), shaper)
    # One mode rings: F**2 = (a0 V)**2 / 2.  The delay multiplies the
    # rope mode's residue by |e^{-tau s}| = e^{tau sigma} (the Pade-15 is
    # exact to rounding at 3 rad/s).
    assert F == pytest.approx(a0 * V / np.sqrt(2), rel=2e-3)
    assert worst == pytest.approx(F, rel=1e-12)
    assert F == pytest.approx(cs.residual_energy(crane(), shaper)
                              * np.exp(0.1 * zeta * wn), rel=1e-8)
    vib = cs.mode_residual_vibration(pade_crane(), shaper)
    assert vib == pytest.approx(V, rel=1e-6)


def test_pade_crane_minimax_design_equals_the_crane_design():
    box = {"L": (0.8, 1.2)}
    plain = cs.UncertainPlant(crane, box)
    delayed = cs.UncertainPlant(pade_crane, box)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        ref = cs.minimax_design(plain, num_impulses=3)
        res = cs.minimax_design(delayed, num_impulses=3)
    assert res.success and ref.success
    np.testing.assert_allclose(res.shaper.times, ref.shaper.times,
                               rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(res.shaper.amplitudes,
                               ref.shaper.amplitudes, rtol=1e-4, atol=1e-6)
    # Certified below the unshaped command, on the true modes.
    unit = cs.Shaper([1.0], [0.0])
    grid = delayed.grid(9)
    F = cs.residual_energy(delayed, res.shaper, grid)
    F0 = cs.residual_energy(delayed, cs.Shaper([1.0], [0.0]), grid)
    assert res.max_cost < F0.max()
    assert np.all(F <= res.max_cost * (1 + 1e-6))
    for row, f in zip(grid, F):
        wn, zeta = crane_mode(row[0])
        # The delay scales the residue by e^{tau sigma} (see above).
        a0 = np.sqrt(2) * cs.residual_energy(crane(row[0]), unit) \
            * np.exp(0.1 * zeta * wn)
        assert f == pytest.approx(a0 * closed_form_v(res.shaper, wn, zeta)
                                  / np.sqrt(2), rel=1e-6, abs=1e-12)


def test_engine_states_of_a_balanced_plant_are_in_its_own_coordinates():
    sys = pade_crane()
    shaper = cs.ZV(*crane_mode())
    x = cs.terminal_state(sys, shaper, t_final=shaper.duration + 1.0)
    # The output at the final time, against a simulation of the crane
    # delayed by the Pade's 0.1 s (the Pade-15 realisation itself cannot
    # be simulated in its own coordinates).
    T = shaper.duration + 1.0
    t = np.linspace(0.0, T, 40001)
    u = np.zeros_like(t)
    for a, ti in zip(shaper.amplitudes, shaper.times):
        u += a * (t >= ti + 0.1)
    y = ct.forced_response(crane(), t, u).outputs[-1]
    assert (sys.C @ x).item() == pytest.approx(y, rel=1e-3, abs=1e-4)


# -- sampled plants -------------------------------------------------------------

@pytest.mark.parametrize("build", [crane, motor])
def test_c2d_plant_has_the_modes_of_the_plant(build):
    sys = build()
    np.testing.assert_allclose(cs.ringing_modes(ct.c2d(sys, 0.002)),
                               cs.ringing_modes(sys), rtol=1e-9)
    wn, zeta = cs.ringing_modes(sys)
    shaper = cs.ZV(0.95 * wn[0], zeta[0])
    for func in (cs.residual_energy, cs.mode_residual_vibration):
        assert func(ct.c2d(sys, 0.002), shaper) == pytest.approx(
            func(sys, shaper), rel=1e-8)


def test_c2d_uncertain_plant_gives_the_same_minimax_design():
    box = {"L": (0.8, 1.2)}
    ref = cs.minimax_design(cs.UncertainPlant(crane, box), num_impulses=3)
    res = cs.minimax_design(cs.UncertainPlant(
        lambda L: ct.c2d(crane(L), 0.002), box), num_impulses=3)
    assert res.success and ref.success
    np.testing.assert_allclose(res.shaper.times, ref.shaper.times,
                               rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(res.shaper.amplitudes,
                               ref.shaper.amplitudes, rtol=1e-6, atol=1e-9)
    assert res.max_cost == pytest.approx(ref.max_cost, rel=1e-6)


@pytest.mark.slow
def test_c2d_uncertain_plant_gives_the_same_tolerance_design():
    box = {"L": (0.8, 1.2)}
    ref = cs.tolerance_design(cs.UncertainPlant(crane, box), vtol=0.05)
    res = cs.tolerance_design(cs.UncertainPlant(
        lambda L: ct.c2d(crane(L), 0.002), box), vtol=0.05)
    assert res.success and ref.success
    np.testing.assert_allclose(res.shaper.times, ref.shaper.times,
                               rtol=1e-6, atol=1e-9)
    for L in np.linspace(0.8, 1.2, 21):
        assert closed_form_v(res.shaper, *crane_mode(L)) <= 0.05 + 1e-6


@pytest.mark.parametrize("sys, where", [
    (ct.tf([1.0], [1.0, 0.5], 0.1) * ct.c2d(ct.tf([1], [1, 0.2, 1]), 0.1),
     "z = -0.5"),
    (ct.tf([1.0], [1.0, 0.0], 0.1) * ct.c2d(ct.tf([1], [1, 0.2, 1]), 0.1),
     "z = 0"),
])
def test_sampled_plant_without_continuous_equivalent_is_refused(sys, where):
    with pytest.raises(ValueError, match=r"continuous-time plant \(before "
                                         r"ct.c2d\)") as info:
        cs.residual_energy(sys, cs.ZV(1.0, 0.1))
    assert where in str(info.value)


@settings(deadline=None, max_examples=25)
@given(wn=st.floats(0.2, 50.0), zeta=st.floats(0.0, 0.25),
       dt_periods=st.floats(1e-3, 0.2), gain=st.floats(1e-6, 1e6))
def test_fuzz_c2d_residual_energy_equals_continuous(wn, zeta, dt_periods,
                                                    gain):
    sys = ct.tf([gain * wn ** 2], [1, 2 * zeta * wn, wn ** 2]) * \
        ct.tf([2.0], [1.0, 2.0])
    dt = dt_periods * 2 * np.pi / wn
    shaper = cs.ZV(1.1 * wn, zeta)
    F = cs.residual_energy(sys, shaper)
    # Sampled as a state-space model: a sampled transfer function's
    # polynomials, with roots clustered near z = 1, lose digits of their own.
    Fd = cs.residual_energy(ct.c2d(ct.ss(sys), dt), shaper)
    assert Fd == pytest.approx(F, rel=1e-6, abs=1e-12 * gain)


# -- which modes ring -------------------------------------------------------------

def mode(wn, zeta):
    return ct.tf([wn ** 2], [1, 2 * zeta * wn, wn ** 2])


def test_pade_artefact_does_not_ring():
    sys = pade_crane()
    wn, zeta = cs.ringing_modes(sys)
    np.testing.assert_allclose(wn, [crane_mode()[0]], rtol=1e-9)
    # The artefact pole pair (269.6 rad/s, zeta 0.27) is a mode, by index.
    every = cs.ringing_modes(sys, modes=list(range(8)))
    artefact = int(np.argmin(np.abs(every[0] - 269.6)))
    assert every[1][artefact] == pytest.approx(0.2705, abs=1e-3)
    assert cs.ringing_modes(sys, modes=artefact)[0] == pytest.approx(
        every[0][artefact])


def test_nearly_cancelled_pole_does_not_ring():
    # A 10 rad/s pole pair with a zero pair 0.1 % away.
    w = 10.0 * 1.001
    sys = mode(1.0, 0.01) * ct.tf([1, 2 * 0.01 * w, w * w],
                                  [w * w / 100 * 1, 0.2 * w * w / 100,
                                   w * w])
    np.testing.assert_allclose(cs.ringing_modes(sys)[0], [1.0], rtol=1e-9)
    np.testing.assert_allclose(cs.ringing_modes(sys, modes=[0, 1])[0],
                               [1.0, 10.0], rtol=1e-9)
    # A ZV on the 1 rad/s mode leaves the default residual at zero.
    assert cs.residual_energy(sys, cs.ZV(1.0, 0.01)) < 1e-10
    # With the threshold at 0, every mode rings again.
    ct.set_defaults("shapers", ring_share=0.0)
    try:
        np.testing.assert_allclose(cs.ringing_modes(sys)[0], [1.0, 10.0],
                                   rtol=1e-9)
    finally:
        cs.reset_defaults()


def test_motor_rings_at_its_flexible_mode():
    p = ct.poles(motor())
    p = p[(p.imag > 0) & (-p.real / np.abs(p) < 0.3)]
    np.testing.assert_allclose(cs.ringing_modes(motor())[0], np.abs(p),
                               rtol=1e-9)


@pytest.mark.parametrize("value, error", [(-0.1, ValueError), (1.0, ValueError),
                                          ("0.1", TypeError)])
def test_ring_share_default_is_checked(value, error):
    ct.set_defaults("shapers", ring_share=value)
    try:
        with pytest.raises(error, match="shapers.ring_share"):
            cs.ringing_modes(pade_crane())
    finally:
        cs.reset_defaults()


# -- unstable samples ---------------------------------------------------------------

def negative_damping_box():
    return cs.UncertainPlant(lambda c: cs.MechanicalSystem(1.0, c, 1.0, 1.0),
                             {"c": (-0.05, 0.1)})


@pytest.mark.parametrize("design", [
    lambda p: cs.minimax_design(p, num_impulses=3),
    lambda p: cs.tolerance_design(p, vtol=0.05),
    lambda p: cs.residual_energy(p, cs.ZV(1.0, 0.0), p.grid(5)),
])
def test_negative_damping_sample_is_refused_with_its_point(design):
    with pytest.raises(ValueError, match=r"\{'c': -0\.05\}.*negative "
                                         r"damping"):
        design(negative_damping_box())


def test_unstable_state_space_sample_is_refused_with_its_point():
    plant = cs.UncertainPlant(lambda a: ct.ss([[a]], [[1.0]], [[1.0]], 0)
                              * mode(1.0, 0.05), {"a": (-1.0, 0.5)})
    with pytest.raises(ValueError, match=r"\{'a': [0-9.e-]+\}.*unstable pole"):
        cs.minimax_design(plant, num_impulses=3)


def test_stable_box_with_a_rigid_body_is_not_refused():
    # A double integrator and a flexible mode in scrambled coordinates:
    # the rigid body's Jordan block splits its poles by about sqrt(eps).
    T = np.linalg.qr(np.random.default_rng(3).standard_normal((4, 4)))[0]

    def build(k):
        sys = ct.ss(ct.tf([1.0], [1.0, 0.0, 0.0]) * mode(k, 0.02))
        return ct.ss(T.T @ sys.A @ T, T.T @ sys.B, sys.C @ T, 0)

    plant = cs.UncertainPlant(build, {"k": (0.8, 1.2)}, target=np.zeros(4))
    models = plant.residual_models(plant.grid(5))
    assert models.N == 5


def test_designers_share_rule_selects_the_rope_mode_of_an_uncertain_plant():
    # The one-line rule a designer applies on its nominal mode table.
    plant = cs.UncertainPlant(pade_crane, {"L": (0.8, 1.2)})
    wn, zeta = (x[0] for x in _mode_table(as_state_matrices(plant),
                                          "nominal"))
    picked = _ringing_index(wn, zeta, share=_plant_share(plant, wn, zeta),
                            **plant.mode_selection)
    np.testing.assert_allclose(wn[picked], [crane_mode()[0]], rtol=1e-9)
    # Without the share, the damping rule alone keeps the artefact.
    assert 269.0 < wn[_ringing_index(wn, zeta)].max() < 270.0


@pytest.mark.slow
def test_pade_crane_tolerance_design_equals_the_crane_design():
    # The rope mode by index: tolerance_design's own mode table does not
    # yet weigh participation (see _plant_share).
    box = {"L": (0.8, 1.2)}
    ref = cs.tolerance_design(cs.UncertainPlant(crane, box), vtol=0.05,
                              modes=[0])
    res = cs.tolerance_design(cs.UncertainPlant(pade_crane, box), vtol=0.05,
                              modes=[0])
    assert res.success and ref.success
    np.testing.assert_allclose(res.shaper.times, ref.shaper.times,
                               rtol=1e-6, atol=1e-9)
    for L in np.linspace(0.8, 1.2, 41):
        assert closed_form_v(res.shaper, *crane_mode(L)) <= 0.05 * (1 + 1e-6)
