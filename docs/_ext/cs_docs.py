"""Sphinx helpers of the control_shapers docs: the paper's tables, computed
at build time.

Directives
----------
``.. paper-checks:: a`` (or ``b``)
    The table of printed against computed values of Example A (Eqs. 39-43)
    or B (Eqs. 50-53), from :func:`control_shapers.paper.example_a` /
    ``example_b``, with the verdicts and notes that ``python -m
    control_shapers`` prints.
``.. paper-notes:: a``
    The notes of those checks (the explanations of the differences, with
    their numbers) as a bullet list.
``.. classic-shapers::``
    The classic shapers of the spring-mass-dashpot: duration, 5 % band,
    impulses.
``.. table1::``
    Table 1 (closed form only: the simulation side takes minutes), with
    the machine and load of the build that measured it.
``.. example-figures:: script.py``
    Runs ``examples/script.py`` once per build (``--out`` a folder of the
    docs source, ``docs/_example_figures``, whose PNGs git ignores) and
    shows the figures its content lines name, ``name.png [alt text]:
    caption``; without ``[alt text]`` the alt text is the caption's first
    sentence.

The designs are computed once per build and shared with the plot
directive's code through :func:`example_a` and :func:`example_b`;
:func:`paper_figure` draws one of the paper's figures as ``python -m
control_shapers`` does, so that each gets a caption of its own.
"""

import functools
import importlib
import os
import pathlib
import platform
import re
import subprocess
import sys

import matplotlib.pyplot as plt
import numpy
import scipy
from docutils import nodes
from docutils.statemachine import StringList
from numpydoc.docscrape import ClassDoc
from sphinx.util.docutils import SphinxDirective

from control_shapers import families, paper
from control_shapers.__main__ import figures_a, figures_b


@functools.lru_cache(maxsize=None)
def example_a():
    """``paper.example_a()``, computed once per build."""
    return paper.example_a()


@functools.lru_cache(maxsize=None)
def example_b():
    """``paper.example_b()``, computed once per build."""
    return paper.example_b()


def paper_figure(number):
    """Draw Fig. `number` (3 to 8) of the paper with the code of ``python
    -m control_shapers``, leaving only that figure open for the plot
    directive."""
    draw, designs = ((figures_a, example_a) if number in (3, 4)
                     else (figures_b, example_b))
    made = draw(designs()[0])
    if not any(name.startswith(f"fig{number}_") for name, _ in made):
        raise ValueError(f"number must be a figure of the paper, 3 to 8; "
                         f"got {number!r}")
    for name, fig in made:
        if not name.startswith(f"fig{number}_"):
            plt.close(fig)


def _fmt(values):
    return ", ".join(f"{v:.4f}" if abs(v) >= 1e-3 or v == 0 else f"{v:.2e}"
                     for v in values)


def _verdict(check):
    if check.tolerance is None:
        return "reported"
    return (("ok" if check.ok else "**FAIL**")
            + f" (\\|diff\\| {check.deviation:.1e} <= {check.tolerance:.0e})")


def _escape(text):
    return text.replace("*", "\\*").replace("|", "\\|").replace("`", "\\`")


class _TableDirective(SphinxDirective):
    has_content = False

    def render(self, lines):
        container = nodes.container()
        self.state.nested_parse(StringList(lines, source="cs_docs"),
                                self.content_offset, container)
        return container.children

    @staticmethod
    def list_table(title, header, rows, widths):
        lines = [f".. list-table:: {title}", "   :header-rows: 1",
                 f"   :widths: {' '.join(str(w) for w in widths)}", ""]
        for row in [header] + rows:
            first = True
            for cell in row:
                lines.append(("   * - " if first else "     - ") + cell)
                first = False
        lines.append("")
        return lines


class PaperChecks(_TableDirective):
    required_arguments = 1

    def checks(self):
        which = self.arguments[0].lower()
        if which not in ("a", "b"):
            raise self.error("paper-checks takes 'a' or 'b'")
        return (example_a() if which == "a" else example_b())[1]

    def run(self):
        checks = self.checks()
        rows = [[_escape(c.label), _fmt(c.printed), _fmt(c.ours), _verdict(c)]
                for c in checks]
        return self.render(self.list_table(
            "", ["quantity", "printed", "ours", "check"], rows,
            [22, 30, 30, 18]))


class PaperNotes(PaperChecks):
    def run(self):
        lines = [f"* **{_escape(c.label)}**: {_escape(c.note)}."
                 for c in self.checks() if c.note]
        return self.render(lines + [""])


class ClassicShapers(_TableDirective):
    def run(self):
        wn, zeta, vtol = 1.0, 0.1, 0.05
        shapers = [families.ZV(wn, zeta), families.ZVD(wn, zeta),
                   families.ZVDD(wn, zeta), families.MZV(wn, zeta),
                   families.EI(wn, zeta, vtol=vtol),
                   families.TwoHumpEI(wn, zeta, vtol=vtol),
                   families.ThreeHumpEI(wn, zeta, vtol=vtol)]
        rows = []
        for s in shapers:
            lo, hi = s.insensitivity(wn, zeta, vtol=vtol)
            rows.append([s.name, f"{s.duration:.4f}", f"[{lo:.4f}, {hi:.4f}]",
                         f"{(hi - lo) / wn:.4f}",
                         " ".join(f"{a:.4f} @ {t:.4f}" for a, t in s)])
        return self.render(self.list_table(
            "", ["shaper", "duration [s]", "5 % band [rad/s]", "width / wn",
                 "amplitudes @ times [s]"], rows, [12, 12, 18, 10, 48]))


@functools.lru_cache(maxsize=None)
def table1():
    """``paper.table1`` (both sides, on the grid of ``python -m
    control_shapers``), measured once per build: every page shows the
    same measurement."""
    return paper.table1()


def machine():
    """The machine and load of this build, in words."""
    try:
        load = f"load average {os.getloadavg()[0]:.1f}"
    except OSError:                    # not on every platform
        load = "load unknown"
    cpu = platform.processor() or platform.machine()
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{cpu}, {os.cpu_count()} logical cores, {load}, Python "
            f"{platform.python_version()}, NumPy {numpy.__version__}, SciPy "
            f"{scipy.__version__}, "
            f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}")


class Table1(_TableDirective):
    def run(self):
        rows = table1()
        printed = paper.PRINTED["table1"]
        table = [[label, f"{printed[key][0]:.4f}",
                  f"{rows[key]['time']:.4f}", str(rows[key]["result"].nit)]
                 for key, label in (("closed_form", "proposed (closed form)"),
                                    ("simulation", "numerical integration"))]
        ratio = rows["simulation"]["time"] / rows["closed_form"]["time"]
        paper_ratio = printed["simulation"][0] / printed["closed_form"][0]
        return self.render(self.list_table(
            "", ["optimizer", "paper time [s]", "our time [s]", "iterations"],
            table, [30, 18, 30, 12]) + [
                f"Ratio {ratio:.0f} (paper: {paper_ratio:.0f}).  Measured "
                f"while building this page, on: {machine()}.", ""])


_EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
_FIGURES = pathlib.Path(__file__).resolve().parents[1] / "_example_figures"


@functools.lru_cache(maxsize=None)
def run_example(script):
    """Run ``examples/<script>`` once per build; its figures' folder."""
    out = _FIGURES / pathlib.Path(script).stem
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run(
        [sys.executable, str(_EXAMPLES / script), "--out", str(out)],
        env=env, capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"examples/{script} failed:\n{proc.stderr[-2000:]}")
    return out


def _figure_entries(content):
    """[(name.png, alt, caption)] of lines ``name.png [alt]: caption`` (a
    caption continues on the lines that follow; without ``[alt]`` the alt
    text is the caption's first sentence, without markup)."""
    entries = []
    for line in content:
        match = re.match(r"^\s*([\w.-]+\.png)\s*(?:\[([^\]]+)\])?:(.*)$",
                         line)
        if match:
            entries.append([match.group(1), (match.group(2) or "").strip(),
                            match.group(3).strip()])
        elif line.strip() and entries:
            entries[-1][2] += " " + line.strip()
    return [(name, alt or _first_sentence(caption), caption)
            for name, alt, caption in entries]


def _first_sentence(text):
    """The first sentence of `text` as plain words: an alt text."""
    def role(match):                    # :class:`~a.B` reads "B"
        target = match.group(2).strip()
        return target.rsplit(".", 1)[-1] if match.group(1) else target

    plain = re.sub(r":[\w:]+:`(~?)([^`<]*?)(?:\s*<[^>]*>)?`", role, text)
    plain = plain.replace("``", "").replace("*", "")
    # A sentence ends at . : or ; before an upper-case word, except after
    # an abbreviation ("Fig. 3", "e.g. 0.8 m", "Eq. (4)" go on).
    for end in re.finditer(r"[.:;](?=\s+[A-Z])", plain):
        word = re.search(r"(\S*)$", plain[:end.start()]).group(1).lstrip("([")
        if plain[end.start()] == "." and word.lower() in _ABBREVIATIONS:
            continue
        return plain[:end.start()].strip()
    return plain.strip().rstrip(".:;")


# Words whose full stop does not end a sentence (compared lower-case).
_ABBREVIATIONS = frozenset({"fig", "figs", "eq", "eqs", "e.g", "i.e", "cf",
                            "vs", "etc", "ref", "refs", "sec", "no", "approx",
                            "resp", "al"})


class ExampleFigures(_TableDirective):
    required_arguments = 1
    has_content = True

    def run(self):
        script = self.arguments[0]
        if not (_EXAMPLES / script).is_file():
            raise self.error(f"no script examples/{script}")
        try:
            out = run_example(script)
        except RuntimeError as exc:
            raise self.error(str(exc)) from None
        lines = []
        for name, alt, caption in _figure_entries(self.content):
            path = out / name
            if not path.is_file():
                raise self.error(f"examples/{script} wrote no {name.strip()}")
            # A path from the source root: "/_example_figures/...".
            rel = path.relative_to(_FIGURES.parent).as_posix()
            lines += [f".. figure:: /{rel}", "   :width: 100%",
                      f"   :alt: {alt}", "", f"   {caption}", ""]
        return self.render(lines)


def _klipper_table(app):
    """Write the smoothers guide's table of the Klipper-fork smoothers,
    computed by this build (about 5 s), never stored: it says what this
    build's smoother_design gives."""
    script = os.path.join(app.srcdir, "user_guide", "klipper_smoothers.py")
    namespace = {"__name__": "klipper_smoothers", "__file__": script}
    with open(script, encoding="utf-8") as f:
        exec(compile(f.read(), script, "exec"), namespace)  # noqa: S102
    namespace["TABLE"].write_text(
        namespace["table"](namespace["compare"]()), encoding="utf-8")


_FIELD_ALIAS = re.compile(r"Alias for field number \d+")


def _field_description(app, what, name, obj, options, lines):
    """A named tuple's field documented by its class's Parameters (or
    Attributes) entry, not by Python's "Alias for field number N"."""
    if not lines or not _FIELD_ALIAS.fullmatch(" ".join(lines).strip()):
        return
    module, _, rest = name.rpartition(".")
    owner, field = None, rest
    while module and owner is None:
        try:
            owner = importlib.import_module(module)
        except ImportError:
            module, _, head = module.rpartition(".")
            rest = f"{head}.{rest}"
    cls = owner
    for part in rest.split(".")[:-1]:
        cls = getattr(cls, part, None)
    if not isinstance(cls, type):
        return
    doc = ClassDoc(cls, config={"show_class_members": False})
    for section in ("Parameters", "Attributes"):
        for param in doc[section]:
            if field in (n.strip() for n in param.name.split(",")):
                lines[:] = list(param.desc)
                return


def setup(app):
    app.connect("builder-inited", _klipper_table)
    # Before numpydoc (priority 500) turns the docstring into rst.
    app.connect("autodoc-process-docstring", _field_description,
                priority=400)
    app.add_directive("example-figures", ExampleFigures)
    app.add_directive("paper-checks", PaperChecks)
    app.add_directive("paper-notes", PaperNotes)
    app.add_directive("classic-shapers", ClassicShapers)
    app.add_directive("table1", Table1)
    return {"parallel_read_safe": True, "parallel_write_safe": True,
            "version": "0.1"}
