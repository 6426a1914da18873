"""A one-line progress bar for a terminal (stderr), no dependencies."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class ProgressBar:
    """``label [#####.....] 3/10  12 s elapsed, ~28 s left``, redrawn in place.

    Call it with (done, total) after each trial (it is a :data:`runner.Progress`); call
    :meth:`close` to end the line.

    Args:
        label: Text before the bar.
        stream: Where to draw (default stderr).
        width: Bar width in characters.
    """

    def __init__(self, label: str, stream: TextIO | None = None, width: int = 30) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.t0 = time.perf_counter()
        self._drawn = False
        self._first = 0

    def __call__(self, done: int, total: int) -> None:
        """Redraw for ``done`` of ``total`` trials."""
        elapsed = time.perf_counter() - self.t0
        frac = done / total if total else 1.0
        fill = int(round(self.width * frac))
        ran = done - self._first
        left = f", ~{_fmt_s(elapsed / ran * (total - done))} left" if ran > 0 and done < total else ""
        line = (
            f"\r{self.label} [{'#' * fill}{'.' * (self.width - fill)}] {done}/{total}  "
            f"{_fmt_s(elapsed)} elapsed{left}"
        )
        self.stream.write(line.ljust(90))
        self.stream.flush()
        self._drawn = True

    def start(self, total: int, done: int = 0) -> None:
        """Draw the bar with ``done`` trials finished before this run (a resumed run)."""
        self._first = done
        self.t0 = time.perf_counter()
        self(done, total)

    def close(self) -> None:
        """Finish the line."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()


def _fmt_s(s: float) -> str:
    if s < 120:
        return f"{s:.0f} s"
    return f"{int(s // 60)} min {int(s % 60):02d} s"
