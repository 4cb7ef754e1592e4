"""The runs of a sweep and their chunks, made only when a worker asks for them.

:class:`Runs` holds the values of each varied parameter (a grid or zipped lists) and makes
the values of runs ``start..stop`` on demand, so that a sweep of ten million runs holds no
array of ten million values. :func:`plan` splits the runs into chunks whose step history
fits their share of :data:`derivation.limits.MEMORY_MB`, and :class:`Tasks` is the
sequence of chunk tasks for :func:`derivation.simulation.pool.iter_tasks`.

>>> import numpy as np
>>> runs = Runs(("a", "b"), (np.array([1.0, 2.0]), np.array([10.0, 20.0, 30.0])), "grid")
>>> len(runs), [v.tolist() for v in runs.values(2, 5)]
(6, [[1.0, 2.0, 2.0], [30.0, 10.0, 20.0]])
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass

import numpy as np

from .. import limits

__all__ = ["Runs", "Tasks", "plan", "chunk_plan", "CHUNK_SIZE", "MIN_CHUNK"]

#: most runs per chunk handed to the executor (a chunk is integrated as one batch)
CHUNK_SIZE = 2500
#: fewest runs per chunk worth a worker process
MIN_CHUNK = 250
#: bytes of the step history per run and iteration of the batch integrator (time, 3
#: states and their derivatives, 7 signals; the list and the stacked arrays)
HISTORY_BYTES = 256
#: iterations a hard run takes (a descent held at the overrun takes ~3.5 per simulated s),
#: and the most a chunk may take
ITERATIONS_BASE, ITERATIONS_PER_S, MAX_ITERATIONS = 500, 5, 100_000
#: the share of the memory limit for the table of an in-memory sweep (the chunks in flight
#: get the rest)
TABLE_SHARE = 0.5


@dataclass(frozen=True)
class Runs:
    """The runs of a sweep: ``axes[j]`` are the values of parameter ``names[j]``; in
    ``mode='grid'`` every combination (the first name varies slowest), in ``'zip'`` the
    i-th values together."""

    names: tuple
    axes: tuple
    mode: str

    def __len__(self) -> int:
        if self.mode == "zip":
            return len(self.axes[0])
        return math.prod(len(a) for a in self.axes)

    def values(self, start: int, stop: int) -> list:
        """The values of runs ``start..stop``: one array per name."""
        if self.mode == "zip":
            return [a[start:stop] for a in self.axes]
        index = np.unravel_index(np.arange(start, stop), [len(a) for a in self.axes])
        return [a[i] for a, i in zip(self.axes, index, strict=True)]

    def digest(self) -> str:
        """A SHA-256 of the names, the mode and every value (which runs these are)."""
        h = hashlib.sha256(repr((self.names, self.mode)).encode())
        for a in self.axes:
            h.update(np.ascontiguousarray(a).tobytes())
        return h.hexdigest()


@dataclass(frozen=True)
class Tasks:
    """The chunk tasks ``(params, names, values, t_end, max_iterations)`` of ``runs``,
    chunk ``i`` holding runs ``bounds[i]..bounds[i+1]``; made when indexed."""

    params: object
    runs: Runs
    bounds: np.ndarray
    t_end: float
    max_iterations: int

    def __len__(self) -> int:
        return len(self.bounds) - 1

    def __getitem__(self, i: int) -> tuple:
        values = self.runs.values(int(self.bounds[i]), int(self.bounds[i + 1]))
        return self.params, self.runs.names, values, self.t_end, self.max_iterations

    def size(self, i: int) -> int:
        """The runs of chunk ``i``."""
        return int(self.bounds[i + 1] - self.bounds[i])


def plan(params, runs: Runs, t_end: float, slots: int, chunk_size: int = CHUNK_SIZE) -> Tasks:
    """The chunk tasks of ``runs`` for ``slots`` tasks at a time: chunks of at most
    ``chunk_size`` runs (see :func:`chunk_plan`), and at least one per slot where each
    gets :data:`MIN_CHUNK` runs."""
    n = len(runs)
    size, max_iterations = chunk_plan(t_end, slots, chunk_size)
    count = -(-n // size)
    if slots > 1:
        count = max(count, min(slots, n // MIN_CHUNK))
    bounds = np.linspace(0, n, max(count, 1) + 1).round().astype(np.int64)
    return Tasks(params, runs, bounds, float(t_end), max_iterations)


def chunk_plan(t_end: float, workers: int, chunk_size: int = CHUNK_SIZE) -> tuple:
    """``(runs per chunk, iterations per chunk)`` so that the step history of the chunks
    in flight stays within their share of :data:`derivation.limits.MEMORY_MB` (half of
    it, over ``workers``), with room for the iterations of a hard run to ``t_end``."""
    share = (1 - TABLE_SHARE) * limits.MEMORY_MB.value * 2**20 / workers
    iterations = ITERATIONS_BASE + ITERATIONS_PER_S * t_end
    size = max(1, min(chunk_size, int(share // (iterations * HISTORY_BYTES))))
    return size, int(min(MAX_ITERATIONS, max(iterations, share // (size * HISTORY_BYTES))))
