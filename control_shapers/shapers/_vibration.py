"""Residual vibration of an impulse sequence (private): the phasor with
its derivatives, shared with the shaper families and the designers, and
the ratio alone, block by block over frequencies and impulses."""

import numpy as np

__all__ = []


def _vibration_phasor(amplitudes, times, w, zeta, *, parameters=False):
    r"""The residual-vibration phasor and its derivatives (one formula for
    the residual vibration, the shaper families and SI design).

    :math:`P = \sum_i A_i e^{-\zeta w (T_n - t_i)} e^{j w \sqrt{1 - \zeta^2} t_i}`
    for undamped natural frequencies `w` (rad/s) and damping ratios `zeta`
    (broadcast arrays); :math:`|P|` is the residual vibration ratio (the
    exponent stays <= 0: no overflow).

    Returns
    -------
    P, dP_dw : ndarray
        With the shape of ``w`` and ``zeta`` broadcast (damping fixed
        while ``w`` varies).
    dP_damplitudes, dP_dtimes : ndarray (..., k)
        With `parameters`; the last time's derivative includes its role as
        ``T_n`` in the decay.
    """
    w, zeta = np.broadcast_arrays(np.asarray(w, dtype=float),
                                  np.asarray(zeta, dtype=float))
    rate = (-zeta[..., np.newaxis] * (times[-1] - times)
            + 1j * np.sqrt(1 - zeta ** 2)[..., np.newaxis] * times)
    basis = np.exp(w[..., np.newaxis] * rate)
    terms = amplitudes * basis
    value = terms.sum(axis=-1)
    d_w = (terms * rate).sum(axis=-1)
    if not parameters:
        return value, d_w
    wz = (w * zeta)[..., np.newaxis]
    d_times = (wz + 1j * (w * np.sqrt(1 - zeta ** 2))[..., np.newaxis]) \
        * terms
    d_times[..., -1] -= wz[..., 0] * value
    return value, d_w, basis, d_times


# Elements (frequencies x impulses) per block of vibration_ratio: memory
# stays bounded (a few MB) for any number of frequencies and impulses.
RATIO_BLOCK = 1 << 17


def vibration_ratio(amplitudes, times, w, zeta):
    """Residual vibration ratio :math:`|P|` (the phasor of
    ``shaper._vibration_phasor`` without its derivatives) at undamped
    natural frequencies `w` (rad/s) and damping ratios `zeta`, in real
    arithmetic, block by block over frequencies and impulses."""
    w, zeta = np.broadcast_arrays(np.asarray(w, dtype=float),
                                  np.asarray(zeta, dtype=float))
    shape = w.shape
    wf, zf = w.reshape(-1), zeta.reshape(-1)
    k = times.size
    rows = max(1, RATIO_BLOCK // k)
    cols = min(k, RATIO_BLOCK)
    decay = times[-1] - times
    undamped = not np.any(zf)
    out = np.empty(wf.size)
    for r0 in range(0, wf.size, rows):
        ws = wf[r0:r0 + rows, np.newaxis]
        zs = zf[r0:r0 + rows, np.newaxis]
        wd = ws if undamped else ws * np.sqrt(1 - zs * zs)
        c = np.zeros(ws.shape[0])
        s = np.zeros(ws.shape[0])
        for c0 in range(0, k, cols):
            amps = amplitudes[c0:c0 + cols]
            phase = wd * times[c0:c0 + cols]
            if undamped:
                c += np.cos(phase) @ amps
                s += np.sin(phase) @ amps
            else:
                # The exponent stays <= 0: no overflow.
                weight = amps * np.exp(-(zs * ws) * decay[c0:c0 + cols])
                c += np.einsum("ij,ij->i", weight, np.cos(phase))
                s += np.einsum("ij,ij->i", weight, np.sin(phase))
        out[r0:r0 + rows] = np.hypot(c, s)
    return out.reshape(shape)
