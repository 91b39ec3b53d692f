"""Monte Carlo robustness analysis and its plot."""

from concurrent.futures import ThreadPoolExecutor

import control as ct
import numpy as np
import pytest

import control_shapers as cs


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
