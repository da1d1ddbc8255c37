"""Progress of a sweep on stderr: a rich bar on a terminal (cells done, runs/s, time left), else a
plain line every ``EVERY_S`` seconds."""

from __future__ import annotations

import sys
import time

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

EVERY_S = 5.0  # [s] between plain lines


class SweepProgress:
    """``update(cells_done, runs_done)`` as units finish; a context manager around the sweep."""

    def __init__(self, name: str, cells: int, stream=None):
        self.name, self.cells = name, cells
        self.stream = sys.stderr if stream is None else stream
        self.t0 = time.perf_counter()
        self._last_line = self.t0
        self._done, self._runs = 0, 0
        self._bar = None
        if self.stream.isatty():
            self._bar = Progress(TextColumn(f"sweep {name}"), BarColumn(), MofNCompleteColumn(), TextColumn("cells"),
                                 TextColumn("{task.fields[rate]:.1f} runs/s"), TimeRemainingColumn(),
                                 console=Console(file=self.stream), transient=False)
            self._task = self._bar.add_task("sweep", total=cells, rate=0.0)

    def __enter__(self):
        if self._bar is not None:
            self._bar.start()
        return self

    def __exit__(self, *exc):
        if self._bar is not None:
            self._bar.stop()
        return False

    def start_from(self, cells_done: int) -> None:
        """Cells finished before this session (a resumed sweep); not counted in the rate."""
        self._done = self._base = cells_done
        if self._bar is not None:
            self._bar.update(self._task, completed=cells_done)

    _base = 0

    def waiting(self, message: str) -> None:
        """Nothing can progress (a cluster without workers): say so, at most every ``EVERY_S`` seconds."""
        now = time.perf_counter()
        if not self._waiting or now - self._last_line >= EVERY_S:
            self._waiting, self._last_line = True, now
            text = f"sweep {self.name}: {self._done}/{self.cells} cells; {message}"
            if self._bar is not None:
                self._bar.console.print(text)
            else:
                print(text, file=self.stream, flush=True)

    _waiting = False  # said that nothing progresses, since the last cell finished

    def update(self, cells_done: int, runs_done: int) -> None:
        self._done, self._runs, self._waiting = cells_done, runs_done, False
        now = time.perf_counter()
        rate = runs_done / max(now - self.t0, 1e-9)
        if self._bar is not None:
            self._bar.update(self._task, completed=cells_done, rate=rate)
            return
        if now - self._last_line >= EVERY_S or cells_done == self.cells:
            self._last_line = now
            fresh = cells_done - self._base
            left = (self.cells - cells_done) * (now - self.t0) / fresh if fresh else float("nan")
            print(f"sweep {self.name}: {cells_done}/{self.cells} cells, {rate:.1f} runs/s, "
                  f"about {left:.0f} s left", file=self.stream, flush=True)
