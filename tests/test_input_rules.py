"""The package's rules for frequency arguments, grid sizes, boolean flags
and the pickling of value types, across the public entry points."""

import copy
import math
import pickle

import control as ct
import numpy as np
import pytest
from fuzzlib import call, fuzz_settings
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers import _validate

ZV_AMPS = np.array([0.5, 0.5])
ZV_TIMES = np.array([0.0, np.pi])


def _zv():
    return cs.Shaper(ZV_AMPS, ZV_TIMES, name="ZV")


def _smoother():
    return cs.Smoother([0.0, 1.0, 2.0], [[0.0, 1.0], [1.0, -1.0]])


def _zv_response(omega):
    """Closed form of the ZV shaper's H(j omega)."""
    omega = np.asarray(omega, dtype=float)
    return np.exp(-1j * np.multiply.outer(omega, ZV_TIMES)) @ ZV_AMPS


def _zv_vibration(w):
    """Closed form of the undamped ZV residual vibration at w."""
    return np.abs(np.cos(np.asarray(w) * np.pi / 2))


# Every public function taking `omega`, as a function of omega only.
OMEGA_CALLS = {
    "Shaper.frequency_response": lambda w: ct.frequency_response(_zv(), w),
    "Shaper.to_frd": lambda w: _zv().to_frd(w),
    "Smoother.to_frd": lambda w: _smoother().to_frd(w),
    "Smoother.frequency_response":
        lambda w: ct.frequency_response(_smoother(), w),
    "residual_vibration_response":
        lambda w: cs.residual_vibration_response(_zv(), 1.0, omega=w),
}

BAD_OMEGAS = [
    ([], "non-empty"),
    (np.array([]), "non-empty"),
    ([[1.0, 2.0], [3.0, 4.0]], "1-D"),
    ([math.nan, 1.0], "finite"),
    ([1.0, math.inf], "finite"),
    ([-1.0, 2.0], "> 0"),
    ([0.0, 2.0], "> 0"),
]


@pytest.mark.parametrize("name", sorted(OMEGA_CALLS))
@pytest.mark.parametrize("omega, match", BAD_OMEGAS)
def test_bad_omega_is_refused_naming_it(name, omega, match):
    with pytest.raises(ValueError, match="omega") as info:
        OMEGA_CALLS[name](omega)
    # python-control reads a 2-D list as its own grid first.
    if not (name.endswith("frequency_response") and match == "1-D"):
        assert match in str(info.value)


@pytest.mark.parametrize("name", sorted(OMEGA_CALLS))
def test_unsorted_omega_is_sorted_as_python_control_sorts_it(name):
    out = OMEGA_CALLS[name]([3.0, 1.0, 2.0])
    np.testing.assert_array_equal(out.omega, [1.0, 2.0, 3.0])
    expected = ct.frequency_response(ct.tf([1], [1, 1]), [3.0, 1.0, 2.0])
    np.testing.assert_array_equal(expected.omega, out.omega)


def test_compare_shapers_refuses_bad_omega_before_designing():
    modes = [((0.9, 1.1), 0.0)]
    for omega, match in BAD_OMEGAS:
        with pytest.raises(ValueError, match=f"omega must .*{match}"):
            cs.compare_shapers(modes, ["ZV"], vtol=0.05, omega=omega)
    result = cs.compare_shapers(modes, ["ZV"], vtol=0.05,
                                omega=[2.0, 1.0, 1.5])
    np.testing.assert_array_equal(result.omega, [1.0, 1.5, 2.0])


# Huge but below the float range divided by the shaper's duration (a
# frequency near 1.8e308 overflows w * t in the residual vibration).
frequency_lists = st.lists(
    st.one_of(st.floats(min_value=-1e300, max_value=1e300),
              st.sampled_from([math.nan, math.inf, -math.inf, 1e300,
                               1e-300, 5e-324, -0.0])),
    min_size=0, max_size=6)


@fuzz_settings(max_examples=40)
@given(omega=frequency_lists, two_d=st.booleans())
def test_frequency_arguments_hostile(omega, two_d):
    arg = np.reshape(omega, (1, -1)) if two_d and omega else omega
    for name in ("Shaper.to_frd", "residual_vibration_response"):
        out = call(OMEGA_CALLS[name], arg, names="omega")
        good = (bool(omega) and not (two_d and omega)
                and all(np.isfinite(omega)) and all(w > 0 for w in omega))
        assert out.ok == good, (name, omega, out)
        if not good:
            continue
        w = np.sort(np.asarray(omega, dtype=float))
        np.testing.assert_array_equal(out.value.omega, w)
        if name == "Shaper.to_frd":
            np.testing.assert_allclose(
                # frdata: python-control 0.10.2; fresp: 0.10.1.
                np.squeeze(getattr(out.value, "frdata", None)
                           if hasattr(out.value, "frdata")
                           else out.value.fresp, axis=(0, 1)),
                _zv_response(w),
                atol=1e-12)
        else:
            np.testing.assert_allclose(out.value.values[0], _zv_vibration(w),
                                       atol=1e-12)


def test_frequency_vector_scalar_is_one_frequency():
    np.testing.assert_array_equal(_validate.frequency_vector(2.0), [2.0])
    with pytest.raises(TypeError, match="omega"):
        _validate.frequency_vector(["a"])


# -- sizes of generated grids -------------------------------------------------
@pytest.mark.parametrize("make", [_zv, _smoother])
@pytest.mark.parametrize("num", [10 ** 20, _validate.MAX_GRID_SIZE + 1])
def test_default_omega_bounds_omega_num(make, num):
    with pytest.raises(ValueError, match="omega_num must be <= 16777216"):
        make().default_omega(omega_num=num)


def test_default_omega_at_the_bound_and_below():
    w = _zv().default_omega(omega_num=3)
    np.testing.assert_allclose(w, [0.1, 1.0, 10.0])
    assert _validate.grid_count(_validate.MAX_GRID_SIZE) == 2 ** 24


def test_residual_vibration_response_bounds_omega_num():
    with pytest.raises(ValueError, match="omega_num"):
        cs.residual_vibration_response(_zv(), 1.0, omega_num=10 ** 20)


# -- boolean flags ------------------------------------------------------------
def _engine():
    return cs.ResidualEngine(ct.tf([1.0], [1.0, 0.2, 1.0]))


FLAG_CALLS = {
    "gradient": lambda e, v: e.energy_squared(ZV_AMPS, ZV_TIMES, gradient=v),
    "jacobian": lambda e, v: e.state(ZV_AMPS, ZV_TIMES, jacobian=v),
}


@pytest.mark.parametrize("value", ["no", 0, 1, None, np.array([True])])
def test_engine_flags_must_be_booleans(value):
    engine = _engine()
    for flag, run in FLAG_CALLS.items():
        with pytest.raises(TypeError, match=f"{flag} must be True or False"):
            run(engine, value)
    with pytest.raises(TypeError, match="jacobian must be True or False"):
        engine.error(ZV_AMPS, ZV_TIMES, jacobian=value)


def test_engine_cache_flag_must_be_boolean():
    with pytest.raises(TypeError, match="cache must be True or False"):
        cs.ResidualEngine(ct.tf([1.0], [1.0, 0.2, 1.0]), cache="no")


def test_engine_flags_true_and_false_agree():
    engine = _engine()
    J = engine.energy_squared(ZV_AMPS, ZV_TIMES, gradient=False)
    J2, dA, dT = engine.energy_squared(ZV_AMPS, ZV_TIMES, gradient=np.True_)
    np.testing.assert_array_equal(J, J2)
    # The gradient against central finite differences.
    h = 1e-6
    for k in range(2):
        step = np.zeros(2)
        step[k] = h
        fd = (engine.energy_squared(ZV_AMPS + step, ZV_TIMES)
              - engine.energy_squared(ZV_AMPS - step, ZV_TIMES)) / (2 * h)
        np.testing.assert_allclose(dA[:, k], fd, rtol=1e-5, atol=1e-9)


@pytest.mark.parametrize("flag", ["transpose", "return_states"])
def test_shaped_response_flags_must_be_booleans(flag):
    plant = ct.tf([1.0], [1.0, 0.2, 1.0])
    with pytest.raises(TypeError, match=f"{flag} must be True or False"):
        cs.shaped_response(plant, _zv(), **{flag: "no"})


def test_bangbang_response_return_states_must_be_boolean():
    plant = ct.tf([1.0], [1.0, 0.0, 0.0])
    with pytest.raises(TypeError, match="return_states must be True or False"):
        cs.bangbang_response(plant, cs.BangBang([0.5, 1.0], 1.5),
                             return_states="no")


# -- pickling and copying of the value types ----------------------------------
def _arrays(obj):
    """Flags of every array of `obj`, attributes and items of tuples/lists."""
    out = {}
    for key, value in obj.__dict__.items():
        if isinstance(value, np.ndarray):
            out[key] = value.flags.writeable
        elif isinstance(value, (tuple, list)):
            for i, item in enumerate(value):
                if isinstance(item, np.ndarray):
                    out[(key, i)] = item.flags.writeable
    return out


VALUES = {"Shaper": _zv, "ZV": lambda: cs.ZV(1.0, 0.1),
          "Smoother": _smoother,
          "BangBang": lambda: cs.BangBang([0.5, 1.0], 1.5)}
COPIES = {"copy": copy.copy, "deepcopy": copy.deepcopy,
          "pickle": lambda x: pickle.loads(pickle.dumps(x))}


@pytest.mark.parametrize("kind", sorted(VALUES))
@pytest.mark.parametrize("how", sorted(COPIES))
def test_value_copies_keep_every_array_flag(kind, how):
    original = VALUES[kind]()
    flags = _arrays(original)
    assert flags and not all(flags.values()) or kind == "BangBang"
    duplicate = COPIES[how](original)
    assert _arrays(duplicate) == flags
    assert _arrays(original) == flags  # the original unchanged
    assert duplicate == original
    assert "_readonly_arrays" not in duplicate.__dict__


def test_shaper_design_poles_are_read_only_in_the_original_too():
    original = cs.ZV(1.0)
    assert original._zeros_at.size == 1
    assert not original._zeros_at.flags.writeable
    assert not (original * cs.ZV(3.0))._zeros_at.flags.writeable


@pytest.mark.parametrize("how", sorted(COPIES))
def test_writeable_arrays_stay_writeable(how):
    # A writeable array attribute (none of the package's own, all
    # read-only) is neither frozen in the copy nor in the original.
    original = _zv()
    original.scratch = np.zeros(3)
    original.parts = (np.ones(2), ZV_AMPS.copy())
    original.parts[1].setflags(write=False)
    duplicate = COPIES[how](original)
    assert _arrays(duplicate) == _arrays(original) == {
        "_amplitudes": False, "_times": False, "_zeros_at": False,
        "scratch": True, ("parts", 0): True, ("parts", 1): False}
    duplicate.scratch[0] = 1.0  # writeable indeed
    if how != "copy":
        assert original.scratch[0] == 0.0


# -- IntegrationEngine: the integrated span is bounded ------------------------
def _integration(wn=1.0):
    return cs.IntegrationEngine(cs.MechanicalSystem(1.0, 0.02 * wn, wn ** 2,
                                                    1.0))


@pytest.mark.parametrize("t_final", [1e9, 1e300])
def test_integration_engine_refuses_a_huge_t_final(t_final):
    engine = _integration()
    with pytest.raises(ValueError, match="t_final must be within 100000 "
                                         "periods of the fastest mode"):
        engine.state([1.0], [0.0], t_final)
    with pytest.raises(ValueError, match="t_final"):
        engine.energy_squared([1.0], [0.0], t_final, gradient=True)


def test_integration_engine_bound_is_periods_of_the_fastest_mode():
    # wn = 100 rad/s: 1e5 periods are 2 pi 1e3 s; the span counts from
    # the first step.
    engine = _integration(100.0)
    bound = 1e5 * 2 * np.pi / 100.0
    with pytest.raises(ValueError, match="t_final"):
        engine.state([1.0], [0.0], 1.001 * bound)
    with pytest.raises(ValueError, match="t_final"):
        engine.state([0.5, 0.5], [1.0, 2.0], 1.0 + 1.001 * bound)


def test_integration_engine_within_the_bound_matches_the_closed_form():
    engine, exact = _integration(), cs.ResidualEngine(
        cs.MechanicalSystem(1.0, 0.02, 1.0, 1.0))
    for t_final in (4.0, 40.0):
        np.testing.assert_allclose(
            engine.state(ZV_AMPS, ZV_TIMES, t_final),
            exact.state(ZV_AMPS, ZV_TIMES, t_final), rtol=1e-6, atol=1e-8)


def test_integration_engine_documents_its_tolerance_floor():
    doc = cs.IntegrationEngine.__doc__
    assert r"100 \varepsilon \sqrt{N}" in doc and r"N \ge 21" in doc
