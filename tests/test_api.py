"""The public API has one source of truth, and every public name is
documented (as python-control's docstrings_test.py checks).

* The package ``__all__`` is the union of the modules' ``__all__``.
* Each module's ``__all__`` is exactly the public functions and classes it
  defines (deprecated aliases aside).
* Every public function, class, method and property passes the numpydoc
  checks listed in ``CHECKS``.
"""

import importlib
import inspect
import pkgutil

import numpydoc.validate
import pytest

import control_shapers as cs

# Modules whose __all__ makes up the package namespace.  paper holds the
# paper's examples (``from control_shapers import paper``) and __main__ the
# CLI; private modules start with an underscore.
API_MODULES = ["config", "exceptions", "shaper", "families", "plant",
               "modal", "engine", "residual", "response", "minimax", "profile",
               "bangbang", "simulate", "plot", "analysis", "sweep", "deploy",
               "identify", "from_modes", "compare",
               "compare_plot", "tolerance"]
NOT_IN_PACKAGE = {"paper", "__main__"}

# Public names a module defines outside its __all__ on purpose.
DEPRECATED = {
    "plot": {"response_plot", "residual_plot"},
    "paper": {"worst_residual"},
}

# The numpydoc checks enforced:
#   GL08  the object has a docstring
#   PR01  every parameter is documented
#   PR02  no documented parameter that does not exist
#   PR07  every documented parameter has a description
#   RT01  a Returns section (functions and methods that return)
#   RT03  every return value has a description
CHECKS = {"GL08", "PR01", "PR02", "PR07", "RT01", "RT03"}

# Known failures, to be cleared: each with the reason.
XFAIL = {}
# Not checked: the constructor is python-control's.
SKIP = {
    "control_shapers.ShapedResponse":
        "constructed by python-control's TimeResponseData",
}


def _module(name):
    return importlib.import_module(f"control_shapers.{name}")


def test_every_module_is_accounted_for():
    found = {m.name for m in pkgutil.iter_modules(cs.__path__)
             if not m.name.startswith("_") or m.name == "__main__"}
    assert found == set(API_MODULES) | NOT_IN_PACKAGE


def test_package_all_is_the_union_of_module_alls():
    union = [name for mod in API_MODULES for name in _module(mod).__all__]
    assert len(union) == len(set(union)), "a name is in two modules"
    assert sorted(cs.__all__) == sorted(union)


@pytest.mark.parametrize("name", sorted(cs.__all__))
def test_every_public_name_is_importable(name):
    namespace = {}
    exec(f"from control_shapers import {name}", namespace)
    assert namespace[name] is getattr(cs, name)


@pytest.mark.parametrize("mod", API_MODULES + ["paper"])
def test_module_all_is_exactly_its_public_api(mod):
    module = _module(mod)
    defined = {name for name, obj in vars(module).items()
               if not name.startswith("_")
               and (inspect.isfunction(obj) or inspect.isclass(obj))
               and obj.__module__ == module.__name__}
    public = set(module.__all__)
    assert public <= set(vars(module)), "__all__ names a missing object"
    assert defined - public == DEPRECATED.get(mod, set())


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
    # The deprecated aliases are documented too (their "Deprecated" note).
    return names + ["control_shapers.response_plot",
                    "control_shapers.residual_plot",
                    "control_shapers.paper.worst_residual"]


@pytest.mark.parametrize("qualname", _documented())
def test_docstring(qualname):
    if qualname in SKIP:
        pytest.skip(SKIP[qualname])
    if qualname in XFAIL:
        pytest.xfail(XFAIL[qualname])
    result = numpydoc.validate.validate(qualname)
    errors = [f"{code}: {message}" for code, message in result["errors"]
              if code in CHECKS]
    assert not errors, "\n".join(errors)
