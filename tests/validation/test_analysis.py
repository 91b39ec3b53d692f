"""Monte Carlo robustness analysis and its plot."""

from concurrent.futures import ThreadPoolExecutor

import control as ct
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.validation import _table


def build(k):
    return cs.MechanicalSystem(1.0, 0.2, k, k)


@pytest.fixture
def plant():
    return cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                             vectorized=True)


def test_costs_match_closed_form(plant):
    shapers = [cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)]
    mc = cs.monte_carlo(plant, shapers, num=500, seed=3, method="random")
    assert mc.costs.shape == (2, 500) and mc.samples.shape == (500, 1)
    for row, shaper in zip(mc.costs, shapers):
        np.testing.assert_allclose(
            row, cs.residual_energy(plant, shaper, mc.samples), rtol=1e-10,
            atol=1e-15)
    np.testing.assert_allclose(mc.table, np.percentile(mc.costs,
                                                       [50, 90, 95, 99, 100],
                                                       axis=1).T)
    assert np.all((mc.samples >= 0.7) & (mc.samples <= 1.3))
    assert mc.percentile(100, "ZVD") < mc.percentile(100, "ZV")
    assert "ZVD" in str(mc) and "p95" in str(mc)
    # Aligned columns, within 79 characters for short labels.
    lines = str(mc).splitlines()
    assert len({len(line) for line in lines[1:]}) == 1
    assert max(map(len, lines)) <= 79
    assert lines[2].split()[1:] == [f"{v:.4e}" for v in [*mc.table[0],
                                                         mc.mean[0]]]


def test_chunks_and_executor_give_same_numbers(plant):
    shapers = [cs.ZV(1.0, 0.1), cs.EI(1.0, 0.1)]
    serial = cs.monte_carlo(plant, shapers, num=1000, seed=1)
    chunked = cs.monte_carlo(plant, shapers, num=1000, seed=1, chunksize=128)
    with ThreadPoolExecutor(4) as pool:
        threaded = cs.monte_carlo(plant, shapers, num=1000, seed=1,
                                  chunksize=128, executor=pool)
    np.testing.assert_allclose(chunked.costs, serial.costs, rtol=1e-12,
                               atol=1e-16)
    np.testing.assert_array_equal(threaded.costs, chunked.costs)
    assert not plant._model_cache          # memory is released per chunk


def test_seed_reproducible_and_sobol_converges(plant):
    a = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=256, seed=5)
    b = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=256, seed=5)
    np.testing.assert_array_equal(a.costs, b.costs)
    # The mean over a uniform box approaches the integral.
    grid = np.linspace(0.7, 1.3, 20001)
    exact = cs.residual_energy(plant, cs.ZV(1.0, 0.1), grid).mean()
    big = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=4096, seed=0)
    np.testing.assert_allclose(big.mean[0], exact, rtol=2e-3)


def test_gaussian_sampling():
    plant = cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                              distribution=cs.Gaussian(0.01),
                              vectorized=True)
    mc = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=4000, method="gaussian",
                        seed=2)
    # Gamma = 0.01 is a normal distribution with variance 0.005.
    np.testing.assert_allclose(mc.samples.std(), np.sqrt(0.005), rtol=0.05)
    uniform = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=4000, seed=2)
    assert mc.percentile(50) < uniform.percentile(50)


def test_non_vectorized_plant():
    plant = cs.UncertainPlant(build, {"k": (0.7, 1.3)})
    mc = cs.monte_carlo(plant, cs.ZV(1.0, 0.1), num=64, seed=0)
    assert mc.costs.shape == (1, 64)


@pytest.mark.parametrize("kind", ["ecdf", "hist"])
def test_plot(plant, kind):
    mc = cs.monte_carlo(plant, [cs.ZV(1.0, 0.1), cs.ZVD(1.0, 0.1)], num=256,
                        seed=0)
    cplt = mc.plot(kind=kind)
    assert isinstance(cplt, ct.ControlPlot)
    assert len(cplt.lines[0, 0]) == 2
    assert cplt.axes[0, 0].get_xlabel() == "Residual energy F [\u221aJ]"
    assert "Residual energy distribution of ZV, ZVD" in \
        cplt.figure._suptitle.get_text()
    if kind == "ecdf":
        y = cplt.lines[0, 0][0].get_ydata()
        assert y[-1] == 1.0
    cplt = cs.monte_carlo_plot(mc, title=False, label=["a", "b"])
    assert cplt.legend[0, 0] is not None


def test_errors(plant):
    with pytest.raises(TypeError, match="plant must be"):
        cs.monte_carlo(build(1.0), cs.ZV(1.0))
    with pytest.raises(TypeError, match="shapers must be"):
        cs.monte_carlo(plant, [1.0])
    with pytest.raises(ValueError, match="method must be one of"):
        cs.monte_carlo(plant, cs.ZV(1.0), method="lhs")
    with pytest.raises(ValueError, match="percentiles must be"):
        cs.monte_carlo(plant, cs.ZV(1.0), percentiles=(50, 101))
    with pytest.raises(ValueError, match="num must be >= 1"):
        cs.monte_carlo(plant, cs.ZV(1.0), num=0)
    with pytest.raises(TypeError, match="unexpected keyword"):
        cs.monte_carlo(plant, cs.ZV(1.0), samples=3)
    with pytest.raises(TypeError, match="executor must be"):
        cs.monte_carlo(plant, cs.ZV(1.0), executor=object())
    with pytest.raises(ValueError, match="needs a Gaussian"):
        cs.monte_carlo(plant, cs.ZV(1.0), method="gaussian")
    mc = cs.monte_carlo(plant, cs.ZV(1.0), num=16)
    with pytest.raises(ValueError, match="kind must be"):
        mc.plot(kind="box")
    with pytest.raises(TypeError, match="result must be"):
        cs.monte_carlo_plot(object())
    with pytest.raises(ValueError, match="shaper must be one of"):
        mc.percentile(50, "nope")


@pytest.mark.parametrize("kwargs, err, match", [
    (dict(seed="x"), TypeError, "seed must be None, an integer"),
    (dict(seed=-1), ValueError, "seed must be >= 0"),
    (dict(seed=1.5), TypeError, "seed must be"),
    (dict(seed=True), TypeError, "seed must be"),
    (dict(percentiles="ab"), TypeError, "percentiles must be numbers"),
    (dict(percentiles=[np.nan]), ValueError, "percentiles must be values"),
    (dict(percentiles=[]), ValueError, "percentiles must be values"),
    (dict(percentiles=[[50, "a"]]), TypeError, "percentiles must be"),
    (dict(method=["sobol"]), ValueError, "method must be one of"),
    (dict(chunksize=2.5), TypeError, "chunksize must be an integer"),
    (dict(chunksize=0), ValueError, "chunksize must be >= 1"),
    (dict(num=2.0), TypeError, "num must be an integer"),
    (dict(num=10 ** 12), ValueError, r"num=1000000000000 .* GiB"),
])
def test_bad_inputs_name_the_argument(plant, kwargs, err, match):
    kwargs = {"num": 8, **kwargs}
    with pytest.raises(err, match=match):
        cs.monte_carlo(plant, cs.ZV(1.0), **kwargs)


def test_seed_forms_accepted(plant):
    a = cs.monte_carlo(plant, cs.ZV(1.0), num=8, seed=np.int64(3))
    b = cs.monte_carlo(plant, cs.ZV(1.0), num=8,
                       seed=np.random.default_rng(3))
    np.testing.assert_array_equal(a.samples, b.samples)


# -- the text table: widths, blocks, headers, names --------------------------------


def _blocks(text):
    """The blocks of a printed table (after its title line), as lists of
    lines."""
    return [block.splitlines() for block in
            "\n".join(text.splitlines()[1:]).split("\n\n")]


def _check_table(mc):
    """Within 79 columns, each block aligned, each cost and mean printed
    in .4e (fewer digits only for a 3-digit exponent) under the right
    header, every shaper's name on its rows."""
    text = str(mc)
    assert max(map(len, text.splitlines())) <= 79
    headers = _table.percentile_headers(mc.percentiles, 10) + ["mean"]
    values = np.column_stack([mc.table, mc.mean])
    seen = []
    for block in _blocks(text):
        assert len({len(line) for line in block}) == 1
        assert len(block) == 1 + len(mc.labels)
        names = block[0].split()[1:]
        seen += names
        # The costs are each row's last tokens; the names' column is
        # what is left of the line before them and the two spaces.
        rows = [line.split()[-len(names):] for line in block[1:]]
        widths = [max(len(h), *(len(r[i]) for r in rows))
                  for i, h in enumerate(names)]
        width = len(block[0]) - sum(w + 1 for w in widths) - 1
        assert block[0][width:width + 2] == "  "
        for label, line in zip(mc.labels, block[1:]):
            shown = line[:width].rstrip()
            clean = "".join(c if c.isprintable() else " " for c in label)
            assert shown == clean.rstrip() or (
                shown.endswith("...") and clean.startswith(shown[:-3]))
        for r, line in enumerate(block[1:]):
            cells = line[width:].split()
            assert len(cells) == len(names)
            for head, cell in zip(names, cells):
                value = values[r, len(seen) - len(names) + names.index(head)]
                if 1e-99 < abs(value) < 1e99 or value == 0:
                    assert cell == f"{value:.4e}"
                else:
                    assert float(cell) == pytest.approx(value, rel=5e-4)
    assert seen == headers


def _result(labels, costs, levels):
    costs = np.asarray(costs, dtype=float)
    return cs.MonteCarloResult(
        np.zeros((costs.shape[1], 1)), ["k"], [cs.Shaper([1.0], [0.0])]
        * len(labels), labels, costs, levels, "sobol", 0.0)


@given(labels=st.lists(st.one_of(st.text(max_size=60), st.sampled_from(
           ["", "ZV", "\u6f22\u5b57\u2026", "a\nb", "x" * 100])),
           min_size=1, max_size=5),
       levels=st.lists(st.one_of(st.floats(0.0, 100.0), st.sampled_from(
           [50.0, 50.00001, 12.345678, 1e-5, 100 / 3, 99.9999])),
           min_size=1, max_size=14),
       scale=st.sampled_from([0.0, 1e-300, 1e-9, 1.0, 1e7, 1e300]),
       seed=st.integers(0, 3))
@settings(max_examples=60, deadline=None, derandomize=True, database=None)
def test_hostile_monte_carlo_tables_fit_79_columns(labels, levels, scale,
                                                   seed):
    # Any labels (long, empty, unicode, control characters), up to 14
    # percentile levels (near-equal ones too) and costs from 0 to 1e300:
    # the table wraps into aligned blocks within 79 columns, with
    # headers that tell distinct levels apart.
    costs = scale * np.random.default_rng(seed).random((len(labels), 7))
    mc = _result(labels, costs, levels)
    _check_table(mc)
    headers = _table.percentile_headers(mc.percentiles, 10)
    for a, qa in zip(headers, mc.percentiles):
        for b, qb in zip(headers, mc.percentiles):
            assert (a == b) == (qa == qb)
            # Six significant digits for a level long to write (more
            # only to tell two apart): one digit and 'p' on more.
            assert len(a) <= max(10, len(f"p{qa:.6g}"))


def test_monte_carlo_table_of_the_attack():
    # A TwoHumpEI with the default percentiles; six levels of which two
    # are 1e-5 apart; more columns than fit (blocks); repeated names.
    plant = cs.UncertainPlant(lambda k: cs.MechanicalSystem(1.0, 0.02, k, k),
                              {"k": (0.7, 1.3)})
    mc = cs.monte_carlo(plant, [cs.TwoHumpEI(1.0, 0.02)], num=16, seed=0)
    lines = str(mc).splitlines()
    assert max(map(len, lines)) <= 79 and lines[2].startswith("TwoHumpEI ")
    _check_table(mc)
    many = cs.monte_carlo(plant, [cs.ZV(1.0, 0.02), cs.ZV(1.0, 0.02)],
                          num=16, seed=0,
                          percentiles=(0, 1e-5, 12.345678, 50, 50.00001,
                                       99.9999, 100))
    _check_table(many)
    blocks = _blocks(str(many))
    assert len(blocks) == 2
    assert blocks[0][0].split() == ["shaper", "p0", "p1e-05",
                                    "p12.345678", "p50", "p50.00001",
                                    "p99.9999"]
    assert blocks[1][0].split() == ["shaper", "p100", "mean"]
    assert [line.split()[0] for line in blocks[1][1:]] == ["ZV", "ZV"]
    assert blocks[1][2].split()[1] == "(2)"
    assert many.labels == ["ZV", "ZV (2)"]


def test_table_helpers():
    assert _table.unique_names(["ZV", "ZV", "ZV (2)", "", "", "ZV"]) == [
        "ZV", "ZV (2)", "ZV (2) (2)", "", " (2)", "ZV (3)"]
    assert _table.fit("abcdef", 6) == "abcdef"
    assert _table.fit("abcdefg", 6) == "abc..."
    assert _table.fit("a\nb", 6) == "a b"
    assert [_table.number(v, 8, 4) for v in (1e7, 1e-9, 0.0, 2.5, 999.0)] \
        == ["1e7", "1e-9", "0.0000", "2.5000", "999.0000"]
    assert _table.number(1e-100, 10, digits=5, style="e") == "1.000e-100"
    assert _table.percentile_headers([50, 50.00001]) == ["p50", "p50.00001"]
    assert _table.percentile_headers([100 / 3]) == ["p33.3333"]
    assert _table.percentile_headers([50, 50 + 1e-12]) == [
        "p50", "p50.000000000001"]
