"""The fast paths give the numbers of the general ones, and guard inputs.

Every fast path is checked against an
independent or general computation: the step-contracted terminal state
against the per-step Jacobian path and matrix exponentials, the
rigid-column split against the scalar kernel, batch builds of a plain
builder against per-sample builds, the per-point cache by counting the
builder's calls, the blocked residual vibration against the phasor
formula.  Also the memory and time guards.
No test asserts on time.
"""

import concurrent.futures
import warnings

import control as ct
import numpy as np
import pytest
from reference import expm_state

import control_shapers as cs
from control_shapers import paper
from control_shapers.plants import _box
from control_shapers.residual import _kernels
from control_shapers.residual.engine import ResidualEngine
from control_shapers.shapers import _vibration
from control_shapers.validation import sweep

STEPS = ([0.4, -0.3, 0.9, 0.2], [0.0, 1.3, 2.9, 4.1])


def three_masses(c=0.1, g=0.0):
    """Three masses in a chain; `g` adds a non-classical damper."""
    K = np.array([[2.0, -1.0, 0.0], [-1.0, 2.0, -1.0], [0.0, -1.0, 1.0]])
    C = c * K
    C[0, 0] += g
    return cs.MechanicalSystem(np.diag([1.0, 2.0, 1.5]), C, K, [1.0, 0, 0])


PLANTS = {
    "one mode": lambda: cs.MechanicalSystem([1.0, 2.0], 0.3, [1.0, 3.0],
                                            1.0),
    "rigid + flexible": lambda: paper.floating_oscillator(),
    "three masses": three_masses,
    "non-classical": lambda: three_masses(g=0.4),
    "state space": lambda: ct.tf([2.0, 1.0], [1.0, 0.4, 2.0, 0.3]),
    "defective": lambda: ct.ss([[-1.0, 1.0], [0.0, -1.0]], [[0.0], [1.0]],
                               [[1.0, 0.0]], 0.0),
}


def engine_of(make):
    plant = make()
    if isinstance(plant, cs.UncertainPlant):
        return ResidualEngine(plant, plant.grid(5))
    if isinstance(plant, ct.LTI):
        # The output energy: every mode counts (the default weight needs
        # a lightly damped mode).
        return ResidualEngine(plant, Q="output")
    return ResidualEngine(plant)


# -- terminal state: contracted path ---------------------------------------------
@pytest.mark.parametrize("name", list(PLANTS))
@pytest.mark.parametrize("t_final", [None, 6.0])
def test_contracted_state_equals_jacobian_path_and_expm(name, t_final):
    engine = engine_of(PLANTS[name])
    fast = engine.state(*STEPS, t_final)
    general = engine.state(*STEPS, t_final, jacobian=True)[0]
    np.testing.assert_allclose(fast, general, rtol=1e-12,
                               atol=1e-13 * np.abs(general).max())
    tf = STEPS[1][-1] if t_final is None else t_final
    for s in range(engine.nsamples):
        ref = expm_state(engine.A[s], engine.B[s], *STEPS, tf)
        np.testing.assert_allclose(fast[s], ref, rtol=1e-10,
                                   atol=1e-10 * np.abs(ref).max())


def test_paths_of_the_fixtures_are_the_intended_ones():
    assert engine_of(PLANTS["rigid + flexible"])._so_rigid.tolist() == [
        False, True]
    assert (engine_of(PLANTS["three masses"]).paths == "second_order").all()
    assert set(engine_of(PLANTS["non-classical"]).paths) == {"modal"}
    assert set(engine_of(PLANTS["defective"]).paths) == {"expm"}


def test_rigid_columns_equal_the_scalar_kernel():
    engine = engine_of(PLANTS["rigid + flexible"])
    tau = np.array([0.0, 0.7, 2.5, 9.0])
    split = engine._so_modal(tau)
    whole = _kernels.mode_responses(engine._so_w2[:, np.newaxis, :],
                                    engine._so_c[:, np.newaxis, :],
                                    tau[np.newaxis, :, np.newaxis])
    for a, b in zip(split, whole):
        np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("w2, c", [(0.0, 0.0), (0.0, 0.5), (1.0, 0.2),
                                   (4.0, 5.0), (1.0, 2.0), (-1.0, 0.3)])
def test_zero_delay_is_exact(w2, c):
    g, h, hp = _kernels.mode_responses(w2, c, 0.0)
    assert (float(g), float(h), float(hp)) == (0.0, 0.0, 1.0)


def test_zero_delays_of_every_path_give_B_exactly():
    for name in PLANTS:
        engine = engine_of(PLANTS[name])
        gamma, expb = engine._gamma(np.array([1.5, 0.0]))
        assert np.all(gamma[:, 1] == 0.0)
        np.testing.assert_array_equal(expb[:, 1], engine.B)


# -- engine inputs ---------------------------------------------
def test_engine_refuses_nan_and_future_steps():
    engine = ResidualEngine(cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0))
    with pytest.raises(ValueError, match="amplitudes must be finite"):
        engine.state([0.5, np.nan], [0.0, 1.0])
    with pytest.raises(ValueError, match="times must be finite"):
        engine.state([0.5, 0.5], [0.0, np.inf])
    with pytest.raises(ValueError, match="times must end with their largest"):
        engine.state([0.5, 0.5], [2.0, 1.0])
    with pytest.raises(ValueError, match="t_final must be >= every step"):
        engine.state([0.5, 0.5], [0.0, 3.0], 2.0)
    with pytest.raises(ValueError, match="t_final must be finite"):
        engine.state([0.5, 0.5], [0.0, 1.0], np.nan)
    with pytest.raises(TypeError, match="times must be an array of real"):
        engine.state([0.5, 0.5], ["0", "1"])


def test_unsorted_steps_with_a_final_time_superpose():
    engine = ResidualEngine(cs.MechanicalSystem(1.0, 0.2, 1.0, 1.0))
    a = engine.state([0.2, 0.5, 0.3], [2.0, 0.0, 1.0], 3.0)
    b = engine.state([0.5, 0.3, 0.2], [0.0, 1.0, 2.0], 3.0)
    np.testing.assert_allclose(a, b, rtol=1e-14, atol=1e-16)


# -- plain builders ---------------------------------------------
def smd(vectorized=False, build=None):
    build = build or (lambda k: cs.MechanicalSystem(1.0, 0.2, k, k))
    return cs.UncertainPlant(build, {"k": (0.7, 1.3)}, nominal={"k": 1.0},
                             vectorized=vectorized)


def test_plain_builder_batches_after_a_probe():
    plain, vect = smd(), smd(vectorized=True)
    k = np.linspace(0.7, 1.3, 1000)
    zv = cs.ZV(1.0, 0.1)
    np.testing.assert_array_equal(cs.residual_energy(plain, zv, k),
                                  cs.residual_energy(vect, zv, k))
    assert plain.batch_build is True
    # One batch call and three per-sample checks, not 1000 calls.
    assert plain.build_calls == 4
    cs.residual_energy(plain, zv, k + 0.0001)
    assert plain.build_calls == 4 + 1 + 2


def test_scalar_builder_falls_back_and_gives_the_same_numbers():
    def scalar_only(k):
        return cs.MechanicalSystem(1.0, 0.2, float(k), float(k))

    def disagreeing(k):
        # Accepts arrays but couples the samples: must not be batched.
        k = np.asarray(k, dtype=float)
        return cs.MechanicalSystem(1.0, 0.2, k + 0 * np.mean(k) ** 2
                                   + (k.size > 1) * 1e-3, k)
    k = np.linspace(0.7, 1.3, 7)
    zv = cs.ZV(1.0, 0.1)
    ref = cs.residual_energy(smd(vectorized=True), zv, k)
    for build in (scalar_only, disagreeing):
        plant = smd(build=build)
        F = cs.residual_energy(plant, zv, k)
        assert plant.batch_build is False
        if build is scalar_only:
            np.testing.assert_array_equal(F, ref)
        else:
            np.testing.assert_allclose(F, ref, rtol=1e-12, atol=1e-15)


def test_per_point_cache_builds_every_point_once():
    def closed_loop(k):
        # A python-control model: not batchable.
        return ct.ss(cs.MechanicalSystem(1.0, 0.2, float(k), float(k))
                     .to_ss())
    plant = smd(build=closed_loop)
    engine = ResidualEngine(plant, plant.grid(5))
    # One failed batch probe (float() of an array), then 5 points.
    assert plant.build_calls == 1 + 5 and plant.batch_build is False
    ResidualEngine(plant, plant.grid(9))          # 5 of its 9 points known
    assert plant.build_calls == 6 + 4
    for q in (0.71, 0.72, 0.71):                  # single points, one repeat
        ResidualEngine(plant, [[q]])
    assert plant.build_calls == 12
    ResidualEngine(plant, plant.grid(5))          # still cached
    assert plant.build_calls == 12
    F = engine.residual_energy(*STEPS)
    ref = [cs.residual_energy(closed_loop(k), cs.Shaper(*STEPS))
           for k in plant.grid(5)[:, 0]]
    np.testing.assert_allclose(F, ref, rtol=1e-12, atol=1e-15)


def test_design_results_equal_for_plain_and_vectorized_builders():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain, vect = smd(), smd(vectorized=True)
        a = cs.minimax_design(plain, grid=11)
        b = cs.minimax_design(vect, grid=11)
    np.testing.assert_allclose(a.shaper.times, b.shaper.times, rtol=1e-9)
    assert plain.build_calls < 40


def test_builder_errors_name_the_parameter_point():
    nan_mass = smd(build=lambda k: cs.MechanicalSystem(1.0, 0.2, k,
                                                       k * np.nan))
    with pytest.raises(ValueError, match="'k': 0.8"):
        cs.residual_energy(nan_mass, cs.ZV(1.0), [0.8, 0.9])
    nan_ss = smd(build=lambda k: ct.ss([[0, 1], [-k, np.nan]], [[0], [1]],
                                       [[1, 0]], 0))
    with pytest.raises(ValueError, match="'k': 0.8"):
        cs.residual_energy(nan_ss, cs.ZV(1.0), [0.8, 0.9])
    short = smd(vectorized=True,
                build=lambda k: cs.MechanicalSystem(1.0, 0.2, k[:2], k[:2]))
    with pytest.raises(ct.ControlDimension, match="stack of 2 systems for 3"):
        cs.residual_energy(short, cs.ZV(1.0), [0.8, 0.9, 1.0])
    two = cs.UncertainPlant(lambda k, c: cs.MechanicalSystem(1.0, c, k, k),
                            {"k": (0.7, 1.3), "c": (0.1, 0.3)})
    with pytest.raises(ct.ControlDimension, match="one length"):
        two.as_params({"k": [0.8, 0.9], "c": [0.1, 0.2, 0.3]})


# -- immutable plant --------------------------------------------
def test_uncertain_plant_is_immutable_with_copies():
    plant = smd()
    zv = cs.ZV(1.0, 0.1)
    before = cs.residual_energy(plant, zv, [0.8])
    with pytest.raises(AttributeError, match="immutable.*with_"):
        plant.target = [2.0]
    with pytest.raises(ValueError, match="read-only"):
        plant.lower[0] = 0.1
    moved = plant.with_target([2.0])
    assert cs.residual_energy(moved, zv, [0.8])[0] > before[0]
    np.testing.assert_array_equal(cs.residual_energy(plant, zv, [0.8]),
                                  before)
    wider = plant.with_bounds({"k": (0.5, 1.5)})
    assert wider.nominal[0] == 1.0 and wider.lower[0] == 0.5
    calls = plant.build_calls
    cs.residual_energy(wider, zv, [0.8])          # shared, cached point
    assert wider.build_calls == calls
    with pytest.raises(ct.ControlArgument, match="Q is for state-space"):
        smd(vectorized=True).with_Q(np.eye(2))


def test_built_models_are_read_only():
    A, B, Q, x_f, _ = smd().residual_models([[0.9]])
    for arr in (A, B, Q, x_f):
        assert not arr.flags.writeable


# -- memory and time guards ------------------------------------------------------
def four_parameters():
    return cs.UncertainPlant(
        lambda k, c, m, d: cs.MechanicalSystem(m, c, k, d),
        {"k": (0.7, 1.3), "c": (0.1, 0.3), "m": (0.9, 1.1), "d": (0.9, 1.1)},
        vectorized=True)


def test_default_grid_shrinks_with_the_number_of_parameters():
    plant = four_parameters()
    assert plant.grid().shape == (17 ** 4, 4)
    assert plant.grid(3).shape == (81, 4)       # explicit counts are kept
    assert smd().grid().shape == (41, 1)


def test_huge_grids_are_refused_before_allocation():
    plant = four_parameters()
    with pytest.raises(ValueError, match="1e\\+08 points.*samples"):
        plant.grid(100)
    with pytest.raises(TypeError, match="integer count"):
        plant.grid(1.5)


def test_blocked_residual_vibration_equals_the_phasor(monkeypatch):
    rng = np.random.default_rng(4)
    times = np.sort(rng.random(300)) * 5
    times[0] = 0.0
    amps = rng.random(300)
    shaper = cs.Shaper(amps / amps.sum(), times)
    wn = np.linspace(0.5, 30.0, 257)
    for zeta in (0.0, 0.07):
        ref = np.abs(_vibration._vibration_phasor(
            shaper.amplitudes, shaper.times, wn, zeta)[0])
        monkeypatch.setattr(_vibration, "RATIO_BLOCK", 64)
        np.testing.assert_allclose(shaper.residual_vibration(wn, zeta), ref,
                                   rtol=1e-12, atol=1e-14)
        monkeypatch.undo()
        np.testing.assert_allclose(shaper.residual_vibration(wn, zeta), ref,
                                   rtol=1e-12, atol=1e-14)


# -- design_sweep chunking -------------------------------------------------------
class FakeClock:
    """Wall and thread-CPU clocks that only the tasks advance (no real
    timing)."""

    def __init__(self):
        self.wall = self.cpu = 0.0
        self.perf_counter = lambda: self.wall
        self.thread_time = lambda: self.cpu

    def task(self, seconds):
        """abs, taking `seconds` of CPU and wall time."""
        def run(item):
            self.cpu += seconds
            self.wall += seconds
            return abs(item)
        return run


class CountingExecutor(concurrent.futures.Executor):
    """Two remote workers that run each task when it is submitted (and
    then set `clock` to `task_wall` s after the submission, if given),
    counting the chunk sizes."""

    _max_workers = 2

    def __init__(self, clock=None, task_wall=None):
        self.chunks, self.clock, self.task_wall = [], clock, task_wall

    def submit(self, fn, function, chunk, kwargs, *defaults):
        self.chunks.append(len(chunk))
        wall = self.clock.wall if self.clock else None
        future = concurrent.futures.Future()
        future.set_result(fn(function, chunk, kwargs, *defaults))
        if self.task_wall is not None:
            self.clock.wall = wall + self.task_wall
        return future


def test_automatic_chunks_from_the_first_task(monkeypatch):
    items = list(range(41))
    clock = FakeClock()
    monkeypatch.setattr(sweep, "time", clock)
    # Fast tasks (1 ms each, 40 ms in all): serial, nothing submitted.
    pool = CountingExecutor()
    assert cs.map_chunks(clock.task(0.001), items, executor=pool) == items
    assert pool.chunks == []
    # Slow tasks (0.1 s each): two chunks per worker (this process is
    # the third), results in order; as fast as serial, so no warning.
    pool = CountingExecutor()
    with warnings.catch_warnings():
        warnings.simplefilter("error", cs.ShaperWarning)
        assert cs.map_chunks(clock.task(0.1), items, executor=pool) == items
    assert pool.chunks == [7, 7, 7, 7, 7, 5]
    # An explicit chunksize is kept.
    pool = CountingExecutor()
    assert cs.map_chunks(abs, items[:5], executor=pool,
                         chunksize=2) == items[:5]
    assert pool.chunks == [2, 2, 1]


class StalledExecutor(concurrent.futures.Executor):
    """Accepts tasks and never runs them (a stalled cluster)."""

    def submit(self, fn, *args, **kwargs):
        return concurrent.futures.Future()


def test_this_process_finishes_what_the_executor_does_not():
    items = list(range(-20, 20))
    chunks = [items[i:i + 7] for i in range(0, len(items), 7)]
    results, local, _ = sweep._share(sweep._Run(StalledExecutor(), None), abs,
                                     chunks, {})
    assert results == [abs(i) for i in items]
    assert local == 6                 # every chunk, none waited for
    with concurrent.futures.ThreadPoolExecutor(2) as pool:  # all in order
        results, local, _ = sweep._share(sweep._Run(pool, None), abs, chunks,
                                         {})
    assert results == [abs(i) for i in items] and 0 <= local <= 6


def test_a_slower_executor_warns(monkeypatch):
    # 0.1 s per task, 4.1 s serial estimate; the executor "took" 10 s
    # after the first task.
    clock = FakeClock()
    monkeypatch.setattr(sweep, "time", clock)
    pool = CountingExecutor(clock, task_wall=10.0 / 6)
    with pytest.warns(cs.exceptions.ShaperWarning,
                      match="executor took 10.1 s .* against about 4.1 s"):
        cs.design_sweep(clock.task(0.1), list(range(41)), executor=pool)


def test_worst_case_check_grid_stays_bounded_for_many_parameters():
    names = "abcdef"
    plant = cs.UncertainPlant(
        lambda a, b, c, d, e, f: cs.MechanicalSystem(1.0, 0.2, a, a),
        {k: (0.8, 1.2) for k in names}, vectorized=True)
    sizes = []

    def cost(params):
        sizes.append(params.shape[0])
        return cs.residual_energy(plant, cs.ZV(1.0, 0.1), params)
    value, where = cs.worst_case(plant, cost)
    # 6 points per axis (46656), not 11 (1.8 million).
    assert sizes[0] == 6 ** 6
    assert where[0] == pytest.approx(0.8) or where[0] == pytest.approx(1.2)
    assert value == pytest.approx(float(cost(where[np.newaxis])[0]))


def test_design_grid_default_shrinks_with_the_number_of_parameters():
    plant = four_parameters()
    assert _box._parameter_grid(plant, None).shape == (17 ** 4, 4)
    assert _box._parameter_grid(plant, 5).shape == (5 ** 4, 4)
    assert _box._parameter_grid(smd(), None).shape == (41, 1)
