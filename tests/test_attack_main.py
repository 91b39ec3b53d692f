"""Attacks on ``python -m control_shapers``: interrupted while saving, a
full disk, a backend that cannot load: status 2, one line, and never a
truncated figure at its final name."""

import errno
import os
import stat
import subprocess
import sys

import matplotlib.figure
import matplotlib.pyplot as plt
import pytest

from control_shapers import __main__ as main_module
from control_shapers import paper

FIRST = "classic_residual_vibration.png"


def _half_written(exception):
    """A savefig that writes part of a PNG, then fails with `exception`."""
    def savefig(self, fname, *args, **kwargs):
        data = b"\x89PNG\r\n\x1a\n" + b"\0" * 100
        if hasattr(fname, "write"):
            fname.write(data)
        else:
            with open(fname, "wb") as stream:
                stream.write(data)
        raise exception
    return savefig


def _error_line(capsys):
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines()
             if not line.startswith("... ")]     # progress lines
    assert "Traceback" not in err
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("exception, says", [
    (KeyboardInterrupt(), "error: interrupted"),
    (OSError(errno.ENOSPC, "No space left on device"),
     "No space left on device"),
    (OSError(errno.EIO, "Input/output error"), "Input/output error"),
])
def test_failed_save_leaves_no_file(tmp_path, monkeypatch, capsys,
                                    exception, says):
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        _half_written(exception))
    assert main_module.main(["--quick", "--out", str(tmp_path)]) == 2
    line = _error_line(capsys)
    assert line.startswith("python -m control_shapers: error: ")
    assert says in line
    if isinstance(exception, OSError):
        assert f"cannot write {tmp_path / FIRST}" in line
    # Neither the final name nor the temporary one is left behind.
    assert list(tmp_path.iterdir()) == []
    assert plt.get_fignums() == []


def test_interrupted_between_figures_keeps_the_complete_ones(
        tmp_path, monkeypatch, capsys):
    def interrupted(**kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(paper, "example_a", interrupted)
    assert main_module.main(["--quick", "--out", str(tmp_path)]) == 2
    assert "error: interrupted" in _error_line(capsys)
    assert [p.name for p in tmp_path.iterdir()] == [FIRST]
    data = (tmp_path / FIRST).read_bytes()
    # A whole PNG, under the usual permissions (not mkstemp's 0600).
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and data.endswith(
        b"IEND\xaeB`\x82")
    umask = os.umask(0)
    os.umask(umask)
    mode = stat.S_IMODE((tmp_path / FIRST).stat().st_mode)
    assert mode == 0o666 & ~umask


def test_a_backend_that_cannot_load(tmp_path, monkeypatch, capsys):
    def no_backend(*args, **kwargs):
        raise ModuleNotFoundError("No module named 'no_such_backend'")
    monkeypatch.setenv("MPLBACKEND", "module://no_such_backend")
    monkeypatch.setattr(plt, "figure", no_backend)
    assert main_module.main(["--quick", "--out", str(tmp_path)]) == 2
    line = _error_line(capsys)
    assert "matplotlib cannot use MPLBACKEND='module://no_such_backend'" in \
        line and "no_such_backend" in line
    assert list(tmp_path.iterdir()) == []
    # Without figures the backend does not matter.
    monkeypatch.setattr(paper, "example_a", _interrupt)
    assert main_module.main(["--quick", "--no-figures"]) == 2


def _interrupt(**kwargs):
    raise KeyboardInterrupt


@pytest.mark.slow
def test_a_backend_that_cannot_load_from_the_shell(tmp_path):
    env = dict(os.environ, MPLBACKEND="module://no_such_backend")
    result = subprocess.run(
        [sys.executable, "-m", "control_shapers", "--quick", "--out",
         str(tmp_path)], capture_output=True, text=True, env=env,
        timeout=120, check=False)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert result.stderr.strip().count("\n") == 0     # one line
    assert "MPLBACKEND='module://no_such_backend'" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_an_invalid_backend_name_from_the_shell(tmp_path):
    # matplotlib refuses the name as python-control imports it, inside the
    # package __init__, before __main__ runs: still one line and status 2,
    # with or without figures.
    env = dict(os.environ, MPLBACKEND="nonsense")
    for module, extra in (("control_shapers", []),
                          ("control_shapers", ["--no-figures"]),
                          ("control_shapers.__main__", [])):
        result = subprocess.run(
            [sys.executable, "-m", module, "--quick", "--out",
             str(tmp_path), *extra], capture_output=True, text=True,
            env=env, timeout=120, check=False)
        assert result.returncode == 2
        assert "Traceback" not in result.stderr
        assert result.stderr.strip().count("\n") == 0     # one line
        assert result.stderr.startswith("python -m control_shapers: error: ")
        assert "MPLBACKEND='nonsense'" in result.stderr
        assert result.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_an_invalid_backend_name_on_import_is_matplotlibs_error():
    # Imported as a library, the package does not hide matplotlib's error.
    env = dict(os.environ, MPLBACKEND="nonsense")
    result = subprocess.run(
        [sys.executable, "-c", "import control_shapers"], capture_output=True,
        text=True, env=env, timeout=120, check=False)
    assert result.returncode == 1
    assert "ValueError" in result.stderr and "nonsense" in result.stderr
