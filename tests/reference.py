"""Independent references shared by the engine tests: matrix exponentials
per step and central finite differences (no closed form involved)."""

import numpy as np
import scipy.linalg


def expm_state(A, B, amplitudes, times, t_final):
    """Terminal state: one Van Loan matrix exponential per step."""
    n = A.shape[0]
    x = np.zeros(n)
    for amp, time in zip(amplitudes, times):
        P = np.zeros((n + 1, n + 1))
        P[:n, :n] = A
        P[:n, n] = B
        x += amp * scipy.linalg.expm(P * (t_final - time))[:n, n]
    return x


def fd_gradient(engine, amps, times, t_final, h=1e-6):
    """Central differences of ``engine.energy`` in amplitudes and times."""
    amps, times = np.array(amps, float), np.array(times, float)
    da = np.empty((engine.nsamples, amps.size))
    dt = np.empty_like(da)
    for i in range(amps.size):
        e = np.zeros(amps.size)
        e[i] = h
        da[:, i] = (engine.energy_squared(amps + e, times, t_final)
                    - engine.energy_squared(amps - e, times, t_final)) / (2 * h)
        dt[:, i] = (engine.energy_squared(amps, times + e, t_final)
                    - engine.energy_squared(amps, times - e, t_final)) / (2 * h)
    return da, dt
