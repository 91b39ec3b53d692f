"""``python -m control_shapers``: reproduce the paper on its two examples.

Designs every filter and profile of T. Singh, "Minimax Design of Robust
Controllers for Flexible Systems" (Eqs. 39-43 and 50-53), prints the
printed value next to ours and the worst-case residual energy of each,
reproduces Table 1 (closed form against simulation with the same
optimizer) and writes Figs. 3-8 as PNG files.  Each file is written
under a temporary name in ``--out`` and renamed when complete, so a file
at its final name is never truncated.  Exits with status 1 if a value it
claims to reproduce deviates beyond the printed tolerance, and with
status 2 (a one-line error, no traceback) if the figures cannot be
written to ``--out`` (a folder that cannot be made or written, a full
disk), if matplotlib cannot load the backend named by ``MPLBACKEND``, or
if the run is interrupted (Ctrl-C).
"""

import argparse
import contextlib
import os
import sys
import tempfile
import time

import matplotlib
import matplotlib.pyplot as plt
import numpy as np

from . import families, paper
from .paper import PARAM_LABELS, Check
from .plot._axes import _legend
from .plot.responses import residual_response_plot
from .plot.shapers import profile_plot, residual_vibration_plot
from .residual.response import residual_response
from .residual.vibration import residual_vibration_response
from .validation.profile import profile_response

# Units of the plotted quantities of the paper's examples: F is the square
# root of an energy (Eqs. 38 and 16, lengths in m, forces in N).
_F_LABEL = r"Residual energy F [$\sqrt{\mathrm{J}}$]"
_FIGSIZE = (7, 4.5)


def _prog():
    # Installed, the console script runs as "control-shapers"; under
    # "python -m" sys.argv[0] is the path of this file.
    name = os.path.splitext(os.path.basename(sys.argv[0]))[0]
    return name if name == "control-shapers" else "python -m control_shapers"


def _parser():
    parser = argparse.ArgumentParser(
        prog=_prog(),
        description="Reproduce the paper's examples (Eqs. 39-43, 50-53, "
                    "Table 1, Figs. 3-8) and the classic shapers of its "
                    "spring-mass-dashpot, printing tables and writing "
                    "figures.")
    parser.add_argument(
        "--out", default="control_shapers_output", metavar="DIR",
        help="folder for the PNG figures (created if needed; default "
             "./control_shapers_output)")
    parser.add_argument(
        "--quick", action="store_true",
        help="skip the simulation side of Table 1 (the slow part)")
    parser.add_argument(
        "--no-figures", action="store_true",
        help="print the tables only, write no figures")
    parser.add_argument(
        "--grid", type=int, default=41, metavar="N",
        help="points of the k grid of the minimax designs (default 41)")
    parser.add_argument(
        "--table1-grid", type=int, default=3, metavar="N",
        help="points of the k grid of the Table 1 comparison (default 3: "
             "k = 0.7, 1, 1.3, where the Eq. 41 design's worst residuals "
             "are; the simulation side takes about 2 s of CPU)")
    return parser


def _progress(message):
    print(f"... {message}", file=sys.stderr, flush=True)


def _fmt(values):
    values = np.atleast_1d(values)
    return ", ".join(f"{v:.4f}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"
                     for v in values)


def _print_checks(title, checks):
    print(f"\n{title}")
    width = max(len(_fmt(v)) for c in checks for v in (c.printed, c.ours)) + 2
    print(f"{'':2}{'quantity':<22}{'printed':<{width}}{'ours':<{width}}"
          "check")
    for c in checks:
        if c.lower:
            verdict = ("ok" if c.ok else "FAIL") + " (ours lower)"
        elif c.tolerance is None:
            verdict = "reported"
        else:
            verdict = (("ok" if c.ok else "FAIL")
                       + f" (|diff| {c.deviation:.1e} <= {c.tolerance:.0e})")
        print(f"{'':2}{c.label:<22}{_fmt(c.printed):<{width}}"
              f"{_fmt(c.ours):<{width}}{verdict}")
        if c.note:
            print(f"{'':4}note: {c.note}")


def classic_section(out, figures):
    """The classic shapers of the nominal spring-mass-dashpot."""
    wn, zeta, vtol = 1.0, 0.1, 0.05
    shapers = [families.ZV(wn, zeta), families.ZVD(wn, zeta),
               families.ZVDD(wn, zeta), families.MZV(wn, zeta),
               families.EI(wn, zeta, vtol=vtol),
               families.TwoHumpEI(wn, zeta, vtol=vtol),
               families.ThreeHumpEI(wn, zeta, vtol=vtol)]
    print(f"\nClassic shapers of the spring-mass-dashpot (m = 1, c = 0.2, "
          f"k = 1: undamped natural frequency wn = {wn} rad/s, zeta = "
          f"{zeta})")
    print(f"{'':2}{'shaper':<14}{'duration [s]':>13}  {'5 % band [rad/s]':<20}"
          f"{'width/wn':>9}  amplitudes @ times [s]")
    for s in shapers:
        lo, hi = s.insensitivity(wn, zeta, vtol=vtol)
        pairs = " ".join(f"{a:.4f}@{t:.4f}" for a, t in s)
        print(f"{'':2}{s.name:<14}{s.duration:>13.4f}  "
              f"[{lo:.4f}, {hi:.4f}]{'':2}{(hi - lo) / wn:>9.4f}  {pairs}")
    if figures:
        fig = _figure(figsize=(8, 5))
        data = residual_vibration_response(shapers, wn, zeta,
                                           omega_limits=(0.3, 1.8))
        residual_vibration_plot(data, vtol=vtol, ax=fig.add_subplot(),
                                title="Classic shapers of the spring-mass-"
                                      r"dashpot ($\zeta$ = 0.1)")
        _save(fig, out, "classic_residual_vibration.png")
    return []


def _figure(figsize=_FIGSIZE):
    """A figure whose layout keeps the suptitle close and the legends in."""
    return plt.figure(figsize=figsize, layout="constrained")


class _WriteError(Exception):
    """A figure could not be written (an OSError while saving)."""


def _save(fig, out, name):
    """Write `fig` to ``out/name`` through a temporary file in `out`,
    renamed when complete: interrupted or failed, it leaves no file."""
    path = os.path.join(out, name)
    fd, partial = tempfile.mkstemp(prefix=f".{name}.", suffix=".partial",
                                   dir=out)
    try:
        with os.fdopen(fd, "wb") as stream:
            fig.savefig(stream, format="png", dpi=110)
        # mkstemp makes the file private: give it the usual permissions.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(partial, 0o666 & ~umask)
        os.replace(partial, path)
    except BaseException as error:
        with contextlib.suppress(OSError):
            os.unlink(partial)
        if isinstance(error, OSError):
            raise _WriteError(f"cannot write {path}: "
                              f"{error.strerror or error}") from error
        raise
    finally:
        plt.close(fig)
    print(f"{'':2}wrote {path}")


def _energy_figure(number, shapers, plant, styles):
    """The paper's figure `number`: the residual energy of `shapers` on
    `plant` against the stiffness, in the paper's line `styles`."""
    fig = _figure()
    residual_response_plot(
        residual_response(shapers, plant), ax=fig.add_subplot(),
        param_labels=PARAM_LABELS,
        title=f"Fig. {number}: residual energy against stiffness k")
    fig.axes[0].set_ylabel(_F_LABEL)
    _style(fig, styles)
    return fig


def figures_a(designs):
    """Figs. 3 and 4 of the designs of ``paper.example_a()``, as a list of
    (file name, figure)."""
    plant = paper.spring_mass_dashpot()
    made = []
    for keys, styles, number, name in (
            (("eq40", "eq41", "printed41"), ["--", ":", "-."], 3,
             "fig3_residual_energy_eq40_eq41.png"),
            (("cascade3", "eq43", "printed43"), ["-", "--", "-."], 4,
             "fig4_residual_energy_eq43.png")):
        made.append((name, _energy_figure(
            number, [designs[k] for k in keys], plant, styles)))
    return made


def figures_b(designs):
    """Figs. 5-8 of the designs of ``paper.example_b()``, as a list of
    (file name, figure), made in the paper's order."""
    plant = paper.floating_oscillator()
    made = []
    for number, keys, name in (
            (5, ("eq50", "eq51"), "fig5_profiles_three_switch.png"),
            (6, ("eq50", "eq51"), "fig6_residual_energy_three_switch.png"),
            (7, ("eq52", "eq53"), "fig7_residual_energy_five_switch.png"),
            (8, ("eq52", "eq53"), "fig8_profiles_five_switch.png")):
        shown = [designs[k] for k in keys]
        if number in (5, 8):
            fig = _figure()
            profile_plot(profile_response(shown), ax=fig.add_subplot(),
                         title=f"Fig. {number}: control profiles")
            fig.axes[0].set_ylabel("Force u on mass 1 [N]")
            _style(fig, ["-", "--"])
        else:
            fig = _energy_figure(number, shown, plant, ["-", "--"])
        made.append((name, fig))
    return made


def _example_section(out, figures, grid, progress, example, title, draw):
    """One example of the paper (`progress` said first): its designs and
    checks (printed under `title`), and with `figures` its figures drawn
    by `draw`."""
    _progress(progress)
    designs, checks = example(grid=grid)
    _print_checks(title, checks)
    if figures:
        for name, fig in draw(designs):
            _save(fig, out, name)
    return checks


def example_a_section(out, figures, grid):
    return _example_section(
        out, figures, grid, "Example A: minimax designs of Eqs. 41 and 43",
        paper.example_a, "Example A: spring-mass-dashpot, k in [0.7, 1.3] "
        "(worst F = worst residual energy over the box)", figures_a)


def _style(fig, styles):
    """The paper's line styles (solid, dashed, dotted) on the curves and
    on their legend entries.  The legend keeps the place the plot gave it
    (restyling moves no data), so it is not placed again: placing draws
    the figure once per corner tried."""
    ax = fig.axes[0]
    for line, style in zip(ax.get_lines(), styles):
        line.set_linestyle(style)
        line.set_linewidth(1.6)
    legend = ax.get_legend()
    if legend is None:
        _legend(ax, None)
        return
    drawn = {line.get_label(): line for line in ax.get_lines()}
    for handle, text in zip(legend.legend_handles, legend.get_texts()):
        line = drawn.get(text.get_text())
        if line is not None and hasattr(handle, "set_linestyle"):
            handle.set_linestyle(line.get_linestyle())
            handle.set_linewidth(line.get_linewidth())


def example_b_section(out, figures, grid):
    return _example_section(
        out, figures, grid, "Example B: bang-bang designs of Eqs. 50-53",
        paper.example_b, "Example B: floating oscillator, k in [0.7, 1.3], "
        "|u| <= 1 (switch times and final time in s)", figures_b)


def table1_section(quick, grid):
    _progress("Table 1: the Eq. 41 design with the closed form"
              + ("" if quick else " and with simulation (slow)"))
    rows = paper.table1(grid=grid, simulation=not quick)
    printed = paper.PRINTED["table1"]
    print(f"\nTable 1: performance of the optimizer (Eq. 41 design, SLSQP, "
          f"{grid}-point k grid, no refinement)")
    print(f"{'':2}{'optimizer':<24}{'paper time [s]':>15}{'our time [s]':>14}"
          f"{'iterations':>12}")
    for key, label in (("closed_form", "proposed (closed form)"),
                       ("simulation", "numerical integration")):
        ours = rows.get(key)
        text = f"{ours['time']:>14.4f}{ours['result'].nit:>12d}" if ours \
            else f"{'skipped':>14}{'':>12}"
        print(f"{'':2}{label:<24}{printed[key][0]:>15.4f}{text}")
    checks = []
    if "simulation" in rows:
        ratio = rows["simulation"]["time"] / rows["closed_form"]["time"]
        print(f"{'':2}ratio: {ratio:.0f} (paper: "
              f"{printed['simulation'][0] / printed['closed_form'][0]:.0f})")
        sim = rows["simulation"]["result"].shaper
        closed = rows["closed_form"]["result"].shaper
        checks.append(Check(
            "Table 1 filters", np.r_[sim.amplitudes, sim.times],
            np.r_[closed.amplitudes, closed.times], 1e-4,
            "simulation engine (printed column) against the closed form"))
        _print_checks("Both engines design the same filter:", checks)
    return checks


def _unwritable(out):
    """Why the folder `out` cannot take the figures ('' if it can): made
    if needed, then probed with a temporary file (permissions, read-only
    file systems, a file in the way)."""
    try:
        os.makedirs(out, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as error:
        return error.strerror or str(error)
    return ""


def _backend_problem():
    """Why matplotlib cannot draw with the backend of ``MPLBACKEND`` ('' if
    it can)."""
    try:
        plt.close(plt.figure())
    except Exception as error:   # ImportError, ValueError, ... of a backend
        return (f"matplotlib cannot use MPLBACKEND="
                f"{os.environ.get('MPLBACKEND')!r}: {type(error).__name__}: "
                f"{error}")
    return ""


def _error(message):
    print(f"python -m control_shapers: error: {message}", file=sys.stderr)
    return 2


def main(argv=None):
    """Entry point of ``python -m control_shapers``."""
    args = _parser().parse_args(argv)
    if args.grid < 3 or args.table1_grid < 2:
        _parser().error("--grid must be >= 3 and --table1-grid >= 2")
    figures = not args.no_figures
    if figures:
        if "MPLBACKEND" not in os.environ:
            matplotlib.use("Agg")
        problem = _unwritable(args.out)
        if problem:
            return _error(f"cannot write the figures to --out {args.out!r}: "
                          f"{problem} (pass a writable folder, or "
                          "--no-figures)")
        problem = _backend_problem()
        if problem:
            return _error(f"{problem} (unset it, set it to Agg, or pass "
                          "--no-figures)")
    try:
        return _run(args, figures)
    except KeyboardInterrupt:
        return _error("interrupted; the figures written so far are complete "
                      "(none is left half-written)")
    except _WriteError as error:
        return _error(f"{error} (free some space or pass another --out, or "
                      "--no-figures)")


def _run(args, figures):
    start = time.perf_counter()
    checks = []
    checks += classic_section(args.out, figures)
    checks += example_a_section(args.out, figures, args.grid)
    checks += example_b_section(args.out, figures, args.grid)
    checks += table1_section(args.quick, args.table1_grid)
    failed = [c for c in checks if not c.ok]
    print(f"\n{len(checks) - len(failed)} of {len(checks)} checks passed in "
          f"{time.perf_counter() - start:.1f} s"
          + (f"; FAILED: {', '.join(c.label for c in failed)}" if failed
             else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
