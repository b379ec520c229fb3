"""Progress reporting of a parameter study.

* :class:`ProgressBar`: runs done, rate [runs/s], elapsed time and time left [h:mm:ss] on a
  text stream (redrawn in place on a terminal, a line every 10 % otherwise);
* ``_Quiet``: no output (``progress=False``);
* ``_CallbackProgress``: calls ``fn(done, total)`` [runs] after every finished batch;
* ``_greens_progress``: a printer of the Green's-function integration [% done].

Every variant has the methods ``restart``, ``update(n)``, ``message(text)`` and ``close``.
"""

from __future__ import annotations

import math
import sys
import time

__all__ = ["ProgressBar", "ETA_MIN_RUNS", "ETA_MIN_FRACTION", "ETA_MIN_SECONDS"]

#: the time left is shown once this many runs are done since the start ...
ETA_MIN_RUNS = 3
#: ... and this fraction of those to do ...
ETA_MIN_FRACTION = 0.03
#: ... over at least this long [s]
ETA_MIN_SECONDS = 3.0


def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    s = int(round(seconds))
    h, r = divmod(s, 3600)
    m, s = divmod(r, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class ProgressBar:
    """A progress bar on a text stream: runs done, rate and time left.

    On a terminal the bar is redrawn in place; otherwise a line is written every 10 % (and at
    most every ``interval`` seconds).

    Parameters
    ----------
    total : int
        Number of runs of the study.
    done : int
        Runs already finished (resumed); the rate counts only runs done since.
    label : str
    stream : file, optional
        Default ``sys.stderr``.
    interval : float, s
        Shortest time between two redraws.
    """

    def __init__(self, total: int, done: int = 0, label: str = "sweep", stream=None,
                 interval: float = 0.2):
        self.total = int(total)
        self.done = int(done)
        self.start_done = int(done)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.interval = interval
        self.t0 = time.monotonic()
        self._last = -math.inf
        self._last_decile = -1
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def text(self) -> str:
        """The current line: bar, runs done, rate [runs/s], time left.

        The time left is shown only once the rate means something: at least
        :data:`ETA_MIN_RUNS` runs and :data:`ETA_MIN_FRACTION` of the runs to do finished
        since the start, over at least :data:`ETA_MIN_SECONDS` (before: "left estimating";
        the first batches carry the workers' start-up and the kernels' compilation).
        """
        el = time.monotonic() - self.t0
        new = self.done - self.start_done
        rate = new / el if el > 0 and new > 0 else math.nan
        todo = self.total - self.start_done
        known = (new >= max(ETA_MIN_RUNS, ETA_MIN_FRACTION * todo) and el >= ETA_MIN_SECONDS)
        left = (self.total - self.done) / rate if known and rate > 0 else math.inf
        frac = self.done / self.total if self.total else 1.0
        n = 24
        full = int(frac * n)
        bar = "#" * full + "-" * (n - full)
        rate_s = f"{rate:6.1f} runs/s" if rate == rate else "   --- runs/s"
        resumed = f" ({self.start_done} resumed)" if self.start_done else ""
        if self.done >= self.total:
            left_s = "00:00"
        else:
            left_s = _hms(left) if math.isfinite(left) else "estimating"
        return (f"{self.label} [{bar}] {self.done}/{self.total} runs{resumed}  {rate_s}  "
                f"elapsed {_hms(el)}  left {left_s}")

    def restart(self) -> None:
        """Start the clock of the rate and the time left now (when the runs begin)."""
        self.t0 = time.monotonic()
        self.start_done = self.done

    def update(self, n: int = 1) -> None:
        """Count ``n`` more finished runs and redraw if due."""
        self.done += n
        now = time.monotonic()
        finished = self.done >= self.total
        if self._tty:
            if finished or now - self._last >= self.interval:
                self.stream.write("\r" + self.text() + "\x1b[K")
                self.stream.flush()
                self._last = now
        else:
            decile = int(10 * self.done / max(self.total, 1))
            if finished or (decile > self._last_decile and now - self._last >= self.interval):
                self.stream.write(self.text() + "\n")
                self.stream.flush()
                self._last = now
                self._last_decile = decile

    def message(self, text: str) -> None:
        """Write a line of text (ending the bar's line on a terminal)."""
        if self._tty and self._last > -math.inf:
            self.stream.write("\n")
            self._last = -math.inf
        self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self._tty and self._last > -math.inf:
            self.stream.write("\n")
            self.stream.flush()
            self._last = -math.inf


class _Quiet:
    def restart(self):
        pass

    def update(self, n=1):
        pass

    def message(self, text):
        pass

    def close(self):
        pass


class _CallbackProgress(_Quiet):
    def __init__(self, fn, total, done):
        self.fn, self.total, self.done = fn, total, done

    def update(self, n=1):
        self.done += n
        self.fn(self.done, self.total)


def _greens_progress(stream):
    state = {"last": -1}
    tty = bool(getattr(stream, "isatty", lambda: False)())

    def progress(done, total):
        pct = int(100 * done / total)
        if tty:
            stream.write(f"\rGreen's functions: {pct:3d} %")
            if done >= total:
                stream.write("\n")
            stream.flush()
        elif pct // 25 > state["last"]:
            state["last"] = pct // 25
            stream.write(f"Green's functions: {pct:3d} %\n")
            stream.flush()
    return progress
