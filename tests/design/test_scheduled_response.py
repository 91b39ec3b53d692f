"""shaped_response of a plant that moves with a schedule s(t): the exact
piecewise-constant simulation against an independent solve_ivp, errors
and hostile inputs."""

import control as ct
import numpy as np
import pytest
from fuzzlib import any_kind, call, fuzz_settings
from hypothesis import given
from scipy.integrate import solve_ivp

import control_shapers as cs

DT = 0.01


def _oscillator(s):
    """Two states: a mode of wn = 2 + s rad/s, damping 0.05, and a
    direct feedthrough, so that C and D depend on s as well."""
    wn = 2.0 + s
    A = [[0.0, 1.0], [-wn ** 2, -0.1 * wn]]
    return ct.ss(A, [[0.0], [wn ** 2]], [[1.0, 0.0], [0.0, s]], [[0.0], [s]])


def _solve_ivp(timepts, u, s, x0):
    """Sample by sample: the plant frozen at s[k], the input held."""
    x = np.asarray(x0, dtype=float)
    states = [x]
    for k in range(timepts.size - 1):
        sys = _oscillator(s[k])
        A, B = np.asarray(sys.A), np.asarray(sys.B)[:, 0]
        sol = solve_ivp(lambda t, z, A=A, B=B, v=u[k]: A @ z + B * v,
                        (timepts[k], timepts[k + 1]), x, rtol=1e-11,
                        atol=1e-13, method="DOP853")
        x = sol.y[:, -1]
        states.append(x)
    states = np.array(states).T
    outputs = np.stack([np.asarray(_oscillator(s[k]).C) @ states[:, k]
                        + np.asarray(_oscillator(s[k]).D)[:, 0] * u[k]
                        for k in range(timepts.size)]).T
    return states, outputs


def test_against_solve_ivp_with_a_shaper():
    t = np.arange(400) * DT
    rng = np.random.default_rng(4)
    s = np.repeat(rng.uniform(0.0, 2.0, size=40), 10)
    zv = cs.ZV(3.0).digitize(DT)
    resp = cs.shaped_response(_oscillator, zv, t, 1.0, schedule=s,
                              initial_state=[0.1, -0.2],
                              return_states=True)
    u = zv.shape(t, 1.0)
    np.testing.assert_array_equal(np.asarray(resp.inputs).reshape(-1), u)
    states, outputs = _solve_ivp(t, u, s, [0.1, -0.2])
    np.testing.assert_allclose(resp.states, states, rtol=0, atol=1e-9)
    np.testing.assert_allclose(resp.outputs, outputs, rtol=0, atol=1e-9)
    assert resp.shaper is zv and resp.time.shape == t.shape


def test_against_solve_ivp_with_a_scheduled_shaper_and_callable_schedule():
    t = np.arange(300) * DT
    sched = cs.ScheduledShaper([0.0, 1.0, 2.0], [cs.ZV(2.5).digitize(DT),
                                                 cs.ZV(3.5).digitize(DT)],
                               name="two")
    command = np.where(t < 1.5, 1.0, -0.5)

    def schedule(times):
        return 2.0 * times / times[-1]

    resp = cs.shaped_response(_oscillator, sched, t, command,
                              schedule=schedule)
    s = schedule(t)
    u = sched.shape(t, command, s)
    np.testing.assert_array_equal(np.asarray(resp.inputs).reshape(-1), u)
    _, outputs = _solve_ivp(t, u, s, [0.0, 0.0])
    np.testing.assert_allclose(resp.outputs, outputs, rtol=0, atol=1e-9)
    # The builder's plants carry python-control's generic names (sys[k]),
    # which the names leave out.
    assert resp.sysname == "two"
    assert resp.title == "Scheduled response with two"


def test_a_constant_schedule_is_the_time_invariant_response():
    t = np.arange(500) * DT
    zv = cs.ZV(3.0).digitize(DT)
    moving = cs.shaped_response(_oscillator, zv, t, schedule=1.0)
    fixed = cs.shaped_response(_oscillator(1.0), zv, t)
    np.testing.assert_allclose(moving.outputs, fixed.outputs, rtol=0,
                               atol=1e-10)


def test_errors():
    t = np.arange(50) * DT
    zv = cs.ZV(3.0).digitize(DT)
    sched = cs.ScheduledShaper([0, 1], [zv])
    with pytest.raises(ct.ControlArgument, match="needs the schedule"):
        cs.shaped_response(_oscillator, sched, t)
    with pytest.raises(ct.ControlArgument, match="timepts must be given"):
        cs.shaped_response(_oscillator, zv, schedule=1.0)
    with pytest.raises(TypeError, match="plant must be a builder"):
        cs.shaped_response(_oscillator(1.0), zv, t, schedule=1.0)
    with pytest.raises(ValueError, match="method must be 'zoh'"):
        cs.shaped_response(_oscillator, zv, t, schedule=1.0,
                           method="continuous")
    with pytest.raises(ct.ControlDimension, match="schedule must give"):
        cs.shaped_response(_oscillator, zv, t, schedule=np.ones(3))
    with pytest.raises(ValueError, match="schedule"):
        cs.shaped_response(_oscillator, zv, t, schedule=np.full(50, np.nan))
    with pytest.raises(ValueError, match="same states and outputs"):
        cs.shaped_response(
            lambda s: _oscillator(s) if s < 0.5 else ct.ss(
                [[-1.0]], [[1.0]], [[1.0]], [[0.0]]), zv, t,
            schedule=np.linspace(0, 1, 50))
    with pytest.raises(ct.ControlMIMONotImplemented, match="one input"):
        cs.shaped_response(lambda s: ct.ss(np.eye(2) * -1, np.eye(2),
                                           np.eye(2), 0), zv, t, schedule=0.0)
    with pytest.raises(ValueError, match="continuous-time"):
        cs.shaped_response(lambda s: ct.ss(0.5, 1, 1, 0, 0.01), zv, t,
                           schedule=0.0)


@fuzz_settings(max_examples=40)
@given(any_kind(), any_kind(), any_kind())
def test_fuzz_schedule_inputs(schedule, inputs, initial_state):
    t = np.arange(30) * DT
    out = call(cs.shaped_response, _oscillator, cs.ZV(3.0).digitize(DT), t,
               inputs, schedule=schedule, initial_state=initial_state,
               names=("schedule", "inputs", "initial_state"))
    if out.ok:
        assert np.all(np.isfinite(out.value.outputs))
