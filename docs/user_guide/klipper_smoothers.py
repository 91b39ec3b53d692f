"""The published Klipper-fork smoothers against :func:`smoother_design`.

For each smoother of the Klipper forks' ``klippy/extras/shaper_defs.py``
(polynomial kernels on ``[-T/2, T/2]``, ``T = t_sm / f``, designed for the
damping ratio 0.1), the band of undamped natural frequencies around ``f``
where its residual vibration stays at or below 5 % at damping 0.1 is
computed with the package's exact ``V``; the package then designs the
shortest positive smoother (zero at both ends) at that specification.

Every docs build (``docs/_ext/cs_docs.py``) writes the table
``klipper_smoothers.inc`` that the smoothers guide includes, as does
``python docs/user_guide/klipper_smoothers.py``;
``tests/design/test_smoother_klipper.py`` checks that every ratio is at
most 1.
"""

import pathlib

import numpy as np

import control_shapers as cs

# (t_sm * f, polynomial coefficients from the highest power down, in the
# normalised time x = t / T on [-1/2, 1/2]; w(t) = p(x) / T), as published.
KLIPPER = {
    "smooth_zv": (0.8025, [
        -118.4265334338076, 5.861885495127615, 29.52796003014231,
        -1.465471373781904, 0.01966833207740377]),
    "smooth_mzv": (0.95625, [
        -1906.717580206364, 125.8892756660212, 698.0200035767849,
        -37.75923018121473, -62.18762409216703, 1.57172781617736,
        1.713117990217123]),
    "smooth_ei": (1.06625, [
        -1797.048868963208, 120.5310596109878, 669.6653197989012,
        -35.71975707450795, -62.49388325512682, 1.396748042940248,
        1.848276903900512]),
    "smooth_2hump_ei": (1.14875, [
        -22525.88434486782, 2524.826047114184, 10554.22832043971,
        -1051.778387878068, -1475.914693073253, 121.2177946817349,
        57.95603221424528, -4.018706414213658, 0.8375784787864095]),
    "smooth_zvd_ei": (1.475, [
        -18835.07746719777, 1914.349309746547, 8786.608981369287,
        -807.3061869131075, -1209.429748155012, 96.48879052981883,
        43.1595785340444, -3.577268915175282, 1.083220648523371]),
    "smooth_si": (1.245, [
        -6186.76006449789, 1206.747198930197, 2579.985143622855,
        -476.8554763069169, -295.546608490564, 52.69679971161049,
        4.234582468800491, -2.226157642004671, 1.267781046297883]),
}
ZETA = 0.1
VTOL = 0.05
# The upper band edge is capped here (multiples of f): a smoother's V
# keeps falling at high frequency.
CAP = 10.0
# The package's basis for the comparison.
DEGREE, PIECES = 4, 12
TABLE = pathlib.Path(__file__).with_name("klipper_smoothers.inc")


def klipper_smoother(name, f=1.0):
    """The published smoother `name` at frequency `f` (Hz), on [0, T]."""
    t_sm, coefficients = KLIPPER[name]
    T = t_sm / f
    P = np.polynomial.Polynomial
    # From x = t / T - 1/2 to u = t / T.
    local = P(coefficients[::-1])(P([-0.5, 1.0]))
    return cs.Smoother.from_polynomial(local.coef / T, T, name=name)


def specification(smoother, f=1.0):
    """Band (rad/s) around 2 pi f where V <= 5 % at damping 0.1."""
    w = 2 * np.pi * f * np.geomspace(0.3, CAP, 60001)
    ok = smoother.residual_vibration(w, ZETA) <= VTOL
    k = int(np.argmin(np.abs(w - 2 * np.pi * f)))
    if not ok[k]:
        raise ValueError(f"{smoother.name}: V > 5 % at its own frequency")
    lo = k - np.argmin(ok[k::-1]) + 1 if not ok[:k + 1].all() else 0
    hi = k + np.argmin(ok[k:]) - 1 if not ok[k:].all() else w.size - 1
    return float(w[lo]), float(w[hi])


def compare():
    """Rows (name, band in units of f, published T f, designed T f,
    ratio, certified V)."""
    rows = []
    for name in KLIPPER:
        published = klipper_smoother(name)
        band = specification(published)
        result = cs.smoother_design(band, zeta=ZETA, vtol=VTOL,
                                    degree=DEGREE, pieces=PIECES)
        if not result.success:
            raise RuntimeError(f"{name}: {result.message}")
        designed = result.smoother.duration
        rows.append((name, band[0] / (2 * np.pi), band[1] / (2 * np.pi),
                     published.duration, designed,
                     designed / published.duration, result.max_cost))
    return rows


def table(rows):
    """The rows as an RST table (every design certified: V <= 5 %)."""
    head = ("smoother", "band [f]", "published T f", "designed T f",
            "ratio")
    body = [(name, f"{lo:.3f} - {hi:.3f}", f"{tp:.4f}", f"{td:.4f}",
             f"{td / tp:.3f}")
            for name, lo, hi, tp, td, _, _ in rows]
    widths = [max(len(r[i]) for r in [head, *body]) for i in range(5)]
    rule = " ".join("=" * n for n in widths)
    lines = [rule, " ".join(h.ljust(n) for h, n in zip(head, widths)), rule]
    lines += [" ".join(c.ljust(n) for c, n in zip(r, widths)) for r in body]
    lines.append(rule)
    return "\n".join(line.rstrip() for line in lines) + "\n"


def read_table(text):
    """``{name: (band low, band high, published, designed, ratio)}`` of a
    table written by :func:`table`."""
    out = {}
    for line in text.splitlines()[3:-1]:
        name, lo, _, hi, published, designed, ratio = line.split()
        out[name] = tuple(float(x) for x in (lo, hi, published, designed,
                                             ratio))
    return out


if __name__ == "__main__":
    TABLE.write_text(table(compare()))
    print(TABLE.read_text())
