"""A small report through a real Dask cluster: a `dask scheduler` and two `dask worker` processes on loopback,
started here, bounded in time and stopped by their process ids. femcut at smoke fidelity is the cheapest real
solver (its calibration, about 1-2 min on a loaded 2-core machine, is most of this test's time)."""
import inspect
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
START_TIMEOUT_S = 60


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)          # each was started in its own session: its group is its own
    deadline = time.monotonic() + 15
    for p in procs:
        try:
            p.wait(max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(5)


@pytest.fixture
def loopback_cluster(tmp_path, monkeypatch):
    # a cache of its own, for the workers and the caller: another test's calibration of b must not be found,
    # or the calibration this test checks is never made through the cluster
    monkeypatch.setenv("ROCKCUT_CACHE", str(tmp_path / "cache"))
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    dask = str(Path(sys.executable).with_name("dask"))
    sched_file = tmp_path / "scheduler.json"
    procs = []
    log = open(tmp_path / "dask.log", "w")
    try:
        procs.append(subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                       "--scheduler-file", str(sched_file)], env=env, stdout=log,
                                      stderr=subprocess.STDOUT, start_new_session=True, cwd=tmp_path))
        deadline = time.monotonic() + START_TIMEOUT_S
        while not sched_file.is_file() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert sched_file.is_file(), "the dask scheduler did not start"
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--nworkers", "1",
                                           "--host", "127.0.0.1", "--no-dashboard"], env=env, stdout=log,
                                          stderr=subprocess.STDOUT, start_new_session=True, cwd=tmp_path))
        from distributed import Client
        with Client(address, timeout=START_TIMEOUT_S) as c:
            c.wait_for_workers(2, timeout=START_TIMEOUT_S)
        yield address
    finally:
        _stop(procs)
        log.close()


def test_a_small_report_completes_through_a_scheduler_and_two_workers(loopback_cluster, tmp_path, study):
    from distributed import Client

    from compare.report import build_report
    t0 = time.monotonic()
    out = tmp_path / "report"
    report = build_report(study.folder, ["b"], "smoke", ("fem",), out, scheduler=loopback_cluster, progress=False,
                          log=lambda *a: None)
    wall = time.monotonic() - t0
    assert (out / "report.html").is_file() and (out / "report.json").is_file()
    stats = report["batch"]
    assert stats["runs"] + stats["failed"] == 2 and stats["calibrations"] == 1
    with Client(loopback_cluster, timeout=10) as c:         # the runs went through this scheduler
        prefixes = c.run_on_scheduler(lambda dask_scheduler: sorted(dask_scheduler.task_prefixes))
    assert any(p.startswith("report") for p in prefixes), prefixes
    print(f"report through 2 loopback workers: {wall:.0f} s")
    assert not report["failed"], report["failed"]
    fem = report["layers"]["b"]["methods"]["fem"]
    assert math.isfinite(fem["indentation"]["fmax_kn"]) and fem["indentation"]["fmax_kn"] > 0
    assert fem["linear_cut"]["volume_cm3"] > 0
