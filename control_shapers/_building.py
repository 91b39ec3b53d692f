"""Building the residual-cost matrices of an uncertain plant's samples.

:class:`ModelBuilder` calls an :class:`~control_shapers.UncertainPlant`'s
``build`` function and stacks :func:`~control_shapers.plant.residual_model`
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
"""

import control as ct
import numpy as np

__all__ = []

# Samples of a batch build compared with per-sample builds: the first
# probe of a plant, then every later batch.
_PROBE_FIRST = 3
_PROBE_LATER = 2
# Relative agreement required between a batch build and per-sample builds.
_PROBE_RTOL = 1e-12
# Batches up to this size go through the per-point cache (larger batches
# are Monte Carlo chunks or fine grids used once).
_POINT_BATCH = 4096
# Points kept in the per-point cache, and their memory (the oldest are
# dropped first): 64 MB holds about 1000 points of a 64-state plant.
_POINT_MAX = 1 << 15
_POINT_BYTES = 64 << 20


def _point_text(names, row):
    return "{" + ", ".join(f"{k!r}: {v:.17g}" for k, v in zip(names, row)) + "}"


def _stack(models):
    """Stack per-sample ``residual_model`` tuples."""
    scaled = {m[4] for m in models}
    if len(scaled) != 1:
        raise ValueError("build must give the same kind of target at "
                         "every parameter value")
    if len({m[0].shape for m in models}) != 1:
        raise ct.ControlDimension("build must give plants of one size")
    return tuple(np.stack([m[i] for m in models]) for i in range(4)) + (
        scaled.pop(),)


class ModelBuilder:
    """Residual-cost matrices of the samples of one uncertain plant.

    Parameters
    ----------
    build : callable
        ``build(**params)`` -> plant.
    names : tuple of str
        Parameter names, in column order.
    model : callable
        ``model(plant)`` -> ``(A, B, Q, x_f, scaled)`` (the plant's
        :func:`~control_shapers.plant.residual_model` with its options).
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

    # -- one call of the builder ---------------------------------------------
    def _call(self, values):
        self.calls += 1
        return self.build(**values)

    def _one(self, row):
        """``model(build(row))`` for one parameter point, errors naming it."""
        values = dict(zip(self.names, row.tolist()))
        try:
            out = self.model(self._call(values))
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

    def _check_finite(self, out, params):
        """Refuse non-finite matrices, naming the first bad point."""
        if all(np.isfinite(arr).all() for arr in out[:4]):
            return
        bad = np.zeros(params.shape[0], dtype=bool)
        for arr in out[:4]:
            arr = np.asarray(arr)
            if arr.ndim and arr.shape[0] == params.shape[0] and arr.ndim > 1:
                bad |= ~np.isfinite(arr.reshape(arr.shape[0], -1)).all(axis=1)
            elif not np.all(np.isfinite(arr)):
                bad[:] = True
        if bad.any():
            row = params[int(np.argmax(bad))]
            raise ValueError(f"build returned a plant with non-finite "
                             f"matrices at {_point_text(self.names, row)}")

    # -- batches ---------------------------------------------------------------
    def _batch_call(self, params):
        """One call with every parameter as an array: the stacked models,
        or None when the builder did not give a stack of N systems."""
        N = params.shape[0]
        columns = {k: params[:, i].copy() for i, k in enumerate(self.names)}
        if self.vectorized:
            plant = self._call(columns)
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
            A, B, Qm, x_f, scaled = self.model(plant)
        except (ValueError, np.linalg.LinAlgError):
            if self.vectorized:
                raise
            return None
        n = A.shape[-1]
        out = (np.broadcast_to(A, (N, n, n)), np.broadcast_to(B, (N, n)),
               np.broadcast_to(Qm, (N, n, n)), np.broadcast_to(x_f, (N, n)))
        return tuple(np.ascontiguousarray(a) for a in out) + (scaled,)

    def _agrees(self, out, params):
        """Compare a batch with per-sample builds at a few samples."""
        N = params.shape[0]
        count = _PROBE_FIRST if self.batch is None else _PROBE_LATER
        picks = sorted({0, N - 1, N // 2}) if count >= 3 else sorted({0, N - 1})
        for i in picks:
            ref = self._one(params[i])
            if ref[4] != out[4]:
                return False
            for a, b in zip(out[:4], ref[:4]):
                b = np.asarray(b)
                if a[i].shape != b.shape:
                    return False
                scale = max(float(np.abs(b).max(initial=0.0)), 1e-300)
                if not np.allclose(a[i], b, rtol=_PROBE_RTOL,
                                   atol=_PROBE_RTOL * scale):
                    return False
        return True

    def fresh(self, params):
        """Models of `params` (N, nparams), without any cache."""
        N = params.shape[0]
        if self.vectorized:
            out = self._batch_call(params)
            self._check_finite(out, params)
            return out
        if self.batch is not False and N > 1:
            out = self._batch_call(params)
            if out is not None and self._agrees(out, params):
                self.batch = True
                self._check_finite(out, params)
                return out
            self.batch = False
        return _stack([self._one(row) for row in params])

    def models(self, params, cache=True):
        """Models of `params`, through the per-point cache for small
        batches when `cache`."""
        N = params.shape[0]
        if not cache or N > _POINT_BATCH:
            return self.fresh(params)
        params = np.ascontiguousarray(params, dtype=float)
        keys = [row.tobytes() for row in params]
        missing = {}
        for i, key in enumerate(keys):
            if key not in self._points and key not in missing:
                missing[key] = i
        if not missing:
            return _stack([self._points[key] for key in keys])
        idx = np.fromiter(missing.values(), dtype=np.intp, count=len(missing))
        built = self.fresh(params[idx])
        whole = len(missing) == N and np.array_equal(idx, np.arange(N))
        # A batch of new points only: views of it (the caller gets it
        # read-only, the entries hold exactly its memory, and FIFO
        # eviction frees it as a whole); else copies, so that a view does
        # not keep a batch alive for a few of its points.
        take = (lambda a, j: a[j]) if whole else (lambda a, j: a[j].copy())
        new = {key: tuple(take(a, j) for a in built[:4]) + (built[4],)
               for j, key in enumerate(missing)}
        if whole:
            out = built
        else:
            out = _stack([new[key] if key in new else self._points[key]
                          for key in keys])
        size = sum(a[0].nbytes for a in built[:4])
        if size * len(new) <= _POINT_BYTES:
            self._points.update(new)
            self._bytes += size * len(new)
            while len(self._points) > _POINT_MAX or \
                    self._bytes > _POINT_BYTES:
                self._points.pop(next(iter(self._points)))
                self._bytes -= size
        return out
