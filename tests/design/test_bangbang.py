"""Tests of the bang-bang profiles and designs (paper Secs. III, VI.B)."""

import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import control_shapers as cs
from control_shapers import paper
from control_shapers.design import _exchange as exchange
from control_shapers.design import bangbang as bb
from control_shapers.plants._matrices import _independent_rows

# The paper's printed profiles of Example B: switch times and final time.
EQ50 = [1.0027, 2.1089, 3.2151, 4.2178]
EQ51 = [0.9430, 2.0571, 3.1713, 4.1143]
EQ52 = [0.7181, 1.6715, 2.9526, 4.2370, 5.1851, 5.8944]
EQ53 = [0.7256, 1.6909, 2.9595, 4.2281, 5.1934, 5.9190]


def oscillator(k):
    """Floating oscillator of Eq. 44 (vectorized), energy of Eq. 16."""
    k = np.asarray(k, float)
    K = np.stack([np.stack([k, -k], -1), np.stack([-k, k], -1)], -2)
    return cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K, [1, 0],
                               target=[1, 1], virtual_spring=[1, 0])


def oscillator_eq49(k):
    """The same plant with Eq. 49's energy as printed: no 1/2 on the
    potential, i.e. a weight 2 K + diag(1, 0) on the displacement error
    (virtual spring K + diag(1, 0))."""
    K = np.array([[k, -k], [-k, k]])
    return cs.MechanicalSystem(np.eye(2), np.zeros((2, 2)), K, [1, 0],
                               target=[1, 1],
                               virtual_spring=K + np.diag([1.0, 0.0]))


def chain(k):
    """Three unit masses joined by two springs k, force on the first:
    a rigid-body mode and two flexible modes (1 and sqrt(3) rad/s)."""
    k = np.asarray(k, float)
    z = np.zeros_like(k)
    K = np.stack([np.stack([k, -k, z], -1), np.stack([-k, 2 * k, -k], -1),
                  np.stack([z, -k, k], -1)], -2)
    return cs.MechanicalSystem(np.eye(3), np.zeros((3, 3)), K, [1, 0, 0],
                               target=[1, 1, 1], virtual_spring=[1, 0, 0])


@pytest.fixture
def plant():
    return cs.UncertainPlant(oscillator, {"k": (0.7, 1.3)},
                             nominal={"k": 1.0}, vectorized=True)


@pytest.fixture(autouse=True)
def _coarse_check():
    # The worst-case check on 201 points (polished by Brent's method) is
    # as exact as on 1001 here and keeps the file fast.
    ct.set_defaults("shapers", check_grid=201)


def profile_of(times):
    return cs.BangBang(times[:-1], times[-1])


def worst(plant, profile):
    shaper = profile.to_shaper()
    return cs.worst_case(plant, lambda p: cs.residual_energy(plant, shaper,
                                                             p))[0]


def design(plant, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error", cs.ConvergenceWarning)
        return cs.bangbang_design(plant, *args, **kwargs)


# -- the profile type ---------------------------------------------------------

def test_profile_data_and_steps():
    p = cs.BangBang([1.0, 2.0, 3.0], 4.0, u_max=2.0, name="bb")
    assert_allclose(p.levels, [2, -2, 2, -2])
    assert p.duration == p.t_final == 4.0 and p.num_switches == 3
    amps, times = p.steps()
    assert_allclose(amps, [2, -4, 4, -4, 2])
    assert_allclose(times, [0, 1, 2, 3, 4])
    shaper = p.to_shaper()
    assert isinstance(shaper, cs.Shaper) and shaper.name == "bb"
    assert_allclose(shaper.amplitudes, amps)
    t = np.array([-1, 0, 0.5, 1, 1.5, 2.5, 3.5, 4, 5])
    assert_allclose(p.sample(t), [0, 2, 2, -2, -2, 2, -2, 0, 0])
    # The sampled profile is the shaped unit step.
    grid = np.arange(0, 5, 0.25)
    assert_allclose(shaper.shape(grid, 1.0), p.sample(grid), atol=1e-14)
    assert p.is_antisymmetric()
    assert "BangBang([1., 2., 3.], 4" in repr(p) and "u_max=2" in repr(p)
    assert "3 switch(es)" in str(p)
    assert p == cs.BangBang([1, 2, 3], 4, u_max=2.0)
    assert p.with_name("x").name == "x"
    # Tolerances checked as Shaper.allclose checks them; other switch
    # counts, final times or levels differ.
    assert not p.allclose(cs.BangBang([1.0, 2.0], 4.0, u_max=2.0))
    assert not p.allclose(cs.BangBang([1.0, 2.0, 3.0], 4.5, u_max=2.0))
    assert not p.allclose(cs.BangBang([1.0, 2.0, 3.0], 4.0, u_max=1.0))
    assert p.allclose(cs.BangBang([1.0, 2.0, 3.05], 4.0, u_max=2.0),
                      atol=0.1)
    assert not p.allclose(cs.ZV(1.0))
    with pytest.raises(ValueError, match="rtol must be >= 0"):
        p.allclose(p, rtol=-1.0)
    with pytest.raises(TypeError, match="atol"):
        p.allclose(p, atol="small")


def test_profile_levels_and_antisymmetric():
    p = cs.BangBang([1.0, 3.0], 4.0, levels=[1.0, 0.0, -1.0])
    amps, _times = p.steps()
    assert_allclose(amps, [1, -1, -1, 1])
    assert p.is_antisymmetric()
    assert not cs.BangBang([1.0, 2.5, 3.0], 4.0).is_antisymmetric()
    q = cs.BangBang.antisymmetric([0.7256, 1.6909, 2.9595])
    assert_allclose(np.append(q.switch_times, q.t_final), EQ53, atol=1e-12)
    assert q.is_antisymmetric()
    r = cs.BangBang.antisymmetric([1.0, 2.0], levels=[1.0, 0.0])
    assert_allclose(r.levels, [1, 0, 0, -1])


@pytest.mark.parametrize("args, kwargs, match", [
    (([2.0, 1.0], 3.0), {}, "switch_times must be sorted"),
    (([1.0, 4.0], 3.0), {}, r"switch_times must lie in \[0, t_final\]"),
    (([-1.0], 3.0), {}, "switch_times must lie"),
    (([1.0], 0.0), {}, "t_final must be > 0"),
    (([1.0], 2.0), {"u_max": -1.0}, "u_max must be > 0"),
    (([1.0], 2.0), {"levels": [1.0, -1.5]}, r"\|level\| <= u_max"),
    (([1.0], 2.0), {"levels": [1.0]}, "levels must have"),
    (([np.nan], 2.0), {}, "switch_times must be finite"),
    (([[1.0]], 2.0), {}, "one-dimensional"),
])
def test_profile_errors(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        cs.BangBang(*args, **kwargs)


def test_antisymmetric_errors():
    with pytest.raises(ValueError, match="mid-maneuver"):
        cs.BangBang.antisymmetric([1.0, 0.0])
    with pytest.raises(ValueError, match="switch_times must be sorted"):
        cs.BangBang.antisymmetric([1.5, 1.0])
    with pytest.raises(TypeError, match="name"):
        cs.BangBang([1.0], 2.0, name=3)


# -- parameterizations and gradients -----------------------------------------

def test_parameterizations_match_profiles():
    anti = cs.bangbang_parameterization(5, scale=2.0)
    x = np.array([0.4, 0.8, 1.5])
    amps, times = anti.steps(x)
    p = cs.BangBang.antisymmetric(2.0 * x)
    assert_allclose(amps, p.steps()[0])
    assert_allclose(times, p.steps()[1])
    general = cs.bangbang_parameterization(4, antisymmetric=False, u_max=0.5)
    amps, times = general.steps(np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    assert_allclose(amps, [0.5, -1, 1, -1, 1, -0.5])
    assert_allclose(times, [0, 1, 2, 3, 4, 5])
    with pytest.raises(ValueError, match="num_switches must be odd"):
        cs.bangbang_parameterization(4)


@pytest.mark.parametrize("antisymmetric, x", [
    (True, np.array([0.31, 0.72, 1.05])),
    (False, np.array([0.6, 1.7, 2.9, 4.1, 5.3, 6.0])),
])
def test_switch_time_gradients(plant, antisymmetric, x):
    # Eqs. 30 and 33 through the chain rule, against central differences.
    param = bb.bangbang_parameterization(5, antisymmetric=antisymmetric,
                                         scale=3.0 if antisymmetric else 1.0)
    engine = cs.ResidualEngine(plant, plant.grid(5))
    _J, dJ = param.energy_squared(engine, x, gradient=True)
    _e, de = param.error(engine, x)
    # 1e-7 relative to the scale of each derivative (the expm-based
    # engine is accurate to ~1e-15 relative, which a step h amplifies).
    h = 1e-5
    for i in range(x.size):
        dx = np.zeros_like(x)
        dx[i] = h
        fd = (param.energy_squared(engine, x + dx)
              - param.energy_squared(engine, x - dx)) / (2 * h)
        assert_allclose(dJ[:, i], fd, rtol=1e-7,
                        atol=1e-7 * np.abs(dJ[:, i]).max())
        fde = (param.error(engine, x + dx)[0]
               - param.error(engine, x - dx)[0]) / (2 * h)
        assert_allclose(de[..., i], fde, rtol=1e-7,
                        atol=1e-7 * np.abs(de[..., i]).max())


def test_independent_terminal_equations(plant):
    # Antisymmetric: at a zero of the nominal terminal state only two of
    # the four state equations are independent (rigid-body velocity is
    # zero by antisymmetry, the flexible state lies on one line); at a
    # generic point of the five-switch profile the Jacobian has rank 3.
    engine = cs.ResidualEngine(plant, None)
    chol = np.linalg.cholesky(engine.Q[0]).T
    param = bb.bangbang_parameterization(5)
    x = np.array([0.77, 1.55, 2.32])
    _, de = param.error(engine, x)
    assert de.shape == (1, 4, 3)
    assert _independent_rows(chol @ de[0]).size == 3
    zero = bb._project(bb._Equations(param, plant, 0), param, x)[0]
    assert cs.residual_energy(plant, bb._profile_from(
        param, zero, True, 1.0, None).to_shaper())[0] < 1e-12
    _, de = param.error(engine, zero)
    assert _independent_rows(chol @ de[0]).size == 2
    # ... and all four with every switch free (3 switches + final time).
    three = bb.bangbang_parameterization(3)
    toc = bb._project(bb._Equations(three, plant, 0), three,
                      np.array([1.0, 2.1]))[0]
    general = bb.bangbang_parameterization(3, antisymmetric=False)
    y = np.array([toc[0], toc[1], 2 * toc[1] - toc[0], 2 * toc[1]])
    _, de = general.error(engine, y)
    assert _independent_rows(chol @ de[0]).size == 4


# -- validation by simulation ---------------------------------------------------

def test_closed_form_equals_forced_response(plant):
    profile = profile_of(EQ53)
    sys = plant.plant({"k": 0.8}).to_ss()
    resp = cs.bangbang_response(sys, profile, samples_per_segment=7,
                                tail=2.0)
    assert isinstance(resp, ct.TimeResponseData)
    x_cf = cs.terminal_state(plant, profile.to_shaper(), {"k": [0.8]})[0]
    assert np.all(np.diff(resp.time) > 0)
    end = np.flatnonzero(np.isclose(resp.time, profile.t_final))[0]
    assert_allclose(resp.states[:, end], x_cf, atol=1e-12)
    assert_allclose(resp.inputs[0], profile.sample(resp.time))
    assert_allclose(resp.outputs[:, end], x_cf[:2], atol=1e-12)
    # With switch times on a uniform grid shaped_response is exact too.
    grid_profile = cs.BangBang([1.0, 2.25, 3.25], 4.5)
    t = np.arange(0, 5.0 + 1e-9, 0.05)
    sim = cs.shaped_response(sys, grid_profile.to_shaper(), t, 1.0,
                             return_x=True)
    i = int(round(4.5 / 0.05))
    x_cf = cs.terminal_state(plant, grid_profile.to_shaper(),
                             {"k": [0.8]})[0]
    assert_allclose(sim.states[:, i], x_cf, atol=1e-11)
    mech = cs.bangbang_response(plant.plant({"k": 0.8}), grid_profile)
    assert_allclose(mech.states[:, -1], x_cf, atol=1e-12)


def test_bangbang_response_errors():
    mass = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0)
    with pytest.raises(TypeError, match="profile must be"):
        cs.bangbang_response(mass, cs.Shaper([1.0], [0.0]))
    with pytest.raises(ValueError, match="tail must be >= 0"):
        cs.bangbang_response(mass, cs.BangBang([1.0], 2.0), tail=-1.0)
    with pytest.raises(ValueError, match="continuous-time"):
        cs.bangbang_response(ct.sample_system(mass, 0.1),
                             cs.BangBang([1.0], 2.0))


# -- Example B of the paper ----------------------------------------------------

def test_eq50_time_optimal(plant):
    result = design(plant, 3, objective="time", grid=11)
    p = result.profile
    assert p.is_antisymmetric() and result.success
    assert result.equations == 2
    # The paper prints T_1, T_2 rounded and T_3 = 2 T_2 - T_1, T_f = 2 T_2
    # from the rounded values; the exact times are 1.00268, 2.10893,
    # 3.21519, 4.21787, so T_3 and T_f agree to 1e-4, not to rounding.
    assert_allclose(p.switch_times[:2], EQ50[:2], atol=5e-5)
    assert_allclose(np.append(p.switch_times, p.t_final), EQ50, atol=1e-4)
    assert result.nominal_cost < 1e-12
    dense = cs.residual_energy(plant, p.to_shaper(),
                               np.linspace(0.7, 1.3, 2001))
    assert_allclose(result.max_cost, dense.max(), rtol=1e-9)
    assert result.worst_params == {"k": 1.3}
    # The same profile from the minimax with F = 0 at k = 1 (the two
    # equations determine it) ...
    minimax = design(plant, 3, zero_at_nominal=True, grid=11)
    assert minimax.profile.allclose(p, rtol=0, atol=1e-7)
    # ... and it brings the simulated plant to rest at y1 = y2 = 1.
    sys = plant.plant().to_ss()
    resp = cs.bangbang_response(sys, p, tail=5.0)
    after = resp.time >= p.t_final
    assert_allclose(resp.states[:, after].T, [[1, 1, 0, 0]] * after.sum(),
                    atol=1e-9)


def test_eq51_three_switch_minimax(plant):
    result = design(plant, 3, grid=11)
    p = result.profile
    assert_allclose(np.append(p.switch_times, p.t_final), EQ51, atol=5e-5)
    # Worst case at both ends of the interval, as the paper says.
    printed = worst(plant, profile_of(EQ51))
    assert result.max_cost <= printed < result.max_cost * (1 + 1e-3)
    assert_allclose(cs.residual_energy(plant, result.profile.to_shaper(),
                                       {"k": [0.7, 1.3]}),
                    result.max_cost, rtol=1e-6)
    assert result.nominal_cost > 0.08


def test_eq53_five_switch_minimax(plant):
    result = design(plant, 5, grid=11)  # 41 gives the same profile
    p = result.profile
    assert p.is_antisymmetric()
    assert_allclose(np.append(p.switch_times, p.t_final), EQ53, atol=5e-5)
    dense = cs.residual_energy(plant, p.to_shaper(),
                               np.linspace(0.7, 1.3, 2001))
    assert result.max_cost >= dense.max() * (1 - 1e-9)
    assert result.max_cost <= worst(plant, profile_of(EQ53))
    # The default start is the first-order robust time-optimal profile.
    robust = design(plant, 5, objective="time", robust_order=1, grid=11)
    assert result.initial.allclose(robust.profile, rtol=0, atol=1e-6)


def test_eq52_is_the_general_parameterization(plant):
    """Eq. 52 is not antisymmetric: it is the minimax with F = 0 at k = 1
    and every switch free."""
    printed = profile_of(EQ52)
    assert not printed.is_antisymmetric(1e-4)
    general = design(plant, 5, zero_at_nominal=True, antisymmetric=False,
                     grid=11)
    anti = design(plant, 5, zero_at_nominal=True, grid=11)
    g, a = general.profile, anti.profile
    assert not g.is_antisymmetric(1e-4) and a.is_antisymmetric()
    # Same final time to 4 decimals, switches within 2e-4 s.
    assert round(g.t_final, 4) == EQ52[-1]
    assert_allclose(g.switch_times, EQ52[:-1], atol=2e-4)
    # Worst-case F: ours 0.076050 (equal at both ends), the printed
    # profile 0.076063 (F(1) = 1.9e-4 from its 4-decimal rounding), the
    # antisymmetric design 0.076141: the freedom to break antisymmetry
    # is what Eq. 52 uses.
    printed_worst = worst(plant, printed)
    assert general.max_cost < printed_worst < anti.max_cost
    assert printed_worst - general.max_cost < 1e-4
    assert general.nominal_cost < 1e-10 and anti.nominal_cost < 1e-10
    assert general.equations == 4 and anti.equations == 2


def test_eq49_energy_form(plant):
    """The 1/2 on the potential (Eq. 16) reproduces Eq. 51; Eq. 49 as
    printed (no 1/2) gives a different, shorter profile."""
    plant49 = cs.UncertainPlant(oscillator_eq49, {"k": (0.7, 1.3)},
                                nominal={"k": 1.0})
    r49 = design(plant49, 3, grid=5)
    t49 = np.append(r49.profile.switch_times, r49.profile.t_final)
    assert_allclose(t49, [0.90075, 1.99852, 3.09629, 3.99704], atol=5e-5)
    assert np.abs(t49 - EQ51).max() > 0.1
    r16 = design(plant, 3, grid=5)
    assert_allclose(np.append(r16.profile.switch_times, r16.profile.t_final),
                    EQ51, atol=5e-5)


def test_robust_time_optimal(plant):
    toc = design(plant, 3, objective="time", grid=11)
    robust = design(plant, 5, objective="time", robust_order=1, grid=11)
    p = robust.profile
    assert_allclose(np.append(p.switch_times, p.t_final),
                    [0.71240, 1.65635, 2.93298, 4.20961, 5.15356, 5.86596],
                    atol=5e-5)
    assert robust.equations == 3
    # The terminal state does not change to first order in k.
    h = 1e-4
    e = cs.terminal_state(plant, robust.profile.to_shaper(), {"k": [1 - h, 1 + h]})
    assert np.abs(e[1] - e[0]).max() / (2 * h) < 1e-6
    assert robust.max_cost < 0.3 * toc.max_cost
    # Every switch free gives the same profile (it is antisymmetric).
    free = design(plant, 5, objective="time", robust_order=1,
                  antisymmetric=False, grid=11)
    assert free.profile.allclose(p, rtol=0, atol=1e-6)
    # Second order: seven switches, four equations (determined).
    second = design(plant, 7, objective="time", robust_order=2, grid=11)
    assert second.equations == 4
    # Its terminal state has vanishing first and second derivatives in k:
    # their central differences shrink like h**2 (not to a nonzero limit).
    steps = second.profile.to_shaper()

    def differences(h):
        e = [cs.terminal_state(plant, steps, [k])[0] - [1, 1, 0, 0]
             for k in (1 - h, 1.0, 1 + h)]
        return (np.abs(e[2] - e[0]).max() / (2 * h),
                np.abs(e[2] - 2 * e[1] + e[0]).max() / h ** 2)
    coarse, fine = differences(3e-2), differences(1e-2)
    assert fine[0] < 0.15 * coarse[0] and fine[1] < 0.15 * coarse[1]
    assert second.max_cost < 0.3 * robust.max_cost


def test_u_max_scales_time(plant):
    # With |u| <= 4 and stiffness 4 k, time scales by 1/2 (same modes in
    # scaled time): check the rigid-body move alone.
    rigid = cs.UncertainPlant(
        lambda m: cs.MechanicalSystem(m, 0.0, 0.0, 1.0, target=[1.0],
                                      virtual_spring=1.0),
        {"m": (0.9, 1.1)}, nominal={"m": 1.0})
    r1 = design(rigid, 1, objective="time", grid=3)
    r4 = design(rigid, 1, objective="time", u_max=4.0, grid=3)
    assert_allclose(r1.profile.t_final, 2.0, rtol=1e-10)
    assert_allclose(r4.profile.t_final, 1.0, rtol=1e-10)
    assert_allclose(r4.profile.levels, [4, -4])


# -- a second plant: three-mass chain, two flexible modes ----------------------

def test_three_mass_chain():
    plant = cs.UncertainPlant(chain, {"k": (0.8, 1.2)}, nominal={"k": 1.0},
                              vectorized=True)
    toc = design(plant, 5, objective="time", grid=11)
    p = toc.profile
    assert p.is_antisymmetric() and toc.equations == 3
    assert_allclose(np.append(p.switch_times, p.t_final),
                    [0.9436, 2.0122, 3.2554, 4.4986, 5.5672, 6.5108],
                    atol=1e-4)
    resp = cs.bangbang_response(plant.plant(), p, tail=3.0)
    after = resp.time >= p.t_final
    assert_allclose(resp.states[:, after].T,
                    [[1, 1, 1, 0, 0, 0]] * after.sum(), atol=1e-9)
    minimax = design(plant, 7, grid=11)
    assert minimax.max_cost < 0.3 * toc.max_cost
    zero = design(plant, 7, zero_at_nominal=True, grid=11)
    assert zero.nominal_cost < 1e-10
    assert minimax.max_cost < zero.max_cost < toc.max_cost


# -- arguments and warnings ----------------------------------------------------

def test_design_errors(plant):
    with pytest.raises(ct.ControlArgument, match="zero_at_nominal=False"):
        cs.bangbang_design(plant, 3, objective="time", zero_at_nominal=False)
    with pytest.raises(ct.ControlArgument, match="robust_order"):
        cs.bangbang_design(plant, 3, robust_order=1)
    with pytest.raises(ValueError, match="num_switches must be odd"):
        cs.bangbang_design(plant, 4)
    with pytest.raises(ValueError, match="objective must be"):
        cs.bangbang_design(plant, 3, objective="fuel")
    with pytest.raises(ValueError, match="robust_order must be 0, 1 or 2"):
        cs.bangbang_design(plant, 3, objective="time", robust_order=3)
    with pytest.raises(TypeError, match="unexpected keyword"):
        cs.bangbang_design(plant, 3, foo=1)
    with pytest.raises(TypeError, match="UncertainPlant"):
        cs.bangbang_design(plant.plant(), 3)
    with pytest.raises(ct.ControlArgument, match="conflicts"):
        cs.bangbang_design(plant, 5, initial=profile_of(EQ51))
    with pytest.raises(ValueError, match="antisymmetric"):
        cs.bangbang_design(plant, 5, initial=profile_of(EQ52))
    with pytest.raises(ValueError, match="max_duration"):
        cs.bangbang_design(plant, 3, initial=profile_of(EQ51),
                           max_duration=3.0)


def test_initial_and_infeasible(plant):
    # A given initial profile is used (here the printed Eq. 51).
    result = design(plant, 3, initial=profile_of(EQ51), grid=11)
    assert_allclose(result.profile.t_final, EQ51[-1], atol=5e-5)
    assert result.initial == profile_of(EQ51)
    # Three switches cannot also make the state insensitive to k.
    with pytest.warns(cs.ConvergenceWarning, match="terminal equations"):
        bad = cs.bangbang_design(plant, 3, objective="time", robust_order=1,
                                 grid=3)
    assert not bad.success


def test_target_keyword_scales_the_maneuver():
    plant = paper.floating_oscillator()
    unit = cs.bangbang_design(plant, 3, objective="time")
    # Twice the distance: rest at y1 = y2 = 2.
    far = cs.bangbang_design(plant, 3, objective="time", target=[2.0, 2.0])
    assert far.success
    state = cs.terminal_state(plant.plant(), far.profile.to_shaper())
    np.testing.assert_allclose(state, [2, 2, 0, 0], atol=1e-8)
    assert far.profile.t_final > unit.profile.t_final


def test_state_space_plant_with_rigid_body_mode_and_target():
    # A double integrator with a flexible appendage, as a StateSpace: its
    # target must be given (A is singular) and so must its weight Q.
    def build(k):
        A = [[0, 0, 1, 0], [0, 0, 0, 1], [-k, k, 0, 0], [k, -k, 0, 0]]
        return ct.ss(A, [[0], [0], [1], [0]], np.eye(4), np.zeros((4, 1)))
    Q = np.diag([2.0, 1.0, 1.0, 1.0])
    Q[0, 1] = Q[1, 0] = -1.0
    plant = cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                              Q=Q, target=[1, 1, 0, 0])
    result = cs.bangbang_design(plant, 3, objective="time")
    assert result.success
    np.testing.assert_allclose(
        np.append(result.profile.switch_times, result.profile.t_final),
        [1.0027, 2.1089, 3.2152, 4.2179], atol=1e-4)


def test_general_minimax_start_keeps_switch_times_ordered():
    # The template's zero of the nominal equations has unordered switch
    # times here; the design must start from an ordered profile instead
    # of failing to build it.
    plant = paper.floating_oscillator()
    result = cs.bangbang_design(plant, 4, antisymmetric=False, grid=5)
    for profile in (result.profile, result.initial):
        edges = np.append(profile.switch_times, profile.t_final)
        assert np.all(np.diff(edges) >= 0)
    assert result.max_cost < cs.worst_residual(plant, result.initial)[0]


# -- refused inputs and what a failed design says ----------------------

def test_target_scaling_with_the_command_is_refused():
    """A plant whose target is the static equilibrium of the final command
    level: a bang-bang command ends at zero, so the move would be none."""
    plant = cs.UncertainPlant(lambda k: cs.MechanicalSystem(1.0, 0.2, k, k),
                              {"k": (0.7, 1.3)})
    with pytest.raises(ValueError, match="target="):
        cs.bangbang_design(plant, 3)


@pytest.mark.parametrize("target, error, match", [
    ([1.0, 1.0, 1.0], ct.ControlDimension, "target"),
    ("far", TypeError, "target"),
    ([np.nan, 1.0], ValueError, "target"),
])
def test_bad_targets_are_refused_first(plant, target, error, match):
    with pytest.raises(error, match=match):
        cs.bangbang_design(plant, 3, target=target)


@pytest.mark.parametrize("objective", ["minimax", "time"])
def test_short_move_gives_a_profile_or_says_why(plant, objective):
    """target=[0.1, 0.1] used to raise "switch_times must be sorted" from
    inside; now a design whose switch times are in order, or a clear
    failure of the terminal equations."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cs.ConvergenceWarning)
        result = cs.bangbang_design(plant, 3, target=[0.1, 0.1], grid=11,
                                    objective=objective)
    assert np.all(np.diff(result.profile.switch_times) >= 0)
    if not result.success:
        assert result.limited_by == "infeasible zero constraint"
        assert "terminal equations are not met" in result.message


@pytest.mark.parametrize("kwargs, error", [
    (dict(tol=-1.0), ValueError), (dict(tol=float("inf")), ValueError),
    (dict(maxiter=0), ValueError), (dict(max_refinements=-2), ValueError),
    (dict(grid=0), ValueError), (dict(refine="yes"), TypeError),
])
def test_bad_options_are_refused(plant, kwargs, error):
    name = next(iter(kwargs))
    with pytest.raises(error, match=name):
        cs.bangbang_design(plant, 3, **kwargs)


def test_tol_negative_no_longer_succeeds_at_the_start(plant):
    """tol=-1 reported success at the initial guess."""
    with pytest.raises(ValueError, match="tol must be > 0"):
        cs.bangbang_design(plant, 3, objective="time", tol=-1)


def test_refine_false_max_cost_is_certified(plant):
    result = cs.bangbang_design(plant, 3, grid=5, refine=False)
    assert result.grid_max_cost == pytest.approx(result.costs.max())
    ks = np.linspace(0.7, 1.3, 2001)[:, None]
    dense = cs.residual_energy(plant, result.profile.to_shaper(), ks).max()
    assert dense <= result.max_cost * (1 + 1e-9)


@pytest.mark.parametrize("args, match", [
    ((np.eye(2), [0, 0, 0], np.eye(2), [0, 0], [(0, 1)] * 2), "amp_offset"),
    ((np.eye(2), [0, 0], np.eye(3), [0, 0], [(0, 1)] * 2), "time_matrix"),
    ((np.eye(2), [0, 0], np.eye(2), [0, 0, 1], [(0, 1)] * 2), "time_offset"),
    ((np.eye(2), [0, 0], np.eye(2), [0, 0], [(0, 1)] * 3), "bounds"),
    ((np.ones(2), [0, 0], np.eye(2), [0, 0], [(0, 1)] * 2), "amp_matrix"),
])
def test_step_parameterization_shapes(args, match):
    with pytest.raises(ct.ControlDimension, match=match):
        cs.StepParameterization(*args)


def test_step_parameterization_linear_constraint_shapes():
    with pytest.raises(ct.ControlDimension, match="ineq"):
        cs.StepParameterization(np.eye(2), [0, 0], np.eye(2), [0, 0],
                                [(0, 1)] * 2, ineq=(np.ones((1, 3)), [0]))
    with pytest.raises(ct.ControlDimension, match="eq offset"):
        cs.StepParameterization(np.eye(2), [0, 0], np.eye(2), [0, 0],
                                [(0, 1)] * 2, eq=(np.ones((1, 2)), [0, 1]))


# -- the minimax by exchange, the same design on every grid ----------

@pytest.mark.parametrize("num_switches", [5, 7])
def test_design_does_not_depend_on_the_grid_size(plant, num_switches):
    """The 5- and 7-switch minimax at grids 21, 41 and 101 (the fine check
    at its default 1001 points): the same switch times and worst case, a
    worst case no larger than the printed Eq. 53 profile's, and the user's
    grid kept as given at the head of the reported grid."""
    ct.set_defaults("shapers", check_grid=1001)
    results = {g: design(plant, num_switches, grid=g) for g in (21, 41, 101)}
    edges = {g: np.append(r.profile.switch_times, r.profile.t_final)
             for g, r in results.items()}
    for g, r in results.items():
        assert r.success and r.limited_by is None
        assert_allclose(edges[g], edges[41], atol=1e-6)
        assert_allclose(r.max_cost, results[41].max_cost, rtol=1e-8)
        user = plant.grid(g)
        assert_allclose(r.grid[:g], user, rtol=0, atol=0)
        assert r.costs.size == r.grid.shape[0] > g - 1
        # max_cost is the worst over the user's grid and the box.
        user_costs = cs.residual_energy(plant, r.profile.to_shaper(), user)
        assert_allclose(r.costs[:g], user_costs, rtol=1e-9)
        dense = cs.residual_energy(plant, r.profile.to_shaper(),
                                   np.linspace(0.7, 1.3, 4001))
        assert r.max_cost >= max(user_costs.max(), dense.max()) * (1 - 1e-12)
        assert r.grid_max_cost >= r.max_cost * (1 - 1e-5)
    if num_switches == 5:
        assert_allclose(edges[41], EQ53, atol=5e-5)
        assert results[41].max_cost <= worst(plant, profile_of(EQ53))


def test_explicit_grid_gives_the_tensor_grid_design(plant):
    """Scattered points (no tensor grid) go through the same exchange."""
    points = np.random.default_rng(1).uniform(0.7, 1.3, 37)
    scattered = design(plant, 5, grid=points)
    tensor = design(plant, 5, grid=41)
    assert scattered.profile.allclose(tensor.profile, rtol=0, atol=1e-6)
    assert_allclose(scattered.grid[:37, 0], points, rtol=0, atol=0)


def test_exchange_and_full_grid_agree_without_refinement(plant):
    """refine=False minimises over the grid alone (no exchange); on a
    fine grid it gives the refined design to the grid's resolution."""
    refined = design(plant, 5, grid=11)
    alone = cs.bangbang_design(plant, 5, grid=201, refine=False)
    assert alone.grid.shape == (201, 1) and alone.refinements == 0
    assert alone.grid_max_cost <= refined.max_cost * (1 + 1e-9)
    assert_allclose(alone.max_cost, refined.max_cost, rtol=1e-4)


def test_exchange_budget_is_reported(plant):
    """Nine switches need two working-set enlargements: with one allowed
    the design says so, and max_cost is still certified."""
    with pytest.warns(cs.ConvergenceWarning, match="refinement budget"):
        short = cs.bangbang_design(plant, 9, max_refinements=1)
    assert not short.success and short.limited_by == "refinement budget"
    assert short.refinements == 1
    dense = cs.residual_energy(plant, short.profile.to_shaper(),
                               np.linspace(0.7, 1.3, 4001))
    assert short.max_cost >= dense.max() * (1 - 1e-12)
    full = design(plant, 9)
    assert full.refinements == 2 and full.max_cost < short.max_cost


@settings(deadline=None, max_examples=30)
@given(centre=st.lists(st.floats(0.05, 2.0), min_size=3, max_size=3),
       y=st.lists(st.floats(-5.0, 5.0), min_size=3, max_size=3),
       step=st.floats(1e-4, 1.0))
def test_recentred_parameterization_is_the_same_command(centre, y, step):
    """x = centre + step * y gives the same steps, energy and (scaled)
    gradient, and the same constraints."""
    param = cs.bangbang_parameterization(5, scale=6.0, max_duration=20.0)
    centre, y = np.sort(centre), np.array(y)
    moved = exchange._recentred(param, centre, step)
    x = centre + step * y
    for a, b in zip(param.steps(x), moved.steps(y)):
        assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    engine = cs.ResidualEngine(paper.floating_oscillator(), [[0.8], [1.2]])
    J, dJ = param.energy_squared(engine, x, gradient=True)
    Jy, dJy = moved.energy_squared(engine, y, gradient=True)
    assert_allclose(Jy, J, rtol=1e-10)
    assert_allclose(dJy, step * dJ, rtol=1e-9, atol=1e-12 * np.abs(dJ).max())
    G, h = param.ineq
    Gy, hy = moved.ineq
    assert_allclose(Gy @ y - hy, G @ x - h, atol=1e-12)
    lo, hi = zip(*moved.bounds)
    assert_allclose(np.array(lo) * step + centre, 0.0, atol=1e-12)
    assert_allclose(np.array(hi) * step + centre, 20.0 / 2 / 6.0, rtol=1e-12)


def test_tensor_grid_helpers():
    plant = cs.UncertainPlant(lambda a, b: cs.MechanicalSystem(1.0, 0.1, a),
                              {"a": (1.0, 2.0), "b": (0.0, 1.0)})
    points = plant.grid([5, 4])
    assert exchange._tensor_shape(points) == (5, 4)
    assert exchange._tensor_shape(points[::-1]) is None
    assert exchange._tensor_shape(points[:-1]) is None
    # Two peaks of a smooth function, one at a corner.
    a, b = points.T
    values = np.exp(-((a - 1.5) ** 2 + (b - 0.33) ** 2) * 20) \
        + 0.5 * np.exp(-((a - 2.0) ** 2 + (b - 1.0) ** 2) * 20)
    peaks = exchange._tensor_peaks(values, (5, 4))
    assert_allclose(points[peaks], [[1.5, 1 / 3], [2.0, 1.0]])
    top = exchange._peaks(plant, points, values, 0.4, 5, (5, 4))
    assert_allclose(points[top], [[1.5, 1 / 3], [2.0, 1.0]])
    assert exchange._peaks(plant, points, values, 0.9, 5, (5, 4)).size == 1
    # Scattered points: one per peak, 2% of the box apart.
    line = np.linspace(1.0, 2.0, 101)[:, np.newaxis] * [1, 0] + [0, 0.5]
    bump = np.cos(4 * np.pi * (line[:, 0] - 1.0))
    taken = exchange._peaks(plant, line, bump, 0.99, 10, None)
    assert_allclose(line[taken, 0], [1.0, 1.5, 2.0])


def test_max_duration_shorter_than_the_template_is_kept():
    # The start is compressed to max_duration: the minimax design ends by
    # then; a time-optimal move cannot, and says so.
    plant = paper.floating_oscillator()
    result = cs.bangbang_design(plant, 3, max_duration=3.0)
    assert result.success and result.profile.t_final <= 3.0 + 1e-12
    with pytest.warns(cs.ShaperWarning, match="did not converge"):
        short = cs.bangbang_design(plant, 3, max_duration=3.0,
                                   objective="time")
    assert not short.success and short.profile.t_final <= 3.0 + 1e-12
