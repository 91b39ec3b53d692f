"""Fuzz of the shaper families and the Shaper constructor.

Each case either returns a shaper whose laws hold when checked here with
numpy (DC gain 1, sorted times from 0, residual vibration at the design
mode equal to the closed form's 0 or ``vtol``), or raises a clear error
naming an argument (see ``fuzzlib.call``).
"""

import math
import numbers

import control as ct
import numpy as np
import pytest
from fuzzlib import (
    SPECIAL_FLOATS,
    bad_scalars,
    bad_vectors,
    call,
    frd_closed_form,
    fuzz_settings,
    scalars,
    vibration,
)
from hypothesis import example, given
from hypothesis import strategies as st

import control_shapers as cs

MODAL = ("wn", "zeta", "vtol", "num_derivatives", "order", "name",
         "frequency", "damping")


def real(value):
    """A finite real number that is not a bool."""
    return (isinstance(value, numbers.Real)
            and not isinstance(value, (bool, np.bool_))
            and math.isfinite(value))


def is_bool(value):
    return isinstance(value, (bool, np.bool_))


# (class, largest documented zeta (inclusive?), law at the design mode,
#  extra keyword and its valid range)
FAMILIES = {
    "ZV": (cs.ZV, 1.0, False, "zero", None),
    "ZVD": (cs.ZVD, 1.0, False, "zero", None),
    "ZVDD": (cs.ZVDD, 1.0, False, "zero", None),
    "ZVDDD": (cs.ZVDDD, 1.0, False, "zero", None),
    "MZV": (cs.MZV, 1.0, False, "zero", None),
    "ZVDn": (cs.ZVDn, 1.0, False, "zero", ("num_derivatives", 0, 4)),
    "TimeDelayFilter": (cs.TimeDelayFilter, 1.0, False, "zero",
                        ("order", 1, 4)),
    "UMZV": (cs.UMZV, 0.7, True, "zero", None),
    "UMZVD": (cs.UMZVD, 0.5, True, "zero", None),
    "EI": (cs.EI, 0.5, True, "vtol", ("vtol", 0.01, 0.2)),
    "TwoHumpEI": (cs.TwoHumpEI, 0.4, True, "zero", ("vtol", 0.01, 0.2)),
    "ThreeHumpEI": (cs.ThreeHumpEI, 0.3, True, "vtol", ("vtol", 0.01, 0.2)),
}

# The EI family's verified (documented) ranges are boxes of (largest
# zeta, inclusive; vtol range), as their docstrings state them; outside
# them the constructor may raise ValueError (no design exists).
EI_VERIFIED = {
    "EI": [(0.5, 0.01, 0.15), (0.45, 0.01, 0.2)],
    "TwoHumpEI": [(0.4, 0.01, 0.05), (0.25, 0.01, 0.1), (0.2, 0.01, 0.2)],
    "ThreeHumpEI": [(0.3, 0.01, 0.05)],
}


def documented(wn, zeta, extra, spec):
    """True if the arguments are inside the documented (verified) range."""
    cls, zmax, inclusive, law, extra_spec = spec
    if not (real(wn) and 1e-6 <= wn <= 1e6 and real(zeta)):
        return False
    boxes = EI_VERIFIED.get(cls.__name__)
    if boxes is not None:
        vtol = cs.config._get("vtol") if extra is None else extra
        return real(vtol) and any(0 <= zeta <= z and low <= vtol <= high
                                  for z, low, high in boxes)
    if not (0 <= zeta < zmax or (inclusive and zeta == zmax)):
        return False
    if extra_spec is None:
        return True
    _, low, high = extra_spec
    if extra_spec[0] in ("num_derivatives", "order"):
        return (isinstance(extra, numbers.Integral) and not is_bool(extra)
                and low <= extra)
    return real(extra) and low <= extra <= high


def check_family_shaper(shaper, wn, zeta, extra, spec):
    """The laws of a returned family shaper, checked independently."""
    _, _, _, law, extra_spec = spec
    a, t = np.asarray(shaper.amplitudes), np.asarray(shaper.times)
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(t))
    assert a.size >= 2, f"collapsed to {a.size} impulse(s): {shaper!r}"
    assert t[0] == 0 and np.all(np.diff(t) > 0)
    assert a.sum() == pytest.approx(1.0, abs=1e-9)
    w = float(wn)
    zeta = float(zeta)
    v = vibration(a, t, w, zeta)
    if law == "zero":
        assert v < 1e-8, f"V at the design mode is {v}, not 0"
    else:
        vtol = (cs.config._get("vtol") if extra is None or extra_spec is None
                else float(extra))
        assert v == pytest.approx(vtol, rel=1e-6, abs=1e-9)
    for zero in getattr(shaper, "zero_frequencies", ()):
        assert vibration(a, t, zero, zeta) < 1e-8
    # The method agrees with the closed form written out here.
    assert shaper.residual_vibration(w, zeta) == pytest.approx(
        v, rel=1e-9, abs=1e-12)


def family_strategy(name):
    spec = FAMILIES[name]
    extra_spec = spec[4]
    if extra_spec is None:
        extra = st.none()
    elif extra_spec[0] in ("num_derivatives", "order"):
        extra = st.one_of(st.integers(-2, 4), bad_scalars())
    else:
        extra = scalars(extra_spec[1], extra_spec[2])
    return st.tuples(
        st.one_of(st.floats(1e-6, 1e6), st.sampled_from(SPECIAL_FLOATS),
                  bad_scalars()),
        st.one_of(st.floats(0, spec[1]), bad_scalars()), extra)


def run_family(name, args):
    spec = FAMILIES[name]
    wn, zeta, extra = args
    kwargs = {} if spec[4] is None or extra is None else {spec[4][0]: extra}
    out = call(spec[0], wn, zeta, names=MODAL, **kwargs)
    if out.ok:
        check_family_shaper(out.value, wn, zeta, extra, spec)
    elif documented(wn, zeta, extra, spec):
        raise AssertionError(f"documented input refused: {out.error!r}")


FAST = ["ZV", "ZVD", "ZVDD", "ZVDDD", "MZV", "ZVDn", "TimeDelayFilter"]
SOLVED = ["UMZV", "UMZVD", "EI", "TwoHumpEI", "ThreeHumpEI"]


@pytest.mark.parametrize("name", FAST)
@fuzz_settings(40)
@given(data=st.data())
def test_closed_form_families(name, data):
    run_family(name, data.draw(family_strategy(name)))


@pytest.mark.parametrize("name", SOLVED)
@fuzz_settings(20)
@given(data=st.data())
def test_solved_families(name, data):
    run_family(name, data.draw(family_strategy(name)))


@pytest.mark.parametrize("name, args", [
    pytest.param("EI", (1.0, 0.1, 0.05)),
    pytest.param("ZV", (1e13, 0.0, None)),
    pytest.param("ZVDn", (1e13, 0.1, 2)),
    pytest.param("TwoHumpEI", (1e13, 0.0, None)),
    pytest.param("ZV", (5e-324, 0.0, None)),
    pytest.param("UMZV", (5e-324, 0.0, None)),
    # Past the verified ranges: a ValueError naming zeta and vtol, never
    # an unconverged shaper (V at the design mode not vtol).
    pytest.param("EI", (1.0, 0.5, 0.2)),
    pytest.param("TwoHumpEI", (1.0, 0.3, 0.1)),
    pytest.param("ThreeHumpEI", (1.0, 0.2, 0.15)),
    pytest.param("EI", (1.0, 0.1, 0.9)),
])
def test_family_findings(name, args):
    run_family(name, args)


# -- the constructor ---------------------------------------------------------
def _has_bool(values):
    try:
        return any(is_bool(v) for v in np.asarray(values, dtype=object).ravel())
    except Exception:  # a ragged list: its elements are refused anyway
        return False


@fuzz_settings(40)
@given(amplitudes=bad_vectors(), times=bad_vectors(),
       name=st.sampled_from([None, "x", 5, b"b"]))
def test_shaper_constructor(amplitudes, times, name):
    out = call(cs.Shaper, amplitudes, times, name=name,
               names=("amplitudes", "times", "name"))
    if not out.ok:
        return
    assert not _has_bool(amplitudes) and not _has_bool(times), (
        "booleans accepted as amplitudes or times")
    s = out.value
    a0 = np.asarray(amplitudes, dtype=float).ravel()
    t0 = np.asarray(times, dtype=float).ravel()
    assert np.all(np.isfinite(s.amplitudes)) and np.all(s.times >= 0)
    assert np.all(np.diff(s.times) > 0)
    assert s.amplitudes.sum() == pytest.approx(a0.sum(), rel=1e-12, abs=1e-12)
    assert not s.amplitudes.flags.writeable
    # Merging equal times changes nothing of H(j w) = sum A exp(-j w t).
    omega = np.array([0.1, 1.0, 3.0])
    assert np.allclose(s.to_frd(omega).fresp.ravel(),
                       frd_closed_form(a0, t0, omega), rtol=1e-9, atol=1e-9)


def test_bool_amplitudes_refused():
    out = call(cs.Shaper, [True, 1.0], [0.0, 1.0], names=("amplitudes",))
    assert not out.ok


# -- multi-mode filters --------------------------------------------------------
@fuzz_settings(15)
@example(wn=[1.0], zeta=0.05, multiplicity=1, positive=True)
@example(wn=[1.0, 4.0], zeta=0.1, multiplicity=2, positive=False)
@given(wn=st.lists(st.one_of(st.floats(0.5, 5), bad_scalars()), min_size=1,
                   max_size=2),
       zeta=st.one_of(st.floats(0, 0.3), bad_scalars()),
       multiplicity=st.one_of(st.integers(-1, 2), bad_scalars()),
       positive=st.sampled_from([True, False, "yes", None]))
def test_from_poles(wn, zeta, multiplicity, positive):
    try:
        poles = [complex(-zeta * w, w * math.sqrt(1 - zeta ** 2))
                 for w in wn]
    except (TypeError, ValueError):
        poles = wn
    out = call(cs.from_poles, poles, multiplicity=multiplicity,
               positive=positive,
               names=("poles", "multiplicity", "positive"))
    if not out.ok:
        return
    s = out.value
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-9)
    assert s.times[0] == 0 and np.all(np.diff(s.times) > 0)
    if positive is True:
        assert np.all(s.amplitudes >= -1e-10)
    for p in poles:
        # The filter vanishes at each cancelled pole: H(p) = 0.
        h = np.sum(s.amplitudes * np.exp(-complex(p) * s.times))
        assert abs(h) < 1e-7


SYSTEMS = {
    "stable": lambda: ct.tf([4.0], [1, 0.4, 4.0]),
    "two modes": lambda: ct.tf([1.0], [1, 0.1, 1]) * ct.tf([9], [1, .3, 9]),
    "unstable": lambda: ct.tf([1.0], [1, -0.2, 1]),
    "static": lambda: ct.tf([2.0], [1.0]),
    "real poles": lambda: ct.tf([1.0], [1, 3, 2]),
    "cancelled": lambda: ct.tf([1, 0.2, 1], [1, 0.2, 1]) * ct.tf(1, [1, 1]),
    "discrete": lambda: ct.sample_system(ct.tf([4.0], [1, 0.4, 4.0]), 0.1),
    "mimo": lambda: ct.tf([[[1], [1]]], [[[1, 0.1, 1], [1, 0.2, 4]]]),
    "not a system": lambda: "sys",
}


@fuzz_settings(30)
@example(system="two modes", shaper=cs.ZVD, mode=1)
@given(system=st.sampled_from(sorted(SYSTEMS)),
       shaper=st.sampled_from([cs.ZV, cs.ZVD, cs.EI, "ZV", None]),
       mode=st.one_of(st.integers(-2, 3), bad_scalars()))
def test_from_plant(system, shaper, mode):
    sys = SYSTEMS[system]()
    out = call(cs.from_plant, sys, shaper, mode=mode,
               names=("plant", "shaper", "mode"))
    if not out.ok:
        return
    assert system not in ("unstable", "static", "real poles", "cancelled",
                          "not a system"), f"{system} plant accepted"
    s = out.value
    wn, zeta, _ = ct.damp(sys, doprint=False)
    osc = [(w, z) for w, z, p in zip(wn, zeta, ct.poles(sys))
           if p.imag > 1e-9 * max(1, abs(p))]
    osc = sorted(set((round(w, 9), round(z, 9)) for w, z in osc))
    w, z = osc[mode]
    assert vibration(s.amplitudes, s.times, w, z) < 1e-6 or shaper is cs.EI


def test_from_plant_shaper_not_a_class():
    out = call(cs.from_plant, SYSTEMS["stable"](), "ZV", names=("shaper",))
    assert not out.ok


def test_from_plant_cancelled_mode():
    out = call(cs.from_plant, SYSTEMS["cancelled"](), names=("plant", "mode"))
    assert not out.ok
