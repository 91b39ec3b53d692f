"""Tests of control_shapers.validation.simulate (shaped_response and the measured
residual vibration).

Shapers are built here from their formulas (not from families.py), and
python-control is called positionally so that the tests run on 0.10.1 too.
"""

import re
import warnings

import control as ct
import numpy as np
import pytest
import scipy.integrate
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.exceptions import RoundingWarning


def zv(wn, zeta):
    wd = wn * np.sqrt(1 - zeta ** 2)
    K = np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2))
    return cs.Shaper(np.array([1, K]) / (1 + K), [0, np.pi / wd], name="ZV")


def zvd(wn, zeta):
    return (zv(wn, zeta) * zv(wn, zeta)).with_name("ZVD")


def ei(wn, V=0.05):
    T = 2 * np.pi / wn
    return cs.Shaper([(1 + V) / 4, (1 - V) / 2, (1 + V) / 4], [0, T / 2, T],
                     name="EI")


def mode(wn, zeta, name="mode"):
    return ct.tf([wn ** 2], [1, 2 * zeta * wn, wn ** 2], name=name)


CASES = [(2 * np.pi * 0.7, 0.05), (1.0, 0.1)]
FAMILIES = {"ZV": zv, "ZVD": zvd, "EI": lambda wn, zeta: ei(wn)}


# -- residual vibration agreement ----------------------------------------------
@pytest.mark.parametrize("wn, zeta", CASES)
@pytest.mark.parametrize("family", sorted(FAMILIES))
@pytest.mark.parametrize("ratio", [1.0, 0.8, 1.2])
def test_measured_matches_residual_vibration(wn, zeta, family, ratio):
    shaper = FAMILIES[family](wn, zeta)
    w = ratio * wn                       # the actual mode (off-design too)
    resp = cs.shaped_response(mode(w, zeta), shaper)
    measured = cs.measured_residual_vibration(resp, w, zeta)
    expected = shaper.residual_vibration(w, zeta)
    if ratio != 1.0 or family == "EI":
        assert expected > 0.01           # the comparison can fail
    np.testing.assert_allclose(measured, expected, rtol=0, atol=1e-9)


def test_unshaped_step_has_unit_residual_vibration():
    wn, zeta = 1.0, 0.1
    resp = cs.shaped_response(mode(wn, zeta), cs.Shaper([1.0], [0.0]))
    np.testing.assert_allclose(
        cs.measured_residual_vibration(resp, wn, zeta), 1.0, atol=1e-9)


def test_measured_with_static_gain_step_size_and_hz():
    wn, zeta = 2 * np.pi * 0.7, 0.05
    shaper = zv(wn, zeta)
    plant = 3.0 * mode(1.2 * wn, zeta)
    resp = cs.shaped_response(plant, shaper, None, 2.5)
    np.testing.assert_allclose(resp.outputs[-1], 7.5, rtol=1e-2)
    measured = cs.measured_residual_vibration(resp, 1.2 * wn, zeta)
    np.testing.assert_allclose(
        measured, shaper.residual_vibration(1.2 * wn, zeta), atol=1e-9)


def test_measured_after_later_start_and_without_shaper_attribute():
    wn, zeta = 1.0, 0.1
    shaper = zvd(wn, zeta)
    resp = cs.shaped_response(mode(1.2 * wn, zeta), shaper)
    expected = shaper.residual_vibration(1.2 * wn, zeta)
    later = cs.measured_residual_vibration(
        resp, 1.2 * wn, zeta, after=shaper.duration + 7.3)
    np.testing.assert_allclose(later, expected, atol=1e-9)
    del resp.shaper                  # end of command found from the inputs
    np.testing.assert_allclose(
        cs.measured_residual_vibration(resp, 1.2 * wn, zeta), expected,
        atol=1e-9)


def test_measured_errors():
    wn, zeta = 1.0, 0.1
    shaper = zv(wn, zeta)
    resp = cs.shaped_response(mode(wn, zeta), shaper)
    with pytest.raises(ValueError, match="after must be >="):
        cs.measured_residual_vibration(resp, wn, zeta, after=0.1)
    with pytest.raises(ValueError, match="fewer than 4 samples"):
        cs.measured_residual_vibration(resp, wn, zeta, after=resp.time[-2])
    with pytest.raises(ValueError, match="output must be < 1"):
        cs.measured_residual_vibration(resp, wn, zeta, output=1)
    with pytest.raises(ValueError, match="zeta must be in"):
        cs.measured_residual_vibration(resp, wn, 1.5)
    with pytest.raises(TypeError, match="TimeResponseData"):
        cs.measured_residual_vibration(resp.outputs, wn, zeta)
    zero = cs.shaped_response(mode(wn, zeta), shaper, None, 0.0)
    with pytest.raises(ValueError, match="settles at zero"):
        cs.measured_residual_vibration(zero, wn, zeta)


# -- ZOH exactness against the continuous method -------------------------------
def analytic_step(t, wn, zeta):
    """Unit step response of the second-order mode (t >= 0)."""
    wd = wn * np.sqrt(1 - zeta ** 2)
    t = np.maximum(t, 0.0)
    return 1 - np.exp(-zeta * wn * t) * (
        np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


def analytic_shaped(t, shaper, wn, zeta):
    return sum(a * analytic_step(t - ti, wn, zeta) * (t >= ti - 1e-12)
               for a, ti in shaper)


def test_zoh_is_exact_and_continuous_error_is_first_order():
    wn, zeta = 1.0, 0.1
    shaper = zvd(wn, zeta)
    plant = mode(1.2 * wn, zeta)
    resp = cs.shaped_response(plant, shaper)
    exact = analytic_shaped(resp.time, shaper, 1.2 * wn, zeta)
    np.testing.assert_allclose(resp.outputs, exact, rtol=0, atol=1e-12)

    errors = []
    for samples in (50, 100, 200, 400):
        ct.set_defaults("shapers", samples_per_period=samples)
        zoh = cs.shaped_response(plant, shaper)
        cont = cs.shaped_response(plant, shaper, method="continuous")
        np.testing.assert_array_equal(zoh.time, cont.time)
        exact = analytic_shaped(zoh.time, shaper, 1.2 * wn, zeta)
        np.testing.assert_allclose(zoh.outputs, exact, rtol=0, atol=1e-12)
        errors.append(np.abs(cont.outputs - exact).max())
    errors = np.array(errors)
    assert errors[0] > 1e-3
    # halving dt halves the error: O(dt)
    np.testing.assert_allclose(errors[:-1] / errors[1:], 2.0, rtol=0.05)


def test_continuous_method_residual_error_shrinks_with_dt():
    wn, zeta = 2 * np.pi * 0.7, 0.05
    shaper = zv(wn, zeta)
    expected = shaper.residual_vibration(1.2 * wn, zeta)
    errs = []
    for samples in (50, 200):
        ct.set_defaults("shapers", samples_per_period=samples)
        resp = cs.shaped_response(mode(1.2 * wn, zeta), shaper,
                                  method="continuous")
        errs.append(abs(cs.measured_residual_vibration(
            resp, 1.2 * wn, zeta) - expected))
    assert errs[0] > 1e-3 and errs[1] < errs[0] / 3


# -- default grid ----------------------------------------------------------------
def test_default_grid_contains_impulse_times():
    wn, zeta = 2 * np.pi * 0.7, 0.05
    for shaper in (zv(wn, zeta), zvd(wn, zeta), ei(wn)):
        resp = cs.shaped_response(mode(1.2 * wn, zeta), shaper)
        t = resp.time
        dt = t[1] - t[0]
        assert t[0] == 0.0
        steps = np.asarray(shaper.times) / dt
        np.testing.assert_allclose(steps, np.rint(steps), atol=1e-9)
        # at least samples_per_period samples per period of the mode
        assert dt <= 2 * np.pi / (1.2 * wn) / 50 * (1 + 1e-12)
        # 5..10 periods of the mode after the shaper
        period = 2 * np.pi / (1.2 * wn)
        assert 5 * period <= t[-1] - shaper.duration <= 10 * period + dt


def test_default_grid_incommensurate_times_warn():
    shaper = cs.Shaper([0.5, 0.3, 0.2], [0.0, 1.0, np.sqrt(2)])
    with pytest.warns(RoundingWarning, match="not multiples of the sample"):
        resp = cs.shaped_response(mode(1.0, 0.1), shaper)
    dt = resp.time[1] - resp.time[0]
    np.testing.assert_allclose(resp.inputs,
                               shaper.digitize(dt).shape(resp.time, 1.0))


def test_off_grid_family_shaper_keeps_zero_vibration():
    # The digitised ZV keeps its zero at the design mode, so the ZOH
    # simulation on a grid that misses its impulse still comes to rest.
    wn, zeta = 1.0, 0.1
    t = np.arange(0, 40, 0.1)
    with pytest.warns(RoundingWarning, match="shaper.digitize"):
        resp = cs.shaped_response(mode(wn, zeta), cs.ZV(wn, zeta), t)
    V = cs.measured_residual_vibration(resp, wn, zeta)
    assert V < 1e-9


def test_user_timepts_off_grid_warn_for_zoh_only():
    shaper = zv(1.0, 0.1)
    t = np.arange(0, 30, 0.1)
    with pytest.warns(RoundingWarning, match="splits those impulses"):
        cs.shaped_response(mode(1.0, 0.1), shaper, t)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cs.shaped_response(mode(1.0, 0.1), shaper, t, method="continuous")


def test_integrator_plant_uses_shaper_time_scale():
    shaper = cs.Shaper([0.5, 0.5], [0.0, 2.0])
    resp = cs.shaped_response(ct.tf([1], [1, 0]), shaper)
    assert resp.time[-1] == pytest.approx(4.0)
    ramp = np.where(resp.time < 2, 0.5 * resp.time, resp.time - 1.0)
    np.testing.assert_allclose(resp.outputs, ramp, atol=1e-12)
    with pytest.raises(ValueError, match="pass timepts"):
        cs.shaped_response(ct.tf([1], [1, 0]), cs.Shaper([1.0], [0.0]))


# -- results ---------------------------------------------------------------------
def test_result_inputs_names_and_title():
    wn, zeta = 1.0, 0.1
    shaper = zv(wn, zeta)
    t = np.arange(0, 40, shaper.duration / 20)
    u = np.sin(0.3 * t)
    resp = cs.shaped_response(mode(wn, zeta, name="P"), shaper, t, u)
    assert isinstance(resp, ct.TimeResponseData)
    np.testing.assert_array_equal(resp.time, t)
    np.testing.assert_allclose(resp.inputs, shaper.shape(t, u))
    assert resp.sysname == "P, ZV"
    assert resp.title == "Shaped response of P with ZV"
    assert resp.shaper is shaper
    unnamed = cs.shaped_response(mode(wn, zeta, name="P"),
                                 shaper.with_name(None), t, u)
    assert unnamed.sysname == "P"
    assert unnamed.title == "Shaped response of P"


def test_generic_plant_names_left_out_of_titles():
    # python-control names an unnamed system sys[k] (sys[k]$sampled once
    # sampled): a title reads without it.
    shaper = zv(1.0, 0.1)
    t = np.arange(0, 40, shaper.duration / 20)
    plant = ct.ss(ct.tf([1.0], [1.0, 0.2, 1.0]))
    assert plant.name.startswith("sys[")
    resp = cs.shaped_response(plant, shaper, t)
    assert (resp.sysname, resp.title) == ("ZV", "Shaped response with ZV")
    bare = cs.shaped_response(plant, shaper.with_name(None), t)
    assert bare.title == "Shaped response"
    assert bare.sysname == plant.name
    sampled = ct.sample_system(plant, shaper.duration / 20)
    assert "$sampled" in sampled.name
    assert cs.shaped_response(sampled, shaper, t).title == (
        "Shaped response with ZV")
    named = cs.shaped_response(ct.ss(plant, name="sys"), shaper, t)
    assert named.title == "Shaped response of sys with ZV"


def test_transfer_function_and_state_space_agree():
    wn, zeta = 1.0, 0.1
    shaper = ei(wn)
    tf = mode(wn, zeta)
    r_tf = cs.shaped_response(tf, shaper)
    r_ss = cs.shaped_response(ct.ss(tf), shaper, r_tf.time)
    np.testing.assert_allclose(r_tf.outputs, r_ss.outputs, atol=1e-12)


def test_return_x_squeeze_initial_state():
    wn, zeta = 1.0, 0.1
    sys = ct.ss(mode(wn, zeta))
    shaper = zv(wn, zeta)
    resp = cs.shaped_response(sys, shaper, return_x=True, squeeze=False)
    t, y, x = resp
    assert y.shape == (1, t.size) and x.shape == (2, t.size)
    x0 = np.array([1.0, -0.5])
    moved = cs.shaped_response(sys, shaper, None, 0.0, initial_state=x0)
    free = ct.initial_response(sys, moved.time, x0)
    np.testing.assert_allclose(moved.outputs, free.outputs, atol=1e-10)


def test_mimo_state_space_shapes_every_input():
    wn, zeta = 1.0, 0.1
    shaper = zv(wn, zeta)
    A = [[0, 1, 0, 0], [-1, -0.2, 0, 0], [0, 0, 0, 1], [0, 0, -4, -0.4]]
    B = [[0, 0], [1, 0], [0, 0], [0, 4]]
    C = [[1, 0, 0, 0], [0, 0, 1, 0]]
    sys = ct.ss(A, B, C, np.zeros((2, 2)), name="two")
    resp = cs.shaped_response(sys, shaper)
    assert resp.inputs.shape == (2, resp.time.size)
    for row in resp.inputs:
        np.testing.assert_allclose(row, shaper.shape(resp.time, 1.0))
    # mode 1 is the design mode: no vibration after the shaper
    after = resp.time >= shaper.duration
    np.testing.assert_allclose(resp.outputs[0, after], 1.0, atol=1e-9)
    t = resp.time
    u = np.vstack([np.ones_like(t), 2 * np.ones_like(t)])
    both = cs.shaped_response(sys, shaper, t, u)
    np.testing.assert_allclose(both.inputs[1], 2 * shaper.shape(t, 1.0))
    np.testing.assert_allclose(both.outputs[1, -1], 2.0, atol=0.05)
    tr = cs.shaped_response(sys, shaper, t, u.T, transpose=True)
    np.testing.assert_allclose(tr.outputs, both.outputs.T)


def test_discrete_plant():
    wn, zeta, dt = 1.0, 0.1, 0.05
    shaper = cs.Shaper([0.5, 0.5], [0.0, 3.0])
    sysd = ct.sample_system(ct.ss(mode(wn, zeta)), dt, 'zoh')
    resp = cs.shaped_response(sysd, shaper)
    np.testing.assert_allclose(np.diff(resp.time), dt)
    cont = cs.shaped_response(mode(wn, zeta), shaper, resp.time)
    np.testing.assert_allclose(resp.outputs, cont.outputs, atol=1e-12)
    with pytest.raises(ValueError, match="not multiples of the plant's"):
        cs.shaped_response(sysd, cs.Shaper([0.5, 0.5], [0.0, 3.01]))
    with pytest.raises(ValueError, match="plant's sample time"):
        cs.shaped_response(sysd, shaper, np.arange(0, 10, 0.1))
    with pytest.raises(ValueError, match="continuous-time plant"):
        cs.shaped_response(sysd, shaper, method="continuous")


# -- errors ----------------------------------------------------------------------
def test_errors():
    shaper = zv(1.0, 0.1)
    plant = mode(1.0, 0.1)
    mimo_tf = ct.tf([[[1], [1]], [[1], [2]]],
                    [[[1, 1], [1, 2]], [[1, 3], [1, 4]]])
    with pytest.raises(ct.ControlMIMONotImplemented, match="StateSpace"):
        cs.shaped_response(mimo_tf, shaper)
    with pytest.raises(ValueError, match="uniformly spaced"):
        cs.shaped_response(plant, shaper, [0, 0.1, 0.3, 0.4])
    with pytest.raises(ValueError, match="method must be 'zoh' or"):
        cs.shaped_response(plant, shaper, method="foh")
    with pytest.raises(TypeError, match="unrecognized keyword.*bogus"):
        cs.shaped_response(plant, shaper, bogus=1)
    with pytest.raises(TypeError, match="shaper must be a Shaper"):
        cs.shaped_response(plant, [0.5, 0.5])
    with pytest.raises(TypeError, match="plant must be"):
        cs.shaped_response("plant", shaper)
    with pytest.raises(ct.ControlArgument, match="timepts must be given"):
        cs.shaped_response(plant, shaper, None, np.ones(10))
    with pytest.raises(ct.ControlDimension, match="inputs must have shape"):
        cs.shaped_response(plant, shaper, np.arange(10.0), np.ones(9))


def test_responses_are_documented_subclass():
    plant = ct.tf([1], [1, 0.2, 1], name="mode")
    shaper = zv(1.0, 0.1)
    resp = cs.shaped_response(plant, shaper)
    assert isinstance(resp, cs.ShapedResponse)
    assert isinstance(resp, ct.TimeResponseData)
    assert resp.shaper is shaper and resp.profile is None
    assert resp.sysname == "mode, ZV"
    assert isinstance(resp.plot(), ct.ControlPlot)
    mass = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0)
    profile = cs.BangBang([1.0], 2.0)
    bang = cs.bangbang_response(mass, profile)
    assert isinstance(bang, cs.ShapedResponse)
    assert bang.profile is profile and bang.shaper is None
    np.testing.assert_allclose(bang.states[:, -1], [1.0, 0.0], atol=1e-12)


# -- per-input shaping ------------------------------------------
def two_axes():
    """Two decoupled modes, input j drives output j."""
    return ct.append(ct.ss(mode(1.0, 0.1)), ct.ss(mode(2.0, 0.1)))


def test_per_input_shaping_matches_forced_response():
    sys = two_axes()
    s0, s1 = zv(1.0, 0.1), zvd(2.0, 0.1)
    dt = 0.01
    t = np.arange(0, 40, dt)
    u = np.vstack([np.ones_like(t), -0.5 * np.ones_like(t)])
    with pytest.warns(RoundingWarning):          # pi/wd is off the grid
        resp = cs.shaped_response(sys, [s0, s1], t, u)
    # Independent: shape each row by its (digitised) shaper, then
    # python-control's forced response of the ZOH-sampled plant.
    shaped = np.vstack([s0.digitize(dt).shape(t, u[0]),
                        s1.digitize(dt).shape(t, u[1])])
    ref = ct.forced_response(ct.sample_system(sys, dt, "zoh"), t, shaped)
    np.testing.assert_allclose(resp.inputs, shaped, atol=1e-14)
    np.testing.assert_allclose(resp.outputs, ref.outputs, atol=1e-12)
    assert resp.shaper == [s0, s1]
    assert resp.sysname.endswith("ZV, ZVD")
    # The rows differ: input 1 is not shaped by s0.
    assert np.max(np.abs(resp.inputs[1] + 0.5 * s0.shape(t, 1.0))) > 0.1


def test_per_input_default_grid_is_exact_for_both_axes():
    sys = two_axes()
    # delays pi/wd and pi/(2 wd): one grid holds both
    s0, s1 = zv(1.0, 0.1), zv(2.0, 0.1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        resp = cs.shaped_response(sys, [s0, s1])
    assert resp.time[-1] > max(s0.duration, s1.duration)
    # Each axis is at rest after its shaper's last impulse (exact ZOH).
    for j, s in enumerate((s0, s1)):
        after = resp.time >= s.duration
        np.testing.assert_allclose(resp.outputs[j, after], 1.0, atol=1e-9)
        V = cs.measured_residual_vibration(resp, [1.0, 2.0][j], 0.1,
                                           output=j)
        assert V < 1e-8


def test_per_input_errors():
    sys = two_axes()
    with pytest.raises(ct.ControlDimension, match="one Shaper per input"):
        cs.shaped_response(sys, [zv(1.0, 0.1)])
    with pytest.raises(TypeError, match="list of Shapers"):
        cs.shaped_response(sys, [zv(1.0, 0.1), "ZV"])
    with pytest.raises(TypeError, match="list of Shapers"):
        cs.shaped_response(sys, [])


# -- python-control's keyword aliases ---------------------------
def test_legacy_keyword_aliases_mirror_python_control():
    sys = ct.ss(mode(1.0, 0.1))
    shaper = zv(1.0, 0.1)
    t = np.arange(0, 30, 0.05)
    x0 = [0.2, -0.1]
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # aliases: no warning
        ref = cs.shaped_response(sys, shaper, timepts=t, inputs=2.0,
                                 initial_state=x0, return_states=True,
                                 method="continuous")
        alias = cs.shaped_response(sys, shaper, T=t, U=2.0, X0=x0,
                                   return_x=True, method="continuous")
        # python-control itself takes the same aliases silently
        ct.forced_response(sys, T=t, U=np.ones_like(t), X0=x0)
    np.testing.assert_array_equal(alias.outputs, ref.outputs)
    np.testing.assert_array_equal(alias.states, ref.states)
    # legacy names: python-control's PendingDeprecationWarning (0.10.2+;
    # 0.10.1 takes them silently)
    if tuple(int(v) for v in ct.__version__.split(".")[:3]) < (0, 10, 2):
        return
    with pytest.warns(PendingDeprecationWarning, match="`u` is legacy"):
        ct.forced_response(sys, t, u=np.ones_like(t))
    with pytest.warns(PendingDeprecationWarning, match="`u` is legacy"):
        legacy = cs.shaped_response(sys, shaper, t, u=2.0, X0=x0,
                                    method="continuous")
    np.testing.assert_array_equal(legacy.outputs, ref.outputs)
    with pytest.warns(PendingDeprecationWarning, match="`x0` is legacy"):
        cs.shaped_response(sys, shaper, t, x0=x0, method="continuous")
    with pytest.raises(TypeError, match="multiple values.*timepts.*via T"):
        cs.shaped_response(sys, shaper, t, T=t)
    with pytest.raises(TypeError, match="multiple values.*inputs.*via U"):
        cs.shaped_response(sys, shaper, t, 2.0, U=3.0)


# -- memory guard and validated defaults ---------------------------------
def test_stiff_plant_refused_before_allocating():
    # Modes at 1e-3 and 1e4 rad/s (zeta 0.1): a tail of 4 / (0.1 * 1e-3) s
    # at 50 samples per 2 pi / 1e4 s: 3.18e9 samples (25 GB a signal).
    stiff = ct.ss(ct.tf([1e-6], [1, 2e-4, 1e-6]) * ct.tf([1e8],
                                                         [1, 2e3, 1e8]))
    expected = 4 / 1e-4 / (2 * np.pi / 1e4 / 50)
    pattern = (re.escape(f"about {expected:.3g} samples")
               + r".*pass timepts=.*samples_per_period")
    with pytest.raises(ValueError, match=pattern):
        cs.shaped_response(stiff, cs.Shaper([1.0], [0.0]))
    # the fix works: a grid of the span one needs
    t = np.linspace(0, 0.01, 1001)
    assert cs.shaped_response(stiff, cs.Shaper([1.0], [0.0]), t).time.size \
        == 1001


@pytest.mark.parametrize("bad", [0, 1, -5, 2.5, np.nan, "50", True])
def test_samples_per_period_default_validated(bad):
    try:
        ct.set_defaults("shapers", samples_per_period=bad)
        with pytest.raises(ValueError, match="samples_per_period.*integer"):
            cs.shaped_response(mode(1.0, 0.1), zv(1.0, 0.1))
    finally:
        cs.reset_defaults()


# -- fit quality of the measured residual vibration -----------------------
def closed_loop():
    plant = mode(1.0, 0.1)
    return ct.feedback(plant * ct.tf([5, 1], [1, 0]), 1)


def test_measured_refuses_a_poor_fit_on_a_closed_loop():
    loop = closed_loop()
    resp = cs.shaped_response(loop, zv(1.0, 0.1))
    # The open-loop mode (1 rad/s) is not what shows at the output.
    with pytest.raises(ValueError, match="poor fit.*ct.damp"):
        cs.measured_residual_vibration(resp, 1.0, 0.1)
    assert np.isfinite(cs.measured_residual_vibration(resp, 1.0, 0.1,
                                                      fit_tol=np.inf))
    # The closed-loop oscillatory pole, once the real pole has decayed.
    wn, zeta, _ = ct.damp(loop, doprint=False)
    k = int(np.argmax(zeta < 1))
    with pytest.warns(RoundingWarning):
        resp = cs.shaped_response(loop, zv(wn[k], zeta[k]),
                                  np.arange(0, 400, 0.01))
    V = cs.measured_residual_vibration(resp, wn[k], zeta[k], after=150.0)
    assert V < 0.05


def test_measured_fit_tol_validated_and_exact_fits_pass():
    shaper = zv(1.0, 0.1)
    resp = cs.shaped_response(mode(1.0, 0.1), shaper)
    # V = 0 exactly: the misfit is rounding, always accepted.
    assert cs.measured_residual_vibration(resp, 1.0, 0.1, fit_tol=1e-12) \
        < 1e-9
    for bad, err in ((0.0, ValueError), (-1.0, ValueError),
                     (np.nan, ValueError), ("0.1", TypeError)):
        with pytest.raises(err, match="fit_tol"):
            cs.measured_residual_vibration(resp, 1.0, 0.1, fit_tol=bad)
    # A mode with a second one in the same output: refused.
    two = ct.ss(mode(1.0, 0.1)) + ct.ss(mode(3.1, 0.01))
    with pytest.warns(RoundingWarning):
        resp = cs.shaped_response(two, shaper, np.arange(0, 60, 0.01))
    with pytest.raises(ValueError, match="poor fit"):
        cs.measured_residual_vibration(resp, 1.0, 0.1)


def test_bangbang_response_keyword_aliases():
    mass = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0)
    profile = cs.BangBang([1.0], 2.0)
    ref = cs.bangbang_response(mass, profile, initial_state=[0.5, 0.0],
                               return_states=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        alias = cs.bangbang_response(mass, profile, X0=[0.5, 0.0],
                                     return_x=True)
    np.testing.assert_array_equal(alias.states, ref.states)
    np.testing.assert_allclose(ref.states[:, -1], [1.5, 0.0], atol=1e-12)
    with pytest.warns(PendingDeprecationWarning, match="`x0` is legacy"):
        cs.bangbang_response(mass, profile, x0=[0.5, 0.0])
    with pytest.raises(TypeError, match="unrecognized keyword"):
        cs.bangbang_response(mass, profile, U=1.0)
    for bad in ([1.0, 2.0, 3.0], [np.nan, 0.0], "x"):
        with pytest.raises(ValueError, match="initial_state"):
            cs.bangbang_response(mass, profile, initial_state=bad)


@settings(deadline=None, max_examples=25)
@given(st.lists(st.tuples(st.floats(0.1, 1.0), st.integers(0, 80)),
                min_size=1, max_size=4),
       st.lists(st.tuples(st.floats(0.1, 1.0), st.integers(0, 80)),
                min_size=1, max_size=4),
       st.floats(-2.0, 2.0), st.floats(-2.0, 2.0))
def test_per_input_shaping_law(imp0, imp1, u0, u1):
    """Input j is shaped by shaper j alone: the response is that of
    python-control to the two shaped commands (impulse times on the grid,
    so without rounding)."""
    dt = 0.05
    t = np.arange(0, 12, dt)
    shapers = [cs.Shaper([a for a, _ in imp], [n * dt for _, n in imp])
               for imp in (imp0, imp1)]
    # a coupled plant: each input reaches both outputs
    sys = ct.ss([[0, 1, 0, 0], [-1, -0.2, 0.3, 0], [0, 0, 0, 1],
                 [0.3, 0, -4, -0.4]], [[0, 0], [1, 0], [0, 0], [0, 1]],
                [[1, 0, 0, 0], [0, 0, 1, 0]], 0)
    u = np.vstack([np.full_like(t, u0), np.full_like(t, u1)])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        resp = cs.shaped_response(sys, shapers, t, u)
    shaped = np.vstack([s.shape(t, row) for s, row in zip(shapers, u)])
    ref = ct.forced_response(ct.sample_system(sys, dt, "zoh"), t, shaped)
    np.testing.assert_allclose(resp.inputs, shaped, rtol=0, atol=1e-14)
    np.testing.assert_allclose(resp.outputs, ref.outputs, rtol=0,
                               atol=1e-11)


# -- smoothers ---------------------------------------------------------------
def _smoothed_step(smoother, t):
    """The continuous smoothed unit step integral_0^t w, by quadrature of
    the kernel (independent of the package's taps)."""
    out = []
    for b in np.atleast_1d(t):
        upper = min(max(b, 0.0), smoother.duration)
        edges = [e for e in smoother.breakpoints if 0.0 < e < upper]
        pieces = np.concatenate(([0.0], edges, [upper]))
        out.append(sum(scipy.integrate.quad(
            lambda s: float(smoother.kernel(np.array([s]))[0]), lo, hi,
            epsabs=1e-14, epsrel=1e-13)[0]
            for lo, hi in zip(pieces[:-1], pieces[1:])))
    return np.array(out)


def test_a_smoother_is_simulated_as_its_exact_fir():
    # The command: the smoothed unit step sampled at the grid and held;
    # judged against ct.forced_response of the ZOH plant on that command.
    smoother = cs.Smoother.from_bspline([0.0, 1.0, 3.0, 1.0, 0.0], 2.1,
                                        name="spline")
    plant = mode(2.0, 0.05)
    timepts = np.arange(0.0, 12.0, 0.05)
    resp = cs.shaped_response(plant, smoother, timepts)
    command = _smoothed_step(smoother, timepts)
    np.testing.assert_allclose(resp.inputs, command, rtol=0, atol=1e-12)
    expected = ct.forced_response(ct.sample_system(plant, 0.05, "zoh"),
                                  timepts, command)
    np.testing.assert_allclose(resp.outputs, expected.outputs, rtol=0,
                               atol=1e-12)
    assert resp.shaper is smoother
    assert resp.title == "Shaped response of mode with spline"
    np.testing.assert_allclose(resp.inputs,
                               smoother.shape(timepts, 1.0), atol=1e-15)


def test_a_smoother_one_period_long_leaves_no_vibration():
    # A box one undamped period long has V = 0 at that mode (closed form);
    # held at dt = period / n it is n equal steps over the period, whose
    # phasors also sum to zero.
    wn = 3.0
    period = 2 * np.pi / wn
    box = cs.Smoother.from_polynomial([1.0 / period], period, name="box")
    plant = mode(wn, 0.0)
    resp = cs.shaped_response(plant, box)       # the default grid
    dt = resp.time[1] - resp.time[0]
    assert abs(period / dt - round(period / dt)) < 1e-9
    after = resp.time > period + dt
    np.testing.assert_allclose(resp.outputs[after], 1.0, atol=1e-9)
    # The unshaped step rings with amplitude 1.
    step = cs.shaped_response(plant, cs.Shaper([1.0], [0.0]), resp.time)
    assert np.ptp(step.outputs[after]) > 1.9


def test_shapers_and_smoothers_per_input():
    axes = ct.append(ct.ss(mode(1.0, 0.1)), ct.ss(mode(2.0, 0.1)))
    smoother = cs.Smoother.from_bspline([1.0, 2.0, 1.0], np.pi, degree=2)
    zv1 = zv(1.0, 0.1).digitize(0.01)       # on the grid
    timepts = np.arange(0.0, 20.0, 0.01)
    resp = cs.shaped_response(axes, [zv1, smoother], timepts)
    np.testing.assert_allclose(resp.inputs[0], zv1.shape(timepts, 1.0),
                               atol=1e-15)
    np.testing.assert_allclose(resp.inputs[1],
                               _smoothed_step(smoother, timepts), atol=1e-12)
    expected = ct.forced_response(ct.sample_system(axes, 0.01, "zoh"),
                                  timepts, resp.inputs)
    np.testing.assert_allclose(resp.outputs, expected.outputs, atol=1e-12)
    assert resp.shaper[1] is smoother


@pytest.mark.parametrize("bad", [
    "smoother", [cs.Smoother.from_polynomial([1.0], 1.0), "x"], [],
    cs.Smoother.from_polynomial([1.0], 1.0).kernel])
def test_hostile_shaper_arguments(bad):
    with pytest.raises(TypeError, match="shaper must be a Shaper, a "
                                        "Smoother"):
        cs.shaped_response(mode(1.0, 0.1), bad)


@settings(max_examples=25, deadline=None)
@given(coefficients=st.lists(st.floats(0.0, 1e6), min_size=4, max_size=9)
       .filter(lambda c: max(c) > 1e-3 * sum(c) > 0),
       duration=st.floats(1e-3, 1e3), dt_fraction=st.floats(0.003, 2.0),
       size=st.floats(-1e6, 1e6))
def test_any_smoother_gives_its_fir_and_dc_gain(coefficients, duration,
                                                dt_fraction, size):
    # Hostile spans: tiny and huge durations, a sample time longer than
    # the kernel, wild coefficient ratios and command sizes.
    smoother = cs.Smoother.from_bspline(coefficients, duration)
    dt = duration * dt_fraction
    timepts = np.arange(0.0, duration + 5 * dt, dt)[:400]
    if timepts.size < 2:
        return
    resp = cs.shaped_response(ct.ss([[-1.0 / duration]], [[1.0]],
                                    [[1.0 / duration]], [[0.0]]),
                              smoother, timepts, size)
    np.testing.assert_allclose(resp.inputs, smoother.shape(timepts, size),
                               rtol=1e-12, atol=1e-12 * abs(size))
    assert np.all(np.isfinite(resp.outputs))
    # A positive unit-area kernel: the command is monotone and ends at
    # the step's size once the kernel is over.
    end = timepts > duration + dt
    np.testing.assert_allclose(resp.inputs[end], size, rtol=1e-12,
                               atol=1e-300)
    assert np.all(np.diff(resp.inputs) * np.sign(size)
                  >= -1e-12 * abs(size))


def test_profile_response_of_a_smoother():
    # The smoothed unit step at 256 samples over the kernel, exact there
    # (quadrature), held between them; a design result's smoother too.
    smoother = cs.Smoother.from_bspline([0.0, 2.0, 1.0, 3.0, 0.0], 1.7,
                                        name="spline")
    resp = cs.profile_response([smoother, zv(1.0, 0.1)], timepts=[0.0, 4.0])
    t, u = resp.timepts[0], resp.levels[0]
    assert resp.labels == ["spline", "ZV"]
    np.testing.assert_allclose(t[:257], np.arange(257) * 1.7 / 256,
                               rtol=1e-14, atol=1e-15)
    assert t[-1] == 4.0
    np.testing.assert_allclose(u, _smoothed_step(smoother, t), atol=1e-12)
    assert u[-1] == pytest.approx(1.0, abs=1e-14)
    result = cs.smoother_design((1.0, 2.0), vtol=0.05)
    from_result = cs.profile_response(result)
    assert from_result.labels == [result.smoother.name]
    np.testing.assert_allclose(
        from_result.levels[0], _smoothed_step(result.smoother,
                                              from_result.timepts[0]),
        atol=1e-12)
