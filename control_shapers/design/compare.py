"""The choice between shapers: worst residual vibration, duration and
smoothing over estimated modes, with a recommendation and a calibration
chart.

:func:`compare_shapers` evaluates candidate shapers on the intervals of
estimated modes (see :mod:`control_shapers.design.from_modes`) or of an uncertain
plant; :func:`~control_shapers.plot.compare.compare_shapers_plot` draws the
result.  Frequencies are
undamped natural frequencies in rad/s throughout.
"""

import textwrap
from typing import Callable, NamedTuple

import control as ct
import numpy as np

from .. import _validate, config
from .._threads import single_blas_thread
from ..families import EI, MZV, ZV, ZVD, TwoHumpEI
from ..families._shortest_lp import _RTOL
from ..plants._box import _check_num
from ..plants.from_modes import ModeBand, _as_modes, uncertain_plant_from_modes
from ..plants.modes import _plant_ringing_index
from ..plants.uncertain import UncertainPlant
from ..shapers.shaper import Shaper
from ..shapers.smoother import Smoother
from ..validation import _table
from .from_modes import (
    _band_points,
    _worst_vibration,
    si_from_modes,
)
from .minimax import minimax_design
from .smoother import smoother_design
from .tolerance import mode_samples, tolerance_design

__all__ = ["ComparisonRow", "ShaperComparison", "compare_shapers"]

# Frequencies per band of the worst-case evaluation of mode estimates.
_BAND_NUM = 2001
# Durations this close (relative) are a tie in the recommendation.
_TIE_RTOL = 1e-6


# -- comparison -------------------------------------------------------------------
_DEFAULT_CANDIDATES = ("ZV", "MZV", "ZVD", "EI", "2-hump EI", "SI", "minimax")
_RULE = ("recommended: the shortest candidate (smallest duration) whose worst "
         f"residual vibration over the uncertainty is <= vtol (to "
         f"{_table.number(_RTOL, 7)} relative); durations within "
         f"{_table.number(_TIE_RTOL, 7)} relative of the "
         "shortest are a tie, broken by "
         "the smaller lag sum(A_i t_i), then the smaller peak jerk "
         "max|A_i|; if no candidate meets vtol, the one with the smallest "
         "worst residual vibration")


class ComparisonRow(NamedTuple):
    r"""One candidate of a :class:`ShaperComparison`.

    Parameters
    ----------
    name : str
        The candidate's name.
    shaper : Shaper or Smoother
        The candidate (for several modes, a classic family is the cascade
        of its per-mode shapers; a :class:`~control_shapers.Smoother` for
        the ``'smoother'`` candidate).
    worst_vibration : float
        Largest residual vibration ratio ``V`` over the uncertainty (1.0 =
        100 %).
    worst_wn, worst_zeta : float
        Undamped natural frequency (rad/s) and damping ratio where it is
        attained.
    worst_mode : int
        Index of that mode (modes sorted by frequency).
    duration : float
        Time of the last impulse, s.
    lag : float
        The smoothing's delay: the time centroid
        :math:`\sum_i A_i t_i / \sum_i A_i`, s.
    peak_jerk : float
        The smoothing's jerk: :math:`\max_i |A_i| / |\sum_i A_i|` (0 for a
        smoother:
        its command has no step).
    meets_vtol : bool
        ``worst_vibration <= vtol (1 + 1e-6)``.
    """

    name: str
    shaper: Shaper | Smoother
    worst_vibration: float
    worst_wn: float
    worst_zeta: float
    worst_mode: int
    duration: float
    lag: float
    peak_jerk: float
    meets_vtol: bool


_COLUMNS = ("name", "worst_vibration", "worst_wn", "worst_zeta", "worst_mode",
            "duration", "lag", "peak_jerk", "meets_vtol")


class ShaperComparison:
    """Result of :func:`compare_shapers`: one row per candidate.

    Iterating gives the :class:`ComparisonRow` objects; ``result[i]`` or
    ``result['EI']`` selects one; ``print(result)`` shows the table.  Each
    parameter is kept as the attribute of the same name, and ``rule`` holds
    the text of the recommendation rule.

    Parameters
    ----------
    rows : tuple of ComparisonRow
        The candidates, in the order given.
    recommended : ComparisonRow
        The row chosen by the rule (see :func:`compare_shapers`).
    vtol : float
        The tolerance.
    modes : tuple of ModeBand
        The modes and bands the comparison holds over.
    omega : ndarray
        Undamped natural frequencies (rad/s) of the curves.
    curve_zeta : ndarray
        The damping ratio used at each frequency of `omega`: in a mode's
        band that mode's damping, between bands interpolated linearly in
        log frequency, beyond the outer bands that of the outer mode
        (for overlapping bands, that of the nearest estimate).
    curves : ndarray (ncandidates, len(omega))
        Residual vibration ratio of every candidate on `omega`.

    Attributes
    ----------
    skipped : dict
        Default candidates left out, by name, with the reason (empty when
        every candidate was built).
    """

    def __init__(self, rows, recommended, vtol, modes, omega, curve_zeta,
                 curves):
        self.rows = tuple(rows)
        self.recommended = recommended
        self.rule = _RULE
        self.vtol = vtol
        self.modes = modes
        self.omega = omega
        self.curve_zeta = curve_zeta
        self.curves = curves
        self.skipped = {}

    def __iter__(self):
        return iter(self.rows)

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, key):
        if isinstance(key, str):
            for row in self.rows:
                if row.name == key:
                    return row
            raise KeyError(f"no candidate named {key!r}; candidates: "
                           f"{[r.name for r in self.rows]}")
        return self.rows[key]

    def to_dict(self):
        """The table as columns.

        Returns
        -------
        dict of list
            One list per column of :class:`ComparisonRow`, the shapers
            under ``'shaper'`` (``pandas.DataFrame(result.to_dict())``
            builds a frame).
        """
        out = {key: [getattr(r, key) for r in self.rows] for key in _COLUMNS}
        out["shaper"] = [r.shaper for r in self.rows]
        return out

    def as_records(self):
        """The table as records.

        Returns
        -------
        list of dict
            One dict per candidate, keyed by the fields of
            :class:`ComparisonRow`.
        """
        return [row._asdict() for row in self.rows]

    def __str__(self):
        # Names on one header line, units on the next: every line fits
        # 78 columns (a docs page's code block); numbers in bounded
        # widths, names cut to what is left.
        head = [("", ""), ("shaper", ""), ("impulses", ""),
                ("duration", "[s]"), ("worst V", "[%]"), ("at wn", "[rad/s]"),
                ("lag", "[s]"), ("peak jerk", "[%]"), ("meets", "vtol")]
        body = [["*" if r is self.recommended else "", _table.clean(r.name),
                 _impulses(r.shaper), _table.number(r.duration, 8, 4),
                 _table.number(100 * r.worst_vibration, 7, 2),
                 _table.number(r.worst_wn, 7),
                 _table.number(r.lag, 8, 4),
                 _table.number(100 * r.peak_jerk, 9, 1),
                 "yes" if r.meets_vtol else "no"] for r in self.rows]
        table = [[name for name, _ in head], [unit for _, unit in head]]
        table += body
        widths = [max(len(line[i]) for line in table)
                  for i in range(len(head))]
        widths[1] = min(widths[1], 78 - sum(widths) + widths[1]
                        - 2 * (len(head) - 1))
        lines = [f"Shaper comparison, vtol = {100 * self.vtol:g} %"]
        for line in table:
            line[1] = _table.fit(line[1], widths[1])
            lines.append("  ".join(
                cell.ljust(w) if i < 2 else cell.rjust(w)
                for i, (cell, w) in enumerate(zip(line, widths))).rstrip())
        lines.extend(textwrap.wrap(f"* {self.rule}", 78))
        return "\n".join(lines)

    def __repr__(self):
        return (f"ShaperComparison({[r.name for r in self.rows]}, "
                f"recommended={self.recommended.name!r})")

    def plot(self, **kwargs):
        """Draw the calibration chart.

        Parameters
        ----------
        **kwargs
            Passed to :func:`compare_shapers_plot`.

        Returns
        -------
        control.ControlPlot
            The chart's lines, axes and figure.
        """
        # The drawing module imports this one: imported here, not at the top.
        from ..plot.compare import compare_shapers_plot  # noqa: PLC0415
        return compare_shapers_plot(self, **kwargs)


# -- normalise: the modes (bands) and the uncertain plant ----------------------

def _modes_from_plant(plant, num):
    """Bands of the modes that ring of an uncertain plant (the designers'
    rule: :func:`~control_shapers.ringing_modes` on the nominal plant,
    with the plant's ``mode_selection``, followed by index over the box),
    and the (wn, zeta, mode) of each of them at every point of a grid of
    the box: `num` points per parameter, by default the designers' fine
    check grid (``shapers.check_grid``), whose models the designers then
    reuse from the plant's cache."""
    if num is None:
        num = _check_num(plant, _validate.count(
            config._get("check_grid"), "shapers.check_grid", minimum=3))
    elif plant.nparams > 1:
        num = max(3, round(num ** (1.0 / plant.nparams)))
    wn, zeta = mode_samples(plant, plant.grid(num))
    wn0, zeta0 = mode_samples(plant)
    picked = list(_plant_ringing_index(plant, wn0[0], zeta0[0],
                                       **plant.mode_selection))
    wn, zeta = wn[:, picked], zeta[:, picked]
    modes = tuple(
        ModeBand(float(wn0[0, j]), float(zeta0[0, j]),
                 (float(wn[:, i].min()), float(wn[:, i].max())),
                 (float(zeta[:, i].min()), float(zeta[:, i].max())),
                 1.0 / len(picked))
        for i, j in enumerate(picked))
    index = np.tile(np.arange(len(picked)), wn.shape[0])
    return modes, (wn.ravel(), zeta.ravel(), index)


class _Setting(NamedTuple):
    """What a candidate is built on besides the modes and vtol."""

    plant: object               # UncertainPlant, or None for estimates
    zeta_uncertain: bool
    minimax_options: dict


def _normalise(modes_or_plant, widen, zeta_uncertain, num):
    """The modes (bands), the worst-case points ``(w, zeta, mode)`` and
    the uncertain plant (None for mode estimates) of the input."""
    if isinstance(modes_or_plant, UncertainPlant):
        if widen != 1.0:
            raise ct.ControlArgument("widen is for mode estimates; an "
                                     "UncertainPlant has its own box")
        modes, points = _modes_from_plant(modes_or_plant, num)
        # The damping of a plant's mode varies over its box.
        return modes, points, modes_or_plant, True
    modes = _as_modes(modes_or_plant, widen)
    num = _BAND_NUM if num is None else num
    if not zeta_uncertain:
        modes = tuple(m._replace(zeta_interval=(m.zeta, m.zeta))
                      for m in modes)
    return modes, _band_points(modes, num, 5), None, zeta_uncertain


# -- candidates: name -> how to build it from the modes --------------------------

class _CandidateDef(NamedTuple):
    """A named candidate: ``build(modes, vtol, setting)`` returns it."""

    name: str
    build: Callable


def _cascade(family, with_vtol=False):
    """Builder of the cascade of `family` designed at every mode's
    estimate (the EI families for `vtol` too)."""
    def build(modes, vtol, setting):
        shapers = [family(m.wn, m.zeta, vtol=vtol) if with_vtol
                   else family(m.wn, m.zeta) for m in modes]
        shaper = shapers[0]
        for part in shapers[1:]:
            shaper = shaper * part
        return shaper
    return build


def _si(modes, vtol, setting):
    if setting.plant is not None:
        # The designers' own SI design of the plant's box.
        return tolerance_design(setting.plant, vtol=vtol).shaper
    return si_from_modes(modes, vtol=vtol,
                         zeta_uncertain=setting.zeta_uncertain).shaper


def _estimates_plant(modes, setting):
    """The plant the box designers use: the user's, else the modal plant
    of the estimates (unwidened)."""
    if setting.plant is not None:
        return setting.plant
    return uncertain_plant_from_modes(
        modes, widen=1.0, zeta_uncertain=setting.zeta_uncertain,
        participation=[m.participation for m in modes])


def _minimax(modes, vtol, setting):
    plant = _estimates_plant(modes, setting)
    options = {"num_impulses": 2 * len(modes) + 1, "grid": 7}
    options.update(setting.minimax_options or {})
    return minimax_design(plant, **options).shaper


def _smoother(modes, vtol, setting):
    # The shortest positive smoother over the same modes: the plant's box,
    # or the modal plant of the estimates (as for minimax).
    plant = _estimates_plant(modes, setting)
    return smoother_design(plant, vtol=vtol).smoother


# Keyed by the name lower-cased without spaces, '-' and '_' (a family's
# class name too).
_CANDIDATES = {
    "zv": _CandidateDef("ZV", _cascade(ZV)),
    "mzv": _CandidateDef("MZV", _cascade(MZV)),
    "zvd": _CandidateDef("ZVD", _cascade(ZVD)),
    "ei": _CandidateDef("EI", _cascade(EI, with_vtol=True)),
    "twohumpei": _CandidateDef("TwoHumpEI", _cascade(TwoHumpEI,
                                                     with_vtol=True)),
    "si": _CandidateDef("SI", _si),
    "minimax": _CandidateDef("minimax", _minimax),
    # Not a default: compare_shapers(..., candidates=[..., "smoother"]).
    "smoother": _CandidateDef("smoother", _smoother),
}
_CANDIDATES["2humpei"] = _CANDIDATES["twohumpei"]


def _candidate_list(candidates):
    candidates = _DEFAULT_CANDIDATES if candidates is None else candidates
    if isinstance(candidates, (str, Shaper, type)):
        candidates = [candidates]
    candidates = list(candidates)
    if not candidates:
        raise ValueError("candidates must not be empty")
    return candidates


def _candidate(item, i, modes, vtol, setting):
    """(name, shaper) for a candidate given as a name, family or Shaper."""
    if isinstance(item, Shaper):
        return item.name or f"shaper[{i}]", item
    if isinstance(item, type) and issubclass(item, Shaper):
        key = item.__name__.lower()
    elif isinstance(item, str):
        key = item.lower().replace(" ", "").replace("-", "").replace("_", "")
    else:
        raise TypeError(f"candidates[{i}] must be a Shaper, a shaper family "
                        f"or a name, got {type(item).__name__}")
    if key not in _CANDIDATES:
        raise ValueError(f"candidates[{i}]={item!r} is not one of "
                         f"{list(_DEFAULT_CANDIDATES)} (or a Shaper)")
    entry = _CANDIDATES[key]
    return entry.name, entry.build(modes, vtol, setting).with_name(entry.name)


# -- score, recommend, curves ----------------------------------------------------

def _score(named, points, vtol):
    """One :class:`ComparisonRow` per ``(name, shaper)``: the worst
    residual vibration over `points`, the duration and the smoothing;
    repeated names get a number."""
    w, zeta, index = points
    rows = []
    names = _table.unique_names([name for name, _ in named])
    for name, (_, shaper) in zip(names, named):
        if isinstance(shaper, Smoother):
            worst, k, lag, jerk = _smoother_score(shaper, w, zeta)
        else:
            amps = np.asarray(shaper.amplitudes)
            total = abs(amps.sum())
            if total <= 1e-12 * np.abs(amps).sum():
                raise ValueError(f"candidate {name!r} has amplitudes summing "
                                 "to zero (no static gain)")
            worst, k = _worst_vibration(shaper, w, zeta)
            lag = float(amps @ shaper.times / amps.sum())
            jerk = float(np.abs(amps).max() / total)
        rows.append(ComparisonRow(
            name, shaper, worst, float(w[k]), float(zeta[k]), int(index[k]),
            shaper.duration, lag, jerk, worst <= vtol * (1 + _RTOL)))
    return rows


def _smoother_score(smoother, w, zeta):
    """(worst V, its index, lag, peak jerk) of a smoother: its exact V;
    the kernel's time centroid (exact integrals of its pieces); no step
    in its command, so no jump (peak jerk 0)."""
    value = np.asarray(smoother.residual_vibration(w, zeta))
    k = int(np.argmax(value))
    # Piece i: w = sum_j c_ij u^j, t = b_i + h_i u, u in [0, 1].
    b, c = smoother.breakpoints, smoother.coefficients
    h = np.diff(b)
    j = np.arange(c.shape[1])
    area = h * (c / (j + 1)).sum(axis=1)
    moment = h * (c * (b[:-1, None] / (j + 1) + h[:, None] / (j + 2))
                  ).sum(axis=1)
    return float(value[k]), k, float(moment.sum() / area.sum()), 0.0


def _impulses(shaper):
    """The table's impulse count (a smoother has none)."""
    return "-" if isinstance(shaper, Smoother) else str(len(shaper))


def _recommend(rows):
    """The row chosen by :data:`_RULE`."""
    good = [r for r in rows if r.meets_vtol]
    if not good:
        return min(rows, key=lambda r: r.worst_vibration)
    shortest = min(r.duration for r in good)
    ties = [r for r in good if r.duration <= shortest * (1 + _TIE_RTOL)]
    return min(ties, key=lambda r: (r.lag, r.peak_jerk))


def _curves(rows, modes, omega):
    """The frequencies, damping and residual vibration curves of the
    chart (see :class:`ShaperComparison`)."""
    if omega is None:
        omega = np.geomspace(0.5 * modes[0].wn_interval[0],
                             1.5 * modes[-1].wn_interval[1], 600)
    omega = _validate.frequency_vector(omega, "omega")
    # Each band at its mode's damping, log-linear in between (continuous).
    edges = np.log([e for m in modes for e in m.wn_interval])
    zetas = np.array([m.zeta for m in modes])
    if np.all(np.diff(edges) > 0):
        curve_zeta = np.interp(np.log(omega), edges, np.repeat(zetas, 2))
    else:
        # Overlapping bands: the damping of the nearest estimate.
        centres = np.log([m.wn for m in modes])
        curve_zeta = zetas[np.argmin(np.abs(np.log(omega)[:, None]
                                            - centres), axis=1)]
    curves = np.array([r.shaper.residual_vibration(omega, curve_zeta)
                       for r in rows])
    return omega, curve_zeta, curves


@single_blas_thread
def compare_shapers(modes_or_plant, candidates=None, *, vtol=None, widen=1.0,
                    zeta_uncertain=True, num=None, minimax_options=None,
                    omega=None):
    r"""Compare shapers on the worst residual vibration over the uncertainty.

    Parameters
    ----------
    modes_or_plant : sequence of mode estimates or UncertainPlant
        Estimated modes (as for :func:`uncertain_plant_from_modes`:
        ``wn_interval`` in rad/s, ``zeta`` or ``zeta_interval``), or an
        uncertain plant, whose modes that ring (the designers' rule,
        :func:`~control_shapers.ringing_modes` at the nominal parameters
        with the plant's ``mode_selection``: a closed loop's well-damped
        servo pair is not shaped) are found on a grid of its box.
    candidates : sequence, optional
        Names (``'ZV'``, ``'MZV'``, ``'ZVD'``, ``'EI'``, ``'2-hump EI'``,
        ``'SI'``, ``'minimax'``, case-insensitive), the families
        (``cs.ZV``, ..., ``cs.TwoHumpEI``) or :class:`Shaper` instances.
        Default all seven names.  A row is named by its shaper's own
        name (``'TwoHumpEI'`` for ``'2-hump EI'``), a repeated name
        numbered (``'ZV (2)'``).  ``'smoother'``, not a default, is
        :func:`smoother_design` on the same modes (its row's ``lag`` is
        the kernel's time centroid and ``peak_jerk`` 0: its command has
        no step).  A family is designed at every mode's
        estimate (undamped natural frequency, damping) and cascaded over
        the modes; ``'SI'`` is :func:`si_from_modes` (for a plant, its
        :func:`tolerance_design`, the designers' own SI design of the
        box); ``'minimax'`` is :func:`minimax_design` on
        :func:`uncertain_plant_from_modes` (or on the given plant).  A
        default candidate that cannot be built for these modes (an EI
        shaper for a damping ratio above 0.5) is left out and named in
        the result's ``skipped``; a candidate given explicitly raises.
    vtol : float, optional
        Tolerable residual vibration ratio in (0, 1); default
        ``shapers.vtol`` (0.05).  EI-family candidates are designed for it.
    widen : float, optional
        Widening factor >= 1 of the modes' intervals (mode estimates
        only).
    zeta_uncertain : bool, optional
        Evaluate (and design SI and minimax) over the damping intervals
        too (default True, as :func:`si_from_modes` and
        :func:`uncertain_plant_from_modes`); False: at each mode's
        estimated damping.  Always the case for a plant, whose damping
        varies over its box.
    num : int, optional
        Frequencies per band of the worst-case evaluation (default 2001);
        for a plant, points per parameter of the grid of its box (default
        the designers' fine check grid, ``shapers.check_grid``, so that
        the models built for the scores are those the designers check
        on; a given `num` is the total for several parameters).
    minimax_options : dict, optional
        Keywords of :func:`minimax_design`; default ``num_impulses=2 * m + 1``
        for ``m`` modes and ``grid=7`` (fast).
    omega : array_like, optional
        Undamped natural frequencies (rad/s) of the stored curves; default
        600 points from half the lowest band edge to 1.5 times the
        highest.

    Returns
    -------
    ShaperComparison
        Rows with, per candidate, the worst residual vibration ratio,
        the duration and the smoothing (lag and peak jerk), the
        recommended row and the rule used.

    Notes
    -----
    The residual vibration is the classic percentage vibration of
    Singh and Seering (:meth:`Shaper.residual_vibration`): the amplitude
    of the vibration a mode is left with after the last impulse, relative
    to that of an unshaped step,
    :math:`V = e^{-\zeta \omega_n T} |\sum_i A_i e^{\zeta \omega_n t_i}
    e^{j \omega_d t_i}|`, :math:`\omega_d = \omega_n \sqrt{1 - \zeta^2}`.
    Its worst value is taken over `num` undamped natural frequencies of
    every mode's band, at that mode's damping (or, with
    `zeta_uncertain`, over 5 damping values of its interval).

    Smoothing is what the shaper does to a command that is already
    smooth: its *lag* is the time centroid
    :math:`\sum_i A_i t_i / \sum_i A_i` (s), the delay of a shaped ramp
    behind the unshaped one (the command's extra lag); its *peak jerk* is
    :math:`\max_i |A_i| / |\sum_i A_i|`, the
    peak jerk of a shaped acceleration step relative to the unshaped one
    (a ZV shaper for an undamped mode has 0.5, the unshaped command 1).

    Examples
    --------
    >>> from control_shapers.design.compare import compare_shapers
    >>> modes = [((1.6, 2.4), 0.02), ((5.6, 8.4), 0.05)]
    >>> result = compare_shapers(modes, ['ZV', 'ZVD', 'EI', 'SI'], vtol=0.05)
    >>> result.recommended.name
    'SI'
    >>> [row.meets_vtol for row in result]
    [False, False, True, True]
    """
    vtol = _validate.tolerance(config._get("vtol", vtol))
    if omega is not None:
        # Checked before the designs run, not after them.
        omega = _validate.frequency_vector(omega, "omega")
    if num is not None:
        num = _validate.count(num, "num", minimum=3)
    if minimax_options is not None and not isinstance(minimax_options, dict):
        raise TypeError("minimax_options must be a dict of minimax_design "
                        "keywords")
    modes, points, plant, zeta_uncertain = _normalise(
        modes_or_plant, widen, zeta_uncertain, num)
    setting = _Setting(plant, zeta_uncertain, minimax_options)
    named, skipped = [], {}
    for i, c in enumerate(_candidate_list(candidates)):
        try:
            named.append(_candidate(c, i, modes, vtol, setting))
        except ValueError as error:
            if candidates is not None:
                raise
            skipped[str(c)] = str(error)
    rows = _score(named, points, vtol)
    omega, curve_zeta, curves = _curves(rows, modes, omega)
    result = ShaperComparison(rows, _recommend(rows), vtol, modes, omega,
                              curve_zeta, curves)
    result.skipped = skipped
    return result
