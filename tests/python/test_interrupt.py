"""Ctrl-C stops any run within 0.5 s: the core polls for a pending signal about every
100 ms of work, with or without a progress callback (issue 30, item 5).

Before, simulate released the GIL and checked for signals only in the progress callback,
so ``snnctrl run ... --quiet`` and ``simulate()`` without one ran to the end.
"""

import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import pytest

# A run of about 15 s: a network of 20000 neurons over 150000 steps.
LONG = {"network.N": 20000, "simulation.t_final": 1500.0, "simulation.t_avg": 0.0}


def interrupt_after_start(args, ready, **kw):
    """Start ``args``, wait for the line ``ready`` on stdout (or 3 s without one), let the
    run get into the core, send SIGINT; returns (seconds from the signal to the exit,
    return code, stderr)."""
    with subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw) as p:
        try:
            if ready:
                assert p.stdout.readline().strip() == ready
            else:
                time.sleep(3.0)
            time.sleep(0.5)
            assert p.poll() is None, "the run ended before it was interrupted"
            t0 = time.monotonic()
            p.send_signal(signal.SIGINT)
            p.wait(timeout=30)
            elapsed = time.monotonic() - t0
            return elapsed, p.returncode, p.stderr.read()
        finally:
            if p.poll() is None:
                p.kill()


@pytest.mark.parametrize("progress", [False, True])
def test_ctrl_c_stops_simulate_within_half_a_second(progress):
    code = textwrap.dedent(f"""
        import snnctrl
        sc = snnctrl.load_scenario("workbench").with_overrides({LONG!r})
        print("ready", flush=True)
        snnctrl.simulate(sc, "snn-lqr-msif", seed=0, progress={"lambda k, n: True" if progress else "None"})
        print("finished", flush=True)
    """)
    elapsed, rc, err = interrupt_after_start([sys.executable, "-c", code], "ready")
    assert "KeyboardInterrupt" in err, err
    assert rc != 0
    assert elapsed < 0.5, elapsed


def test_ctrl_c_stops_a_quiet_cli_run_with_exit_130(tmp_path):
    toml = tmp_path / "long.toml"
    subprocess.run([sys.executable, "-m", "snnctrl", "scenarios", "workbench", "--copy", str(toml)], check=True,
                   capture_output=True)
    text = toml.read_text()
    for key, value in LONG.items():  # each key's line of the preset, set to the long run's value
        text, n = re.subn(rf"(?m)^{key.split('.')[1]} = \S+", f"{key.split('.')[1]} = {value}", text)
        assert n == 1, key
    toml.write_text(text)
    args = [sys.executable, "-m", "snnctrl", "run", str(toml), "--methods", "snn-lqr-msif", "--quiet",
            "--no-figures", "--out", str(tmp_path / "out")]
    elapsed, rc, err = interrupt_after_start(args, None, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    assert rc == 130, err
    assert "interrupted" in err
    assert elapsed < 0.5, elapsed
