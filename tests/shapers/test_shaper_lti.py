"""A Shaper where python-control expects a system.

Frequency responses against the closed form ``sum_i A_i exp(-j w t_i)``,
Bode plots of a shaper alone and with a plant, series connections, and
the FIR filter of ``to_tf`` in ``ct.interconnect``.
"""

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import control_shapers as cs


def closed_form(shaper, omega):
    """``H(j w) = sum_i A_i exp(-j w t_i)``, one frequency at a time."""
    return np.array([sum(a * np.exp(-1j * w * t) for a, t in shaper)
                     for w in omega])


def cplx(resp):
    """The complex response (``.complex`` is python-control 0.10.2+)."""
    return np.squeeze(resp.magnitude * np.exp(1j * resp.phase))


def random_shaper(seed, n=6):
    rng = np.random.default_rng(seed)
    return cs.Shaper(rng.normal(size=n), np.sort(rng.uniform(0, 5, n)),
                     name="random")


@pytest.mark.parametrize("shaper", [cs.ZV(1.0, 0.1), cs.EI(2.0, 0.05),
                                    random_shaper(0)], ids=["ZV", "EI", "random"])
def test_frequency_response_is_exact(shaper):
    omega = np.logspace(-1, 1.5, 37)
    resp = ct.frequency_response(shaper, omega)
    assert isinstance(resp, ct.FrequencyResponseData)
    assert_allclose(resp.omega, omega)
    expected = closed_form(shaper, omega)
    assert_allclose(np.squeeze(resp.magnitude), np.abs(expected), rtol=1e-12,
                    atol=1e-14)
    assert_allclose(cplx(resp), expected, rtol=1e-12, atol=1e-14)
    # The method, and to_frd, agree with the function.
    assert_allclose(cplx(shaper.frequency_response(omega)), expected,
                    rtol=1e-12, atol=1e-14)
    assert_allclose(cplx(shaper.to_frd(omega)), expected, rtol=1e-12,
                    atol=1e-14)


@settings(deadline=None, max_examples=30)
@given(st.integers(0, 10 ** 6), st.floats(0.01, 100.0))
def test_frequency_response_closed_form_property(seed, w):
    shaper = random_shaper(seed, n=4)
    resp = shaper.frequency_response(np.array([w]))
    assert_allclose(cplx(resp), closed_form(shaper, [w]), rtol=1e-11,
                    atol=1e-12)


def test_frequency_response_squeeze_and_name():
    zv = cs.ZV(1.0)
    omega = np.array([0.5, 1.0, 2.0])
    assert ct.frequency_response(zv, omega, squeeze=False).magnitude.shape \
        == (1, 1, 3)
    # The shapes python-control gives its own SISO systems (0.10.1 keeps
    # three axes in .magnitude, 0.10.2 squeezes them).
    native = ct.frequency_response(ct.tf([1], [1, 1]), omega)
    assert zv.frequency_response(omega).magnitude.shape \
        == native.magnitude.shape
    assert zv.frequency_response(omega).name == "ZV"
    assert cs.Shaper([1.0], [0.0]).frequency_response(omega).name == "Shaper"
    # Unsorted frequencies are sorted, as python-control does.
    assert_allclose(zv.frequency_response([2.0, 0.5, 1.0]).omega, omega)
    assert zv(np.array([1j, 2j]), squeeze=False).shape == (1, 1, 2)


@pytest.mark.parametrize("omega", [[-1.0, 1.0, 2.0], [0.0, 1.0, 2.0],
                                   [np.nan, 1.0, 2.0]])
def test_frequency_response_bad_omega(omega):
    with pytest.raises(ValueError, match="omega must be"):
        cs.ZV(1.0).frequency_response(np.array(omega))
    with pytest.raises(TypeError, match="omega must be an array of real"):
        cs.ZV(1.0).frequency_response(["a", "b", "c"])


def test_lti_protocol_attributes():
    zv = cs.ZV(1.0, 0.1)
    assert zv.isctime() and zv.isctime(strict=True)
    assert not zv.isdtime() and not zv.isdtime(strict=True)
    assert zv.issiso() and zv.ninputs == 1 and zv.noutputs == 1
    assert zv.dt == 0 and not zv._isstatic()
    assert cs.Shaper([2.0], [0.0])._isstatic()
    assert zv.poles().size == 0
    with pytest.raises(NotImplementedError, match="infinitely many zeros"):
        zv.zeros()
    assert zv.dcgain() == pytest.approx(1.0, rel=1e-15)


def test_default_omega_from_the_times():
    # A ZV shaper at 1 rad/s: pi / duration = wd; pi / dmin the same.
    w = cs.ZV(1.0).default_omega()
    assert (w[0], w[-1]) == (0.1, 10.0)
    assert len(w) == ct.config.defaults["freqplot.number_of_samples"]
    # 1000 times faster: the range moves three decades up.
    w = cs.ZV(1000.0).default_omega(omega_num=11)
    assert_allclose((w[0], w[-1]), (100.0, 1e4))
    # Close impulses extend the top of the range.
    w = cs.Shaper([0.5, 0.25, 0.25], [0.0, 3.0, 3.01]).default_omega()
    assert w[0] == pytest.approx(0.1) and w[-1] >= 100 * np.pi
    assert_allclose(cs.Shaper([1.0], [0.0]).default_omega()[[0, -1]],
                    (0.1, 10.0))
    # The package's one rule for counts, as Smoother.default_omega has it.
    box = cs.Smoother.from_polynomial([2.0], 0.5)
    for shaper in (cs.ZV(1.0), box):
        with pytest.raises(ValueError, match="omega_num must be >= 2"):
            shaper.default_omega(omega_num=1)
        with pytest.raises(TypeError, match="omega_num must be an integer"):
            shaper.default_omega(omega_num=2.5)


def test_bode_plot_of_a_shaper():
    zv = cs.ZV(2.0, 0.1)
    cplt = ct.bode_plot(zv)
    assert isinstance(cplt, ct.ControlPlot)
    line = cplt.lines[0, 0][0]
    omega = zv.default_omega()
    assert_allclose(line.get_xdata(), omega)
    assert_allclose(line.get_ydata(), np.abs(closed_form(zv, omega)),
                    rtol=1e-12, atol=1e-14)
    assert line.get_label() == "ZV"
    assert "ZV" in cplt.figure._suptitle.get_text()


def test_bode_plot_of_a_shaper_and_a_plant():
    zv = cs.ZV(1.0, 0.1)
    plant = ct.tf([1], [1, 0.2, 1], name="plant")
    cplt = ct.bode_plot([zv, plant])
    lines = cplt.lines[0, 0]
    assert [ln.get_label() for ln in lines] == ["ZV", "plant"]
    omega = lines[0].get_xdata()
    assert_allclose(lines[0].get_ydata(), np.abs(closed_form(zv, omega)),
                    rtol=1e-12, atol=1e-14)
    assert_allclose(lines[1].get_xdata(), omega)


@pytest.mark.parametrize("sys", [ct.tf([1], [1, 1]), ct.ss(-1, 1, 1, 0),
                                 ct.tf([1], [1, -0.5], 0.1)],
                         ids=["tf", "ss", "discrete"])
def test_series_with_a_system_names_to_frd_and_to_tf(sys):
    zv = cs.ZV(1.0)
    for connect in (lambda: zv * sys, lambda: sys * zv,
                    lambda: ct.series(zv, sys), lambda: ct.series(sys, zv)):
        with pytest.raises(TypeError, match=r"to_frd\(omega\).*to_tf\(dt\)"):
            connect()


def test_series_with_frd_is_exact():
    zv = cs.ZV(1.0, 0.1)
    omega = np.logspace(-1, 1, 21)
    plant = ct.tf([1], [1, 0.2, 1])
    frd = ct.frd(plant, omega)
    for product in (zv * frd, ct.series(frd, zv)):
        assert_allclose(product.omega, omega)
        assert_allclose(cplx(product),
                        closed_form(zv, omega) * plant(1j * omega),
                        rtol=1e-10)


def test_to_tf_signal_names_in_interconnect():
    # The FIR filter drops into ct.interconnect by name.
    dt = 0.05
    shaper = cs.ZV(2.0).digitize(dt)
    fir = shaper.to_tf(dt, inputs="r", outputs="v", name="fir")
    assert fir.input_labels == ["r"] and fir.output_labels == ["v"]
    assert fir.name == "fir"
    plant = ct.sample_system(ct.tf([4], [1, 0.4, 4]), dt, "zoh")
    plant = ct.tf(plant.num, plant.den, dt, inputs="v", outputs="y",
                  name="plant")
    loop = ct.interconnect([fir, plant], inputs="r", outputs="y")
    timepts = np.arange(200) * dt
    resp = ct.forced_response(loop, timepts, np.ones_like(timepts))
    # The same as shaping the step first, then the plant alone.
    direct = ct.forced_response(plant, timepts, shaper.shape(timepts, 1.0))
    assert_allclose(resp.outputs, direct.outputs, atol=1e-10)
    # Default names stay python-control's.
    assert shaper.to_tf(dt).input_labels == ["u[0]"]


@pytest.mark.parametrize("bad", [5, ["a", "b"], [1]])
def test_to_tf_bad_signal_names(bad):
    with pytest.raises(TypeError, match="inputs must be a string"):
        cs.Shaper([1.0], [0.0]).to_tf(0.1, inputs=bad)


@pytest.mark.parametrize("dt", [1e-15, 1e-300, 1e-7])
def test_to_tf_refuses_huge_filters_before_allocating(dt):
    # 1e-15 was a 22 PiB allocation, 1e-300 "negative
    # dimensions".
    with pytest.raises(ValueError, match=r"taps .*more than 1e\+07"):
        cs.ZV(1.0).to_tf(dt, rounding="nearest")
