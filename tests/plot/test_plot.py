"""Tests of control_shapers.plot.figures: the returned ControlPlot objects."""

import matplotlib

matplotlib.use("Agg")

import control as ct  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

import control_shapers as cs  # noqa: E402

WN = 2 * np.pi * 0.7
ZETA = 0.05


def zv(wn=WN, zeta=ZETA):
    wd = wn * np.sqrt(1 - zeta ** 2)
    K = np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2))
    return cs.Shaper(np.array([1, K]) / (1 + K), [0, np.pi / wd], name="ZV")


def zvd():
    return (zv() * zv()).with_name("ZVD")


def legend_texts(legend):
    return [text.get_text() for text in legend.get_texts()]


def suptitle(fig):
    return fig._suptitle.get_text() if fig._suptitle is not None else None


def check_lines(cplt, shape):
    assert isinstance(cplt, ct.ControlPlot)
    assert cplt.lines.shape == shape and cplt.axes.shape == shape
    for index in np.ndindex(shape):
        assert all(isinstance(line, Line2D) for line in cplt.lines[index])
        assert all(line.axes is cplt.axes[index] for line in cplt.lines[index])
    assert cplt.figure is cplt.axes[0, 0].figure


# -- impulse_plot ----------------------------------------------------------------
def test_impulse_plot_lines_labels_legend_title():
    shapers = [zv(), zvd()]
    cplt = cs.impulse_plot(shapers)
    check_lines(cplt, (1, 1))
    lines = cplt.lines[0, 0]
    assert len(lines) == 4
    ax = cplt.axes[0, 0]
    assert ax.get_xlabel() == "Time [s]"
    assert ax.get_ylabel() == "Amplitude"
    assert legend_texts(cplt.legend[0, 0]) == ["ZV", "ZVD"]
    assert suptitle(cplt.figure) == "Impulse sequence of ZV, ZVD"
    for k, shaper in enumerate(shapers):
        stems, marks = lines[2 * k], lines[2 * k + 1]
        np.testing.assert_array_equal(marks.get_xdata(), shaper.times)
        np.testing.assert_array_equal(marks.get_ydata(), shaper.amplitudes)
        assert stems.get_color() == marks.get_color()
        ys = stems.get_ydata()
        np.testing.assert_array_equal(ys[1::3], shaper.amplitudes)
        np.testing.assert_array_equal(ys[0::3], 0.0)
    # one color per shaper
    assert lines[0].get_color() != lines[2].get_color()


def test_impulse_plot_single_shaper_fmt_kwargs_label():
    cplt = cs.impulse_plot(zv(), "rs--", label="mine", linewidth=3,
                           title=False)
    stems, marks = cplt.lines[0, 0]
    assert stems.get_color() == "r" and marks.get_color() == "r"
    assert marks.get_marker() == "s" and stems.get_linestyle() == "--"
    assert stems.get_linewidth() == 3
    assert marks.get_label() == "mine"
    assert cplt.legend[0, 0] is None          # single shaper: no legend
    assert suptitle(cplt.figure) is None      # title=False
    forced = cs.impulse_plot(zv(), legend_loc="lower left", title=False,
                             ax=cplt.axes[0, 0])
    assert legend_texts(forced.legend[0, 0]) == ["mine", "ZV"]


def test_impulse_plot_ax_reuse_and_title():
    fig, ax = plt.subplots()
    cplt = cs.impulse_plot([zv(), zvd()], ax=ax)
    assert cplt.axes[0, 0] is ax and cplt.figure is fig
    assert suptitle(fig) is None              # no default title with ax=
    cs.impulse_plot(zv(), ax=ax, title="Mine")
    assert suptitle(fig) == "Mine"
    assert len(ax.get_lines()) == 1 + 6       # baseline + 3 shapers x 2


def test_impulse_plot_unnamed_and_errors():
    cplt = cs.impulse_plot([cs.Shaper([1.0], [0.0]), zv()])
    assert legend_texts(cplt.legend[0, 0]) == ["shaper[0]", "ZV"]
    with pytest.raises(TypeError, match="shapers must be a Shaper"):
        cs.impulse_plot([zv(), 3])
    with pytest.raises(ValueError, match="label must give 2"):
        cs.impulse_plot([zv(), zvd()], label=["a"])
    with pytest.raises(AttributeError):       # matplotlib's own error
        cs.impulse_plot(zv(), notakeyword=1)


def test_rcparams_fonts():
    cplt = cs.impulse_plot(zv(), rcParams={"axes.labelsize": 17})
    assert cplt.axes[0, 0].xaxis.label.get_fontsize() == 17
    plt.figure()
    default = cs.impulse_plot(zv())
    size = ct.config.defaults["ctrlplot.rcParams"]["axes.labelsize"]
    assert default.axes[0, 0].xaxis.label.get_fontsize() == \
        matplotlib.font_manager.FontProperties(size=size).get_size_in_points()


# -- residual_vibration_plot --------------------------------------------------------
def band(shapers, wn=WN, zeta=ZETA, **kwargs):
    return cs.residual_vibration_response(shapers, wn, zeta, **kwargs)


def test_residual_vibration_response_values():
    shapers = [zv(), zvd()]
    resp = band(shapers)
    assert resp.labels == ["ZV", "ZVD"]
    assert resp.values.shape == (2, 500)
    np.testing.assert_allclose(resp.omega[[0, -1]], [0.25 * WN, 2 * WN])
    # ZV cancels its design mode; ZVD = ZV * ZV has V = V_ZV**2.
    v_zv = zv().residual_vibration(resp.omega, ZETA)
    np.testing.assert_allclose(resp.values[0], v_zv)
    np.testing.assert_allclose(resp.values[1], v_zv ** 2, atol=1e-12)
    at = band(zv(), omega=[WN])
    np.testing.assert_allclose(at.values, [[0.0]], atol=1e-9)
    assert (at.wn, at.zeta) == (WN, ZETA)


def test_residual_vibration_plot_default():
    shapers = [zv(), zvd()]
    cplt = cs.residual_vibration_plot(band(shapers), vtol=0.05)
    check_lines(cplt, (1, 1))
    lines = cplt.lines[0, 0]
    assert len(lines) == 2
    ax = cplt.axes[0, 0]
    assert ax.get_xlabel() == "Undamped natural frequency [rad/s]"
    assert ax.get_ylabel() == "Residual vibration [%]"
    # the threshold is labelled in the legend
    assert legend_texts(cplt.legend[0, 0]) == ["ZV", "ZVD", "tolerance 5 %"]
    assert suptitle(cplt.figure) == \
        "Residual vibration of ZV, ZVD ($\\zeta$ = 0.05)"
    for line, shaper in zip(lines, shapers):
        x = line.get_xdata()
        assert x.size == 500
        np.testing.assert_allclose(x[[0, -1]], [0.25 * WN, 2 * WN])
        np.testing.assert_allclose(
            line.get_ydata(), 100 * shaper.residual_vibration(x, ZETA))
    vtol = [line for line in ax.get_lines() if line.get_gid() == "vtol"]
    assert len(vtol) == 1
    np.testing.assert_allclose(vtol[0].get_ydata(), 5.0)


def test_residual_vibration_plot_hz_normalized_ratio():
    shaper = zv()
    # Hz is display only (python-control's meaning): inputs in rad/s.
    omega_limits = (2 * np.pi * 0.5, 2 * np.pi * 1.0)
    data = band(shaper, omega_limits=omega_limits, omega_num=11)
    cplt = cs.residual_vibration_plot(data, Hz=True, percent=False,
                                      title=False)
    line, = cplt.lines[0, 0]
    rad = cs.residual_vibration_plot(data, percent=False,
                                     ax=plt.figure().add_subplot())
    ref, = rad.lines[0, 0]
    np.testing.assert_allclose(line.get_xdata(), np.linspace(0.5, 1.0, 11))
    np.testing.assert_allclose(line.get_xdata(),
                               ref.get_xdata() / (2 * np.pi))
    np.testing.assert_array_equal(line.get_ydata(), ref.get_ydata())
    np.testing.assert_allclose(
        line.get_ydata(),
        shaper.residual_vibration(2 * np.pi * np.linspace(0.5, 1.0, 11),
                                  ZETA))
    assert cplt.axes[0, 0].get_xlabel() == "Undamped natural frequency [Hz]"
    # omega= in rad/s too; the normalized axis ignores Hz
    plt.figure()
    pts = cs.residual_vibration_plot(band(shaper, omega=[WN, 2 * WN]),
                                     Hz=True)
    np.testing.assert_allclose(pts.lines[0, 0][0].get_xdata(),
                               np.array([WN, 2 * WN]) / (2 * np.pi))
    np.testing.assert_allclose(pts.lines[0, 0][0].get_ydata()[0], 0.0,
                               atol=1e-9)          # the design mode
    with pytest.raises(TypeError, match="Hz must be True or False"):
        cs.residual_vibration_plot(band(shaper, WN, 0.0), Hz="no")
    plt.figure()
    cplt = cs.residual_vibration_plot(data, Hz=True, percent=False,
                                      title=False)
    assert cplt.axes[0, 0].get_ylabel() == "Residual vibration ratio"
    assert suptitle(cplt.figure) is None
    assert cplt.legend[0, 0] is None

    plt.figure()
    omega = np.array([0.5, 1.0, 1.5]) * WN
    norm = cs.residual_vibration_plot(band(shaper, omega=omega),
                                      normalized=True)
    line, = norm.lines[0, 0]
    np.testing.assert_allclose(line.get_xdata(), [0.5, 1.0, 1.5])
    np.testing.assert_allclose(
        line.get_ydata(), 100 * shaper.residual_vibration(omega, ZETA))
    assert "omega/\\omega_n" in norm.axes[0, 0].get_xlabel()
    assert suptitle(norm.figure) == "Residual vibration of ZV ($\\zeta$ = 0.05)"


def test_residual_vibration_plot_overlay_same_figure_and_errors():
    first = cs.residual_vibration_plot(band(zv(), WN, 0.0))
    second = cs.residual_vibration_plot(band(zvd(), WN, 0.0), label="D")
    assert second.figure is first.figure
    assert len(second.axes[0, 0].get_lines()) == 2
    assert suptitle(second.figure) == "Residual vibration of ZV, D"
    with pytest.raises(ct.ControlArgument, match="either omega"):
        band(zv(), WN, omega=[1, 2], omega_num=5)
    with pytest.raises(ValueError, match="vtol must be in"):
        cs.residual_vibration_plot(band(zv(), WN), vtol=5)
    with pytest.raises(ValueError, match="omega_limits must satisfy"):
        band(zv(), WN, omega_limits=(2, 1))
    with pytest.raises(ValueError, match="zeta must be in"):
        band(zv(), WN, -0.1)
    with pytest.raises(TypeError, match="shapers must be a Shaper"):
        band([zv(), 3])
    with pytest.raises(TypeError, match="data must be a "
                       "ResidualVibrationResponse"):
        cs.residual_vibration_plot(zv())


# -- shaped_response_plot ----------------------------------------------------
def test_response_plot_overlays_shaped_responses():
    plant = ct.tf([WN ** 2], [1, 2 * ZETA * WN, WN ** 2], name="P")
    shapers = [zv(), zvd()]
    responses = [cs.shaped_response(plant, s) for s in shapers]
    cplt = cs.shaped_response_plot(responses)
    check_lines(cplt, (2, 1))
    assert [len(cplt.lines[i, 0]) for i in range(2)] == [2, 2]
    assert cplt.axes[1, 0].get_xlabel() == "Time [s]"
    # python-control's generic signal names (y[0], u[0]) are left out.
    assert cplt.axes[0, 0].get_ylabel() == "Output"
    assert cplt.axes[1, 0].get_ylabel() == "Shaped command"
    assert legend_texts(cplt.legend[0, 0]) == ["ZV", "ZVD"]
    assert suptitle(cplt.figure) == "Shaped response of P with ZV, ZVD"
    for k, resp in enumerate(responses):
        out, cmd = cplt.lines[0, 0][k], cplt.lines[1, 0][k]
        np.testing.assert_array_equal(out.get_ydata(), resp.outputs)
        np.testing.assert_array_equal(cmd.get_ydata(), resp.inputs)
        assert cmd.get_drawstyle() == "steps-post"
        assert out.get_color() == cmd.get_color()

    fig, axs = plt.subplots(2, 1)
    again = cs.shaped_response_plot(responses[0], "k--", ax=axs, label="only",
                                    title=False)
    assert again.figure is fig and suptitle(fig) is None
    assert again.lines[0, 0][0].get_label() == "only"
    # one Axes: the outputs only, overlaid, with a legend
    fig, single = plt.subplots()
    one = cs.shaped_response_plot(responses, ax=single)
    assert one.lines.shape == (1, 1) and len(one.lines[0, 0]) == 2
    assert single.get_xlabel() == "Time [s]"
    assert legend_texts(one.legend[0, 0]) == ["ZV", "ZVD"]
    with pytest.raises(ValueError, match="plot_inputs=True needs two axes"):
        cs.shaped_response_plot(responses[0], ax=single, plot_inputs=True)
    plt.figure()
    no_inputs = cs.shaped_response_plot(responses, plot_inputs=False)
    assert no_inputs.lines.shape == (1, 1)
    assert suptitle(no_inputs.figure) == "Shaped response of P with ZV, ZVD"
    _, three = plt.subplots(3, 1)
    with pytest.raises(ValueError, match="ax must hold 2 axes"):
        cs.shaped_response_plot(responses[0], ax=three)
    with pytest.raises(TypeError, match="responses must be a"):
        cs.shaped_response_plot(zv())


def test_response_plot_mimo_channel():
    A = [[0, 1, 0, 0], [-1, -0.2, 0, 0], [0, 0, 0, 1], [0, 0, -4, -0.4]]
    B = [[0, 0], [1, 0], [0, 0], [0, 4]]
    C = [[1, 0, 0, 0], [0, 0, 1, 0]]
    sys = ct.ss(A, B, C, np.zeros((2, 2)), name="two")
    resp = cs.shaped_response(sys, zv(1.0, 0.1), None, 1.0)
    cplt = cs.shaped_response_plot(resp, output=1, input="u[1]")
    np.testing.assert_array_equal(cplt.lines[0, 0][0].get_ydata(),
                                  resp.outputs[1])
    assert cplt.axes[0, 0].get_ylabel() == "Output 1"
    assert cplt.axes[1, 0].get_ylabel() == "Shaped command 1"
    named = ct.ss(A, B, C, np.zeros((2, 2)), name="two",
                  outputs=["cart", "load"], inputs=["force", "torque"])
    resp = cs.shaped_response(named, zv(1.0, 0.1), None, 1.0)
    cplt = cs.shaped_response_plot(resp, output="load", input=0)
    assert cplt.axes[0, 0].get_ylabel() == "Output load"
    assert cplt.axes[1, 0].get_ylabel() == "Shaped command force"
    with pytest.raises(ValueError, match="output must be < 2"):
        cs.shaped_response_plot(resp, output=2)


def test_time_response_data_plot_still_works():
    plant = ct.tf([WN ** 2], [1, 2 * ZETA * WN, WN ** 2], name="P")
    cplt = cs.shaped_response(plant, zv()).plot()
    assert isinstance(cplt, ct.ControlPlot)
    cs.shaped_response(plant, zvd()).plot()
    texts = [t for ax in cplt.figure.axes if ax.get_legend()
             for t in legend_texts(ax.get_legend())]
    assert texts == ["ZV", "ZVD"]
