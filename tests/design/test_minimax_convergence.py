"""Convergence of the minimax designer on several impulse counts and
several modes, what limits a design that does not converge, and the
validation of its options and defaults.

Worst cases are judged independently of the designer's own check: by
``residual_energy`` on a dense grid of the box."""

import warnings

import control as ct
import numpy as np
import pytest
from example_plants import W, Z

import control_shapers as cs
from control_shapers.exceptions import ConvergenceWarning


def dense_worst(plant, shaper, num=4001):
    """Largest residual energy on a dense grid (no polishing)."""
    ps = np.linspace(plant.lower[0], plant.upper[0], num)
    return float(np.max(cs.residual_energy(plant, shaper, ps[:, None])))


def design_quietly(plant, **kwargs):
    """A design that must not warn."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", ConvergenceWarning)
        return cs.minimax_design(plant, **kwargs)


@pytest.mark.parametrize("k", range(2, 9))
def test_example_a_converges_for_every_impulse_count(example_a, k):
    result = design_quietly(example_a, num_impulses=k)
    assert result.success
    assert result.limited_by is None
    dense = dense_worst(example_a, result.shaper)
    # The certified worst case is the box's, never below a dense grid's.
    assert dense <= result.max_cost * (1 + 1e-9)
    assert result.max_cost <= dense * (1 + 1e-4)
    assert result.grid_max_cost <= result.max_cost * (1 + 1e-12)
    # Converged: the grid represents the box to the refinement tolerance.
    assert result.max_cost <= result.grid_max_cost * (1 + 1e-5) + 1e-15


def test_more_impulses_give_smaller_worst_residual(example_a):
    costs = [design_quietly(example_a, num_impulses=k).max_cost
             for k in (3, 5, 7)]
    assert costs[0] > costs[1] > costs[2]


@pytest.mark.slow
def test_two_modes_seven_impulses_converge(two_mode_plant):
    result = design_quietly(two_mode_plant, num_impulses=7)
    assert result.success and result.limited_by is None
    dense = dense_worst(two_mode_plant, result.shaper)
    assert dense <= result.max_cost * (1 + 1e-9)
    assert result.max_cost <= dense * (1 + 1e-4)
    assert result.max_cost < 0.5 * dense_worst(two_mode_plant,
                                               result.initial)


@pytest.mark.slow
def test_two_modes_nine_impulses_start_positive_within_the_bound(
        two_mode_plant):
    # k - 1 = 8 = 2 modes x multiplicity 4: no positive multi-mode filter
    # with 9 impulses fits the duration bound, and the start is another
    # positive 9-impulse filter within it (named in start).
    result = design_quietly(two_mode_plant, num_impulses=9)
    assert result.initial.duration <= result.bounds["max_duration"] * (
        1 + 1e-12)
    assert result.start == result.initial.name
    assert result.success
    assert len(result.initial) == 9
    assert np.all(result.initial.amplitudes >= 0)
    assert result.max_cost < 0.5 * dense_worst(two_mode_plant,
                                               result.initial)


@pytest.mark.slow
def test_two_modes_beat_the_ei_cascade(two_mode_plant):
    cascade = cs.EI(2.0, 0.02) * cs.EI(7.0, 0.05)
    result = design_quietly(two_mode_plant, num_impulses=7,
                            max_duration=1.25 * cascade.duration)
    assert result.success
    assert result.shaper.duration <= 1.25 * cascade.duration * (1 + 1e-12)
    assert dense_worst(two_mode_plant, result.shaper) < \
        dense_worst(two_mode_plant, cascade)


@pytest.mark.slow
def test_two_modes_from_a_transfer_function_builder_converge():
    def build(p):
        w = W * p
        return (ct.tf([w[0] ** 2], [1, 2 * Z[0] * w[0], w[0] ** 2])
                * ct.tf([w[1] ** 2], [1, 2 * Z[1] * w[1], w[1] ** 2]))
    plant = cs.UncertainPlant(build, {"p": (0.8, 1.2)}, nominal={"p": 1.0})
    result = design_quietly(plant, num_impulses=5, grid=21)
    assert result.success and result.limited_by is None


def test_iteration_limit_is_reported(example_a):
    with pytest.warns(ConvergenceWarning, match="iteration limit"):
        result = cs.minimax_design(example_a, num_impulses=5, maxiter=1)
    assert not result.success
    assert result.limited_by == "iteration limit"
    assert "iteration limit" in result.message


def test_refinement_budget_is_reported(example_a):
    with pytest.warns(ConvergenceWarning, match="refinement budget"):
        result = cs.minimax_design(example_a, num_impulses=4, grid=3,
                                   max_refinements=0)
    assert not result.success
    assert result.limited_by == "refinement budget"
    # Still certified over the box, worse than the grid's maximum.
    assert result.max_cost > result.grid_max_cost


def test_no_refinement_still_certifies_max_cost(example_a):
    result = cs.minimax_design(example_a, num_impulses=3, grid=5,
                               refine=False)
    assert result.refinements == 0
    assert result.grid_max_cost == pytest.approx(result.costs.max())
    dense = dense_worst(example_a, result.shaper)
    assert dense <= result.max_cost * (1 + 1e-9)
    assert result.max_cost >= result.grid_max_cost


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(tol=-1.0), ValueError, "tol"),
    (dict(tol=0.0), ValueError, "tol"),
    (dict(tol=float("nan")), ValueError, "tol"),
    (dict(tol="1e-8"), TypeError, "tol"),
    (dict(maxiter=0), ValueError, "maxiter"),
    (dict(maxiter=2.5), TypeError, "maxiter"),
    (dict(max_refinements=-1), ValueError, "max_refinements"),
    (dict(grid=0), ValueError, "grid"),
    (dict(grid=1.5), TypeError, "grid"),
    (dict(max_duration=-1.0), ValueError, "max_duration"),
])
def test_bad_options_are_refused(example_a, kwargs, error, match):
    with pytest.raises(error, match=match):
        cs.minimax_design(example_a, num_impulses=3, **kwargs)


@pytest.mark.parametrize("key, value, error", [
    ("check_grid", 1, ValueError),
    ("check_grid", 2.5, TypeError),
    ("grid", 0, ValueError),
    ("grid", "many", TypeError),
    ("duration_factor", 0.5, ValueError),
    ("duration_factor", float("nan"), ValueError),
])
def test_bad_defaults_are_refused_when_used(example_a, key, value, error):
    ct.set_defaults("shapers", **{key: value})
    with pytest.raises(error, match=key):
        cs.minimax_design(example_a, num_impulses=3)


class _CountingDefaults(dict):
    """ct.config.defaults that counts the reads of each shapers.* key."""

    def __init__(self, *args):
        super().__init__(*args)
        self.reads = {}

    def __getitem__(self, key):
        self.reads[key] = self.reads.get(key, 0) + 1
        return super().__getitem__(key)


def test_defaults_are_read_once_per_design(example_a, monkeypatch):
    counting = _CountingDefaults(ct.config.defaults)
    monkeypatch.setattr(ct.config, "defaults", counting)
    cs.minimax_design(example_a, num_impulses=3)
    shapers = {k: n for k, n in counting.reads.items()
               if k.startswith("shapers.")}
    assert shapers, "the design reads its defaults"
    assert all(n == 1 for n in shapers.values()), shapers


def test_worst_case_refuses_a_nan_cost(example_a):
    def cost(params):
        out = np.ones(params.shape[0])
        out[params[:, 0] > 1.2] = np.nan
        return out
    with pytest.raises(ValueError, match="cost"):
        cs.worst_case(example_a, cost)


def test_worst_case_refuses_a_wrong_size_cost(example_a):
    with pytest.raises(ValueError, match="cost"):
        cs.worst_case(example_a, lambda params: np.ones(3))


def test_worst_case_refuses_a_coarse_check(example_a):
    with pytest.raises(ValueError, match="num"):
        cs.worst_case(example_a, lambda p: p[:, 0], num=1)


def test_worst_residual_of_a_fixed_plant():
    plant = cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0)
    zvd = cs.ZVD(1.0, 0.1)
    value, params = cs.worst_residual(plant, zvd)
    assert value == pytest.approx(float(cs.residual_energy(plant, zvd)),
                                  rel=1e-12, abs=1e-15)
    assert params.size == 0


def test_worst_residual_refuses_other_types():
    with pytest.raises(TypeError, match="plant"):
        cs.worst_residual("plant", cs.ZV(1.0))
