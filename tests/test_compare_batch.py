"""Batches through Dask: cached by input hash in the caller's cache, resumable, failures named."""

import pytest

from compare import batch

from conftest import STUDY



@pytest.fixture
def client():
    from distributed import Client
    c = Client(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=":0")
    yield c
    c.close()


def test_batch_runs_shares_and_caches(fake, client):
    jobs = [batch.Job.make("run", STUDY, "b", "dem", "indentation", "smoke", conditions={"water_state": w},
                           mechanisms={"moisture": None}) for w in ("dry", "saturated", "saturated")]
    results, stats = batch.run_batch(jobs, client=client, progress=False)
    assert stats["runs"] == 2 and stats["cached"] == 0 and stats["calibrations"] == 1
    dry, wet, wet2 = (r["result"]["fmax_kn"] for r in results)
    assert wet == wet2 == pytest.approx(0.77 * dry)
    assert fake.CALLS["calibrate"] == 1
    again, stats2 = batch.run_batch(jobs, client=client, progress=False)
    assert stats2["runs"] == 0 and stats2["cached"] == 3
    assert [r["result"]["fmax_kn"] for r in again] == [dry, wet, wet2]


def test_a_failed_job_is_named_and_the_others_finish(fake, client, monkeypatch):
    original = fake.run_indentation

    def flaky(material, pick, setup, *, mechanisms=(), **kw):
        if mechanisms:
            raise RuntimeError("solver blew up")
        return original(material, pick, setup, mechanisms=mechanisms, **kw)
    monkeypatch.setattr(fake, "run_indentation", flaky)
    jobs = [batch.Job.make("run", STUDY, "b", "dem", "indentation", "smoke"),
            batch.Job.make("run", STUDY, "b", "dem", "indentation", "smoke", conditions={"water_state": "saturated"},
                           mechanisms={"moisture": None})]
    results, stats = batch.run_batch(jobs, client=client, progress=False)
    assert results[0]["result"] is not None and results[0]["error"] is None
    assert results[1]["result"] is None and "RuntimeError: solver blew up" in results[1]["error"]
    assert stats["failed"] == 1


def test_unreachable_scheduler_is_one_line(monkeypatch):
    from compare.errors import RockcutError
    monkeypatch.setattr(batch, "CONNECT_TIMEOUT_S", 1)     # the message and the exit, not the 10 s wait
    with pytest.raises(RockcutError, match=r"--scheduler tcp://127.0.0.1:9: cannot connect within 1 s"):
        batch.connect("tcp://127.0.0.1:9")


def test_the_default_local_cluster_starts(monkeypatch):
    """connect() without an address starts a local cluster of process workers, numba held to one thread each."""
    client = batch.connect(workers=1)
    try:
        env = client.run(lambda: __import__("os").environ.get("NUMBA_NUM_THREADS"))
        assert list(env.values()) == ["1"]
    finally:
        cluster = client.cluster
        client.close()
        cluster.close()

def test_each_running_solver_reports_its_progress_to_the_caller(fake, client):
    """A worker's solver progress reaches the caller as events, one stream per job (the per-solver bars), and a
    job's stream ends with `finished` (its bar is removed)."""
    import time

    from distributed import Client

    from compare.progress import TOPIC
    seen = []
    with Client(client.scheduler.address, timeout=10) as observer:
        observer.subscribe_topic(TOPIC, lambda event: seen.append(event[1]))
        # the subscription reaches the scheduler asynchronously: wait until a probe comes back through it
        deadline = time.monotonic() + 10
        while not any(m.get("probe") for m in seen) and time.monotonic() < deadline:
            observer.log_event(TOPIC, {"probe": True})
            time.sleep(0.1)
        jobs = [batch.Job.make("run", STUDY, "b", "dem", test, "smoke") for test in ("indentation", "linear_cut")]
        _, stats = batch.run_batch(jobs, client=client, progress=True, label="progress test")
        deadline = time.monotonic() + 10
        while sum(1 for m in seen if m.get("finished")) < 3 and time.monotonic() < deadline:
            time.sleep(0.1)
    seen = [m for m in seen if not m.get("probe")]
    assert stats["runs"] == 2 and stats["calibrations"] == 1
    jobs_seen = {m["job"] for m in seen}
    assert len(jobs_seen) == 3                          # the calibration and the two runs
    steps = [m for m in seen if "step" in m]
    assert {m["label"] for m in steps} == {"dem linear_cut b smoke"}     # the stand-in's cut reports, its indentation not
    assert all(m["step"] <= m["total"] for m in steps if m["total"])
    assert {m["job"] for m in seen if m.get("finished")} == jobs_seen


def test_the_longest_jobs_start_first(fake, monkeypatch):
    """A free worker gets the ready job with the longest chain: here, on one worker thread, the stiff layer's
    calibration (its runs are the longest), then its runs longest first, then the soft layer's."""
    from distributed import Client

    from compare.case import load_study
    from compare.run_cost import run_cost
    study = load_study(STUDY)
    order = []
    original = batch._execute

    def recording(fields, cal):
        order.append((fields["kind"], fields["layer"], fields["test"]))
        return original(fields, cal)
    monkeypatch.setattr(batch, "_execute", recording)
    jobs = [batch.Job.make("run", STUDY, layer, "dem", test, "smoke")
            for layer in ("b", "aD") for test in ("indentation", "linear_cut")]
    with Client(processes=False, n_workers=1, threads_per_worker=1, dashboard_address=":0") as one:
        results, stats = batch.run_batch(jobs, client=one, progress=False)
    assert stats["failed"] == 0 and stats["calibrations"] == 2
    runs = sorted((j for j in jobs if j.layer == "aD"), key=lambda j: -run_cost(j, study))
    assert order[:3] == [("calibrate", "aD", "indentation")] + [("run", "aD", j.test) for j in runs]
    assert order[3][:2] == ("calibrate", "b")
    assert run_cost(jobs[3], study) > 4 * run_cost(jobs[1], study)     # aD's cut: stiffer, more steps


def test_a_failed_calibration_fails_its_runs_and_not_the_others(fake, client, monkeypatch):
    original = fake.calibrate

    def fails_for_hard_rock(**kw):
        if kw["ucs"] > 100e6:                          # layer aD (145 MPa); b is 21 MPa
            raise RuntimeError("calibration diverged")
        return original(**kw)
    monkeypatch.setattr(fake, "calibrate", fails_for_hard_rock)
    jobs = [batch.Job.make("run", STUDY, layer, "dem", "indentation", "smoke") for layer in ("b", "aD")]
    results, stats = batch.run_batch(jobs, client=client, progress=False)
    assert results[0]["result"] is not None and results[0]["error"] is None
    assert results[1]["result"] is None
    assert results[1]["error"].startswith("calibration failed: RuntimeError: calibration diverged")
    assert stats["failed"] == 1 and stats["calibrations"] == 1


def test_a_run_whose_worker_died_goes_on_from_its_checkpoint(fake, client):
    """The first attempt dies after its solver wrote a checkpoint (no Ctrl-C, so nothing else is written): the
    next batch resumes the run from it in the same work folder, and clears the folder once the run is done."""
    job = batch.Job.make("run", STUDY, "b", "dem", "linear_cut", "smoke")
    fake.KILL_AT["step"] = 400
    results, stats = batch.run_batch([job], client=client, progress=False)
    assert stats["failed"] == 1 and "Killed" in results[0]["error"]
    from compare import runner
    from compare.case import load_study
    key = runner.run_key(load_study(STUDY), "b", "dem", "linear_cut", "smoke")
    assert (batch.partial_dir(key) / "checkpoint.npz").is_file()
    fake.KILL_AT["step"] = None
    results, stats = batch.run_batch([job], client=client, progress=False)
    assert stats["failed"] == 0 and results[0]["result"]["fmax_kn"] > 0
    assert fake.RESUMED_FROM["step"] == 400
    assert not batch.partial_dir(key).exists()


def test_a_worker_that_joins_later_gets_work(fake, monkeypatch):
    """The caller keeps the queue, so it must hand work to a worker that joins a running batch, not only when a
    job ends: two 2-second jobs, one worker at the start and a second after 0.3 s, run side by side."""
    import threading
    import time

    from distributed import Client, LocalCluster, get_worker
    monkeypatch.setattr(batch, "DISPATCH_POLL_S", 0.1)
    ran = []
    original = batch._execute

    def slow(fields, cal):
        start = time.monotonic()
        time.sleep(2.0)
        ran.append((get_worker().address, start, time.monotonic()))
        return original(fields, cal)
    monkeypatch.setattr(batch, "_execute", slow)
    jobs = [batch.Job.make("run", STUDY, "b", "dem", "indentation", "smoke", seed=s) for s in (0, 1)]
    from compare.case import load_study
    from compare import runner
    for s in (0, 1):      # calibrated beforehand: the two runs are the batch's only jobs
        runner.calibration(load_study(STUDY), "b", "dem", "smoke", s, log=lambda *a: None)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster, \
            Client(cluster) as c:
        threading.Timer(0.3, lambda: cluster.scale(2)).start()
        results, stats = batch.run_batch(jobs, client=c, progress=False)
    assert stats["failed"] == 0 and len({w for w, _, _ in ran}) == 2
    assert max(t0 for _, t0, _ in ran) < min(t1 for _, _, t1 in ran)   # side by side, not one after the other


def test_the_batch_summary_tells_a_failed_run_from_one_an_interrupt_left_unmade():
    """A run that ended in an error is listed as failed with its error; a run that an interrupt left unmade is
    listed apart, as resumable, and not counted as failed."""
    from compare.report_batches import format_summary, summarize
    jobs = [batch.Job.make("run", STUDY, "b", "fem", "indentation", "smoke", seed=s) for s in range(3)]
    entries = [{"job": jobs[0], "result": {"fmax_kn": 1.0}, "error": None},
               {"job": jobs[1], "result": None, "error": "ValueError: bad"},
               {"job": jobs[2], "result": None, "error": None}]
    (row,) = summarize(entries)
    assert row["n"] == 1
    assert row["failed"] == [jobs[1].label + ": ValueError: bad"]
    assert row["not_run"] == [jobs[2].label]
    text = format_summary([row])
    assert "1 run(s) failed:" in text and "ValueError: bad" in text
    assert "1 run(s) not made (interrupted; the same command resumes):" in text
