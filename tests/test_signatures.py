"""Every public callable's signature agrees with its docstring and with the
package's spellings (in the spirit of python-control's ``kwargs_test.py``).

Walks every public function, class constructor and public method
(inherited ones included, each function once) of ``cs.__all__`` and checks

* the numpydoc Parameters section lists exactly the signature's
  parameters, ``*args`` and ``**kwargs`` included;
* a callable with ``**kwargs`` is in ``KWARGS``: either an unknown keyword
  raises ``TypeError('unrecognized keyword(s): ...')`` (called here), or
  its ``**kwargs`` entry names where they are forwarded;
* no parameter uses a spelling of ``FORBIDDEN`` (``chunk_size``, ``n`` for
  a count, ``Hz`` outside the plots, ``sys`` for a package plant, ...);
* ``vtol`` is keyword-only and defaults to None (the ``shapers.vtol``
  default) wherever it is an option.
"""

import inspect

import control as ct
import numpy as np
import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc

import control_shapers as cs

# Constructors that are not ours to document.
SKIP = {"ShapedResponse": "constructed by python-control's TimeResponseData"}


def _public_callables():
    """``{qualname: callable}``: functions, constructors, public methods."""
    found, seen = {}, set()

    def add(qualname, function, key):
        if key not in seen:
            seen.add(key)
            found[qualname] = function

    for name in sorted(cs.__all__):
        obj = getattr(cs, name)
        if inspect.isclass(obj):
            if name not in SKIP:
                try:
                    inspect.signature(obj)
                except ValueError:  # builtin-derived (warnings, dicts)
                    pass
                else:
                    add(name, obj, obj)
            for member in sorted(dir(obj)):
                if member.startswith("_"):
                    continue
                raw = inspect.getattr_static(obj, member)
                function = getattr(raw, "__func__", raw)
                if not inspect.isfunction(function) or not (
                        function.__module__.startswith("control_shapers")):
                    continue
                add(f"{name}.{member}", getattr(obj, member), function)
        elif inspect.isfunction(obj):
            add(name, obj, obj)
    return found


CALLABLES = _public_callables()


def _parameters(qualname):
    """The signature's parameters (without self), by name."""
    params = inspect.signature(CALLABLES[qualname]).parameters
    return {name: p for name, p in params.items() if name != "self"}


def _documented(qualname):
    """``{name: description}`` of the numpydoc Parameters section, with
    ``*args``/``**kwargs`` entries under their bare names."""
    obj = CALLABLES[qualname]
    doc = ClassDoc(obj) if inspect.isclass(obj) else FunctionDoc(obj)
    entries = {}
    for param in doc["Parameters"]:
        for part in param.name.split(","):
            entries[part.strip().lstrip("*")] = " ".join(param.desc)
    return entries


# -- (a) the Parameters section is the signature ------------------------------

@pytest.mark.parametrize("qualname", sorted(CALLABLES))
def test_parameters_match_the_docstring(qualname):
    params = set(_parameters(qualname))
    documented = set(_documented(qualname))
    assert not params - documented, (
        f"{qualname}: undocumented parameter(s) {sorted(params - documented)}")
    assert not documented - params, (
        f"{qualname}: documented parameter(s) not in the signature "
        f"{sorted(documented - params)}")


# Every callable with **kwargs: ("strict", args, kwargs) is called with an
# unknown keyword and must raise "unrecognized keyword"; ("forwarded",
# target) must name the target in its **kwargs entry.
_TF = ct.tf([1.0], [1.0, 0.2, 1.0])
_MASS = ct.ss([[0, 1], [0, 0]], [[0], [1]], [[1, 0]], 0)
_MODES = [((1.8, 2.2), 0.02)]
KWARGS = {
    "EI.from_hz": ("strict", (1.0,), {}),
    "SI.from_hz": ("strict", ((0.9, 1.1),), {}),
    "EI.from_plant": ("strict", (_TF,), {}),
    "from_plant": ("strict", (_TF,), {}),
    "ModeEstimates": ("strict", ([],), {}),
    "shaped_response": ("strict", (_TF, cs.ZV(1.0, 0.1)), {}),
    "bangbang_response": ("strict", (_MASS, cs.BangBang([1.0], 2.0)), {}),
    "design_sweep": ("forwarded", "design"),
    "map_chunks": ("forwarded", "function"),
    "impulse_plot": ("forwarded", "matplotlib"),
    "monte_carlo_plot": ("forwarded", "matplotlib"),
    "profile_plot": ("forwarded", "Axes.plot"),
    "residual_response_plot": ("forwarded", "Axes.plot"),
    "residual_vibration_plot": ("forwarded", "matplotlib"),
    "shaped_response_plot": ("forwarded", "matplotlib"),
    "MonteCarloResult.plot": ("forwarded", "monte_carlo_plot"),
    "ResidualResponse.plot": ("forwarded", "residual_response_plot"),
    "ResidualVibrationResponse.plot": ("forwarded",
                                       "residual_vibration_plot"),
    "ProfileResponse.plot": ("forwarded", "profile_plot"),
    "ShaperComparison.plot": ("forwarded", "compare_shapers_plot"),
}
WITH_KWARGS = sorted(
    qualname for qualname in CALLABLES
    if any(p.kind is p.VAR_KEYWORD for p in _parameters(qualname).values()))


def test_every_kwargs_callable_is_classified():
    assert sorted(KWARGS) == WITH_KWARGS


@pytest.mark.parametrize("qualname", WITH_KWARGS)
def test_kwargs_are_refused_or_forwarded(qualname):
    kind, *spec = KWARGS[qualname]
    if kind == "forwarded":
        name = [p.name for p in _parameters(qualname).values()
                if p.kind is p.VAR_KEYWORD][0]
        description = _documented(qualname)[name]
        assert spec[0] in description, (
            f"{qualname}: the **{name} entry does not say they go to "
            f"{spec[0]}: {description!r}")
        return
    args, kwargs = spec
    with pytest.raises(TypeError, match="unrecognized keyword"):
        CALLABLES[qualname](*args, **kwargs, not_a_keyword=1)


# -- (b) one spelling per concept ---------------------------------------------

# Forbidden parameter name -> the package's spelling.
FORBIDDEN = {
    "chunk_size": "chunksize",
    "n": "num (a count)",
    "nsamples": "num",
    "n_samples": "num",
    "T": "timepts",
    "t": "timepts",
    "U": "inputs",
    "u_block": "inputs",
    "X0": "initial_state",
    "x0": "initial_state",
    "return_x": "return_states",
    "w": "omega",
    "freq": "omega",
    "Hz": "rad/s arguments (Hz= is a plot axis flag only)",
}
# The plots draw an axis in hertz with Hz=True, as ct.bode_plot does.
HZ_ALLOWED = {name for name in CALLABLES if name.endswith("_plot")}
PLANT_TYPES = ("MechanicalSystem", "UncertainPlant")


@pytest.mark.parametrize("qualname", sorted(CALLABLES))
def test_no_forbidden_spelling(qualname):
    params = set(_parameters(qualname))
    for name in params & set(FORBIDDEN):
        if name == "Hz" and qualname in HZ_ALLOWED:
            continue
        pytest.fail(f"{qualname}: parameter {name!r}; spell it "
                    f"{FORBIDDEN[name]}")


@pytest.mark.parametrize("qualname", sorted(CALLABLES))
def test_sys_is_a_python_control_system(qualname):
    if "sys" not in _parameters(qualname):
        return
    obj = CALLABLES[qualname]
    doc = ClassDoc(obj) if inspect.isclass(obj) else FunctionDoc(obj)
    kinds = [p.type for p in doc["Parameters"] if p.name == "sys"]
    assert kinds and not any(t in kinds[0] for t in PLANT_TYPES), (
        f"{qualname}: sys takes a package plant ({kinds}); call it plant")


# -- (c) one default per concept: vtol ----------------------------------------

# Results that record the tolerance they were designed for (a field of the
# record, not an option): required, no default.
VTOL_RECORDS = {"ShaperComparison"}


@pytest.mark.parametrize("qualname", sorted(
    name for name in CALLABLES if "vtol" in _parameters(name)))
def test_vtol_is_keyword_only_and_defaults_to_none(qualname):
    param = _parameters(qualname)["vtol"]
    if qualname in VTOL_RECORDS:
        assert param.default is param.empty
    else:
        assert param.kind is param.KEYWORD_ONLY, (
            f"{qualname}: vtol is positional")
        assert param.default is None, (
            f"{qualname}: vtol defaults to {param.default!r}, not None "
            "(the shapers.vtol default)")


def test_vtol_none_is_the_config_default():
    # None reads ct.config.defaults['shapers.vtol'] at call time.
    default = cs.ZV(1.0).insensitivity(1.0)
    assert default == cs.ZV(1.0).insensitivity(1.0, vtol=0.05)
    try:
        ct.set_defaults("shapers", vtol=0.1)
        wider = cs.ZV(1.0).insensitivity(1.0)
    finally:
        cs.reset_defaults()
    assert wider == cs.ZV(1.0).insensitivity(1.0, vtol=0.1)
    # ZV's band is |cos(pi w / 2)| <= vtol around w = 1 (undamped).
    np.testing.assert_allclose(
        wider, 1 + np.array([-2, 2]) * np.arcsin(0.1) / np.pi, rtol=1e-8)
