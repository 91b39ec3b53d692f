"""From design to hardware (docs: Deploying a shaper).

Designs a ZVD shaper for a 45 Hz mode (undamped natural frequency, 2 %
damping), puts it on a 1 kHz grid, streams a step command through it block
by block as a real-time loop would and checks the result against
Shaper.shape, then writes the JSON document and the C99 header to a
temporary folder, reads the JSON back and, when a C compiler is found,
compiles and runs the header.  Writes no figure.
"""

import pathlib
import shutil
import subprocess
import tempfile

import numpy as np
from _common import output_dir

import control_shapers as cs

output_dir(__doc__)            # --out is accepted; this script draws nothing

dt = 1e-3                                      # 1 kHz controller
zvd = cs.ZVD.from_hz(45.0, 0.02)              # wn = 45 Hz, zeta = 0.02
digital = zvd.digitize(dt)                     # keeps the zero at the mode
print(digital)
print(f"residual vibration at the design mode: "
      f"{digital.residual_vibration(2 * np.pi * 45.0, 0.02):.1e}")

# The real-time loop: a step command arriving in blocks of random length.
stream = cs.StreamingShaper(digital, dt)
print(stream)
rng = np.random.default_rng(0)
command = np.ones(500)
outputs, start = [], 0
while start < command.size:
    size = int(rng.integers(1, 40))
    outputs.append(stream.process(command[start:start + size]))
    start += size
shaped = np.concatenate(outputs)
timepts = np.arange(command.size) * dt
assert np.allclose(shaped, digital.shape(timepts, command), rtol=0,
                   atol=1e-12)
assert np.array_equal(shaped,
                      cs.StreamingShaper(digital, dt).process(command))
print(f"streamed {command.size} samples in {len(outputs)} blocks: "
      "matches Shaper.shape, bit-identical to one block")

with tempfile.TemporaryDirectory() as folder:
    folder = pathlib.Path(folder)
    json_path = folder / "zvd_45hz.json"
    json_path.write_text(digital.to_json(indent=2))
    back = cs.Shaper.from_json(json_path.read_text())
    assert np.array_equal(back.amplitudes, digital.amplitudes)
    assert np.array_equal(back.times, digital.times)
    assert np.array_equal(back.design_poles, digital.design_poles)
    print("JSON document: read back exactly")

    header_path = folder / "zvd_45hz.h"
    header_path.write_text(digital.to_c(dt, name="zvd_45hz"))
    print("C header (in a temporary folder, deleted at the end):")
    header = header_path.read_text().splitlines()
    first = next(i for i, line in enumerate(header) if "_NTAPS" in line)
    print("\n".join(header[first:first + 3]))

    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        print("no C compiler found: the header was not compiled")
    else:
        driver = folder / "driver.c"
        driver.write_text(
            '#include <stdio.h>\n#include "zvd_45hz.h"\n'
            "int main(void)\n{\n    zvd_45hz_state state;\n    double u;\n"
            "    zvd_45hz_init(&state);\n"
            '    while (scanf("%lf", &u) == 1) {\n'
            '        printf("%.17g\\n", zvd_45hz_step(&state, u));\n'
            "    }\n    return 0;\n}\n")
        exe = folder / "driver"
        subprocess.run([compiler, "-std=c99", "-Wall", "-Werror", "-pedantic",
                        str(driver), "-o", str(exe)], check=True)
        samples = "\n".join(f"{u:.17g}" for u in command)
        run = subprocess.run([str(exe)], input=samples, capture_output=True,
                             text=True, check=True)
        from_c = np.array(run.stdout.split(), dtype=float)
        error = np.abs(from_c - shaped).max()
        assert error <= 1e-12, error
        print(f"compiled with {pathlib.Path(compiler).name} -std=c99: "
              f"max |C - Python| = {error:.1e}")
