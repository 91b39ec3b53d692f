"""scheduled_design: cells, certification per cell (checked with the
written-out residual vibration), the measurement error, max_delay, errors
and hostile arguments."""

import control as ct
import numpy as np
import pytest
from fuzzlib import any_kind, bad_scalars, call, fuzz_settings, vibration
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs

G = 9.81


def _pendulum(L):
    """A pendulum of length L driven through its pivot acceleration."""
    return ct.tf([-1 / L], [1, 0.0, G / L])


PLANT = cs.UncertainPlant(_pendulum, {"L": (0.8, 1.6)})


def _worst_v(shaper, lengths, zeta=0.0):
    return max(vibration(shaper.amplitudes, shaper.times, np.sqrt(G / L),
                         zeta) for L in lengths)


@pytest.fixture(scope="module")
def six_cells():
    return cs.scheduled_design(PLANT, "L", vtol=0.05, num_cells=6,
                               s_error=0.01)


@pytest.mark.slow
def test_every_cell_is_certified_over_its_range(six_cells):
    result = six_cells
    sched = result.shaper
    assert result.success and result.status == 0
    assert isinstance(sched, cs.ScheduledShaper) and sched.num_cells == 6
    np.testing.assert_allclose(sched.edges[[0, -1]], [0.8, 1.6])
    # Equal steps of log wn = -log(L) / 2: equal ratios of L.
    np.testing.assert_allclose(np.diff(np.log(sched.edges)),
                               np.log(2) / 6, rtol=1e-3)
    for m, (shaper, (lo, hi)) in enumerate(zip(sched.shapers,
                                               result.cell_ranges)):
        a, b = sched.edges[m], sched.edges[m + 1]
        # The measurement error widens the cell, inside the bounds.
        assert lo == pytest.approx(max(0.8, a - 0.01))
        assert hi == pytest.approx(min(1.6, b + 0.01))
        assert _worst_v(shaper, np.linspace(lo, hi, 401)) <= 0.05 * (
            1 + 1e-6)
        assert result.cells[m].success
        assert np.all(np.asarray(shaper.amplitudes) >= 0)
        assert result.durations[m] == pytest.approx(shaper.duration)
    assert result.max_cost == pytest.approx(max(c.max_cost
                                                for c in result.cells))
    assert result.max_cost <= 0.05 * (1 + 1e-6)
    assert result.bounds == dict(vtol=0.05, positive=True, num_cells=6,
                                 max_delay=None, s_error=0.01, schedule="L")
    assert set(result.worst_params) == {"L"}
    assert result.worst_vibration.shape == (1,)
    assert result.worst_modes.shape == (1, 2)
    assert "6 cells" in result.message


@pytest.mark.slow
def test_cells_are_shorter_than_one_robust_shaper(six_cells):
    si = cs.tolerance_design(PLANT, vtol=0.05).shaper
    assert six_cells.shaper.duration < 0.75 * si.duration
    # A measured s inside a cell: its shaper holds at the true s within
    # the error, which the nominal ZV of the whole range does not.
    zv = cs.ZV(np.sqrt(G / 1.2))
    assert _worst_v(zv, np.linspace(0.8, 1.6, 201)) > 0.1


@pytest.mark.slow
def test_other_uncertain_parameters_are_in_every_cell_box():
    def build(L, zeta):
        wn = np.sqrt(G / L)
        return ct.tf([-1 / L], [1, 2 * zeta * wn, wn ** 2])

    plant = cs.UncertainPlant(build, {"zeta": (0.0, 0.05), "L": (0.8, 1.6)})
    result = cs.scheduled_design(plant, "L", vtol=0.05, num_cells=2)
    assert result.success
    for shaper, (lo, hi) in zip(result.shaper.shapers, result.cell_ranges):
        for zeta in (0.0, 0.025, 0.05):
            assert _worst_v(shaper, np.linspace(lo, hi, 201), zeta) <= \
                0.05 * (1 + 1e-6)


def _width_cell(plant, vtol):
    """A fast stand-in cell design whose shaper is as long (s) as the
    cell is wide (m): the search over the number of cells sees it."""
    lo, hi = float(plant.lower[0]), float(plant.upper[0])
    return cs.DesignResult(shaper=cs.Shaper([0.5, 0.5], [0.0, hi - lo]),
                           success=True, message="stand-in", max_cost=0.0,
                           nit=1, nfev=1, worst_params={},
                           worst_vibration=np.zeros(1),
                           worst_modes=np.ones((1, 2)), bounds={})


def test_max_delay_takes_the_fewest_cells():
    result = cs.scheduled_design(PLANT, "L", max_delay=0.26, max_cells=8,
                                 cell_design=_width_cell)
    assert result.success
    # Equal ratios of L: the widest cell is the last, 0.47 m of two
    # cells, 1.6 (1 - 2**-0.25) = 0.255 m of four.
    assert result.bounds["num_cells"] == 4
    assert result.durations.max() <= 0.26
    np.testing.assert_allclose(result.durations, np.diff(result.shaper.edges))


def _zv_cell(plant, vtol):
    """A fast stand-in cell design: the ZV of the cell's nominal mode,
    reported as not certified (it is not)."""
    wn = cs.mode_samples(plant)[0][0, 0]
    return cs.DesignResult(shaper=cs.ZV(wn), success=False,
                           message="stand-in", max_cost=1.0, nit=1, nfev=1,
                           worst_params={}, worst_vibration=np.ones(1),
                           worst_modes=np.ones((1, 2)), bounds={})


def test_an_uncertified_cell_fails_the_design_and_is_named():
    result = cs.scheduled_design(PLANT, "L", num_cells=2,
                                 cell_design=_zv_cell)
    assert not result.success and result.status == 1
    assert result.message.startswith("cell 0 (L in [0.8, ")
    assert "stand-in" in result.message


def test_an_unreachable_max_delay_is_reported():
    result = cs.scheduled_design(PLANT, "L", max_delay=0.1, max_cells=4,
                                 cell_design=_width_cell)
    assert not result.success
    assert result.bounds["num_cells"] == 4
    assert "max_delay=0.1" in result.message


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(schedule="x"), ValueError, "schedule must be one of"),
    (dict(schedule=3), TypeError, "schedule must be the name"),
    (dict(num_cells=2, max_delay=1.0), ValueError, "not both"),
    (dict(num_cells=0), ValueError, "num_cells"),
    (dict(num_cells=33), ValueError, "num_cells"),
    (dict(max_delay=-1.0), ValueError, "max_delay"),
    (dict(max_cells=0), ValueError, "max_cells"),
    (dict(s_error=-0.1), ValueError, "s_error"),
    (dict(s_error=np.nan), ValueError, "s_error"),
    (dict(vtol=1.5), ValueError, "vtol"),
    (dict(cell_design=3), TypeError, "cell_design"),
    (dict(name=3), TypeError, "name"),
])
def test_bad_arguments(kwargs, error, match):
    kwargs = {"schedule": "L", **kwargs}
    schedule = kwargs.pop("schedule")
    with pytest.raises(error, match=match):
        cs.scheduled_design(PLANT, schedule, **kwargs)
    with pytest.raises(TypeError, match="plant must be an UncertainPlant"):
        cs.scheduled_design(_pendulum(1.0), "L")


@fuzz_settings(max_examples=40)
@given(st.one_of(st.just("L"), any_kind()), bad_scalars(), bad_scalars(),
       bad_scalars(), st.one_of(st.none(), bad_scalars()))
def test_fuzz_arguments(schedule, num_cells, s_error, vtol, max_delay):
    kwargs = dict(num_cells=num_cells, s_error=s_error, vtol=vtol,
                  cell_design=_zv_cell, max_cells=2)
    if max_delay is not None:
        kwargs.update(num_cells=None, max_delay=max_delay)
    out = call(cs.scheduled_design, PLANT, schedule, **kwargs,
               names=("schedule", "num_cells", "s_error", "vtol",
                      "max_delay", "not both"))
    if out.ok:
        sched = out.value.shaper
        assert isinstance(sched, cs.ScheduledShaper)
        np.testing.assert_allclose(sched.edges[[0, -1]], [0.8, 1.6])
        assert np.all(out.value.cell_ranges[:, 0] < out.value.cell_ranges[:, 1])
