"""The CLI end to end, in a subprocess as a user runs it."""

import json
import subprocess
import sys

import numpy as np

import snnctrl
from snnctrl.cli import build_parser


def cli(*args, check=True):
    p = subprocess.run([sys.executable, "-m", "snnctrl", *args], capture_output=True, text=True, timeout=300)
    if check and p.returncode != 0:
        raise AssertionError(f"exit {p.returncode}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}")
    return p


def test_run_writes_table_summary_timeseries_and_figures(tmp_path):
    out = tmp_path / "o"
    p = cli("run", "rendezvous", "--seed", "3", "--out", str(out))
    assert "Averaged |x| for t >= 300 s" in p.stdout
    for m in ("lqg", "lqr-msif", "snn-lqr-msif", "snn-msif+lqr"):
        assert m in p.stdout
    assert "spikes %" in p.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["scenario"] == "rendezvous" and summary["seed"] == 3
    assert summary["dt"] == 0.1 and summary["steps"] == 3600 and summary["t_avg"] == 300.0
    assert np.array(summary["lqr_gain"]).shape == (3, 6)
    for m in ("lqg", "lqr-msif", "snn-lqr-msif", "snn-msif+lqr"):
        entry = summary["methods"][m]
        assert len(entry["avg_abs_state"]) == 6 and len(entry["avg_abs_est_error"]) == 6
        assert entry["wall_s"] > 0
    assert 0 < summary["methods"]["snn-lqr-msif"]["spike_fraction"] < 0.05
    assert 0 < summary["methods"]["snn-lqr-msif"]["max_active_fraction"] <= 1
    # The table shows the same numbers as the API for the same seed.
    r = snnctrl.simulate("rendezvous", "lqg", seed=3)
    np.testing.assert_allclose(summary["methods"]["lqg"]["avg_abs_state"], r.avg_abs_state, rtol=1e-12)
    ts = np.load(out / "timeseries.npz")
    np.testing.assert_array_equal(ts["lqg/x"], r.x)
    for name in ("states.png", "estimation_errors.png", "spikes_snn-lqr-msif.png", "spikes_snn-msif_lqr.png"):
        assert (out / name).stat().st_size > 10_000


def test_run_methods_option_and_errors(tmp_path):
    p = cli("run", "workbench", "--methods", "lqg,lqr-sif", "--out", str(tmp_path), "--no-figures")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert list(summary["methods"]) == ["lqg", "lqr-sif"]
    assert "spikes" not in p.stdout
    bad = cli("run", "workbench", "--methods", "lqg,nope", "--out", str(tmp_path), check=False)
    assert bad.returncode == 2 and "nope" in bad.stderr and "Traceback" not in bad.stderr
    bad = cli("run", "nowhere.toml", "--out", str(tmp_path), check=False)
    assert bad.returncode == 2 and "nowhere.toml" in bad.stderr and "Traceback" not in bad.stderr


def test_scenarios_list_print_copy_and_run_the_copy(tmp_path):
    p = cli("scenarios")
    for name in snnctrl.preset_names():
        assert name in p.stdout
    p = cli("scenarios", "rendezvous-paper-code")
    assert "sat_first_channel_only = true" in p.stdout
    copy = tmp_path / "mine.toml"
    cli("scenarios", "workbench", "--copy", str(copy))
    copy.write_text(copy.read_text().replace("N = 250", "N = 120"))
    cli("run", str(copy), "--out", str(tmp_path / "o"), "--no-figures", "--methods", "snn-lqr-msif")
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["methods"]["snn-lqr-msif"]["N"] == 120


def test_invalid_toml_reports_the_key(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(snnctrl.preset_text("workbench").replace("delta = 0.005", "delta = -1.0"))
    p = cli("run", str(f), "--out", str(tmp_path), check=False)
    assert p.returncode == 2 and "delta" in p.stderr and "Traceback" not in p.stderr


def test_help_explains_every_option():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, sp in sub.choices.items():
        for action in sp._actions:
            if action.dest != "help":
                assert action.help, f"snnctrl {name}: option {action.dest} has no help text"
    assert cli("--help").stdout.count("run") >= 1
    assert "--seed" in cli("run", "--help").stdout


def test_progress_bar_draws_after_its_delay():
    import io

    from snnctrl.progress import ProgressBar

    quiet = io.StringIO()
    bar = ProgressBar(100, label="x", stream=quiet, delay=3600)
    bar.update(50)
    bar.close()
    assert quiet.getvalue() == ""
    shown = io.StringIO()
    bar = ProgressBar(100, label="run", stream=shown, delay=0)
    cb = bar.step_callback(offset=20)
    assert cb(30, 100) is True
    assert "50.0%" in shown.getvalue() and "eta" in shown.getvalue()
    bar.close()
    assert shown.getvalue().endswith("\n") and "100.0%" in shown.getvalue()
