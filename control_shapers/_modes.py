"""Underdamped modes from poles: one rule for every module."""

import numpy as np

# Pole pairs closer than this (relative) are one mode: repeated modes
# (symmetric structures) and rounding in eigenvalues.
SAME_MODE_RTOL = 1e-5


def oscillatory_poles(poles):
    """Distinct poles with positive imaginary part, one per underdamped
    mode, sorted by magnitude (the undamped natural frequency, rad/s)."""
    poles = np.asarray(poles, dtype=complex).reshape(-1)
    scale = np.maximum(1.0, np.abs(poles))
    upper = poles[poles.imag > 1e-9 * scale]
    upper = upper[np.argsort(np.abs(upper), kind="stable")]
    distinct = []
    for p in upper:
        if not any(abs(p - q) <= SAME_MODE_RTOL * abs(p) for q in distinct):
            distinct.append(p)
    return np.array(distinct, dtype=complex)
