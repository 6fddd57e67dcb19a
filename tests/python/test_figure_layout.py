"""figure_layout: the same layout and the same PNG bytes as matplotlib's own calls, with less drawing."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from snnctrl.figure_layout import save_png, tight_layout  # noqa: E402


def _figure(seed):
    rng = np.random.default_rng(seed)
    fig, axes = plt.subplots(3, 2, figsize=(7, 6), sharex="col", squeeze=False)
    for i, ax in enumerate(axes.flat):
        ax.plot(np.arange(50), rng.normal(size=50) * 10.0 ** (i - 2))
        ax.set_ylabel(f"state {i} (units)")
        ax.set_title(f"panel {i}", fontsize=9)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle("a title")
    return fig


def _subplot_params(fig):
    p = fig.subplotpars
    return (p.left, p.right, p.bottom, p.top, p.wspace, p.hspace)


@pytest.mark.parametrize("rect", [None, (0, 0, 1, 0.9), (0.05, 0.1, 0.95, 1)])
def test_tight_layout_is_matplotlibs(rect):
    ours, theirs = _figure(1), _figure(1)
    tight_layout(ours, rect=rect)
    theirs.tight_layout(rect=rect)
    assert _subplot_params(ours) == _subplot_params(theirs)
    assert all("get_tightbbox" not in vars(ax) for ax in ours.axes)  # the measuring is undone
    plt.close(ours)
    plt.close(theirs)


def test_tight_layout_measures_each_axes_once_with_a_rect(monkeypatch):
    calls = []
    measure = matplotlib.axes.Axes.get_tightbbox

    def counted(self, *args, **kwargs):
        calls.append(self)
        return measure(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "get_tightbbox", counted)
    fig = _figure(2)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    matplotlib_calls = len(calls)
    calls.clear()
    tight_layout(fig, rect=(0, 0, 1, 0.9))
    assert len(calls) == len(fig.axes) < matplotlib_calls
    plt.close(fig)


def test_save_png_draws_once_and_writes_the_same_bytes(tmp_path, monkeypatch):
    draws = []
    draw = Figure.draw

    def counted(self, renderer):
        draws.append(self)
        return draw(self, renderer)

    monkeypatch.setattr(Figure, "draw", counted)
    theirs = _figure(3)
    theirs.tight_layout(rect=(0, 0, 1, 0.9))
    theirs.savefig(tmp_path / "theirs.png", dpi=80)
    matplotlib_draws = len(draws)
    draws.clear()
    ours = _figure(3)
    tight_layout(ours, rect=(0, 0, 1, 0.9))
    path = save_png(ours, tmp_path / "sub" / "ours.png", 80)
    assert path.read_bytes() == (tmp_path / "theirs.png").read_bytes()
    assert len(draws) == 1 < matplotlib_draws
    assert not plt.fignum_exists(ours.number)  # closed


def test_save_png_keeps_a_real_layout_engine(tmp_path):
    # A figure made with layout="constrained" is laid out by savefig as matplotlib does.
    fig = plt.figure(layout="constrained", figsize=(4, 3))
    fig.add_subplot().plot([0, 1], [1, 0])
    engine = fig.get_layout_engine()
    save_png(fig, tmp_path / "c.png", 60)
    assert fig.get_layout_engine() is engine
