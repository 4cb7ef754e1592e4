"""Gear shifts: a gearbox with several ratios and a shift schedule, as a hybrid system.

The paper simulates one gear and notes that "in the real operation of the DHMU, the
gear ratio is changed and the values of torques would decrease and the running speed
would be higher" (section 3). Here the derivation is reused per gear: i_g is an entry
of the generated model's parameter vector, so I_2red and M_r (eq. 15, 12) change with
it and nothing is derived twice. A shift is instantaneous; what is continuous at it
and the clutch loss it costs are derived in :mod:`derivation.models.gearbox`.

The schedule shifts up when the turbine speed reaches ``n_up_rpm`` and down when it
falls to ``n_down_rpm`` (hysteresis). It must not hunt: right after an upshift the
turbine runs at ``n_up_rpm i_new/i_old``, which must stay above ``n_down_rpm``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.gearbox import shift_state
from ..models.params import Params, initial_speeds
from ..models.validation import ParameterError, real_number
from ..simulation.hybrid import Guard, Mode, run_hybrid
from ..simulation.systems import dhmu_system
from .base import Scenario, ScenarioResult, axes, finish, finite, seconds

__all__ = ["GearBox", "VOITH_LIKE_4_SPEED", "gear_modes", "run_gears", "SCENARIO"]


@dataclass(frozen=True)
class GearBox:
    """Gearbox ratios (first gear first, strictly decreasing) and the shift schedule.

    Parameters
    ----------
    ratios : tuple of float
        i_g of each gear, > 0, strictly decreasing.
    n_up_rpm, n_down_rpm : float
        Turbine speeds of the up- and downshifts, 0 < n_down_rpm < n_up_rpm * min step.
    source : str
    """

    ratios: tuple
    n_up_rpm: float
    n_down_rpm: float
    source: str = ""

    def __post_init__(self):
        if isinstance(self.ratios, (str, bytes)) or not hasattr(self.ratios, "__len__") \
                or len(self.ratios) < 1:
            raise ParameterError("gearbox.ratios must be a non-empty list of numbers")
        ratios = tuple(real_number(f"gearbox.ratios[{i}]", r, low=0)
                       for i, r in enumerate(self.ratios))
        for i in range(1, len(ratios)):
            if not ratios[i] < ratios[i - 1]:
                raise ParameterError(f"gearbox.ratios must be strictly decreasing (first gear "
                                     f"first); ratios[{i}] = {ratios[i]!r} >= "
                                     f"ratios[{i - 1}] = {ratios[i - 1]!r}")
        up = real_number("gearbox.n_up_rpm", self.n_up_rpm, low=0, unit="rpm")
        step = min((b / a for a, b in zip(ratios[:-1], ratios[1:], strict=False)), default=1.0)
        down = real_number("gearbox.n_down_rpm", self.n_down_rpm, low=0, high=up * step,
                           high_open=True, unit="rpm")
        object.__setattr__(self, "ratios", ratios)
        object.__setattr__(self, "n_up_rpm", up)
        object.__setattr__(self, "n_down_rpm", down)

    @property
    def top(self) -> int:
        """The number of the top gear (gears count from 1)."""
        return len(self.ratios)

    def as_dict(self) -> dict:
        return {"ratios": list(self.ratios), "n_up_rpm": self.n_up_rpm,
                "n_down_rpm": self.n_down_rpm, "source": self.source}


#: ASSUMED: a 4-speed box behind the converter of a ZSSK 861-like unit (the `realistic`
#: set, i_d = 2.2): first gear = the set's i_g = 1.6 (chosen for adhesion), equal steps of
#: 0.75 to a top gear of 0.675 (about 150 km/h balancing speed with the set's Davis terms).
#: Up at 1250 rpm turbine speed (lambda ~ 0.8 with the loaded engine near 1600 rpm, where
#: the converter's efficiency falls off), down at 800 rpm (after an upshift the turbine
#: runs at 1250 * 0.75 = 938 rpm > 800: no hunting). Voith's rail transmissions have 3-4
#: speeds; the ratios of the 861's are not published (docs/assumptions.md).
VOITH_LIKE_4_SPEED = GearBox(
    ratios=(1.6, 1.2, 0.9, 0.675), n_up_rpm=1250.0, n_down_rpm=800.0,
    source="ASSUMED: 4 speeds, steps 0.75, shifts by turbine speed (see gear_shifts.py)")


def gear_modes(params: Params, box: GearBox, extra_guards=None) -> dict:
    """One mode per gear ('gear 1', ...), with the shift guards of the schedule.

    ``extra_guards(gear) -> tuple of Guard`` adds guards (e.g. the track's sections).
    """
    sysm = dhmu_system(params)
    modes = {}
    for k, ratio in enumerate(box.ratios, start=1):
        guards = []
        if k < box.top:
            guards.append(Guard(f"upshift {k}->{k + 1}", "n_t_rpm", box.n_up_rpm, +1,
                                _shifter(params, box, k, k + 1)))
        if k > 1:
            guards.append(Guard(f"downshift {k}->{k - 1}", "n_t_rpm", box.n_down_rpm, -1,
                                _shifter(params, box, k, k - 1)))
        if extra_guards is not None:
            guards += list(extra_guards(k))
        modes[f"gear {k}"] = Mode(f"gear {k}", sysm, sysm.parameters(params, i_g=ratio),
                                  tuple(guards))
    return modes


def _shifter(params, box, old, new):
    def jump(t, theta):
        return f"gear {new}", shift_state(params, box.ratios[old - 1], box.ratios[new - 1],
                                          theta)
    return jump


def run_gears(params: Params, box: GearBox, t_end: float, **options):
    """A run-up from the set's initial state in first gear, shifting by the schedule."""
    sysm = dhmu_system(params)
    theta0 = sysm.state_vector(initial_speeds(params.replace(i_g=box.ratios[0])))
    return run_hybrid(params, gear_modes(params, box), "gear 1", theta0, t_end, **options)


def run(scenario, params: Params, t_end: float) -> ScenarioResult:
    box = VOITH_LIKE_4_SPEED
    run = run_gears(params, box, t_end)
    log = [{**sw.as_dict(), "clutch_loss_J": -sw.energy_jump_J,
            "vehicle_speed_change_rel": sw.v_after_kmh / sw.v_before_kmh - 1}
           for sw in run.switches]
    losses = sum(entry["clutch_loss_J"] for entry in log)
    final_gear = int(run.mode[-1].split()[-1])
    extra = {"gearbox": box.as_dict(), "shifts": len(run.switches),
             "shift_times_s": [sw.t for sw in run.switches], "shift_log": log,
             "shift_losses_J": losses, "final_gear": final_gear,
             "time_to_100_kmh_s": finite(run.time_to(100.0)),
             "shift_model": "instantaneous clutch shift: generalized momentum conserved "
                            "along the new gear's motions, vehicle speed continuous up to the "
                            "turbine's momentum share, clutch loss by Carnot's theorem"}
    rows = [("gearbox ratios i_g", ", ".join(f"{r:g}" for r in box.ratios), box.source),
            ("shifts", f"{len(run.switches)}",
             "at " + ", ".join(f"{sw.t:.1f}" for sw in run.switches) + " s"),
            ("final gear", f"{final_gear}", ""),
            ("clutch losses at the shifts", f"{losses:.0f} J", "booked in the balance"),
            ("0-100 km/h", seconds(run.time_to(100.0)), "")]
    return ScenarioResult(scenario, run, {"gear shifts": run}, extra, rows)


def figure(res, fig=None):
    fig, (a, b) = axes(fig, 1, 2, (11, 4))
    run = res.run
    a.plot(run.t, run.signals["v_kmh"], label="$v$ (left axis)")
    for i, sw in enumerate(run.switches):
        a.axvline(sw.t, color="0.7", lw=0.8, zorder=0, label="gear shift" if i == 0 else None)
    finish(a, "t (s)", "v (km/h)", "run-up through the gears", legend=False)
    gear = np.array([int(m.split()[-1]) for m in run.mode])
    a2 = a.twinx()
    a2.step(run.t, gear, "k:", where="post", lw=1, label="gear (right axis)")
    a2.set_ylabel("gear")
    a2.set_yticks(range(1, gear.max() + 1))
    lines = [ln for ln in a.get_lines() + a2.get_lines() if not ln.get_label().startswith("_")]
    a.legend(lines, [ln.get_label() for ln in lines], loc="center right", fontsize="small")
    b.plot(run.t, run.signals["n_p_rpm"], label="$n_p$ (engine)")
    b.plot(run.t, run.signals["n_t_rpm"], label="$n_t$ (turbine)")
    box = res.extra["gearbox"]
    b.axhline(box["n_up_rpm"], color="C2", ls="--", lw=0.8, label="upshift speed")
    b.axhline(box["n_down_rpm"], color="C3", ls="--", lw=0.8, label="downshift speed")
    finish(b, "t (s)", "speed (rpm)", "the turbine speed jumps with the ratio")
    return fig


SCENARIO = Scenario("gear-shifts", "run-up from standstill through a 4-speed gearbox with "
                    "hysteresis shifts (hybrid, solver events)", "realistic", 240.0, run,
                    figure)
