"""Sweeps on a real dask.distributed cluster: a LocalCluster of two worker processes and
its scheduler on this machine, through ``sweep(executor=...)``, ``sweep_to_file`` and
``dhmu sweep --scheduler``. Every result is compared with the same sweep in this machine's
own worker processes (the same chunks: two at a time)."""

import math
import os
import time

import numpy as np
import psutil
import pytest

from derivation.cli import main
from derivation.models.validation import allow_implausible
from derivation.simulation import sweep
from derivation.simulation.sweep_files import sweep_to_file

distributed = pytest.importorskip("distributed", reason="the [cluster] extra (make test "
                                  "installs it)")

pytestmark = pytest.mark.slow

VARY = {"i_g": np.linspace(2.5, 4.5, 30), "f": [0.01, 0.015, 0.02]}


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        yield client


def _same(a, b) -> bool:
    """Equal, NaN equal to NaN."""
    return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a)
                      and math.isnan(b))


def test_a_sweep_on_the_cluster_gives_the_rows_of_the_sweep_here(client):
    here = sweep("paper", vary=VARY, jobs=2)
    there = sweep("paper", vary=VARY, executor=client.get_executor())
    assert there.columns == here.columns and len(there) == 90
    for column in here.columns:
        assert all(_same(a, b) for a, b in zip(there.data[column], here.data[column],
                                                strict=True)), column
    assert there.count("ok") == 90


def test_a_failing_run_on_the_cluster_is_reported_in_its_row(client):
    with allow_implausible():
        table = sweep("paper", vary={"K": [20.0, 1e300]}, executor=client.get_executor())
        here = sweep("paper", vary={"K": [20.0, 1e300]}, jobs=1)
    assert table.data["status"] == ["ok", "failed"]
    assert table.data["message"][1].startswith("the solver failed at t = 0")
    assert table.data["final_speed_kmh"][0] == here.data["final_speed_kmh"][0]
    assert table.data["message"] == here.data["message"]


def test_a_streamed_sweep_on_the_cluster_writes_the_file_of_the_sweep_here(client, tmp_path):
    sweep_to_file(tmp_path / "here.csv", "paper", VARY, jobs=2)
    summary = sweep_to_file(tmp_path / "there.csv", "paper", VARY,
                            executor=client.get_executor())
    assert (tmp_path / "there.csv").read_bytes() == (tmp_path / "here.csv").read_bytes()
    assert summary.runs == 90 and summary.count("ok") == 90
    assert sorted(p.name for p in tmp_path.iterdir()) == ["here.csv", "there.csv"]


def test_dhmu_sweep_on_a_scheduler_address(client, tmp_path, capsys):
    address = client.scheduler.address
    argv = ["sweep", "--vary", "i_g=2:5:600", "--quiet", "--csv"]
    assert main([*argv, str(tmp_path / "there.csv"), "--scheduler", address]) == 0
    assert main([*argv, str(tmp_path / "here.csv"), "--jobs", "2"]) == 0
    assert (tmp_path / "there.csv").read_bytes() == (tmp_path / "here.csv").read_bytes()
    assert capsys.readouterr().err == ""


def test_no_scheduler_at_the_address_is_bad_input(monkeypatch, tmp_path, capsys):
    from derivation.cli import sweep as sweep_command

    monkeypatch.setattr(sweep_command, "SCHEDULER_TIMEOUT_S", 1)
    code = main(["sweep", "--vary", "i_g=2:5:3", "--scheduler", "tcp://127.0.0.1:9",
                 "--csv", str(tmp_path / "out.csv")])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert err.startswith("dhmu sweep: error: --scheduler: no dask scheduler at "
                          "'tcp://127.0.0.1:9'")
    assert list(tmp_path.iterdir()) == []


def test_the_cluster_is_closed_afterwards_and_its_workers_are_gone():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0") as cluster, \
            distributed.Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        table = sweep("paper", vary={"i_g": [3.0, 3.4159]}, executor=client.get_executor())
        assert len(pids) == 2 and os.getpid() not in pids
    assert cluster.status.name == "closed" and client.status == "closed"
    assert table.count("ok") == 2
    deadline = time.monotonic() + 10
    while any(psutil.pid_exists(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(psutil.pid_exists(p) for p in pids)
