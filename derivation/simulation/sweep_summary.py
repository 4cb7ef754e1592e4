"""What a sweep gave, in a few numbers: the runs by status and the range of each metric.

A :class:`SweepSummary` is made from the rows as they come (chunk by chunk, so a sweep
streamed to a file never holds them), merged over chunks, and kept beside each chunk of a
resumable sweep as JSON.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..status import Status

__all__ = ["SweepSummary"]

#: the metrics whose range the summary gives, with their units
RANGES = (("final_speed_kmh", "km/h"), ("torque_equilibrium_time_s", "s"),
          ("max_tractive_effort_kN", "kN"))


@dataclass
class SweepSummary:
    """The runs by status, ``adhesion_ok`` among the ok runs, and the range (min, max) of
    each varied parameter (all runs) and each metric of :data:`RANGES` (ok runs)."""

    varied: tuple
    statuses: dict = field(default_factory=dict)
    adhesion_ok: int = 0
    ranges: dict = field(default_factory=dict)

    @classmethod
    def of(cls, table) -> SweepSummary:
        """The summary of a :class:`~.sweeps.SweepTable`."""
        return cls.of_part(table.varied, table.data)

    @classmethod
    def of_part(cls, varied: tuple, part: dict) -> SweepSummary:
        """The summary of the rows ``part`` (column name -> list) of a sweep of ``varied``."""
        summary = cls(tuple(varied))
        summary.add(part)
        return summary

    @property
    def runs(self) -> int:
        return sum(self.statuses.values())

    def count(self, status) -> int:
        """How many runs ended with ``status`` (a Status or its word)."""
        return self.statuses.get(str(status), 0)

    def add(self, part: dict) -> None:
        """Count the rows of ``part`` (column name -> list)."""
        ok = [s == str(Status.OK) for s in part["status"]]
        for s in part["status"]:
            self.statuses[s] = self.statuses.get(s, 0) + 1
        self.adhesion_ok += sum(bool(a) for a, k in zip(part["adhesion_ok"], ok, strict=True)
                                if k)
        for name in self.varied:
            self._extend(name, part[name])
        for name, _ in RANGES:
            self._extend(name, [v for v, k in zip(part[name], ok, strict=True) if k])

    def merge(self, other: SweepSummary) -> None:
        """Add the runs of ``other`` (another chunk of the same sweep)."""
        for s, n in other.statuses.items():
            self.statuses[s] = self.statuses.get(s, 0) + n
        self.adhesion_ok += other.adhesion_ok
        for name, (low, high) in other.ranges.items():
            self._extend(name, [low, high])

    def _extend(self, name: str, values) -> None:
        finite = [float(v) for v in values if math.isfinite(v)]
        if finite:
            low, high = self.ranges.get(name, (math.inf, -math.inf))
            self.ranges[name] = (min(low, *finite), max(high, *finite))

    def to_json(self) -> dict:
        return {"varied": list(self.varied), "statuses": self.statuses,
                "adhesion_ok": self.adhesion_ok,
                "ranges": {k: list(v) for k, v in self.ranges.items()}}

    @classmethod
    def from_json(cls, data: dict) -> SweepSummary:
        return cls(tuple(data["varied"]), dict(data["statuses"]), int(data["adhesion_ok"]),
                   {k: tuple(v) for k, v in data["ranges"].items()})

    def text(self, label: str, seconds: float) -> str:
        """A few lines: the runs, how many ended how, and the range of each metric."""
        varied = ", ".join(f"{n} {self.ranges[n][0]:g}..{self.ranges[n][1]:g}"
                           for n in self.varied if n in self.ranges)
        counts = ", ".join(f"{self.count(s)} {s}" for s in Status
                           if s in (Status.OK, Status.STALLED) or self.count(s))
        lines = [f"{self.runs} start-ups of '{label}' ({varied}) in {seconds:.2f} s: "
                 f"{counts}"]
        for name, unit in RANGES:
            if name in self.ranges:
                low, high = self.ranges[name]
                lines.append(f"  {name:<26} {low:10.3f} .. {high:10.3f} {unit}")
        lines.append(f"  {'adhesion_ok':<26} {self.adhesion_ok} of {self.count(Status.OK)} "
                     "runs")
        return "\n".join(lines)
