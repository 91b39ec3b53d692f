"""Field-by-field equality of the data objects and results (NaN equal to
NaN): the one rule of ``residual/`` and ``validation/``'s data objects,
``DesignResult`` and ``ModeEstimates``.

The data objects of ``residual/`` and ``validation/`` hold arrays, so the
default ``==`` (identity) makes a pickled or deep-copied object differ
from its original, and comparing their ``__dict__`` asks an array for its
truth value.  :func:`same_fields` compares the attributes one by one,
arrays with ``np.array_equal(..., equal_nan=True)``.
"""

import numpy as np


def same(a, b):
    """Whether `a` and `b` hold the same values, through dicts, lists,
    tuples and arrays (NaN equals NaN)."""
    if isinstance(a, dict) or isinstance(b, dict):
        return (isinstance(a, dict) and isinstance(b, dict)
                and a.keys() == b.keys()
                and all(same(a[key], b[key]) for key in a))
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return (type(a) is type(b) and len(a) == len(b)
                and all(map(same, a, b)))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        numeric = a.dtype.kind in "biufc" and b.dtype.kind in "biufc"
        return a.shape == b.shape and bool(
            np.array_equal(a, b, equal_nan=True) if numeric
            else all(map(same, a.reshape(-1).tolist(),
                         b.reshape(-1).tolist())))
    if isinstance(a, (float, complex, np.inexact)) and isinstance(
            b, (float, complex, np.inexact)):
        return bool(np.array_equal(a, b, equal_nan=True))
    return bool(a == b)


def same_fields(a, b):
    """``a == b`` for two data objects: the same type and the same
    attributes (``NotImplemented`` for another type)."""
    if type(a) is not type(b):
        return NotImplemented
    return same(vars(a), vars(b))
