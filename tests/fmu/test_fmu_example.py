"""examples/fmu_closed_loop.py runs and reproduces the in-process run."""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_example_script(tmp_path):
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "fmu_closed_loop.py"), "--t-final", "0.5",
                          "--method", "snn-msif+lqr", "--seed", "3"], check=True, capture_output=True, text=True,
                         cwd=tmp_path, timeout=300)
    line = next(l for l in out.stdout.splitlines() if "max |FMU loop - snnctrl.simulate|" in l)
    assert float(line.rsplit("=", 1)[1]) < 1e-9
