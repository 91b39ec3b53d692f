"""Result types of :func:`control_shapers.estimate_modes`, and the
fitted modal model."""

import dataclasses

import control as ct
import numpy as np
import scipy.special
import scipy.stats

from .. import _validate
from ..exceptions import ConvergenceWarning, _warn
from ..residual._equal import same
from . import _fit as fit

__all__ = ["ModeEstimate", "ModeEstimates"]


@dataclasses.dataclass(frozen=True, repr=False)
class ModeEstimate:
    r"""One estimated mode: ``wn``, ``zeta`` and their confidence intervals.

    Made by :func:`estimate_modes`; immutable.  Each parameter is kept as
    the attribute of the same name.

    Parameters
    ----------
    wn : float
        Undamped natural frequency, rad/s.
    zeta : float
        Damping ratio, in (0, 1).
    residue : complex
        Residue :math:`r` of the upper pole :math:`p` in the fitted model
        :math:`\sum_k r_k/(s - p_k) + \bar r_k/(s - \bar p_k) + d`: for
        frequency data and step tests the transfer function's (output per
        unit input); for a zero or absent input (free decay, or
        ``ct.impulse_response``, whose recorded input is zero) that of the
        response's Laplace transform, which is the transfer function's for
        a unit impulse test.  ``nan`` for a power spectrum (no phase).
    amplitude : float
        Peak gain of the mode's term :math:`r/(s - p) + \bar r/(s - \bar
        p)`, its magnitude at :math:`s = j\omega_d` (output per unit input; per unit
        impulse area for a free decay).  For a power spectrum, the fitted
        peak height of the mode's resonance in the spectrum's units.
    wn_interval : (float, float)
        Confidence interval of `wn`, rad/s.
    zeta_interval : (float, float)
        Confidence interval of `zeta`, inside (0, 1).
    wn_std, zeta_std : float
        Standard errors from the fit's covariance.
    confidence : float
        Confidence level of the intervals (default 0.95).
    """

    wn: float
    zeta: float
    residue: complex
    amplitude: float
    wn_interval: tuple
    zeta_interval: tuple
    wn_std: float
    zeta_std: float
    confidence: float = 0.95

    @property
    def pole(self):
        r"""Upper continuous pole :math:`-\zeta\omega_n + j\omega_n
        \sqrt{1 - \zeta^2}`, 1/s."""
        return complex(self.wn * (-self.zeta + 1j * np.sqrt(1 - self.zeta ** 2)))

    @property
    def wd(self):
        r"""Damped natural frequency :math:`\omega_n \sqrt{1 - \zeta^2}`,
        rad/s."""
        return float(self.wn * np.sqrt(1 - self.zeta ** 2))

    def __eq__(self, other):
        # NaN intervals (a singular covariance) equal themselves, so that
        # a copy or an unpickled estimate equals its original.
        if not isinstance(other, ModeEstimate):
            return NotImplemented
        return same(dataclasses.astuple(self), dataclasses.astuple(other))

    def __hash__(self):
        return hash((self.wn, self.zeta))     # never NaN

    def __repr__(self):
        pct = f"{100 * self.confidence:g}%"
        lo, hi = self.wn_interval
        zlo, zhi = self.zeta_interval
        return (f"ModeEstimate(wn={self.wn:.6g} rad/s [{lo:.6g}, {hi:.6g}], "
                f"zeta={self.zeta:.4g} [{zlo:.4g}, {zhi:.4g}], {pct})")


class ModeEstimates(tuple):
    """Estimated modes, a tuple of :class:`ModeEstimate` sorted by ``wn``.

    Made by :func:`estimate_modes`.  Each keyword is kept as the attribute
    of the same name.

    Parameters
    ----------
    modes : iterable of ModeEstimate
        The estimated modes (sorted by ``wn`` here).
    **info
        The fit's description, each keyword optional: `method`, `order`,
        `criterion`, `data_kind`, `model`, `confidence`, `offset`,
        `residual_std`, `criterion_values` and `reason`, as listed below.

    Attributes
    ----------
    method : str
        How the modes were found, e.g. ``'ERA + NLS'``.
    order : int
        Number of states of the selected modal model (2 per mode).
    criterion : str
        The order-selection criterion, ``'MDL'``.
    data_kind : str
        ``'time'``, ``'frequency'`` or ``'psd'``.
    model : control.StateSpace
        The fitted model (see :func:`estimate_modes`).
    confidence : float
        Confidence level of the intervals.
    offset : float
        Fitted constant: final value for a step test, sensor offset for a
        free decay, feedthrough for frequency data, noise floor for a
        spectrum.
    residual_std : float
        Standard deviation of the fit residuals (data units; for a
        spectrum, of the natural log of the spectrum).
    criterion_values : dict
        Criterion value for each number of modes tried (0: the model
        without a mode).
    reason : str or None
        Why no mode was reported, for an empty result; else None.
    wn : ndarray
        Undamped natural frequencies of the modes, rad/s.
    zeta : ndarray
        Damping ratios of the modes.

    Notes
    -----
    The estimates pickle (the model travels as its matrices) and compare
    equal to their copies: two `ModeEstimates` are equal if their modes,
    their descriptions and their models' matrices are.
    """

    _INFO = ("method", "order", "criterion", "data_kind", "model",
             "confidence", "offset", "residual_std", "criterion_values",
             "reason")

    def __new__(cls, modes, **info):
        self = super().__new__(cls, sorted(modes, key=lambda m: m.wn))
        for key in cls._INFO:
            setattr(self, key, info.pop(key, None))
        _validate.check_kwargs(info)
        return self

    def __reduce__(self):
        # A python-control StateSpace holds a lambda and does not pickle:
        # send its matrices and name, rebuild it on loading.
        info = {key: getattr(self, key) for key in self._INFO}
        model = info.pop("model")
        spec = None if model is None else (
            model.A, model.B, model.C, model.D, model.name)
        return (_rebuild, (type(self), tuple(self), info, spec))

    def __eq__(self, other):
        if not isinstance(other, ModeEstimates):
            return tuple.__eq__(self, other)
        if tuple(self) != tuple(other):
            return False
        mine, theirs = _description(self), _description(other)
        return mine.keys() == theirs.keys() and all(
            same(mine[k], theirs[k]) for k in mine)

    def __ne__(self, other):
        equal = self.__eq__(other)
        return equal if equal is NotImplemented else not equal

    __hash__ = tuple.__hash__

    @property
    def wn(self):
        """Undamped natural frequencies, rad/s (array)."""
        return np.array([m.wn for m in self])

    @property
    def zeta(self):
        """Damping ratios (array)."""
        return np.array([m.zeta for m in self])

    def __repr__(self):
        head = (f"ModeEstimates({self.data_kind}, {self.method}, "
                f"{len(self)} mode(s), order {self.order} by "
                f"{self.criterion})")
        lines = [head]
        lines += ["  " + repr(m) for m in self]
        return "\n".join(lines)


def _rebuild(cls, modes, info, spec):
    model = None if spec is None else ct.ss(*spec[:4], name=spec[4])
    return cls(modes, model=model, **info)


def _description(estimates):
    out = {key: getattr(estimates, key) for key in estimates._INFO}
    model = out.pop("model")
    if model is not None:
        out["model"] = (model.A, model.B, model.C, model.D)
    return out


def _peak_gain(residues, poles):
    wd = poles.imag
    s = 1j * wd
    return np.abs(residues / (s - poles) + residues.conj() / (s - poles.conj()))


def _package(res, wn, zeta, residues, amplitude, cov, rcond, index, d,
             confidence, *, data_kind, method, offset, criteria,
             criterion="MDL", psd_gains=None, psd_power=0):
    zq = scipy.stats.norm.ppf(0.5 + confidence / 2)
    if rcond < 1e-12:
        _warn("estimate_modes: the fit's covariance is singular "
              "(modes not identifiable from these data); the "
              "intervals are nan", ConvergenceWarning)
        cov = np.full_like(cov, np.nan)
    modes = []
    for k, (iw, iz) in enumerate(index):
        sw, sz = np.sqrt(cov[iw, iw]), np.sqrt(cov[iz, iz])
        z = zeta[k]
        logit = np.log(z / (1 - z))
        half = zq * sz / (z * (1 - z))
        zint = tuple(float(scipy.special.expit(v))
                     for v in (logit - half, logit + half))
        wint = (float(max(wn[k] - zq * sw, 0.0)), float(wn[k] + zq * sw))
        modes.append(ModeEstimate(
            wn=float(wn[k]), zeta=float(z), residue=complex(residues[k]),
            amplitude=float(amplitude[k]), wn_interval=wint,
            zeta_interval=zint, wn_std=float(sw), zeta_std=float(sz),
            confidence=confidence))
    order = np.argsort(wn)
    if psd_gains is None:
        model = _modal_statespace(wn[order], zeta[order], residues[order], d)
    else:
        model = _modal_statespace(wn[order], zeta[order], None, 0.0,
                                  gains=psd_gains[order], power=psd_power)
    dof = max(res.fun.size - res.x.size, 1)
    return ModeEstimates(
        modes, method=method, order=2 * len(modes), criterion=criterion,
        data_kind=data_kind, model=model, confidence=confidence,
        offset=float(offset), residual_std=float(np.sqrt(2 * res.cost / dof)),
        criterion_values=criteria)


def _modal_statespace(wn, zeta, residues, d, gains=None, power=0):
    """Block-diagonal modal ``StateSpace`` of ``sum r/(s-p) + conj + d``.

    With `gains`, mode k is ``gains[k] s**power / (s**2 + 2 zeta wn s +
    wn**2)`` (power 0, 1 or 2: displacement, velocity, acceleration).
    """
    m = wn.size
    a = np.zeros((2 * m, 2 * m))
    b = np.zeros((2 * m, 1))
    c = np.zeros((1, 2 * m))
    p = fit.upper_pole(wn, zeta)
    for k in range(m):            # a few modes: a loop over modes is fine
        a[2 * k:2 * k + 2, 2 * k:2 * k + 2] = [
            [0, 1], [-wn[k] ** 2, -2 * zeta[k] * wn[k]]]
        b[2 * k + 1, 0] = 1.0
        # (2 Re r s - 2 Re(r conj p)) / (s**2 + 2 zeta wn s + wn**2)
        if gains is None:
            c[0, 2 * k:2 * k + 2] = [-2 * (residues[k] * p[k].conj()).real,
                                     2 * residues[k].real]
        elif power == 0:
            c[0, 2 * k:2 * k + 2] = [gains[k], 0.0]
        elif power == 1:
            c[0, 2 * k:2 * k + 2] = [0.0, gains[k]]
        else:
            # s**2 / den = 1 - (2 zeta wn s + wn**2) / den
            c[0, 2 * k:2 * k + 2] = [-gains[k] * wn[k] ** 2,
                                     -gains[k] * 2 * zeta[k] * wn[k]]
            d = d + gains[k]
    return ct.ss(a, b, c, [[float(d)]], name="estimated modes")
