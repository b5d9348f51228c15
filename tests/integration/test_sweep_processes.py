"""Sweeps across real processes: a dask scheduler and two workers started on localhost, a
kill -9 of the CLI mid-sweep (the rerun's table equals an uninterrupted run's), a worker killed
mid-sweep (Dask retries its chunks)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

DATA = Path(__file__).parents[1] / "data"
SMALL = DATA / "sweep_small.yaml"
DASK = Path(sys.executable).parent / "dask"


def _exit_soon():
    """Runs on a worker: the process dies right after answering (as a crash would)."""
    import threading

    threading.Timer(0.05, os._exit, args=(1,)).start()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _studio(*args, **kwargs):
    return subprocess.run(
        [sys.executable, "-m", "studio", *args], capture_output=True, text=True, timeout=300, **kwargs
    )


def _problem(tmp_path, samples: int) -> Path:
    path = tmp_path / "p.yaml"
    path.write_text(SMALL.read_text().replace("samples: 24", f"samples: {samples}"))
    return path


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted sweep of 400 samples on the embedded cluster."""
    tmp = tmp_path_factory.mktemp("reference")
    problem = _problem(tmp, 400)
    done = _studio("sweep", str(problem), "--workers", "2", "--out", str(tmp / "out"))
    assert done.returncode == 0, done.stderr
    return problem, pq.read_table(tmp / "out" / "sweep" / "samples.parquet")


@pytest.mark.skipif(not DASK.exists(), reason="the dask command is not installed")
def test_sweep_on_a_real_scheduler_with_two_workers(tmp_path, reference):
    problem, table = reference
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [
        subprocess.Popen(
            [str(DASK), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        time.sleep(2)
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [str(DASK), "worker", address, "--nthreads", "1", "--nworkers", "1", "--dashboard-address", ":0"],
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        done = _studio("sweep", str(problem), "--scheduler", address, "--out", str(tmp_path / "out"))
        assert done.returncode == 0, done.stderr
        assert pq.read_table(tmp_path / "out" / "sweep" / "samples.parquet").equals(table)
    finally:
        for p in procs[::-1]:
            p.terminate()
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()


def test_kill_9_mid_sweep_then_rerun_gives_the_same_table(tmp_path, reference):
    problem, table = reference
    out = tmp_path / "out"
    parts = tmp_path / ".out.sweep-parts"
    proc = subprocess.Popen(
        [sys.executable, "-m", "studio", "sweep", str(problem), "--workers", "2", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.time() + 120
    while time.time() < deadline and len(list(parts.glob("part-*.parquet"))) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = len(list(parts.glob("part-*.parquet")))
    assert 3 <= finished < 50, finished  # killed mid-sweep, with some chunks on disk
    assert not (out / "sweep").exists()
    done = _studio("sweep", str(problem), "--workers", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert pq.read_table(out / "sweep" / "samples.parquet").equals(table)
    assert not parts.exists()


def test_a_worker_killed_mid_sweep_is_retried(tmp_path, reference):
    from distributed import Client, LocalCluster

    import studio
    from studio.workflows.sweep import run_campaign

    problem, table = reference
    p = studio.load_problem(problem)
    import threading

    out = tmp_path / "out"
    parts = tmp_path / ".out.sweep-parts"
    killed = {}
    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster,
        Client(cluster) as client,
    ):
        before = set(client.scheduler_info()["workers"])
        victim = sorted(before)[0]

        def kill_when_running():
            while len(list(parts.glob("part-*.parquet"))) < 2:
                time.sleep(0.01)
            killed["parts"] = len(list(parts.glob("part-*.parquet")))
            client.run(_exit_soon, workers=[victim])

        threading.Thread(target=kill_when_running, daemon=True).start()
        run_campaign(p, out, source="test", client=client, formats=())
        after = set(client.scheduler_info()["workers"])
    assert killed["parts"] < 50 and victim not in after  # killed mid-sweep; the nanny started a new worker
    assert pq.read_table(out / "sweep" / "samples.parquet").equals(table)
