"""Progress of a sweep: a tqdm bar on a terminal, a line every few seconds in a log.

``progress=None`` (a library call): a bar on a terminal outside CI, else nothing;
``True`` (the command line): a bar on a terminal, else a line on stderr every
:data:`EVERY_S` seconds with the runs done, the rate and the time left; ``False``:
nothing.
"""

from __future__ import annotations

import os
import sys
import time

__all__ = ["show_progress", "EVERY_S"]

#: s between two progress lines where stderr is no terminal
EVERY_S = 10.0


def show_progress(total: int, progress: bool | None, done: int = 0):
    """An object with ``update(runs)`` and ``close()`` for a sweep of ``total`` runs of
    which ``done`` are done already (resumed)."""
    terminal = sys.stderr.isatty() and not os.environ.get("CI")
    if progress is False or (progress is None and not terminal):
        return _Silent()
    if terminal:
        from tqdm import tqdm

        return tqdm(total=total, initial=done, unit="run", delay=1.0, file=sys.stderr)
    return _Lines(total, done)


class _Silent:
    def update(self, runs: int) -> None:
        pass

    def close(self) -> None:
        pass


class _Lines:
    """``dhmu sweep: 12000 of 100000 runs (12 %), 2100 runs/s, about 42 s left``."""

    def __init__(self, total: int, done: int):
        self.total, self.done, self.start_done = total, done, done
        self.start = self.last = time.monotonic()

    def update(self, runs: int) -> None:
        self.done += runs
        now = time.monotonic()
        if now - self.last >= EVERY_S and self.done < self.total:
            self.last = now
            rate = (self.done - self.start_done) / max(now - self.start, 1e-9)
            print(f"dhmu sweep: {self.done} of {self.total} runs "
                  f"({100 * self.done / self.total:.0f} %), {rate:.0f} runs/s, about "
                  f"{_duration((self.total - self.done) / max(rate, 1e-9))} left",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        pass


def _duration(seconds: float) -> str:
    """``42 s``, ``7 min``, ``3.2 h``."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"
