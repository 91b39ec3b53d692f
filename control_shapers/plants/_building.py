"""Building the residual-cost matrices of an uncertain plant's samples.

:class:`ModelBuilder` calls an :class:`~control_shapers.UncertainPlant`'s
``build`` function and stacks :func:`~control_shapers.plants.mechanical.residual_model`
of the plants it returns.  Three things make a plain per-sample builder
about as fast as a vectorized one:

* a batch probe: a builder such as ``lambda k: MechanicalSystem(1.0, 0.2,
  k, k)`` also accepts arrays; it is called once with every parameter as
  an array, and the batch is used when it returns a stack of N systems
  that agrees with per-sample builds at a few samples (otherwise, or if
  the call raises, per-sample builds, silently);
* a per-point cache keyed by the parameter values, so that the grids,
  refinement points and worst-case checks of one design build every
  point once, also when the builder only takes scalars (a
  ``ct.interconnect`` closed loop, slow to build);
* a count of the builder calls (:attr:`calls`).

A built state-space plant is handed on in the engine's realisation
(:mod:`._realise`: the continuous-time equivalent of a sampled plant,
balanced unless a fixed weight or target is given in its own
coordinates), and every sample is checked for an unstable or
negatively damped mode, refused with its parameter point.
"""

import control as ct
import numpy as np

from ._models import ResidualModels
from ._realise import continuous_equivalent, realise

__all__ = []

# Samples of a batch build compared with per-sample builds: the first
# probe of a plant, then every later batch.
_PROBE_FIRST = 3
_PROBE_LATER = 2
# Relative agreement required between a batch build and per-sample builds.
_PROBE_RTOL = 1e-12
# A pole whose real part exceeds this, relative to the largest pole
# magnitude of its sample, is unstable (the eigenvalues of a rigid body's
# Jordan block split by about sqrt(eps)).
_UNSTABLE_RTOL = 1e-7
# Batches up to this size go through the per-point cache (larger batches
# are Monte Carlo chunks or fine grids used once).
_POINT_BATCH = 4096
# Points kept in the per-point cache, and their memory (the oldest are
# dropped first): 64 MB holds about 1000 points of a 64-state plant.
_POINT_MAX = 1 << 15
_POINT_BYTES = 64 << 20


def _point_text(names, row):
    # repr: the shortest decimal that reads back to the same double.
    return "{" + ", ".join(f"{k!r}: {float(v)!r}"
                           for k, v in zip(names, row)) + "}"


def _stack(models):
    """Stack per-sample models (see ResidualModels.concat)."""
    return ResidualModels.concat(models)


def _gather(entries):
    """The models of per-point cache entries ``(models, sample)``, in
    order: one indexing per batch they come from."""
    groups = {}
    for pos, (models, j) in enumerate(entries):
        group = groups.setdefault(id(models), (models, [], []))
        group[1].append(j)
        group[2].append(pos)
    if len(groups) == 1:
        models, js, _ = groups.popitem()[1]
        return models.take(np.asarray(js, dtype=np.intp))
    parts = [models.take(np.asarray(js, dtype=np.intp))
             for models, js, _ in groups.values()]
    where = np.concatenate([pos for _, _, pos in groups.values()])
    order = np.empty_like(where)
    order[where] = np.arange(where.size)
    return _stack(parts).take(order)


class ModelBuilder:
    """Residual-cost matrices of the samples of one uncertain plant.

    Parameters
    ----------
    build : callable
        ``build(**params)`` -> plant.
    names : tuple of str
        Parameter names, in column order.
    model : callable
        ``model(plant)`` -> the plant's
        :class:`~control_shapers.plants._models.ResidualModels` (its
        :func:`~control_shapers.plants.mechanical.residual_model` with its options).
    mechanical : type
        The :class:`~control_shapers.MechanicalSystem` class (a batch
        build must return one, holding a stack).
    vectorized : bool
        The builder is declared to take arrays.
    """

    def __init__(self, build, names, model, mechanical, vectorized):
        self.build = build
        self.names = tuple(names)
        self.model = model
        self.mechanical = mechanical
        self.vectorized = bool(vectorized)
        # None: not probed yet; True: batches work; False: per sample.
        self.batch = True if vectorized else None
        self.calls = 0
        self._points = {}
        self._bytes = 0
        # Balancing moves the state coordinates: only when the model
        # takes no weight or target given in the plant's own coordinates.
        owner = getattr(model, "__self__", None)
        self.balance = getattr(owner, "_Q", None) is None and \
            getattr(owner, "_target", None) is None

    # -- one call of the builder ---------------------------------------------
    def _call(self, values):
        self.calls += 1
        return self.build(**values)

    def _one(self, row):
        """``model(build(row))`` for one parameter point, errors naming it."""
        values = dict(zip(self.names, row.tolist()))
        try:
            out = self.model(self._realised(self._call(values)))
        except np.linalg.LinAlgError as exc:
            raise ValueError(f"the plant built at {_point_text(self.names, row)} "
                             f"cannot be evaluated: {exc}") from exc
        except ValueError as exc:
            # Keep the type (ct.ControlDimension, ...), add the point.
            try:
                new = type(exc)(f"at the parameter point "
                                f"{_point_text(self.names, row)}: {exc}")
            except TypeError:
                new = ValueError(f"at the parameter point "
                                 f"{_point_text(self.names, row)}: {exc}")
            raise new from exc
        self._check_finite(out, row[np.newaxis])
        return out

    def _realised(self, plant):
        """A built state-space plant in the engine's realisation."""
        if not isinstance(plant, (ct.StateSpace, ct.TransferFunction)):
            return plant
        try:
            sys = plant if isinstance(plant, ct.StateSpace) else ct.ss(plant)
        except (ValueError, TypeError, ct.ControlMIMONotImplemented):
            # residual_model names what is wrong with it.
            return plant
        if self.balance:
            return realise(sys, "the built plant")[0]
        return continuous_equivalent(sys, "the built plant")

    def _check_finite(self, out, params):
        """Refuse non-finite matrices, naming the first bad point (the
        blocks of a MechanicalSystem were checked by its constructor)."""
        if out.mechanical or all(np.isfinite(arr).all()
                                 for arr in out.blocks):
            return
        bad = ~out.finite_rows()
        if bad.size != params.shape[0]:
            bad = np.broadcast_to(bad.all(), params.shape[:1])
        if bad.any():
            row = params[int(np.argmax(bad))]
            raise ValueError(f"build returned a plant with non-finite "
                             f"matrices at {_point_text(self.names, row)}")

    def _check_stable(self, out, params):
        """Refuse a sample with an unstable or negatively damped mode,
        naming its parameter point: its residual grows without bound, so
        no design over the box can be certified."""
        if out.mechanical:
            M, C, K, D = out.blocks[:4]
            K_sym = (K + np.swapaxes(K, -1, -2)) / 2
            C_sym = (C + np.swapaxes(C, -1, -2)) / 2
            scale = np.maximum(np.abs(K).max(axis=(-2, -1), initial=0.0),
                               1e-300)
            # M > 0, K symmetric >= 0 and C + C^T >= 0: the energy cannot
            # grow (no unstable mode); only other samples need the poles.
            ok = np.all(np.abs(K - K_sym) <= 1e-12 * scale[..., None, None],
                        axis=(-2, -1))
            with np.errstate(all="ignore"):
                ok &= np.linalg.eigvalsh(K_sym)[..., 0] >= -1e-12 * scale
                cs_ = np.abs(C).max(axis=(-2, -1), initial=0.0)
                ok &= np.linalg.eigvalsh(C_sym)[..., 0] >= -1e-12 * np.maximum(
                    cs_, 1e-300)
            ok = np.broadcast_to(ok, (out.N,))
            if ok.all():
                return
            check = np.flatnonzero(~ok)
            A = out.take(check).as_tuple()[0]
        else:
            check = np.arange(out.N)
            A = out.blocks[0]
        A = np.asarray(A, dtype=float).reshape((-1,) + A.shape[-2:])
        if A.shape[0] != check.size:
            A = np.broadcast_to(A, (check.size,) + A.shape[-2:])
        rows = params[np.minimum(check, params.shape[0] - 1)]
        _refuse_unstable(A, rows, self.names)

    # -- batches ---------------------------------------------------------------
    def _batch_call(self, params):
        """One call with every parameter as an array: the stacked models,
        or None when the builder did not give a stack of N systems."""
        N = params.shape[0]
        columns = {k: params[:, i].copy() for i, k in enumerate(self.names)}
        if self.vectorized:
            try:
                plant = self._call(columns)
            except (TypeError, ValueError) as exc:
                hint = (f"{exc} (vectorized=True calls build once with an "
                        f"array of the {N} values of each parameter; use "
                        "vectorized=False for a builder that takes numbers)")
                try:
                    new = type(exc)(hint)
                except TypeError:
                    new = ValueError(hint)
                raise new from exc
            if not isinstance(plant, self.mechanical):
                raise TypeError("a vectorized build must return a "
                                "MechanicalSystem (with stacked matrices)")
            size = plant.batch_size
            if size not in (None, 1, N):
                raise ct.ControlDimension(
                    f"a vectorized build returned a stack of {size} systems "
                    f"for {N} parameter samples: it must return N systems "
                    "(one per entry of its array arguments)")
        else:
            try:
                plant = self._call(columns)
            except Exception:
                # A builder that needs scalars (float(k), if k > 1, ...).
                return None
            if not isinstance(plant, self.mechanical) or \
                    plant.batch_size != N:
                return None
        try:
            models = self.model(plant)
        except (ValueError, np.linalg.LinAlgError):
            if self.vectorized:
                raise
            return None
        return models.broadcast(N)

    def _agrees(self, out, params):
        """Compare a batch with per-sample builds at a few samples."""
        N = params.shape[0]
        count = _PROBE_FIRST if self.batch is None else _PROBE_LATER
        picks = sorted({0, N - 1, N // 2}) if count >= 3 else sorted({0, N - 1})
        for i in picks:
            ref = self._one(params[i])
            if ref.scaled != out.scaled or not out.same_shapes(ref):
                return False
            for j in range(len(out.blocks)):
                a, b = out.row(j, i), ref.row(j, 0)
                scale = max(float(np.abs(b).max(initial=0.0)), 1e-300)
                if not np.allclose(a, b, rtol=_PROBE_RTOL,
                                   atol=_PROBE_RTOL * scale):
                    return False
        return True

    def fresh(self, params):
        """Models of `params` (N, nparams), without any cache."""
        N = params.shape[0]
        if self.vectorized:
            out = self._batch_call(params)
            self._check_finite(out, params)
            self._check_stable(out, params)
            return out
        if self.batch is not False and N > 1:
            out = self._batch_call(params)
            if out is not None and self._agrees(out, params):
                self.batch = True
                self._check_finite(out, params)
                self._check_stable(out, params)
                return out
            self.batch = False
        out = _stack([self._one(row) for row in params])
        self._check_stable(out, params)
        return out

    def models(self, params, cache=True):
        """Models of `params`, through the per-point cache for small
        batches when `cache`."""
        N = params.shape[0]
        if not cache or N > _POINT_BATCH:
            return self.fresh(params)
        params = np.ascontiguousarray(params, dtype=float)
        keys = [row.tobytes() for row in params]
        # One look-up per key (a snapshot: threads sharing the plant may
        # evict entries meanwhile).
        entries = [self._points.get(key) for key in keys]
        missing = {}
        for i, (key, entry) in enumerate(zip(keys, entries)):
            if entry is None and key not in missing:
                missing[key] = i
        if not missing:
            return _gather(entries)
        idx = np.fromiter(missing.values(), dtype=np.intp, count=len(missing))
        built = self.fresh(params[idx]).freeze()
        # Entries are (models, sample) pairs referring to the batch of new
        # points (read-only; the caller gets it as is when it is all new),
        # which FIFO eviction frees when its last entry goes.
        new = {key: (built, j) for j, key in enumerate(missing)}
        if len(missing) == N and np.array_equal(idx, np.arange(N)):
            out = built
        else:
            out = _gather([new[key] if entry is None else entry
                           for key, entry in zip(keys, entries)])
        size = built.point_nbytes()
        if size * len(new) <= _POINT_BYTES:
            self._points.update(new)
            self._bytes += size * len(new)
            while len(self._points) > _POINT_MAX or \
                    self._bytes > _POINT_BYTES:
                # Tolerant of threads sharing the plant: another may have
                # removed the entry first.
                try:
                    self._points.pop(next(iter(self._points)), None)
                except (StopIteration, RuntimeError):
                    break
                self._bytes -= size
        return out


def _refuse_unstable(A, rows, names):
    """Refuse the first of the state matrices `A` (N, n, n) with an
    unstable or negatively damped mode, naming its parameter point (row
    of `rows`): its residual grows without bound, so no design over the
    box can be certified."""
    with np.errstate(all="ignore"):
        lam = np.linalg.eigvals(A)
    top = np.maximum(np.abs(lam).max(axis=-1, initial=0.0), 1e-300)
    growth = lam.real.max(axis=-1, initial=-np.inf)
    bad = growth > _UNSTABLE_RTOL * top
    if not bad.any():
        return
    i = int(np.argmax(bad))
    p = lam[i][int(np.argmax(lam[i].real))]
    kind = ("an unstable mode (negative damping: pole" if p.imag
            else "an unstable pole (at")
    raise ValueError(
        f"the plant built at {_point_text(names, rows[i])} has {kind} "
        f"{p:.4g}), so its residual grows without bound and no "
        "design over the box can be certified: narrow the bounds to "
        "stable plants (or stabilise the plant)")
