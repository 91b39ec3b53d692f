"""Reading a measurement as printer and data-logger tooling writes it."""

import io
import os

import numpy as np

__all__ = ["read_measurement_csv"]


def read_measurement_csv(fname, *, delimiter=","):
    """Columns of a CSV record whose first line names them.

    The format of accelerometer tooling (e.g. a 3D printer's resonance
    measurement): a header line ``#time,accel_x,accel_y,accel_z`` (a
    leading ``#`` is optional), then one row of numbers per sample.  Lines
    starting with ``#`` after the header are comments.

    Parameters
    ----------
    fname : str, os.PathLike or file-like
        The file, or an open text stream.
    delimiter : str, optional
        Column separator (default ``','``).

    Returns
    -------
    dict
        ``{column name: 1-D float array}`` in the header's order.  Pass
        ``record['time']`` and one axis to :func:`estimate_modes`.

    Raises
    ------
    ValueError
        If the header is missing or repeats a name, a row has a different
        number of columns, or a value is not a number.

    Examples
    --------
    >>> import io
    >>> from control_shapers.identify import read_measurement_csv
    >>> text = "#time,accel_x,accel_y,accel_z\\n0.0,1.5,0.0,9.8\\n0.1,-1.0,0.1,9.7\\n"
    >>> record = read_measurement_csv(io.StringIO(text))
    >>> list(record)
    ['time', 'accel_x', 'accel_y', 'accel_z']
    >>> record['accel_x']
    array([ 1.5, -1. ])
    """
    if isinstance(fname, (str, os.PathLike)):
        with open(fname, encoding="utf-8") as stream:
            return _read(stream, delimiter, str(fname))
    if not isinstance(fname, io.IOBase) and not hasattr(fname, "read"):
        raise TypeError("fname must be a path or a text stream, got "
                        f"{type(fname).__name__}")
    return _read(fname, delimiter, "fname")


def _read(stream, delimiter, where):
    header = stream.readline()
    if isinstance(header, bytes):
        raise TypeError("fname: open the file in text mode")
    names = [n.strip() for n in header.strip().lstrip("#").split(delimiter)]
    if not header.strip() or not all(names):
        raise ValueError(f"{where}: the first line must name the columns "
                         "(e.g. '#time,accel_x,accel_y,accel_z'), got "
                         f"{header.strip()[:60]!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"{where}: the header repeats a column name: "
                         f"{names}")
    rows = []
    for number, line in enumerate(stream, start=2):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        fields = line.split(delimiter)
        if len(fields) != len(names):
            raise ValueError(f"{where}: line {number} has {len(fields)} "
                             f"values for {len(names)} columns")
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            raise ValueError(f"{where}: line {number} holds a value that is "
                             f"not a number: {line[:60]!r}") from None
    data = np.array(rows, dtype=float).reshape(-1, len(names))
    return {name: data[:, k].copy() for k, name in enumerate(names)}
