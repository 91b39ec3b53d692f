"""smoother_design: certified, positive, shortest within its basis;
checked with the exact V on points the design never saw and with
finite differences of the kernel."""

import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.design import smoother as design

W = 2 * np.pi * 40.0


def test_band_design_is_certified_on_unseen_points():
    result = cs.smoother_design((0.8 * W, 1.25 * W), zeta=(0.0, 0.1))
    sm = result.smoother
    assert result.success and result.status == 0
    assert isinstance(result, cs.DesignResult) and result.shaper is None
    assert repr(result).startswith("DesignResult(Smoother(8 piece(s)")
    rng = np.random.default_rng(1)
    w = rng.uniform(0.8 * W, 1.25 * W, 3000)
    z = rng.uniform(0.0, 0.1, 3000)
    assert sm.residual_vibration(w, z).max() <= 0.05 * (1 + 1e-3)
    assert result.max_cost <= 0.05 * (1 + 1e-6)
    assert sm.dcgain() == pytest.approx(1.0, rel=1e-12)
    t = np.linspace(0, sm.duration, 5001)
    assert sm.kernel(t).min() >= -1e-12
    assert sm.kernel(0.0) == 0.0
    assert result.bounds["zero_ends"] is True
    assert result.bounds["band"] == (0.8 * W, 1.25 * W)


def test_shortest_within_the_basis():
    # 0.2 % shorter than the design, no smoother of this basis exists.
    result = cs.smoother_design((0.9 * W, 1.1 * W), zeta=0.05)
    basis = design._Basis(8, 4)
    pts = design._band_mesh((0.9 * W, 1.1 * W), (0.05, 0.05), 200, 3)
    shorter = design._feasible(basis, pts, result.smoother.duration
                               * (1 - 2e-3), 0.05 / np.cos(np.pi / 24),
                               True, None, None)
    assert shorter is None


@pytest.mark.parametrize("scale", [1e-9, 1e12])
def test_the_design_does_not_depend_on_the_time_scale(scale):
    ref = cs.smoother_design((0.9 * W, 1.1 * W), zeta=0.05)
    far = cs.smoother_design((0.9 * W * scale, 1.1 * W * scale), zeta=0.05)
    assert far.success
    assert far.smoother.duration * scale == pytest.approx(
        ref.smoother.duration, rel=2e-3)


def test_wider_band_needs_a_longer_smoother():
    narrow = cs.smoother_design((0.95 * W, 1.05 * W))
    wide = cs.smoother_design((0.7 * W, 1.4 * W))
    assert narrow.success and wide.success
    assert wide.smoother.duration > narrow.smoother.duration


def test_jerk_bound_holds_by_finite_differences():
    free = cs.smoother_design((0.9 * W, 1.1 * W), degree=4)
    sm0 = free.smoother
    t = np.linspace(0, sm0.duration, 20001)
    dt = t[1] - t[0]
    jerk0 = np.abs(np.diff(sm0.kernel(t), 2) / dt ** 2).max()
    bound = 0.5 * jerk0
    result = cs.smoother_design((0.9 * W, 1.1 * W), degree=4,
                                max_jerk=bound)
    sm = result.smoother
    assert result.success and result.bounds["max_jerk"] == bound
    t = np.linspace(0, sm.duration, 20001)
    dt = t[1] - t[0]
    jerk = np.abs(np.diff(sm.kernel(t), 2) / dt ** 2)
    assert jerk.max() <= bound * (1 + 1e-3)
    assert sm.duration > sm0.duration


def test_fixed_plant_and_uncertain_plant():
    plant = ct.tf([W ** 2], [1, 2 * 0.05 * W, W ** 2])
    fixed = cs.smoother_design(plant)
    assert fixed.success and fixed.bounds["modes"] == (0,)
    assert fixed.worst_modes[0, 0] == pytest.approx(W)
    assert fixed.smoother.residual_vibration(W, 0.05) <= 0.05 * (1 + 1e-6)

    def build(k):
        return cs.MechanicalSystem(1.0, 2 * 0.02 * np.sqrt(k), k, 1.0)

    box = cs.UncertainPlant(build, {"k": (0.8 * W ** 2, 1.2 * W ** 2)})
    result = cs.smoother_design(box)
    assert result.success
    # The worst case is reached in the box, at the mode it reports.
    k = result.worst_params["k"]
    assert 0.8 * W ** 2 <= k <= 1.2 * W ** 2
    wk, zk = cs.mode_samples(box, [[k]])
    assert result.worst_modes[0, 0] == pytest.approx(wk[0, 0])
    assert result.smoother.residual_vibration(wk[0, 0], zk[0, 0]) == \
        pytest.approx(result.max_cost, rel=1e-12)
    # Independent samples of the box, their modes from the poles.
    params = np.random.default_rng(4).uniform(0.8 * W ** 2, 1.2 * W ** 2,
                                              (500, 1))
    wn, zeta = cs.mode_samples(box, params)
    v = result.smoother.residual_vibration(wn[:, 0], zeta[:, 0])
    assert v.max() <= 0.05 * (1 + 1e-3)
    assert fixed.smoother.duration < result.smoother.duration


def test_smoother_in_a_cascade_with_its_design():
    sm = cs.smoother_design((0.9 * W, 1.1 * W)).smoother
    zv = cs.ZV(3 * W)
    both = sm * zv
    assert both.residual_vibration(3 * W) < 1e-10
    assert both.residual_vibration(W) <= 0.05 * (1 + 1e-6)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(target=(2.0, 1.0)), ValueError, "band"),
    (dict(target=(-1.0, 1.0)), ValueError, "band"),
    (dict(target=(1.0, np.inf)), ValueError, "band"),
    (dict(target=(1e-300, 1e300)), ValueError, "band"),
    (dict(target="x"), ValueError, "band"),
    (dict(target=(1.0, 2.0), vtol=0.0), ValueError, "vtol"),
    (dict(target=(1.0, 2.0), zeta=1.0), ValueError, "zeta"),
    (dict(target=(1.0, 2.0), zeta=(0.2, 0.1)), ValueError, "zeta"),
    (dict(target=(1.0, 2.0), degree=9), ValueError, "degree"),
    (dict(target=(1.0, 2.0), degree=0), ValueError, "degree"),
    (dict(target=(1.0, 2.0), pieces=65), ValueError, "pieces"),
    (dict(target=(1.0, 2.0), max_jerk=-1.0), ValueError, "max_jerk"),
    (dict(target=(1.0, 2.0), degree=1, max_jerk=1.0), ValueError,
     "max_jerk"),
    (dict(target=(1.0, 2.0), zero_ends="yes"), TypeError, "zero_ends"),
    (dict(target=(1.0, 2.0), name=3), TypeError, "name"),
    (dict(target=ct.tf([1], [1, 0.1, 1]), zeta=0.1), ValueError, "zeta"),
])
def test_bad_arguments(kwargs, error, match):
    target = kwargs.pop("target")
    with pytest.raises(error, match=match):
        cs.smoother_design(target, **kwargs)


@settings(max_examples=12, deadline=None)
@given(st.floats(0.01, 1e4), st.floats(1.0, 3.0), st.floats(0.0, 0.3),
       st.floats(0.01, 0.3), st.integers(1, 5), st.integers(1, 10),
       st.booleans())
def test_fuzz_design_is_certified_or_says_why(w0, ratio, zeta, vtol, degree,
                                              pieces, zero_ends):
    band = (w0, w0 * ratio)
    if zero_ends and pieces + degree < 3:
        with pytest.raises(ValueError, match="zero_ends"):
            cs.smoother_design(band, zeta=zeta, vtol=vtol, degree=degree,
                               pieces=pieces, zero_ends=zero_ends)
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = cs.smoother_design(band, zeta=zeta, vtol=vtol,
                                    degree=degree, pieces=pieces,
                                    zero_ends=zero_ends)
    if result.success:
        w = np.geomspace(*band, 997)
        assert result.smoother.residual_vibration(w, zeta).max() \
            <= vtol * (1 + 1e-3)
        assert result.smoother.dcgain() == pytest.approx(1.0, rel=1e-9)
    else:
        assert "vtol" in result.message


def test_estimated_modes_with_intervals():
    # Two estimated modes, their frequencies known to an interval.
    modes = [((1.6, 2.4), 0.02), ((5.6, 8.4), 0.05)]
    plant = cs.uncertain_plant_from_modes(modes)
    result = cs.smoother_design(plant)
    assert result.success and len(result.worst_vibration) == 2
    sm = result.smoother
    rng = np.random.default_rng(2)
    for (lo, hi), zeta in modes:
        w = rng.uniform(lo, hi, 400)
        assert sm.residual_vibration(w, zeta).max() <= 0.05 * (1 + 1e-3)
