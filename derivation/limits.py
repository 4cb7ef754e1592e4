"""The limits on one request, in one place: simulated time, memory, table and text sizes.

A request beyond a limit is refused before any work starts, with a
:class:`~derivation.errors.UserError` (exit status 2) that names the limit, its reason
and the environment variable that raises it (``DHMU_MAX_T_END_S=7200``). The
plausibility ranges of the parameters are written next to the parameters themselves
(:mod:`derivation.models.params`); the README's "Limits and safety" lists both.

>>> T_END_S.value, T_END_S.env
(3600.0, 'DHMU_MAX_T_END_S')
>>> check(T_END_S, 1e9, "--t-end")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
derivation.errors.UserError: --t-end = 1e+09 s is over the limit of 3600 s (...); set DHMU_MAX...
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

from .errors import UserError

__all__ = ["Limit", "LIMITS", "T_END_S", "MEMORY_MB", "TABLE_POINTS", "TEXT_CHARS",
           "EVALUATIONS", "PARAMS_FILE_KB", "RUNS", "JOBS", "GRADE_MEMORY_MB", "GRADE_CPU_S",
           "check", "check_memory"]


@dataclass(frozen=True)
class Limit:
    """A bound on one request: its default, unit and reason; ``DHMU_MAX_<NAME>`` raises it."""

    name: str
    default: float
    unit: str
    reason: str

    @property
    def env(self) -> str:
        """The environment variable that sets this limit."""
        return f"DHMU_MAX_{self.name.upper()}"

    @property
    def value(self) -> float:
        """The limit in force: the environment variable if set, else the default."""
        text = os.environ.get(self.env)
        if text is None or not text.strip():
            return float(self.default)
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0):
            raise UserError(f"{self.env} must be a finite number > 0 ({self.unit}); "
                            f"got {text!r}")
        return value


T_END_S = Limit("t_end_s", 3600, "s", "simulated time of one run: a start-up settles within "
                "minutes and the model has no route to drive; the work and the samples grow "
                "with it")
MEMORY_MB = Limit("memory_mb", 2048, "MiB", "estimated memory of one request: the samples "
                  "of a run, the rows of a sweep and the step history of each of its chunks")
TABLE_POINTS = Limit("table_points", 64, "points", "points of a converter table: each is one "
                     "more nested branch of the generated code (Python's parser stops at 200 "
                     "levels) and the code generation time grows faster than the points")
TEXT_CHARS = Limit("text_chars", 500, "characters", "a text field of a parameter file (it "
                   "is copied into the comments of exported code)")
EVALUATIONS = Limit("evaluations", 1e6, "evaluations", "of the right-hand side in one run "
                     "by a solve_ivp method: an explicit method on a stiff run takes millions "
                     "of tiny steps, about 12 s per million")
PARAMS_FILE_KB = Limit("params_file_kb", 1024, "KiB", "a parameter file is a few KiB; it is "
                       "read into memory whole")
RUNS = Limit("runs", 1e8, "runs", "of one sweep streamed to a file, which holds no rows in "
             "memory but takes hours on a few cores and some 16 GB of CSV")
JOBS = Limit("jobs", 64, "worker processes", "each worker is a process with its own memory; "
             "more workers than cores only add memory")

GRADE_MEMORY_MB = Limit("grade_memory_mb", 1024, "MiB", "address space a worker process may "
                        "add while it checks one student's answer file (a check takes tens "
                        "of MiB; the parser's limits keep every formula small)")
GRADE_CPU_S = Limit("grade_cpu_s", 20, "s", "CPU time for one student's answer file, beyond "
                    "its wall-clock budget: a check stuck where that budget cannot stop it "
                    "ends its worker")

#: every limit, by name
LIMITS = {limit.name: limit for limit in (T_END_S, MEMORY_MB, TABLE_POINTS, TEXT_CHARS,
                                               EVALUATIONS, PARAMS_FILE_KB, RUNS, JOBS,
                                               GRADE_MEMORY_MB, GRADE_CPU_S)}


def check(limit: Limit, value: float, what: str) -> None:
    """Refuse ``value`` of the input ``what`` if it is over ``limit``."""
    bound = limit.value
    if value > bound:
        raise UserError(f"{what} = {value:g} {limit.unit} is over the limit of {bound:g} "
                        f"{limit.unit} ({limit.reason}); set {limit.env} to raise it")


def check_memory(n_bytes: float, what: str) -> None:
    """Refuse a request whose estimated memory ``n_bytes`` is over :data:`MEMORY_MB`."""
    bound = MEMORY_MB.value
    mib = n_bytes / 2**20
    if mib > bound:
        raise UserError(f"{what} would need about {_size(n_bytes)} of memory, over the limit of "
                        f"{bound:g} MiB ({MEMORY_MB.reason}); set {MEMORY_MB.env} to raise it")


def _size(n_bytes: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes / 2**10:.3g} KiB"
