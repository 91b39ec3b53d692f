"""Render the docs' LaTeX as MathML at build time (no JavaScript, no network).

Sphinx's default HTML math renderer loads MathJax from a CDN, so a reader
offline (and CI, which has no network) sees raw LaTeX.  This extension
registers an HTML math renderer ``mathml`` (select it with
``html_math_renderer = "mathml"``) that converts every ``:math:`` role and
``.. math::`` block with the pure-Python ``latex2mathml`` package while the
pages are written.  Browsers render MathML Core natively.

A formula that ``latex2mathml`` cannot parse, or that uses a command it does
not know (it would pass ``\\foo`` through as text), is a build warning, so
``sphinx -W`` fails instead of publishing a wrong formula.
"""

import os
import re
import xml.etree.ElementTree as ET

import sphinx
from docutils import nodes
from latex2mathml.converter import convert
from sphinx.locale import _
from sphinx.util import logging
from sphinx.util.math import get_node_equation_number

logger = logging.getLogger(__name__)

# MathML Core (what browsers implement) has no named spaces; latex2mathml
# writes them for \! and friends.  Widths in em from the MathML 3 spec.
_NAMED_SPACES = {
    f"{sign}{name}mathspace": f"{'-' if sign else ''}{n / 18:.4f}em"
    for sign in ("", "negative")
    for n, name in enumerate(("veryverythin", "verythin", "thin", "medium",
                              "thick", "verythick", "veryverythick"), start=1)
}
_NAMED_RE = re.compile(r'"((?:negative)?(?:very)*(?:thin|medium|thick)mathspace)"')
# What latex2mathml emits for input it did not understand: an unknown
# command kept as a token (<mi>\foo</mi>), an alignment "&" outside a
# supported environment.
_UNKNOWN_RE = re.compile(r"<m[ion]>(\\[A-Za-z]+|&)</m[ion]>")
_NS = "http://www.w3.org/1998/Math/MathML"
ET.register_namespace("", _NS)
# Operators whose limits TeX sets under them in display style; latex2mathml
# writes them as subscripts.  <munder> with movablelimits does what TeX
# does: under in display style, beside in text style.
_LIMIT_OPERATORS = {"min", "max", "lim", "sup", "inf", "argmin", "argmax"}


def _limits_under(mathml):
    root = ET.fromstring(mathml)
    for node in root.iter():
        if node.tag in (f"{{{_NS}}}msub", f"{{{_NS}}}msubsup"):
            base = node[0]
            if base.tag == f"{{{_NS}}}mo" and base.text in _LIMIT_OPERATORS:
                node.tag = node.tag.replace("msubsup", "munderover").replace(
                    "msub", "munder")
                base.set("movablelimits", "true")
    return ET.tostring(root, encoding="unicode")


def latex_to_mathml(latex, display):
    """MathML of ``latex`` (``display`` "inline" or "block").

    Raises ``ValueError`` naming the offending part when the formula does not
    convert faithfully.
    """
    try:
        mathml = convert(latex, display=display)
    except Exception as exc:  # latex2mathml has no common base class
        raise ValueError(f"latex2mathml cannot parse {latex!r}: "
                         f"{type(exc).__name__} {exc}") from exc
    unknown = _UNKNOWN_RE.search(mathml)
    if unknown:
        raise ValueError(f"latex2mathml does not support {unknown.group(1)!r} "
                         f"in {latex!r}")
    mathml = _NAMED_RE.sub(lambda m: f'"{_NAMED_SPACES[m.group(1)]}"', mathml)
    return _limits_under(mathml)


def _render(self, node, latex, display):
    try:
        return latex_to_mathml(latex, display)
    except ValueError as exc:
        logger.warning("math not rendered: %s", exc, location=node,
                       type="cs_mathml")
        return self.encode(latex)


def html_visit_math(self, node):
    """Inline math: a ``<span class="math">`` holding the MathML."""
    self.body.append(self.starttag(node, "span", "",
                                   CLASS="math notranslate nohighlight"))
    self.body.append(_render(self, node, node.astext(), "inline") + "</span>")
    raise nodes.SkipNode


def html_visit_displaymath(self, node):
    """Display math: one MathML block per equation, number and permalink."""
    self.body.append(self.starttag(node, "div",
                                   CLASS="math notranslate nohighlight"))
    if node["number"]:
        number = get_node_equation_number(self, node)
        self.body.append(f'<span class="eqno">({number})')
        self.add_permalink_ref(node, _("Link to this equation"))
        self.body.append("</span>")
    latex = node.astext()
    # As Sphinx's MathJax renderer: blank lines separate equations, a "\\"
    # inside one is a line break of an aligned (split) equation.
    if node.get("no-wrap", node.get("nowrap", False)):
        parts = [latex]
    else:
        parts = [part.strip() for part in latex.split("\n\n") if part.strip()]
        parts = [rf"\begin{{split}}{part}\end{{split}}" if r"\\" in part
                 else part for part in parts]
    for part in parts:
        self.body.append(_render(self, node, part, "block"))
    self.body.append("</div>\n")
    raise nodes.SkipNode


def _add_static(app, config):
    config.html_static_path.append(
        os.path.join(os.path.dirname(__file__), "cs_mathml_static"))


def setup(app):
    """Register the ``mathml`` HTML math renderer and its style sheet."""
    app.connect("config-inited", _add_static)
    app.add_css_file("cs_mathml.css")
    app.add_html_math_renderer(
        "mathml",
        inline_renderers=(html_visit_math, None),
        block_renderers=(html_visit_displaymath, None),
    )
    return {"version": sphinx.__display_version__, "parallel_read_safe": True,
            "parallel_write_safe": True}
