"""The docs' own Sphinx extensions: offline math and uncut API summaries.

These need the docs extra (``pip install ".[docs]"``); without it they are
skipped.  The docs build (``sphinx -W``, CI) exercises them on every page.
"""

import dataclasses
import functools
import html
import inspect
import pathlib
import re
import sys
from typing import NamedTuple

import pytest

pytest.importorskip("latex2mathml", reason="needs the docs extra")
pytest.importorskip("sphinx", reason="needs the docs extra")

from docutils.frontend import get_default_settings  # noqa: E402
from docutils.parsers.rst import Parser  # noqa: E402
from hypothesis import given  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from numpydoc.docscrape import ClassDoc  # noqa: E402
from sphinx.ext import autosummary  # noqa: E402
from sphinx.pycode import ModuleAnalyzer  # noqa: E402

import control_shapers as cs  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]
                       / "docs" / "_ext"))
import cs_checks  # noqa: E402
import cs_docs  # noqa: E402
import cs_mathml  # noqa: E402
import cs_summaries  # noqa: E402

MATHML = 'xmlns="http://www.w3.org/1998/Math/MathML"'


def test_mathml_of_a_formula():
    out = cs_mathml.latex_to_mathml(r"H(s) = \sum_i A_i e^{-s T_i}", "block")
    assert out.startswith("<math ") and MATHML in out
    assert 'display="block"' in out
    assert "<munder><mo>\u2211</mo><mi>i</mi></munder>" in out
    assert "<msub><mi>A</mi><mi>i</mi></msub>" in out


def test_limits_under_min_and_max():
    out = cs_mathml.latex_to_mathml(r"\min_{x} \max_{p} F", "block")
    assert out.count('<munder><mo movablelimits="true">') == 2
    assert "<msub>" not in out


def test_named_spaces_become_lengths():
    # MathML Core has no named spaces; \! must become a negative length.
    out = cs_mathml.latex_to_mathml(r"\exp\!\left(x\right)", "inline")
    assert "mathspace" not in out
    assert 'width="-0.1667em"' in out


@pytest.mark.parametrize("latex, match", [
    (r"\notacommand x", "does not support"),
    (r"\frac{1}{", "cannot parse"),
    (r"\left( x", "cannot parse"),
    (r"a &= b", "does not support"),
])
def test_unrenderable_math_is_an_error(latex, match):
    with pytest.raises(ValueError, match=match):
        cs_mathml.latex_to_mathml(latex, "inline")


class _App:
    def __init__(self):
        self.events = []

    def connect(self, event, handler):
        self.events.append(event)


def test_summaries_not_cut_at_the_papers_abbreviations(monkeypatch):
    settings = get_default_settings(Parser)
    doc = ["Residual energy after a step (Eqs. 15-16).  More text."]
    monkeypatch.setattr(autosummary, "WELL_KNOWN_ABBREVIATIONS",
                        ("et al.", "e.g.", "i.e."))
    assert autosummary.extract_summary(doc, settings).endswith("(Eqs.")
    app = _App()
    cs_summaries.setup(app)
    assert app.events == ["doctree-resolved"]
    assert (autosummary.extract_summary(doc, settings)
            == "Residual energy after a step (Eqs. 15-16).")
    # A real sentence end still ends the summary.
    doc = ["Model of Eq. 13. Second sentence."]
    assert autosummary.extract_summary(doc, settings) == "Model of Eq. 13."


def _site(tmp_path, pages):
    for name, text in pages.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


def test_internal_links_checked(tmp_path):
    root = _site(tmp_path, {
        "index.html": '<a href="api/a.html#x">ok</a> <a href="api/a.html#y">'
                      'bad anchor</a> <a href="b.html">no page</a> '
                      '<a href="https://example.org/z">remote</a> '
                      '<a href="#top">same page</a> <img src="img/p.png">',
        "api/a.html": '<h1 id="x">A</h1> <a href="../index.html#top">up</a>',
    })
    links, math = cs_checks.check_build(root)
    assert sorted((str(p), link, why) for p, link, why in links) == sorted([
        ("api/a.html", "../index.html#top", "no such anchor"),
        ("index.html", "#top", "no such anchor"),
        ("index.html", "api/a.html#y", "no such anchor"),
        ("index.html", "b.html", "no such file"),
        ("index.html", "img/p.png", "no such file"),
    ])
    assert math == []


@pytest.mark.parametrize("body, found", [
    ('<code class="docutils literal"><span class="pre">z^{-k_i}</span>'
     '</code>', True),
    ('<code class="docutils literal"><span class="pre">x**2 + a[i]</span>'
     '</code>', False),
    ('<span class="math">x^2</span>', True),
    ('<p>\\(a + b\\)</p>', True),
    ('<math xmlns="http://www.w3.org/1998/Math/MathML"><msup><mi>z</mi>'
     '<mi>k</mi></msup></math>', False),
    ('<pre>T_{i+1} in a code block</pre>', False),
])
def test_ascii_maths_found(tmp_path, body, found):
    root = _site(tmp_path, {"index.html": body})
    _, math = cs_checks.check_build(root)
    assert bool(math) is found, math


def test_example_figure_entries():
    content = ["a_b.png: The first", "   figure, on two lines.", "",
               "c.png: Second."]
    assert cs_docs._figure_entries(content) == [
        ("a_b.png", "The first figure, on two lines",
         "The first figure, on two lines."),
        ("c.png", "Second", "Second.")]


def test_example_figure_alt_text():
    """An explicit ``[alt]``, else the caption's first sentence without
    markup."""
    content = ["fit.png [Step test and its fit]: The noisy step (dots);",
               "   the fit.",
               "v.png: Residual vibration of :class:`~cs.ZVD` and ``SI``:",
               "   ZVD fails."]
    assert cs_docs._figure_entries(content) == [
        ("fit.png", "Step test and its fit",
         "The noisy step (dots); the fit."),
        ("v.png", "Residual vibration of ZVD and SI",
         "Residual vibration of :class:`~cs.ZVD` and ``SI``: ZVD fails.")]


def _plot_directives():
    """[(page, line number, {option: value})] of every ``.. plot::`` of
    the docs' rst sources (an option's value continues on the lines
    indented below it)."""
    found = []
    for page in sorted(DOCS.rglob("*.rst")):
        lines = page.read_text(encoding="utf-8").splitlines()
        for number, line in enumerate(lines, 1):
            match = re.match(r"^(\s*)\.\. plot::", line)
            if not match:
                continue
            indent, options, key = len(match.group(1)), {}, None
            for body in lines[number:]:
                option = re.match(r"^\s+:([\w-]+):(.*)$", body)
                if option and len(body) - len(body.lstrip()) > indent:
                    key = option.group(1)
                    options[key] = option.group(2).strip()
                elif key and body.strip() and len(body) - len(
                        body.lstrip()) > indent + 3:
                    options[key] += " " + body.strip()
                else:
                    break
            found.append((page.relative_to(DOCS).as_posix(), number,
                          options))
    return found


def test_every_plot_has_a_caption_and_alt_text():
    plots = _plot_directives()
    assert len(plots) >= 20
    missing = [f"{page}:{number} has no :{key}:"
               for page, number, options in plots
               for key in ("caption", "alt") if not options.get(key)]
    assert missing == []
    # Alt text is a short description; the caption says what to see.
    long_alt = [f"{page}:{number}" for page, number, options in plots
                if len(options["alt"]) > 150]
    assert long_alt == []


def test_plot_directives_parsed_with_continued_options():
    options = _plot_directives()
    assert all(isinstance(o, dict) for _, _, o in options)
    bangbang = [o for page, _, o in options if page ==
                "user_guide/bangbang.rst"]
    assert bangbang and bangbang[0]["caption"].endswith(".") and \
        "minimax" in bangbang[0]["caption"]


DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"


def _api_entries():
    """[(module, name, page)] of every autosummary entry of docs/api/."""
    entries = []
    for page in sorted((DOCS / "api").glob("*.rst")):
        module, in_table = None, False
        for line in page.read_text(encoding="utf-8").splitlines():
            if line.startswith(".. currentmodule::"):
                module = line.split("::", 1)[1].strip()
            if line.startswith(".. "):
                in_table = line.startswith(".. autosummary::")
            elif in_table and line.startswith("   ") and line.strip():
                if not line.strip().startswith(":"):
                    entries.append((module, line.strip(), page.name))
            elif line.strip():
                in_table = False
    return entries


def test_api_pages_list_every_public_name_once():
    names = [name for module, name, _ in _api_entries()
             if module == "control_shapers"]
    assert len(names) == len(set(names)), sorted(
        n for n in set(names) if names.count(n) > 1)
    assert sorted(names) == sorted(cs.__all__)
    # The index is a short list of topic pages; the names live on them.
    assert "index.rst" not in {page for _, _, page in _api_entries()}


def test_api_index_lists_every_topic_page():
    index = (DOCS / "api" / "index.rst").read_text(encoding="utf-8")
    toctree = index.split(".. toctree::", 1)[1].splitlines()
    listed = {line.strip() for line in toctree
              if line.startswith("   ") and not line.strip().startswith(":")}
    pages = {p.stem for p in (DOCS / "api").glob("*.rst")} - {"index"}
    assert listed == pages


def test_class_summaries_list_every_public_method():
    conf = {}
    exec(compile((DOCS / "conf.py").read_text(encoding="utf-8"),
                 str(DOCS / "conf.py"), "exec"), conf)
    inherited = conf["numpydoc_show_inherited_class_members"]
    shown = {key.split(".")[-1] for key, on in inherited.items() if on}
    assert shown == set(conf["autosummary_context"]["cs_inherited"])
    assert {"Shaper", "Smoother", "ZV", "EI", "SI"} <= shown
    assert not shown & {"DesignResult", "ShapedResponse", "RoundingWarning"}
    for name in cs.__all__:
        cls = getattr(cs, name)
        if not isinstance(cls, type):
            continue
        for member, _ in inspect.getmembers(cls):
            if member.startswith("_") or member in cls.__dict__:
                continue
            owner = next(b for b in cls.__mro__ if member in b.__dict__)
            # A member of another library's base (DesignResult's dict) is
            # documented there; every member of the package is listed.
            if owner.__module__.startswith("control_shapers"):
                assert name in shown, (name, member)


def _literal(text):
    return ('<code class="docutils literal"><span class="pre">'
            + html.escape(text) + '</span></code>')


@pytest.mark.parametrize("text, formula", [
    ("sum_i A_i exp(-s T_i)", True),
    ("wd = wn sqrt(1 - zeta**2)", True),
    ("|u| <= u_max", True),
    ("min z subject to F(p_k)**2 <= z", True),
    ("V <= 5 %", True),
    ("H(z) = sum_j c_j z^(-d_j)", True),
    # Juxtaposed products in an equation, primes, plus-minus.
    ("x' = A x + B u", True),
    ("m y'' + c y' + k y = k r", True),
    ("zeta = (w2 - w1) / (2 wp)", True),
    ("MDL = n/2 log(RSS/n) + k/2 log(n)", True),
    ("wn +- z std", True),
    ("[t_k, t_k+1)", True),
    # Python that only a formula would write: bare functions of
    # mathematics, ^ for a power, a subscripted name applied with a space.
    ("log(z)/dt", True),
    ("sqrt(g / L)", True),
    ("L^T e", True),
    ("sum_k (r_k/(s-p_k) + conj) + D", True),
    ("pi / dt", True),
    ("cls(2 pi fn, ...)", True),
    # An equation that is no Python assignment.
    ("dV/dw = 0", True),
    ("w(0) = w(T) = 0", True),
    # Python stays code, and so does a condition quoted from its left.
    ("x**2 + a[i]", False),
    ("V <= vtol", False),
    ("np.sqrt(1 - zeta**2)", False),
    ("<= ct.config.defaults['shapers.ring_zeta']", False),
    ("cs.ZV(wn, zeta) ** 2", False),
    ("build(**params) -> plant", False),     # listed code
    ("**", False),
    ("python -m pip install .", False),      # no sign of a formula
    ("cs.ZV(wn)", False),
    ("t_final=None", False),
    ("wn=2.0, zeta=0.1", False),             # an argument list
    ("np.log(z) / dt", False),
    ("'ZVD^n'", False),                      # a string, a label
    ("kind='psd'", False),
    ("python -m control_shapers --out DIR", False),
    ("'cross-spectrum + NLS'", False),
    ("x[k] = A x[k-1]", True),
    ("np.pi / dt", False),
    ("cls(2 * np.pi * fn, ...)", False),
    ("pi_hat = 3", False),
    ("pi=3, x=1", False),                    # a keyword named pi
])
def test_ascii_formulas_in_inline_code(tmp_path, text, formula):
    assert cs_checks.ascii_formula(text) is formula
    root = _site(tmp_path, {"index.html": _literal(text)})
    _, math = cs_checks.check_build(root)
    assert bool(math) is formula, math


_NAME = st.from_regex(r"[a-z][a-z0-9]{0,6}(_[a-z0-9]{2,5})?", fullmatch=True)


@given(st.text(max_size=80))
def test_ascii_formula_any_text(text):
    # Hostile text (quotes, unbalanced brackets, control characters) is
    # an answer, never an error.
    assert cs_checks.ascii_formula(text) in (True, False)


@given(_NAME, st.lists(st.tuples(_NAME, st.integers(-99, 99)), max_size=3))
def test_ascii_formula_keeps_calls_as_code(name, kwargs):
    # A call of the package with keyword arguments is code, and so is the
    # bare argument list.
    args = ", ".join(f"{k}={v}" for k, v in kwargs)
    assert not cs_checks.ascii_formula(f"cs.{name}({args})")
    if args:
        assert not cs_checks.ascii_formula(args)


@given(st.sampled_from(["x", "A_i", "wn", "(y - 1)"]),
       st.sampled_from(["exp", "sqrt", "log", "cos"]))
def test_ascii_formula_finds_bare_functions(arg, fn):
    # A bare function of mathematics is a formula, its NumPy call code.
    assert cs_checks.ascii_formula(f"{fn}({arg})")
    assert not cs_checks.ascii_formula(f"np.{fn}({arg})")


def test_every_ascii_formula_fails(tmp_path):
    # Nothing is let through: each page with a formula in inline code is a
    # problem, once per formula, and LaTeX in a literal is one too.
    root = _site(tmp_path, {
        "a.html": _literal("sum_i A_i exp(-s T_i)") + _literal("|u| <= u_max"),
        "b.html": _literal("z^{-k_i}"),
        "c.html": _literal("cs.ZV(wn)"),
    })
    _, math = cs_checks.check_build(root)
    assert sorted((str(page), problem.split(":")[0]) for page, problem
                  in math) == [("a.html", "an ASCII formula in inline code"),
                               ("a.html", "an ASCII formula in inline code"),
                               ("b.html", "LaTeX in inline code")]


def _documented_in_sections(cls, sections=("Attributes", "Parameters")):
    """{name: description} of the entries of `cls`'s docstring sections
    (``a, b : float`` documents both)."""
    doc = ClassDoc(cls, config={"show_class_members": False})
    found = {}
    for section in sections:
        for param in doc[section]:
            for name in param.name.split(","):
                found.setdefault(name.strip(), " ".join(param.desc).strip())
    return found


def _attribute_comments(cls):
    """{name: text} of the ``#:`` doc comments of `cls`'s class body, as
    autodoc reads them."""
    docs = ModuleAnalyzer.for_module(cls.__module__).find_attr_docs()
    return {attr: " ".join(lines).strip()
            for (owner, attr), lines in docs.items()
            if owner == cls.__qualname__}


def _public_members(cls):
    """{name: (defining package class, raw member)}: the public members
    of `cls` declared by the package (its own and its package bases')."""
    members = {}
    for base in reversed(cls.__mro__):
        if base.__module__.startswith("control_shapers"):
            members.update({name: (base, raw)
                            for name, raw in vars(base).items()
                            if not name.startswith("_")})
    return members


def _undocumented(cls):
    """The public members of `cls` a reader finds no description of."""
    fields = set(getattr(cls, "_fields", ())) if issubclass(cls, tuple) \
        else set()
    if dataclasses.is_dataclass(cls):
        fields |= {f.name for f in dataclasses.fields(cls)}
    missing = []
    for name, (owner, raw) in sorted(_public_members(cls).items()):
        if name in fields:
            # A field's own docstring is "Alias for field number 0": it
            # is documented in the class's Attributes (or Parameters).
            described = _documented_in_sections(cls).get(name)
        elif isinstance(raw, (classmethod, staticmethod)):
            described = raw.__func__.__doc__
        elif callable(raw) or inspect.isdatadescriptor(raw) \
                or isinstance(raw, functools.cached_property):
            described = raw.__doc__
        else:                       # a value: a #: comment, or Attributes
            described = _attribute_comments(owner).get(name) or \
                _documented_in_sections(owner, ("Attributes",)).get(name)
        if not (described and described.strip()):
            missing.append(f"{cls.__name__}.{name} (from {owner.__name__})")
    return missing


def test_every_public_member_is_described():
    """numpydoc's class summaries and autodoc's member entries skip a
    member without a docstring: every public method, property and class
    attribute of every class of cs.__all__ (those of its package bases
    included) has one, and every field of a named tuple or dataclass is
    described in the class's docstring."""
    missing = []
    for name in cs.__all__:
        cls = getattr(cs, name)
        if isinstance(cls, type):
            missing += _undocumented(cls)
    assert missing == []


def test_member_check_sees_the_faults():
    """The check is not vacuous: an undocumented method, property, value
    and field are reported; documented ones are not."""
    class Value(cs.Shaper):
        """A shaper with members.

        Attributes
        ----------
        scale : float
            Described here.
        """

        scale = 1.0
        offset = 0.0

        def bare(self):
            return 1

        @property
        def size(self):
            return 0

        def said(self):
            """Documented."""

    class Pair(NamedTuple):
        """Two numbers.

        Attributes
        ----------
        low : float
            The smaller.
        """

        low: float
        high: float

    Value.__module__ = Pair.__module__ = "control_shapers.shapers.shaper"
    missing = _undocumented(Value)
    assert {m.split(" ")[0] for m in missing} == {
        "Value.bare", "Value.size", "Value.offset"}
    assert [m.split(" ")[0] for m in _undocumented(Pair)] == ["Pair.high"]


def _explicit_attributes_gaps(cls, shown):
    """Public attributes (properties, values) of `cls` and of its private
    package bases (mixins, up to its first public base) left out of
    numpydoc's summary: by an explicit Attributes section of its
    docstring (numpydoc lists the section as written, instead of the
    class's properties), or, without one, values that are not None."""
    explicit = bool(
        ClassDoc(cls, config={"show_class_members": False})["Attributes"])
    listed = set(_documented_in_sections(cls, ("Attributes",)))
    fields = set(getattr(cls, "_fields", ())) if issubclass(cls, tuple) \
        else set()
    if dataclasses.is_dataclass(cls):       # in Parameters (tested above)
        fields |= {f.name for f in dataclasses.fields(cls)}
    own = [cls]
    for base in cls.__mro__[1:] if shown else ():
        if not base.__name__.startswith("_"):
            break                   # a public base: on its own page
        if base.__module__.startswith("control_shapers"):
            own.append(base)
    gaps = []
    for base in own:
        for name, raw in vars(base).items():
            method = isinstance(raw, (classmethod, staticmethod)) or (
                callable(raw) and not inspect.isdatadescriptor(raw))
            if name.startswith("_") or method or name in fields:
                continue
            # Without a section numpydoc lists the properties and the
            # attributes that are None, not other values.
            auto = raw is None or inspect.isdatadescriptor(raw) or isinstance(
                raw, functools.cached_property)
            if name not in listed and (explicit or not auto):
                gaps.append(f"{cls.__name__}.{name}")
    return sorted(set(gaps))


def test_explicit_attribute_sections_list_every_attribute():
    """A class docstring with an Attributes section lists every public
    property and attribute of the class and of its private mixins (those
    of a public base are on the base's page)."""
    conf = {}
    exec(compile((DOCS / "conf.py").read_text(encoding="utf-8"),
                 str(DOCS / "conf.py"), "exec"), conf)
    inherited = conf["numpydoc_show_inherited_class_members"]
    gaps = []
    for name in cs.__all__:
        cls = getattr(cs, name)
        if isinstance(cls, type):
            gaps += _explicit_attributes_gaps(
                cls, inherited.get(f"control_shapers.{name}", True))
    assert gaps == []


def test_attribute_section_check_sees_the_gaps():
    class _Mixin:
        @property
        def mixed(self):
            """From a private mixin."""

    class Listed(_Mixin, cs.Shaper):
        """A shaper.

        Attributes
        ----------
        listed : float
            Listed.
        """

        listed = 1.0
        unlisted = 2.0

        @property
        def hidden(self):
            """Not in the section."""

        def method(self):
            """Methods are summarised by numpydoc itself."""

    _Mixin.__module__ = Listed.__module__ = "control_shapers.shapers.shaper"
    assert _explicit_attributes_gaps(Listed, True) == [
        "Listed.hidden", "Listed.mixed", "Listed.unlisted"]
    assert _explicit_attributes_gaps(Listed, False) == [
        "Listed.hidden", "Listed.unlisted"]


def test_attribute_check_without_a_section():
    """Without an Attributes section numpydoc lists properties and None
    attributes itself, not other values: those are reported."""
    class Bare(cs.Shaper):
        """A shaper with no Attributes section."""

        count = 3
        nothing = None

        @property
        def shown(self):
            """Listed by numpydoc."""

    Bare.__module__ = "control_shapers.shapers.shaper"
    assert _explicit_attributes_gaps(Bare, True) == ["Bare.count"]


def test_named_tuple_fields_read_their_class_description():
    """autodoc shows a named tuple field with its class's Parameters
    entry, never Python's "Alias for field number N"."""
    tuples = [getattr(cs, n) for n in cs.__all__
              if isinstance(getattr(cs, n), type)
              and issubclass(getattr(cs, n), tuple)
              and hasattr(getattr(cs, n), "_fields")]
    assert {"ModeBand", "ComparisonRow"} <= {t.__name__ for t in tuples}
    for cls in tuples:
        for number, field in enumerate(cls._fields):
            lines = [f"Alias for field number {number}"]
            cs_docs._field_description(None, "attribute",
                                       f"control_shapers.{cls.__name__}."
                                       f"{field}", None, None, lines)
            assert lines and "Alias for field" not in " ".join(lines), (
                cls.__name__, field)
    # Any other docstring is left as it is.
    lines = ["Frequency of the mode."]
    cs_docs._field_description(None, "attribute", "control_shapers.ModeBand"
                               ".wn", None, None, lines)
    assert lines == ["Frequency of the mode."]


@pytest.mark.parametrize("caption, alt", [
    ("Fig. 3: residual energy", "Fig. 3: residual energy"),
    ("A shift (e.g. 0.8 m) of the load. Then more.",
     "A shift (e.g. 0.8 m) of the load"),
    ("Eq. 4 and i.e. Fig. 2 agree. Second.", "Eq. 4 and i.e. Fig. 2 agree"),
    ("Residual energy: The curves", "Residual energy"),
    ("Residual energy: per mode", "Residual energy: per mode"),
    ("One; Two", "One"),
    ("A :class:`~control_shapers.Shaper` at 0.5 s. Next", "A Shaper at 0.5 s"),
    ("Ends here.", "Ends here"),
    ("Fig. The end. Next", "Fig. The end"),
])
def test_first_sentence_ends_at_a_sentence_end_only(caption, alt):
    assert cs_docs._first_sentence(caption) == alt


@given(st.text(alphabet="ab Fig.e:;0A", max_size=30))
def test_first_sentence_is_a_prefix_of_the_plain_text(text):
    alt = cs_docs._first_sentence(text)
    assert text.strip().startswith(alt)
