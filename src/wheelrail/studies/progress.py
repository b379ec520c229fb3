"""Progress reporting of a parameter study.

:class:`Progress` is the contract: a study calls :meth:`~Progress.restart` when its runs
begin, :meth:`~Progress.update` after every finished batch [runs], :meth:`~Progress.message`
for a line of text and :meth:`~Progress.close` at the end, and :meth:`~Progress.tables` for a
``progress(done, total)`` callback of each Green's-function integration.  The base class
reports nothing (``progress=False``).

* :class:`ProgressBar`: runs done, rate [runs/s], elapsed time and time left [h:mm:ss] on a
  text stream (redrawn in place on a terminal, a line every 10 % otherwise);
* :class:`CallbackProgress`: calls ``fn(done, total)`` [runs] after every finished batch;
* :class:`PercentPrinter`: a ``progress(done, total)`` callback that prints a percentage
  (the Green's-function integration of a study; the command line's runs and verifications);
* :func:`study_progress`: the reporter of ``sweep(progress=...)``.
"""

from __future__ import annotations

import math
import sys
import time

__all__ = ["Progress", "ProgressBar", "CallbackProgress", "PercentPrinter", "study_progress",
           "ETA_MIN_RUNS", "ETA_MIN_FRACTION", "ETA_MIN_SECONDS"]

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


class Progress:
    """The progress of a study's runs: the contract of a reporter, which reports nothing.

    Subclasses override what they show; a study calls only these methods.
    """

    def restart(self) -> None:
        """Start the clock now (when the runs begin, after the Green's functions)."""

    def update(self, n: int = 1) -> None:
        """Count ``n`` more finished runs.

        Parameters
        ----------
        n : int
            Runs finished since the last call [-].
        """

    def message(self, text: str) -> None:
        """Show a line of text.

        Parameters
        ----------
        text : str
        """

    def close(self) -> None:
        """End the report (the study has ended, finished or not)."""

    def tables(self):
        """A ``progress(done, total)`` callback for one Green's-function integration, or
        None (nothing shown)."""
        return None


class ProgressBar(Progress):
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

    def tables(self):
        """A :class:`PercentPrinter` of the Green's functions on the bar's stream (a line
        every 25 % off a terminal)."""
        return PercentPrinter("Green's functions", self.stream, every=25)


class CallbackProgress(Progress):
    """Calls ``fn(done, total)`` [runs] after every finished batch.

    Parameters
    ----------
    fn : callable
        ``fn(done, total)``.
    total : int
        Runs of the study.
    done : int
        Runs already finished (resumed).
    """

    def __init__(self, fn, total: int, done: int = 0):
        self.fn, self.total, self.done = fn, total, done

    def update(self, n: int = 1) -> None:
        """Count ``n`` more finished runs and call ``fn``.

        Parameters
        ----------
        n : int
            Runs finished since the last call [-].
        """
        self.done += n
        self.fn(self.done, self.total)


class PercentPrinter:
    """A ``progress(done, total)`` callback that writes ``LABEL: PCT %`` to a text stream.

    On a terminal the line is redrawn in place (and ended when done); otherwise a line is
    written at every ``every`` per cent passed, or nothing where ``every`` is None (logs,
    pipes).

    Parameters
    ----------
    label : str
        What is being computed, written before the percentage.
    stream : file, optional
        Default ``sys.stderr`` (looked up at each call).
    every : int, %, optional
        Off a terminal, write a line each time this many per cent are passed; None: nothing.
    decimals : int
        Decimals of the percentage (0: a whole number).
    """

    def __init__(self, label: str, stream=None, every: int | None = None, decimals: int = 0):
        self.label = label
        self.stream = stream
        self.every = every
        self.decimals = decimals
        self._last = -1

    def _text(self, done, total) -> str:
        pct = 100 * done / total
        if self.decimals == 0:
            return f"{self.label}: {int(pct):3d} %"
        return f"{self.label}: {pct:{4 + self.decimals}.{self.decimals}f} %"

    def __call__(self, done, total) -> None:
        stream = sys.stderr if self.stream is None else self.stream
        if bool(getattr(stream, "isatty", lambda: False)()):
            stream.write("\r" + self._text(done, total))
            if done >= total:
                stream.write("\n")
            stream.flush()
        elif self.every is not None:
            step = int(100 * done / total) // self.every
            if step > self._last:
                self._last = step
                stream.write(self._text(done, total) + "\n")
                stream.flush()


def study_progress(progress, total: int, done: int = 0, stream=None) -> Progress:
    """The reporter of ``sweep(progress=...)``.

    Parameters
    ----------
    progress : bool or callable
        True: a :class:`ProgressBar` on ``stream``; a callable: a :class:`CallbackProgress`;
        False: a :class:`Progress` (nothing).
    total : int
        Runs of the study (those computed).
    done : int
        Runs already finished (resumed).
    stream : file, optional
        Default ``sys.stderr``.
    """
    if progress is True:
        return ProgressBar(total, done, stream=sys.stderr if stream is None else stream)
    if callable(progress):
        return CallbackProgress(progress, total, done)
    return Progress()
