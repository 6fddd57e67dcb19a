"""A small text progress bar on stderr, shown only for runs that take over a second."""

import sys
import time


class ProgressBar:
    """Progress over ``total`` units of work.

    Parameters
    ----------
    total : int
        Units of work.
    label : str
        Shown before the bar.
    stream : file, optional
        Where to draw (default ``sys.stderr``).
    delay : float, optional
        Seconds before the bar first appears (short runs stay quiet).
    """

    def __init__(self, total, label="", stream=None, delay=1.0):
        self.total = max(1, int(total))
        self.label = label
        self.stream = stream or sys.stderr
        self.delay = delay
        self.start = time.monotonic()
        self.shown = False
        self.done = 0

    def update(self, done):
        """Set the amount of finished work and redraw if due.

        Parameters
        ----------
        done : int
            Units finished so far.

        Returns
        -------
        bool
            Always True (so it can serve as a simulation progress callback).
        """
        self.done = done
        elapsed = time.monotonic() - self.start
        if elapsed < self.delay:
            return True
        self.shown = True
        frac = min(1.0, done / self.total)
        width = 30
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        eta = elapsed / frac - elapsed if frac > 0 else float("nan")
        self.stream.write(f"\r{self.label} [{bar}] {100 * frac:5.1f}%  {elapsed:6.1f}s  eta {eta:5.1f}s ")
        self.stream.flush()
        return True

    def step_callback(self, offset=0):
        """A ``progress(k, steps)`` callback for :func:`snnctrl.simulate`.

        Parameters
        ----------
        offset : int
            Work already done before this run.

        Returns
        -------
        callable
        """
        return lambda k, steps: self.update(offset + k)

    def close(self):
        """Finish the bar (newline if it was shown)."""
        if self.shown:
            self.update(self.total)
            self.stream.write("\n")
            self.stream.flush()
