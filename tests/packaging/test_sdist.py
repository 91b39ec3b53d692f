"""The source distribution is the whole project, and it installs and tests.

The sdist is built with the installed setuptools (``setuptools.build_meta``
in a subprocess, no build isolation, so no network) from a copy of the
source tree, its file list and metadata are checked, and a smoke subset of
the suite runs from the unpacked sdist with nothing but that tree on
``PYTHONPATH``.  ``pip install --no-deps --no-build-isolation`` of the
unpacked sdist into a temporary target installs the package and its
console script.
"""

import email.parser
import importlib.metadata
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tarfile

import pytest

from control_shapers import __main__ as main_module

ROOT = pathlib.Path(__file__).resolve().parents[2]

# PEP 639 metadata (License-Expression, License-File) needs setuptools 77.
_SETUPTOOLS = importlib.metadata.version("setuptools")
pytestmark = pytest.mark.packaging

needs_setuptools = pytest.mark.skipif(
    int(_SETUPTOOLS.split(".")[0]) < 77,
    reason=f"setuptools {_SETUPTOOLS} < 77 cannot build the PEP 639 metadata "
           "(pip install '.[test]')")

# Folders the sdist carries beside the package, and what in them is
# generated (never shipped).
SHIPPED_DIRS = ("control_shapers", "tests", "examples", "docs", "benchmarks")
GENERATED = ("docs/_build/", "docs/api/generated/")
# Not part of the project: the VCS and local build or tool output.
_COPY_IGNORE = shutil.ignore_patterns(".git", ".venv", "build", "dist",
                                      "*.egg-info", ".hypothesis",
                                      ".pytest_cache", ".ruff_cache")

# A smoke subset that needs the non-package parts of the sdist: the paper
# table reads docs/paper.rst, the examples test lists examples/, the
# doctests and unit tests of the shaper use tests/conftest.py and the root
# conftest.py.
SMOKE = ["tests/test_paper_table.py",
         "tests/test_examples.py::test_every_example_is_listed",
         "tests/shapers/test_shaper.py",
         "control_shapers/shapers/shaper.py"]


def _source_files():
    """Files of the source tree that the sdist must carry (relative paths)."""
    files = {"LICENSE", "README.md", "pyproject.toml", "conftest.py",
             "MANIFEST.in"}
    for folder in SHIPPED_DIRS:
        for path in (ROOT / folder).rglob("*"):
            rel = path.relative_to(ROOT).as_posix()
            if (path.is_file() and "__pycache__" not in rel
                    and not rel.startswith(GENERATED)
                    and path.suffix not in (".pyc", ".png")):
                files.add(rel)
    return files


@pytest.fixture(scope="module")
def sdist(tmp_path_factory):
    """Path of the sdist built from a copy of the source tree."""
    base = tmp_path_factory.mktemp("sdist")
    tree = base / "tree"
    # A copy keeps the build's egg-info out of the checkout.
    shutil.copytree(ROOT, tree, ignore=_COPY_IGNORE)
    out = base / "dist"
    out.mkdir()
    done = subprocess.run(
        [sys.executable, "-c",
         "import sys; from setuptools import build_meta; "
         "print(build_meta.build_sdist(sys.argv[1]))", str(out)],
        cwd=tree, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    name = done.stdout.strip().splitlines()[-1]
    return out / name


@pytest.fixture(scope="module")
def unpacked(sdist):
    """The sdist unpacked: the path of its top folder."""
    # The "data" filter (no absolute paths, no links out) where Python has it.
    safe = {"filter": "data"} if hasattr(tarfile, "data_filter") else {}
    with tarfile.open(sdist) as tar:
        tar.extractall(sdist.parent / "unpacked", **safe)
    (top,) = (sdist.parent / "unpacked").iterdir()
    return top


def _members(sdist):
    with tarfile.open(sdist) as tar:
        names = [m.name for m in tar.getmembers() if m.isfile()]
    top = {n.split("/", 1)[0] for n in names}
    assert len(top) == 1, top
    return {n.split("/", 1)[1] for n in names}


def _env(pythonpath):
    env = dict(os.environ, PYTHONPATH=str(pythonpath), MPLBACKEND="Agg")
    env.pop("PYTEST_ADDOPTS", None)
    return env


@pytest.mark.slow
@needs_setuptools
def test_sdist_carries_the_project(sdist):
    members = _members(sdist)
    for required in ("LICENSE", "conftest.py", "tests/conftest.py",
                     "tests/reference.py", "tests/packaging/test_sdist.py",
                     "docs/conf.py", "docs/_ext/cs_mathml.py",
                     "examples/first_shaper.py", "control_shapers/__init__.py",
                     "control_shapers/families/__init__.py"):
        assert required in members
    missing = _source_files() - members
    assert not missing, sorted(missing)
    stray = [m for m in members
             if "__pycache__" in m or m.endswith((".pyc", ".png"))
             or m.startswith(GENERATED) or m.startswith(".git")]
    assert not stray, stray


@pytest.mark.slow
@needs_setuptools
def test_sdist_metadata(sdist, unpacked):
    meta = email.parser.Parser().parsestr(
        (unpacked / "PKG-INFO").read_text(encoding="utf-8"))
    assert meta["Name"] == "control-shapers"
    major, minor = map(int, meta["Metadata-Version"].split("."))
    assert (major, minor) >= (2, 4)
    # An SPDX expression, not the deprecated free-text License field.
    assert meta["License-Expression"] == "BSD-3-Clause"
    assert meta.get_all("License-File") == ["LICENSE"]
    assert meta["License"] is None
    urls = meta.get_all("Project-URL")
    assert urls and all(re.fullmatch(r"[^,]+, https://\S+", u) for u in urls)
    license_text = (unpacked / "LICENSE").read_text(encoding="utf-8")
    assert license_text.startswith("BSD 3-Clause License")
    assert "Copyright (c) 2026, control_shapers developers" in license_text
    entry_points = (unpacked / "control_shapers.egg-info"
                    / "entry_points.txt").read_text(encoding="utf-8")
    assert "control-shapers = control_shapers.__main__:main" in entry_points


@pytest.mark.slow
@needs_setuptools
def test_smoke_suite_runs_from_the_unpacked_sdist(unpacked):
    env = _env(unpacked)
    where = subprocess.run(
        [sys.executable, "-c",
         "import control_shapers; print(control_shapers.__file__)"],
        cwd=unpacked, env=env, capture_output=True, text=True, timeout=120)
    assert where.returncode == 0, where.stderr
    # The tests below test the unpacked copy, not another install.
    assert pathlib.Path(where.stdout.strip()).is_relative_to(unpacked)
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
         *SMOKE],
        cwd=unpacked, env=env, capture_output=True, text=True, timeout=600)
    tail = done.stdout[-3000:] + done.stderr[-2000:]
    assert done.returncode == 0, tail
    passed = re.search(r"(\d+) passed", done.stdout)
    assert passed and int(passed.group(1)) >= 20, tail
    assert "failed" not in done.stdout.splitlines()[-1], tail


@pytest.mark.slow
@needs_setuptools
def test_pip_installs_the_unpacked_sdist(unpacked, tmp_path):
    target = tmp_path / "site"
    done = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
         "--no-build-isolation", "--no-index", "--target", str(target),
         str(unpacked)],
        capture_output=True, text=True, timeout=600, env=_env(""))
    assert done.returncode == 0, done.stderr[-3000:]
    assert (target / "control_shapers" / "families" / "__init__.py").is_file()
    env = _env(target)
    where = subprocess.run(
        [sys.executable, "-c",
         "import control_shapers; print(control_shapers.__file__)"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert where.returncode == 0, where.stderr
    assert pathlib.Path(where.stdout.strip()).is_relative_to(target)
    script = target / "bin" / "control-shapers"
    if not script.is_file():  # Windows: Scripts/control-shapers.exe
        pytest.skip("no POSIX console script in the pip target")
    helped = subprocess.run([str(script), "--help"], cwd=tmp_path, env=env,
                            capture_output=True, text=True, timeout=120)
    assert helped.returncode == 0, helped.stderr
    assert helped.stdout.startswith("usage: control-shapers ")


@pytest.mark.parametrize("argv0, prog", [
    ("/usr/local/bin/control-shapers", "control-shapers"),
    ("control-shapers.exe", "control-shapers"),
    (main_module.__file__, "python -m control_shapers"),
])
def test_help_names_the_command(monkeypatch, capsys, argv0, prog):
    monkeypatch.setattr(sys, "argv", [argv0, "--help"])
    with pytest.raises(SystemExit) as stop:
        main_module.main(["--help"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: {prog} ")
