"""Faults in the middle of a run: Ctrl-C, kill -9 of the sweep or of one of its workers, a
full disk, a run whose solver raises. Nothing may leave a file that looks complete, a
previous good file destroyed, a worker process behind, or a traceback."""

import contextlib
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from derivation.cli import main
from derivation.simulation import sweep, sweeps
from derivation.simulation.files import OutputError, atomic_write

DHMU = [sys.executable, "-m", "derivation.cli"]


def _processes(field: int, value: int) -> list:
    """Processes whose /proc stat field (3: parent, 4: process group) is ``value``."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as fh:
                    fields = fh.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[field - 2]) == value and fields[0] != "Z":
                found.append(int(entry))
    return found


def _as_at_a_terminal():
    """In the child: a session of its own, and Ctrl-C as at a terminal (a test run in the
    background of a shell inherits SIGINT ignored)."""
    os.setsid()
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@contextlib.contextmanager
def _sweep(tmp_path, runs: int):
    """``dhmu sweep`` in a process group of its own, once its two workers run; whatever
    is left of the group is killed at the end."""
    scratch = tmp_path.parent / f"{tmp_path.name}-tmp"  # the sweep's TMPDIR
    scratch.mkdir(exist_ok=True)
    proc = subprocess.Popen([*DHMU, "sweep", "--vary", f"i_g=2:5:{runs}", "--jobs", "2",
                             "--csv", str(tmp_path / "out.csv"), "--quiet"],
                            cwd=tmp_path, preexec_fn=_as_at_a_terminal, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "TMPDIR": str(scratch)})
    proc.scratch = scratch
    try:
        yield _started(proc)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()


def _started(proc: subprocess.Popen) -> subprocess.Popen:
    """``proc`` once its two workers run."""
    deadline = time.monotonic() + 120
    while len(_processes(3, proc.pid)) < 2:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the workers did not start"
        time.sleep(0.05)
    return proc


def _no_group_left(group: int, seconds: float = 10.0) -> list:
    deadline = time.monotonic() + seconds
    while _processes(4, group) and time.monotonic() < deadline:
        time.sleep(0.1)
    return _processes(4, group)


def _written(tmp_path) -> list:
    return sorted(p.name for p in tmp_path.iterdir())


@pytest.mark.slow
def test_ctrl_c_during_a_sweep_exits_130_with_one_line_and_no_orphans(tmp_path):
    with _sweep(tmp_path, 200_000) as proc:
        time.sleep(1.5)
        os.killpg(proc.pid, signal.SIGINT)  # what a terminal sends: to the whole group
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "out.csv").exists()
    spool = tmp_path / ".out.csv.parts"
    runs = int(err.split("; ")[1].split()[0])
    assert err == (f"dhmu sweep: interrupted; {runs} of 200000 runs kept in {spool}; the same "
                   "command again resumes\n")
    assert _written(tmp_path) == [".out.csv.parts"]
    assert _spooled_rows(spool) == runs
    assert _no_group_left(proc.pid) == [] and list(proc.scratch.iterdir()) == []


def _spooled_rows(spool) -> int:
    """The rows of the chunks kept in ``spool`` (each a CSV file with a header line)."""
    return sum(len(p.read_text().splitlines()) - 1 for p in spool.glob("*.csv"))


@pytest.mark.slow
def test_kill_9_of_a_sweep_leaves_no_worker_and_the_same_command_resumes(tmp_path):
    with _sweep(tmp_path, 100_000) as proc:
        deadline = time.monotonic() + 120
        while len(list(tmp_path.glob(".out.csv.parts/*.csv"))) < 2:
            assert time.monotonic() < deadline and proc.poll() is None
            time.sleep(0.02)
        workers = _processes(3, proc.pid)
        proc.kill()
        proc.communicate(timeout=60)
        assert _no_group_left(proc.pid) == [], f"workers {workers} outlived their parent"
        assert list(proc.scratch.iterdir()) == []  # the workers took the results folder
    assert not (tmp_path / "out.csv").exists()
    kept = _spooled_rows(tmp_path / ".out.csv.parts")
    with _sweep(tmp_path, 100_000) as proc:
        out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    rows = (tmp_path / "out.csv").read_text().splitlines()[1:]
    values = [float(row.split(",")[0]) for row in rows]
    assert values == list(np.linspace(2, 5, 100_000)) and kept < 100_000
    assert _written(tmp_path) == ["out.csv"]  # the spool is gone


@pytest.mark.slow
def test_a_killed_worker_costs_a_retry_not_the_sweep(tmp_path):
    with _sweep(tmp_path, 40_000) as proc:
        time.sleep(0.5)
        victim = _processes(3, proc.pid)[0]
        os.kill(victim, signal.SIGKILL)
        out, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert "a worker process ended abruptly" in err and "Traceback" not in err
    rows = (tmp_path / "out.csv").read_text().splitlines()[1:]
    assert len(rows) == 40_000 and all(row.split(",")[-2] == "ok" for row in rows)
    assert _no_group_left(proc.pid) == []


def test_ctrl_c_in_simulate_exits_130_and_writes_nothing(tmp_path, monkeypatch, capsys):
    import derivation.simulation as simulation

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(simulation, "simulate", interrupted)
    assert main(["simulate", "--csv", str(tmp_path / "run.csv")]) == 130
    assert capsys.readouterr().err == "dhmu simulate: interrupted; nothing written\n"
    assert _written(tmp_path) == []


def test_an_interrupted_sweep_returns_the_rows_done(monkeypatch):
    calls = []
    original = sweeps.run_chunk

    def second_interrupts(*chunk):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return original(*chunk)

    monkeypatch.setattr(sweeps, "run_chunk", second_interrupts)
    with pytest.raises(sweeps.SweepInterrupted) as caught:
        sweep("paper", vary={"i_g": [2.0, 2.5, 3.0, 3.5, 4.0, 4.5]}, jobs=1, chunk_size=2)
    assert caught.value.total == 6 and list(caught.value.table.column("i_g")) == [2.0, 2.5]


def test_a_run_whose_solver_raises_gets_its_own_row(monkeypatch):
    original = sweeps.simulate_batch

    def raises_at_3(params, changes, t_end, **kwargs):
        if 3.0 in changes["i_g"]:
            raise FloatingPointError("planted fault")
        return original(params, changes, t_end, **kwargs)

    values = [2.0, 2.5, 3.0, 3.5, 4.0]
    reference = sweep("paper", vary={"i_g": values}, jobs=1)
    monkeypatch.setattr(sweeps, "simulate_batch", raises_at_3)
    table = sweep("paper", vary={"i_g": values}, jobs=1)
    assert list(table.column("status")) == ["ok", "ok", "failed", "ok", "ok"]
    assert table.rows[2]["message"] == "the solver raised FloatingPointError: planted fault"
    for i in (0, 1, 3, 4):
        assert table.rows[i]["final_speed_kmh"] == reference.rows[i]["final_speed_kmh"]


def test_a_sweep_with_failing_runs_writes_every_row_and_exits_1(tmp_path, capsys):
    out = tmp_path / "k.csv"
    code = main(["sweep", "--vary", "K=1e-6:1e300:6", "--allow-implausible", "--jobs", "1",
                 "--csv", str(out)])
    captured = capsys.readouterr()
    assert code == 1 and "Traceback" not in captured.err
    assert "5 of 6 runs failed" in captured.err and "5 failed, 1 not_moving" in captured.out
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    assert [r[-2] for r in rows] == ["not_moving"] + ["failed"] * 5
    assert all(r[-1].startswith("the solver failed at t = ") for r in rows[1:])


def test_atomic_write_keeps_the_previous_file_on_any_error(tmp_path):
    path = tmp_path / "result.csv"
    path.write_text("good\n")
    for error in (ValueError("half way"), KeyboardInterrupt()):
        with pytest.raises(type(error)), atomic_write(path) as fh:
            fh.write("partial")
            raise error
        assert path.read_text() == "good\n" and _written(tmp_path) == ["result.csv"]


def test_a_full_disk_keeps_the_previous_file_and_says_so(small_disk, capsys):
    with small_disk("128k") as disk:
        good = disk / "out.csv"
        good.write_text("the previous good result\n")
        with contextlib.suppress(OSError), open(disk / "filler", "wb") as fh:
            while True:
                fh.write(b"\0" * 4096)
                fh.flush()
        code = main(["sweep", "--vary", "i_g=2:5:800", "--jobs", "1", "--quiet",
                     "--csv", str(good)])
        err = capsys.readouterr().err
        assert code == 1 and "Traceback" not in err
        assert "cannot write" in err and "No space left on device" in err
        assert "the previous file is unchanged" in err
        assert good.read_text() == "the previous good result\n"
        assert sorted(p.name for p in disk.iterdir()) == ["filler", "out.csv"]
        with pytest.raises(OutputError):
            sweeps.sweep("paper", vary={"i_g": np.linspace(2, 5, 400)}, jobs=1).to_csv(good)
        assert good.read_text() == "the previous good result\n"
