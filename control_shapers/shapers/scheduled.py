r"""A shaper that follows a measured scheduling variable.

:class:`ScheduledShaper` splits the range of a scheduling variable ``s``
(a rope length, a payload, a joint angle: anything the controller knows at
run time) into cells and gives each cell its own shaper.  A command is
shaped *by increments*: each increment ``u[k] - u[k-1]`` of the command is
shaped by the shaper of the cell that ``s[k]`` is in when it arrives, and
keeps that shaper until it is fully delivered.  A switch of cell therefore
never moves the output by itself; only new increments do.

On a sample grid of ``dt`` the shaped command is

:math:`y[k] = \sum_m \sum_j c_{mj} U_m[k - d_{mj}]`,

where ``c_mj`` and ``d_mj`` are the taps (coefficients and integer delays)
of cell ``m``'s shaper and ``U_m[k]`` is the running sum of the increments
that arrived in cell ``m`` up to sample ``k``.  :meth:`ScheduledShaper.shape`
computes it for a whole command,
:class:`~control_shapers.deploy.ScheduledStreamingShaper` sample by sample,
and :meth:`ScheduledShaper.to_c` writes the same filter as C99; all three
add the same terms in the same order and agree bit for bit.
"""

import json
import numbers
import re

import numpy as np

from .. import _validate
from ._export import (
    _MAX_BUFFER_SIZE,
    _c_double,
    _check_c_name,
    _decoded,
    _from_json,
    _header,
    _impulse_data,
    _parsed,
    _sample_taps,
)
from .shaper import Shaper
from .smoother import Smoother

__all__ = ["ScheduledShaper"]

JSON_FORMAT = "control_shapers.ScheduledShaper"
JSON_VERSION = 1
_JSON_KEYS = ("format", "version", "name", "edges", "shapers")


def _read_shaper(item):
    amplitudes, times, name, poles = _from_json(json.dumps(item,
                                                           allow_nan=False))
    return Shaper._plain(amplitudes, times, name, poles)


# The reader of each kind of cell document, by its "format"; a kernel type
# with its own to_json / from_json adds its reader here.
_CELL_READERS = {
    "control_shapers.Shaper": _read_shaper,
    "control_shapers.Smoother":
        lambda item: Smoother.from_json(json.dumps(item, allow_nan=False)),
}


def _edges(values, argname="edges"):
    """Finite, strictly increasing 1-D cell edges (at least two)."""
    edges = _validate.real_array(values, argname, finite=True)
    if edges.ndim != 1 or edges.size < 2:
        raise ValueError(f"{argname} must be a 1-D array of at least two "
                         f"cell edges, got shape {edges.shape}")
    if np.any(np.diff(edges) <= 0):
        raise ValueError(f"{argname} must be strictly increasing")
    return edges.astype(float)


def _check_cell(shaper, argname):
    """A cell's shaper: impulses (``amplitudes`` and ``times``) or a
    kernel with a ``taps(dt)`` method (a smoother), and a ``duration``."""
    if hasattr(shaper, "amplitudes") or not callable(
            getattr(shaper, "taps", None)):
        _impulse_data(shaper, argname)
    duration = getattr(shaper, "duration", None)
    if isinstance(duration, bool) or not isinstance(
            duration, (numbers.Real, np.floating)) or not np.isfinite(
            duration) or duration < 0:
        raise TypeError(f"{argname} must have a finite duration >= 0 "
                        "(seconds)")


def _kernel_taps(shaper, dt, argname):
    """(delays, coefficients) of a kernel's ``taps(dt)``, checked as
    untrusted: integer delays >= 0, strictly increasing, finite
    coefficients."""
    delays, coefficients = shaper.taps(dt)
    delays = np.asarray(delays)
    coefficients = _validate.real_array(coefficients,
                                        f"{argname}.taps coefficients",
                                        finite=True)
    if (delays.ndim != 1 or delays.size == 0 or delays.dtype.kind not in "iu"
            or coefficients.shape != delays.shape or np.any(delays < 0)
            or np.any(np.diff(delays) <= 0)
            or delays[-1] >= _MAX_BUFFER_SIZE):
        raise ValueError(f"{argname}.taps(dt) must return increasing "
                         "integer delays >= 0 and one coefficient each")
    return delays.astype(np.int64), coefficients.astype(float)


def _cell_taps(shapers, dt):
    """(delays, coefficients) of every cell's FIR filter at `dt`."""
    out = []
    for m, shaper in enumerate(shapers):
        argname = f"shapers[{m}]"
        if hasattr(shaper, "amplitudes") or not callable(
                getattr(shaper, "taps", None)):
            amplitudes, times = _impulse_data(shaper, argname)
            out.append(_sample_taps(amplitudes, times, dt))
        else:
            out.append(_kernel_taps(shaper, dt, argname))
    return out


def _schedule_cells(edges, schedule, argname="schedule"):
    """Cell index of every value of `schedule` (clipped to the end cells)."""
    s = _validate.real_array(schedule, argname, finite=True)
    return np.searchsorted(edges[1:-1], s, side="right")


def _run(taps, size, sums, head, previous, block, cells):
    """Shape `block` (increments by cell `cells`) from the state
    (`sums`: (ncells, size) rings of running sums, newest at `head`;
    `previous`: the last input).  Returns the outputs and the new state
    (`sums` holds its newest value at index ``size - 1``)."""
    n = block.size
    du = np.diff(np.concatenate([[previous], block]))
    out = np.zeros(n)
    new_sums = np.empty_like(sums)
    order = (head + 1 + np.arange(1, size)) % size
    # Cell by cell, in the order of the streaming step's sum (cells, then
    # taps by increasing delay); one cell's history at a time.
    for m, (delays, coefficients) in enumerate(taps):
        # The same additions as the streaming step: the running sum plus
        # this sample's increment where it is this cell's, else plus 0.
        increments = np.where(cells == m, du, 0.0)
        running = np.add.accumulate(np.concatenate([[sums[m, head]],
                                                    increments]))[1:]
        history = np.concatenate([sums[m, order], running])
        for coefficient, delay in zip(coefficients.tolist(),
                                      delays.tolist()):
            start = size - 1 - delay
            out += coefficient * history[start:start + n]
        new_sums[m] = history[-size:]
    return out, new_sums, float(block[-1])


class ScheduledShaper:
    """Shapers over the cells of a scheduling variable.

    Cell ``m`` is ``edges[m] <= s < edges[m + 1]``; a value below the
    first edge uses the first cell and one at or above the last edge the
    last cell.  The command's increments are shaped each with the shaper
    of its cell when it arrives (see the module notes), so a constant
    command stays constant through any switch of cell.

    Parameters
    ----------
    edges : array_like
        Cell edges in the units of the scheduling variable, strictly
        increasing (``ncells + 1`` finite values).
    shapers : sequence of Shaper
        One shaper per cell: any object with a ``duration`` (seconds) and
        either ``amplitudes`` and ``times`` (seconds; an impulse shaper)
        or a ``taps(dt)`` method returning the increasing integer delays
        and coefficients of its FIR filter at sample time ``dt`` (a
        kernel, such as a smoother).
    name : str, optional
        Name of the scheduled shaper.

    Attributes
    ----------
    edges : ndarray
        The cell edges (read-only).
    shapers : tuple
        The shaper of each cell.
    name : str or None
        The name.
    num_cells : int
        Number of cells.
    duration : float
        The longest duration of the cells' shapers, in seconds.

    Raises
    ------
    ValueError
        If the edges are not finite and strictly increasing or the number
        of shapers is not ``len(edges) - 1``.
    TypeError
        If a shaper has no ``amplitudes`` and ``times``, or `name` is not
        a string.

    Notes
    -----
    With positive shapers (amplitudes >= 0, summing to 1) a monotone
    command gives a monotone shaped command between the command's
    first and last values, whatever the schedule.  A command that goes
    back and forth while the schedule switches to a shorter shaper can
    leave that range by a fraction of its increments: an earlier
    increment, still being delivered by the longer shaper, is overtaken
    by a later one of the opposite sign.

    Examples
    --------
    Two ZV shapers, for s below and above 1:

    >>> import numpy as np
    >>> import control_shapers as cs
    >>> sched = cs.ScheduledShaper([0.0, 1.0, 2.0],
    ...                            [cs.ZV(2.0).digitize(0.01),
    ...                             cs.ZV(1.0).digitize(0.01)])
    >>> sched.num_cells, int(sched.cell(1.5))
    (2, 1)
    >>> t = np.arange(400) * 0.01
    >>> y = sched.shape(t, 1.0, np.where(t < 1.0, 0.5, 1.5))
    >>> round(float(y[0]), 3), round(float(y[-1]), 12)
    (0.5, 1.0)
    """

    def __init__(self, edges, shapers, *, name=None):
        edges = _edges(edges)
        if isinstance(shapers, (str, bytes)) or hasattr(
                shapers, "amplitudes") or not hasattr(shapers, "__len__"):
            raise TypeError("shapers must be a sequence of shapers, got "
                            f"{type(shapers).__name__}")
        shapers = tuple(shapers)
        if len(shapers) != edges.size - 1:
            raise ValueError(f"shapers must hold one shaper per cell "
                             f"({edges.size - 1}), got {len(shapers)}")
        for m, shaper in enumerate(shapers):
            _check_cell(shaper, f"shapers[{m}]")
        if name is not None and not isinstance(name, str):
            raise TypeError(f"name must be a string, got "
                            f"{type(name).__name__}")
        edges.setflags(write=False)
        self._edges = edges
        self._shapers = shapers
        self._name = name

    @property
    def edges(self):
        """Cell edges (read-only array, strictly increasing)."""
        return self._edges.view()

    @property
    def shapers(self):
        """The shaper of each cell (a tuple)."""
        return self._shapers

    @property
    def name(self):
        """Name of the scheduled shaper (or None)."""
        return self._name

    @property
    def num_cells(self):
        """Number of cells."""
        return len(self._shapers)

    @property
    def duration(self):
        """The longest duration of the cells' shapers, in seconds."""
        return max(float(s.duration) for s in self._shapers)

    def __len__(self):
        return len(self._shapers)

    def __repr__(self):
        edges = np.array2string(self._edges, precision=6, separator=", ")
        name = f", name={self._name!r}" if self._name else ""
        return (f"ScheduledShaper({edges}, {self.num_cells} cells, "
                f"duration {self.duration:.6g} s{name})")

    def cell(self, s):
        """Index of the cell of each scheduling value.

        Parameters
        ----------
        s : float or array_like
            Values of the scheduling variable (finite).

        Returns
        -------
        int or ndarray of int
            The cell of each value (first cell below ``edges[0]``, last at
            or above ``edges[-1]``).

        Examples
        --------
        >>> import control_shapers as cs
        >>> sched = cs.ScheduledShaper([0, 1, 2], [cs.ZV(2.0), cs.ZV(1.0)])
        >>> sched.cell([-1.0, 0.5, 1.0, 3.0]).tolist()
        [0, 0, 1, 1]
        """
        return _schedule_cells(self._edges, s, "s")

    def shaper_at(self, s):
        """The shaper in force at one scheduling value.

        Parameters
        ----------
        s : float
            Value of the scheduling variable (finite).

        Returns
        -------
        Shaper
            The shaper of the cell of `s`.

        Examples
        --------
        >>> import control_shapers as cs
        >>> sched = cs.ScheduledShaper([0, 1, 2], [cs.ZV(2.0), cs.ZV(1.0)])
        >>> sched.shaper_at(1.5) is sched.shapers[1]
        True
        """
        return self._shapers[int(self.cell(_validate.real_scalar(s, "s")))]

    def taps(self, dt):
        """The FIR taps of every cell at sample time `dt`.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0); every impulse time of every
            cell must be a multiple of it (``Shaper.digitize(dt)``).

        Returns
        -------
        list of (ndarray of int, ndarray)
            Per cell, the increasing integer delays and their
            coefficients.

        Examples
        --------
        >>> import control_shapers as cs
        >>> sched = cs.ScheduledShaper([0, 1, 2], [cs.ZV(2.0).digitize(0.01),
        ...                                        cs.ZV(1.0).digitize(0.01)])
        >>> [d.tolist() for d, _ in sched.taps(0.01)]
        [[0, 157, 158], [0, 314, 315]]
        """
        return _cell_taps(self._shapers, _validate.positive(dt, "dt"))

    def shape(self, timepts, inputs, schedule):
        """Shape a command by increments on a uniform grid.

        Parameters
        ----------
        timepts : array_like
            Uniform, increasing time grid in seconds (at least two
            points); every impulse time of every cell must be a multiple
            of its spacing.
        inputs : float or array_like
            The command: a number is a step from ``timepts[0]`` on, an
            array has one value per time (the command before the grid is
            zero).
        schedule : float or array_like
            The scheduling variable at each time (a number is constant).

        Returns
        -------
        ndarray
            The shaped command at `timepts`, equal bit for bit to
            :class:`~control_shapers.deploy.ScheduledStreamingShaper`'s
            output for the same samples.

        Examples
        --------
        >>> import numpy as np
        >>> import control_shapers as cs
        >>> zv = cs.ZV(1.0).digitize(0.01)
        >>> sched = cs.ScheduledShaper([0, 1], [zv])
        >>> t = np.arange(500) * 0.01
        >>> bool(np.allclose(sched.shape(t, 1.0, 0.5), zv.shape(t, 1.0)))
        True
        """
        timepts = _validate.real_array(timepts, "timepts", finite=True)
        if timepts.ndim != 1 or timepts.size < 2:
            raise ValueError("timepts must be a 1-D array of at least two "
                             f"times, got shape {timepts.shape}")
        steps = np.diff(timepts)
        dt = float(steps[0])
        if dt <= 0 or not np.allclose(steps, dt, rtol=1e-9, atol=0):
            raise ValueError("timepts must be uniform and increasing")
        n = timepts.size
        command = _validate.real_array(inputs, "inputs", finite=True)
        if command.ndim == 0:
            command = np.full(n, float(command))
        s = _validate.real_array(schedule, "schedule", finite=True)
        if s.ndim == 0:
            s = np.full(n, float(s))
        for arr, argname in ((command, "inputs"), (s, "schedule")):
            if arr.shape != (n,):
                raise ValueError(f"{argname} must have one value per time "
                                 f"({n}), got shape {arr.shape}")
        taps = self.taps(dt)
        size = max(int(d[-1]) for d, _ in taps) + 1
        out, _, _ = _run(taps, size, np.zeros((len(taps), size)), 0, 0.0,
                         command.astype(float), self.cell(s))
        return out

    # -- export ---------------------------------------------------------
    def to_json(self, *, indent=None):
        """The scheduled shaper as a JSON document.

        Parameters
        ----------
        indent : int, optional
            Indentation of the document (as in :func:`json.dumps`).

        Returns
        -------
        str
            A JSON object with ``format``
            (``"control_shapers.ScheduledShaper"``), ``version`` (1),
            ``name``, ``edges`` and ``shapers`` (one shaper document of
            :meth:`Shaper.to_json <control_shapers.Shaper.to_json>` per
            cell, as an object); the round trip is exact.

        Examples
        --------
        >>> import control_shapers as cs
        >>> sched = cs.ScheduledShaper([0, 1, 2], [cs.ZV(2.0), cs.ZV(1.0)])
        >>> back = cs.ScheduledShaper.from_json(sched.to_json())
        >>> bool((back.edges == sched.edges).all()), back.num_cells
        (True, 2)
        """
        if indent is not None:
            indent = _validate.count(indent, "indent", minimum=0)
        documents = []
        for m, shaper in enumerate(self._shapers):
            if not hasattr(shaper, "to_json"):
                raise TypeError(f"shapers[{m}] has no to_json method")
            documents.append(json.loads(shaper.to_json()))
        document = {"format": JSON_FORMAT, "version": JSON_VERSION,
                    "name": self._name, "edges": self._edges.tolist(),
                    "shapers": documents}
        return json.dumps(document, indent=indent, allow_nan=False)

    @classmethod
    def from_json(cls, text):
        """Read a scheduled shaper written by :meth:`to_json`.

        Parameters
        ----------
        text : str
            The JSON document (untrusted input: every field is checked).

        Returns
        -------
        ScheduledShaper
            With plain :class:`Shaper` cells, bit-identical to the
            document's.

        Raises
        ------
        ValueError
            If `text` is not JSON, a key is missing, unknown or of the
            wrong type, the format or version is not this release's, or
            a cell's shaper document is invalid.
        TypeError
            If `text` is not a string.

        Examples
        --------
        >>> import control_shapers as cs
        >>> text = cs.ScheduledShaper([0, 1], [cs.ZV(1.0)]).to_json()
        >>> cs.ScheduledShaper.from_json(text).shapers[0].name
        'ZV'
        """
        document = _document(text)
        shapers = []
        for m, item in enumerate(document["shapers"]):
            if not isinstance(item, dict):
                raise ValueError(f"'shapers'[{m}] must be a shaper document "
                                 "(a JSON object)")
            reader = _CELL_READERS.get(item.get("format"))
            if reader is None:
                raise ValueError(
                    f"'shapers'[{m}]: 'format' must be one of "
                    f"{sorted(_CELL_READERS)}, got {item.get('format')!r}")
            try:
                shapers.append(reader(item))
            except (ValueError, TypeError) as err:
                raise ValueError(f"'shapers'[{m}]: {err}") from None
        try:
            return cls(document["edges"], shapers, name=document["name"])
        except (ValueError, TypeError) as err:
            raise ValueError(f"invalid scheduled shaper document: {err}") \
                from None

    def to_c(self, dt, name="scheduled_shaper"):
        """A self-contained C99 header running the scheduled filter.

        The header defines ``NAME_state``, ``void NAME_init(NAME_state *)``
        and ``double NAME_step(NAME_state *, double u, double s)``, which
        reproduces :class:`~control_shapers.deploy.ScheduledStreamingShaper`
        bit for bit under any standard-conforming compiler flags (same
        terms, same order, no product fused into a multiply-add, as in
        :meth:`Shaper.to_c <control_shapers.Shaper.to_c>`).  A NaN `s`
        selects the first cell.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0); every impulse time must be a
            multiple of it.
        name : str, optional
            C identifier prefixed to every name; macros in upper case.

        Returns
        -------
        str
            The header's text.

        Raises
        ------
        ValueError
            If `dt` is not > 0, an impulse time is off the grid, or
            `name` is not a valid C identifier.

        Examples
        --------
        >>> import control_shapers as cs
        >>> sched = cs.ScheduledShaper([0, 1, 2], [cs.ZV(2.0).digitize(0.01),
        ...                                        cs.ZV(1.0).digitize(0.01)])
        >>> header = sched.to_c(0.01, name="crane")
        >>> "#define CRANE_NCELLS 2" in header
        True
        """
        dt = _validate.positive(dt, "dt")
        return _to_c(self._edges, self.taps(dt), dt, _check_c_name(name),
                     self._name)


def _document(text):
    """The checked top level of a scheduled shaper's JSON document (the
    limits and faults of a shaper document's parser)."""
    document = _parsed(_decoded(text), _JSON_KEYS, "scheduled shaper")
    _header(document, JSON_FORMAT, JSON_VERSION)
    edges = document["edges"]
    if not isinstance(edges, list) or not all(
            isinstance(v, numbers.Real) and not isinstance(v, bool)
            for v in edges):
        raise ValueError("'edges' must be a list of numbers")
    if not isinstance(document["shapers"], list):
        raise ValueError("'shapers' must be a list of shaper documents")
    return document


def _to_c(edges, taps, dt, name, title):
    """The C99 header of the scheduled filter (see ScheduledShaper.to_c)."""
    macro = name.upper()
    guard = f"CONTROL_SHAPERS_{macro}_H"
    ncells = len(taps)
    size = max(int(d[-1]) for d, _ in taps) + 1
    first = np.concatenate([[0], np.cumsum([d.size for d, _ in taps])])
    coefficients = np.concatenate([c for _, c in taps])
    delays = np.concatenate([d for d, _ in taps])
    described = (" " + re.sub(r"[^A-Za-z0-9 _.,+*()^=:-]", "_", title)
                 if title else "")
    edge_lines = ",\n".join(f"        {_c_double(e)}" for e in edges)
    coefficient_lines = ",\n".join(f"        {_c_double(c)}"
                                   for c in coefficients)
    delay_lines = ", ".join(f"{int(d)}L" for d in delays)
    first_lines = ", ".join(str(int(f)) for f in first)
    return f"""\
/* {name}.h: scheduled input shaper{described} as a real-time filter (C99).
 *
 * Generated by control_shapers.  {ncells} cell(s) of the scheduling
 * variable s, cell m for edges[m] <= s < edges[m + 1] (the end cells
 * extend to +-infinity; a NaN s selects cell 0).  Each increment of the
 * command is shaped with the taps of its cell when it arrives:
 * y[k] = sum_m sum_j c[j] U_m[k - d[j]], U_m the running sum of cell m's
 * increments.  Sample time {_c_double(dt)} s.  Terms are added in the order
 * of ScheduledStreamingShaper, and each product is stored to a volatile
 * before it is added, so that no compiler can fuse them into multiply-adds
 * (whatever the dialect or -ffp-contract): the output is bit-identical to
 * Python's.
 *
 *     {name}_state state;
 *     {name}_init(&state);
 *     y = {name}_step(&state, u, s);   once per sample
 */
#ifndef {guard}
#define {guard}

#define {macro}_NCELLS {ncells}
#define {macro}_NTAPS {coefficients.size}
#define {macro}_BUFFER_SIZE {size}L
#define {macro}_DT {_c_double(dt)}

/* Per cell, the last {macro}_BUFFER_SIZE running sums, a ring; head is
 * the newest.  previous is the last input. */
typedef struct {{
    double sums[{macro}_NCELLS][{macro}_BUFFER_SIZE];
    double previous;
    long head;
}} {name}_state;

static inline void {name}_init({name}_state *state)
{{
    long i;
    int m;
    for (m = 0; m < {macro}_NCELLS; ++m) {{
        for (i = 0; i < {macro}_BUFFER_SIZE; ++i) {{
            state->sums[m][i] = 0.0;
        }}
    }}
    state->previous = 0.0;
    state->head = 0;
}}

static inline double {name}_step({name}_state *state, double u, double s)
{{
    static const double edges[{macro}_NCELLS + 1] = {{
{edge_lines}
    }};
    static const double coefficients[{macro}_NTAPS] = {{
{coefficient_lines}
    }};
    static const long delays[{macro}_NTAPS] = {{{delay_lines}}};
    static const int first[{macro}_NCELLS + 1] = {{{first_lines}}};
    double du = u - state->previous;
    double y = 0.0;
    volatile double product;
    long index;
    long previous_head = state->head;
    int cell = 0;
    int m;
    int j;
    while (cell < {macro}_NCELLS - 1 && s >= edges[cell + 1]) {{
        ++cell;
    }}
    state->previous = u;
    state->head = (state->head + 1) % {macro}_BUFFER_SIZE;
    for (m = 0; m < {macro}_NCELLS; ++m) {{
        state->sums[m][state->head] = state->sums[m][previous_head]
            + (m == cell ? du : 0.0);
    }}
    for (m = 0; m < {macro}_NCELLS; ++m) {{
        for (j = first[m]; j < first[m + 1]; ++j) {{
            index = state->head - delays[j];
            if (index < 0) {{
                index += {macro}_BUFFER_SIZE;
            }}
            product = coefficients[j] * state->sums[m][index];
            y += product;
        }}
    }}
    return y;
}}

#endif /* {guard} */
"""
