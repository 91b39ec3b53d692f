"""Publication quality and argument checks of the plots:
legends that cover no data, curves told apart without colour, labelled
thresholds and units, ``ax=``/``label=`` validated, and the
"one or two parameters" check of the residual response plot."""

import control as ct
import matplotlib.pyplot as plt
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers import paper
from control_shapers.plot._axes import _data_points, _legend

ZV, ZVD = cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)


def band(shapers, wn=1.0, zeta=0.1, **kwargs):
    return cs.residual_vibration_response(shapers, wn, zeta, **kwargs)


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def covered(legend):
    """Number of drawn data points (lines sampled every 2 pixels) of the
    legend's axes that lie under the legend."""
    ax = legend.axes
    renderer = ax.figure.canvas.get_renderer()
    box = legend.get_window_extent(renderer)
    pts = _data_points(ax)
    return int(np.sum((pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1)
                      & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)))


def test_profile_legend_covers_no_segment():
    # Figs. 5 and 8: levels +-1 fill the axes, so no corner is free.
    plant = paper.floating_oscillator()
    assert plant.nparams == 1
    profiles = [cs.BangBang([1.0027, 2.1089, 3.2151], 4.2178,
                            name="Eq. 50 three switches, F = 0 at k = 1"),
                cs.BangBang([0.9430, 2.0571, 3.1713], 4.1143,
                            name="Eq. 51 three-switch minimax")]
    cplt = cs.profile_plot(cs.profile_response(profiles))
    legend = cplt.legend[0, 0]
    assert covered(legend) == 0
    # the check can fail: matplotlib's fixed 'lower left' hides u = -1
    cplt.axes[0, 0].legend(loc="lower left")
    assert covered(cplt.axes[0, 0].get_legend()) > 0


def test_classic_residual_plot_legend_covers_no_curve():
    shapers = [cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1), cs.ZVDD(1.0, 0.1),
               cs.EI(1.0, 0.1, vtol=0.05)]
    cplt = cs.residual_vibration_plot(
        cs.residual_vibration_response(shapers, 1.0, 0.1,
                                       omega_limits=(0.3, 1.8)), vtol=0.05)
    assert covered(cplt.legend[0, 0]) == 0
    # upper right, the old place, hides the ZV curve
    cplt.axes[0, 0].legend(loc="upper right")
    assert covered(cplt.axes[0, 0].get_legend()) > 0


def test_explicit_and_outside_legend_locations():
    cplt = cs.residual_vibration_plot(band([ZV, ZVD]), legend_loc="outside")
    legend = cplt.legend[0, 0]
    renderer = cplt.figure.canvas.get_renderer()
    assert legend.get_window_extent(renderer).x0 >= \
        cplt.axes[0, 0].bbox.x1                       # right of the axes
    fixed = cs.residual_vibration_plot(band([ZV, ZVD]),
                                       ax=plt.figure().add_subplot(),
                                       legend_loc="center")
    assert fixed.legend[0, 0]._loc == 10              # matplotlib 'center'


def test_lines_distinguishable_without_colour():
    shapers = [cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1), cs.ZVDD(1.0, 0.1),
               cs.MZV(1.0, 0.1), cs.EI(1.0, 0.1), cs.TwoHumpEI(1.0, 0.1)]
    cplt = cs.residual_vibration_plot(band(shapers))
    styles = [(line.get_linestyle(), line.get_marker())
              for line in cplt.lines[0, 0]]
    assert len(set(styles)) == len(shapers)
    # a format string or a style keyword turns the cycle off
    plt.figure()
    plain = cs.residual_vibration_plot(band([ZV, ZVD]), "k")
    assert {line.get_linestyle() for line in plain.lines[0, 0]} == {"-"}
    plt.figure()
    styled = cs.residual_vibration_plot(band([ZV, ZVD]), linestyle=":")
    assert {line.get_linestyle() for line in styled.lines[0, 0]} == {":"}
    # the other plots cycle too
    for cplt in (cs.profile_plot(cs.profile_response([ZV, ZVD]),
                                 ax=plt.figure().add_subplot()),
                 cs.residual_response_plot(
                     cs.residual_response([ZV, ZVD],
                                          paper.spring_mass_dashpot()),
                     ax=plt.figure().add_subplot())):
        assert len({line.get_linestyle() for line in cplt.lines[0, 0]}) == 2
    stems = cs.impulse_plot([ZV, ZVD], ax=plt.figure().add_subplot())
    marks = stems.lines[0, 0][1::2]
    assert len({line.get_marker() for line in marks}) == 2


def test_threshold_labelled():
    cplt = cs.residual_vibration_plot(band(ZV), vtol=0.05)
    texts = [t.get_text() for t in cplt.legend[0, 0].get_texts()]
    assert texts == ["ZV", "tolerance 5 %"]
    assert all(line.get_gid() != "vtol" for line in cplt.lines[0, 0])
    ratio = cs.residual_vibration_plot(band(ZV), vtol=0.05, percent=False,
                                       ax=plt.figure().add_subplot())
    vtol, = [line for line in ratio.axes[0, 0].get_lines()
             if line.get_gid() == "vtol"]
    assert vtol.get_label() == "tolerance 0.05"
    np.testing.assert_allclose(vtol.get_ydata(), 0.05)


def test_param_labels_name_units():
    plant = paper.spring_mass_dashpot()
    cplt = cs.residual_response_plot(cs.residual_response([ZV, ZVD], plant),
                                     param_labels=paper.PARAM_LABELS)
    assert cplt.axes[0, 0].get_xlabel() == "stiffness k [N/m]"
    data = cs.residual_response([ZV], plant)
    again = cs.residual_response_plot(data, param_labels=["k [N/m]"],
                                      ax=plt.figure().add_subplot())
    assert again.axes[0, 0].get_xlabel() == "k [N/m]"
    with pytest.raises(ValueError, match="unknown parameters.*'m'"):
        cs.residual_response_plot(data, param_labels={"m": "mass"})
    with pytest.raises(ValueError, match="param_labels must give 1"):
        cs.residual_response_plot(data, param_labels=["a", "b"])
    with pytest.raises(TypeError, match="param_labels"):
        cs.residual_response_plot(data, param_labels="k [N/m]")


def test_two_parameter_maps_take_param_labels():
    plant = cs.UncertainPlant(
        lambda k, c: cs.MechanicalSystem(1.0, c, k, k),
        {"k": (0.8, 1.2), "c": (0.1, 0.3)}, vectorized=True)
    data = cs.residual_response([ZV], plant, num=5)
    cplt = cs.residual_response_plot(
        data, param_labels={"k": "k [N/m]", "c": "c [N s/m]"})
    ax = cplt.axes[0, 0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("k [N/m]", "c [N s/m]")


def test_four_parameters_refused():
    calls = []

    def build(k, c, m, g):
        calls.append(1)
        return cs.MechanicalSystem(m, c, k, g)
    plant = cs.UncertainPlant(build, {"k": (0.8, 1.2), "c": (0.1, 0.3),
                                      "m": (0.9, 1.1), "g": (0.9, 1.1)})
    # the default grid of four parameters is refused before anything is
    # built, and the plot refuses data it cannot draw
    with pytest.raises(ValueError, match="61 x 61 x 61 x 61"):
        cs.residual_response([ZV], plant)
    assert calls == []                         # nothing was built
    data = cs.residual_response(ZV, plant, num=2)
    with pytest.raises(ValueError, match="one or two parameters.*has 4"):
        cs.residual_response_plot(data)


def test_residual_response_default_grid_guard():
    plant = cs.UncertainPlant(
        lambda k, c, m, g: cs.MechanicalSystem(m, c, k, g),
        {"k": (0.8, 1.2), "c": (0.1, 0.3), "m": (0.9, 1.1),
         "g": (0.9, 1.1)}, vectorized=True)
    with pytest.raises(ValueError, match=r"61 x 61 x 61 x 61 = 1\.38e\+07 "
                       r"points.*num=.*params="):
        cs.residual_response(ZV, plant)
    with pytest.raises(ValueError, match="num must be one count or 4"):
        cs.residual_response(ZV, plant, num=[3, 3])
    with pytest.raises(TypeError, match="num must be an integer"):
        cs.residual_response(ZV, plant, num=2.5)
    assert cs.residual_response(ZV, plant, num=3).values.shape == (1, 81)


@pytest.mark.parametrize("draw", [
    lambda **kw: cs.impulse_plot(ZV, **kw),
    lambda **kw: cs.residual_vibration_plot(band(ZV, zeta=0.0), **kw),
    lambda **kw: cs.profile_plot(cs.profile_response(ZV), **kw),
    lambda **kw: cs.residual_response_plot(
        cs.residual_response(ZV, paper.spring_mass_dashpot()), **kw),
])
def test_ax_and_label_validated(draw):
    with pytest.raises(TypeError, match="ax must be a matplotlib.axes.Axes"):
        draw(ax="x")
    with pytest.raises(TypeError, match="ax must be"):
        draw(ax=[plt.figure().add_subplot(), 3])
    with pytest.raises(TypeError, match="label must be a str or a list"):
        draw(label=5)
    with pytest.raises(TypeError, match="label must be a str or a list"):
        draw(label=[5])


def test_shaped_response_plot_one_axes_overlay_title_fits():
    plant = ct.tf([1], [1, 0.2, 1], name="the spring-mass-dashpot plant")
    shapers = [cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1), cs.ZVDD(1.0, 0.1),
               cs.EI(1.0, 0.1), cs.TwoHumpEI(1.0, 0.1),
               cs.ThreeHumpEI(1.0, 0.1)]
    t = np.arange(0, 60, 0.05)
    with pytest.warns(cs.RoundingWarning):
        responses = [cs.shaped_response(plant, s, t) for s in shapers]
    plt.figure(figsize=(5, 4))
    cplt = cs.shaped_response_plot(responses, plot_inputs=False)
    fig = cplt.figure
    title = fig.get_suptitle()
    assert "\n" in title                       # wrapped
    renderer = fig.canvas.get_renderer()
    assert fig._suptitle.get_window_extent(renderer).width \
        <= fig.bbox.width
    assert title.replace("\n", " ") == (
        "Shaped response of the spring-mass-dashpot plant with "
        + ", ".join(s.name for s in shapers))
    assert [t.get_text() for t in cplt.legend[0, 0].get_texts()] == \
        [s.name for s in shapers]
    assert covered(cplt.legend[0, 0]) == 0
    # a further overlay merges into the (unwrapped) title
    with pytest.warns(cs.RoundingWarning):
        mzv = cs.shaped_response(plant, cs.MZV(1.0, 0.1), t)
    more = cs.shaped_response_plot(mzv, plot_inputs=False)
    assert more.figure is fig
    assert fig.get_suptitle().replace("\n", " ").endswith("ThreeHumpEI, MZV")


def test_per_input_responses_are_labelled_by_their_shapers():
    sys = ct.append(ct.ss(ct.tf([1], [1, 0.2, 1])),
                    ct.ss(ct.tf([4], [1, 0.4, 4])))
    resp = cs.shaped_response(sys, [cs.ZV(1.0, 0.1), cs.ZVD(2.0, 0.1)])
    cplt = cs.shaped_response_plot([resp], label=None, legend_loc="best",
                                   input=1, output=1)
    assert [t.get_text() for t in cplt.legend[0, 0].get_texts()] == \
        ["ZV / ZVD"]
    np.testing.assert_array_equal(cplt.lines[1, 0][0].get_ydata(),
                                  resp.inputs[1])


def test_bangbang_sample_refuses_nan():
    profile = cs.BangBang([1.0], 2.0)
    with pytest.raises(ValueError, match="timepts must not be NaN"):
        profile.sample([0.5, np.nan])
    with pytest.raises(TypeError, match="timepts must be an array of real"):
        profile.sample(["a"])
    np.testing.assert_array_equal(profile.sample([-np.inf, 0.5, 1.5, np.inf]),
                                  [0.0, 1.0, -1.0, 0.0])


def test_profile_response_timepts_validated():
    with pytest.raises(ValueError, match="timepts must hold at least two"):
        cs.profile_response(ZV, timepts=[np.nan, 1.0])
    with pytest.raises(ValueError, match="timepts must hold"):
        cs.profile_response(ZV, timepts=[2.0, 1.0])
    with pytest.raises(TypeError, match="timepts must be an array"):
        cs.profile_response(ZV, timepts="soon")
    cplt = cs.profile_plot(cs.profile_response(ZV, timepts=[0.0, 10.0]))
    line, = cplt.lines[0, 0]
    # the staircase of the shaped unit step, vectorised
    t = np.asarray(line.get_xdata())
    expected = [np.asarray(ZV.amplitudes)[np.asarray(ZV.times) <= tt].sum()
                for tt in t]
    np.testing.assert_allclose(line.get_ydata(), expected)
    assert t[[0, -1]].tolist() == [0.0, 10.0]


@settings(deadline=None, max_examples=20)
@given(st.lists(st.floats(0.05, 0.95), min_size=2, max_size=6),
       st.integers(1, 4))
def test_legend_never_covers_data(fractions, ncurves):
    """For random staircases and curves, the default legend covers no
    drawn point (inside a free corner, or outside the axes)."""
    fig = plt.figure(figsize=(6, 4))
    ax = fig.add_subplot()
    t = np.linspace(0, 10, 200)
    for j in range(ncurves):
        level = np.interp(t, np.linspace(0, 10, len(fractions)),
                          np.roll(fractions, j))
        ax.plot(t, level, drawstyle="steps-post", label=f"curve number {j}")
    legend = _legend(ax, None)
    if ncurves < 2:
        assert legend is None
    else:
        assert covered(legend) == 0
    plt.close(fig)


@settings(deadline=None, max_examples=20)
@given(st.floats(0.1, 100.0), st.floats(0.0, 0.5))
def test_hz_axis_is_rad_per_s_over_two_pi(wn, zeta):
    shaper = cs.ZV(wn, zeta)
    data = band(shaper, wn, zeta, omega_num=7)
    rad = cs.residual_vibration_plot(data, ax=plt.figure().add_subplot())
    hz = cs.residual_vibration_plot(data, Hz=True,
                                    ax=plt.figure().add_subplot())
    x_rad, x_hz = rad.lines[0, 0][0].get_xdata(), hz.lines[0, 0][0].get_xdata()
    np.testing.assert_allclose(x_hz * 2 * np.pi, x_rad, rtol=1e-14)
    np.testing.assert_array_equal(hz.lines[0, 0][0].get_ydata(),
                                  rad.lines[0, 0][0].get_ydata())
    plt.close("all")
