"""Many start-ups at once: simulate_batch and sweep() against simulate() (LSODA), grid and
zip semantics, the executor path, stalled runs, `dhmu sweep` input and CSV."""

import csv
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from derivation.cli import main
from derivation.cli.sweep import parse_vary
from derivation.models.params import ParameterError, load_params
from derivation.simulation import simulate
from derivation.simulation.batch import simulate_batch
from derivation.simulation.sweeps import METRIC_COLUMNS, sweep, sweep_values

PAPER = load_params("paper")


def reference(params, t_end=60.0, **change):
    """Results.metrics, status and message of simulate() (LSODA) for one changed set."""
    res = simulate(params.replace(**change), t_end=t_end)
    return res.metrics, res.status, res.message


def same_rows(a, b) -> bool:
    """Equal rows, NaN equal to NaN (a run that has not settled)."""
    def key(row):
        return {k: "nan" if isinstance(v, float) and math.isnan(v) else v
                for k, v in row.items()}
    return [key(r) for r in a] == [key(r) for r in b]


# -- simulate_batch ----------------------------------------------------------------------------


def test_batch_metrics_match_simulate_per_run():
    """Final speed, equilibrium time, peak effort, adhesion, end time vs LSODA (simulate())."""
    changes = {"i_g": np.array([2.2, 3.4159, 4.7, 3.0]), "m_t": np.array([68e3, 68e3, 50e3,
                                                                            90e3])}
    m = simulate_batch(PAPER, changes)
    for i in range(4):
        ref, status, _ = reference(PAPER, i_g=float(changes["i_g"][i]),
                                   m_t=float(changes["m_t"][i]))
        assert status == "ok" and m["status"][i] == 0
        assert abs(m["final_speed_kmh"][i] - ref["final_speed_kmh"]) < 1e-3
        assert abs(m["torque_equilibrium_time_s"][i] - ref["torque_equilibrium_time_s"]) <= 0.061
        assert m["max_tractive_effort_kN"][i] == pytest.approx(ref["max_tractive_effort_kN"],
                                                               rel=2e-4)
        assert m["max_tractive_effort_time_s"][i] == pytest.approx(
            ref["max_tractive_effort_time_s"], abs=0.021)
        assert m["adhesion_ok"][i] == ref["adhesion_ok"]
        assert m["energy_balance_rel_error"][i] < 2e-3
        assert m["t_end_s"][i] == 60.0


def test_runs_still_moving_at_the_end_are_refined_until_they_agree():
    """Not settled by 60 % of t_end: the realistic set (still accelerating late in the run);
    simulate() agrees. Downhill start-ups whose converter overruns settle (the overrun law
    feeds no oscillation back) and agree as well; at -30 per mille the engine sits on the
    governor's corner and only the energy balance shows the loose run is off."""
    realistic = load_params("realistic")
    m = simulate_batch(realistic, {"i_g": np.array([2.0, realistic.i_g])})
    for i, i_g in enumerate((2.0, realistic.i_g)):
        ref, _, _ = reference(realistic, i_g=i_g)
        assert not ref["torque_equilibrium_time_s"] <= 0.6 * 60.0  # NaN: never settled
        assert abs(m["final_speed_kmh"][i] - ref["final_speed_kmh"]) < 1e-3
    grades = (-18.846, -25.0, -30.0)
    downhill = simulate_batch(PAPER, {"gradient_permille": np.array(grades)})
    for i, grade in enumerate(grades):
        ref, _, _ = reference(PAPER, gradient_permille=grade)
        assert abs(downhill["final_speed_kmh"][i] - ref["final_speed_kmh"]) < 1e-3


# -- sweep() ----------------------------------------------------------------------------------
def test_grid_and_zip_semantics():
    vary = {"i_g": [3.0, 4.0], "K": [18.4, 20.0, 22.0]}
    grid = sweep(PAPER, vary, mode="grid", t_end=5.0, jobs=1)
    assert [(r["i_g"], r["K"]) for r in grid.rows] == [
        (3.0, 18.4), (3.0, 20.0), (3.0, 22.0), (4.0, 18.4), (4.0, 20.0), (4.0, 22.0)]
    zipped = sweep(PAPER, {"i_g": [3.0, 4.0], "K": [18.4, 22.0]}, mode="zip", t_end=5.0,
                   jobs=1)
    assert [(r["i_g"], r["K"]) for r in zipped.rows] == [(3.0, 18.4), (4.0, 22.0)]
    # the same run in both tables has the same numbers
    assert same_rows(zipped.rows[1:], grid.rows[5:])
    assert grid.columns == ("i_g", "K", *METRIC_COLUMNS)
    with pytest.raises(ParameterError, match="equal length"):
        sweep(PAPER, vary, mode="zip", jobs=1)
    with pytest.raises(ValueError, match="mode"):
        sweep(PAPER, vary, mode="cross", jobs=1)


def test_sweep_rows_match_simulate():
    table = sweep("paper", {"i_g": [2.5, 3.4159], "f": [0.015, 0.004]}, jobs=1)
    for row in table.rows:
        ref, status, message = reference(PAPER, i_g=row["i_g"], f=row["f"])
        assert (row["status"], row["message"]) == (status, message)
        assert abs(row["final_speed_kmh"] - ref["final_speed_kmh"]) < 1e-3
        assert abs(row["torque_equilibrium_time_s"] - ref["torque_equilibrium_time_s"]) <= 0.061
        assert row["max_tractive_effort_kN"] == pytest.approx(ref["max_tractive_effort_kN"],
                                                              rel=2e-4)
        assert row["adhesion_ok"] == ref["adhesion_ok"]
    paper = table.rows[2]  # i_g = 3.4159, f = 0.015: the calibrated start-up of the paper
    assert abs(paper["final_speed_kmh"] - 26.64) < 0.05


def test_executor_path_with_a_process_pool():
    vary = {"i_g": np.linspace(2.5, 4.5, 6)}
    alone = sweep(PAPER, vary, t_end=20.0, jobs=1)
    with ProcessPoolExecutor(max_workers=2) as pool:
        spread = sweep(PAPER, vary, t_end=20.0, executor=pool, chunk_size=2)
    assert same_rows(spread.rows, alone.rows)
    two_jobs = sweep(PAPER, vary, t_end=20.0, jobs=2, chunk_size=3)
    assert same_rows(two_jobs.rows, alone.rows)


def test_stalled_runs_are_reported_per_row_and_the_others_returned():
    table = sweep(PAPER, {"K": [18.4, 60.0, 200.0]}, t_end=30.0, jobs=1)
    status = [row["status"] for row in table.rows]
    assert status[0] == "ok" and status[2] == "stalled"
    for row in table.rows:
        ref, ref_status, ref_message = reference(PAPER, 30.0, K=row["K"])
        assert row["status"] == ref_status
        assert row["message"].split(":")[0] == ref_message.split(":")[0]  # "... at t = x s"
        if ref_status == "stalled":
            assert "engine stalled" in row["message"]
            assert math.isnan(row["torque_equilibrium_time_s"])
            assert abs(row["final_speed_kmh"] - ref["final_speed_kmh"]) < 1e-3
            assert np.isfinite(row["max_tractive_effort_kN"])
    assert abs(table.rows[0]["final_speed_kmh"] - 26.6) < 0.1


def test_progress_bar_only_on_a_terminal_outside_ci(monkeypatch):
    from derivation.simulation import progress

    monkeypatch.setattr("sys.stderr.isatty", lambda: True, raising=False)
    monkeypatch.setenv("CI", "true")
    assert isinstance(progress.show_progress(10, None), progress._Silent)
    monkeypatch.delenv("CI")
    bar = progress.show_progress(10, None)
    assert not isinstance(bar, progress._Silent) and bar.delay == 1.0  # tqdm, after 1 s
    bar.close()
    assert isinstance(progress.show_progress(10, False), progress._Silent)  # --quiet


def test_progress_in_a_log_is_a_line_with_the_rate_and_the_time_left(monkeypatch, capsys):
    from derivation.simulation import progress

    monkeypatch.setattr("sys.stderr.isatty", lambda: False, raising=False)
    assert isinstance(progress.show_progress(10, None), progress._Silent)  # a library call
    clock = iter([0.0, 5.0, 20.0, 29.0])
    monkeypatch.setattr(progress.time, "monotonic", lambda: next(clock))
    lines = progress.show_progress(100_000, True, done=10_000)  # 10000 resumed
    lines.update(2_000)  # at 5 s: too early for a line
    lines.update(18_000)  # at 20 s: 20000 runs in 20 s
    lines.update(5_000)  # at 29 s: within 10 s of the last line
    err = capsys.readouterr().err
    assert err == ("dhmu sweep: 30000 of 100000 runs (30 %), 1000 runs/s, about 70 s "
                   "left\n")


@pytest.mark.parametrize(("vary", "match"), [
    ({"foo": [1.0]}, "unknown parameter 'foo'"),
    ({"i_g": []}, "i_g needs at least one value"),
    ({"i_g": ["3"]}, "i_g needs real numbers"),
    ({"i_g": [True, 3.0]}, "i_g needs real numbers"),
    ({"i_g": 3.0}, "i_g needs a list of numbers"),
    ({"i_g": [3.0, math.nan]}, "i_g needs finite numbers"),
    ({"i_g": [3.0, -1.0]}, "i_g must be"),
    ({"driven_axles": [1, 2.5]}, "driven_axles needs integers"),
    ({"n_idle_rpm": [500.0, 350.0]}, "n_idle_rpm must be > n_min_rpm"),
    ({}, "non-empty dict"),
])
def test_bad_vary_is_refused_with_the_parameter_named(vary, match):
    with pytest.raises(ParameterError, match=match):
        sweep_values(PAPER, vary)


# -- dhmu sweep -------------------------------------------------------------------------------
def test_parse_vary_is_numpy_linspace_and_start_above_stop_is_fine():
    vary = parse_vary(["i_g=5:2:4", "K=18:18:1"])
    np.testing.assert_array_equal(vary["i_g"], [5.0, 4.0, 3.0, 2.0])
    np.testing.assert_array_equal(vary["K"], [18.0])


@pytest.mark.parametrize(("text", "match"), [
    ("foo=1:2:3", "unknown parameter 'foo'"),
    ("i_g=2:5:0", "COUNT must be an integer >= 1"),
    ("i_g=2:5:-3", "COUNT must be an integer >= 1"),
    ("i_g=2:5:2.5", "COUNT must be an integer >= 1"),
    ("i_g=2:5", "NAME=START:STOP:COUNT"),
    ("i_g", "NAME=START:STOP:COUNT"),
    ("i_g=two:5:3", "START must be a finite number"),
    ("i_g=2:inf:3", "STOP must be a finite number"),
])
def test_bad_vary_text(text, match, capsys):
    with pytest.raises(ParameterError, match=match):
        parse_vary([text])
    assert main(["sweep", "--vary", text, "--quiet"]) == 2
    assert "dhmu sweep: error:" in capsys.readouterr().err


def test_cli_csv_columns_and_rows(tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    assert main(["sweep", "--params", "paper", "--vary", "i_g=4:3:3", "--t-end", "30",
                 "--csv", str(out), "--jobs", "1"]) == 0
    assert "3 start-ups of 'paper'" in capsys.readouterr().out
    with open(out, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:5] == ["i_g", "final_speed_kmh", "torque_equilibrium_time_s",
                           "max_tractive_effort_kN", "adhesion_ok"]
    assert [float(r[0]) for r in rows[1:]] == [4.0, 3.5, 3.0]
    assert [r[rows[0].index("status")] for r in rows[1:]] == ["ok"] * 3
    speeds = [float(r[1]) for r in rows[1:]]
    assert speeds == sorted(speeds)  # a shorter gear: faster
    assert rows[1][4] in ("True", "False")


def test_cli_plot_one_and_two_parameters(tmp_path):
    line, heat = tmp_path / "line.png", tmp_path / "heat.png"
    assert main(["sweep", "--vary", "i_g=3:4:3", "--t-end", "10", "--plot", str(line),
                 "--jobs", "1", "--quiet"]) == 0
    assert main(["sweep", "--vary", "i_g=3:4:2", "--vary", "K=17:20:2", "--t-end", "10",
                 "--plot", str(heat), "--jobs", "1", "--quiet"]) == 0
    assert line.stat().st_size > 10_000 and heat.stat().st_size > 10_000


# -- outcomes per row, memory bounds -----------------------------------------------------------
def test_each_row_says_what_became_of_its_run(capsys):
    """The same statuses as simulate() per run: rolled back on 400 per mille, standing on
    f = 0.45, ok otherwise; the summary counts them; none failed: exit 0."""
    vary = {"f": [0.015, 0.45], "gradient_permille": [0.0, 400.0]}
    table = sweep(PAPER, vary, jobs=1)
    got = [(row["f"], row["gradient_permille"], row["status"]) for row in table.rows]
    for f, grade, status in got:
        assert status == simulate(PAPER.replace(f=f, gradient_permille=grade)).status
    assert [s for *_, s in got] == ["ok", "rolled_back", "not_moving", "not_moving"]
    assert table.rows[1]["message"].startswith("the vehicle rolls backwards: -41.")
    assert main(["sweep", "--vary", "f=0.015:0.45:2", "--vary", "gradient_permille=0:400:2",
                 "--jobs", "1"]) == 0
    assert "4 start-ups of 'paper' (f 0.015..0.45, gradient_permille 0..400) in" in \
        capsys.readouterr().out
    from derivation.simulation.sweep_summary import SweepSummary

    assert SweepSummary.of(table).text("paper", 1.0).splitlines()[0].endswith(
        ": 1 ok, 0 stalled, 1 rolled_back, 2 not_moving")


@pytest.mark.parametrize(("t_end", "workers"), [(60.0, 2), (3600.0, 2), (600.0, 1)])
def test_the_step_history_of_the_chunks_in_flight_fits_their_share(t_end, workers):
    from derivation import limits
    from derivation.simulation.chunks import HISTORY_BYTES, TABLE_SHARE, chunk_plan

    size, iterations = chunk_plan(t_end, workers)
    share = (1 - TABLE_SHARE) * limits.MEMORY_MB.value * 2**20
    assert workers * size * iterations * HISTORY_BYTES <= share * 1.001
    assert iterations >= 500 + 5 * t_end  # room for a run held at the overrun


def test_a_chunk_that_runs_out_of_its_iterations_says_how_to_raise_them():
    """With the dissipation-only overrun law (law = "table"; with engine braking the same
    descent needs no more iterations than the level run) a descent of 30 per mille to
    600 s takes some 2000 iterations at the sweep's tolerance and still 175-340 at the
    tighter ones; a chunk allowed 150 fails it with the reason, and the level run
    (about 100) is still right."""
    from derivation.models.components import ConverterCharacteristic
    from derivation.simulation.sweeps import run_chunk

    c = PAPER.converter
    kinked = PAPER.replace(converter=ConverterCharacteristic(lam=c.lam, mu=c.mu, m_p=c.m_p))
    values = [np.array([0.0, -30.0])]
    rows = run_chunk(kinked, ("gradient_permille",), values, 600.0, max_iterations=150)
    assert rows["status"] == ["ok", "failed"]
    assert "150 iterations" in rows["message"][1] and "DHMU_MAX_MEMORY_MB" in rows["message"][1]
    assert abs(rows["final_speed_kmh"][0] - 26.64) < 0.01
