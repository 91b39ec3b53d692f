"""Attacks on copies: pickle and deepcopy round trips (what every worker
process receives) keep the read-only arrays read-only, a copy designs the
same, results compare with their copies, and a Gaussian cannot be changed
behind the plant that uses it."""

import copy
import pickle

import control as ct
import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.deploy import StreamingShaper


def stiffness_plant(k):
    """Module level: an UncertainPlant built from it pickles."""
    return cs.MechanicalSystem(1.0, 0.02, k, 1.0)


def _uncertain(distribution=None):
    return cs.UncertainPlant(stiffness_plant, {"k": (3.0, 5.0)},
                             distribution=distribution)


def _two_mass():
    return cs.MechanicalSystem(np.eye(2), 0.01 * np.eye(2),
                               [[2.0, -1.0], [-1.0, 2.0]], [1.0, 0.0],
                               virtual_spring=0.0)


def _engine():
    engine = cs.ResidualEngine(_uncertain(cs.Gaussian(0.1)),
                               {"k": np.linspace(3.0, 5.0, 4)})
    zv = cs.ZV(2.0)
    engine.energy_squared(zv.amplitudes, zv.times)     # fills the caches
    return engine


OBJECTS = {
    "MechanicalSystem": _two_mass,
    "UncertainPlant": lambda: _uncertain(cs.Gaussian(0.2, mean={"k": 4.0})),
    "ResidualEngine": _engine,
    "IntegrationEngine": lambda: cs.IntegrationEngine(_two_mass()),
    "BangBang": lambda: cs.BangBang([0.5, 1.0], 1.5),
    "StreamingShaper": lambda: StreamingShaper(cs.ZV(10.0).digitize(1e-3),
                                               1e-3),
    "Gaussian": lambda: cs.Gaussian([[0.2, 0.01], [0.01, 0.3]]),
    "Shaper": lambda: cs.ZVD(3.0, 0.05),
}


def _arrays(obj, path="", seen=None, out=None):
    """Every array reachable through the package's objects, by path, and
    whether it is writeable."""
    seen = set() if seen is None else seen
    out = {} if out is None else out
    if id(obj) in seen:
        return out
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        out[path] = obj.flags.writeable
        return out
    if isinstance(obj, dict):
        items = list(obj.items())
    elif isinstance(obj, (list, tuple)):
        items = list(enumerate(obj))
    elif type(obj).__module__.startswith("control_shapers"):
        items = list(getattr(obj, "__dict__", {}).items()) + [
            (name, getattr(obj, name)) for name in
            getattr(type(obj), "__slots__", ()) if hasattr(obj, name)]
    else:
        return out
    for key, value in items:
        _arrays(value, f"{path}.{key}", seen, out)
    return out


COPIES = {"pickle": lambda o: pickle.loads(pickle.dumps(o)),
          "deepcopy": copy.deepcopy, "copy": copy.copy}


@pytest.mark.parametrize("how", sorted(COPIES))
@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_copies_keep_read_only_arrays_read_only(name, how):
    original = OBJECTS[name]()
    before = _arrays(original)
    assert not all(before.values())     # something to keep read-only
    after = _arrays(COPIES[how](original))
    # Every read-only array is there and read-only in the copy.
    opened = {path for path, writeable in before.items()
              if not writeable and after.get(path) is not False}
    assert not opened


def test_a_copied_plant_designs_the_same():
    plant = _uncertain(cs.Gaussian(0.2))
    shaper = cs.ZVD(2.0, 0.01)
    params = {"k": np.linspace(3.0, 5.0, 7)}
    energy = cs.residual_energy(plant, shaper, params)
    for how in ("pickle", "deepcopy"):
        twin = COPIES[how](plant)
        np.testing.assert_array_equal(
            cs.residual_energy(twin, shaper, params), energy)
        assert twin.distribution.covariance == plant.distribution.covariance


def test_gaussian_is_copied_at_construction():
    mean = {"k": 4.0}
    covariance = np.array([0.5])
    weight = cs.Gaussian(covariance, mean=mean)
    plant = _uncertain(weight)
    samples = {"k": np.linspace(3.0, 5.0, 5)}
    expected = np.exp(-(samples["k"] - 4.0) ** 2 / 0.5)     # Eq. 17
    mean["k"] = 3.0
    covariance[0] = 100.0
    assert weight.mean["k"] == 4.0 and float(weight.covariance[0]) == 0.5
    with pytest.raises(TypeError):
        weight.mean["k"] = 3.0
    with pytest.raises(ValueError):
        weight.covariance[0] = 1.0
    with pytest.raises(AttributeError):
        weight.covariance = np.array([1.0])
    assert plant.distribution.mean == {"k": 4.0}
    np.testing.assert_allclose(plant.weights(samples), expected,
                               rtol=1e-12)


def test_gaussian_mean_values_are_checked():
    with pytest.raises(ValueError, match=r"mean\['k'\] must be finite"):
        cs.Gaussian(0.1, mean={"k": float("nan")})
    with pytest.raises(TypeError, match=r"mean\['k'\] must be a real"):
        cs.Gaussian(0.1, mean={"k": "4"})


def _tolerance_result():
    return cs.tolerance_design(ct.tf([4], [1, 0.4, 4]), vtol=0.05)


def test_design_results_pickle_and_compare():
    result = _tolerance_result()
    for how in ("pickle", "deepcopy", "copy"):
        twin = COPIES[how](result)
        assert twin == result and not (twin != result)
        assert twin.shaper == result.shaper
    other = copy.deepcopy(result)
    other["max_cost"] = result.max_cost * 2
    assert other != result
    other = copy.deepcopy(result)
    other.worst_vibration = np.append(result.worst_vibration, 0.0)
    assert other != result
    assert result != {"shaper": result.shaper}
    # NaN fields equal their copies.
    nan = copy.deepcopy(result)
    nan["max_cost"] = float("nan")
    nan["worst_vibration"] = np.full_like(result.worst_vibration, np.nan)
    assert nan == copy.deepcopy(nan)


def state_space_plant(k):
    return stiffness_plant(k).to_ss()


def test_selection_arguments_are_copied_at_construction():
    band = [1.0, 3.0]
    plant = cs.UncertainPlant(state_space_plant, {"k": (3.0, 5.0)},
                              omega_band=band)
    band[0], band[1] = 5.0, 6.0     # no mode of the box in there
    fresh = cs.UncertainPlant(state_space_plant, {"k": (3.0, 5.0)},
                              omega_band=(1.0, 3.0))
    shaper, params = cs.ZV(2.0), {"k": np.linspace(3.0, 5.0, 5)}
    for copied in (plant, plant.with_nominal({"k": 4.0})):
        energy = cs.residual_energy(copied, shaper, params)
        np.testing.assert_array_equal(
            energy, cs.residual_energy(fresh, shaper, params))
        assert np.all(energy > 0)


def _data_objects():
    """One of every data object, by name."""
    plant = _uncertain()
    shapers = [cs.ZV(2.0), cs.ZVD(2.0, 0.01)]
    return {
        "ResidualResponse": cs.residual_response(shapers, plant, num=9),
        "ResidualVibrationResponse": cs.residual_vibration_response(
            shapers, 2.0, 0.01, omega_num=50),
        "ShapedResponse": cs.shaped_response(stiffness_plant(4.0),
                                             shapers[1]),
        "ProfileResponse": cs.profile_response(
            [cs.BangBang([0.5, 1.0], 1.5), shapers[0]]),
        "MonteCarloResult": cs.monte_carlo(plant, shapers, num=64, seed=1),
    }


DATA = _data_objects()


@pytest.mark.parametrize("how", sorted(COPIES))
@pytest.mark.parametrize("name", sorted(DATA))
def test_data_objects_compare_with_their_copies(name, how):
    original = DATA[name]
    twin = COPIES[how](original)
    assert twin == original and not (twin != original)
    assert original == original
    assert original != "something else" and original != object()
    with pytest.raises(TypeError):
        hash(original)


def _replaced(obj, change):
    """A deep copy of `obj` with its first float array (an attribute, or
    the first item of a list attribute) replaced by ``change(array)``."""
    twin = copy.deepcopy(obj)
    for key, value in vars(twin).items():
        holder, index = vars(twin), key
        if isinstance(value, list) and value:
            holder, index, value = value, 0, value[0]
        if isinstance(value, np.ndarray) and value.size and \
                value.dtype.kind == "f":
            holder[index] = change(value)
            return twin
    raise AssertionError("no float array")


def _bumped(array):
    out = np.array(array)
    out.reshape(-1)[-1] += 1.0
    return out


@pytest.mark.parametrize("name", sorted(DATA))
def test_data_objects_differ_when_a_field_does(name):
    original = DATA[name]
    for change in (_bumped, lambda a: np.append(a, 0.0),
                   lambda a: a.tolist(),
                   lambda a: np.full_like(a, np.nan)):
        other = _replaced(original, change)
        assert other != original and not (other == original)
    # NaN in the same place is equal.
    nan = _replaced(original, lambda a: np.full_like(a, np.nan))
    assert nan == copy.deepcopy(nan) and nan == pickle.loads(pickle.dumps(nan))


def test_data_objects_of_another_type_differ():
    # Two types with the same fields are still different objects.
    response = DATA["ResidualVibrationResponse"]
    assert response != DATA["ResidualResponse"]
    shaped = DATA["ShapedResponse"]
    plain = ct.forced_response(stiffness_plant(4.0).to_ss(), shaped.time,
                               shaped.inputs)
    assert shaped != plain


@settings(max_examples=40, deadline=None)
@given(values=hnp.arrays(np.float64, hnp.array_shapes(max_dims=2),
                         elements=st.floats(allow_nan=True,
                                            allow_infinity=True)))
def test_any_values_compare_with_their_copies(values):
    # NaN, infinities, signed zeros and empty arrays in a data object.
    response = copy.deepcopy(DATA["ResidualVibrationResponse"])
    response.values = values
    for how in ("pickle", "deepcopy"):
        assert COPIES[how](response) == response
    other = copy.deepcopy(response)
    other.values = np.append(values, 1.0)
    assert other != response
