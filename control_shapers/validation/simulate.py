"""Validation by simulation: shaped commands through ``ct.forced_response``.

:func:`shaped_response` shapes a command with a :class:`~control_shapers.Shaper`
and simulates a python-control plant, returning the usual
``ct.TimeResponseData`` (so ``.plot()`` works).  By default it is *exact*
for the staircase command of a shaped step: the continuous plant is
zero-order-hold discretised on a grid that contains every impulse time,
so the samples of the output are the continuous response at those times
up to rounding.  :func:`measured_residual_vibration` measures the classic
residual vibration ratio from such a simulation; on a second-order mode it
reproduces :meth:`Shaper.residual_vibration
<control_shapers.Shaper.residual_vibration>`.  :func:`bangbang_response`
simulates a :class:`~control_shapers.BangBang` profile exactly, segment by
segment.

This module computes; drawing lives in :mod:`control_shapers.plot.responses`.
"""

import re

import control as ct
import numpy as np
import scipy.linalg

from .. import _validate
from ..exceptions import RoundingWarning, _warn
from ..plants._adapt import as_statespace
from ..residual._equal import same_fields
from ..shapers.profile import BangBang
from ..shapers.scheduled import ScheduledShaper
from ..shapers.shaper import Shaper
from ..shapers.smoother import Smoother
from ._timegrid import (
    _GRID_RTOL,
    _UNIFORM_RTOL,
    _command,
    _default_timepts,
    _legacy_keywords,
    _on_grid,
    _samples_per_period,
    _uniform,
)

__all__ = ["shaped_response", "measured_residual_vibration",
           "bangbang_response", "ShapedResponse"]

_METHODS = ("zoh", "continuous")
# Largest share of the signal after the command that the fitted mode may
# leave unexplained in measured_residual_vibration (relative rms).
_FIT_TOL = 1e-2


class ShapedResponse(ct.TimeResponseData):
    """A ``ct.TimeResponseData`` that remembers the shaped command.

    Returned by :func:`shaped_response` and :func:`bangbang_response`;
    everything of ``ct.TimeResponseData`` (``time``, ``outputs``,
    ``states``, ``inputs``, ``sysname``, ``title``, ``.plot()``) works as
    usual.  It adds two documented attributes instead of setting
    undocumented ones on python-control's class.

    Attributes
    ----------
    shaper : Shaper, list of Shaper or None
        The `shaper` argument of :func:`shaped_response` (one Shaper, or
        one per input); None for a bang-bang response.
    profile : BangBang or None
        The bang-bang profile of :func:`bangbang_response` (None for a
        shaped response).
    """

    shaper = None
    profile = None

    @classmethod
    def _from(cls, response, *, shaper=None, profile=None):
        # python-control builds the response; adopt its state as is.
        new = cls.__new__(cls)
        new.__dict__.update(response.__dict__)
        new.shaper = shaper
        new.profile = profile
        return new

    def __eq__(self, other):
        """Field by field, arrays by value (NaN equal to NaN): a pickled or
        deep-copied response equals its original."""
        return same_fields(self, other)

    __hash__ = None


# -- public API --------------------------------------------------------------
def _shapers(shaper, ninputs):
    """(list of one shaper per input, per_input) from the `shaper` argument
    (Shapers and Smoothers)."""
    kinds = (Shaper, Smoother)
    if isinstance(shaper, kinds):
        return [shaper] * ninputs, False
    if isinstance(shaper, (list, tuple)) and shaper and all(
            isinstance(s, kinds) for s in shaper):
        if len(shaper) != ninputs:
            raise ct.ControlDimension(
                f"shaper must be one Shaper or a list of one Shaper per "
                f"input ({ninputs}), got a list of {len(shaper)}")
        return list(shaper), True
    raise TypeError("shaper must be a Shaper, a Smoother or a list of "
                    "Shapers and Smoothers (one per input), got "
                    f"{type(shaper).__name__}")


def _impulse_times(shaper):
    """The times the default grid must hold: a Shaper's impulse times; a
    Smoother is sampled at whatever grid (its FIR starts at 0)."""
    return np.zeros(1) if isinstance(shaper, Smoother) else \
        np.asarray(shaper.times)


def _off_grid(shapers, dt, discrete, method):
    """Check the impulse times of `shapers` against the sample time `dt`:
    raise (discrete plant) or warn (ZOH); return the per-shaper flags."""
    flags = []
    for s in shapers:
        times = np.asarray(s.times)
        on = _on_grid(times, dt)
        flags.append(not on)
        if on:
            continue
        off = times[~np.isclose(times / dt, np.rint(times / dt),
                                rtol=_GRID_RTOL, atol=_GRID_RTOL)]
        if discrete:
            raise ValueError(
                f"impulse times {off} s are not multiples of the plant's "
                f"sample time {dt}; use shaper.digitize(dt)")
        if method == "zoh":
            _warn(
                f"impulse times {off} s are not multiples of the sample "
                f"time {dt:.6g} s; the simulated shaper is "
                "shaper.digitize(dt), which splits those impulses over "
                "neighbouring samples", RoundingWarning)
    return flags


def _reader_name(name):
    """`name`, or None for python-control's generic names ("sys[0]",
    "sys[0]$sampled"), which mean nothing to a reader of a title."""
    if not name or re.fullmatch(r"sys\[\d+\](\$\w+)*", name):
        return None
    return name


def _names(plant_name, shapers, per_input):
    """(sysname, title) of a shaped response."""
    names = [s.name for s in (shapers if per_input else shapers[:1])]
    named = _reader_name(plant_name)
    of = f" of {named}" if named else ""
    if per_input and any(names):
        names = [n or f"shaper[{j}]" for j, n in enumerate(names)]
        joined = ", ".join(f"{n} (input {j})" for j, n in enumerate(names))
        return (", ".join(([named] if named else []) + names),
                f"Shaped response{of} with {joined}")
    if names[0]:
        return (f"{named}, {names[0]}" if named else names[0],
                f"Shaped response{of} with {names[0]}")
    return plant_name, f"Shaped response{of}"


def shaped_response(plant, shaper, timepts=None, inputs=1.0, *, method="zoh",
                    initial_state=0, return_states=None, squeeze=None,
                    transpose=False, schedule=None, **kwargs):
    r"""Simulate a plant driven by a shaped command.

    The command `inputs` (a step by default) is shaped by discrete
    convolution with the impulse sequence (:meth:`Shaper.shape
    <control_shapers.Shaper.shape>`) and fed to ``ct.forced_response``.
    One shaper shapes every input of a MIMO plant; a list of shapers
    shapes input ``j`` with ``shaper[j]`` (per-axis shaping).

    Parameters
    ----------
    plant : control.StateSpace, control.TransferFunction or MechanicalSystem
        The plant, continuous or discrete time.  A transfer function must
        be SISO (it is converted with ``ct.ss``); a MechanicalSystem is
        its :meth:`~control_shapers.MechanicalSystem.to_ss`.
    shaper : Shaper, Smoother or list of them
        The shaper (impulse times in seconds), or one shaper per input of
        the plant.  A :class:`~control_shapers.Smoother` is simulated as
        its exact FIR at the grid's sample time ``dt``
        (:meth:`Smoother.digitize <control_shapers.Smoother.digitize>`
        ``(dt)``): the exact samples of its continuous smoothed command of
        the held input, held over each sample, as a filter running at
        ``dt`` (:class:`~control_shapers.deploy.StreamingShaper`) gives
        them.
    timepts : array_like, optional
        Uniform, increasing time grid in seconds.  The command starts at
        ``timepts[0]``.  Default: chosen from the plant and the shaper, see
        Notes.
    inputs : float or array_like
        The unshaped command.  A number is a step of that size on every
        input from ``timepts[0]`` on; an array has shape ``(ntimes,)``
        (single input) or ``(ninputs, ntimes)`` and then needs `timepts`.
    method : {'zoh', 'continuous'}
        'zoh' (default): the continuous plant is discretised with
        ``ct.sample_system(plant, dt, 'zoh')`` at the grid's sample time
        ``dt`` and the command is held constant between samples.  A
        staircase command whose jumps lie on the grid (every impulse time
        a multiple of ``dt``) is then simulated exactly.  'continuous':
        ``ct.forced_response`` of the continuous plant, which interpolates
        the command linearly between samples, so each jump of the
        staircase becomes a ramp over one sample, an O(dt) error.
        Discrete-time plants are simulated as they are ('zoh' only).
    initial_state : float or array_like
        Initial state of the plant (default rest).  ZOH discretisation
        keeps the state coordinates.
    return_states : bool, optional
        Passed to ``ct.forced_response``: return the states as well.
    squeeze : bool, optional
        Passed to ``ct.forced_response``.
    transpose : bool
        Passed to ``ct.forced_response``; an `inputs` array is then given
        as ``(ntimes, ninputs)``.
    schedule : array_like or callable, optional
        Makes the plant time-varying: `plant` is then a builder of the
        scheduling variable, ``plant(s)`` returning a plant as above
        (continuous time, one input), and `schedule` gives ``s`` at each
        time of `timepts` (which must be given), as an array of one
        value per time or a callable ``schedule(timepts)`` returning it.
        The plant is frozen at ``s[k]`` over each sample interval
        :math:`[t_k, t_{k+1})` and the shaped command held (ZOH): that linear
        time-varying system is simulated exactly, one matrix exponential
        per distinct value of ``s`` (batched).  `shaper` may then be a
        :class:`~control_shapers.ScheduledShaper`, which shapes the
        command by increments with the cell of ``s`` at each sample.
    **kwargs
        python-control 0.10's other names of the keywords, with its
        behaviour: ``T``, ``U``, ``X0`` and ``return_x`` (aliases of
        `timepts`, `inputs`, `initial_state` and `return_states`), and the
        legacy ``u`` and ``x0`` (which warn with
        ``PendingDeprecationWarning``).  A name given twice raises
        ``TypeError``, as does any other keyword.

    Returns
    -------
    ShapedResponse
        The forced response (a ``ct.TimeResponseData``); its ``inputs``
        hold the shaped command (equal to ``shaper.shape(timepts,
        command)``, row ``j`` to ``shaper[j].shape(timepts, command[j])``
        for a list).  ``sysname`` is ``'<plant name>, <shaper name>'`` (the
        plant name alone for an unnamed shaper, the shaper name alone for
        a plant with python-control's generic name ``sys[k]``; the names
        joined by commas for a list), so that overlaid ``.plot()`` calls
        get legends that tell the shapers apart, ``title`` reads "Shaped
        response of <plant> with <shaper>" (each part only when named),
        and ``shaper`` holds the `shaper` argument (a Shaper, a Smoother or
        the list).

    Raises
    ------
    TypeError
        For a `plant` or `shaper` of the wrong type, or an unknown keyword.
    ValueError
        For non-uniform `timepts`, an unknown `method`, impulse times off
        the sample grid of a discrete-time plant, a default grid of more
        than 2,000,000 samples (a stiff plant: pass `timepts`), or a bad
        ``shapers.samples_per_period`` default.
    control.ControlMIMONotImplemented
        For a MIMO transfer function (pass a ``StateSpace``).
    control.ControlArgument
        For an `inputs` array without `timepts`, or a builder `plant` or a
        ScheduledShaper without `schedule` (or without `timepts`).
    control.ControlDimension
        For an `inputs` array of the wrong shape, a list of shapers
        whose length is not the number of inputs, or a `schedule` that
        does not give one value per time.

    Warns
    -----
    RoundingWarning
        With ``method='zoh'`` when an impulse time is not a multiple of the
        sample time: the simulated shaper is then :meth:`Shaper.digitize
        <control_shapers.Shaper.digitize>` ``(dt)``, which splits that
        impulse over neighbouring samples (keeping the zeros at the
        design mode of the shaper families, else the amplitude and mean
        time), so the response is that of the digitised shaper.

    Notes
    -----
    The default grid starts at 0 and uses the poles of the plant (their
    undamped natural frequencies :math:`\omega_n = |p|` and decay rates
    :math:`\sigma = -\operatorname{Re} p`, continuous-time equivalents
    :math:`\log(z) / \Delta t` for a discrete plant):

    * resolution ``dt0``: the shortest undamped period
      :math:`2\pi / \max \omega_n` divided by
      ``ct.config.defaults['shapers.samples_per_period']`` (50, an
      integer >= 2, read once per call);
    * sample time: the largest ``dt <= dt0``, at most ten times finer,
      of which every impulse time (of every shaper) is an integer
      multiple (e.g. ``dt = T_1 / n`` for the smallest positive impulse
      time ``T_1``); if there is none, ``dt0`` (and the RoundingWarning
      above).  A discrete plant uses its own sample time.
    * end: the (longest) shaper's duration plus a tail of at least 5
      periods :math:`2\pi / \min \omega_n` of the slowest mode, or the 2 %
      settling time :math:`4 / \min \sigma` of the least damped mode if
      longer, capped at 10 such periods.

    A plant with only poles at the origin uses the shaper's duration as
    time scale.  The number of samples grows as the ratio of the fastest
    to the slowest mode frequency: it is estimated before anything is
    allocated, and above 2,000,000 samples (a stiff plant) the call is
    refused with the estimate; pass `timepts` for such plants.

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> import control_shapers as cs
    >>> wn, zeta = 1.0, 0.1
    >>> K = np.exp(-zeta * np.pi / np.sqrt(1 - zeta**2))
    >>> zv = cs.Shaper(np.array([1, K]) / (1 + K),
    ...                [0, np.pi / (wn * np.sqrt(1 - zeta**2))], name='ZV')
    >>> plant = ct.tf([wn**2], [1, 2 * zeta * wn, wn**2], name='mode')
    >>> resp = cs.shaped_response(plant, zv)
    >>> resp.sysname
    'mode, ZV'
    >>> bool(np.all(np.abs(resp.outputs[resp.time > zv.duration] - 1) < 1e-9))
    True

    Per-input shaping of a two-axis plant (input ``j`` drives axis ``j``):

    >>> axes = ct.append(ct.ss(plant), ct.ss(ct.tf([4], [1, 0.4, 4])))
    >>> zv2 = cs.Shaper(zv.amplitudes, np.asarray(zv.times) / 2, name='ZV2')
    >>> resp = cs.shaped_response(axes, [zv, zv2])
    >>> resp.inputs.shape[0], resp.shaper[1].name
    (2, 'ZV2')
    """
    values = _legacy_keywords(
        kwargs, {"timepts": timepts, "inputs": inputs,
                 "initial_state": initial_state,
                 "return_states": return_states},
        {"timepts": None, "inputs": 1.0, "initial_state": 0,
         "return_states": None})
    timepts, inputs = values["timepts"], values["inputs"]
    initial_state, return_states = (values["initial_state"],
                                    values["return_states"])
    if method not in _METHODS:
        raise ValueError(
            f"method must be 'zoh' or 'continuous', got {method!r}")
    # python-control would read any truthy value ("no") as True.
    transpose = _validate.boolean(transpose, "transpose")
    if return_states is not None:
        return_states = _validate.boolean(return_states, "return_states")
    if schedule is not None or isinstance(shaper, ScheduledShaper) or _is_builder(
            plant):
        return _scheduled_response(plant, shaper, timepts, inputs, schedule,
                                   method, initial_state, return_states,
                                   squeeze, transpose)
    plant_name = getattr(plant, "name", None)
    ss = as_statespace(plant, "plant")
    plant_name = plant_name or ss.name
    shapers, per_input = _shapers(shaper, ss.ninputs)
    discrete = ss.isdtime(strict=True)
    if discrete and method == "continuous":
        raise ValueError(
            "method='continuous' needs a continuous-time plant; "
            "discrete-time plants are simulated as they are")

    user_grid = timepts is not None
    if not user_grid:
        distinct = list({id(s): s for s in shapers}.values())
        timepts, _ = _default_timepts(
            ss, np.concatenate([_impulse_times(s) for s in distinct]),
            max(s.duration for s in distinct), _samples_per_period())
    else:
        timepts, dt = _uniform(timepts)
        if discrete and plant.dt is not True and not np.isclose(
                dt, ss.dt, rtol=_UNIFORM_RTOL, atol=0):
            raise ValueError(
                f"timepts must have the plant's sample time {ss.dt}, "
                f"got spacing {dt}")
    dt = timepts[1] - timepts[0]
    command = _command(inputs, ss.ninputs, timepts.size, transpose,
                       given_timepts=user_grid)
    # A smoother is simulated as its exact FIR at the grid's sample time:
    # the command it gives a ZOH-held input, sampled and held.
    digitized = {id(s): s.digitize(dt) for s in shapers
                 if isinstance(s, Smoother)}
    shapers = [digitized.get(id(s), s) for s in shapers]
    off = _off_grid(shapers if per_input else shapers[:1], dt, discrete,
                    method)
    if not per_input:
        off = off * ss.ninputs

    # A ZOH grid holds the command between samples, so an off-grid impulse
    # goes onto the grid the way Shaper.digitize does it (keeping the
    # zeros at the design mode where the shaper knows it).
    applied = [s.digitize(dt) if method == "zoh" and o else s
               for s, o in zip(shapers, off)]
    if per_input:
        rows = command.reshape(ss.ninputs, -1)
        shaped = np.stack([s.shape(timepts, row)
                           for s, row in zip(applied, rows)])
        shaped = shaped.reshape(command.shape)
    else:
        shaped = applied[0].shape(timepts, command)

    if method == "zoh" and not discrete:
        target = ct.sample_system(ss, dt, 'zoh', name=plant_name)
    else:
        target = ss
    u = shaped.T if (transpose and shaped.ndim == 2) else shaped
    options = {"transpose": transpose, "squeeze": squeeze}
    if return_states is not None:
        # return_x: the name python-control 0.10.1 and 0.10.2 both accept.
        options["return_x"] = return_states
    # Positional time, inputs and initial state: the keyword names changed
    # between python-control 0.10.1 and 0.10.2.
    response = ct.forced_response(target, timepts, u, initial_state,
                                  **options)
    response.sysname, response.title = _names(plant_name, shapers, per_input)
    return ShapedResponse._from(response, shaper=shaper)


def measured_residual_vibration(response, wn, zeta=0.0, *, after=None,
                                output=0, fit_tol=_FIT_TOL):
    r"""Residual vibration ratio measured from a simulated step response.

    For the response of a second-order mode
    :math:`g \omega_n^2 / (s^2 + 2 \zeta \omega_n s + \omega_n^2)` (any
    static gain :math:`g`), from rest, to a shaped step, the output once
    the command is constant is

    .. math::

       y(t) = y_f + e^{-\sigma \tau} (p \cos \omega_d \tau
       + q \sin \omega_d \tau), \qquad \tau = t - t_a,

    with :math:`\sigma = \zeta \omega_n` and the damped frequency
    :math:`\omega_d = \omega_n \sqrt{1 - \zeta^2}`.  The final value
    :math:`y_f` and :math:`p`, :math:`q` are fitted by linear least squares
    to all samples from the fit start :math:`t_a` on (on exact ZOH samples
    the fit is exact to rounding).  The vibration amplitude
    :math:`\sqrt{p^2 + q^2}` at :math:`t_a` is divided by that of the
    unshaped step to the same final value applied at the end :math:`T_n`
    of the shaped command, at the same time after it,
    :math:`|y_f| e^{-\sigma (t_a - T_n)} / \sqrt{1 - \zeta^2}`:

    .. math::

       V = \sqrt{p^2 + q^2} \, \sqrt{1 - \zeta^2} \,
       e^{\sigma (t_a - T_n)} / |y_f|.

    This is the classic (Singer-Seering) ratio returned by
    :meth:`Shaper.residual_vibration
    <control_shapers.Shaper.residual_vibration>`: the shaped vibration
    when the command is complete relative to the unshaped vibration when
    its step is applied.  (Relative to the unshaped step applied at the
    same time as the shaped command, the ratio is larger by
    :math:`e^{\sigma T_n}`.)  For a shaper whose amplitudes do not sum to 1,
    the result is :meth:`~control_shapers.Shaper.residual_vibration`
    divided by :math:`|\sum_i A_i|`.

    Parameters
    ----------
    response : control.TimeResponseData
        A single-trace response from rest, typically of
        :func:`shaped_response` with a step command; other poles of the
        plant that show in `output` spoil the fit.
    wn : float
        Undamped natural frequency of the simulated mode, rad/s.
    zeta : float
        Damping ratio of the simulated mode, in [0, 1).
    after : float, optional
        Earliest fit start in seconds.  Default and minimum: the end of the
        shaped command, ``T_n = timepts[0] + shaper.duration`` for a
        result of :func:`shaped_response` (attribute ``shaper``), else the
        time from which the recorded inputs stay constant.  The fit starts
        at the first sample at or after `after` from which the sampled
        command is constant.
    output : int or str
        The output (index or label) to measure.
    fit_tol : float
        Largest accepted misfit, in (0, inf]: the rms of what the fitted
        mode leaves unexplained, relative to the rms of the signal's
        deviation from its final value (default 0.01).  A misfit below
        :math:`10^{-9} |y_f|` (rounding) is always accepted.  ``np.inf`` accepts
        any fit.

    Returns
    -------
    float
        The residual vibration ratio ``V`` (1.0 = 100 %).

    Raises
    ------
    ValueError
        If `after` is before the end of the command, fewer than 4 samples
        remain, the output settles at zero, or the fit is poor (misfit
        above `fit_tol`): the output then shows dynamics other than the
        mode ``(wn, zeta)`` (other poles of the plant or of a closed loop,
        or a wrong `wn` or `zeta`), and ``V`` would be a wrong number.

    Notes
    -----
    On a closed loop, the mode seen at the output is a closed-loop pole,
    not the open-loop plant's mode: pass the frequency and damping ratio
    of that pole (``ct.damp``), and an output in which the other poles
    have decayed (a later `after`), or the fit is refused.

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> import control_shapers as cs
    >>> half = cs.Shaper([0.5, 0.5], [0.0, np.pi])  # ZV for wn=1, zeta=0
    >>> plant = ct.tf([1.2**2], [1, 0, 1.2**2])      # the mode at 1.2 rad/s
    >>> resp = cs.shaped_response(plant, half)
    >>> V = cs.measured_residual_vibration(resp, 1.2)
    >>> bool(abs(V - half.residual_vibration(1.2)) < 1e-9)
    True
    """
    if not isinstance(response, ct.TimeResponseData):
        raise TypeError("response must be a control.TimeResponseData, got "
                        f"{type(response).__name__}")
    wn = _validate.natural_frequency(wn)
    zeta = _validate.damping_ratio(zeta)
    if not (isinstance(fit_tol, (int, float, np.floating, np.integer))
            and not isinstance(fit_tol, (bool, np.bool_))):
        raise TypeError("fit_tol must be a real number, got "
                        f"{type(fit_tol).__name__}")
    if not fit_tol > 0:
        raise ValueError(f"fit_tol must be in (0, inf], got {fit_tol}")
    t = np.asarray(response.t, dtype=float)
    if response.ntraces > 1:
        raise ValueError("response must hold a single trace")
    index = _validate.channel(output, response.output_labels, "output")
    y = np.asarray(response.y).reshape(response.noutputs, -1)[index]

    # First sample from which the (sampled) command is constant.
    start = 0
    if response.u is not None:
        u = np.asarray(response.u).reshape(response.ninputs, -1)
        changed = np.flatnonzero(np.any(np.diff(u, axis=-1) != 0, axis=0))
        if changed.size:
            start = changed[-1] + 1
    shaper = getattr(response, "shaper", None)
    if isinstance(shaper, (list, tuple)) and shaper and all(
            isinstance(s, Shaper) for s in shaper):
        t_end = t[0] + max(s.duration for s in shaper)
    elif isinstance(shaper, Shaper):
        t_end = t[0] + shaper.duration
    else:
        t_end = t[start]
    tol = 1e-9 * max(1.0, abs(t_end))
    if after is None:
        after = t_end
    else:
        after = _validate.real_scalar(after, "after")
        if after < t_end - tol:
            raise ValueError(
                f"after must be >= the end of the shaped command "
                f"{t_end:.6g} s, got {after}")
    first = max(start, int(np.searchsorted(t, after - tol)))
    if t.size - first < 4:
        raise ValueError(
            "fewer than 4 samples after the end of the command; extend "
            "timepts")
    tau = t[first:] - t[first]
    sigma = zeta * wn
    wd = wn * np.sqrt(1 - zeta ** 2)
    decay = np.exp(-sigma * tau)
    basis = np.column_stack(
        [np.ones_like(tau), decay * np.cos(wd * tau), decay * np.sin(wd * tau)])
    coef, *_ = np.linalg.lstsq(basis, y[first:], rcond=None)
    final, p, q = coef
    if abs(final) <= 1e-12 * max(np.abs(y).max(), 1e-300):
        raise ValueError("the output settles at zero; the residual "
                         "vibration ratio needs a step command")
    _check_fit(y[first:], basis @ coef, final, wn, zeta, fit_tol)
    ratio = (np.hypot(p, q) * np.sqrt(1 - zeta ** 2)
             * np.exp(sigma * (t[first] - t_end)) / abs(final))
    return float(ratio)


def _check_fit(y, fitted, final, wn, zeta, fit_tol):
    """Refuse a fit that leaves more than `fit_tol` of the signal's
    deviation from its final value unexplained (rms)."""
    misfit = np.sqrt(np.mean((y - fitted) ** 2))
    if misfit <= 1e-9 * abs(final):
        return
    signal = np.sqrt(np.mean((y - final) ** 2))
    if misfit > fit_tol * signal:
        raise ValueError(
            f"poor fit: the mode wn = {wn:.6g} rad/s, zeta = {zeta:.4g} "
            f"leaves {100 * misfit / signal:.3g} % (rms) of the output's "
            f"deviation from its final value unexplained (fit_tol = "
            f"{fit_tol:g}); the output shows other dynamics (other poles, "
            "e.g. of a closed loop, or a wrong wn or zeta), so the ratio "
            "would be wrong: pass the pole that shows (ct.damp), a later "
            "after=, or fit_tol=np.inf to accept the fit")


# -- validation by simulation --------------------------------------------------

def bangbang_response(plant, profile, *, samples_per_segment=20, tail=0.0,
                      initial_state=0, return_states=None, squeeze=None,
                      **kwargs):
    """Simulate a plant driven by a bang-bang profile, exactly.

    Every constant segment of the profile (and an optional tail at rest
    input after the final time) is simulated with ``ct.forced_response``
    of the plant ZOH-discretised (``ct.sample_system(plant, dt, 'zoh')``) at
    a sample time ``dt`` that divides the segment, so the switch times lie
    on the grid and the result is exact (to rounding) for any switch
    times; the segments are joined into one response.

    Parameters
    ----------
    plant : control.StateSpace, control.TransferFunction or MechanicalSystem
        Continuous-time plant with one input (a MechanicalSystem is
        converted with ``to_ss()``; its outputs are the displacements).
    profile : BangBang
        The command.
    samples_per_segment : int
        Samples of each constant segment (>= 1).
    tail : float
        Seconds simulated after the final time with ``u = 0`` (>= 0).
    initial_state : float or array_like
        Initial state (default rest).
    return_states, squeeze : bool, optional
        As for ``ct.forced_response``.
    **kwargs
        python-control 0.10's other names: ``X0`` and ``return_x``
        (aliases of `initial_state` and `return_states`) and the legacy
        ``x0`` (``PendingDeprecationWarning``), as in
        :func:`shaped_response`.

    Returns
    -------
    ShapedResponse
        A ``ct.TimeResponseData`` with increasing times (uniform within
        each segment, switch times and the final time included), outputs,
        states and the input (right-continuous: at a switch time it has
        the new level, and 0 at the end); ``profile`` holds the profile.

    Examples
    --------
    >>> import numpy as np
    >>> import control as ct
    >>> import control_shapers as cs
    >>> mass = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0)
    >>> resp = cs.bangbang_response(mass, cs.BangBang([1.0], 2.0))
    >>> np.round(resp.states[:, -1], 12) + 0.0
    array([1., 0.])
    """
    values = _legacy_keywords(
        kwargs, {"initial_state": initial_state,
                 "return_states": return_states},
        {"initial_state": 0, "return_states": None})
    initial_state, return_states = (values["initial_state"],
                                    values["return_states"])
    if return_states is not None:
        return_states = _validate.boolean(return_states, "return_states")
    sys = as_statespace(plant, "plant")
    if not sys.isctime():
        raise ValueError("plant must be a continuous-time system")
    if sys.ninputs != 1:
        raise ct.ControlDimension(f"plant must have one input, got "
                                  f"{sys.ninputs}")
    if not isinstance(profile, BangBang):
        raise TypeError("profile must be a control_shapers.BangBang")
    nseg = _validate.count(samples_per_segment, "samples_per_segment")
    tail = _validate.nonnegative(tail, "tail")
    edges = np.concatenate([[0.0], profile.switch_times, [profile.t_final]])
    levels = list(profile.levels)
    if tail > 0:
        edges = np.append(edges, profile.t_final + tail)
        levels.append(0.0)
    try:
        x = np.broadcast_to(np.asarray(initial_state, dtype=float),
                            (sys.nstates,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"initial_state must be a number or {sys.nstates} "
                         "numbers (one per state)") from None
    if not np.all(np.isfinite(x)):
        raise ValueError("initial_state must be finite")
    times, outs, states, inputs = [], [], [], []
    for lo, hi, lv in zip(edges[:-1], edges[1:], levels):
        if hi - lo <= 1e-14 * max(1.0, profile.t_final):
            continue
        dt = (hi - lo) / nseg
        dsys = ct.sample_system(sys, dt, "zoh", name=sys.name)
        t = np.arange(nseg + 1) * dt
        resp = ct.forced_response(dsys, t, np.full(t.size, lv), x,
                                  return_x=True, squeeze=False)
        # Keep the segment's end point only as the next segment's start
        # (the same state, with the new level: u is right-continuous).
        times.append(lo + t[:-1])
        outs.append(resp.outputs[:, :-1])
        states.append(resp.states[:, :-1])
        inputs.append(np.full((1, nseg), lv))
        x = resp.states[:, -1]
    # The last point: the end of the simulation, input 0 after T_f.
    last = np.asarray(dsys.C) @ x
    times.append([edges[-1]])
    outs.append(np.asarray(last, dtype=float).reshape(-1, 1))
    states.append(x.reshape(-1, 1))
    inputs.append(np.zeros((1, 1)))
    data = ct.TimeResponseData(
        np.concatenate(times), np.concatenate(outs, axis=1),
        np.concatenate(states, axis=1), np.concatenate(inputs, axis=1),
        sysname=sys.name, title="Bang-bang response"
        + (f" of {_reader_name(sys.name)}" if _reader_name(sys.name) else "")
        + (f" with {profile.name}" if profile.name else ""),
        return_x=return_states, squeeze=squeeze, plot_inputs=True,
        output_labels=sys.output_labels, state_labels=sys.state_labels,
        input_labels=sys.input_labels)
    return ShapedResponse._from(data, profile=profile)


# -- a plant that moves with a scheduling variable ---------------------------
def _schedule_values(schedule, timepts):
    """The scheduling variable at every time of the grid."""
    if callable(schedule):
        schedule = schedule(timepts.copy())
    s = _validate.real_array(schedule, "schedule", finite=True)
    if s.ndim == 0:
        s = np.full(timepts.size, float(s))
    if s.shape != timepts.shape:
        raise ct.ControlDimension(f"schedule must give one value per time "
                                  f"({timepts.size}), got shape {s.shape}")
    return s


def _frozen_plants(build, values):
    """(A, B, C, D) stacked over the distinct scheduling values."""
    matrices, first = [], None
    for v in values.tolist():
        ss = as_statespace(build(v), "plant(s)")
        if ss.isdtime(strict=True):
            raise ValueError("plant(s) must be continuous-time with a "
                             "schedule")
        if ss.ninputs != 1:
            raise ct.ControlMIMONotImplemented(
                "a scheduled plant must have one input")
        shape = (ss.nstates, ss.noutputs)
        if first is None:
            first = (shape, ss)
        elif shape != first[0]:
            raise ValueError(
                f"plant(s) must have the same states and outputs for every "
                f"s: {first[0]} at s={values[0]!r}, {shape} at s={v!r}")
        matrices.append((ss.A, ss.B, ss.C, ss.D))
    A, B, C, D = (np.stack([np.asarray(m[i], dtype=float)
                            for m in matrices]) for i in range(4))
    return A, B, C, D, first[1]


def _ltv_zoh(A, B, C, D, which, dt, u, x0):
    """Exact states and outputs of the piecewise-constant system
    (matrices ``which[k]`` on ``[t_k, t_k+1)``) under the held input."""
    count, n = A.shape[0], A.shape[1]
    block = np.zeros((count, n + 1, n + 1))
    block[:, :n, :n] = A
    block[:, :n, n:] = B
    # Van Loan: expm([[A, B], [0, 0]] dt) holds e^{A dt} and its input
    # integral; one batched exponential per distinct s.
    E = scipy.linalg.expm(block * dt)
    Phi, Gam = E[:, :n, :n], E[:, :n, n]
    x = np.empty((u.size, n))
    x[0] = x0
    for k in range(u.size - 1):
        j = which[k]
        x[k + 1] = Phi[j] @ x[k] + Gam[j] * u[k]
    y = np.einsum("kij,kj->ki", C[which], x) + D[which][:, :, 0] * u[:, None]
    return x.T, y.T


def _is_builder(plant):
    """True for a callable that is not a system (a system is callable
    too: its frequency response)."""
    return callable(plant) and not isinstance(plant, ct.InputOutputSystem) \
        and not hasattr(plant, "to_ss")


def _scheduled_response(build, shaper, timepts, inputs, schedule, method,
                        initial_state, return_states, squeeze, transpose):
    """shaped_response of a plant built from a schedule (see there)."""
    if schedule is None:
        raise ct.ControlArgument("a ScheduledShaper or a builder plant(s) "
                                 "needs the schedule (schedule=...) of s")
    if not _is_builder(build):
        raise TypeError("plant must be a builder plant(s) when a schedule "
                        f"is given, got {type(build).__name__}")
    if method != "zoh":
        raise ValueError("method must be 'zoh' with a schedule (the exact "
                         "piecewise-constant simulation)")
    if timepts is None:
        raise ct.ControlArgument("timepts must be given with a schedule")
    timepts, dt = _uniform(timepts)
    s = _schedule_values(schedule, timepts)
    values, which = np.unique(s, return_inverse=True)
    A, B, C, D, first = _frozen_plants(build, values)
    command = _command(inputs, 1, timepts.size, transpose,
                       given_timepts=True).reshape(-1)
    if isinstance(shaper, ScheduledShaper):
        shaped = shaper.shape(timepts, command, s)
    else:
        shapers, _ = _shapers(shaper, 1)
        if _off_grid(shapers, dt, False, "zoh")[0]:
            shapers = [shapers[0].digitize(dt)]
        shaped = shapers[0].shape(timepts, command)
    x0 = np.broadcast_to(_validate.real_array(
        initial_state, "initial_state", finite=True),
        (A.shape[1],)).astype(float)
    x, y = _ltv_zoh(A, B, C, D, which.reshape(-1), dt, shaped, x0)
    name = _reader_name(getattr(first, "name", None))
    label = getattr(shaper, "name", None)
    response = ct.TimeResponseData(
        timepts, y, x, shaped[np.newaxis, :], issiso=y.shape[0] == 1,
        output_labels=first.output_labels, state_labels=first.state_labels,
        input_labels=first.input_labels, transpose=transpose,
        return_x=bool(return_states), squeeze=squeeze,
        sysname=", ".join(n for n in (name, label) if n) or "plant",
        title="Scheduled response" + (f" of {name}" if name else "")
        + (f" with {label}" if label else ""))
    return ShapedResponse._from(response, shaper=shaper)
