"""A simulated start-up: its samples, signals, work integral, status and metrics."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..status import Status
from .files import atomic_write
from .metrics import EQUILIBRIUM_TOLERANCE, startup_metrics

__all__ = ["Results", "CSV_COLUMNS", "write_csv", "write_parquet", "json_safe"]

#: columns of ``dhmu simulate --csv`` after the time and the states
CSV_SIGNALS = ("n_p_rpm", "n_t_rpm", "v_kmh", "lambda", "M_e_Nm", "M_p_Nm", "M_t_Nm",
               "M_r_Nm")
#: columns of ``dhmu simulate --csv`` for the paper's model
CSV_COLUMNS = ("t_s", "theta_1", "theta_2", "theta_3", "theta_4", *CSV_SIGNALS)


def write_csv(path, header, rows) -> None:
    """A CSV file with the ``header`` line and the ``rows`` (floats as ``repr``), written
    whole or not at all (:func:`~derivation.simulation.files.atomic_write`)."""
    with atomic_write(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        writer.writerows([repr(float(x)) if isinstance(x, (float, np.floating)) else x
                          for x in row] for row in rows)


def write_parquet(path, data: dict) -> None:
    """A Parquet file of the columns ``data`` (name -> list), written whole or not at all;
    needs pyarrow."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    with atomic_write(path, "wb") as fh:
        pq.write_table(pa.table(data), fh)


def json_safe(value):
    """``value`` (dicts, lists, numbers, numpy values, strings) as strictly valid JSON data:
    every non-finite float as None (JSON has no NaN or Infinity), numpy values as Python's.

    >>> json_safe({"v": float("nan"), "w": [np.float32(2.5), np.inf], "n": np.int64(3)})
    {'v': None, 'w': [2.5, None], 'n': 3}
    """
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [json_safe(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass
class Results:
    """One simulated start-up.

    Attributes
    ----------
    params : the parameter set
    t : times (s), shape (N,)
    theta : the states (rad/s, rad), shape (n_state, N), in the order of ``state_names``
    signals : derived signals by name (see ``derivation.models.assemble.SIGNALS``)
    work : integral of P_loads - dissipation (J), shape (N,)
    status : a :class:`~derivation.status.Status`; message : what happened, in a sentence
    solver : method, rtol, atol, nfev, njev
    state_names, quantities : the state and what each holds (``"phi_1'"``)
    """

    params: object
    t: np.ndarray
    theta: np.ndarray
    signals: dict
    work: np.ndarray
    status: Status = Status.OK
    message: str = ""
    solver: dict = field(default_factory=dict)
    state_names: tuple = ("theta_1", "theta_2", "theta_3", "theta_4")
    quantities: tuple = ("phi_1'", "phi_1", "phi_2'", "phi_2")

    def state(self, name: str) -> np.ndarray:
        """The samples of one state by quantity (``"phi_1'"``) or state name."""
        names = list(self.state_names)
        i = names.index(name) if name in names else list(self.quantities).index(name)
        return self.theta[i]

    @cached_property
    def metrics(self) -> dict:
        """Final speed, torque equilibrium time, tractive effort, adhesion, energy balance
        (see :func:`~derivation.simulation.metrics.startup_metrics`)."""
        m = startup_metrics(self.t, self.signals, self.work, self.params)
        return {name: value.item() for name, value in m.items()}

    def as_json(self) -> dict:
        """The summary of ``dhmu simulate --json``."""
        return {**json_safe(self.metrics), "status": str(self.status), "message": self.message,
                "equilibrium_definition": (
                    f"torque_equilibrium_time_s: first time after which |M_e - M_p - b_1 "
                    f"omega_1| and |M_t - M_r - b_2 omega_2| both stay <= "
                    f"{EQUILIBRIUM_TOLERANCE:g} M_max; engine_equilibrium_time_s: the engine "
                    "shaft alone (M_e = M_p + b_1 omega_1)"),
                "solver": self.solver, "parameters": self.params.as_dict()}

    def rows(self):
        """The CSV rows (without the header) of :data:`CSV_COLUMNS`."""
        cols = [self.t, *self.theta, *(self.signals[name] for name in CSV_SIGNALS)]
        yield from zip(*(np.broadcast_to(c, self.t.shape) for c in cols), strict=True)

    def to_csv(self, path) -> None:
        write_csv(path, ("t_s", *self.state_names, *CSV_SIGNALS), self.rows())
