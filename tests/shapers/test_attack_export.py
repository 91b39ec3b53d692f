"""Attacks on what leaves or enters the package as text: the C header of
``Shaper.to_c`` (bit-identical to StreamingShaper under the compilers and
flags firmware uses) and ``Shaper.from_json`` (a parser of untrusted
documents)."""

import json
import re
import shutil

import numpy as np
import pytest
from clib import build_and_run
from fuzzlib import fuzz_settings
from hypothesis import given
from hypothesis import strategies as st

import control_shapers as cs
from control_shapers.deploy import StreamingShaper

# -- C export ------------------------------------------------------------------
CC = shutil.which("gcc") or shutil.which("cc")
CLANG = shutil.which("clang")
# The dialects users build with: strict C99, gcc's GNU modes with native
# FMA, and contraction forced on (which fuses across statements).
FLAGS = {
    "c99": ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2"],
    "gnu11-native": ["-std=gnu11", "-O3", "-march=native"],
    "contract-fast": ["-std=gnu99", "-O3", "-march=native",
                      "-ffp-contract=fast"],
}
DT = 5e-4


def _shapers():
    rng = np.random.default_rng(21)
    # Random amplitudes on random grid points: every product is inexact.
    steps = np.unique(rng.integers(0, 60, size=17))
    amplitudes = rng.normal(size=steps.size)
    amplitudes[0] += 1.0 - amplitudes.sum()
    return {
        "ei_cascade": (cs.EI.from_hz(30.0) * cs.ZV.from_hz(70.0)).digitize(DT),
        "random": cs.Shaper(amplitudes, steps * DT),
    }


def _inputs():
    rng = np.random.default_rng(5)
    tiny = np.finfo(float).tiny
    extreme = np.array([0.0, -0.0, 1e308, -1e308, 1.7e308, 5e-324, -5e-324,
                        tiny, 1e-310, 1.0, -1.0, 1e300, 1e-300, 3.0, 1e16,
                        1.0 + 2 ** -52, np.pi, -np.e])
    return np.concatenate([rng.normal(size=400), 1e3 * rng.normal(size=100),
                           rng.choice(extreme, size=200), extreme])


def _build_and_run(compiler, flags, header, name, u, tmp_path):
    return build_and_run(compiler, flags, header, name, [u], tmp_path,
                         skip_unknown_native=True)


def _streamed(shaper, u):
    # Extreme inputs overflow to inf (and inf - inf to NaN) in both.
    with np.errstate(over="ignore", invalid="ignore"):
        return StreamingShaper(shaper, DT).process(u)


def _assert_bits(out, expected):
    assert out.shape == expected.shape
    # Bit for bit, signed zeros included (NaN from inf - inf equals NaN).
    same = (out.view(np.int64) == expected.view(np.int64)) | (
        np.isnan(out) & np.isnan(expected))
    assert np.all(same), (np.flatnonzero(~same)[:5], out[~same][:5],
                          expected[~same][:5])


@pytest.mark.skipif(CC is None, reason="no C compiler (gcc or cc) on PATH")
@pytest.mark.parametrize("flags", sorted(FLAGS))
@pytest.mark.parametrize("which", ["ei_cascade", "random"])
def test_c_is_bit_identical_under_every_dialect(which, flags, tmp_path):
    shaper = _shapers()[which]
    u = _inputs()
    name = f"cs_{which}"
    out = _build_and_run(CC, FLAGS[flags], shaper.to_c(DT, name=name), name,
                         u, tmp_path)
    _assert_bits(out, _streamed(shaper, u))


@pytest.mark.skipif(CLANG is None, reason="no clang on PATH")
@pytest.mark.parametrize("flags", ["c99", "contract-fast"])
def test_c_is_bit_identical_under_clang(flags, tmp_path):
    shaper = _shapers()["random"]
    u = _inputs()
    out = _build_and_run(CLANG, FLAGS[flags], shaper.to_c(DT, name="cs_r"),
                         "cs_r", u, tmp_path)
    _assert_bits(out, _streamed(shaper, u))


def test_c_products_cannot_be_fused():
    # Every product goes through a volatile before it is added: no
    # "y += c * x" (or "y = y + c * x") that a compiler may contract.
    header = _shapers()["random"].to_c(DT)
    assert "volatile double product;" in header
    assert "product = coefficients[j] * state->buffer[index];" in header
    assert not re.search(r"^\s*y\s*(\+=|=\s*y\s*\+)[^;]*\*", header,
                         flags=re.MULTILINE)


_C_KEYWORDS = {"auto", "break", "case", "char", "const", "continue",
               "default", "do", "double", "else", "enum", "extern", "float",
               "for", "goto", "if", "inline", "int", "long", "register",
               "restrict", "return", "short", "signed", "sizeof", "static",
               "struct", "switch", "typedef", "union", "unsigned", "void",
               "volatile", "while", "_Bool", "_Complex", "_Imaginary"}


@fuzz_settings(max_examples=150)
@given(name=st.one_of(
    st.text(max_size=12),
    st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,8}", fullmatch=True),
    st.sampled_from(sorted(_C_KEYWORDS) + [
        "x;system(\"rm\")", "a\x00b", "__FILE__", "_Reserved", "x*/", "é",
        "x\n#define y", "a/*", "a??/", "int main", "x" * 300])))
def test_c_name_is_an_identifier_or_refused(name):
    shaper = cs.Shaper([0.5, 0.5], [0.0, DT])
    try:
        header = shaper.to_c(DT, name=name)
    except ValueError as err:
        assert "name must be" in str(err)
        return
    assert re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name)
    assert name not in _C_KEYWORDS
    assert not name.startswith("__") and not re.match(r"_[A-Z]", name)
    assert f"{name}_step(" in header


# -- JSON ----------------------------------------------------------------------
def _document(**changes):
    document = json.loads(cs.ZV(1.0).to_json())
    document.update(changes)
    return json.dumps(document)


def _refused(text, match):
    with pytest.raises(ValueError, match=match):
        cs.Shaper.from_json(text)


@pytest.mark.parametrize("text, match", [
    # Integers beyond the float range and past Python's digit limit.
    (_document(amplitudes=[10 ** 400, 1]), "'amplitudes' must be finite"),
    (_document().replace('"version": 1', '"version": ' + "9" * 5000),
     "'version' must be 1"),
    (_document().replace("0.5", "1" * 5000, 1),
     "'amplitudes' must be finite"),
    (_document(times=[0, 10 ** 400]), "'times' must be finite"),
    # A design pole that to_json could not write back.
    (_document(design_poles=[[1e308 * 10, 1.0]]),
     "'design_poles' must be finite"),
    (_document().replace('"version": 1', '"version": NaN'),
     "'version' must be 1"),
    (_document().replace('"name": "ZV"', '"name": -Infinity'),
     "'name' must be a string or null"),
    (_document().replace('"times": [0.0', '"times": [NaN'),
     "'times' must be finite"),
    (_document().replace('"design_poles": [', '"design_poles": [[1e999, 1], ',
                         1), "'design_poles' must be finite"),
    # No steady state.
    (_document(amplitudes=[0.0, 0.0]), "'amplitudes' must have a non-zero"),
    (_document(amplitudes=[0.5, -0.5]), "'amplitudes' must have a non-zero"),
    (_document(amplitudes=[1.0, -1.0 + 1e-12]),
     "'amplitudes' must have a non-zero"),
    (_document(amplitudes=[1e308, -1e308]),
     "'amplitudes' must have a non-zero"),
    # Only the schema, each key once.
    (_document()[:-1] + ', "times": [0, 1]}', "duplicate key.*'times'"),
    ('{"format": {"a": 1, "a": 2}}', "duplicate key.*'a'"),
    (_document(name=["x"]), "'name' must be a string or null"),
    (_document(name={"a": 1}), "'name' must be a string or null"),
    (_document(format=["x"] * 10), "'format' must be"),
    # Deep nesting (json's recursion) and sizes beyond the limits.
    ("[" * 200_000 + "]" * 200_000, "nested too deeply"),
    (_document(name="[" * 100), None),
    (" " * (2 ** 23 + 1), "more than the limit"),
    (_document(amplitudes=[1.0] * 70_000, times=[0.0] * 70_000),
     "'amplitudes' holds 70000 impulses, more than the limit"),
    (_document(design_poles=[[1.0, 1.0]] * 70_000),
     "'design_poles' holds 70000 poles"),
])
def test_hostile_documents(text, match):
    if match is None:
        # A hostile-looking name is only a name.
        assert cs.Shaper.from_json(text).name == "[" * 100
    else:
        _refused(text, match)


@pytest.mark.parametrize("data, match", [
    (b"\xff\xfe{}", "text is not UTF-8"),
    (_document(name="\u00e9").encode("latin-1", "replace").replace(
        b"\\u00e9", b"\xe9"), "text is not UTF-8"),
    (bytearray(b'{"format": 1}'), "missing key"),
    (b" " * (4 * 2 ** 23 + 1), "more than the limit"),
])
def test_hostile_bytes(data, match):
    _refused(data, match)


def test_bytes_and_bytearray_read_like_text():
    zv = cs.ZV(1.0)
    for data in (zv.to_json().encode(), bytearray(zv.to_json().encode())):
        assert cs.Shaper.from_json(data) == zv


def test_other_types_are_type_errors():
    for value in (None, 3, ["{}"], memoryview(b"{}")):
        with pytest.raises(TypeError, match="text must be a str"):
            cs.Shaper.from_json(value)


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.text(max_size=8)
    | st.floats(allow_nan=False, allow_infinity=False),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
        st.sampled_from(["format", "version", "name", "amplitudes", "times",
                         "design_poles", "x"]), inner, max_size=7),
    max_leaves=20)
_NUMBER = (st.integers(-10 ** 30, 10 ** 30) | st.floats(allow_nan=False,
                                                        allow_infinity=False)
           | st.sampled_from([10 ** 400, -10 ** 400, 0, -0.0, 5e-324]))


def _valid_or_value_error(text):
    try:
        back = cs.Shaper.from_json(text)
    except ValueError:
        return
    # Whatever is read is a shaper that writes itself back exactly.
    assert np.all(np.isfinite(back.amplitudes))
    assert np.all(np.isfinite(back.times)) and np.all(back.times >= 0)
    assert abs(back.amplitudes.sum()) > 0
    assert cs.Shaper.from_json(back.to_json()) == back


@fuzz_settings(max_examples=150)
@given(document=_JSON)
def test_random_json_is_a_shaper_or_one_value_error(document):
    _valid_or_value_error(json.dumps(document))


@fuzz_settings(max_examples=150)
@given(data=st.data(), key=st.sampled_from(
    ["format", "version", "name", "amplitudes", "times", "design_poles"]))
def test_one_field_changed_is_a_shaper_or_one_value_error(data, key):
    value = data.draw(_JSON | st.lists(_NUMBER, max_size=4)
                      | st.lists(st.lists(_NUMBER, min_size=2, max_size=2),
                                 max_size=3))
    _valid_or_value_error(_document(**{key: value}))


@fuzz_settings(max_examples=100)
@given(data=st.binary(max_size=64) | st.text(max_size=64).map(str.encode))
def test_random_bytes_are_a_shaper_or_one_value_error(data):
    _valid_or_value_error(data)
