"""The paper's two examples and its printed numbers.

T. Singh, "Minimax Design of Robust Controllers for Flexible Systems",
J. Guidance, Control, and Dynamics.  Example A (Sec. VI.A) is the
spring-mass-dashpot ``m y'' + c y' + k y = k r`` with m = 1, c = 0.2 and
the stiffness k uncertain in [0.7, 1.3] (nominal 1); Example B (Sec. VI.B)
is the floating oscillator (two unit masses joined by a spring k in
[0.7, 1.3], force on mass 1, |u| <= 1, rest-to-rest from 0 to 1).

This module only holds the plants and the printed values; the reproduction
itself (``python -m control_shapers``) lives in :mod:`control_shapers.__main__`.
"""

import time

import numpy as np

from .design.bangbang import bangbang_design
from .design.minimax import minimax_design
from .design.minimax import worst_residual as _minimax_worst_residual
from .families import TimeDelayFilter
from .plants.mechanical import MechanicalSystem
from .plants.uncertain import UncertainPlant
from .residual.energy import residual_energy
from .residual.response import residual_response
from .shapers.profile import BangBang
from .shapers.shaper import Shaper

__all__ = ["spring_mass_dashpot", "floating_oscillator", "PRINTED",
           "PARAM_LABELS", "Check", "example_a", "example_b", "table1"]

#: Axis labels, with units, of the uncertain parameters of both examples
#: (``residual_response_plot(..., param_labels=PARAM_LABELS)``).
PARAM_LABELS = {"k": "stiffness k [N/m]"}


def spring_mass_dashpot(m=1.0, c=0.2, bounds=(0.7, 1.3), nominal=1.0):
    r"""Example A: :math:`m \ddot y + c \dot y + k y = k r` with k uncertain
    (Eq. 34).

    Parameters
    ----------
    m : float
        Mass (kg).
    c : float
        Damping coefficient (N s/m).
    bounds : (float, float)
        Range of the stiffness k (N/m), Eq. 36.
    nominal : float
        Nominal stiffness (N/m).

    Returns
    -------
    UncertainPlant
        Vectorised over k; its residual energy is Eq. 38,
        :math:`\sqrt{\tfrac12 m \dot y^2 + \tfrac12 k (y - 1)^2}`.

    Examples
    --------
    >>> from control_shapers import paper
    >>> plant = paper.spring_mass_dashpot()
    >>> plant.names, plant.nominal
    (('k',), array([1.]))
    """
    return UncertainPlant(
        lambda k: MechanicalSystem(m, c, k, k, name="spring-mass-dashpot"),
        {"k": bounds}, nominal={"k": nominal}, vectorized=True)


def floating_oscillator(m1=1.0, m2=1.0, bounds=(0.7, 1.3), nominal=1.0,
                        target=1.0):
    r"""Example B: the floating oscillator of Eq. 44 with k uncertain.

    Two masses joined by a spring k; the force acts on mass 1; the target
    is rest at :math:`y_1 = y_2 = \mathrm{target}`.  The residual energy is
    Eq. 16, :math:`\sqrt{\tfrac12 \dot y^T M \dot y + \tfrac12 (y - y_f)^T K
    (y - y_f) + \tfrac12 (y_1 - \mathrm{target})^2}`: a unit virtual spring
    on mass 1 makes it positive definite.

    Parameters
    ----------
    m1, m2 : float
        Masses (kg).
    bounds : (float, float)
        Range of the stiffness k (N/m), Eq. 48.
    nominal : float
        Nominal stiffness (N/m).
    target : float
        Final position of both masses (m).

    Returns
    -------
    UncertainPlant
        Vectorised over k.
    """
    def build(k):
        k = np.asarray(k, dtype=float)
        K = np.stack([np.stack([k, -k], -1), np.stack([-k, k], -1)], -2)
        return MechanicalSystem(np.diag([m1, m2]), np.zeros((2, 2)), K,
                                [1.0, 0.0], target=[target, target],
                                virtual_spring=[1.0, 0.0],
                                name="floating oscillator")
    return UncertainPlant(build, {"k": bounds}, nominal={"k": nominal},
                          vectorized=True)


#: The paper's printed filters (amplitudes, delays in s) and bang-bang
#: switch times (s, the last one is the final time).
PRINTED = {
    "eq39": ([0.5783, 0.4217], [0.0, 3.1574]),
    "eq40": ([0.3344, 0.4877, 0.1788], [0.0, 3.1574, 6.3148]),
    "eq41": ([0.3452, 0.4730, 0.1818], [0.0, 3.1703, 6.2060]),
    "eq43": ([0.2052, 0.4141, 0.3015, 0.07924],
             [0.0, 3.1652, 6.3304, 9.4956]),
    "eq50": [1.0027, 2.1089, 3.2151, 4.2178],
    "eq51": [0.9430, 2.0571, 3.1713, 4.1143],
    "eq52": [0.7181, 1.6715, 2.9526, 4.2370, 5.1851, 5.8944],
    "eq53": [0.7256, 1.6909, 2.9595, 4.2281, 5.1934, 5.9190],
    # Table 1: convergence time (s) of the closed form and of numerical
    # integration, and floating-point operations.
    "table1": {"closed_form": (1.3071, 687148),
               "simulation": (37.8023, 5665488)},
}


# -- the reproduction ----------------------------------------------------------
class Check:
    """One reproduced number: the paper's value, ours and the verdict.

    Attributes
    ----------
    label : str
        What is compared (e.g. ``"Eq. 41 amplitudes"``).
    printed, ours : ndarray
        The printed and the computed values.
    tolerance : float or None
        Largest accepted absolute difference; None for a comparison that
        is only reported (a documented misprint).
    note : str
        Why a difference is expected, with numbers.
    lower : bool
        The claim is that ours is lower than the printed value (a worst
        case below the printed filter's), not that they agree.
    """

    def __init__(self, label, printed, ours, tolerance, note="", *,
                 lower=False):
        self.label = label
        self.printed = np.atleast_1d(np.asarray(printed, dtype=float))
        self.ours = np.atleast_1d(np.asarray(ours, dtype=float))
        self.tolerance = tolerance
        self.note = note
        self.lower = lower

    @property
    def deviation(self):
        """Largest absolute difference between printed and ours."""
        return float(np.max(np.abs(self.printed - self.ours)))

    @property
    def ok(self):
        """True unless the claim (agreement within the tolerance, or ours
        lower) fails."""
        if self.lower:
            return bool(np.all(self.ours < self.printed))
        return self.tolerance is None or self.deviation <= self.tolerance


def _worst_value(plant, design):
    """Worst residual energy of a design over the box (a number)."""
    return _minimax_worst_residual(plant, design)[0]



def _peaks(plant, shaper, num=2001):
    """Parameter values of the local maxima of F over a 1-D box."""
    resp = residual_response(shaper, plant, num=num)
    F, k = resp.values[0], resp.params[:, 0]
    inner = np.flatnonzero((F[1:-1] > F[:-2]) & (F[1:-1] > F[2:])) + 1
    ends = [i for i, j in ((0, 1), (-1, -2)) if F[i] > F[j]]
    return np.sort(k[np.concatenate([inner, ends]).astype(int)])


def example_a(grid=41):
    """Designs of Example A (Eqs. 39-43) and their checks.

    Parameters
    ----------
    grid : int
        Points of the k grid of the minimax designs.

    Returns
    -------
    designs : dict
        Shapers keyed ``'eq39'``, ``'eq40'``, ``'eq41'``, ``'eq43'``,
        ``'cascade3'`` (the three-fold cascade, Fig. 4) and the printed
        filters under ``'printed41'``, ``'printed43'``; and
        ``'result41'``, ``'result43'``, the
        :class:`~control_shapers.DesignResult` objects.
    checks : list of Check
    """
    plant = spring_mass_dashpot()
    tdf = TimeDelayFilter(1.0, 0.1)
    designs = {"eq39": tdf.with_name("Eq. 39 time-delay filter"),
               "eq40": tdf.cascade(2).with_name("Eq. 40 robust filter"),
               "cascade3": tdf.cascade(3).with_name("three-fold cascade")}
    r41 = minimax_design(plant, grid=grid)
    r43 = minimax_design(plant, grid=grid, zero_at_nominal=True)
    coarse43 = minimax_design(plant, grid=3, zero_at_nominal=True,
                              refine=False)
    designs.update(
        eq41=r41.shaper.with_name("Eq. 41 minimax"),
        eq43=r43.shaper.with_name("Eq. 43 minimax, zero at k = 1"),
        printed41=Shaper(*PRINTED["eq41"], name="Eq. 41 as printed"),
        printed43=Shaper(*PRINTED["eq43"], name="Eq. 43 as printed"),
        result41=r41, result43=r43)
    w = {key: _worst_value(plant, designs[key]) for key in
         ("eq40", "eq41", "eq43", "printed41", "printed43", "cascade3")}
    p39, p40 = PRINTED["eq39"], PRINTED["eq40"]
    e40 = designs["eq40"]
    fixed41 = Shaper(PRINTED["eq41"][0], [0.0, PRINTED["eq41"][1][1],
                                          r41.shaper.times[2]])
    checks = [
        Check("Eq. 39 amplitudes", p39[0], designs["eq39"].amplitudes, 5e-5),
        Check("Eq. 39 delay [s]", p39[1][1], designs["eq39"].times[1], 5e-5),
        Check("Eq. 40 A0, A1", p40[0][:2], e40.amplitudes[:2], 5e-5),
        Check("Eq. 40 A2", p40[0][2], e40.amplitudes[2], None,
              "misprint: the exact cascade gives 0.1778; the printed "
              f"amplitudes sum to {sum(p40[0]):.4f}"),
        Check("Eq. 40 delays [s]", p40[1], e40.times, 5e-5),
        Check("Eq. 41 amplitudes", PRINTED["eq41"][0],
              r41.shaper.amplitudes, 5e-4),
        Check("Eq. 41 T1 [s]", PRINTED["eq41"][1][1], r41.shaper.times[1],
              2e-3),
        Check("Eq. 41 T2 [s]", PRINTED["eq41"][1][2], r41.shaper.times[2],
              None,
              f"printed 6.2060 gives worst F {w['printed41']:.5f}, ours "
              f"{w['eq41']:.5f}; with T2 = {r41.shaper.times[2]:.4f} the "
              f"printed amplitudes give {_worst_value(plant, fixed41):.5f}"
              ": a misprint of the second delay"),
        Check("Eq. 41 worst F", w["printed41"], w["eq41"], None,
              "ours levels its peaks at k = "
              + ", ".join(f"{k:.3f}" for k in _peaks(plant, r41.shaper))
              + " (a minimax optimum)", lower=True),
        Check("Eq. 43 amplitudes", PRINTED["eq43"][0],
              r43.shaper.amplitudes, None,
              "the printed amplitudes are those of the 3-point-grid "
              "solution (zero residual at k = 0.7, 1, 1.3; within "
              f"{np.max(np.abs(coarse43.shaper.amplitudes - PRINTED['eq43'][0])):.1e})"
              "; refined over the whole box the worst F drops"),
        Check("Eq. 43 delays [s]", PRINTED["eq43"][1], r43.shaper.times,
              None, "the printed delays are 1:2:3 multiples of "
              f"{PRINTED['eq43'][1][1]:.4f} s; they match neither the "
              "3-point-grid solution ("
              + ", ".join(f"{t:.4f}" for t in coarse43.shaper.times[1:])
              + " s) nor ours; only the amplitudes are explained"),
        Check("Eq. 43 worst F", w["printed43"], w["eq43"], None,
              f"three-fold cascade: {w['cascade3']:.5f}", lower=True),
        Check("Eq. 43 F at k = 1", 0.0, r43.nominal_cost, 1e-9),
    ]
    return designs, checks


def example_b(grid=41):
    """Designs of Example B (Eqs. 50-53) and their checks.

    Parameters
    ----------
    grid : int
        Points of the k grid of the minimax designs.

    Returns
    -------
    designs : dict
        Bang-bang profiles keyed ``'eq50'`` .. ``'eq53'``, the printed ones
        under ``'printed50'`` .. ``'printed53'``, and the design results
        under ``'result50'`` .. ``'result53'``.
    checks : list of Check
    """
    plant = floating_oscillator()
    specs = {
        "eq50": ("Eq. 50 three switches, F = 0 at k = 1",
                 dict(num_switches=3, zero_at_nominal=True)),
        "eq51": ("Eq. 51 three-switch minimax", dict(num_switches=3)),
        "eq52": ("Eq. 52 five switches, F = 0 at k = 1",
                 dict(num_switches=5, zero_at_nominal=True,
                      antisymmetric=False)),
        "eq53": ("Eq. 53 five-switch minimax", dict(num_switches=5)),
    }
    designs = {}
    for key, (name, kwargs) in specs.items():
        result = bangbang_design(plant, grid=grid, **kwargs)
        designs[key] = result.profile.with_name(name)
        designs["result" + key[2:]] = result
        printed = PRINTED[key]
        designs["printed" + key[2:]] = BangBang(
            printed[:-1], printed[-1], name=f"Eq. {key[2:]} as printed")
    w = {key: _worst_value(plant, designs[key].to_shaper())
         for key in designs if not key.startswith("result")}

    def times(key):
        return np.append(designs[key].switch_times, designs[key].t_final)

    checks = [
        Check("Eq. 50 times", PRINTED["eq50"], times("eq50"), 1e-4,
              "the time-optimal profile (exact 4.21787 s); the paper "
              "rounded T1, T2 and derived T3 = 2 T2 - T1, Tf = 2 T2"),
        Check("Eq. 50 worst F", w["printed50"], w["eq50"], None,
              "the printed times leave F(1) = "
              f"{_nominal_energy(plant, designs['printed50']):.1e} by "
              "rounding"),
        Check("Eq. 51 times", PRINTED["eq51"], times("eq51"), 5e-5,
              "Eq. 16's energy (1/2 on the potential); Eq. 49 as printed "
              "drops the 1/2, which does not reproduce these times"),
        Check("Eq. 51 worst F", w["printed51"], w["eq51"], None,
              lower=True),
        Check("Eq. 52 times", PRINTED["eq52"], times("eq52"), 3e-4,
              "every switch free (not antisymmetric), F = 0 at k = 1; the "
              "printed profile has F(1) = "
              f"{_nominal_energy(plant, designs['printed52']):.1e} and a "
              "worst F slightly above ours: its solve stopped short on a "
              "flat objective"),
        Check("Eq. 52 worst F", w["printed52"], w["eq52"], None,
              lower=True),
        Check("Eq. 53 times", PRINTED["eq53"], times("eq53"), 5e-5),
        Check("Eq. 53 worst F", w["printed53"], w["eq53"], None,
              lower=True),
        Check("Eq. 50 F at k = 1", 0.0,
              designs["result50"].nominal_cost, 1e-9),
        Check("Eq. 52 F at k = 1", 0.0,
              designs["result52"].nominal_cost, 1e-9),
    ]
    return designs, checks


def _nominal_energy(plant, profile):
    return float(residual_energy(plant, profile.to_shaper())[0])


def table1(grid=3, simulation=True, repeat=3):
    """Table 1: the Eq. 41 design with the closed form and with simulation.

    Both use SLSQP from the same initial guess on the same `grid`, without
    the worst-case refinement, so that only the terminal-state engine
    differs.

    Parameters
    ----------
    grid : int
        Points of the k grid.  The default, 3, is k = 0.7, 1 and 1.3:
        the ends of the box and the nominal, where the Eq. 41 design's
        worst residuals lie; both engines design the same filter on it as
        on a finer grid.  The simulation side integrates the grid's
        samples as one stacked system, so its cost (about 2 s of CPU) grows
        little with the grid.
    simulation : bool
        Also run the simulation side (``engine='simulation'``).
    repeat : int
        Runs of the closed-form side, whose median time is reported (the
        simulation side runs once: it takes seconds).

    Returns
    -------
    dict
        ``'closed_form'`` and (if `simulation`) ``'simulation'``: each a
        dict with the median ``time`` (s) and the ``result``.
    """
    plant = spring_mass_dashpot()
    rows = {}
    engines = ["closed_form"] + (["simulation"] if simulation else [])
    for engine in engines:
        times = []
        for _ in range(repeat if engine == "closed_form" else 1):
            start = time.perf_counter()
            result = minimax_design(plant, grid=grid, engine=engine,
                                    refine=False)
            times.append(time.perf_counter() - start)
        rows[engine] = {"time": float(np.median(times)), "result": result}
    return rows
