"""The equation-to-function table of docs/paper.rst names real functions."""

import pathlib
import re

import pytest

import control_shapers as cs
from control_shapers import paper

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "paper.rst"
ROLE = re.compile(r":(?:func|class|meth):`~?(control_shapers\.[\w.]+)`")


def _table():
    text = DOC.read_text()
    start = text.index(".. equation-table-start")
    end = text.index(".. equation-table-end")
    rows = re.split(r"^   \* - ", text[start:end], flags=re.M)[1:]
    table = []
    for row in rows[1:]:                       # rows[0] is the header
        cells = [c.strip() for c in re.split(r"^     - ", row, flags=re.M)]
        assert len(cells) == 3, f"a row needs 3 cells: {row!r}"
        table.append((cells[0], ROLE.findall(cells[2])))
    return table


def _resolve(target):
    parts = target.split(".")[1:]
    obj = paper if parts[0] == "paper" else cs
    for part in parts[1:] if parts[0] == "paper" else parts:
        obj = getattr(obj, part)
    return obj


def test_table_covers_the_paper():
    equations = [eq for eq, _ in _table()]
    assert len(equations) >= 15
    assert all(eq.startswith(("Eq", "Table")) for eq in equations)


@pytest.mark.parametrize("equation, targets", _table())
def test_named_functions_exist(equation, targets):
    assert targets, f"{equation}: no function named"
    for target in targets:
        obj = _resolve(target)
        assert callable(obj) and obj.__doc__, target
