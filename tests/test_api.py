"""The public API has one source of truth, and every public name is
documented (as python-control's docstrings_test.py checks).

* The package ``__all__`` is the union of the subpackages' ``__all__``, and
  each subpackage's the union of its public modules'.
* Each module's ``__all__`` is exactly the public functions and classes it
  defines.
* Every public function, class, method and property passes the numpydoc
  checks listed in ``CHECKS``.
"""

import ast
import importlib
import inspect
import pathlib
import pkgutil

import numpydoc.validate
import pytest

import control_shapers as cs

# Modules outside the package namespace: paper holds the paper's examples
# (``from control_shapers import paper``) and __main__ the CLI.
NOT_IN_PACKAGE = {"paper", "__main__"}


def _walk():
    """Every public module and subpackage of control_shapers."""
    return sorted(
        info.name.removeprefix("control_shapers.")
        for info in pkgutil.walk_packages(cs.__path__, "control_shapers.")
        if not any(part.startswith("_")
                   for part in info.name.split(".")[1:]))


MODULES = [name for name in _walk() if name not in NOT_IN_PACKAGE]
PACKAGES = [name for name in MODULES
            if hasattr(_module := importlib.import_module(
                f"control_shapers.{name}"), "__path__")]


# The numpydoc checks enforced:
#   GL08  the object has a docstring
#   PR01  every parameter is documented
#   PR02  no documented parameter that does not exist
#   PR07  every documented parameter has a description
#   RT01  a Returns section (functions and methods that return)
#   RT03  every return value has a description
CHECKS = {"GL08", "PR01", "PR02", "PR07", "RT01", "RT03"}

# Not checked: the constructor is python-control's.
SKIP = {
    "control_shapers.ShapedResponse":
        "constructed by python-control's TimeResponseData",
}


def _module(name):
    return importlib.import_module(f"control_shapers.{name}")


def _children(package):
    return [name for name in MODULES
            if name.rpartition(".")[0] == package]


def test_package_all_is_the_union_of_the_subpackages_alls():
    top = [name for name in MODULES if "." not in name]
    union = [name for mod in top for name in _module(mod).__all__]
    assert len(union) == len(set(union)), "a name is in two modules"
    assert sorted(cs.__all__) == sorted(union)


@pytest.mark.parametrize("package", PACKAGES)
def test_subpackage_all_is_the_union_of_its_modules(package):
    children = _children(package)
    if not children:
        pytest.skip(f"{package} defines its API itself")
    union = [name for mod in children for name in _module(mod).__all__]
    assert len(union) == len(set(union)), "a name is in two modules"
    assert sorted(_module(package).__all__) == sorted(union)


@pytest.mark.parametrize("name", sorted(cs.__all__))
def test_every_public_name_is_importable(name):
    namespace = {}
    exec(f"from control_shapers import {name}", namespace)
    assert namespace[name] is getattr(cs, name)


@pytest.mark.parametrize(
    "mod", [m for m in MODULES if m not in PACKAGES or not _children(m)]
    + ["paper"])
def test_module_all_is_exactly_its_public_api(mod):
    module = _module(mod)
    defined = {name for name, obj in vars(module).items()
               if not name.startswith("_")
               and (inspect.isfunction(obj) or inspect.isclass(obj))
               and (obj.__module__ == module.__name__
                    or obj.__module__.startswith(module.__name__ + "._"))}
    public = set(module.__all__)
    assert public <= set(vars(module)), "__all__ names a missing object"
    assert defined == {name for name in public
                       if callable(getattr(module, name))}


def _documented():
    """Qualified names of every public function, class and class member."""
    names = []
    for name in cs.__all__:
        obj = getattr(cs, name)
        if not (inspect.isclass(obj) or inspect.isroutine(obj)):
            continue
        names.append(f"control_shapers.{name}")
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                if member.startswith("_"):
                    continue
                if inspect.isfunction(value) or isinstance(
                        value, (classmethod, staticmethod, property)):
                    names.append(f"control_shapers.{name}.{member}")
    return names


@pytest.mark.parametrize("qualname", _documented())
def test_docstring(qualname):
    if qualname in SKIP:
        pytest.skip(SKIP[qualname])
    result = numpydoc.validate.validate(qualname)
    errors = [f"{code}: {message}" for code, message in result["errors"]
              if code in CHECKS]
    assert not errors, "\n".join(errors)


def _docstrings(tree):
    """The docstring constants of a module's AST: module, classes and
    functions."""
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef,
                             ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(
                    first.value, ast.Constant) and isinstance(
                    first.value.value, str):
                yield first.value


def test_docstrings_have_no_control_characters():
    r"""A backslash in a docstring that is not a raw string becomes a
    control character (``\tfrac`` a tab, ``\approx`` a bell): every
    docstring of the package is free of them."""
    root = pathlib.Path(cs.__file__).parent
    bad = []
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in _docstrings(tree):
            found = set(node.value) & set("\t\a\b\f\v")
            if found:
                bad.append(f"{path.relative_to(root)}:{node.lineno}: "
                           f"{sorted(found)!r}")
    assert not bad, "\n".join(bad)
