"""The residual of the modes that ring: modal weight, mode selection, the
output Gramian at extreme frequencies, rigid bodies and the initial guess.

References are independent of the modal machinery: the ringing amplitude
of an unshaped step from partial fractions of the transfer function, the
classic residual vibration formula written out here, simulation with
``ct.forced_response`` and quadrature of the free response.
"""

import warnings

import control as ct
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers import paper
from control_shapers.design.minimax import _guess, _ringing_upper
from control_shapers.plants.modes import _refuse_rigid_body, _rigid_body


def mode(wn, zeta):
    """Unit-DC second-order factor."""
    return ct.tf([wn ** 2], [1, 2 * zeta * wn, wn ** 2])


def classic_v(amps, times, wn, zeta):
    """Residual vibration ratio, written out (Singh-Vadali)."""
    wd = wn * np.sqrt(1 - zeta ** 2)
    amps, times = np.asarray(amps), np.asarray(times)
    e = np.exp(zeta * wn * times)
    C = np.sum(amps * e * np.cos(wd * times))
    S = np.sum(amps * e * np.sin(wd * times))
    return np.exp(-zeta * wn * times[-1]) * np.hypot(C, S)


def step_ring_amplitudes(G):
    """Ringing amplitude 2 |Res_{s=p} G(s)/s| of every pole p (Im p > 0) of
    a SISO transfer function with simple poles, from its polynomials."""
    num = np.asarray(G.num[0][0], float)
    den = np.asarray(G.den[0][0], float)
    poles = np.roots(den)
    upper = poles[poles.imag > 1e-9 * np.abs(poles)]
    res = np.polyval(num, upper) / (np.polyval(np.polyder(den), upper)
                                    * upper)
    order = np.argsort(np.abs(upper))
    return upper[order], 2 * np.abs(res[order])


def similar(sys, seed):
    """The same plant in random orthogonal state coordinates."""
    sys = ct.ss(sys)
    rng = np.random.default_rng(seed)
    T, _ = np.linalg.qr(rng.standard_normal((sys.nstates, sys.nstates)))
    return ct.ss(T.T @ sys.A @ T, T.T @ sys.B, sys.C @ T, sys.D)


def series(*factors):
    """A well-conditioned realisation: the factors' realisations in
    series (a companion form of the product loses digits)."""
    sys = ct.ss(factors[0])
    for f in factors[1:]:
        sys = ct.series(sys, ct.ss(f))
    return sys


SERVO_FLEX = mode(2.0, 0.6) * mode(20.0, 0.02)


# -- the modal weight -----------------------------------------------------------

@settings(deadline=None, max_examples=40)
@given(st.integers(0, 2 ** 31 - 1))
def test_shaped_amplitude_is_unshaped_times_vibration_ratio(seed):
    """a_k(shaped) = a_k(unshaped) V_k for every selected mode, so that
    F = sqrt(sum_k (a_k V_k)^2 / 2); a_k from partial fractions, V_k from
    Shaper.residual_vibration."""
    rng = np.random.default_rng(seed)
    nmodes = int(rng.integers(1, 4))
    wn = np.sort(rng.uniform(0.5, 20.0, nmodes))
    zeta = rng.uniform(0.0, 0.25, nmodes)
    factors = [ct.tf([1.0], [1.0, rng.uniform(0.5, 5.0)])]   # a real pole
    factors += [mode(w, z) for w, z in zip(wn, zeta)]
    G = factors[0]
    for f in factors[1:]:
        G = G * f
    k = int(rng.integers(1, 6))
    amps = rng.uniform(-0.5, 1.0, k)
    amps /= amps.sum()
    times = np.concatenate([[0.0], np.sort(rng.uniform(0.0, 3.0, k - 1))])
    shaper = cs.Shaper(amps, times)
    poles, a0 = step_ring_amplitudes(G)
    V = np.array([classic_v(amps, times, abs(p), -p.real / abs(p))
                  for p in poles])
    np.testing.assert_allclose(
        V, shaper.residual_vibration(np.abs(poles), -poles.real /
                                     np.abs(poles)), rtol=1e-9, atol=1e-12)
    expected = np.sqrt(np.sum((a0 * V) ** 2) / 2)
    plant = similar(series(*factors), seed)
    # Every mode, by index: the default rule drops the modes that hardly
    # ring in the output (shapers.ring_share).
    Q = cs.modal_weight(plant, modes=list(range(nmodes)))
    F = cs.residual_energy(plant, shaper, Q=Q)
    np.testing.assert_allclose(F, expected, rtol=1e-7, atol=1e-12)


def test_modal_weight_is_the_ringing_amplitude_of_a_simulation():
    """After the shaper ends, y - y_f of a one-mode plant is
    a exp(-sigma t) cos(wd t + phi): its envelope is sqrt(2) F."""
    wn, zeta = 3.0, 0.05
    sys = mode(wn, zeta)
    shaper = cs.Shaper([0.5, 0.2, 0.3], [0.0, 0.4, 0.9])
    F = cs.residual_energy(sys, shaper)
    dt = 1e-4
    timepts = np.arange(0.0, 0.9 + 2 * np.pi / wn, dt)
    sysd = ct.sample_system(ct.ss(sys), dt, "zoh")
    u = np.zeros_like(timepts)
    for a, t in zip(shaper.amplitudes, shaper.times):
        u[int(round(t / dt)):] += a
    resp = ct.forced_response(sysd, timepts, u)
    after = timepts >= 0.9
    tau = timepts[after] - 0.9
    envelope = np.abs(resp.outputs[after] - 1.0) * np.exp(zeta * wn * tau)
    np.testing.assert_allclose(envelope.max(), np.sqrt(2) * F, rtol=1e-5)


def test_default_weight_ignores_the_servo_pair():
    # The unshaped step rings in the flexible mode only; the servo pair
    # (zeta 0.6) is the intended motion.
    poles, a0 = step_ring_amplitudes(SERVO_FLEX)
    F = cs.residual_energy(SERVO_FLEX, cs.Shaper([1.0], [0.0]))
    np.testing.assert_allclose(F, a0[1] / np.sqrt(2), rtol=1e-9)
    # A ZV on the flexible mode leaves nothing, whatever the servo does.
    zv = cs.ZV(20.0, 0.02)
    # (to the sqrt(eps) floor of a quadratic form whose weight annihilates
    # the servo pair's large share of the error)
    assert cs.residual_energy(SERVO_FLEX, zv) < 1e-7 * F
    # Selecting both modes counts both.
    both = cs.modal_weight(SERVO_FLEX, modes=[0, 1])
    F2 = cs.residual_energy(SERVO_FLEX, cs.Shaper([1.0], [0.0]), Q=both)
    np.testing.assert_allclose(F2, np.sqrt(np.sum(a0 ** 2) / 2), rtol=1e-9)


def test_modal_weight_is_symmetric_psd_rank_two_per_mode():
    Q = cs.modal_weight(SERVO_FLEX, modes=[0, 1])
    np.testing.assert_allclose(Q, Q.T, atol=1e-12 * np.abs(Q).max())
    eig = np.linalg.eigvalsh(Q)
    assert eig[0] > -1e-10 * eig[-1]
    assert np.linalg.matrix_rank(Q, tol=1e-9 * eig[-1]) == 4
    one = cs.modal_weight(SERVO_FLEX)
    assert np.linalg.matrix_rank(one, tol=1e-9 * np.abs(one).max()) == 2


def test_several_outputs_use_the_two_norm():
    G = ct.ss(mode(2.0, 0.05))
    two = ct.ss(G.A, G.B, np.vstack([G.C, 2 * G.C]), np.zeros((2, 1)))
    F1 = cs.residual_energy(G, cs.Shaper([1.0], [0.0]))
    F2 = cs.residual_energy(two, cs.Shaper([1.0], [0.0]))
    np.testing.assert_allclose(F2, np.sqrt(5) * F1, rtol=1e-12)


def test_repeated_modes_are_one_mode():
    # Two identical, decoupled modes seen by one output: amplitudes add.
    G = ct.ss(mode(2.0, 0.05))
    A = scipy.linalg.block_diag(G.A, G.A)
    B = np.vstack([G.B, 0.5 * G.B])
    C = np.hstack([G.C, G.C])
    sys = ct.ss(A, B, C, 0)
    F = cs.residual_energy(sys, cs.Shaper([1.0], [0.0]))
    np.testing.assert_allclose(
        F, 1.5 * cs.residual_energy(G, cs.Shaper([1.0], [0.0])), rtol=1e-9)
    assert cs.ringing_modes(sys)[0].size == 1


def test_mechanical_system_keeps_its_energy():
    plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    _, _, Q, _, _ = cs.residual_model(plant)
    np.testing.assert_allclose(Q, plant.energy_weight())
    with pytest.raises(ct.ControlArgument, match="MechanicalSystem"):
        cs.residual_model(plant, modes=[0])
    # A plain builder of MechanicalSystems: the energy, also after
    # with_target; an explicit mode selection is refused.
    uncertain = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {"k": (0.7, 1.3)})
    for p in (uncertain, uncertain.with_target([1.0])):
        np.testing.assert_allclose(p.residual_models([[1.0]])[2][0],
                                   plant.energy_weight())
    selected = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {"k": (0.7, 1.3)},
        modes=[0])
    with pytest.raises(ct.ControlArgument, match="MechanicalSystem"):
        selected.residual_models([[1.0]])
    with pytest.raises(ct.ControlArgument, match="vectorized"):
        cs.UncertainPlant(lambda k: cs.MechanicalSystem(1.0, 0.2, k, k),
                          {"k": (0.7, 1.3)}, vectorized=True, zeta_max=0.1)
    with pytest.raises(ct.ControlArgument, match="do not combine"):
        cs.UncertainPlant(lambda k: SERVO_FLEX, {"k": (0.7, 1.3)},
                          Q="output", modes=[1])


# -- selection -----------------------------------------------------------------

def test_selection_by_damping_index_and_band():
    # In a unit-DC cascade the 30 rad/s mode's step ringing is 1e-3 of
    # the 1 rad/s mode's (it rings 5 times fewer periods too): it does
    # not ring by the default rule, and is still selected by index.
    cascade = mode(1.0, 0.01) * mode(5.0, 0.5) * mode(30.0, 0.05)
    np.testing.assert_allclose(cs.ringing_modes(cascade)[0], [1.0])
    np.testing.assert_allclose(cs.ringing_modes(cascade, modes=2)[0], [30.0])
    # The same poles, each mode seen in the output.
    G = mode(1.0, 0.01) + mode(5.0, 0.5) + mode(30.0, 0.05)
    wn, zeta = cs.ringing_modes(G)
    np.testing.assert_allclose(wn, [1.0, 30.0])
    np.testing.assert_allclose(zeta, [0.01, 0.05])
    np.testing.assert_allclose(cs.ringing_modes(G, modes=[1])[0], [5.0])
    np.testing.assert_allclose(cs.ringing_modes(G, omega_band=(2, 40))[0],
                               [5.0, 30.0])
    np.testing.assert_allclose(
        cs.ringing_modes(G, omega_band=(2, np.inf), zeta_max=0.1)[0], [30.0])
    np.testing.assert_allclose(cs.ringing_modes(G, zeta_max=0.6)[0],
                               [1.0, 5.0, 30.0])
    ct.set_defaults("shapers", ring_zeta=0.02)
    np.testing.assert_allclose(cs.ringing_modes(G)[0], [1.0])
    ct.set_defaults("shapers", ring_zeta=-0.1)
    with pytest.raises(ValueError, match=r"shapers.ring_zeta must be in"):
        cs.ringing_modes(G)
    ct.set_defaults("shapers", ring_zeta="0.3")
    with pytest.raises(TypeError, match="shapers.ring_zeta must be a real"):
        cs.residual_energy(G, cs.ZV(1.0, 0.01))


def test_selection_reaches_residual_model_and_uncertain_plant():
    G = mode(1.0, 0.01) * mode(30.0, 0.05)
    _, _, Q, _, _ = cs.residual_model(G, modes=1)
    np.testing.assert_allclose(Q, cs.modal_weight(G, modes=1))
    plant = cs.UncertainPlant(lambda k: mode(k, 0.01) * mode(30.0, 0.05),
                              {"k": (0.9, 1.1)}, omega_band=(10, 100))
    F = cs.residual_energy(plant, cs.Shaper([1.0], [0.0]), [[0.9], [1.1]])
    poles, a0 = step_ring_amplitudes(mode(0.9, 0.01) * mode(30.0, 0.05))
    np.testing.assert_allclose(F[0], a0[1] / np.sqrt(2), rtol=1e-8)
    again = plant.with_target(None)
    np.testing.assert_allclose(
        cs.residual_energy(again, cs.Shaper([1.0], [0.0]), [[0.9]]), F[:1])


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(modes=[0], zeta_max=0.1), ct.ControlArgument, "modes="),
    (dict(modes=[2]), ValueError, r"modes must be indices in \[0, 1\]"),
    (dict(modes=[-1]), ValueError, "modes must be >= 0"),
    (dict(modes="0"), TypeError, "modes must be an integer"),
    (dict(modes=[]), ValueError, "at least one mode"),
    (dict(zeta_max=1.5), ValueError, r"zeta_max must be in \[0, 1\]"),
    (dict(zeta_max="x"), TypeError, "zeta_max must be a real number"),
    (dict(omega_band=(5, 1)), ValueError, "omega_band must be"),
    (dict(omega_band=3.0), TypeError, "omega_band must be a pair"),
    (dict(omega_band=(-1, 3)), ValueError, r"omega_band\[0\] must be >= 0"),
    (dict(omega_band=(100, 200)), ValueError, "no lightly damped mode"),
])
def test_selection_errors(kwargs, error, match):
    G = mode(1.0, 0.01) * mode(30.0, 0.05)
    with pytest.raises(error, match=match):
        cs.modal_weight(G, **kwargs)


def test_no_lightly_damped_mode_falls_back_or_says_what_to_do():
    G = mode(2.0, 0.6) * ct.tf([1], [1, 1])
    # By default a plant without a lightly damped mode rings in all of its
    # modes: here the one pole pair (partial fractions).
    poles, a0 = step_ring_amplitudes(G)
    np.testing.assert_allclose(cs.ringing_modes(G), [[2.0], [0.6]])
    F = cs.residual_energy(G, cs.Shaper([1.0], [0.0]))
    np.testing.assert_allclose(F, a0[0] / np.sqrt(2), rtol=1e-9)
    assert cs.residual_energy(G, cs.ZV(2.0, 0.6)) < 1e-7 * F
    # An explicit threshold that selects nothing says what to do.
    with pytest.raises(ValueError, match=r"no lightly damped mode.*pass Q="):
        cs.residual_model(G, zeta_max=0.3)
    # The output energy remains available.
    assert cs.residual_energy(G, cs.Shaper([1.0], [0.0]), Q="output") > 0
    with pytest.raises(ValueError, match="unstable"):
        cs.modal_weight(ct.tf([1], [1, -0.2, 1]))


# -- user weights ----------------------------------------------------------------

def test_semidefinite_user_weight_is_accepted():
    Q = cs.modal_weight(SERVO_FLEX)
    shaper = cs.Shaper([0.6, 0.4], [0.0, 0.1])
    np.testing.assert_allclose(cs.residual_energy(SERVO_FLEX, shaper, Q=Q),
                               cs.residual_energy(SERVO_FLEX, shaper),
                               rtol=1e-12)
    plant = cs.UncertainPlant(lambda k: SERVO_FLEX, {"k": (0, 1)}, Q=Q)
    np.testing.assert_allclose(cs.residual_energy(plant, shaper)[0],
                               cs.residual_energy(SERVO_FLEX, shaper))


def test_bad_user_weights_are_refused():
    sys = ct.ss(SERVO_FLEX)
    n = sys.nstates
    with pytest.raises(ValueError, match="symmetric"):
        cs.residual_model(sys, Q=np.triu(np.ones((n, n))))
    with pytest.raises(ValueError, match="positive semidefinite"):
        cs.residual_model(sys, Q=-np.eye(n))
    # A weight on the real-pole state only of a plant with an oscillatory
    # mode and a real pole (block-diagonal realisation): it sees no mode.
    osc = ct.ss(mode(2.0, 0.05))
    A = scipy.linalg.block_diag(osc.A, [[-1.0]])
    blind = np.zeros((3, 3))
    blind[2, 2] = 1.0
    with pytest.raises(ValueError, match="sees none of the plant's "
                                         "oscillatory modes"):
        cs.residual_model(ct.ss(A, [[1], [0], [1]], [[0, 1, 1]], 0), Q=blind)
    with pytest.raises(ValueError, match="Q must be"):
        cs.residual_model(sys, Q="gramian")
    with pytest.raises(ct.ControlDimension, match="Q must be 4x4"):
        cs.residual_model(sys, Q=np.eye(3))
    with pytest.raises(TypeError, match="Q must be"):
        cs.residual_model(sys, Q=[[1j, 0], [0, 1]])
    with pytest.raises(ValueError, match="Q must be finite"):
        cs.residual_model(sys, Q=np.full((n, n), np.nan))


# -- very fast and very slow modes ----------------------------------

def output_energy_reference(wn, zeta):
    """F of an unshaped step with the output weight: 1/2 int (y-1)^2 dt by
    quadrature in the time normalised by wn."""
    wd = np.sqrt(1 - zeta ** 2)

    def err2(tau):
        return (np.exp(-zeta * tau) * (np.cos(wd * tau)
                                       + zeta / wd * np.sin(wd * tau))) ** 2

    val, _ = scipy.integrate.quad(err2, 0, np.inf, epsabs=0, epsrel=1e-12,
                                  limit=500)
    return np.sqrt(0.5 * val / wn)


@pytest.mark.parametrize("wn", [1e-6, 1e-3, 1.0, 1e3, 1e6])
@pytest.mark.parametrize("realise", ["tf", "ss-similar"])
def test_extreme_frequencies_to_1e6_relative(wn, realise):
    zeta = 0.1
    if realise == "tf":
        sys = mode(wn, zeta)
    else:
        # Well-scaled states (y, y'/wn), rotated: the tf realisation's
        # states differ in scale by wn**2, which a rotation would mix.
        sys = similar(ct.ss(wn * np.array([[0, 1], [-1, -2 * zeta]]),
                            [[0], [wn]], [[1, 0]], 0), 7)
    step = cs.Shaper([1.0], [0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        F_out = cs.residual_energy(sys, step, Q="output")
        F_modal = cs.residual_energy(sys, step)
        # A ZV designed 10 % off: V from the classic formula.
        zv = cs.ZV(1.1 * wn, zeta)
        F_zv = cs.residual_energy(sys, zv)
    np.testing.assert_allclose(F_out, output_energy_reference(wn, zeta),
                               rtol=1e-6)
    # Unshaped ringing amplitude of a unit-DC mode: 1 / sqrt(1 - zeta^2).
    a0 = 1 / np.sqrt(1 - zeta ** 2)
    np.testing.assert_allclose(F_modal, a0 / np.sqrt(2), rtol=1e-6)
    v = classic_v(zv.amplitudes, zv.times, wn, zeta)
    np.testing.assert_allclose(F_zv, v * a0 / np.sqrt(2), rtol=1e-6)


def test_issue11_example_and_design_are_not_zero():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        F = cs.residual_energy(ct.tf([1e12], [1, 2e5, 1e12]),
                               cs.Shaper([1], [0]), Q="output")
    np.testing.assert_allclose(F, 0.00114017542509914, rtol=1e-6)
    plant = cs.UncertainPlant(lambda w: mode(w, 0.1), {"w": (0.8e6, 1.2e6)},
                              Q="output")
    ct.set_defaults("shapers", check_grid=201)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        result = cs.minimax_design(plant, grid=9)
    assert result.max_cost > 1e-6


@pytest.mark.parametrize("Q", [None, "output"])
def test_minimax_design_is_scale_invariant(Q):
    """The same design, in units of 1/w0, from 1e-6 to 1e6 rad/s; the
    output-weight energy scales as 1/sqrt(w0)."""
    ct.set_defaults("shapers", check_grid=201)   # (restored after the test)
    designs = []
    for w0 in (1e-6, 1.0, 1e6):
        plant = cs.UncertainPlant(lambda w: mode(w, 0.1),
                                  {"w": (0.8 * w0, 1.2 * w0)}, Q=Q)
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            result = cs.minimax_design(plant, grid=9)
        assert result.success
        scale = np.sqrt(w0) if Q == "output" else 1.0
        designs.append((result.shaper.times * w0, result.max_cost * scale))
    for times, cost in designs[::2]:
        np.testing.assert_allclose(times, designs[1][0], rtol=1e-6)
        np.testing.assert_allclose(cost, designs[1][1], rtol=1e-6)


def test_near_marginal_gramian_raises_not_zero():
    # Poles on the imaginary axis up to rounding: the Gramian does not
    # exist; it must raise, never give 0 or a silent warning.
    sys = ct.ss([[-1e-17, 1], [-1, -1e-17]], [[0], [1]], [[1, 0]], 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="Gramian|stable"):
            cs.residual_energy(sys, cs.Shaper([1.0], [0.0]), Q="output")


def test_output_gramian_matches_lyapunov_at_unit_scale():
    sys = ct.ss(SERVO_FLEX)
    A, C = np.asarray(sys.A), np.asarray(sys.C)
    ref = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    _, _, Q, _, _ = cs.residual_model(sys, Q="output")
    np.testing.assert_allclose(Q, (ref + ref.T) / 2, rtol=1e-9,
                               atol=1e-12 * np.abs(ref).max())


# -- rigid bodies -------------------------------------------------------------

def two_mass_force(k=1.0):
    """Two masses and a spring, force on mass 1 (rigid body + one mode),
    with a target and a virtual spring (Example B's plant)."""
    return cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)),
                               [[k, -k], [-k, k]], [1.0, 0.0],
                               target=[1.0, 1.0], virtual_spring=[1.0, 0.0])


def test_rigid_body_plant_is_refused_by_minimax():
    plant = cs.UncertainPlant(two_mass_force, {"k": (0.7, 1.3)},
                              nominal={"k": 1.0})
    with pytest.raises(ValueError, match="rigid-body mode.*shape the "
                                         "reference of a closed loop.*"
                                         "bangbang_design"):
        cs.minimax_design(plant, initial=cs.ZVD(np.sqrt(2.0)))
    with pytest.raises(ValueError, match="^tolerance_design: .*rigid-body"):
        _refuse_rigid_body(paper.floating_oscillator(), "tolerance_design")
    with pytest.raises(ValueError, match="rigid-body"):
        _refuse_rigid_body(cs.residual_model(two_mass_force()), "design")
    _refuse_rigid_body(cs.residual_model(SERVO_FLEX), "design")


def test_rigid_body_detection():
    A, B, Q, _, _ = cs.residual_model(two_mass_force())
    assert _rigid_body(A, B, Q)
    # A pole at the origin the input does not drive.
    assert not _rigid_body(np.zeros((1, 1)), np.zeros(1), np.eye(1))
    # ... or the weight does not see: the modal weight of a motor with a
    # flexible load sees the flexible mode only.
    motor = ct.tf([1], [1, 0]) * mode(10.0, 0.02)
    Am, Bm, Qm, _, _ = cs.residual_model(motor, target=np.zeros(3))
    assert not _rigid_body(Am, Bm, Qm)
    assert _rigid_body(Am, Bm, np.eye(3))
    # Stable plants and the paper's Example A have none.
    A, B, Q, _, _ = cs.residual_model(cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0))
    assert not _rigid_body(A, B, Q)
    A, B, Q, _, _ = cs.residual_model(SERVO_FLEX)
    assert not _rigid_body(A, B, Q)


# -- the initial guess ------------------------------------------------------------

def _default_initial(plant, k):
    """The documented minimax start with `k` impulses, without a duration
    bound."""
    return _guess(plant, _ringing_upper(plant), k)[0]


def test_default_initial_cancels_the_ringing_mode():
    def build(k):
        return mode(2.0, 0.6) * mode(k, 0.02)
    zv = cs.ZV(20.0, 0.02)
    for Q in (None, "output"):
        plant = cs.UncertainPlant(build, {"k": (18.0, 22.0)},
                                  nominal={"k": 20.0}, Q=Q)
        np.testing.assert_allclose(_default_initial(plant, 3).times,
                                   (zv ** 2).times, rtol=1e-9)
    # Two ringing modes and k - 1 = 2 m: the multi-mode filter of both.
    two = cs.UncertainPlant(lambda k: mode(2.0, 0.05) * mode(k, 0.02),
                            {"k": (18.0, 22.0)}, nominal={"k": 20.0})
    guess = _default_initial(two, 5)
    for wn, zeta in [(2.0, 0.05), (20.0, 0.02)]:
        assert classic_v(guess.amplitudes, guess.times, wn, zeta) < 1e-9
    # The design starts there.
    ct.set_defaults("shapers", check_grid=101)
    result = cs.minimax_design(plant, num_impulses=3, grid=5)
    np.testing.assert_allclose(result.initial.times, (zv ** 2).times,
                               rtol=1e-9)


# -- from_plant -------------------------------------------------------------------

def test_from_plant_least_damped_and_most_resonant():
    # Mode 0: wn 1, zeta 0.2; mode 1: wn 5, zeta 0.05, small residue.
    G = mode(1.0, 0.2) * ct.tf([0.02, 1], [1]) * mode(5.0, 0.05)
    least = cs.from_plant(G, mode="least_damped")
    np.testing.assert_allclose([least.wn, least.zeta], [5.0, 0.05])
    # The resonance |H(j wd)| / |H(0)| of each mode, from the polynomials.
    num, den = G.num[0][0], G.den[0][0]
    peaks = []
    for wn, zeta in [(1.0, 0.2), (5.0, 0.05)]:
        wd = wn * np.sqrt(1 - zeta ** 2)
        peaks.append(abs(np.polyval(num, 1j * wd) / np.polyval(den, 1j * wd))
                     / abs(num[-1] / den[-1]))
    most = cs.from_plant(G, mode="most_resonant")
    expected = [(1.0, 0.2), (5.0, 0.05)][int(np.argmax(peaks))]
    np.testing.assert_allclose([most.wn, most.zeta], expected)
    # The same choice for the ZOH-sampled plant and with an integrator.
    for sys in (ct.sample_system(ct.ss(G), 0.01, "zoh"),
                ct.tf([1], [1, 0]) * G):
        np.testing.assert_allclose(
            cs.ZV.from_plant(sys, mode="most_resonant").wn, expected[0],
            rtol=1e-6)
    with pytest.raises(ValueError, match="mode must be"):
        cs.from_plant(G, mode="loudest")
    with pytest.raises(ValueError, match="DC gain"):
        cs.from_plant(ct.tf([1, 0], [1]) * G, mode="most_resonant")


# -- one rule, every user -----------------------------------------------------------

def closed_loop(kp=0.8):
    """A motor with a flexible load (10 rad/s, zeta 0.02) under
    proportional position control, built with ct.interconnect."""
    motor = ct.tf([100.0], [1, 1, 0]) * ct.tf([1], [1, 0.4, 100.0])
    P = ct.tf2ss(motor, inputs="u", outputs="y", name="P")
    K = ct.tf2ss(ct.tf([kp], [1]), inputs="e", outputs="u", name="K")
    error = ct.summing_junction(inputs=["r", "-y"], output="e")
    return ct.interconnect([P, K, error], inputs="r", outputs="y")


def lightly_damped(den):
    """(wn, zeta) of the roots with Im > 0 and zeta <= 0.3 of a
    characteristic polynomial, by increasing wn (numpy only)."""
    roots = np.roots(den)
    upper = roots[roots.imag > 1e-9]
    wn, zeta = np.abs(upper), -upper.real / np.abs(upper)
    keep = zeta <= 0.3
    order = np.argsort(wn[keep])
    return wn[keep][order], zeta[keep][order]


def selected_by_every_user(fixed, uncertain):
    """The undamped natural frequencies of the modes that ring, as each
    user of the rule selects them."""
    out = {"ringing_modes": cs.ringing_modes(fixed)[0],
           "from_plant": np.array([cs.from_plant(fixed).wn])}
    comparison = cs.compare_shapers(uncertain, ["ZV"], num=5)
    out["compare_shapers"] = np.array([m.wn for m in comparison.modes])
    guess = _default_initial(uncertain, 2)
    out["minimax initial"] = np.array([np.pi / guess.times[-1]])
    return out


def test_two_mode_plant_every_user_selects_the_flexible_mode():
    fixed = mode(2.0, 0.6) * mode(7.0, 0.05)
    uncertain = cs.UncertainPlant(lambda k: mode(2.0, 0.6) * mode(k, 0.05),
                                  {"k": (6.0, 8.0)}, nominal={"k": 7.0})
    for user, wn in selected_by_every_user(fixed, uncertain).items():
        # The ZV half period is pi / wd: compare wd for the guess.
        expected = 7.0 * np.sqrt(1 - 0.05 ** 2) if user == "minimax initial" \
            else 7.0
        np.testing.assert_allclose(wn, [expected], rtol=1e-9, err_msg=user)
    design = cs.tolerance_design(fixed, vtol=0.05)
    assert design.modes == (1,)
    np.testing.assert_allclose(cs.mode_samples(fixed, modes=design.modes)[0],
                               [[7.0]], rtol=1e-12)
    assert cs.tolerance_design(uncertain, vtol=0.05, grid=5).modes == (1,)


def test_closed_loop_every_user_selects_the_flexible_mode():
    # s (s + 1) (s^2 + 0.4 s + 100) + 0.8 * 100: a servo pair (zeta about
    # 0.56) and the flexible mode near 10 rad/s.
    den = np.polymul(np.polymul([1, 0], [1, 1]), [1, 0.4, 100.0])
    den[-1] += 80.0
    wn, zeta = lightly_damped(den)
    assert wn.size == 1
    fixed = closed_loop()
    uncertain = cs.UncertainPlant(closed_loop, {"kp": (0.7, 0.9)},
                                  nominal={"kp": 0.8})
    wd = wn[0] * np.sqrt(1 - zeta[0] ** 2)
    for user, found in selected_by_every_user(fixed, uncertain).items():
        expected = wd if user == "minimax initial" else wn[0]
        np.testing.assert_allclose(found, [expected], rtol=1e-8,
                                   err_msg=user)
    np.testing.assert_allclose(cs.from_plant(fixed).zeta, zeta[0], rtol=1e-8)
    design = cs.tolerance_design(fixed, vtol=0.05)
    np.testing.assert_allclose(
        cs.mode_samples(fixed, modes=design.modes)[0], [wn], rtol=1e-8)


def test_rigid_body_is_no_mode_for_any_user():
    # A free motor (pole at the origin), a damped pair and a flexible mode.
    fixed = ct.tf([1], [1, 0]) * mode(3.0, 0.5) * mode(10.0, 0.02)
    uncertain = cs.UncertainPlant(
        lambda k: ct.tf([1], [1, 0]) * mode(3.0, 0.5) * mode(k, 0.02),
        {"k": (9.0, 11.0)}, nominal={"k": 10.0}, target=np.zeros(5))
    for user, found in selected_by_every_user(fixed, uncertain).items():
        expected = 10.0 * np.sqrt(1 - 0.02 ** 2) \
            if user == "minimax initial" else 10.0
        np.testing.assert_allclose(found, [expected], rtol=1e-9,
                                   err_msg=user)
    # The tolerance design refuses the rigid body itself (no filter brings
    # the plant to rest), not through the mode rule.
    with pytest.raises(ValueError, match="rigid-body"):
        cs.tolerance_design(fixed, vtol=0.05)


def test_default_threshold_falls_back_to_every_mode():
    fixed = mode(2.0, 0.5) * mode(7.0, 0.4)
    uncertain = cs.UncertainPlant(lambda k: mode(2.0, 0.5) * mode(k, 0.4),
                                  {"k": (6.0, 8.0)}, nominal={"k": 7.0})
    np.testing.assert_allclose(cs.ringing_modes(fixed)[0], [2.0, 7.0])
    assert cs.from_plant(fixed).wn == pytest.approx(2.0, rel=1e-12)
    assert cs.tolerance_design(fixed, vtol=0.05).modes == (0, 1)
    comparison = cs.compare_shapers(uncertain, ["ZV"], num=5)
    np.testing.assert_allclose([m.wn for m in comparison.modes], [2.0, 7.0])
    assert uncertain.mode_selection["zeta_max"] == 0.3
    # An explicit threshold does not fall back.
    with pytest.raises(ValueError, match="no lightly damped mode"):
        cs.ringing_modes(fixed, zeta_max=0.3)
