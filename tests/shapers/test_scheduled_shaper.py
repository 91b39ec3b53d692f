"""ScheduledShaper: construction, cells, shaping by increments, JSON."""

import json

import numpy as np
import pytest
from fuzzlib import any_kind, bad_vectors, call, fuzz_settings
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs

DT = 0.01


def _sched():
    return cs.ScheduledShaper(
        [0.5, 1.0, 1.5, 2.0],
        [cs.ZV(3.0).digitize(DT), cs.ZVD(2.5).digitize(DT),
         cs.Shaper([0.3, 0.7], [0.0, 0.5])], name="s3")


def test_cells_and_attributes():
    sched = _sched()
    assert sched.num_cells == len(sched) == 3
    assert sched.name == "s3"
    np.testing.assert_array_equal(sched.edges, [0.5, 1.0, 1.5, 2.0])
    with pytest.raises(ValueError):
        sched.edges[0] = 3.0
    assert sched.cell([0.0, 0.5, 0.99, 1.0, 1.7, 2.0, 9.0]).tolist() == \
        [0, 0, 0, 1, 2, 2, 2]
    assert sched.shaper_at(1.2) is sched.shapers[1]
    assert sched.duration == max(s.duration for s in sched.shapers)
    assert "3 cells" in repr(sched)


def test_shape_with_one_cell_in_force_is_the_plain_shaper():
    sched = _sched()
    t = np.arange(600) * DT
    u = np.sin(t) + (t > 1.0)
    for m, s in enumerate([0.7, 1.2, 1.8]):
        np.testing.assert_allclose(sched.shape(t, u, s),
                                   sched.shapers[m].shape(t, u),
                                   rtol=0, atol=1e-12)


def test_shape_switches_by_increments():
    """A step at t=0 in cell 0, then a step at t=2 s in cell 2: the sum of
    the two shaped steps, whatever the schedule does in between."""
    sched = _sched()
    t = np.arange(600) * DT
    u = 1.0 + (t >= 2.0)
    s = np.where(t < 2.0, 0.6, 1.9)
    s[50:150] = 1.2                   # a switch while nothing arrives
    expected = (sched.shapers[0].shape(t, 1.0)
                + sched.shapers[2].shape(t, (t >= 2.0).astype(float)))
    np.testing.assert_allclose(sched.shape(t, u, s), expected, rtol=0,
                               atol=1e-12)


@pytest.mark.parametrize("edges, shapers, error, match", [
    ([0.0], [], ValueError, "at least two"),
    ([0.0, 0.0], [cs.ZV(1.0)], ValueError, "strictly increasing"),
    ([0.0, np.nan], [cs.ZV(1.0)], ValueError, "edges"),
    ([[0.0, 1.0]], [cs.ZV(1.0)], ValueError, "edges"),
    ([0.0, 1.0], [cs.ZV(1.0), cs.ZV(2.0)], ValueError, "one shaper per cell"),
    ([0.0, 1.0], cs.ZV(1.0), TypeError, "shapers"),
    ([0.0, 1.0], [3.0], TypeError, r"shapers\[0\]"),
    ([0.0, 1.0], "a", TypeError, "shapers"),
    ("ab", [cs.ZV(1.0)], TypeError, "edges"),
])
def test_bad_construction(edges, shapers, error, match):
    with pytest.raises(error, match=match):
        cs.ScheduledShaper(edges, shapers)


def test_bad_shape_arguments():
    sched = _sched()
    t = np.arange(10) * DT
    with pytest.raises(ValueError, match="schedule must have one value"):
        sched.shape(t, 1.0, np.ones(3))
    with pytest.raises(ValueError, match="inputs must have one value"):
        sched.shape(t, np.ones(3), 1.0)
    with pytest.raises(ValueError, match="uniform"):
        sched.shape([0.0, 0.01, 0.03], 1.0, 1.0)
    with pytest.raises(ValueError, match="not on the sample grid"):
        sched.shape(np.arange(10) * 0.003, 1.0, 1.0)
    with pytest.raises(TypeError, match="name"):
        cs.ScheduledShaper([0, 1], [cs.ZV(1.0)], name=3)


def test_json_round_trip_is_exact():
    sched = _sched()
    back = cs.ScheduledShaper.from_json(sched.to_json(indent=2))
    assert back.name == "s3"
    np.testing.assert_array_equal(back.edges, sched.edges)
    for a, b in zip(back.shapers, sched.shapers):
        np.testing.assert_array_equal(a.amplitudes, b.amplitudes)
        np.testing.assert_array_equal(a.times, b.times)
        assert a.name == b.name
    t = np.arange(300) * DT
    s = np.linspace(0.0, 2.5, 300)
    np.testing.assert_array_equal(back.shape(t, 1.0, s),
                                  sched.shape(t, 1.0, s))


def _document():
    return json.loads(_sched().to_json())


@pytest.mark.parametrize("change, match", [
    (lambda d: d.pop("edges"), "missing"),
    (lambda d: d.update(extra=1), "unknown"),
    (lambda d: d.update(format="x"), "'format'"),
    (lambda d: d.update(version=True), "'version'"),
    (lambda d: d.update(version=2), "'version'"),
    (lambda d: d.update(name=3), "'name'"),
    (lambda d: d.update(edges="abc"), "'edges'"),
    (lambda d: d.update(edges=[0, True, 2, 3]), "'edges'"),
    (lambda d: d.update(edges=[3, 2, 1, 0]), "strictly increasing"),
    (lambda d: d.update(edges=[0, 1]), "one shaper per cell"),
    (lambda d: d.update(shapers={}), "'shapers'"),
    (lambda d: d["shapers"].__setitem__(0, 5), r"'shapers'\[0\]"),
    (lambda d: d["shapers"][1].update(times=[0.0]), r"'shapers'\[1\]"),
    (lambda d: d["shapers"][2].update(format="control_shapers.Smoother"),
     r"'shapers'\[2\]"),
])
def test_from_json_refuses_bad_documents(change, match):
    document = _document()
    change(document)
    with pytest.raises(ValueError, match=match):
        cs.ScheduledShaper.from_json(json.dumps(document))


def test_from_json_refuses_non_json():
    with pytest.raises(TypeError, match="text must be a str"):
        cs.ScheduledShaper.from_json(3)
    for text in ("{", "[1, 2]"):
        with pytest.raises(ValueError, match="text"):
            cs.ScheduledShaper.from_json(text)
    with pytest.raises(ValueError, match="missing key"):
        cs.ScheduledShaper.from_json('{"edges": NaN}')
    document = json.loads(cs.ScheduledShaper([0, 1], [cs.ZV(1.0)]).to_json())
    text = json.dumps(document).replace('"edges": [0.0', '"edges": [NaN')
    with pytest.raises(ValueError, match="edges"):
        cs.ScheduledShaper.from_json(text)


@fuzz_settings(max_examples=60)
@given(st.recursive(
    st.one_of(st.none(), st.booleans(), st.floats(), st.integers(),
              st.text(max_size=5)),
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(st.sampled_from(
            ["format", "version", "name", "edges", "shapers", "amplitudes",
             "times", "design_poles", "x"]), children, max_size=6)),
    max_leaves=20))
def test_fuzz_from_json(document):
    try:
        text = json.dumps(document)
    except ValueError:
        return
    out = call(cs.ScheduledShaper.from_json, text,
               names=("text", "document", "'", "edges", "shapers"))
    if out.ok:
        assert isinstance(out.value, cs.ScheduledShaper)


@fuzz_settings(max_examples=60)
@given(bad_vectors(), st.one_of(any_kind(), st.just([cs.ZV(1.0)])),
       any_kind())
def test_fuzz_construction_and_cells(edges, shapers, s):
    out = call(cs.ScheduledShaper, edges, shapers,
               names=("edges", "shapers"))
    if out.ok:
        cells = call(out.value.cell, s, names="s")
        if cells.ok:
            assert np.all((0 <= cells.value)
                          & (cells.value < out.value.num_cells))


@fuzz_settings(max_examples=40)
@given(any_kind(), any_kind(), any_kind())
def test_fuzz_shape(timepts, inputs, schedule):
    out = call(_sched().shape, timepts, inputs, schedule,
               names=("timepts", "inputs", "schedule", "dt", "grid"))
    if out.ok:
        assert np.all(np.isfinite(out.value))


class _Box:
    """A kernel without impulses: the protocol a smoother offers (a
    duration and the taps of its FIR filter at a sample time)."""

    duration = 0.04

    def __init__(self, taps=None):
        self._taps = taps

    def taps(self, dt):
        if self._taps is not None:
            return self._taps
        n = int(round(self.duration / dt))
        return np.arange(1, n + 1), np.full(n, 1.0 / n)


def test_a_kernel_with_taps_is_a_cell():
    sched = cs.ScheduledShaper([0.0, 1.0, 2.0],
                               [cs.ZV(3.0).digitize(DT), _Box()])
    t = np.arange(100) * DT
    y = sched.shape(t, 1.0, 1.5)
    # The box's FIR: a ramp over 4 samples after one sample of delay.
    np.testing.assert_allclose(y[:6], [0.0, 0.25, 0.5, 0.75, 1.0, 1.0],
                               rtol=0, atol=1e-15)
    assert sched.duration == pytest.approx(cs.ZV(3.0).digitize(DT).duration)
    with pytest.raises(TypeError, match=r"shapers\[1\] has no to_json"):
        sched.to_json()
    assert "#define S_NCELLS 2" in sched.to_c(DT, name="s")


@pytest.mark.parametrize("taps", [
    (np.array([1.0, 2.0]), np.array([0.5, 0.5])),       # float delays
    (np.array([2, 1]), np.array([0.5, 0.5])),           # not increasing
    (np.array([-1, 1]), np.array([0.5, 0.5])),          # negative
    (np.array([1, 2]), np.array([0.5])),                # one short
    (np.array([], dtype=int), np.array([])),            # empty
    (np.array([1, 2]), np.array([np.nan, 0.5])),        # not finite
])
def test_bad_kernel_taps_are_refused(taps):
    sched = cs.ScheduledShaper([0.0, 1.0], [_Box(taps)])
    with pytest.raises(ValueError, match=r"shapers\[0\]\.taps"):
        sched.shape(np.arange(10) * DT, 1.0, 0.5)


def test_a_cell_needs_a_duration():
    box = _Box()
    box.duration = np.nan
    with pytest.raises(TypeError, match="finite duration"):
        cs.ScheduledShaper([0.0, 1.0], [box])


@fuzz_settings(max_examples=60)
@given(any_kind(), st.one_of(any_kind(), st.text(max_size=8)), any_kind())
def test_fuzz_exports_and_lookups(dt, name, s):
    sched = _sched()
    out = call(sched.to_c, dt, name=name, names=("dt", "name", "grid"))
    if out.ok:
        assert "_step(" in out.value
    out = call(sched.taps, dt, names=("dt", "grid"))
    if out.ok:
        assert len(out.value) == sched.num_cells
    out = call(sched.shaper_at, s, names="s")
    if out.ok:
        assert out.value in sched.shapers
    call(sched.to_json, indent=dt, names="indent")


def test_smoother_cell_round_trips_through_json():
    smoother = cs.Smoother.from_bspline([0.0, 1.0, 2.0, 1.0, 0.0], 0.2)
    sched = cs.ScheduledShaper([0.0, 1.0, 2.0],
                               [cs.ZV(20.0).digitize(0.01), smoother])
    back = cs.ScheduledShaper.from_json(sched.to_json())
    assert isinstance(back.shapers[1], cs.Smoother)
    assert back.shapers[1].allclose(smoother)
    t = np.arange(80) * 0.01
    s = np.where(t < 0.4, 0.5, 1.5)
    assert np.array_equal(back.shape(t, 1.0, s), sched.shape(t, 1.0, s))
