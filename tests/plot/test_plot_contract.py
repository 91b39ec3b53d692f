"""One contract for every ``*_plot`` function (as python-control's
ctrlplot_test.py): a ``ct.ControlPlot`` result, and the keywords ``ax=``,
``title=`` / ``title=False``, ``label=`` and ``legend_loc=`` honoured, and
labelled axes with units where the quantity has one."""

import inspect

import control as ct
import figure_checks
import matplotlib.pyplot as plt
import numpy as np
import pytest
from figure_checks import figure_problems
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from matplotlib.legend import Legend
from matplotlib.lines import Line2D

import control_shapers as cs
from control_shapers import paper
from control_shapers.plot import compare as compare_plot
from control_shapers.plot import responses, shapers, studies
from control_shapers.plot._axes import _check_legend_loc, _suptitle_text

ZV, ZVD = cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)


def _shaped_responses():
    sys = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0).to_ss(name="mode")
    return [cs.shaped_response(sys, ZV), cs.shaped_response(sys, ZVD)]


def _comparison():
    return cs.compare_shapers([((0.8, 1.2), 0.1)], ["ZV", "ZVD"])


def _monte_carlo():
    return cs.monte_carlo(paper.spring_mass_dashpot(), [ZV, ZVD], num=64,
                          seed=0)


# name -> (draw(**keywords) with two traces, axes shape, {axis: unit}):
# the unit each axis label must show (the residual energy, the parameter
# and the probability axes have no unit the package could know).
CASES = {
    "impulse_plot": (lambda **kw: cs.impulse_plot([ZV, ZVD], **kw),
                     (1, 1), {"x": "[s]"}),
    "residual_vibration_plot": (
        lambda **kw: cs.residual_vibration_plot(
            cs.residual_vibration_response([ZV, ZVD], 1.0, 0.1), **kw),
        (1, 1), {"x": "[rad/s]", "y": "[%]"}),
    "shaped_response_plot": (
        lambda **kw: cs.shaped_response_plot(_shaped_responses(), **kw),
        (2, 1), {"x": "[s]"}),
    "residual_response_plot": (
        lambda **kw: cs.residual_response_plot(cs.residual_response(
            [ZV, ZVD], paper.spring_mass_dashpot()), **kw), (1, 1), {}),
    "profile_plot": (
        lambda **kw: cs.profile_plot(cs.profile_response(
            [cs.BangBang([1.0], 2.0), cs.BangBang([1.2], 2.4)]), **kw),
        (1, 1), {"x": "[s]"}),
    "monte_carlo_plot": (
        lambda **kw: cs.monte_carlo_plot(_monte_carlo(), **kw), (1, 1), {}),
    "compare_shapers_plot": (
        lambda **kw: cs.compare_shapers_plot(_comparison(), **kw), (1, 1),
        {"x": "[rad/s]", "y": "[%]"}),
}


def test_every_plot_function_is_covered():
    plots = {name for module in (shapers, responses, studies, compare_plot)
             for name in module.__all__ if name.endswith("_plot")}
    assert plots == set(CASES)
    for name in plots:
        params = inspect.signature(getattr(cs, name)).parameters
        assert {"ax", "label", "title", "legend_loc"} <= set(params), name


@pytest.fixture(params=sorted(CASES))
def case(request):
    plt.close("all")
    yield CASES[request.param]
    plt.close("all")


def test_returns_control_plot_with_labelled_axes(case):
    draw, shape, units = case
    cplt = draw()
    assert isinstance(cplt, ct.ControlPlot)
    assert cplt.axes.shape == shape and cplt.lines.shape == shape
    assert cplt.figure is cplt.axes.flat[0].figure
    assert all(len(cplt.lines[i, j]) > 0 for i in range(shape[0])
               for j in range(shape[1]))
    for ax in cplt.axes.flat:
        assert ax.get_ylabel()
    bottom = cplt.axes[-1, 0]
    assert bottom.get_xlabel()
    if "x" in units:
        assert units["x"] in bottom.get_xlabel()
    if "y" in units:
        assert units["y"] in cplt.axes[0, 0].get_ylabel()


def test_honours_ax(case):
    draw, shape, _ = case
    fig, axs = plt.subplots(*shape, squeeze=False)
    cplt = draw(ax=axs)
    assert cplt.figure is fig
    assert all(a is b for a, b in zip(cplt.axes.flat, axs.flat))
    assert cplt.lines.flat[0][0].axes is axs.flat[0]
    # With ax= no default title is set.
    assert _suptitle_text(fig) == ""


def test_title_and_title_false(case):
    draw, _, _ = case
    default = draw()
    assert _suptitle_text(default.figure)      # a default suptitle
    plt.close("all")
    cplt = draw(title="A given title")
    assert _suptitle_text(cplt.figure) == "A given title"
    plt.close("all")
    cplt = draw(title=False)
    assert _suptitle_text(cplt.figure) == ""


def test_label_and_legend_loc(case):
    draw, _, _ = case
    cplt = draw(label=["first", "second"], legend_loc="lower left")
    legend = cplt.axes.flat[0].get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == ["first", "second"]
    assert legend._loc == 3                    # matplotlib's 'lower left'
    plt.close("all")
    cplt = draw(legend_loc=False)
    assert all(ax.get_legend() is None for ax in cplt.axes.flat)


def test_lines_array_holds_line2d(case):
    draw, _, _ = case
    cplt = draw()
    for lines, ax in zip(cplt.lines.flat, cplt.axes.flat):
        assert lines and all(isinstance(line, Line2D) for line in lines)
        assert all(line.axes is ax for line in lines)


def _two_parameter_map(**kw):
    def build(k, c):
        return cs.MechanicalSystem(1.0, c, k, 1.0)
    plant = cs.UncertainPlant(build, {"k": (0.7, 1.3), "c": (0.1, 0.3)},
                              nominal={"k": 1.0, "c": 0.2})
    data = cs.residual_response([ZV, ZVD], plant, num=9)
    return cs.residual_response_plot(
        data, param_labels={"k": "k [N/m]", "c": "c [N s/m]"}, **kw)


@pytest.mark.parametrize("name", sorted(CASES) + ["two-parameter map"])
def test_reads_at_a_glance(name):
    """Title, labelled axes with units, no legend over data (after the
    figure is drawn), lines distinguishable in grey, for the default call
    of every plot."""
    plt.close("all")
    draw = _two_parameter_map if name == "two-parameter map" \
        else CASES[name][0]
    cplt = draw()
    assert figure_problems(cplt.figure) == []


def test_two_parameter_maps_share_one_colour_scale():
    cplt = _two_parameter_map()
    first, second = cplt.contours
    assert list(first.levels) == list(second.levels)
    assert first.get_clim() == second.get_clim()
    top = max(float(np.max(c.get_array())) for c in cplt.contours)
    assert first.levels[-1] >= top
    # The worst-point markers are drawn even on the box's edge.
    for lines in cplt.lines.flat:
        assert all(not line.get_clip_on() for line in lines)


def test_figure_checks_see_the_faults():
    """The checker is not vacuous: a legend over a line, a label with no
    unit and a missing title are reported."""
    fig, ax = plt.subplots()
    t = np.linspace(0.0, 1.0, 50)
    ax.plot(t, np.ones_like(t), label="a")
    ax.plot(t, np.zeros_like(t), "--", label="b")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(loc="upper left")
    ax.set_xlabel("Time")
    ax.set_ylabel("Energy [J]")
    problems = figure_problems(fig)
    assert any("covers" in p for p in problems)
    assert any("'Time' has no unit" in p for p in problems)
    assert any("no title" in p for p in problems)
    ax.get_legend().remove()
    ax.set_xlabel("Time [s]")
    fig.suptitle("Two lines")
    assert figure_problems(fig) == []


def test_coincident_impulses_are_told_apart_at_their_true_times():
    """ZV and ZVD both have an impulse at t = 0: each shaper's stems and
    markers are drawn at its exact times, with a marker shape of its own
    drawn above every stem, so that no impulse is hidden or moved."""
    cplt = cs.impulse_plot([ZV, ZVD])
    cplt.figure.canvas.draw()
    ax = cplt.axes[0, 0]
    stems = [line for line in cplt.lines[0, 0] if line.get_label() ==
             "_nolegend_"]
    marks = [line for line in cplt.lines[0, 0] if line.get_label() !=
             "_nolegend_"]
    assert len(stems) == 2 and len(marks) == 2
    x0 = [line.get_transform().transform((0.0, 0.0))[0] for line in stems]
    assert x0[0] == x0[1] == ax.transData.transform((0.0, 0.0))[0]
    assert marks[0].get_marker() != marks[1].get_marker()
    assert min(m.get_zorder() for m in marks) > max(
        s.get_zorder() for s in stems)
    for stem, mark, shaper in zip(stems, marks, (ZV, ZVD)):
        xs = np.asarray(stem.get_xdata(), dtype=float)
        np.testing.assert_array_equal(xs[::3], shaper.times)
        np.testing.assert_array_equal(mark.get_xdata(), shaper.times)
        np.testing.assert_array_equal(mark.get_ydata(), shaper.amplitudes)
        assert mark.get_transform() == ax.transData


def test_command_panels_include_zero():
    """A command starts from rest: its axis shows 0, however far above 0
    its first level is (ZVD's first impulse is 0.33 of the step)."""
    plant = ct.tf([1.0], [1.0, 0.2, 1.0])
    zvd = cs.ZVD(1.0, 0.1)
    cplt = cs.shaped_response_plot(cs.shaped_response(plant, zvd))
    lo, hi = cplt.axes[1, 0].get_ylim()
    assert lo <= 0.0 < 1.0 <= hi
    profile = cs.profile_plot(cs.profile_response([zvd]))
    lo, hi = profile.axes[0, 0].get_ylim()
    assert lo <= 0.0 < 1.0 <= hi
    impulses = cs.impulse_plot(zvd)
    lo, hi = impulses.axes[0, 0].get_ylim()
    assert lo <= 0.0 and hi >= zvd.amplitudes.max()
    # Both signs: 0 lies inside already, the limits stay the data's.
    bang = cs.Shaper([1.0, -2.0, 2.0], [0.0, 1.0, 2.0], name="bang")
    profile = cs.profile_plot(cs.profile_response([bang]))
    lo, hi = profile.axes[0, 0].get_ylim()
    assert lo < -0.9 and hi > 0.9


@settings(deadline=None, max_examples=25)
@given(st.lists(st.floats(-1e6, 1e6, allow_subnormal=True), min_size=1,
                max_size=6),
       st.floats(1e-3, 1e3))
def test_command_axis_holds_zero_and_every_level(amplitudes, spacing):
    """Any staircase, all above 0, all below, huge or tiny: the command
    axis shows 0 and every level of the profile."""
    assume(abs(sum(amplitudes)) > 1e-9 * max(1.0, max(map(abs, amplitudes))))
    shaper = cs.Shaper(amplitudes, spacing * np.arange(len(amplitudes)))
    data = cs.profile_response([shaper])
    cplt = cs.profile_plot(data, ax=plt.figure().add_subplot())
    lo, hi = cplt.axes[0, 0].get_ylim()
    levels = np.asarray(data.levels[0], dtype=float)
    assert lo <= 0.0 <= hi
    assert lo <= levels.min() and levels.max() <= hi
    plt.close("all")


def _two_curves(second_style, legend=True):
    fig, ax = plt.subplots()
    t = np.linspace(0.0, 1.0, 50)
    ax.plot(t, t, color="tab:blue", label="first")
    ax.plot(t, t**2, label="second", **second_style)
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Energy [J]")
    ax.set_title("Two curves")
    if legend:
        ax.legend(loc="upper left")
    return fig


def test_luminance_is_rec709_of_linear_srgb():
    # Closed forms: the primaries' weights, and sRGB 0.5 = 0.2140 linear.
    assert figure_checks.luminance("white") == pytest.approx(1.0)
    assert figure_checks.luminance("black") == 0.0
    assert figure_checks.luminance((1, 0, 0)) == pytest.approx(0.2126)
    assert figure_checks.luminance((0, 1, 0)) == pytest.approx(0.7152)
    assert figure_checks.luminance((0, 0, 1)) == pytest.approx(0.0722)
    assert figure_checks.luminance("0.5") == pytest.approx(0.21404, abs=1e-5)


def test_figure_checks_see_lines_alike_in_grey():
    """Two solid curves told apart by colour only (tab:blue and tab:green,
    luminance 0.17 and 0.26) fail, in the lines and in the legend; a
    dashed style, a marker or a grey level 0.25 away passes."""
    plt.close("all")
    fig = _two_curves({"color": "tab:green"})
    problems = figure_problems(fig)
    assert len(problems) == 1 and "look alike in grey" in problems[0]
    assert "'first' and 'second'" in problems[0]
    fig = _two_curves({"color": "tab:green"}, legend=False)
    assert len(figure_problems(fig)) == 1       # labelled, no legend
    for style in ({"color": "tab:green", "linestyle": "--"},
                  {"color": "tab:green", "marker": "o"},
                  {"color": "0.8"},             # luminance 0.60
                  {"color": "tab:green", "linestyle": (0, (6, 3))}):
        assert figure_problems(_two_curves(style)) == [], style
    plt.close("all")


def test_figure_checks_grey_legend_entries_and_patches():
    """Two unfilled histogram patches (lines) alike in grey fail, dashed
    ones pass; an unlabelled filled patch or an image is exempt."""
    plt.close("all")
    rng = np.random.default_rng(0)
    for styles, count in ((("-", "-"), 1), (("-", "--"), 0)):
        fig, ax = plt.subplots()
        for name, color, ls in zip("ab", ("tab:blue", "tab:green"), styles):
            ax.hist(rng.normal(size=200), histtype="step", color=color,
                    label=name, linestyle=ls)
        ax.axvspan(-0.5, 0.5, color="tab:blue", alpha=0.2)
        ax.imshow(np.eye(3), extent=(-3, -2, 0, 0.1), aspect="auto")
        ax.set_xlabel("Energy [J]")
        ax.set_ylabel("Probability density")
        ax.set_title("Histograms")
        ax.legend(loc="upper right")
        grey = [p for p in figure_problems(fig) if "in grey" in p]
        assert len(grey) == count, grey
        plt.close(fig)


def test_figure_checks_read_legend_entries_as_drawn():
    """A legend whose entries lost the curves' styles fails: the reader
    matches curves through the legend."""
    plt.close("all")
    fig = _two_curves({"color": "tab:green", "linestyle": "--"})
    for handle in fig.axes[0].get_legend().legend_handles:
        handle.set_linestyle("-")
    problems = figure_checks.grey_problems(fig)
    assert len(problems) == 1 and "'first' and 'second'" in problems[0]
    plt.close(fig)


def test_package_line_styles_read_in_grey():
    """Eight curves in one colour, drawn with cs.line_style: no two alike
    in grey (style or marker differ)."""
    plt.close("all")
    fig, ax = plt.subplots()
    t = np.linspace(0.0, 1.0, 40)
    for k in range(8):
        ax.plot(t, t + k, color="k", label=f"c{k}", **cs.line_style(k))
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Energy [J]")
    ax.set_title("Eight curves")
    assert figure_checks.grey_problems(fig) == []
    plt.close(fig)


@given(st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                 st.booleans(), st.text(max_size=3), st.none(),
                 st.sampled_from([np.int64(3), np.uint8(7), 2.0, 1j])))
@settings(max_examples=80, deadline=None)
def test_line_style_refuses_hostile_index(index):
    integer = isinstance(index, (int, np.integer)) and not isinstance(
        index, bool)
    if integer and index >= 0:
        style = cs.line_style(index)
        assert style["linestyle"] in ("-", "--", "-.", ":")
        assert ("marker" in style) == (index >= 4)
        assert style == cs.line_style(int(index) + 24) or index < 4
    elif integer:
        with pytest.raises(ValueError, match="index"):
            cs.line_style(index)
    else:
        with pytest.raises(TypeError, match="index"):
            cs.line_style(index)


@settings(deadline=None, max_examples=8)
@given(st.integers(2, 12), st.floats(0.0, 0.3))
def test_any_number_of_curves_reads_in_grey(ncurves, zeta):
    """Every curve of a plot of 2 to 12 shapers (histogram outlines and
    impulse markers included) differs in grey from the others, in the
    axes and the legend."""
    shapers = [cs.ZV(w, zeta).with_name(f"ZV {k}") for k, w in
               enumerate(np.linspace(0.8, 1.2, ncurves))]
    plant = paper.spring_mass_dashpot()
    mode = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0).to_ss(name="mode")
    draws = [
        lambda: cs.residual_vibration_plot(
            cs.residual_vibration_response(shapers, 1.0, zeta)),
        lambda: cs.residual_response_plot(cs.residual_response(
            shapers, plant, num=5)),
        lambda: cs.profile_plot(cs.profile_response(shapers)),
        lambda: cs.shaped_response_plot([cs.shaped_response(mode, s)
                                         for s in shapers]),
        lambda: cs.impulse_plot(shapers),
        lambda: cs.monte_carlo_plot(cs.monte_carlo(
            plant, shapers, num=16, seed=0), kind="hist", bins=8),
    ]
    for draw in draws:
        plt.close("all")
        cplt = draw()
        assert figure_checks.grey_problems(cplt.figure) == []
    plt.close("all")


def test_figure_checks_see_a_hidden_title():
    """python-control hides a figure's texts, its title included, when it
    draws into the figure again: a hidden title is no title."""
    plt.close("all")
    fig, ax = plt.subplots()
    ax.plot([0.0, 1.0], [0.0, 1.0])
    ax.set_xlabel("Time [s]")
    ax.set_ylabel("Position [m]")
    fig.suptitle("A title").set_visible(False)
    assert any("no title" in p for p in figure_problems(fig))
    fig._suptitle.set_visible(True)
    assert figure_problems(fig) == []
    plt.close("all")


def test_figure_checks_see_hidden_axes_titles():
    """A title on every axes is a title only if each one is visible
    (``ax.get_title()`` still reads a hidden one)."""
    plt.close("all")
    fig, axs = plt.subplots(1, 2)
    for ax in axs:
        ax.plot([0.0, 1.0], [0.0, 1.0])
        ax.set_xlabel("Time [s]")
        ax.set_ylabel("Position [m]")
        ax.set_title("A panel")
    assert figure_problems(fig) == []
    axs[1].title.set_visible(False)
    assert axs[1].get_title() == "A panel"
    assert any("no title" in p for p in figure_problems(fig))
    axs[1].title.set_visible(True)
    axs[1].set_title("")
    axs[1].set_title("Left", loc="left")
    assert figure_problems(fig) == []
    plt.close("all")


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("bad, error", [
    ("nowhere", ValueError), (11, ValueError), (-1, ValueError),
    (True, TypeError), (1.5, TypeError), ((0.1, np.nan), ValueError),
    ([0.1, 0.2], TypeError), (object(), TypeError)])
def test_bad_legend_loc_names_legend_loc(name, bad, error):
    """Every plot that takes legend_loc refuses a bad one with an error
    naming legend_loc (not matplotlib's loc)."""
    plt.close("all")
    with pytest.raises(error, match="legend_loc"):
        CASES[name][0](legend_loc=bad)
    plt.close("all")


@settings(deadline=None, max_examples=30)
@given(st.one_of(st.text(max_size=12), st.integers(-5, 15),
                 st.floats(allow_nan=True), st.none(), st.booleans(),
                 st.tuples(st.floats(allow_nan=True),
                           st.floats(allow_nan=True))))
def test_legend_loc_check_takes_exactly_matplotlib_locations(loc):
    """The one check accepts what the plots and matplotlib take and
    refuses the rest with an error naming legend_loc."""
    valid = loc is None or loc is False or loc in ("auto", "outside") or (
        isinstance(loc, str) and loc in Legend.codes) or (
        type(loc) is int and 0 <= loc <= 10) or (
        isinstance(loc, tuple) and all(np.isfinite(v) for v in loc))
    if valid:
        assert _check_legend_loc(loc) == loc
    else:
        with pytest.raises((TypeError, ValueError), match="legend_loc"):
            _check_legend_loc(loc)


def test_compare_chart_measured_legend_stays_off_band_names():
    """An explicit legend_loc places the candidates' legend only: the
    measured curve's legend covers no band name, and names the plant of
    ct.frd(sys, omega) without python-control's '$sampled'."""
    plt.close("all")
    result = cs.compare_shapers([((0.8, 1.2), 0.02), ((2.6, 3.4), 0.02)],
                                ["ZV", "ZVD", "EI"])
    plant = ct.tf([1.0], [1.0, 0.04, 1.0], name="plant")
    omega = np.logspace(-0.5, 0.8, 200)
    data = ct.frd(plant, omega)
    cplt = cs.compare_shapers_plot(result, data=data,
                                   legend_loc="upper right")
    fig = cplt.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    top = cplt.axes[0, 0]
    legend = cplt.legend[0, 0]
    # python-control 0.10.2 names the sampled FRD "plant$sampled" (shown
    # as "plant"); 0.10.1 leaves it unnamed ("measured").
    expected = "plant" if data.name.startswith("plant") else "measured"
    assert [t.get_text() for t in legend.get_texts()] == [expected]
    box = legend.get_window_extent(renderer)
    for text in top.texts:
        assert not box.overlaps(text.get_window_extent(renderer)), \
            text.get_text()
    assert cplt.legend[-1, 0]._loc == _legend_code("upper right")
    cplt = cs.compare_shapers_plot(result, data=data, legend_loc=False)
    assert cplt.legend[0, 0] is None and cplt.legend[-1, 0] is None
    plt.close("all")


def _legend_code(name):
    return Legend.codes[name]


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_compare_chart_refuses_non_finite_psd(bad):
    result = _comparison()
    omega = np.linspace(0.5, 2.0, 20)
    psd = np.ones_like(omega)
    psd[3] = bad
    with pytest.raises(ValueError, match="data"):
        cs.compare_shapers_plot(result, data=(omega, psd))


def test_histogram_outlines_are_densities_in_the_one_style():
    """Each outline of kind='hist' is a Line2D of the one style rule
    (markers from the 5th), from 0 at the first edge to 0 at the last,
    enclosing unit area (a density), in grey apart from the others."""
    plt.close("all")
    shapers = [cs.ZV(w, 0.1).with_name(f"ZV {k}") for k, w in
               enumerate(np.linspace(0.8, 1.2, 6))]
    mc = cs.monte_carlo(paper.spring_mass_dashpot(), shapers, num=32,
                        seed=2)
    cplt = cs.monte_carlo_plot(mc, kind="hist", bins=7)
    outlines = cplt.lines[0, 0]
    assert len(outlines) == 6
    for k, (line, costs) in enumerate(zip(outlines, mc.costs)):
        assert isinstance(line, Line2D)
        assert line.get_drawstyle() == "steps-post"
        style = cs.line_style(k)
        assert line.get_linestyle() == Line2D([], [], **style)\
            .get_linestyle()
        assert line.get_marker() == style.get("marker", "None")
        x = np.asarray(line.get_xdata(), dtype=float)
        y = np.asarray(line.get_ydata(), dtype=float)
        assert y[0] == y[-1] == 0.0 and x[0] == x[1]
        # Unit area, summed bin by bin (steps-post holds y[i] on x[i:i+2]).
        np.testing.assert_allclose(np.sum(y[:-1] * np.diff(x)), 1.0,
                                   rtol=1e-12)
        assert x[1] <= np.min(costs) and x[-1] >= np.max(costs)
    assert figure_checks.grey_problems(cplt.figure) == []
    plt.close("all")


def _marker_lines_by_shaper(ax):
    """The marker lines of each shaper of an impulse plot, in draw order
    (each shaper's stems come first)."""
    groups = []
    for line in ax.get_lines():
        if line.get_gid() == "impulse_baseline":
            continue
        if line.get_linestyle() not in ("None", "none", "", " "):
            groups.append([])                  # a shaper's stems
        else:
            groups[-1].append(line)
    return groups


def _size_at(lines, point):
    """The largest marker size of `lines` drawn at `point` (0 if none)."""
    return max((line.get_markersize() for line in lines if np.any(
        np.all(np.isclose(np.column_stack([line.get_xdata(),
                                           line.get_ydata()]), point),
               axis=1))), default=0.0)


@pytest.mark.parametrize("count", [7, 12])
def test_many_impulse_sequences_read_apart(count):
    """7 or 12 ZV shapers (all with an impulse of the same amplitude at
    t = 0): each has its own marker shape and fill (read apart in grey),
    its markers at its exact times, and the coincident markers at t = 0
    are concentric, each larger than every one drawn above it, so that
    each stays visible; the others keep the default size."""
    plt.close("all")
    zvs = [cs.ZV(w, 0.05).with_name(f"ZV {k}") for k, w in
           enumerate(np.linspace(0.8, 1.2, count))]
    cplt = cs.impulse_plot(zvs)
    assert figure_problems(cplt.figure) == []
    marks = [line for line in cplt.lines[0, 0]
             if line.get_label() != "_nolegend_"]
    keys = {(m.get_marker(), m.get_fillstyle()) for m in marks}
    assert len(keys) == count
    base = plt.rcParams["lines.markersize"]
    for mark, shaper in zip(marks, zvs):
        np.testing.assert_array_equal(mark.get_xdata(), shaper.times)
        np.testing.assert_array_equal(mark.get_ydata(), shaper.amplitudes)
        assert mark.get_markersize() == base
    groups = _marker_lines_by_shaper(cplt.axes[0, 0])
    assert len(groups) == count
    first = (0.0, zvs[0].amplitudes[0])
    assert all(np.isclose(s.amplitudes[0], first[1]) for s in zvs)
    sizes = [_size_at(group, first) for group in groups]
    # Drawn in order at one zorder: each later marker smaller.
    assert len({line.get_zorder() for g in groups for line in g}) == 1
    assert all(a > b for a, b in zip(sizes, sizes[1:]))
    assert sizes[-1] == base
    # The second impulses, at distinct times, keep the default size.
    for group, shaper in zip(groups, zvs):
        assert _size_at(group, (shaper.times[1], shaper.amplitudes[1])) \
            == base
    plt.close("all")


def test_impulse_markers_grow_only_where_impulses_coincide():
    """Shapers with no impulse in common keep the default marker size;
    ZV and ZVD (t = 0 but different amplitudes) too."""
    plt.close("all")
    size = plt.rcParams["lines.markersize"]
    for pair in ([cs.Shaper([0.5, 0.5], [0.0, 1.0]),
                  cs.Shaper([0.5, 0.5], [0.5, 2.0])], [ZV, ZVD]):
        cplt = cs.impulse_plot(pair)
        groups = _marker_lines_by_shaper(cplt.axes[0, 0])
        assert [[m.get_markersize() for m in g] for g in groups] == \
            [[size], [size]]
        plt.close("all")
    cplt = cs.impulse_plot([ZV, ZV.with_name("again")], markersize=4.0)
    first, second = _marker_lines_by_shaper(cplt.axes[0, 0])
    for t, a in zip(ZV.times, ZV.amplitudes):
        assert _size_at(second, (t, a)) == 4.0 < _size_at(first, (t, a))
    plt.close("all")


def test_figure_checks_tell_open_from_filled_markers():
    """Markers of one shape read apart in grey by their fill only."""
    plt.close("all")
    fig, ax = plt.subplots()
    ax.plot([0.0, 1.0], [0.0, 1.0], "o", color="C0", label="filled")
    ax.plot([0.0, 1.0], [0.5, 0.2], "o", color="C6", fillstyle="none",
            label="open")
    assert figure_checks.grey_problems(fig) == []
    ax.lines[1].set_fillstyle("full")
    assert len(figure_checks.grey_problems(fig)) == 1
    plt.close("all")


@pytest.mark.parametrize("with_data", [False, True])
def test_compare_chart_names_bands_where_no_curve_passes(with_data):
    """Band names sit above the top axes, centred on each estimate (so
    no curve of 12 candidates passes under them), clear of each other
    (two close modes), of every legend and of the title."""
    plt.close("all")
    zvs = [cs.ZV(w, 0.01).with_name(f"ZV{w:.2f}") for w in
           np.linspace(1.5, 2.5, 12)]
    modes = [{"wn": 2.0, "zeta": 0.01, "wn_interval": (1.6, 2.4)},
             {"wn": 2.3, "zeta": 0.01, "wn_interval": (2.1, 2.5)}]
    result = cs.compare_shapers(modes, zvs, num=51)
    omega = np.geomspace(1.0, 4.0, 100)
    data = (omega, 1.0 / (1.0 + omega ** 2)) if with_data else None
    cplt = cs.compare_shapers_plot(result, data=data)
    fig = cplt.figure
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    top = cplt.axes[0, 0]
    notes = [t for t in top.texts if t.get_text().startswith("mode")]
    assert [t.get_text() for t in notes] == ["mode 0: 2 rad/s",
                                             "mode 1: 2.3 rad/s"]
    boxes = [t.get_window_extent(renderer) for t in notes]
    assert not boxes[0].overlaps(boxes[1])
    for box, mode in zip(boxes, result.modes):
        assert box.y0 >= top.bbox.y1
        assert box.y1 <= fig.bbox.y1
        x = top.transData.transform((mode.wn, 1.0))[0]
        assert box.x0 < x < box.x1
        for ax in cplt.axes.flat:
            pts = figure_checks.data_points(ax)
            assert not np.any((pts[:, 0] > box.x0) & (pts[:, 0] < box.x1)
                              & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1))
        for legend in cplt.legend.flat:
            if legend is not None:
                assert not box.overlaps(legend.get_window_extent(renderer))
        assert not box.overlaps(fig._suptitle.get_window_extent(renderer))
    assert figure_problems(fig) == []
    plt.close("all")
