r"""The sample grid and the file formats of a shaper (private).

A shaper whose impulse times are on the sample grid, :math:`T_i = n_i \,\mathrm{d}t`, is
the FIR filter :math:`y[k] = \sum_i A_i u[k - n_i]`: :func:`_sample_taps` gives
its taps, which :class:`~control_shapers.StreamingShaper` runs and
:meth:`to_c` writes as a self-contained C99 header; :meth:`to_json` and
:meth:`from_json` write and read the shaper as a JSON document.
:class:`_ExportMixin` gives those methods to the shaper class (which
provides ``_plain``, ``_amplitudes``, ``_times``, ``_name`` and
``_zeros_at``).  The functions work on plain arrays and on any object with
``amplitudes`` and ``times``.
"""

import json
import math
import numbers
import re

import numpy as np

from .. import _validate

__all__ = []

# An impulse time is on the grid if it is within this fraction of a
# sample of n dt (the rounding of n * dt itself is allowed on top).
_GRID_TOL = 1e-9
_ROUNDING_SLACK = 16 * np.finfo(float).eps
# The longest ring buffer, in samples (128 MiB of doubles), that a
# StreamingShaper allocates and a header of to_c declares: a shaper read
# from an untrusted document can make neither allocate more (and a C long
# indexes it).  A longer filter needs a larger dt.
_MAX_BUFFER_SIZE = 2 ** 24

JSON_FORMAT = "control_shapers.Shaper"
JSON_VERSION = 1
_JSON_KEYS = ("format", "version", "name", "amplitudes", "times",
              "design_poles")

_C_KEYWORDS = frozenset((
    "auto", "break", "case", "char", "const", "continue", "default", "do",
    "double", "else", "enum", "extern", "float", "for", "goto", "if",
    "inline", "int", "long", "register", "restrict", "return", "short",
    "signed", "sizeof", "static", "struct", "switch", "typedef", "union",
    "unsigned", "void", "volatile", "while", "_Bool", "_Complex",
    "_Imaginary"))
_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


# -- the sample grid ---------------------------------------------------------
def _impulse_data(shaper, argname="shaper"):
    """Amplitudes and times (seconds) of a shaper-like object, checked."""
    try:
        amplitudes = shaper.amplitudes
        times = shaper.times
    except AttributeError:
        raise TypeError(f"{argname} must have 'amplitudes' and 'times' "
                        "(a control_shapers.Shaper), got "
                        f"{type(shaper).__name__}") from None
    amplitudes = _real_vector(amplitudes, f"{argname}.amplitudes")
    times = _real_vector(times, f"{argname}.times")
    if amplitudes.size != times.size or amplitudes.size == 0:
        raise ValueError(f"{argname}.amplitudes and {argname}.times must "
                         "have the same non-zero length, got "
                         f"{amplitudes.size} and {times.size}")
    if np.any(times < 0):
        raise ValueError(f"{argname}.times must be >= 0")
    return amplitudes, times


def _real_vector(values, argname):
    arr = _validate.real_array(values, argname, finite=True)
    if arr.ndim != 1:
        raise TypeError(f"{argname} must be a 1-D array of real numbers, "
                        f"got shape {arr.shape}")
    return arr


def _sample_taps(amplitudes, times, dt):
    """Integer delays and coefficients of the FIR filter at sample time `dt`.

    Every time must be ``n dt`` to ``1e-9`` of a sample (plus the rounding
    of ``n * dt``), else ``ValueError``.  Taps are sorted by delay;
    impulses on one sample are summed.
    """
    exact = times / dt
    steps = np.rint(exact)
    off = np.abs(exact - steps) > _GRID_TOL + _ROUNDING_SLACK * steps
    if np.any(off):
        i = int(np.flatnonzero(off)[0])
        raise ValueError(
            f"impulse {i} at t={float(times[i])!r} s is not on the sample "
            f"grid of dt={dt!r} s (t/dt = {float(exact[i])!r}); put the "
            f"shaper on the grid first with Shaper.digitize(dt)")
    if steps.max() >= _MAX_BUFFER_SIZE:
        raise ValueError(
            f"shaper lasts {steps.max():.16g} samples of dt={dt!r} s: the "
            f"longest delay is too long, more than the "
            f"{_MAX_BUFFER_SIZE - 1} samples a ring buffer (StreamingShaper, "
            "to_c) holds; use a larger dt")
    order = np.argsort(steps, kind="stable")
    steps = steps[order].astype(np.int64)
    coefficients = amplitudes[order]
    starts = np.flatnonzero(np.concatenate(([True], np.diff(steps) > 0)))
    return steps[starts], np.add.reduceat(coefficients, starts)


# -- JSON ------------------------------------------------------------------
def _to_json(amplitudes, times, name, design_poles, indent=None):
    """The JSON document of a shaper (floats printed by ``repr``: exact)."""
    # json.dumps takes any string as the indent and then writes invalid
    # JSON (indent='x'); only None or a count of spaces is a document.
    if indent is not None:
        indent = _validate.count(indent, "indent", minimum=0)
    poles = np.asarray(design_poles, dtype=complex).reshape(-1)
    document = {
        "format": JSON_FORMAT,
        "version": JSON_VERSION,
        "name": name,
        "amplitudes": np.asarray(amplitudes, dtype=float).tolist(),
        "times": np.asarray(times, dtype=float).tolist(),
        "design_poles": [[p.real, p.imag] for p in poles.tolist()],
    }
    # Python's float repr is the shortest string that reads back to the
    # same double, so json.loads restores every bit.
    return json.dumps(document, indent=indent, allow_nan=False)


# Limits of a document read by from_json, checked before anything is
# allocated from it: the text may come from anywhere.
_MAX_JSON_CHARS = 2 ** 23
_MAX_TAPS = 2 ** 16
# Integers longer than this are read as floats (inf beyond the float
# range), before Python's int parser meets its digit limit.
_MAX_INT_DIGITS = 32
# Amplitudes whose sum is below this fraction of their total magnitude
# give no steady state (the gain of the filter is zero).
_MIN_GAIN = 1e-9


def _constant(token):
    # NaN and Infinity are not JSON: read them as floats, which the check
    # of the field they are in refuses by name.
    return float(token)


def _parse_int(token):
    return float(token) if len(token) > _MAX_INT_DIGITS else int(token)


def _unique_keys(pairs):
    keys = [key for key, _ in pairs]
    duplicated = sorted({key for key in keys if keys.count(key) > 1})
    if duplicated:
        raise ValueError(f"duplicate key(s) "
                         f"{', '.join(map(repr, duplicated))} in the "
                         "document")
    return dict(pairs)


def _is_number(value):
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _number_list(document, key):
    values = document[key]
    if not isinstance(values, list) or not all(map(_is_number, values)):
        raise ValueError(f"{key!r} must be a list of numbers")
    if len(values) > _MAX_TAPS:
        raise ValueError(f"{key!r} holds {len(values)} impulses, more than "
                         f"the limit of {_MAX_TAPS}")
    values = np.array(values, dtype=float)
    if not np.all(np.isfinite(values)):
        raise ValueError(f"{key!r} must be finite numbers")
    return values


def _decoded(text):
    """The text of the document, decoded and within the size limit."""
    if isinstance(text, (bytes, bytearray)):
        if len(text) > 4 * _MAX_JSON_CHARS:
            raise ValueError(f"text is {len(text)} bytes, more than the "
                             f"limit of {_MAX_JSON_CHARS} characters")
        try:
            text = bytes(text).decode("utf-8")
        except UnicodeDecodeError as err:
            raise ValueError(f"text is not UTF-8 ({err.reason} at byte "
                             f"{err.start})") from None
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    if len(text) > _MAX_JSON_CHARS:
        raise ValueError(f"text is {len(text)} characters, more than the "
                         f"limit of {_MAX_JSON_CHARS}")
    return text


def _parsed(text, keys=_JSON_KEYS, kind="shaper"):
    """The JSON object of a `kind` document with exactly `keys` (one
    ValueError for any fault)."""
    try:
        document = json.loads(text, parse_constant=_constant,
                              parse_int=_parse_int,
                              object_pairs_hook=_unique_keys)
    except json.JSONDecodeError as err:
        raise ValueError(f"text is not valid JSON: {err}") from None
    except RecursionError:
        raise ValueError(f"text is not a {kind} document: its values are "
                         "nested too deeply") from None
    if not isinstance(document, dict):
        # A malformed document, like every other content error.
        raise ValueError(  # noqa: TRY004
            f"text must hold a JSON object, got {type(document).__name__}")
    missing = [key for key in keys if key not in document]
    if missing:
        raise ValueError(f"missing key(s) {', '.join(map(repr, missing))} "
                         f"in the {kind} document")
    unknown = sorted(set(document) - set(keys))
    if unknown:
        raise ValueError(f"unknown key(s) {', '.join(map(repr, unknown))} "
                         f"in the {kind} document")
    return document


def _header(document, fmt=JSON_FORMAT, version_read=JSON_VERSION):
    """The checked ``format``, ``version`` and ``name``; the name."""
    if document["format"] != fmt:
        raise ValueError(f"'format' must be {fmt!r}, got "
                         f"{document['format']!r:.80}")
    version = document["version"]
    if isinstance(version, bool) or version != version_read:
        raise ValueError(f"'version' must be {version_read} (the only "
                         f"version this release reads), got {version!r:.80}")
    name = document["name"]
    if name is not None and not isinstance(name, str):
        raise ValueError(f"'name' must be a string or null, got "
                         f"{type(name).__name__}")
    return name


def _impulses(document):
    """The checked ``amplitudes`` and ``times``."""
    amplitudes = _number_list(document, "amplitudes")
    times = _number_list(document, "times")
    if amplitudes.size != times.size or amplitudes.size == 0:
        raise ValueError("'amplitudes' and 'times' must have the same "
                         f"non-zero length, got {amplitudes.size} and "
                         f"{times.size}")
    if np.any(times < 0):
        raise ValueError("'times' must be >= 0")
    # Scaled by the largest amplitude, so that neither sum overflows.
    scale = float(np.max(np.abs(amplitudes)))
    scaled = amplitudes / scale if scale > 0 else amplitudes
    gain = abs(math.fsum(scaled.tolist()))
    if not gain > _MIN_GAIN * math.fsum(np.abs(scaled).tolist()):
        raise ValueError(
            "'amplitudes' must have a non-zero sum (the filter's gain), got "
            f"{gain * scale!r} for amplitudes up to {scale!r}")
    return amplitudes, times


def _design_poles(document):
    poles = document["design_poles"]
    if not isinstance(poles, list) or not all(
            isinstance(p, list) and len(p) == 2 and all(map(_is_number, p))
            for p in poles):
        raise ValueError("'design_poles' must be a list of [real, imag] "
                         "pairs of numbers (rad/s)")
    if len(poles) > _MAX_TAPS:
        raise ValueError(f"'design_poles' holds {len(poles)} poles, more "
                         f"than the limit of {_MAX_TAPS}")
    poles = np.array([complex(float(re_), float(im_)) for re_, im_ in poles],
                     dtype=complex)
    if not np.all(np.isfinite(poles)):
        raise ValueError("'design_poles' must be finite")
    return poles


def _from_json(text):
    """Parse and check a shaper's JSON document.

    Returns
    -------
    amplitudes, times : ndarray
    name : str or None
    design_poles : ndarray of complex
    """
    document = _parsed(_decoded(text))
    name = _header(document)
    amplitudes, times = _impulses(document)
    return amplitudes, times, name, _design_poles(document)


# -- C99 -------------------------------------------------------------------
def _check_c_name(name):
    if not isinstance(name, str):
        raise TypeError(f"name must be a str, got {type(name).__name__}")
    if (not _C_IDENTIFIER.match(name) or name in _C_KEYWORDS
            or name.startswith("__") or re.match(r"_[A-Z]", name)):
        raise ValueError(
            f"name must be a valid C identifier (letters, digits and '_', "
            f"not starting with a digit, not a keyword or reserved), got "
            f"{name!r}")
    return name


def _c_double(value):
    """A C double literal that reads back to exactly `value`."""
    text = format(float(value), ".17g")
    return text if any(c in text for c in ".en") else text + ".0"


def _to_c(amplitudes, times, dt, name="shaper", title=None):
    """A self-contained C99 header implementing the FIR filter."""
    dt = _validate.positive(dt, "dt")
    name = _check_c_name(name)
    delays, coefficients = _sample_taps(
        np.asarray(amplitudes, dtype=float), np.asarray(times, dtype=float),
        dt)
    macro = name.upper()
    guard = f"CONTROL_SHAPERS_{macro}_H"
    ntaps = delays.size
    size = int(delays[-1]) + 1
    # Only harmless characters of the name go into the comment (no "*/",
    # no trigraphs).
    described = (" " + re.sub(r"[^A-Za-z0-9 _.,+*()^=:-]", "_", title)
                 if title else "")
    coefficient_lines = ",\n".join(
        f"        {_c_double(c)}" for c in coefficients)
    delay_lines = ", ".join(f"{int(d)}L" for d in delays)
    return f"""\
/* {name}.h: input shaper{described} as a real-time FIR filter (C99).
 *
 * Generated by control_shapers.  y[k] = sum_j c[j] u[k - d[j]] with
 * {ntaps} tap(s), sample time {_c_double(dt)} s, impulse times d[j] * dt.
 * The taps are summed in increasing delay, as StreamingShaper does, and
 * each product is stored to a volatile before it is added, so that no
 * compiler can fuse the two into a multiply-add (gcc's GNU modes and
 * -ffp-contract=fast do otherwise): the output is bit-identical to
 * Python's with any standard-conforming flags (not -ffast-math/-Ofast).
 *
 *     {name}_state state;
 *     {name}_init(&state);
 *     y = {name}_step(&state, u);   once per sample
 */
#ifndef {guard}
#define {guard}

#define {macro}_NTAPS {ntaps}
#define {macro}_BUFFER_SIZE {size}L
#define {macro}_DT {_c_double(dt)}

/* The last {macro}_BUFFER_SIZE inputs, a ring; head is the newest. */
typedef struct {{
    double buffer[{macro}_BUFFER_SIZE];
    long head;
}} {name}_state;

static inline void {name}_init({name}_state *state)
{{
    long i;
    for (i = 0; i < {macro}_BUFFER_SIZE; ++i) {{
        state->buffer[i] = 0.0;
    }}
    state->head = 0;
}}

static inline double {name}_step({name}_state *state, double u)
{{
    static const double coefficients[{macro}_NTAPS] = {{
{coefficient_lines}
    }};
    static const long delays[{macro}_NTAPS] = {{{delay_lines}}};
    double y = 0.0;
    volatile double product;
    long index;
    int j;
    state->head = (state->head + 1) % {macro}_BUFFER_SIZE;
    state->buffer[state->head] = u;
    for (j = 0; j < {macro}_NTAPS; ++j) {{
        index = state->head - delays[j];
        if (index < 0) {{
            index += {macro}_BUFFER_SIZE;
        }}
        /* Rounded to a double in memory: y += c * x is never fused. */
        product = coefficients[j] * state->buffer[index];
        y += product;
    }}
    return y;
}}

#endif /* {guard} */
"""


class _ExportMixin:
    """Shaper export: JSON documents and C headers."""

    def to_json(self, *, indent=None):
        """The shaper as a JSON document that :meth:`from_json` reads back.

        Parameters
        ----------
        indent : int, optional
            Indentation of the document (as in :func:`json.dumps`);
            default one line.

        Returns
        -------
        str
            A JSON object with ``format`` (``"control_shapers.Shaper"``),
            ``version`` (1), ``name`` (string or null), ``amplitudes``,
            ``times`` (seconds) and ``design_poles`` (``[real, imag]``
            pairs, rad/s; see :attr:`design_poles`).  Numbers are printed
            with the shortest decimal that reads back to the same double,
            so the round trip is exact.

        Notes
        -----
        The document stores the impulse sequence, not the family: a
        :class:`ZV`, :class:`EI` or any other subclass reads back as a
        plain :class:`Shaper` with the same name, amplitudes, times and
        design poles (so :meth:`digitize` splits it the same way).

        Examples
        --------
        >>> import control_shapers as cs
        >>> zv = cs.ZV(1.0)
        >>> back = cs.Shaper.from_json(zv.to_json())
        >>> type(back).__name__, back.name == zv.name
        ('Shaper', True)
        >>> bool((back.times == zv.times).all())
        True
        """
        return _to_json(self._amplitudes, self._times, self._name,
                        self._zeros_at, indent=indent)

    @classmethod
    def from_json(cls, text):
        """Read a shaper written by :meth:`to_json`.

        The document may come from anywhere: it is read as untrusted
        data.  Its size is checked before anything is built from it (at
        most 8,388,608 characters, 65,536 impulses and 65,536 design
        poles), only the keys of :meth:`to_json` are accepted, each once,
        and every fault gives one ``ValueError`` that names the field.

        Parameters
        ----------
        text : str or bytes
            The JSON document (bytes are decoded as UTF-8).

        Returns
        -------
        Shaper
            A plain :class:`Shaper` (whatever class it is called on) with
            the document's name, amplitudes, times and design poles,
            bit-identical to the shaper that wrote it.

        Raises
        ------
        ValueError
            If `text` is not UTF-8 or not JSON, is too long or nested too
            deeply, a key is missing, repeated, unknown or of the wrong
            type, the ``format`` or ``version`` is not this release's, a
            number is not finite (NaN, Infinity, or beyond the float
            range), a list is longer than the limit, the amplitudes sum to
            zero (to ``1e-9`` of their magnitude: no steady state), or the
            impulses are not valid (see :class:`Shaper`).
        TypeError
            If `text` is not a string or bytes.

        Examples
        --------
        >>> import control_shapers as cs
        >>> text = cs.Shaper([0.5, 0.5], [0.0, 1.0], name='ZV').to_json()
        >>> cs.Shaper.from_json(text)
        Shaper([0.5, 0.5], [0., 1.], name='ZV')
        """
        amplitudes, times, name, poles = _from_json(text)
        return cls._plain(amplitudes, times, name, poles)

    def to_c(self, dt, name="shaper"):
        r"""A self-contained C99 header running the shaper at sample time `dt`.

        The header defines ``NAME_state`` (a ring buffer of the last
        :math:`\max_j d[j] + 1` inputs), ``void NAME_init(NAME_state *)`` and
        ``double NAME_step(NAME_state *, double u)``, which returns
        :math:`y[k] = \sum_j c[j] u[k - d[j]]`; the coefficients are printed
        with ``%.17g`` (exact doubles) and the delays ``d[j] = T_j / dt``
        as integers.  It builds with ``gcc -std=c99 -Wall -Werror
        -pedantic`` and sums the taps in the order of
        :class:`~control_shapers.deploy.StreamingShaper`, whose output it
        reproduces bit for bit: each product is rounded through a
        ``volatile`` before it is added, so no compiler flag short of
        ``-ffast-math`` (GNU modes, ``-ffp-contract=fast``, ``-O3
        -march=native``) fuses the sum into multiply-adds.

        Parameters
        ----------
        dt : float
            Sample time in seconds (> 0); every impulse time must be a
            multiple of it (use :meth:`digitize` first).
        name : str, optional
            C identifier prefixed to every name in the header; the macros
            use it in upper case (``SHAPER_NTAPS``, ``SHAPER_BUFFER_SIZE``,
            ``SHAPER_DT``, guard ``CONTROL_SHAPERS_SHAPER_H``).

        Returns
        -------
        str
            The header's text.

        Raises
        ------
        ValueError
            If `dt` is not > 0, an impulse time is off the grid, the
            shaper lasts 2**24 samples or more (the ring buffer a
            :class:`~control_shapers.deploy.StreamingShaper` allocates at
            most: 16,777,216 doubles, 128 MiB), or `name` is not a valid C
            identifier.

        Examples
        --------
        >>> import control_shapers as cs
        >>> header = cs.ZV.from_hz(45.0).digitize(1e-3).to_c(1e-3, name="zv")
        >>> print(header[header.index("#define ZV_NTAPS"):].splitlines()[0])
        #define ZV_NTAPS 3
        """
        return _to_c(self._amplitudes, self._times, dt, name,
                     title=self._name)


# -- the smoother's JSON document -------------------------------------------
SMOOTHER_JSON_FORMAT = "control_shapers.Smoother"
SMOOTHER_JSON_VERSION = 1
_SMOOTHER_JSON_KEYS = ("format", "version", "name", "breakpoints",
                       "coefficients")


def _smoother_to_json(breaks, coef, name, indent):
    """The JSON document of a smoother (floats by ``repr``: exact)."""
    if indent is not None:
        indent = _validate.count(indent, "indent", minimum=0)
    document = {"format": SMOOTHER_JSON_FORMAT,
                "version": SMOOTHER_JSON_VERSION, "name": name,
                "breakpoints": np.asarray(breaks, dtype=float).tolist(),
                "coefficients": np.asarray(coef, dtype=float).tolist()}
    return json.dumps(document, indent=indent, allow_nan=False)


def _smoother_document(text):
    """The parsed JSON object of a smoother document, keys, format,
    version and name checked (the limits and faults of :func:`_from_json`)."""
    document = _parsed(_decoded(text), _SMOOTHER_JSON_KEYS, "smoother")
    _header(document, SMOOTHER_JSON_FORMAT, SMOOTHER_JSON_VERSION)
    return document


def _smoother_from_json(text):
    """Breakpoints, coefficients (rows per piece) and name of a smoother's
    JSON document (the values are checked by the Smoother constructor)."""
    document = _smoother_document(text)
    breaks = _number_list(document, "breakpoints")
    rows = document["coefficients"]
    if not isinstance(rows, list):
        raise ValueError("'coefficients' must be a list of lists of numbers")
    coef = [_number_list({"coefficients": row}, "coefficients")
            if isinstance(row, list) else None for row in rows]
    if any(row is None for row in coef) or len({row.size for row in coef}) \
            > 1:
        raise ValueError("'coefficients' must be a list of lists of numbers, "
                         "all of one length")
    coef = np.array(coef, dtype=float) if coef else np.zeros((0, 1))
    return breaks, coef, document["name"]
