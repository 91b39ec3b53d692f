"""The modes of an uncertain box for the shortest-filter design (private):
read once per sample (eigenvalues and eigenvectors of the state matrix,
no residual weight), tracked across the box by continuity of their
eigenvectors (not by their order in frequency, so that a mode crossing
another keeps its identity), and the certification check of a filter
over the box: for one parameter, the tracked modes interpolated between
the design samples on a grid sized to the filter's duration, and every
local maximum near the tolerance built exactly and evaluated."""

import numpy as np
from scipy.interpolate import CubicSpline, RegularGridInterpolator
from scipy.optimize import linear_sum_assignment, minimize, minimize_scalar

from .. import _validate, config
from ..families._shortest_lp import _MARGIN
from ..plants import modes as _modal
from ..plants._adapt import as_state_matrices
from ..plants._box import _check_num
from ..plants._building import _refuse_unstable
from ..plants._poles import _oscillatory_index
from ._shortest import _ADD_MAX, _vibration

__all__ = []

# Points per period of V along the parameter, and bounds of the grid.
_PER_PERIOD, _CHECK_MIN, _CHECK_MAX = 16, 201, 20001
# Local maxima above this fraction of vtol are built and evaluated.
_NEAR = 0.9
# Largest number of samples tracked pairwise (beyond, against the
# reference sample only).
_WALK_MAX = 20000
# Grid points of the one-parameter walk between arbitrary samples.
_WALK_NUM = 41
# Worst points of a several-parameter fine grid polished by L-BFGS-B.
_POLISH = 3
# Several parameters: points per axis of the interpolated check grid
# (bounds), and its largest size.
_AXIS_MIN, _AXIS_MAX, _DENSE_MAX = 11, 201, 200000


def _state_matrices(plant, params, cache=True):
    """State matrices (N, n, n) of the samples, A only: a vectorized
    builder's batch of models (its blocks, no weight is formed), else
    each sample built and its state matrix read (the residual weight of
    a state-space plant is not needed for its modes)."""
    if plant.vectorized:
        return np.asarray(plant.residual_models(params, cache=cache)[0],
                          dtype=float)
    out = []
    for row in params:
        point = dict(zip(plant.names, row.tolist()))
        A = as_state_matrices(plant.plant(point),
                              name=f"the plant built at {point}")
        if not np.all(np.isfinite(A)):
            raise ValueError(f"the plant built at {point} has non-finite "
                             "entries")
        out.append(A[0])
    out = np.asarray(out, dtype=float)
    _refuse_unstable(out, params, plant.names)
    return out


def _eig_modes(A, where):
    """Per sample: wn, zeta (N, m) in frequency order (the rule of
    :func:`~control_shapers.ringing_modes`, with its checks) and the
    unit eigenvectors (N, n, m) of the same poles."""
    wn, zeta = _modal._mode_table(A, where)
    lam, vec = np.linalg.eig(A)
    vecs = np.empty((A.shape[0], A.shape[1], wn.shape[1]), dtype=complex)
    for s in range(A.shape[0]):
        idx = _oscillatory_index(lam[s])
        v = vec[s][:, idx]
        vecs[s] = v / np.linalg.norm(v, axis=0)
    return wn, zeta, vecs


def _match(ref, vecs):
    """Column order of `vecs` (n, m) that follows the modes of `ref`
    (n, m): the assignment of largest total eigenvector overlap."""
    overlap = np.abs(ref.conj().T @ vecs)
    rows, cols = linear_sum_assignment(-overlap)
    return cols[np.argsort(rows)]


def _track(wn, zeta, vecs, params, lower, span, ref):
    """Reorder the columns of each sample so that column j is the mode
    that is column j (in frequency order) at sample `ref`: along the
    samples sorted by their distance from `ref` for one parameter (each
    matched to its neighbour nearer to `ref`), against `ref` itself for
    several.  Returns wn, zeta, vecs reordered."""
    N, m = wn.shape
    if m == 1 or N == 1:
        return wn, zeta, vecs
    wn, zeta, vecs = wn.copy(), zeta.copy(), vecs.copy()
    u = (params - lower) / span
    if params.shape[1] == 1 and N <= _WALK_MAX:
        order = np.argsort(u[:, 0], kind="stable")
        pos = int(np.flatnonzero(order == ref)[0])
        walks = (order[pos:], order[pos::-1])
    else:
        walks = [np.concatenate(([ref], np.delete(np.arange(N), ref)))]
        walks = [[ref, s] for s in walks[0][1:]]
    for walk in walks:
        for prev, s in zip(walk[:-1], walk[1:]):
            cols = _match(vecs[prev], vecs[s])
            wn[s], zeta[s], vecs[s] = wn[s, cols], zeta[s, cols], \
                vecs[s][:, cols]
    return wn, zeta, vecs


def _walk_points(plant, params):
    """The samples at which the modes of `params` are read: the nominal
    first (mode indices are the nominal plant's), for one parameter a
    grid of the box (so that a crossing between two samples far apart is
    followed step by step), then `params`; returns them and the number
    of rows before `params`."""
    nominal = np.atleast_2d(plant.nominal)
    extra = np.zeros((0, plant.nparams))
    if plant.nparams == 1:
        # No step of the walk longer than the grid's (samples that dense
        # already are the walk: no extra builds).
        p = np.unique(np.concatenate([nominal[:, 0], params[:, 0]]))
        step = (plant.upper[0] - plant.lower[0]) / (_WALK_NUM - 1)
        if np.diff(p).max(initial=0.0) > step * (1 + 1e-9):
            extra = plant.grid(_WALK_NUM)
    return np.vstack([nominal, extra, params]), 1 + extra.shape[0]


def _tracked_modes(A, params, lower, span):
    """wn, zeta (N, m) of every mode of the state matrices `A` (N, n, n)
    at `params` (N, nparams), each column one mode followed from row 0
    by the continuity of its eigenvector (columns in row 0's frequency
    order)."""
    wn, zeta, vecs = _eig_modes(A, "some parameter values")
    wn, zeta, _ = _track(wn, zeta, vecs, params, lower, span, 0)
    return wn, zeta


class BoxModes:
    """The tracked modes of an uncertain plant at the design samples and
    the check of a filter over the box."""

    def __init__(self, plant, params, picked):
        self.plant, self.picked = plant, tuple(picked)
        self.lower, self.span = plant.lower, plant.upper - plant.lower
        nominal = np.atleast_2d(plant.nominal)
        # The nominal first: mode indices are those of the nominal plant.
        self.params = np.vstack([nominal, params])
        A = _state_matrices(plant, self.params)
        wn, zeta, vecs = _eig_modes(A, "some parameter values")
        wn, zeta, vecs = _track(wn, zeta, vecs, self.params, self.lower,
                                self.span, 0)
        cols = list(self.picked)
        self.wn, self.zeta = wn[1:, cols], zeta[1:, cols]
        self.ref = vecs[0][:, cols]
        self.all_wn, self.all_zeta, self.vecs = wn, zeta, vecs
        self._spline, self._fine = None, None
        self._interp = (self._tensor_interpolant(wn[1:, cols], zeta[1:, cols])
                        if plant.nparams > 1 else None)
        p = self.params[:, 0]
        if plant.nparams == 1 and np.unique(p).size >= 5 and \
                p.min() <= plant.lower[0] and p.max() >= plant.upper[0]:
            order = np.unique(p, return_index=True)[1]
            self._spline = (CubicSpline(p[order], wn[order][:, cols]),
                            CubicSpline(p[order], zeta[order][:, cols]))

    def _tensor_interpolant(self, wn, zeta):
        """Several parameters on a tensor grid: the axes and a linear
        interpolant of the tracked (wn, zeta) over it (None for other
        point sets)."""
        pts = self.params[1:]
        axes = [np.unique(pts[:, i]) for i in range(pts.shape[1])]
        shape = tuple(a.size for a in axes)
        covers = all(a[0] <= lo + 1e-12 * d and a[-1] >= lo + d - 1e-12 * d
                     for a, lo, d in zip(axes, self.lower, self.span))
        if not covers or min(shape) < 2 or \
                int(np.prod(shape)) != pts.shape[0]:
            return None
        idx = tuple(np.searchsorted(a, pts[:, i]) for i, a in
                    enumerate(axes))
        values = np.full(shape + (2 * wn.shape[1],), np.nan)
        values[idx] = np.hstack([wn, zeta])
        if not np.all(np.isfinite(values)):
            return None
        return axes, RegularGridInterpolator(axes, values)

    def at(self, params):
        """Tracked (wn, zeta) (N, m) of the picked modes at `params`
        (built exactly; each sample matched to the nearest design
        sample's eigenvectors)."""
        params = np.atleast_2d(np.asarray(params, dtype=float))
        A = _state_matrices(self.plant, params, cache=False)
        wn, zeta, vecs = _eig_modes(A, "some parameter values")
        u = (params - self.lower) / self.span
        u_d = (self.params - self.lower) / self.span
        out_w = np.empty((params.shape[0], len(self.picked)))
        out_z = np.empty_like(out_w)
        for s in range(params.shape[0]):
            near = int(np.argmin(np.sum((u_d - u[s]) ** 2, axis=1)))
            cols = _match(self.vecs[near], vecs[s])[list(self.picked)]
            out_w[s], out_z[s] = wn[s, cols], zeta[s, cols]
        return out_w, out_z

    def check(self, vtol, state):
        """``check(amps, times)`` for the solver: the worst V over the
        box (exact at the design samples and at every local maximum near
        vtol) and the points to add; `state` receives the report."""
        def check(amps, times):
            v_d = _vibration(amps, times, self.wn, self.zeta)   # (N, m)
            cand_p, cand_w, cand_z = self._candidates(amps, times, vtol)
            v_c = (_vibration(amps, times, cand_w, cand_z) if cand_p.size
                   else np.zeros((0, v_d.shape[1])))
            params = np.vstack([self.params[1:], cand_p])
            w_all = np.vstack([self.wn, cand_w])
            z_all = np.vstack([self.zeta, cand_z])
            v = np.vstack([v_d, v_c])
            k = np.argmax(v, axis=0)
            m = np.arange(v.shape[1])
            flat = int(np.argmax(v.max(axis=1)))
            worst = float(v[flat].max())
            state.update(worst=worst, where=params[flat],
                         per_mode=v[k, m], per_mode_params=params[k],
                         at=np.column_stack([w_all[k, m], z_all[k, m]]))
            bad = np.flatnonzero(v.ravel() > vtol * (1 - _MARGIN))
            bad = bad[np.argsort(v.ravel()[bad])[::-1][:_ADD_MAX]]
            return worst, (w_all.ravel()[bad], z_all.ravel()[bad])
        return check

    def _candidates(self, amps, times, vtol):
        """Parameter points of the local maxima of V near vtol and their
        exact tracked modes: from the interpolated modes for one
        parameter, else the fine grid of the box."""
        if self._spline is None:
            return self._grid_candidates(amps, times, vtol)
        sw, sz = self._spline
        lo, hi = self.lower[0], self.lower[0] + self.span[0]
        w_span = float(np.ptp(self.wn, axis=0).max())
        num = int(np.clip(np.ceil(_PER_PERIOD * w_span * times[-1]
                                  / (2 * np.pi)) + 1, _CHECK_MIN,
                          _CHECK_MAX))
        p = np.linspace(lo, hi, num)
        v = _vibration(amps, times, sw(p), np.clip(sz(p), 0.0, 0.999999))
        found = []
        for j in range(v.shape[1]):
            row = v[:, j]
            peak = np.ones(num, dtype=bool)
            peak[1:] &= row[1:] >= row[:-1]
            peak[:-1] &= row[:-1] >= row[1:]
            for i in np.flatnonzero(peak & (row > _NEAR * vtol)):
                if 0 < i < num - 1:
                    res = minimize_scalar(
                        lambda q, j=j: -float(_vibration(
                            amps, times, sw(q)[j],
                            np.clip(sz(q)[j], 0.0, 0.999999))),
                        bounds=(p[i - 1], p[i + 1]), method="bounded",
                        options={"xatol": 1e-10 * max(1.0, abs(p[i]))})
                    found.append(float(res.x))
                else:
                    found.append(float(p[i]))
        if not found:
            return np.zeros((0, 1)), np.zeros((0, v.shape[1])), \
                np.zeros((0, v.shape[1]))
        cand = np.unique(found)[:, None]
        w, z = self.at(cand)
        return cand, w, z

    def _interpolated_candidates(self, amps, times, vtol):
        """Several parameters on a tensor grid: V on the modes
        interpolated over a grid of the box sized to the filter's
        duration and each axis's spread of frequencies (16 points per
        period of V), its worst points and those polished on the
        interpolant by L-BFGS-B, each built and evaluated exactly."""
        axes, interp = self._interp
        m = self.wn.shape[1]
        grid_w = interp.values[..., :m]
        counts = []
        for i, axis in enumerate(axes):
            spread = float(np.ptp(grid_w, axis=i).max())
            counts.append(int(np.clip(np.ceil(
                _PER_PERIOD * spread * times[-1] / (2 * np.pi)) + 1,
                max(_AXIS_MIN, axis.size), _AXIS_MAX)))
        while np.prod(counts, dtype=float) > _DENSE_MAX:
            counts = [max(2, int(c * 0.9)) for c in counts]
        dense = np.stack(np.meshgrid(*[np.linspace(a[0], a[-1], c) for a, c
                                       in zip(axes, counts)],
                                     indexing="ij"), axis=-1).reshape(
            -1, len(axes))

        def v_of(q):
            wz = interp(q)
            return _vibration(amps, times, wz[:, :m],
                              np.clip(wz[:, m:], 0.0, 0.999999)).max(axis=1)
        v = v_of(dense)
        top = np.argsort(v)[::-1][:_POLISH]
        cand = [dense[i] for i in np.argsort(v)[::-1][:4 * _POLISH]
                if v[i] > _NEAR * vtol]
        lo = np.array([a[0] for a in axes])
        hi = np.array([a[-1] for a in axes])
        for i in top:
            res = minimize(lambda q: -float(v_of(q[None, :])[0]), dense[i],
                           method="L-BFGS-B", bounds=list(zip(lo, hi)),
                           options={"maxiter": 30})
            cand.append(np.clip(res.x, lo, hi))
        cand = np.unique(np.vstack(cand), axis=0)
        w, z = self.at(cand)
        return cand, w, z

    def _grid_candidates(self, amps, times, vtol):
        """Several parameters: the fine grid of the box (built once,
        tracked), and the L-BFGS-B polish of its worst points; on a
        tensor design grid, the interpolated check instead."""
        if self._interp is not None:
            return self._interpolated_candidates(amps, times, vtol)
        if self._fine is None:
            total = _validate.count(config._get("check_grid"),
                                    "shapers.check_grid", minimum=3)
            fine = self.plant.grid(_check_num(self.plant, total))
            self._fine = (fine, *self.at(fine))
        fine, w_f, z_f = self._fine
        v = _vibration(amps, times, w_f, z_f).max(axis=1)
        cand = [fine[i] for i in np.argsort(v)[::-1][:_POLISH]
                if v[i] > _NEAR * vtol]
        for i in np.argsort(v)[::-1][:_POLISH]:
            res = minimize(
                lambda q: -float(_vibration(
                    amps, times, *self.at(q * self.span + self.lower))
                    .max()),
                (fine[i] - self.lower) / self.span, method="L-BFGS-B",
                bounds=[(0.0, 1.0)] * self.plant.nparams,
                options={"maxiter": 20})
            cand.append(res.x * self.span + self.lower)
        cand = np.vstack([fine] + [np.atleast_2d(c) for c in cand])
        w, z = self.at(cand[fine.shape[0]:])
        return cand, np.vstack([w_f, w]), np.vstack([z_f, z])
