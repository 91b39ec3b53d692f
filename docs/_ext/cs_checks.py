"""Checks of the built HTML pages, run when the build finishes: every
problem is a build warning, so ``sphinx -W`` fails.

* **Internal links.**  Every ``href`` and ``src`` without a scheme points
  to a file of the build, and a ``#fragment`` to an ``id`` of that page
  (the 13,000 links of the API pages included; nothing is fetched).
* **One way to write maths.**  No formula is left as text: no math node
  that the MathML writer did not convert (``<span class="math">``,
  ``\\(...\\)``), and no LaTeX markup (``^{``, ``_{``, ``\\frac``, ...) in
  inline code, where it shows as raw source (write ``:math:`...``` in a
  docstring or page instead); and no ASCII formula in inline code: a
  literal with a sign of a formula (``exp(``, ``sum_``, ``sqrt(``,
  ``**``, ``<=``, ``^``, ``|x|``, an index such as ``A_i``, a prime
  ``x'``, ``+-``, an equation ``dV/dw = 0``, a product written as
  juxtaposition in an equation: ``2 wp``, ``A x + B u``) that is not
  Python either (``sum_i A_i exp(-s T_i)`` is not; ``x**2 <= tol`` and
  ``wn=2.0, zeta=0.1`` are, and stay code), or a sign that only a
  formula has even where Python parses it: a bare ``exp(``, ``log(``,
  ``sqrt(``, ``pi``, ... (code writes ``np.exp(``), a power written
  ``x^2`` outside a string, a subscripted name applied with a space
  (``sum_k (...)``).  ``CODE_LITERALS`` lists the code that is neither.
  Every page is checked; nothing is let through.
"""

import ast
import html
import pathlib
import re
from html.parser import HTMLParser
from urllib.parse import unquote, urlsplit

from sphinx.util import logging

logger = logging.getLogger(__name__)

# LaTeX markup that only a formula has (not Python: ``x**2``, ``a[i]``).
LATEX = re.compile(r"\^\{|_\{|\\(?:frac|sum|int|sqrt|omega|zeta|left|right|"
                   r"mathrm|cdot|le|ge|infty|partial)\b")


# Signs of an ASCII formula in inline code.
ASCII_MATH = re.compile(r"exp\(|sum_|sqrt\(|\*\*|<=|>=|\^|\||"
                        r"\b[A-Za-z]_(?:[a-z]|\d)\b|"
                        # a prime (x', y'^2), a plus-minus sign
                        r"[A-Za-z)]'+(?=[\s=^)(/*+-]|$)|\+-|"
                        # an equation (dV/dw = 0)
                        r"\s=\s")
# A product written as juxtaposition (2 wp, A x, n/2 log(n)), a sign in
# a text with an equation or an operator between spaces (RELATION).
JUXTAPOSED = re.compile(r"(?:\b\d+(?:\.\d+)?|\b[A-Za-z]\w*|\))\s+[A-Za-z(]")
RELATION = re.compile(r"[=<>]|\s[-+*/]\s")

# Signs of a formula even in text that Python parses: a bare function of
# mathematics or pi (code writes np.exp(...), np.pi), a power written with ^, a name
# with a subscript applied with a space (sum_k (...)).
MATH_ONLY = re.compile(r"(?<![\w.])(?:exp|log|ln|sqrt|sin|cos|tan|conj|"
                       r"hypot|Re|Im)\(|(?<![\w.])pi\b(?!\s*=[^=])|\w\s*\^\s*[\w({-]|"
                       r"\b[A-Za-z]\w*_[A-Za-z0-9]\w*\s\(")

# Inline code with those signs that is code, not a formula, though not
# Python: signatures, shell lines, C.
CODE_LITERALS = frozenset({"build(**params) -> plant", "**"})


def _python(text):
    """Whether `text` is Python: a statement or expression, an argument
    list (``wn=2.0, zeta=0.1``), or a condition quoted from its left side
    (``<= zeta_max``)."""
    text = re.sub(r"^(?:<=|>=|==|<|>)\s*", "", text)
    for source in (text, f"f({text})"):
        try:
            ast.parse(source)
        except SyntaxError:
            continue
        return True
    return False


def ascii_formula(text):
    """Whether the inline-code `text` reads as an ASCII formula: it has a
    sign of one (:data:`ASCII_MATH`) and is not Python source, or it has
    a sign that only a formula has (:data:`MATH_ONLY`)."""
    text = " ".join(text.split())
    if text in CODE_LITERALS:
        return False
    # A string literal ('ZVD^n', a label) is code whatever it holds.
    if MATH_ONLY.search(re.sub(r"'[^']*'|\"[^\"]*\"", "''", text)):
        return True
    signs = ASCII_MATH.search(text) or (
        JUXTAPOSED.search(text) and RELATION.search(text))
    return bool(signs) and not _python(text)


class _Page(HTMLParser):
    """The ids, links and math problems of one HTML page."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.ids, self.links, self.math = set(), [], []
        self.formulas = []      # the ASCII formulas of inline code
        self._code = 0          # depth inside inline <code class="literal">
        self._text = []
        # Open math containers: [tag, depth of that tag, holds <math>].
        self._math = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "a" and "name" in attrs:
            self.ids.add(attrs["name"])
        for key in ("href", "src"):
            if attrs.get(key) and tag in ("a", "img", "link", "script"):
                self.links.append(attrs[key])
        classes = (attrs.get("class") or "").split()
        for open_ in self._math:
            if open_[0] == tag:
                open_[1] += 1
        if tag in ("span", "div") and "math" in classes:
            self._math.append([tag, 1, False])
        if tag == "math" and self._math:
            self._math[-1][2] = True
        if tag == "code" and "literal" in classes:
            self._code += 1
            self._text = []
        elif self._code and tag == "code":
            self._code += 1

    def handle_endtag(self, tag):
        for open_ in list(self._math):
            if open_[0] == tag:
                open_[1] -= 1
                if open_[1] == 0:
                    self._math.remove(open_)
                    if not open_[2]:
                        self.math.append("a math node left as text")
        if tag == "code" and self._code:
            self._code -= 1
            if not self._code:
                text = "".join(self._text)
                if LATEX.search(text):
                    self.math.append(f"LaTeX in inline code: {text!r}")
                elif ascii_formula(text):
                    self.formulas.append(" ".join(text.split()))

    def handle_data(self, data):
        if self._code:
            self._text.append(data)
        elif "\\(" in data and "\\)" in data:
            self.math.append(f"an unrendered formula: {data.strip()[:60]!r}")


def parse(text):
    """The :class:`_Page` of an HTML string."""
    page = _Page()
    page.feed(text)
    page.close()
    return page


def broken_links(pages, root):
    """[(page, link, why)] for the internal links of `pages` ({path: _Page},
    paths relative to `root`) that point nowhere."""
    broken = []
    for path, page in pages.items():
        for link in page.links:
            parts = urlsplit(html.unescape(link))
            if parts.scheme or parts.netloc or link.startswith("//"):
                continue
            target = path if not parts.path else (
                (root / path).parent / unquote(parts.path)).resolve()
            if parts.path:
                try:
                    target = target.relative_to(root.resolve())
                except ValueError:
                    broken.append((path, link, "outside the build"))
                    continue
            if not (root / target).exists():
                broken.append((path, link, "no such file"))
                continue
            if parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else set()
                if unquote(parts.fragment) not in ids:
                    broken.append((path, link, "no such anchor"))
    return broken


def check_build(root):
    """(broken links, math problems) of the HTML files under `root`."""
    root = pathlib.Path(root)
    pages = {p.relative_to(root): parse(p.read_text(encoding="utf-8"))
             for p in sorted(root.rglob("*.html"))
             if "_static" not in p.relative_to(root).parts}
    math = [(path, problem) for path, page in pages.items()
            for problem in page.math]
    math.extend((path, f"an ASCII formula in inline code: {text!r} "
                       f"(write :math:`...`)")
                for path, page in pages.items() for text in page.formulas)
    return broken_links(pages, root), math


def _finished(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    links, math = check_build(app.outdir)
    for page, link, why in links:
        logger.warning("broken internal link %s in %s (%s)", link, page, why,
                       type="cs_checks")
    for page, problem in math:
        logger.warning("%s: %s", page, problem, type="cs_checks")


def setup(app):
    app.connect("build-finished", _finished)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
