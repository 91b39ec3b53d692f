"""Keep autosummary's one-line summaries whole at the paper's abbreviations.

autosummary takes the first sentence of a docstring as the summary and
splits sentences at a period followed by a space, except after a few
abbreviations it knows (``e.g.``, ``i.e.``, ``et al.``, ``vs.``).  Our
summary lines cite the paper ("... (paper Eqs. 8-9)."), so the tables of
the API reference showed "... (paper Eqs." for 11 names.  This extension
adds the paper's abbreviations to that list, and checks every autosummary
table after the build resolved it: a summary that still ends with one of
them (a future Sphinx that ignores the list, a new abbreviation) is a
build warning, so ``sphinx -W`` fails instead of publishing it cut.
"""

from docutils import nodes
from sphinx.errors import ExtensionError
from sphinx.ext import autosummary
from sphinx.util import logging

logger = logging.getLogger(__name__)

ABBREVIATIONS = ("Eq.", "Eqs.", "Fig.", "Figs.", "Sec.", "Ref.", "Refs.")


def _check_tables(app, doctree, docname):
    for table in doctree.findall(autosummary.autosummary_table):
        for row in table.findall(nodes.row):
            entries = row.children
            if len(entries) < 2:
                continue
            summary = entries[-1].astext().strip()
            if summary.endswith(ABBREVIATIONS):
                logger.warning("autosummary cut the summary of %s at an "
                               "abbreviation: %r", entries[0].astext().strip(),
                               summary, location=row, type="cs_summaries")


def setup(app):
    """Extend autosummary's abbreviations and check its tables."""
    known = getattr(autosummary, "WELL_KNOWN_ABBREVIATIONS", None)
    if not isinstance(known, tuple):
        # Sphinx moved the list: fail loudly rather than cut summaries.
        raise ExtensionError("cs_summaries: sphinx.ext.autosummary has no "
                             "WELL_KNOWN_ABBREVIATIONS tuple any more")
    autosummary.WELL_KNOWN_ABBREVIATIONS = known + tuple(
        a for a in ABBREVIATIONS if a not in known)
    app.connect("doctree-resolved", _check_tables)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
