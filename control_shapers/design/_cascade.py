"""The robust cascade: a start for the minimax designer built from the
per-mode ZV-D^n shapers of the tolerance machinery (shared by the
designers, private)."""

import numpy as np
from scipy.stats import qmc

from ..plants.uncertain import UncertainPlant
from ..shapers.shaper import Shaper
from ._shortest import _spread, _zv_start
from .tolerance import mode_samples

__all__ = []


def _robust_cascade(plant, k, modes=None, *, num=21):
    """A robust initial guess with exactly `k` impulses for a minimax
    design: the cascade of one ZV-D^n shaper per mode, each at the
    geometric centre of its mode's band over the box (`num` points per
    parameter) and at its mean damping ratio.  Every mode gets a ZV (2
    impulses); then, in turns, the mode with the fewest impulses (the
    widest relative band first) gets one more (ZVD, ZVDD, ...) while the
    product of the counts stays <= k; the last impulse is split to reach
    k.  None if k < 2**m for m
    modes (not one ZV per mode)."""
    params = plant.grid(num) if isinstance(plant, UncertainPlant) else None
    wn, zeta = mode_samples(plant, params, modes)
    m = wn.shape[1]
    if 2 ** m > k:
        return None
    counts = [2] * m
    # Widest relative band first; equal bands (to rounding): slowest first.
    width = np.round(wn.max(axis=0) / wn.min(axis=0), 9)
    order = np.argsort(-width, kind="stable")
    grown = True
    while grown:
        grown = False
        # One more impulse to the mode with the fewest that still fits.
        for j in sorted(order, key=lambda i: counts[i]):
            trial = list(counts)
            trial[j] += 1
            if np.prod(trial) <= k:
                counts, grown = trial, True
                break
    out = _zv_start((wn[:, 0], zeta[:, 0]), counts[0])
    for j in range(1, m):
        out = out * _zv_start((wn[:, j], zeta[:, j]), counts[j])
    amps, times = _spread(np.asarray(out.amplitudes), np.asarray(out.times),
                          k)
    return Shaper(amps, times, name="robust cascade (" + " x ".join(
        f"ZV-D^{c - 2}" for c in counts) + ")")


# The starts and acceptance of the multi-mode filter (those of
# :func:`~control_shapers.from_poles`).
_POLE_STARTS, _POLE_TOL, _NEWTON_ITER = 256, 1e-11, 150


def _pole_system(x, poles, r, k):
    """Residuals ``(B, 2 m r)`` and Jacobians ``(B, 2 m r, 2 (k - 1))`` of
    the equations of :func:`~control_shapers.from_poles` (Re/Im of ``d^q
    H / ds^q`` at every pole, ``q < r``) at B points ``x = [A_0 ..
    A_{k-2}, T_1 .. T_{k-1}]`` at once."""
    B = x.shape[0]
    amps = np.concatenate([x[:, :k - 1], 1 - x[:, :k - 1].sum(axis=1,
                                                                keepdims=True)],
                          axis=1)                                 # (B, k)
    times = np.concatenate([np.zeros((B, 1)), x[:, k - 1:]], axis=1)
    e = np.exp(-poles[None, :, None] * times[:, None, :])         # (B, m, k)
    values, jac_a, jac_t = [], [], []
    for q in range(r):
        tq = (-times) ** q                                        # (B, k)
        base = e * tq[:, None, :]                                 # (B, m, k)
        values.append((base @ amps[:, :, None])[..., 0])
        # d/dA_j: base_j - base_last (the last amplitude is 1 - sum).
        jac_a.append(base[:, :, :-1] - base[:, :, -1:])
        # d/dT_j of A_j (-T_j)^q exp(-s T_j).
        dq = -q * (-times) ** (q - 1) if q else np.zeros_like(times)
        deriv = e * (dq[:, None, :] - poles[None, :, None] * tq[:, None, :])
        jac_t.append(amps[:, None, 1:] * deriv[:, :, 1:])
    value = np.concatenate(values, axis=1)                        # (B, m r)
    jac = np.concatenate([np.concatenate(jac_a, axis=1),
                          np.concatenate(jac_t, axis=1)], axis=2)
    F = np.concatenate([value.real, value.imag], axis=1)
    J = np.concatenate([jac.real, jac.imag], axis=1)
    return F, J


def _pole_starts(scaled, r, k):
    """The deterministic starts of :func:`~control_shapers.from_poles`."""
    cascade = r * np.sum(np.pi / scaled.imag)
    unit_cube = qmc.Sobol(k - 1, scramble=True, seed=12345).random(
        _POLE_STARTS)
    times = [np.linspace(0, c * cascade, k)[1:]
             for c in np.linspace(0.3, 1.2, 32)]
    times += list(np.sort(unit_cube, axis=1) * 1.2 * cascade)
    times = np.array(times)
    return np.hstack([np.full((times.shape[0], k - 1), 1.0 / k), times])


def _multimode_filter(upper, r):
    """The multi-mode filter of :func:`~control_shapers.from_poles` with
    positive amplitudes (zeros of multiplicity `r` at every pole of
    `upper`, ``k = m r + 1`` impulses), its equations solved from all of
    its starts at once by damped Newton (Levenberg-Marquardt) steps
    vectorised over the starts; the shortest positive solution, or None
    when no start gives one."""
    m = upper.size
    k = m * r + 1
    unit = 1.0 / np.abs(upper[0])
    scaled = upper * unit
    x = _pole_starts(scaled, r, k)
    n = x.shape[1]
    mu = np.full(x.shape[0], 1e-3)
    tiny = 1e-14
    eye = np.eye(n)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        F, J = _pole_system(x, scaled, r, k)
        norm = np.einsum("bi,bi->b", F, F)
        for _ in range(_NEWTON_ITER):
            # Converged, diverged or stalled (a damping this large makes
            # steps of rounding size) starts stop.
            active = np.isfinite(norm) & (norm > (1e-2 * _POLE_TOL) ** 2) \
                & (mu < 1e10) & np.all(np.isfinite(J), axis=(1, 2))
            if not np.any(active):
                break
            idx = np.flatnonzero(active)
            Ja, Fa = J[idx], F[idx]
            JtJ = np.swapaxes(Ja, 1, 2) @ Ja
            g = (np.swapaxes(Ja, 1, 2) @ Fa[:, :, None])[..., 0]
            # Levenberg-Marquardt: mu I (and a ridge at rounding level)
            # keeps every step solvable.
            ridge = mu[idx] + 1e-13 * np.trace(JtJ, axis1=1, axis2=2)
            lhs = JtJ + ridge[:, None, None] * eye
            try:
                step = np.linalg.solve(lhs, -g[..., None])[..., 0]
            except np.linalg.LinAlgError:
                step = np.stack([np.linalg.lstsq(a, -b, rcond=None)[0]
                                 for a, b in zip(lhs, g)])
            trial = x[idx] + step
            Ft, Jt = _pole_system(trial, scaled, r, k)
            nt = np.einsum("bi,bi->b", Ft, Ft)
            better = np.isfinite(nt) & (nt < norm[idx])
            good = idx[better]
            x[good], F[good], J[good], norm[good] = (
                trial[better], Ft[better], Jt[better], nt[better])
            mu[good] = np.maximum(mu[good] / 3, tiny)
            mu[idx[~better]] *= 4
    amps = np.concatenate([x[:, :k - 1], 1 - x[:, :k - 1].sum(axis=1,
                                                                keepdims=True)],
                          axis=1)
    times = np.concatenate([np.zeros((x.shape[0], 1)), x[:, k - 1:]], axis=1)
    with np.errstate(invalid="ignore"):
        ok = (np.sqrt(norm) < _POLE_TOL * np.abs(amps).sum(axis=1)) \
            & np.all(np.diff(times, axis=1) > 1e-9 * times[:, -1:], axis=1) \
            & np.all(amps >= 0, axis=1)
    if not np.any(ok):
        return None
    best = np.flatnonzero(ok)[np.argmin(times[ok, -1])]
    return Shaper(amps[best], times[best] * unit)
