"""Sphinx configuration of the control_shapers documentation.

Build (as CI does, warnings are errors)::

    python -m pip install ".[docs]"
    python -m sphinx -W --keep-going -b html docs docs/_build/html
    python -m sphinx -W --keep-going -b doctest docs docs/_build/doctest

Everything shown is computed at build time: the figures by the matplotlib
plot directive, the paper's tables by the ``paper-checks`` directive of
``docs/_ext/cs_docs.py``, the formulas as MathML by ``docs/_ext/cs_mathml.py``
(the pages load nothing from the network); no image is committed.
"""

import atexit
import os
import shutil
import sys
import tempfile
import zlib

import matplotlib

matplotlib.use("Agg")

sys.path.insert(0, os.path.abspath("_ext"))

import control_shapers  # noqa: E402

project = "control_shapers"
author = "control_shapers developers"
copyright = "control_shapers developers"
release = control_shapers.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.intersphinx",
    "numpydoc",
    "matplotlib.sphinxext.plot_directive",
    "cs_docs",
    "cs_mathml",
    "cs_summaries",
    "cs_checks",
]

# -- math ----------------------------------------------------------------------
# LaTeX is converted to MathML while the pages are written (docs/_ext/
# cs_mathml.py): the pages need no script and no network to show formulas
# (Sphinx's default, MathJax, loads from a CDN).
html_math_renderer = "mathml"

exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
templates_path = ["_templates"]
default_role = "obj"

# -- API reference -------------------------------------------------------------
# Stubs are generated into api/generated/ (gitignored) on every build.
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": False}
numpydoc_show_class_members = True


def _lists_inherited(cls):
    """Whether the summary of `cls` lists its inherited members: those of
    a class built only on the package's own classes (Shaper on its mixins
    _lti, _vibration, _export; a family on Shaper and _modal), not of one
    built on another library's (DesignResult on dict, the warnings)."""
    bases = cls.__mro__[1:-1]
    return bool(bases) and all(
        b.__module__.startswith("control_shapers") for b in bases)


# Every public method a class has appears in its summary and on its page
# (the class template reads cs_inherited; autosummary's own context
# already has an ``inherited_members``); numpydoc's default for a name
# missing from the dict is True.
_INHERITED = sorted(
    _name for _name in control_shapers.__all__
    if isinstance(getattr(control_shapers, _name), type)
    and _lists_inherited(getattr(control_shapers, _name)))
numpydoc_show_inherited_class_members = {
    f"control_shapers.{_name}": _name in _INHERITED
    for _name in control_shapers.__all__
    if isinstance(getattr(control_shapers, _name), type)}
autosummary_context = {"cs_inherited": _INHERITED}
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_attributes_as_param_list = True

# -- intersphinx ------------------------------------------------------------
# CI has no network except the package registries, so by default the build
# asks no remote server: every entry uses an empty inventory written here,
# and references to python-control, NumPy, SciPy and matplotlib stay
# unlinked.  CONTROL_SHAPERS_DOCS_ONLINE=1 fetches the real inventories
# (falling back to the empty one; Sphinx warns only when every location
# fails).
_INV_DIR = tempfile.mkdtemp(prefix="cs-docs-")
atexit.register(shutil.rmtree, _INV_DIR, ignore_errors=True)
_EMPTY_INV = os.path.join(_INV_DIR, "empty.inv")
with open(_EMPTY_INV, "wb") as _f:
    _f.write(b"# Sphinx inventory version 2\n# Project: none\n# Version: 0\n"
             b"# The remainder of this file is compressed using zlib.\n"
             + zlib.compress(b""))

_INVENTORIES = ((None, _EMPTY_INV)
                if os.environ.get("CONTROL_SHAPERS_DOCS_ONLINE") == "1"
                else (_EMPTY_INV,))
intersphinx_mapping = {
    "control": ("https://python-control.readthedocs.io/en/0.10.2/",
                _INVENTORIES),
    "python": ("https://docs.python.org/3/", _INVENTORIES),
    "numpy": ("https://numpy.org/doc/stable/", _INVENTORIES),
    "scipy": ("https://docs.scipy.org/doc/scipy/", _INVENTORIES),
    "matplotlib": ("https://matplotlib.org/stable/", _INVENTORIES),
}
intersphinx_timeout = 10
# Do not let an unknown target of another project resolve to a "std" label.
intersphinx_disabled_reftypes = ["std:doc", "std:label"]

# -- doctest -----------------------------------------------------------------
doctest_global_setup = """
import numpy as np
import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt
import control as ct
import control_shapers as cs
"""
doctest_global_cleanup = "plt.close('all')"

# -- figures -----------------------------------------------------------------
plot_include_source = True
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 100)]
plot_rcparams = {"figure.figsize": (7.0, 4.2)}
plot_pre_code = """
import numpy as np
import matplotlib.pyplot as plt
import control as ct
import control_shapers as cs
"""

# -- HTML --------------------------------------------------------------------
html_theme = "furo"
html_title = f"control_shapers {release}"
html_static_path = ["_static"]
html_css_files = ["cs_docs.css"]
