"""ScheduledStreamingShaper: bumpless switching, bit-identity with
ScheduledShaper.shape and with the C header, hostile inputs."""

import shutil

import numpy as np
import pytest
from clib import C99, build_and_run
from fuzzlib import any_kind, bad_scalars, call, fuzz_settings
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.deploy import ScheduledStreamingShaper

DT = 1e-3


def _sched():
    """Three cells of very different shapers (lengths 11 to 40 samples)."""
    shapers = [cs.ZVD.from_hz(45.0).digitize(DT),
               cs.ZV.from_hz(20.0).digitize(DT),
               cs.EI.from_hz(25.0).digitize(DT)]
    return cs.ScheduledShaper([0.0, 1.0, 2.0, 3.0], shapers, name="three")


def _reference(sched, u, s):
    """y[k] = sum_j du[j] S_{m_j}(k - j), written out: every increment
    shaped by the step response of the cell it arrived in."""
    n = u.size
    du = np.diff(np.concatenate([[0.0], u]))
    cells = sched.cell(s)
    y = np.zeros(n)
    for j in range(n):
        shaper = sched.shapers[int(cells[j])]
        k = np.arange(j, n)
        step = np.array([np.sum(shaper.amplitudes[shaper.times <= (kk - j)
                                                  * DT + 1e-12])
                         for kk in k])
        y[j:] += du[j] * step
    return y


def test_matches_the_written_out_law():
    rng = np.random.default_rng(3)
    u = np.cumsum(rng.normal(size=150))
    s = rng.uniform(-0.5, 3.5, size=150)
    sched = _sched()
    out = ScheduledStreamingShaper(sched, DT).process(u, s)
    np.testing.assert_allclose(out, _reference(sched, u, s), rtol=0,
                               atol=1e-9)


def test_one_cell_is_the_plain_shaper():
    shaper = cs.ZVD.from_hz(45.0).digitize(DT)
    sched = cs.ScheduledShaper([0.0, 1.0], [shaper])
    u = np.random.default_rng(1).normal(size=200)
    out = ScheduledStreamingShaper(sched, DT).process(u, 0.5)
    expected = cs.deploy.StreamingShaper(shaper, DT).process(u)
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)


@fuzz_settings(max_examples=40)
@given(st.lists(st.floats(-1.0, 4.0), min_size=1, max_size=120),
       st.floats(-5.0, 5.0), st.integers(0, 60))
def test_constant_command_never_steps(schedule, level, settle):
    """After the command has been constant for the longest delay, no
    switch of cell moves the output: it stays bit-for-bit constant."""
    sched = _sched()
    stream = ScheduledStreamingShaper(sched, DT)
    size = stream.buffer_size
    stream.process(np.full(size + settle, level), 0.5)
    y = [stream.step(level, s) for s in schedule]
    assert np.all(np.asarray(y) == y[0])
    assert y[0] == pytest.approx(level, abs=1e-12 * max(1.0, abs(level)))


@fuzz_settings(max_examples=40)
@given(st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(-1.0, 4.0)),
                min_size=1, max_size=150))
def test_monotone_command_stays_in_range_under_any_schedule(samples):
    """Positive shapers: a non-decreasing command from rest gives a
    non-decreasing output between 0 and the command, whatever the
    schedule (each increment is delivered by a positive shaper)."""
    steps = np.array([a for a, _ in samples])
    s = np.array([b for _, b in samples])
    u = np.cumsum(steps)
    y = ScheduledStreamingShaper(_sched(), DT).process(u, s)
    tol = 1e-12 * max(1.0, u[-1])
    assert np.all(np.diff(y) >= -tol)
    assert np.all(y >= -tol) and np.all(y <= u + tol)


def test_back_and_forth_can_overshoot_when_shortening():
    """The documented limit: an increment still delivered by a long
    shaper, overtaken by an opposite one in a short cell."""
    long_, short = cs.ZV(2 * np.pi / 0.2).digitize(DT), cs.Shaper([1], [0])
    sched = cs.ScheduledShaper([0.0, 1.0, 2.0], [long_, short])
    y = ScheduledStreamingShaper(sched, DT).process([1.0, 0.0], [0.5, 1.5])
    assert y[1] < 0.0


@fuzz_settings(max_examples=30)
@given(st.integers(2, 200), st.lists(st.integers(1, 50), max_size=8),
       st.integers(0, 2 ** 32 - 1))
def test_blocks_steps_and_shape_are_bit_identical(n, cuts, seed):
    rng = np.random.default_rng(seed)
    u = np.cumsum(rng.normal(size=n)) * 10.0 ** rng.integers(-3, 4)
    s = rng.uniform(-1.0, 4.0, size=n)
    sched = _sched()
    whole = sched.shape(np.arange(n) * DT, u, s)
    stream = ScheduledStreamingShaper(sched, DT)
    parts, start = [], 0
    for cut in cuts:
        stop = min(n, start + cut)
        parts.append(stream.process(u[start:stop], s[start:stop]))
        if stop < n:
            parts.append(np.array([stream.step(u[stop], s[stop])]))
            stop += 1
        start = stop
    parts.append(stream.process(u[start:], s[start:]))
    np.testing.assert_array_equal(np.concatenate(parts), whole)


def test_reset_and_attributes():
    stream = ScheduledStreamingShaper(_sched(), DT)
    first = stream.process(np.ones(50), 2.5)
    stream.reset()
    np.testing.assert_array_equal(stream.process(np.ones(50), 2.5), first)
    assert stream.dt == DT and stream.shaper.num_cells == 3
    assert stream.buffer_size == 41
    assert "3 cells" in repr(stream)


def test_errors():
    with pytest.raises(TypeError, match="shaper must be a ScheduledShaper"):
        ScheduledStreamingShaper(cs.ZV(1.0), DT)
    with pytest.raises(ValueError, match="not on the sample grid"):
        ScheduledStreamingShaper(cs.ScheduledShaper([0, 1], [cs.ZV(3.0)]), DT)
    stream = ScheduledStreamingShaper(_sched(), DT)
    with pytest.raises(ValueError, match="schedule must have one value"):
        stream.process(np.ones(3), np.ones(2))
    with pytest.raises(ValueError, match="s must be finite"):
        stream.step(1.0, np.nan)
    with pytest.raises(ValueError, match="inputs"):
        stream.process([1.0, np.inf], 0.5)


@fuzz_settings(max_examples=60)
@given(bad_scalars(), bad_scalars(), any_kind(), any_kind())
def test_fuzz_entry_points(u, s, block, schedule):
    stream = ScheduledStreamingShaper(_sched(), DT)
    out = call(stream.step, u, s, names=("u", "s"))
    if out.ok:
        assert np.isfinite(out.value)
    out = call(stream.process, block, schedule, names=("inputs", "schedule"))
    if out.ok:
        assert np.all(np.isfinite(out.value))
    call(ScheduledStreamingShaper, _sched(), u, names="dt")


# -- C header ----------------------------------------------------------------
CC = shutil.which("cc") or shutil.which("gcc")


def test_c_header_text():
    header = _sched().to_c(DT, name="crane")
    assert header.startswith("/* crane.h: scheduled input shaper three")
    assert "#define CRANE_NCELLS 3" in header
    assert "#define CRANE_BUFFER_SIZE 41L" in header
    assert ("static inline double crane_step(crane_state *state, double u, "
            "double s)") in header
    assert "volatile double product;" in header
    with pytest.raises(ValueError, match="name must be"):
        _sched().to_c(DT, name="double")


@pytest.mark.skipif(CC is None, reason="no C compiler (cc or gcc) on PATH")
@pytest.mark.parametrize("flags", [
    C99,
    ["-std=gnu11", "-O3", "-march=native"],
    ["-std=gnu99", "-O3", "-march=native", "-ffp-contract=fast"],
], ids=["c99-pedantic", "gnu11-O3-native", "fp-contract-fast"])
def test_c_header_compiles_and_matches_streaming(tmp_path, flags):
    sched = _sched()
    rng = np.random.default_rng(11)
    n = 400
    u = np.cumsum(rng.normal(size=n))
    u[200:260] = u[199]                 # a constant stretch over switches
    s = np.repeat(rng.uniform(-1.0, 4.0, size=n // 10), 10)
    out = build_and_run(CC, flags, sched.to_c(DT, name="cs_sched"),
                        "cs_sched", [u, s], tmp_path)
    expected = ScheduledStreamingShaper(sched, DT).process(u, s)
    # No product is fused into a multiply-add, whatever the flags.
    np.testing.assert_array_equal(out, expected)
