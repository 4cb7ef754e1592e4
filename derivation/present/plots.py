"""Figures of a start-up: the paper's Fig. 4 (whole run) and Fig. 5 (detail)."""

from __future__ import annotations

__all__ = ["startup_figure", "update_startup_figure", "power_flow_figure"]


def startup_figure(res, detail_s: float | None = 10.0, fig=None):
    """Torques (top) and speeds (bottom) over time, whole run (left) and detail (right).

    Parameters
    ----------
    res : derivation.simulation.Results
    detail_s : float or None
        Length of the detail window from t = 0 (the paper's Fig. 5), s; None draws the
        whole run only (one column).
    fig : matplotlib Figure, optional
        Drawn into (cleared first); a new one otherwise.

    Each line's ``gid`` is the name of its signal, so :func:`update_startup_figure` can
    put a new run into the same figure.
    """
    import matplotlib.pyplot as plt

    if fig is None:
        fig = plt.figure(figsize=(11, 6.5), layout="constrained")
    else:
        fig.clear()
    s, t = res.signals, res.t
    windows = (t[-1],) if detail_s is None else (t[-1], min(detail_s, t[-1]))
    axes = fig.subplots(2, len(windows), sharex="col", squeeze=False)
    for col, t_max in enumerate(windows):
        top, bottom = axes[0, col], axes[1, col]
        top.plot(t, s["M_e_Nm"], label="$M_e$", gid="M_e_Nm")
        top.plot(t, s["M_p_Nm"], label="$M_p$", gid="M_p_Nm")
        top.plot(t, s["M_t_Nm"], label="$M_t$", gid="M_t_Nm")
        top.plot(t, s["M_r_Nm"], ":", label="$M_r$", gid="M_r_Nm")
        top.set_ylabel("torque (N m)")
        bottom.plot(t, s["n_p_rpm"], label="$n_p$", gid="n_p_rpm")
        bottom.plot(t, s["n_t_rpm"], label="$n_t$", gid="n_t_rpm")
        bottom.set_ylabel("speed (rpm)")
        speed = bottom.twinx()
        speed.plot(t, s["v_kmh"], "k--", label="$v$", gid="v_kmh")
        speed.set_ylabel("v (km/h)")
        bottom.set_xlabel("t (s)")
        bottom.set_xlim(0, t_max)
        top.grid(alpha=0.3)
        bottom.grid(alpha=0.3)
        top.set_title("start-up (Fig. 4)" if col == 0 else f"first {t_max:g} s (Fig. 5)")
        top.legend(loc="upper right")
        lines = bottom.get_lines() + speed.get_lines()
        bottom.legend(lines, [ln.get_label() for ln in lines], loc="lower right")
    return fig


def update_startup_figure(fig, res):
    """Put the signals of ``res`` into the lines of a :func:`startup_figure` (found by their
    ``gid``) and rescale the torque and speed axes; the time axes and everything else stay,
    so an interactive redraw costs no new axes."""
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_gid() in res.signals:
                line.set_data(res.t, res.signals[line.get_gid()])
        ax.relim()
        ax.autoscale_view(scalex=False)
    return fig


def power_flow_figure(res, fig=None):
    """Where the engine's power goes: converter loss, viscous losses, resistance, E_K."""
    import matplotlib.pyplot as plt
    import numpy as np

    if fig is None:
        fig, ax = plt.subplots(figsize=(9, 4.5), layout="constrained")
    else:
        fig.clear()
        ax = fig.subplots()
    s, t = res.signals, res.t
    dEK = np.gradient(s["E_K_J"], t)
    parts = [("converter loss", s["P_conv_loss_W"]), ("viscous b_1, b_2", s["P_diss_W"]),
             ("resistance F_r v", s["P_r_W"]),
             ("into kinetic energy dE_K/dt", dEK)]
    ax.stackplot(t, *[p / 1e3 for _, p in parts], labels=[n for n, _ in parts], alpha=0.8)
    ax.plot(t, s["P_e_W"] / 1e3, "k", lw=1.5, label="engine power M_e omega_1")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("power (kW)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")  # off the areas
    ax.grid(alpha=0.3)
    return fig
