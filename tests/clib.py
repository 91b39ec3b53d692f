"""Compile a generated C header with a small driver and run it, shared by
the tests of ``to_c`` (shapers, smoothers, scheduled shapers).

The driver includes the header twice (the include guard works), reads
one line of stdin per sample (the input ``u``, or ``u`` and the
scheduling variable ``s``), and prints ``{name}_step`` of it with 17
significant digits.
"""

import subprocess

import numpy as np
import pytest

# Strict C99, as a user's embedded build would be.
C99 = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]

_DRIVER = """\
#include <stdio.h>
#include "{name}.h"
#include "{name}.h"   /* the include guard works */

int main(void)
{{
    {name}_state state;
    double {decl};
    {name}_init(&state);
    while (scanf("{formats}", {pointers}) == {count}) {{
        printf("%.17g\\n", {name}_step(&state, {args}));
    }}
    return 0;
}}
"""


def driver(name, variables=("u",)):
    """The driver's C source for the header `name`.h, stepping on
    `variables` (``("u",)`` or ``("u", "s")``)."""
    return _DRIVER.format(
        name=name, decl=", ".join(variables),
        formats=" ".join(["%lf"] * len(variables)),
        pointers=", ".join(f"&{v}" for v in variables),
        count=len(variables), args=", ".join(variables))


def build_and_run(compiler, flags, header, name, columns, tmp_path, *,
                  skip_unknown_native=False):
    """Outputs (ndarray) of the header's step function on the samples
    `columns` (one array per driver variable), built with `compiler` and
    `flags`; with `skip_unknown_native`, skip the test when the compiler
    does not know ``-march=native``."""
    (tmp_path / f"{name}.h").write_text(header)
    source = tmp_path / f"{name}_driver.c"
    source.write_text(driver(name, ("u", "s")[:len(columns)]))
    exe = tmp_path / f"{name}_driver"
    build = subprocess.run([compiler, *flags, str(source), "-o", str(exe)],
                           capture_output=True, text=True, timeout=60,
                           check=False)
    if build.returncode != 0 and skip_unknown_native and (
            "-march=native" in flags and "march" in build.stderr):
        pytest.skip(f"{compiler} does not know -march=native here")
    assert build.returncode == 0, build.stderr
    stdin = "".join(" ".join(f"{v:.17g}" for v in row) + "\n"
                    for row in zip(*columns))
    run = subprocess.run([str(exe)], input=stdin, capture_output=True,
                         text=True, timeout=60, check=False)
    assert run.returncode == 0, run.stderr
    return np.array([float(line) for line in run.stdout.split()])
