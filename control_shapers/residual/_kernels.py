"""Scalar-mode kernels of the residual engine (closed forms, NumPy only).

A classically damped mechanical system splits into independent scalar
modes ``q'' + c q' + w2 q = u``; :func:`mode_responses` gives their step
and impulse responses in closed form for every delay at once.  The engine
(:mod:`control_shapers.residual.engine`) maps them back to physical coordinates.

Costs are kept close to the analytic floor (one ``exp``, one ``cos`` and
one ``sin`` per underdamped element): the classification of each mode is
made once on the per-mode constants (small arrays), rigid-body modes use
their exact polynomial form, and only the few elements that need another
formula (short delays, real roots) are gathered and rewritten.
"""


import numpy as np

__all__ = []


def phi1_times(lam, tau):
    r""":math:`(e^{\lambda \tau} - 1) / \lambda`, continuous at ``lam = 0`` (= tau)."""
    z = lam * tau
    small = np.abs(z) < 1e-8
    safe = np.where(small, 1.0, lam)
    series = tau * (1 + z / 2 + z * z / 6)
    return np.where(small, series, np.expm1(z) / safe)


def phi1(z):
    """``(exp(z) - 1) / z`` for real z (1 at 0); relative accuracy."""
    safe = np.where(z == 0, 1.0, z)
    return np.where(z == 0, 1.0, np.expm1(z) / safe)


def series_terms(radius):
    """Terms of the divided-difference series for roots of modulus
    <= radius (<= 1): the first omitted term is below 1e-17."""
    n, fact = 1, 1.0          # fact = (n - 1)!
    # |h_{n-1}| / (n-1)! <= n radius^(n-1) / (n-1)!
    while n * radius ** (n - 1) / fact >= 1e-17 and n < 40:
        fact *= n
        n += 1
    return n


def _gathered(arrays, shape, idx):
    """The elements `idx` (a tuple from ``np.nonzero``) of each array
    broadcast to `shape`."""
    return [np.broadcast_to(v, shape)[idx] for v in arrays]


def _real_roots(g, h, hp, idx, a, w2, d, tau, shape):
    r"""Rewrite elements `idx` with real roots and :math:`\max |z| > 1`."""
    ts, xs0, w2s, ds = _gathered((tau, a, w2, d), shape, idx)
    xs = xs0 * ts
    ps = w2s * ts * ts
    sq = np.sqrt(-ds) * ts
    zb = xs + np.copysign(sq, xs)
    zs = ps / zb
    eb, es = np.exp(zb), np.exp(zs)
    dz = zs - zb
    sep = 2 * sq >= 0.5 * np.abs(zb)
    # Well separated: divided differences, the small root as z1 z2 / z_big.
    ef_s = (es - eb) / dz
    hp_s = (zs * es - zb * eb) / dz
    p_s = (phi1(zs) - phi1(zb)) / dz
    # Close roots (both |z| > 1/2): cosh/sinh form, which cannot overflow.
    eg_c = 0.5 * (es + eb)
    shc = np.sinh(sq) / np.where(sq == 0, 1.0, sq)
    shc = np.where(sq == 0, 1.0, shc)
    ef_c = np.where(sq < 1.0, np.exp(xs) * shc, ef_s)
    hp_c = eg_c + xs * ef_c
    p_c = (1.0 - eg_c + xs * ef_c) / ps
    h[idx] = ts * np.where(sep, ef_s, ef_c)
    hp[idx] = np.where(sep, hp_s, hp_c)
    g[idx] = ts * ts * np.where(sep, p_s, p_c)


def _taylor(g, h, hp, idx, a, w2, rho, tau, shape):
    r"""Rewrite elements `idx` (:math:`\max |z| \le 1`) by the Taylor series of
    the divided differences in ``z1 + z2`` and ``z1 z2``."""
    ts, a_s, w2s, rhos = _gathered((tau, a, w2, rho), shape, idx)
    sig = 2 * a_s * ts
    ps = w2s * ts * ts
    radius = float((rhos * ts).max())
    terms = series_terms(min(radius, 1.0))
    h_prev = np.zeros(ts.size)
    h_cur = np.ones(ts.size)
    e1 = np.zeros(ts.size)
    p1 = np.zeros(ts.size)
    d1 = np.zeros(ts.size)
    fact = 1.0   # (n - 1)!
    for n in range(1, terms + 1):
        # h_cur = h_{n-1} (complete homogeneous polynomial of the roots);
        # the terms of exp, phi1 and z exp z.
        d1 += h_cur / fact
        e1 += h_cur / (fact * n)
        p1 += h_cur / (fact * n * (n + 1))
        h_prev, h_cur = h_cur, sig * h_cur - ps * h_prev
        fact *= n
    h[idx] = ts * e1
    hp[idx] = d1
    g[idx] = ts * ts * p1


def mode_responses(w2, c, tau):
    r"""Step and impulse responses of ``q'' + c q' + w2 q = u`` from rest.

    Returns ``g(tau)`` (step response), ``h(tau) = g'(tau)`` (impulse
    response) and ``h'(tau)``, broadcast over the inputs, for any real
    ``w2`` (0 for a rigid-body mode; rad^2/s^2) and ``c`` (1/s), with or
    without repeated roots; ``tau`` in seconds.  With the scaled roots
    ``z1, z2 = tau (-c/2 +- sqrt(c^2/4 - w2))``: :math:`g = \tau^2
    phi1[z1, z2]`, ``h = tau exp[z1, z2]`` and ``h' = (z exp z)[z1, z2]`` (divided
    differences).  Chosen per element so that none cancels:

    * ``w2 = c = 0`` (free rigid body): exactly ``(tau^2/2, tau, 1)``;
    * :math:`\max |z| \le 1`: the Taylor series of the divided differences in
      the symmetric functions ``z1 + z2`` and ``z1 z2``, valid for
      coinciding and vanishing roots;
    * complex roots: :math:`e^{x} (\cos w, \sin w / w)` with ``x = -c tau/2``;
    * real, well separated roots: the divided differences themselves,
      with the small root computed as ``z1 z2 / z_big``;
    * real, close roots (:math:`|z| > \tfrac12` for both): the same closed form as
      for complex roots with ``cosh``/``sinh``, written with ``exp(z_i)``
      so that it cannot overflow.
    """
    w2, c, tau = (np.asarray(v, dtype=float) for v in (w2, c, tau))
    shape = np.broadcast_shapes(w2.shape, c.shape, tau.shape)
    if shape == ():
        return tuple(v.reshape(()) for v in mode_responses(
            w2.reshape(1), c.reshape(1), tau.reshape(1)))
    # Per-mode constants and the classification of each mode (small
    # arrays); one broadcast product per quantity on the full shape.
    a = -0.5 * c
    d = w2 - a * a                   # damped frequency squared (< 0: real)
    under = d > 0
    rigid = (w2 == 0) & (c == 0)
    wd = np.sqrt(np.maximum(d, 0.0))
    # Largest root modulus per unit delay: |z| = rho tau.
    rho = np.where(under, np.sqrt(np.maximum(w2, 0.0)),
                   np.abs(a) + np.sqrt(np.maximum(-d, 0.0)))
    with np.errstate(all="ignore"):
        if rigid.all():
            t = np.broadcast_to(tau, shape)
            g, h, hp = 0.5 * t * t, t.copy(), np.ones(shape)
        else:
            # Complex roots (underdamped modes) on every element; other
            # elements are overwritten below.  Divisions by per-mode
            # constants are done on the small arrays.
            inv_wd = 1.0 / np.where(under, wd, 1.0)
            inv_w2 = 1.0 / np.where(w2 == 0, 1.0, w2)
            om = wd * tau
            damped = np.any(a)
            if damped:
                ex = np.exp(a * tau)
                eg = ex * np.cos(om)
                h = ex * np.sin(om)
            else:
                # Undamped modes: no decay to compute.
                eg = np.cos(om)
                h = np.sin(om)
            h *= inv_wd                        # = tau exp(x) sin(om) / om
            g = 1.0 - eg
            if damped:
                xef = a * h                    # = x exp(x) sin(om) / om
                hp = eg + xef
                g += xef
            else:
                # x = 0: adding the signed zero a * h changes nothing.
                hp = eg
            g *= inv_w2                        # = tau^2 phi1[z1, z2]
            g, h, hp = (np.broadcast_to(v, shape).copy() if v.shape != shape
                        else v for v in (g, h, hp))
            if rigid.any():
                t = np.broadcast_to(tau, shape)
                rig = np.broadcast_to(rigid, shape)
                np.copyto(g, 0.5 * t * t, where=rig)
                np.copyto(h, t, where=rig)
                np.copyto(hp, 1.0, where=rig)
            # Short delays of non-rigid modes: Taylor series.  The rho of
            # a free rigid body is 0, so it never counts here; zero delays
            # are exact above (0, 0, 1).
            far = rho * tau > 1.0
            near = ~far & (tau != 0) & ~rigid
            if near.any():
                _taylor(g, h, hp, np.nonzero(near), a, w2, rho, tau, shape)
            # Real roots with max |z| > 1.
            real = ~under & ~rigid
            if real.any():
                fix = np.nonzero(real & far)
                if fix[0].size:
                    _real_roots(g, h, hp, fix, a, w2, d, tau, shape)
    return g, h, hp
