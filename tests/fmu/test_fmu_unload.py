"""A freed FMU library is unmapped, and load/free cycles do not grow the host (issue 30, item 6).

Each check runs in a fresh Python (a subprocess): /proc/self/maps and the RSS of the
test process itself would carry every other test's libraries. A thread_local object with
a destructor in the library made glibc keep every loaded copy mapped after dlclose
(its destructor is registered with __cxa_thread_atexit and pins the library until the
thread ends: the main thread never does); 30 fmpy.simulate_fmu runs then left 150
mappings of deleted copies and about 2 MB of RSS a run.
"""

import json
import os
import shutil
import subprocess
import sys
import textwrap

import pytest

_CHILD = textwrap.dedent(r'''
    import json, os, shutil, sys, tempfile, zipfile
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    fmu, mode, cycles = sys.argv[1], sys.argv[2], int(sys.argv[3])
    lib = "snnctrl_controller.so"

    def mappings(folder=None):
        with open("/proc/self/maps") as f:
            rows = [ln for ln in f if lib in ln]
        return [ln for ln in rows if folder is None or folder in ln]

    def rss_kb():
        with open("/proc/self/status") as f:
            return next(int(ln.split()[1]) for ln in f if ln.startswith("VmRSS:"))

    md = fmpy.read_model_description(fmu)
    left, rss = [], []
    for i in range(cycles):
        if mode == "simulate":  # the issue's host: extract afresh, load, simulate, free, delete the folder
            fmpy.simulate_fmu(fmu, stop_time=0.05, output_interval=0.01)
            left.append(len(mappings()))
        else:  # one load/free cycle by hand, the folder kept until its mappings are counted
            folder = tempfile.mkdtemp(prefix="snnctrl-unload-")
            zipfile.ZipFile(fmu).extractall(folder)
            s = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName=f"u{i}")
            s.instantiate()
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            for k in range(5):
                s.doStep(currentCommunicationPoint=0.01 * k, communicationStepSize=0.01)
            s.terminate()
            s.freeInstance()
            s.freeLibrary()
            left.append(len(mappings(folder)))
            shutil.rmtree(folder)
        rss.append(rss_kb())
    print(json.dumps({"left": left, "rss": rss}))
''')


def _cycles(fmu, mode, n):
    p = subprocess.run([sys.executable, "-c", _CHILD, str(fmu), mode, str(n)], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout.strip().splitlines()[-1])


def _sanitized():
    return "libasan" in os.environ.get("LD_PRELOAD", "")


@pytest.fixture(scope="module")
def controller(export):
    return export("workbench", "snn-lqr-msif")


def test_free_library_leaves_no_mapping_and_rss_is_flat_over_100_cycles(controller):
    got = _cycles(controller, "load", 100)
    assert got["left"] == [0] * 100, f"mappings of the freed library left after each cycle: {got['left'][:10]} ..."
    if _sanitized():
        pytest.skip("unmapped after every free; RSS is not measured under ASan (its quarantine keeps memory)")
    growth_kb = got["rss"][-1] - got["rss"][9]  # after ten cycles of warm-up (allocator pools, fmpy's caches)
    assert growth_kb < 2048, f"RSS grew {growth_kb} KB over 90 load/free cycles: {got['rss'][::10]}"


def test_thirty_simulate_fmu_runs_leave_no_copy_of_the_library_mapped(controller):
    got = _cycles(controller, "simulate", 30)
    assert got["left"] == [0] * 30, f"mappings of deleted copies after each run: {got['left']}"


def test_the_fmu_libraries_hold_nothing_that_pins_them():
    # No STB_GNU_UNIQUE symbol (dlclose would become a no-op) and no thread-local destructor
    # registration (__cxa_thread_atexit pins the library until the thread ends).
    from snnctrl.fmu_export import fmu_binary_dir

    if shutil.which("readelf") is None:
        pytest.skip("readelf (binutils) is not installed")
    libs = [fmu_binary_dir() / f"fmi{fmi}" / f"snnctrl_{kind}.so" for fmi in (2, 3) for kind in ("controller", "plant")]
    libs = [lib for lib in libs if lib.is_file()]
    assert libs, f"no FMU library in {fmu_binary_dir()}"
    for lib in libs:
        syms = subprocess.run(["readelf", "-Ws", "--dyn-syms", str(lib)], capture_output=True, text=True,
                              check=True)
        assert " UNIQUE " not in syms.stdout, f"{lib}: STB_GNU_UNIQUE symbols make dlclose a no-op"
        assert "__cxa_thread_atexit" not in syms.stdout, f"{lib}: a thread_local with a destructor pins it"
