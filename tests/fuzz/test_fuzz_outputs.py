"""Fuzz: output files under write failures (a full disk, a lost permission, an I/O error).

Every file kind the package writes (JSON / CSV / Markdown text, an npz archive, a PNG, an
FMU archive) is written through ``snnctrl.files`` while the n-th byte, the flush or the
rename fails with a random errno. Each case must end either with the complete new file,
or with an ``OutputError`` whose message is ``cannot write PATH: CAUSE`` and the previous
file unchanged under the name (or none); never a temporary file left behind.
"""

import errno
import io
import os
import random
import zipfile

import numpy as np
from conftest import SEED
from snnctrl import files
from snnctrl.files import OutputError
from write_failures import FailingFile

ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EACCES, errno.EIO, errno.EROFS, errno.EFBIG)
KINDS = ("text", "npz", "png", "fmu")


def _content(rng, kind, path):
    """Write one file of ``kind`` to ``path``; return a check that it holds what was written."""
    if kind == "text":
        text = "".join(rng.choice("ab,\n\"é") for _ in range(rng.randrange(0, 50000)))
        files.write_text(path, text)
        return lambda: path.read_text(encoding="utf-8") == text
    if kind == "npz":
        a = np.arange(rng.randrange(1, 40000), dtype=float) * rng.random()
        with files.atomic_write(path, "wb") as f:
            np.savez_compressed(f, a=a)
        return lambda: np.array_equal(np.load(path)["a"], a)
    if kind == "png":
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from snnctrl.figure_layout import save_png

        fig, ax = plt.subplots(figsize=(2, 2))
        ax.plot(np.arange(rng.randrange(2, 200)))
        buf = io.BytesIO()
        fig.savefig(buf, dpi=40, format="png")
        save_png(fig, path, 40)
        return lambda: path.read_bytes() == buf.getvalue()
    from snnctrl.fmu_export import export_fmu

    export_fmu("workbench", path, method=rng.choice(("lqg", "snn-lqr-msif")), fmi_version=rng.choice((2, 3)))
    return lambda: zipfile.ZipFile(path).testzip() is None and "modelDescription.xml" in zipfile.ZipFile(
        path).namelist()


def test_fuzz_output_writes(budget, tmp_path, monkeypatch):
    rng = random.Random(f"{SEED}-outputs")
    real_fdopen, real_replace, real_fsync = os.fdopen, os.replace, os.fsync
    plan = {}

    def fdopen(fd, *args, **kwargs):
        f = real_fdopen(fd, *args, **kwargs)
        return FailingFile(f, plan["budget"], plan["err"]) if plan.get("where") == "write" else f

    def fsync(fd):
        if plan.get("where") == "fsync":
            raise OSError(plan["err"], os.strerror(plan["err"]))
        return real_fsync(fd)

    def replace(src, dst):
        if plan.get("where") == "rename":
            raise OSError(plan["err"], os.strerror(plan["err"]))
        return real_replace(src, dst)

    monkeypatch.setattr(files.os, "fdopen", fdopen)
    monkeypatch.setattr(files.os, "fsync", fsync)
    monkeypatch.setattr(files.os, "replace", replace)
    i = 0
    while budget.left():
        kind = rng.choice(KINDS)
        folder = tmp_path / f"c{i}"
        folder.mkdir()
        i += 1
        path = folder / {"text": "report.md", "npz": "timeseries.npz", "png": "states.png", "fmu": "C.fmu"}[kind]
        old = rng.random() < 0.5
        if old:
            path.write_bytes(b"the previous, complete file")
        plan.clear()
        plan.update(where=rng.choice(("write", "write", "fsync", "rename", None)), err=rng.choice(ERRNOS),
                    budget=rng.choice((0, 1, 100, 4096, rng.randrange(0, 300000))))
        try:
            check = _content(rng, kind, path)
        except OutputError as exc:
            assert str(exc) == f"cannot write {path}: {files.os_error_reason(OSError(plan['err'], ''))}", exc
            if old:
                assert path.read_bytes() == b"the previous, complete file"
            else:
                assert not path.exists()
            budget.count(f"{kind}: refused, nothing half-written")
        else:
            plan.clear()
            assert check(), f"{kind}: the written file is not what was written"
            budget.count(f"{kind}: written whole")
        assert not [p for p in folder.iterdir() if p.name.endswith(".tmp")], "a temporary file was left"
