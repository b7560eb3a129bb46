"""The one progress bar of the package: a line on stderr with a bar, the count, the percentage,
the elapsed time and an estimate of the time left.

    sweep [##########....................] 12/36  33%  1.2 s, ETA 2.4 s

Quiet unless the stream is a terminal (``enabled=None``, the default) or drawing is forced
(``enabled=True``); ``enabled=False`` turns it off. It draws only once a run has lasted
``delay`` seconds (short runs stay silent), at most ten times a second, and always the last
step; :meth:`Bar.close` ends the line. Used by :mod:`biobiped.curves` (sweeps),
:mod:`biobiped.plot_hop` (GIF frames) and the command line's optimizers.
"""
from __future__ import annotations

import sys
import time


def is_terminal(stream) -> bool:
    """True when ``stream`` is a terminal (an object without ``isatty`` is not)."""
    isatty = getattr(stream, "isatty", None)
    return bool(isatty is not None and isatty())


class Bar:
    """A progress bar over ``total`` steps (0 or less: an unknown total, only the count).

    ``update(done)`` sets the steps done (``update()`` adds one); ``extra`` is text shown after
    the percentage (for example the best objective so far). ``show_count=False`` leaves out
    ``done/total`` (for a total that is not a count, such as simulated seconds).
    """

    DELAY = 0.0      #: seconds a run must last before the bar appears
    INTERVAL = 0.1   #: least time between redraws [s]
    WIDTH = 30       #: characters of the bar

    def __init__(self, total, label, enabled=None, stream=None, *, width=None, delay=None,
                 show_count=True, noun="done"):
        self.stream = sys.stderr if stream is None else stream
        self.enabled = is_terminal(self.stream) if enabled is None else bool(enabled)
        self.total, self.label, self.done = total, label, 0
        self.width = self.WIDTH if width is None else width
        if delay is not None:
            self.DELAY = delay
        self.show_count, self.noun = show_count, noun
        self.start = self.last = time.perf_counter()
        self.drawn = False

    def update(self, done=None, extra="") -> None:
        """Record progress (``done`` steps, or one more) and redraw when due."""
        self.done = self.done + 1 if done is None else done
        if not self.enabled:
            return
        now = time.perf_counter()
        last_step = self.total > 0 and self.done >= self.total
        if now - self.start < self.DELAY and not last_step:
            return
        if self.drawn and now - self.last < self.INTERVAL and not last_step:
            return
        self.last, self.drawn = now, True
        self.stream.write("\r" + self.line(now - self.start, extra))
        self.stream.flush()

    def line(self, elapsed, extra="") -> str:
        """The text of the bar after ``elapsed`` seconds."""
        tail = (f"  {extra}" if extra else "") + f"  {elapsed:.1f} s"
        if self.total <= 0:
            return f"{self.label} {self.done:>6} {self.noun}{tail}"
        frac = min(1.0, max(0.0, self.done / self.total))
        filled = int(self.width * frac)
        count = f"{self.done}/{self.total} " if self.show_count else ""
        eta = f", ETA {elapsed * (1.0 - frac) / frac:.1f} s" if 0.0 < frac < 1.0 else ""
        return (f"{self.label} [{'#' * filled}{'.' * (self.width - filled)}] {count}"
                f"{100.0 * frac:3.0f}%{tail}{eta}")

    def close(self) -> None:
        """End the line, if anything was drawn."""
        if self.drawn:
            self.stream.write("\n")
            self.stream.flush()
            self.drawn = False
