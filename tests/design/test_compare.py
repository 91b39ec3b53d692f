"""From estimated modes to a shaper: the modal plant, multi-mode SI and the
shaper comparison.

Residual vibrations are checked against the closed form written out here
with numpy (``V = exp(-zeta w T) sqrt(C**2 + S**2)``), not through the
functions under test.
"""

import dataclasses
import math

import control as ct
import matplotlib.pyplot as plt
import numpy as np
import pytest
from example_plants import pd_crane as _pd_crane
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.design import compare as compare_module
from control_shapers.design.compare import (
    ComparisonRow,
    ShaperComparison,
    compare_shapers,
)
from control_shapers.design.from_modes import si_from_modes
from control_shapers.families._shortest_lp import _RTOL
from control_shapers.plants.from_modes import (
    ModeBand,
    uncertain_plant_from_modes,
)
from control_shapers.plot.compare import compare_shapers_plot

VTOL = 0.05


@dataclasses.dataclass(frozen=True)
class FakeEstimate:
    """Stand-in for identify.ModeEstimate (the attributes we rely on)."""

    wn: float
    zeta: float
    wn_interval: tuple
    zeta_interval: tuple
    residue: complex = None
    amplitude: float = None
    confidence: float = 0.95


def two_modes():
    """wn 2 and 7 rad/s +-20 %, zeta 0.02 / 0.05 (the brief's example)."""
    return [FakeEstimate(2.0, 0.02, (1.6, 2.4), (0.015, 0.025),
                         residue=-0.5j),
            FakeEstimate(7.0, 0.05, (5.6, 8.4), (0.04, 0.06),
                         residue=-1.0j)]


def vibration(amplitudes, times, w, zeta):
    """Classic residual vibration, written out (Singh-Seering)."""
    a = np.asarray(amplitudes, dtype=float)[:, None]
    t = np.asarray(times, dtype=float)[:, None]
    w = np.atleast_1d(np.asarray(w, dtype=float))[None, :]
    wd = w * math.sqrt(1 - zeta ** 2)
    c = np.sum(a * np.exp(zeta * w * t) * np.cos(wd * t), axis=0)
    s = np.sum(a * np.exp(zeta * w * t) * np.sin(wd * t), axis=0)
    return np.exp(-zeta * w[0] * t[-1, 0]) * np.hypot(c, s)


def worst_on_bands(shaper, modes, num=20001):
    """Largest V over a dense grid of every band at each mode's damping."""
    return max(vibration(shaper.amplitudes, shaper.times,
                         np.linspace(*m.wn_interval, num), m.zeta).max()
               for m in modes)


# -- the uncertain modal plant -----------------------------------------------------
def test_plant_box_and_nominal():
    # By default the damping intervals are parameters too.
    assert uncertain_plant_from_modes(two_modes()).names == (
        "wn0", "wn1", "zeta0", "zeta1")
    plant = uncertain_plant_from_modes(two_modes(), zeta_uncertain=False)
    assert plant.names == ("wn0", "wn1")
    np.testing.assert_allclose(plant.lower, [1.6, 5.6])
    np.testing.assert_allclose(plant.upper, [2.4, 8.4])
    np.testing.assert_allclose(plant.nominal, [2.0, 7.0])
    assert plant.vectorized


def test_widen_multiplies_half_widths_about_the_estimate():
    mode = FakeEstimate(2.0, 0.02, (1.8, 2.6), (0.005, 0.04))
    plant = uncertain_plant_from_modes([mode], widen=1.5,
                                       zeta_uncertain=True)
    # The damping interval is clipped at 0.
    np.testing.assert_allclose(plant.lower, [2.0 - 1.5 * 0.2, 0.0])
    np.testing.assert_allclose(plant.upper, [2.0 + 1.5 * 0.6,
                                             0.02 + 1.5 * 0.02])
    assert plant.names == ("wn0", "zeta0")
    np.testing.assert_allclose(plant.nominal, [2.0, 0.02])


def test_modal_plant_poles_and_static_deflections():
    modes = two_modes()
    plant = uncertain_plant_from_modes(modes, zeta_uncertain=False)
    sys = plant.plant({"wn0": 2.2, "wn1": 6.0}).to_ss()
    expected = [-z * w + s * 1j * w * math.sqrt(1 - z ** 2)
                for w, z in ((2.2, 0.02), (6.0, 0.05)) for s in (1, -1)]
    np.testing.assert_allclose(np.sort_complex(sys.poles()),
                               np.sort_complex(expected), rtol=1e-12)
    # Participation 2|r|/wn, normalised: 0.5 / 2 and 2 / 7.
    p = np.array([0.5, 2 / 7])
    np.testing.assert_allclose(ct.dcgain(sys).ravel(), p / p.sum(),
                               rtol=1e-12)
    np.testing.assert_allclose([m.participation for m in plant.modes],
                               p / p.sum())


def test_equal_participation_without_residues_and_override():
    modes = [((1.6, 2.4), 0.02), ((5.6, 8.4), 0.05)]
    sys = uncertain_plant_from_modes(modes).plant().to_ss()
    np.testing.assert_allclose(ct.dcgain(sys).ravel(), [0.5, 0.5],
                               rtol=1e-12)
    sys = uncertain_plant_from_modes(modes, participation=[3, 1]).plant() \
        .to_ss()
    np.testing.assert_allclose(ct.dcgain(sys).ravel(), [0.75, 0.25],
                               rtol=1e-12)


def test_vectorized_build_matches_one_at_a_time():
    modes = two_modes()
    fast = uncertain_plant_from_modes(modes, zeta_uncertain=True)
    slow = uncertain_plant_from_modes(modes, zeta_uncertain=True,
                                      vectorized=False)
    params = fast.samples(32, seed=3)
    shaper = cs.ZVD(2.0, 0.02) * cs.ZV(7.0, 0.05)
    np.testing.assert_allclose(cs.residual_energy(fast, shaper, params),
                               cs.residual_energy(slow, shaper, params),
                               rtol=1e-10)


def test_undamped_energy_is_sum_of_modal_vibrations():
    """F**2 = sum_i (wn_i p_i V_i)**2 / 2 for undamped modes."""
    modes = [((1.6, 2.4), 0.0), ((5.6, 8.4), 0.0)]
    plant = uncertain_plant_from_modes(modes, participation=[0.7, 0.3])
    shaper = cs.Shaper([0.3, 0.45, 0.25], [0.0, 0.7, 1.9])
    params = plant.grid(5)
    energy = cs.residual_energy(plant, shaper, params)
    expected = np.zeros(len(params))
    for i, p in enumerate((0.7, 0.3)):
        v = vibration(shaper.amplitudes, shaper.times, params[:, i], 0.0)
        expected += (params[:, i] * p * v) ** 2 / 2
    np.testing.assert_allclose(energy, np.sqrt(expected), rtol=1e-9)


def test_minimax_accepts_the_modal_plant():
    plant = uncertain_plant_from_modes([((1.6, 2.4), 0.02)])
    result = cs.minimax_design(plant, num_impulses=3, grid=7)
    assert result.success
    ref = cs.worst_residual(plant, cs.ZV(2.0, 0.02) ** 2)[0]
    assert result.max_cost < ref


def test_mode_forms_are_equivalent():
    as_object = FakeEstimate(2.0, 0.02, (1.6, 2.4), (0.01, 0.03))
    as_dict = {"wn": 2.0, "zeta": 0.02, "wn_interval": (1.6, 2.4),
               "zeta_interval": (0.01, 0.03)}
    as_pair = ((1.6, 2.4), (0.01, 0.03))
    plants = [uncertain_plant_from_modes(m, zeta_uncertain=True)
              for m in (as_object, [as_dict], [as_pair])]
    for plant in plants:
        np.testing.assert_allclose(plant.lower, [1.6, 0.01])
        np.testing.assert_allclose(plant.upper, [2.4, 0.03])
    # Without wn, the estimate is the interval's midpoint.
    np.testing.assert_allclose(plants[2].nominal, [2.0, 0.02])


# -- bad input -------------------------------------------------------------------------
@pytest.mark.parametrize("modes, kwargs, exc, match", [
    ([], {}, ValueError, "at least one mode"),
    ([((1.6, 2.4), 0.02)], {"widen": 0.5}, ValueError, "widen must be >= 1"),
    ([((1.6, 2.4), 0.02)], {"widen": "2"}, TypeError, "widen"),
    ([((1.6, 2.4), 0.02)], {"widen": 9.0}, ValueError, "<= 0 rad/s"),
    ([((2.4, 1.6), 0.02)], {}, ValueError, "0 < low < high"),
    ([((np.nan, 2.4), 0.02)], {}, ValueError, "finite"),
    ([((1.6, 2.4), np.nan)], {}, ValueError, "zeta"),
    ([((1.6, 2.4), 1.2)], {}, ValueError, r"zeta must be in \[0, 1\)"),
    ([FakeEstimate(3.0, 0.02, (1.6, 2.4), (0.01, 0.03))], {}, ValueError,
     "must contain the estimate wn=3"),
    ([FakeEstimate(2.0, 0.05, (1.6, 2.4), (0.01, 0.03))], {}, ValueError,
     "must contain the estimate zeta=0.05"),
    ([{"zeta": 0.02}], {}, ValueError, "no wn_interval"),
    ([{"wn_interval": (1.6, 2.4)}], {}, ValueError, "zeta or zeta_interval"),
    ("modes", {}, TypeError, "sequence of mode estimates"),
    (3.0, {}, TypeError, "sequence of mode estimates"),
    ([object()], {}, TypeError, r"modes\[0\] must be a mode estimate"),
    ([(("a", 2.4), 0.02)], {}, TypeError, "real number"),
    ([((1.6, 2.4), 0.02)], {"participation": [1, 2]}, ct.ControlDimension,
     "participation"),
])
def test_bad_modes(modes, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        uncertain_plant_from_modes(modes, **kwargs)


finite = st.floats(0.1, 100.0)
bad_number = st.one_of(st.just(float("nan")), st.just(float("inf")),
                       st.just(-float("inf")))


@settings(deadline=None, max_examples=50)
@given(lo=st.one_of(finite, bad_number), hi=st.one_of(finite, bad_number),
       zeta=st.one_of(st.floats(0, 0.9), bad_number))
def test_random_nonfinite_intervals_raise_value_error(lo, hi, zeta):
    values = (lo, hi, zeta)
    if all(np.isfinite(values)):
        lo, hi = min(lo, hi), max(lo, hi) + 1.0
        plant = uncertain_plant_from_modes([((lo, hi), zeta)])
        assert plant.lower[0] == lo and plant.upper[0] == hi
        return
    with pytest.raises(ValueError):
        uncertain_plant_from_modes([((lo, hi), zeta)])


@settings(deadline=None, max_examples=50)
@given(widen=st.floats(-1e3, 1.0, exclude_max=True))
def test_random_widen_below_one_raises(widen):
    with pytest.raises(ValueError, match="widen"):
        uncertain_plant_from_modes([((1.6, 2.4), 0.02)], widen=widen)


@settings(deadline=None, max_examples=50)
@given(bad=st.one_of(st.text(max_size=3), st.none(), st.booleans(),
                     st.lists(st.text(max_size=2), min_size=2, max_size=2),
                     st.builds(object)))
def test_random_wrong_types_raise_type_error(bad):
    for modes in ([(bad, 0.02)], [((1.6, 2.4), bad)], [bad]):
        with pytest.raises((TypeError, ValueError)) as info:
            uncertain_plant_from_modes(modes)
        # A wrong type is never a numpy internal error.
        assert "modes" in str(info.value) or "wn" in str(info.value) \
            or "zeta" in str(info.value)
    with pytest.raises(TypeError):
        uncertain_plant_from_modes([((1.6, 2.4), 0.02)], widen=bad)


# -- SI over several modes -----------------------------------------------------------
def test_single_mode_is_the_si_shaper():
    result = si_from_modes(
        [FakeEstimate(2.0, 0.02, (1.6, 2.4), (0.01, 0.03))], vtol=VTOL,
        zeta_uncertain=False)
    ref = cs.SI((1.6, 2.4), 0.02, vtol=VTOL)
    assert isinstance(result, cs.DesignResult) and result.method == "single"
    assert result.shaper.allclose(ref) and result.success


def test_cascade_holds_on_every_band():
    """V_total = prod V_i <= vtol on each band (each factor <= 1)."""
    modes = two_modes()
    result = si_from_modes(modes, vtol=VTOL, shorten=False,
                           zeta_uncertain=False)
    si = result.shaper
    assert result.method == "cascade" and si.allclose(result.cascade)
    assert np.all(si.amplitudes >= 0)
    for mode in modes:
        w = np.linspace(*mode.wn_interval, 20001)
        v = vibration(si.amplitudes, si.times, w, mode.zeta)
        assert v.max() <= VTOL * (1 + 1e-6)
        # The factors: each per-mode SI <= 1 everywhere, <= vtol on its band.
        for other in modes:
            part = cs.SI(other.wn_interval, other.zeta, vtol=VTOL)
            vp = vibration(part.amplitudes, part.times, w, mode.zeta)
            assert vp.max() <= (VTOL * (1 + 1e-6) if other is mode else 1.0)


def test_direct_search_is_shorter_and_verified():
    modes = two_modes()
    result = si_from_modes(modes, vtol=VTOL, zeta_uncertain=False)
    si = result.shaper
    assert result.method == "direct" and result.success
    # 2-mode example: direct 3.43 s against the 4.00 s cascade.
    assert si.duration < 0.9 * result.cascade.duration
    assert worst_on_bands(si, modes) <= VTOL * (1 + 1e-6)
    assert np.all(si.amplitudes >= 0)
    np.testing.assert_allclose(si.amplitudes.sum(), 1.0, rtol=1e-12)
    np.testing.assert_allclose(result.worst_vibration,
                               [VTOL, VTOL], rtol=1e-5)


def test_si_widen_and_errors():
    narrow = si_from_modes([((1.8, 2.2), 0.02)])
    wide = si_from_modes([((1.8, 2.2), 0.02)], widen=2.0)
    assert wide.modes[0].wn_interval == pytest.approx((1.6, 2.4))
    assert wide.shaper.duration > narrow.shaper.duration
    with pytest.raises(ValueError, match="vtol"):
        si_from_modes([((1.8, 2.2), 0.02)], vtol=1.5)
    with pytest.raises(ValueError, match="at least one mode"):
        si_from_modes([])


# -- comparison ---------------------------------------------------------
@pytest.fixture(scope="module")
def comparison():
    return compare_shapers(two_modes(), ["ZV", "ZVD", cs.EI, "SI"],
                           vtol=VTOL, zeta_uncertain=False)


def test_table_contents(comparison):
    modes = two_modes()
    assert [r.name for r in comparison] == ["ZV", "ZVD", "EI", "SI"]
    assert comparison["ZV"].shaper.allclose(cs.ZV(2.0, 0.02)
                                            * cs.ZV(7.0, 0.05))
    assert comparison["EI"].shaper.allclose(cs.EI(2.0, 0.02, vtol=VTOL)
                                            * cs.EI(7.0, 0.05, vtol=VTOL))
    for row in comparison:
        assert isinstance(row, ComparisonRow)
        a, t = row.shaper.amplitudes, row.shaper.times
        # Same 2001-point grids: equal; a 20001-point grid: barely more.
        grid = max(vibration(a, t, np.linspace(*m.wn_interval, 2001),
                             m.zeta).max() for m in modes)
        np.testing.assert_allclose(row.worst_vibration, grid, rtol=1e-10)
        assert worst_on_bands(row.shaper, modes) <= \
            row.worst_vibration * (1 + 1e-5)
        mode = modes[row.worst_mode]
        assert mode.wn_interval[0] <= row.worst_wn <= mode.wn_interval[1]
        assert row.worst_zeta == mode.zeta
        assert row.duration == t[-1]
        np.testing.assert_allclose(row.lag, np.dot(a, t) / a.sum())
        np.testing.assert_allclose(row.peak_jerk, a.max() / a.sum())
        assert row.meets_vtol == (row.worst_vibration <= VTOL * (1 + 1e-6))
    # The classic numbers of the 2-mode example.
    assert comparison["ZV"].worst_vibration == pytest.approx(0.2799,
                                                             abs=1e-3)
    assert [r.meets_vtol for r in comparison] == [False, False, True, True]


def test_recommended_is_shortest_meeting_vtol(comparison):
    assert comparison.recommended is comparison["SI"]
    assert comparison["SI"].duration < comparison["EI"].duration
    assert "shortest" in comparison.rule and "smallest worst" in \
        comparison.rule


def test_ties_are_broken_by_lag():
    zv = cs.ZV(1.0)
    # Same times (a tie on duration), less weight late: smaller lag.
    early = cs.Shaper([0.6, 0.4], zv.times, name="early")
    late = cs.Shaper([0.4, 0.6], zv.times, name="late")
    result = compare_shapers([((0.999, 1.001), 0.0)], [late, early, zv],
                             vtol=0.3)
    assert all(r.meets_vtol for r in result)
    assert result.recommended.name == "early"


def test_no_candidate_meets_vtol():
    result = compare_shapers([((1.0, 3.0), 0.02)], ["ZV", "MZV", "ZVD"],
                             vtol=0.01)
    assert not any(r.meets_vtol for r in result)
    assert result.recommended is min(result, key=lambda r:
                                     r.worst_vibration)


def test_str_and_records(comparison):
    text = str(comparison)
    lines = text.splitlines()
    assert lines[0] == "Shaper comparison, vtol = 5 %"
    # Names on one header line, each unit right-aligned under its name.
    header, units = lines[1], lines[2]
    for name, unit in [("duration", "[s]"), ("worst V", "[%]"),
                       ("at wn", "[rad/s]"), ("peak jerk", "[%]"),
                       ("meets", "vtol")]:
        end = header.index(name) + len(name)
        assert units[end - len(unit):end] == unit
    rows = lines[3:7]
    # Aligned: every column ends at the same place in every row.
    assert len({len(line) for line in rows}) == 1
    assert rows[3].startswith("*") and "SI" in rows[3]
    assert " 27.99 " in rows[0]
    assert text.endswith("residual vibration")
    records = comparison.as_records()
    assert records[0]["name"] == "ZV" and set(records[0]) == set(
        ComparisonRow._fields)
    columns = comparison.to_dict()
    assert columns["duration"] == [r.duration for r in comparison]
    assert len(comparison) == 4 and comparison[1].name == "ZVD"
    with pytest.raises(KeyError, match="no candidate"):
        comparison["ZVDD"]


def test_table_fits_78_columns():
    # Every default candidate, two modes: every line of the text table
    # fits a docs page's code block, and the rows align with the header.
    modes = [((1.6, 2.4), 0.02), ((5.6, 8.4), 0.05)]
    result = compare_shapers(modes, vtol=0.05)
    lines = str(result).splitlines()
    assert max(len(line) for line in lines) <= 78
    table = lines[1:3 + len(result)]
    assert len({len(line) for line in table[2:]}) == 1
    assert table[1].endswith("vtol") and table[2].endswith(" no")
    # The mark column, then the names column (9 wide: "TwoHumpEI").
    assert [line[3:12].rstrip() for line in table[2:]] == [
        "ZV", "MZV", "ZVD", "EI", "TwoHumpEI", "SI", "minimax"]
    assert [line[0] for line in table[2:]] == [" "] * 5 + ["*", " "]


def test_default_candidates_single_mode():
    result = compare_shapers([FakeEstimate(2.0, 0.02, (1.6, 2.4),
                                           (0.01, 0.03))])
    assert [r.name for r in result] == ["ZV", "MZV", "ZVD", "EI",
                                        "TwoHumpEI", "SI", "minimax"]
    assert result.recommended.name == "SI"
    assert result["minimax"].shaper.name == "minimax"


def test_uncertain_plant_input():
    plant = cs.UncertainPlant(
        lambda k: cs.MechanicalSystem(1.0, 0.2, k, k), {"k": (0.7, 1.3)},
        nominal={"k": 1.0}, vectorized=True)
    result = compare_shapers(plant, ["ZV", "ZVD", "minimax"])
    mode = result.modes[0]
    np.testing.assert_allclose(mode.wn_interval, np.sqrt([0.7, 1.3]))
    np.testing.assert_allclose(mode.zeta_interval,
                               0.1 / np.sqrt([1.3, 0.7]))
    k = np.linspace(0.7, 1.3, 2001)
    for row in result:
        wn, zeta = np.sqrt(k), 0.1 / np.sqrt(k)
        v = [vibration(row.shaper.amplitudes, row.shaper.times, w, z)[0]
             for w, z in zip(wn, zeta)]
        np.testing.assert_allclose(row.worst_vibration, max(v), rtol=1e-9)
    assert result["minimax"].meets_vtol and not result["ZV"].meets_vtol


def test_damping_intervals_in_the_worst_case():
    modes = two_modes()
    fixed = compare_shapers(modes, ["ZV", "ZVD"], zeta_uncertain=False)
    result = compare_shapers(modes, ["ZV", "ZVD"], zeta_uncertain=True)
    # The damping intervals are used by default (as in si_from_modes).
    default = compare_shapers(modes, ["ZV", "ZVD"])
    assert [r.worst_vibration for r in default] == [
        r.worst_vibration for r in result]
    for row, ref in zip(result, fixed):
        a, t = row.shaper.amplitudes, row.shaper.times
        grid = max(vibration(a, t, np.linspace(*m.wn_interval, 2001), z).max()
                   for m in modes
                   for z in np.linspace(*m.zeta_interval, 5))
        np.testing.assert_allclose(row.worst_vibration, grid, rtol=1e-10)
        assert row.worst_vibration >= ref.worst_vibration
    assert result.modes[1].zeta_interval == (0.04, 0.06)


def test_curve_damping():
    result = compare_shapers(two_modes(), ["ZV"])
    w, z = result.omega, result.curve_zeta
    for mode in two_modes():
        inside = (w >= mode.wn_interval[0]) & (w <= mode.wn_interval[1])
        assert np.all(z[inside] == mode.zeta)
    zv = result["ZV"].shaper
    expected = [vibration(zv.amplitudes, zv.times, wk, zk)[0]
                for wk, zk in zip(w, z)]
    np.testing.assert_allclose(result.curves[0], expected, rtol=1e-10)
    assert np.all(np.diff(z[(w > 2.4) & (w < 5.6)]) >= 0)
    # Overlapping bands: the nearest estimate's damping.
    overlap = compare_shapers([((1.0, 2.5), 0.01), ((2.0, 4.0), 0.1)],
                              ["ZV"], omega=[1.5, 2.2, 3.5])
    np.testing.assert_allclose(overlap.curve_zeta, [0.01, 0.01, 0.1])


def test_widen_conflicts_with_a_plant():
    plant = uncertain_plant_from_modes([((1.6, 2.4), 0.02)])
    with pytest.raises(ct.ControlArgument, match="widen"):
        compare_shapers(plant, ["ZV"], widen=2.0)


def test_bad_candidates():
    modes = [((1.6, 2.4), 0.02)]
    with pytest.raises(ValueError, match="not one of"):
        compare_shapers(modes, ["ZVQ"])
    with pytest.raises(TypeError, match=r"candidates\[0\]"):
        compare_shapers(modes, [3.0])
    with pytest.raises(ValueError, match="must not be empty"):
        compare_shapers(modes, [])
    with pytest.raises(ValueError, match="summing to zero"):
        compare_shapers(modes, [cs.Shaper([1.0, -1.0], [0.0, 1.0])])
    with pytest.raises(TypeError, match="minimax_options"):
        compare_shapers(modes, ["ZV"], minimax_options=3)
    with pytest.raises(ValueError, match="vtol"):
        compare_shapers(modes, ["ZV"], vtol=0.0)


# -- the chart ----------------------------------------------------------
def test_plot_without_data(comparison):
    cplt = comparison.plot()
    assert isinstance(cplt, ct.ControlPlot)
    assert cplt.axes.shape == (1, 1)
    ax = cplt.axes[0, 0]
    assert ax.get_xlabel() == "Frequency [rad/s]"
    assert ax.get_ylabel() == "Residual vibration [%]"
    lines = cplt.lines[0, 0]
    assert len(lines) == len(comparison)
    widths = [line.get_linewidth() for line in lines]
    assert widths.index(max(widths)) == 3         # SI, the recommended
    assert "recommended" in lines[3].get_label()
    styles = {(line.get_linestyle(), line.get_marker()) for line in lines}
    assert len(styles) == len(lines)
    np.testing.assert_allclose(lines[0].get_xdata(), comparison.omega)
    np.testing.assert_allclose(lines[0].get_ydata(),
                               100 * comparison.curves[0])
    texts = [t.get_text() for t in ax.texts]
    assert "vtol = 5 %" in texts
    # The legend is right of the axes, outside the data.
    legend = cplt.legend[0, 0]
    assert legend is not None
    assert legend.get_bbox_to_anchor().x0 > ax.get_window_extent().x1
    assert cplt.figure._suptitle.get_text() == "Shaper comparison"


def test_plot_with_frd_and_hz(comparison):
    sys = ct.tf([4.0], [1, 0.08, 4]) + ct.tf([24.5], [1, 0.7, 49])
    omega = np.geomspace(0.5, 20, 300)
    cplt = compare_shapers_plot(comparison, data=ct.frd(sys, omega,
                                                        name="meas"),
                                Hz=True, title=False, legend_loc=False)
    assert cplt.axes.shape == (2, 1)
    top, bottom = cplt.axes[:, 0]
    assert bottom.get_xlabel() == "Frequency [Hz]"
    assert top.get_ylabel() == "Magnitude [output/input]"
    # Hz only relabels: the curves are the same numbers divided by 2 pi.
    np.testing.assert_allclose(cplt.lines[1, 0][0].get_xdata(),
                               comparison.omega / (2 * np.pi))
    np.testing.assert_allclose(cplt.lines[0, 0][0].get_ydata(),
                               np.abs(sys(1j * omega)), rtol=1e-12)
    assert cplt.legend[1, 0] is None
    assert cplt.legend[0, 0] is None
    assert cplt.figure._suptitle is None


def test_plot_with_psd_and_given_axes(comparison):
    fig, axs = plt.subplots(2, 1)
    omega = np.linspace(0.5, 20, 200)
    cplt = comparison.plot(data=(omega, 1 / (1 + omega ** 2)), ax=axs,
                           legend_loc="upper right")
    assert cplt.figure is fig
    assert axs[0].get_ylabel() == "Power spectral density [unit\u00b2 s/rad]"
    with pytest.raises(ValueError, match="ax must hold 1 axes"):
        comparison.plot(ax=axs)
    with pytest.raises(TypeError, match="FrequencyResponseData or a pair"):
        comparison.plot(data=3.0)
    with pytest.raises(ct.ControlDimension, match="psd"):
        comparison.plot(data=(omega, omega[:-1]))
    with pytest.raises(TypeError, match="ShaperComparison"):
        compare_shapers_plot("result")


def test_result_types(comparison):
    assert isinstance(comparison, ShaperComparison)
    assert all(isinstance(m, ModeBand) for m in comparison.modes)
    assert "recommended='SI'" in repr(comparison)


# -- on a plant: the designers' modes, SI and never a failing default --------

def _swing_modes(Ls):
    """(wn, zeta) of the least damped pole pair of each crane sample,
    from its eigenvalues."""
    out = []
    for L in Ls:
        lam = np.linalg.eigvals(_pd_crane(L).A)
        upper = lam[lam.imag > 0]
        zeta = -upper.real / np.abs(upper)
        p = upper[np.argmin(zeta)]
        out.append((abs(p), -p.real / abs(p)))
    return np.array(out).T


@pytest.fixture(scope="module")
def pd_crane():
    return cs.UncertainPlant(_pd_crane, {"L": (0.8, 1.2)}, nominal={"L": 1.0})


@pytest.mark.slow
def test_plant_default_candidates_shape_only_the_ringing_mode(pd_crane):
    result = compare_shapers(pd_crane)
    assert [r.name for r in result] == ["ZV", "MZV", "ZVD", "EI",
                                        "TwoHumpEI", "SI", "minimax"]
    assert result.skipped == {}
    # One mode: the swing, not the servo pair.
    assert len(result.modes) == 1
    wn, zeta = _swing_modes(np.linspace(0.8, 1.2, 1001))
    assert result.modes[0].wn_interval == pytest.approx(
        (wn.min(), wn.max()), rel=1e-9)
    # Each row's worst V is the closed form's on the dense grid of modes.
    for row in result:
        v = [vibration(row.shaper.amplitudes, row.shaper.times, w, z)[0]
             for w, z in zip(wn, zeta)]
        assert row.worst_vibration == pytest.approx(max(v), rel=1e-9)
    # The SI row is the designers' own SI design of the box.
    si = cs.tolerance_design(pd_crane, vtol=result.vtol)
    assert result["SI"].shaper.allclose(si.shaper, rtol=1e-12, atol=1e-12)


def test_plant_default_candidate_that_cannot_be_built_is_skipped(
        monkeypatch):
    # Selecting the servo pair too (zeta 0.7 > 0.5): no EI shaper for it.
    # (The default list without SI and minimax, which are slow here.)
    monkeypatch.setattr(compare_module, "_DEFAULT_CANDIDATES",
                        ("ZV", "EI", "2-hump EI", "ZVD"))
    def build(k):
        return ct.tf([k], [1, 0.1, k]) * ct.tf([100.0], [1, 14.0, 100.0])
    plant = cs.UncertainPlant(build, {"k": (0.9, 1.1)}, nominal={"k": 1.0},
                              modes=[0, 1])
    result = compare_shapers(plant, num=41)
    assert set(result.skipped) == {"EI", "2-hump EI"}
    assert all("zeta" in reason for reason in result.skipped.values())
    assert "EI" not in [r.name for r in result]
    # Asked for explicitly, it raises.
    with pytest.raises(ValueError, match="zeta"):
        compare_shapers(plant, ["EI"], num=41)


@given(names=st.lists(st.text(st.characters(blacklist_categories=("Cc", "Cs",
                                                                   "Zl", "Zp")),
                                 min_size=1, max_size=9),
                      min_size=1, max_size=8),
       values=st.lists(st.tuples(
           st.floats(0.0, 10.0), st.floats(1e-3, 1e4), st.floats(0.0, 999.0),
           st.floats(0.0, 1.0), st.booleans()), min_size=8, max_size=8),
       vtol=st.floats(1e-6, 0.999))
@settings(max_examples=60, deadline=None, derandomize=True, database=None)
def test_random_tables_align_and_fit(names, values, vtol):
    # Hostile names (any printable text up to 9 characters, spaces and
    # marks included) and values up to V = 1000 %, 999 s, 1e4 rad/s: the
    # table never breaks its columns, keeps every unit under its name and
    # fits 78 columns.
    shaper = cs.Shaper([1.0], [0.0])
    rows = [ComparisonRow(name, shaper, v, wn, 0.01, 0, duration, lag, jerk,
                          meets)
            for name, (v, wn, duration, jerk, meets) in zip(names, values)
            for lag in [duration / 2]]
    table = ShaperComparison(rows, rows[-1], vtol, (), np.array([1.0]),
                             np.array([0.0]), np.zeros((len(rows), 1)))
    lines = str(table).splitlines()
    assert lines[0] == f"Shaper comparison, vtol = {100 * vtol:g} %"
    header, units, body = lines[1], lines[2], lines[3:3 + len(rows)]
    assert max(map(len, lines)) <= 78
    for name, unit in [("duration", "[s]"), ("worst V", "[%]"),
                       ("at wn", "[rad/s]"), ("lag", "[s]"),
                       ("peak jerk", "[%]"), ("meets", "vtol")]:
        end = header.index(name) + len(name)
        assert units[end - len(unit):end] == unit
    # Every row ends where the header does (the verdict column) and
    # carries the recommendation mark only on the recommended row.
    for row, line in zip(rows, body):
        assert line.endswith("yes" if row.meets_vtol else " no")
        assert line.startswith("*") == (row is rows[-1])
        # Four decimals while they show two significant digits, else
        # significant digits (a duration of 1e-9 s is not "0.0000").
        if row.duration == 0 or row.duration >= 1e-3:
            assert f"{row.duration:.4f}" in line
        else:
            assert float(line.split()[-6]) == pytest.approx(row.duration,
                                                            rel=5e-4)
    assert len({len(line) for line in body}) == 1


# -- the text table with hostile names and extreme values ------------------------

hostile_name = st.one_of(st.text(max_size=80), st.sampled_from(
    ["", "ZV", "ZV", "ZV (2)", "\u2026\u00e9\u6f22\u5b57", "a\nb\tc",
     "x" * 200]))
extreme = st.one_of(st.floats(-1e300, 1e300), st.sampled_from(
    [0.0, 1e-9, 1e7, 1e8, -5e-324, 1.7e308, -1.7e308]))


def _close(cell, value, decimals):
    """A printed number against its value: its column's decimals (or
    four significant digits) in the ordinary range, the right order of
    magnitude at the extremes (a 7-character column holds one digit of
    1e-300)."""
    printed = float(cell)
    if value == 0 or 1e-3 <= abs(value) < 1e4:
        return printed == pytest.approx(
            value, rel=5e-4, abs=0.5 * 10.0 ** -decimals * (1 + 1e-9))
    return printed == pytest.approx(value, rel=0.5)


@given(names=st.lists(hostile_name, min_size=1, max_size=8),
       values=st.lists(st.tuples(extreme, extreme, extreme, extreme,
                                 extreme), min_size=8, max_size=8))
@settings(max_examples=80, deadline=None, derandomize=True, database=None)
def test_hostile_tables_fit_78_columns_and_align(names, values):
    # Any names (long, empty, repeated, unicode, control characters) and
    # values from -1e300 to 1e300: every line within 78 columns, every
    # row as long as the others, each unit under its name, each name
    # shown whole or cut with "...", each number readable back.
    shaper = cs.Shaper([1.0], [0.0])
    rows = [ComparisonRow(name, shaper, v, wn, 0.01, 0, duration, lag, jerk,
                          bool(v < 0))
            for name, (v, wn, duration, lag, jerk) in zip(names, values)]
    table = ShaperComparison(rows, rows[0], 0.05, (), np.array([1.0]),
                             np.array([0.0]), np.zeros((len(rows), 1)))
    lines = str(table).splitlines()
    assert max(map(len, lines)) <= 78
    header, units, body = lines[1], lines[2], lines[3:3 + len(rows)]
    for name, unit in [("duration", "[s]"), ("worst V", "[%]"),
                       ("at wn", "[rad/s]"), ("lag", "[s]"),
                       ("peak jerk", "[%]"), ("meets", "vtol")]:
        end = header.index(name) + len(name)
        assert units[end - len(unit):end] == unit
    assert len({len(line) for line in body}) == 1
    assert len(body[0]) == len(header)
    start = header.index("shaper")
    stop = header.index("impulses") - 2
    for row, line in zip(rows, body):
        assert line.startswith("*") == (row is rows[0])
        shown = line[start:stop].rstrip()
        name = "".join(c if c.isprintable() else " " for c in row.name)
        if len(name) <= stop - start:
            assert shown == name.rstrip()
        else:
            assert shown.endswith("...")
            assert name.startswith(shown[:-3])
        cells = line[stop:].split()
        assert cells[-1] == ("yes" if row.meets_vtol else "no")
        for cell, value, decimals in zip(cells[1:-1], [
                row.duration, 100 * row.worst_vibration, row.worst_wn,
                row.lag, 100 * row.peak_jerk], [4, 2, 9, 4, 1]):
            assert _close(cell, value, decimals), (cell, value)


def test_table_numbers_keep_their_size():
    # The attack's shapers: a 1e7 s and a 1e-9 s duration, a peak jerk
    # of 1e8 %, a 66-character name; the table stays 78 wide.
    modes = [((1.6, 2.4), 0.02)]
    long = cs.ZV(2.0, 0.02).with_name(
        "My very long experimental shaper name for the gantry crane axis X")
    huge = cs.Shaper([0.5, 0.5], [0, 1e7], name="huge")
    tiny = cs.Shaper([0.5, 0.5], [0, 1e-9], name="tiny")
    big = cs.Shaper([1e6, -1e6 + 1], [0, 1.5], name="bigamp")
    result = compare_shapers(modes, [long, huge, tiny, big, "ZV"], num=51)
    lines = str(result).splitlines()
    assert max(map(len, lines)) <= 78
    assert len({len(line) for line in lines[3:8]}) == 1
    assert lines[3].split()[1:3] == ["My", "very"]
    assert "..." in lines[3]
    huge_cells, tiny_cells = lines[4].split(), lines[5].split()
    assert huge_cells[2:3] == ["1e7"] and huge_cells[5:6] == ["5e6"]
    assert tiny_cells[2:3] == ["1e-9"] and tiny_cells[5:6] == ["5e-10"]
    assert float(lines[6].split()[-2]) == pytest.approx(
        100 * result["bigamp"].peak_jerk, rel=0.5)


def test_repeated_names_and_own_names():
    # A repeated name is numbered, as monte_carlo numbers its labels; a
    # family asked for by name shows the shaper's own name.
    modes = [((1.6, 2.4), 0.02)]
    shaper = cs.ZV(2.0, 0.02)
    result = compare_shapers(modes, [shaper, shaper, "2-hump EI", "ZV"],
                             num=51)
    assert [r.name for r in result] == ["ZV", "ZV (2)", "TwoHumpEI",
                                        "ZV (3)"]
    assert result["TwoHumpEI"].shaper.name == cs.TwoHumpEI(2.0, 0.02).name
    plant = cs.UncertainPlant(lambda k: cs.MechanicalSystem(1.0, 0.02, k, k),
                              {"k": (0.7, 1.3)})
    mc = cs.monte_carlo(plant, [r.shaper for r in result], num=8, seed=0)
    assert mc.labels == ["ZV", "ZV (2)", "TwoHumpEI", "ZV (3)"]
    # Without the comparison's names: the same rule.
    mc = cs.monte_carlo(plant, [shaper, shaper, cs.TwoHumpEI(2.0, 0.02),
                                shaper], num=8, seed=0)
    assert mc.labels == ["ZV", "ZV (2)", "TwoHumpEI", "ZV (3)"]
    assert "ZV (3)" in str(mc).splitlines()[-1]


def test_rule_quotes_the_certification_slack():
    rule = compare_module._RULE
    quoted = rule.split("(to ")[1].split(" relative")[0]
    assert float(quoted) == _RTOL
    quoted = rule.split("durations within ")[1].split(" relative")[0]
    assert float(quoted) == compare_module._TIE_RTOL
