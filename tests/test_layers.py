"""The package is layered: every import points to the same or a lower layer,
the modules import each other without a cycle, and the only imports inside
a function are the ``.plot()`` methods of result objects (as in
python-control's ``timeresp``)."""

import ast
import pathlib

import pytest

import control_shapers as cs

PACKAGE = pathlib.Path(cs.__file__).parent

# The layers, bottom to top: the one place where their order is written.
# A name is a subpackage or a top-level module of control_shapers.
LAYERS = [
    {"config", "exceptions", "_validate", "_threads", "_backend"},
    {"shapers"},
    {"plants"},
    {"families"},
    {"residual"},
    {"validation"},
    {"identify"},
    {"design"},
    {"plot"},
    {"deploy"},
    {"paper", "__main__", "__init__"},
]
RANK = {name: rank for rank, group in enumerate(LAYERS) for name in group}


def _module_name(path):
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def _is_package(path):
    return path.name == "__init__.py"


def _targets(path, node):
    """The package modules an ``import`` node names (dotted, relative to
    control_shapers)."""
    if isinstance(node, ast.Import):
        return [alias.name.removeprefix("control_shapers.")
                for alias in node.names
                if alias.name.startswith("control_shapers.")]
    if node.level == 0:
        if not (node.module or "").startswith("control_shapers"):
            return []
        base = node.module.removeprefix("control_shapers").lstrip(".")
    else:
        here = _module_name(path).split(".")
        if not _is_package(path) or here == ["__init__"]:
            here = here[:-1]
        here = here[:len(here) - (node.level - 1)]
        base = ".".join(here + ([node.module] if node.module else []))
    if node.module is None or base == "":
        return [f"{base}.{alias.name}".lstrip(".") for alias in node.names]
    return [base]


def _layer(module):
    return module.split(".")[0]


def _imports():
    """(module, target, inside-function name or None) for every import."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text())
        module = _module_name(path)
        functions = {}
        for func in ast.walk(tree):
            if isinstance(func, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(func):
                    functions.setdefault(id(node), func.name)
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _targets(path, node):
                    found.append((module, target, functions.get(id(node))))
    return found


IMPORTS = _imports()


def test_every_module_has_a_layer():
    modules = {_layer(_module_name(p)) for p in PACKAGE.rglob("*.py")}
    assert modules <= set(RANK), modules - set(RANK)


@pytest.mark.parametrize("module,target,function", IMPORTS)
def test_imports_point_down(module, target, function):
    if function is not None:
        # Only a result's .plot() imports, and only from the plot layer.
        assert function == "plot" and _layer(target) == "plot", (
            f"{module} imports {target} inside {function}()")
        return
    assert RANK[_layer(target)] <= RANK[_layer(module)], (
        f"{module} (layer {_layer(module)}) imports {target}")


def test_no_import_cycle():
    graph = {}
    modules = {_module_name(p) for p in PACKAGE.rglob("*.py")}
    for module, target, function in IMPORTS:
        if function is not None or target == module:
            continue
        # "from .x import name": the target is the module x, or a module
        # named by the import when it is one.
        while target and target not in modules:
            target = target.rpartition(".")[0]
        if target and target != module:
            # A package's __init__ imports its modules, not the reverse.
            graph.setdefault(module, set()).add(target)
    state = {}

    def visit(node, trail):
        state[node] = "open"
        for nxt in graph.get(node, ()):
            if state.get(nxt) == "open":
                pytest.fail("import cycle: " + " -> ".join(trail + [nxt]))
            if nxt not in state:
                visit(nxt, trail + [nxt])
        state[node] = "done"

    for start in sorted(graph):
        if start not in state:
            visit(start, [start])



def test_plots_use_only_public_names_of_the_layers_below():
    """A plot draws data objects: it imports no private computation."""
    for path in sorted((PACKAGE / "plot").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level > 1:
                private = [a.name for a in node.names
                           if a.name.startswith("_") and a.name != "_validate"]
                assert not private, f"{path.name} imports {private}"
