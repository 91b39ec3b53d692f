"""Acceptance: a crane whose rope length changes during the move.

The trolley follows a velocity command through a servo of time constant
TAU; the load hangs on a rope of length L from 0.8 to 1.6 m (pendulum
wn = sqrt(g / L)).  The judge is an independent simulation of the
hoisting crane itself, L theta'' + 2 L' theta' + g theta = -a (the
Coriolis term 2 L' theta' included, which the frozen plants of the design
do not have), by solve_ivp.  The scheduled filter must leave less
residual swing than the nominal ZV and than one robust SI over the whole
range, with a shorter delay than the SI.
"""

import control as ct
import numpy as np
import pytest
from fuzzlib import vibration
from scipy.integrate import solve_ivp

import control_shapers as cs
from control_shapers.deploy import ScheduledStreamingShaper

G, TAU, DT = 9.81, 0.05, 0.01
T = np.arange(0.0, 14.0, DT)
MOVE = 6.0                    # the velocity command is 1 on [0, MOVE)
# After every shaper here (< 2.1 s) and the servo transient of its last
# impulse (time constant TAU, e^-14 in 0.7 s).
AFTER = T > MOVE + 2.8


def crane(L):
    """Frozen crane at rope length L: states (v, theta, theta'), input the
    velocity command, output the swing angle theta."""
    A = [[-1 / TAU, 0, 0], [0, 0, 1], [1 / (TAU * L), -G / L, 0]]
    B = [[1 / TAU], [0], [-1 / (TAU * L)]]
    return ct.ss(A, B, [[0, 1, 0]], 0)


def rope(L0, L1):
    """L(t) and L'(t): a smooth hoist from L0 to L1 during the move."""
    def length(t):
        x = np.clip(t / MOVE, 0.0, 1.0)
        return L0 + (L1 - L0) * (1 - np.cos(np.pi * x)) / 2

    def rate(t):
        x = np.clip(t / MOVE, 0.0, 1.0)
        inside = (x > 0) & (x < 1)
        return np.where(inside, (L1 - L0) * np.pi / (2 * MOVE)
                        * np.sin(np.pi * x), 0.0)
    return length, rate


def hoisting_crane(u, length, rate):
    """theta(t) of the time-varying crane under the held command `u`
    (solve_ivp between the command's jumps)."""
    def f(t, x, command):
        v, theta, omega = x
        a = (command - v) / TAU
        return [a, omega, (-a - 2 * rate(t) * omega - G * theta) / length(t)]

    theta = np.zeros(T.size)
    x = np.zeros(3)
    cuts = np.unique(np.concatenate([[0], np.flatnonzero(np.diff(u)) + 1,
                                     [T.size - 1]]))
    for a, b in zip(cuts[:-1], cuts[1:]):
        # The command of this segment, also at its end point (where the
        # grid's next value would already be the next segment's).
        sol = solve_ivp(f, (T[a], T[b]), x, t_eval=T[a:b + 1], rtol=1e-10,
                        atol=1e-12, max_step=0.05, args=(u[a],))
        theta[a:b + 1] = sol.y[1]
        x = sol.y[:, -1]
    return theta


@pytest.fixture(scope="module")
def filters():
    plant = cs.UncertainPlant(crane, {"L": (0.8, 1.6)})
    result = cs.scheduled_design(plant, "L", vtol=0.03, num_cells=6,
                                 s_error=0.01)
    assert result.success
    sched = cs.ScheduledShaper(result.shaper.edges,
                               [s.digitize(DT) for s in result.shaper.shapers])
    si = cs.tolerance_design(plant, vtol=0.05).shaper.digitize(DT)
    zv = cs.ZV(np.sqrt(G / 1.2)).digitize(DT)        # nominal L = 1.2 m
    return sched, si, zv


@pytest.mark.slow
def test_scheduled_beats_zv_and_si_on_the_hoisting_crane(filters):
    sched, si, zv = filters
    assert sched.duration < si.duration
    command = np.where(T < MOVE, 1.0, 0.0)
    scenarios = [(L, L) for L in np.linspace(0.8, 1.6, 5)]
    scenarios += [(0.8, 1.6), (1.6, 0.8)]
    worst = dict(sched=0.0, si=0.0, zv=0.0)
    for L0, L1 in scenarios:
        length, rate = rope(L0, L1)
        s = length(T)
        bare = np.abs(hoisting_crane(command, length, rate)[AFTER]).max()
        shaped = dict(
            # The streaming filter, as a controller would run it.
            sched=ScheduledStreamingShaper(sched, DT).process(command, s),
            si=si.shape(T, command), zv=zv.shape(T, command))
        for key, u in shaped.items():
            swing = np.abs(hoisting_crane(u, length, rate)[AFTER]).max()
            # Residual swing per unit of the unshaped one (at a fixed L,
            # the residual vibration ratio V).
            worst[key] = max(worst[key], swing / bare)
            if L0 == L1:
                # At a fixed length the swing scales by the shaper's
                # residual vibration at the mode (written out here).
                shaper = {"sched": sched.shaper_at(L0), "si": si,
                          "zv": zv}[key]
                v = vibration(shaper.amplitudes, shaper.times,
                              np.sqrt(G / L0))
                assert swing / bare == pytest.approx(v, abs=1e-4)
                if key == "sched":
                    # Certified before digitize(DT), which moves V by
                    # O((wn DT)**2) (here 5e-4 relative).
                    assert v <= 0.03 * (1 + 1e-3)
    assert worst["sched"] < worst["si"] < worst["zv"]


@pytest.mark.slow
def test_the_frozen_simulation_agrees_at_a_fixed_length(filters):
    """shaped_response with a constant schedule is the hoisting crane at
    that length (L' = 0): both are exact."""
    sched, _, _ = filters
    command = np.where(T < MOVE, 1.0, 0.0)
    length, rate = rope(1.3, 1.3)
    resp = cs.shaped_response(crane, sched, T, command, schedule=1.3)
    np.testing.assert_allclose(resp.outputs,
                               hoisting_crane(np.asarray(resp.inputs),
                                              length, rate),
                               rtol=0, atol=1e-8)
