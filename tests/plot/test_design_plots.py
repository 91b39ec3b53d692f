"""residual_response_plot and profile_plot: the returned objects, not images."""

import control as ct
import matplotlib.pyplot as plt
import numpy as np
import pytest
from figure_checks import figure_problems

import control_shapers as cs
from control_shapers import paper


@pytest.fixture(scope="module")
def plant():
    return paper.spring_mass_dashpot()


def test_residual_plot_of_designs(plant):
    zv, zvd = cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)
    cplt = cs.residual_response_plot(cs.residual_response([zv, zvd], plant))
    assert isinstance(cplt, ct.ControlPlot)
    lines = cplt.lines[0, 0]
    assert [line.get_label() for line in lines] == ["ZV", "ZVD"]
    k, F = lines[1].get_data()
    np.testing.assert_allclose(k, np.linspace(0.7, 1.3, 301))
    np.testing.assert_allclose(F, cs.residual_energy(plant, zvd, k))
    ax = cplt.axes[0, 0]
    assert ax.get_xlabel() == "k"
    assert ax.get_ylabel() == "Residual energy F [\u221aJ]"
    assert cplt.figure._suptitle.get_text() == "Residual energy of ZV, ZVD"
    assert [t.get_text() for t in cplt.legend[0, 0].get_texts()] == \
        ["ZV", "ZVD"]


def test_residual_plot_of_response_and_results(plant):
    result = cs.minimax_design(plant, grid=11)
    resp = cs.residual_response([result, result.initial], plant, num=51)
    cplt = resp.plot(title=False, label=["minimax", "guess"])
    assert cplt.figure._suptitle is None
    assert [line.get_label() for line in cplt.lines[0, 0]] == \
        ["minimax", "guess"]
    np.testing.assert_allclose(cplt.lines[0, 0][0].get_ydata(),
                               resp.values[0])
    with pytest.raises(TypeError, match="data must be a ResidualResponse"):
        cs.residual_response_plot(result)


def test_residual_vibration_kind_in_percent(plant):
    zvd = cs.ZVD(1.0, 0.1)
    cplt = cs.residual_response_plot(
        cs.residual_response(zvd, plant, kind="vibration"))
    k, V = cplt.lines[0, 0][0].get_data()
    wn = np.sqrt(k)
    np.testing.assert_allclose(
        V, 100 * zvd.residual_vibration(wn, 0.2 / (2 * wn)), atol=1e-12)
    assert cplt.axes[0, 0].get_ylabel() == "Residual vibration [%]"


def test_two_parameter_map():
    plant = cs.UncertainPlant(
        lambda k, c: cs.MechanicalSystem(1.0, c, k, k),
        {"k": (0.7, 1.3), "c": (0.1, 0.3)}, vectorized=True)
    resp = cs.residual_response([cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)], plant,
                                num=(21, 11))
    cplt = cs.residual_response_plot(resp)
    assert cplt.axes.shape == (1, 2)
    assert len(cplt.contours) == 2
    for j, values in enumerate(resp.values):
        mark = cplt.lines[0, j][0]
        worst = resp.params[np.argmax(values)]
        np.testing.assert_allclose(np.ravel(mark.get_data()), worst)
        assert cplt.axes[0, j].get_xlabel() == "k"
        assert cplt.axes[0, j].get_ylabel() == "c"
    scattered = cs.residual_response(cs.ZV(1.0, 0.1), plant,
                                     plant.samples(16, seed=0))
    plt.figure()
    with pytest.raises(ValueError, match="tensor grid"):
        cs.residual_response_plot(scattered)


def test_profile_plot_staircases():
    zvd = cs.ZVD(1.0, 0.1)
    bang = cs.BangBang([1.0027, 2.1089, 3.2151], 4.2178, name="Eq. 50")
    data = cs.profile_response([zvd, bang])
    assert data.labels == ["ZVD", "Eq. 50"]
    cplt = cs.profile_plot(data)
    shaped, switched = cplt.lines[0, 0]
    assert shaped.get_drawstyle() == "steps-post"
    t, u = shaped.get_data()
    np.testing.assert_allclose(u, [zvd.amplitudes[:i + 1].sum()
                                   for i in range(3)] + [1.0])
    t, u = switched.get_data()
    np.testing.assert_allclose(u[:-1], [1, -1, 1, -1, 0])
    np.testing.assert_allclose(t[1:5], [1.0027, 2.1089, 3.2151, 4.2178])
    assert cplt.axes[0, 0].get_xlabel() == "Time [s]"
    assert cplt.figure._suptitle.get_text() == \
        "Control profile of ZVD, Eq. 50"
    with pytest.raises(ValueError, match="must not be empty"):
        cs.profile_response([])
    with pytest.raises(TypeError, match="a design must be"):
        cs.profile_response([1.0])
    with pytest.raises(TypeError, match="data must be a ProfileResponse"):
        cs.profile_plot([zvd, bang])


def test_ax_keyword_reuses_axes(plant):
    fig, ax = plt.subplots()
    cplt = cs.residual_response_plot(
        cs.residual_response(cs.ZV(1.0, 0.1), plant), ax=ax)
    assert cplt.axes[0, 0] is ax
    assert cplt.figure is fig
    cplt = cs.profile_response(cs.ZV(1.0, 0.1)).plot(ax=ax, title="mine")
    assert fig._suptitle.get_text() == "mine"


def test_frequency_responses_of_shapers_plot_with_bode():
    # Unnamed shapers too (python-control 0.10.1 cannot plot an unnamed
    # FRD, so to_frd always names it).
    omega = np.logspace(-1, 1, 50)
    unnamed = cs.Shaper([0.5, 0.5], [0.0, np.pi]).to_frd(omega)
    cplt = ct.bode_plot([unnamed, cs.ZVD(1.0).to_frd(omega)])
    assert isinstance(cplt, ct.ControlPlot)
    np.testing.assert_allclose(
        cplt.lines[0, 0][0].get_ydata(),
        np.abs(cs.Shaper([0.5, 0.5], [0.0, np.pi])(1j * omega)))


def test_compare_chart_names_bands_by_index_and_the_measured_curve():
    """The bands carry the API's 0-based mode index and frequency; the
    measured FRF has a legend entry of its own (its name), off its curve;
    its magnitude axis has a unit."""
    modes = [{"wn": 2.0, "zeta": 0.02, "wn_interval": (1.6, 2.4)},
             {"wn": 7.0, "zeta": 0.05, "wn_interval": (5.6, 8.4)}]
    result = cs.compare_shapers(modes, ["ZV", "ZVD"])
    omega = np.geomspace(0.6, 15, 200)
    sys = ct.tf([4.0], [1, 0.08, 4]) + ct.tf([24.5], [1, 0.7, 49])
    cplt = result.plot(data=ct.frd(sys, omega, name="machine"))
    top = cplt.axes[0, 0]
    assert [t.get_text() for t in top.texts] == ["mode 0: 2 rad/s",
                                                 "mode 1: 7 rad/s"]
    assert top.get_ylabel() == "Magnitude [output/input]"
    assert [t.get_text() for t in cplt.legend[0, 0].get_texts()] == \
        ["machine"]
    unnamed = cs.compare_shapers_plot(result, data=ct.frd(sys, omega))
    assert [t.get_text() for t in unnamed.legend[0, 0].get_texts()] == \
        ["measured"]
    assert figure_problems(cplt.figure) == []
    plt.close("all")
