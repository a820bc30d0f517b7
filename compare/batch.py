"""Batches of runs through Dask: a local cluster by default, an existing cluster by its address.

A batch is a list of `Job`s (a test run or a virtual lab test of one layer, method, fidelity, seed, with its
conditions and mechanisms). Each job has a key, the hash of everything that changes its result, and its
result is cached on the caller's disk under that key, so that
- jobs with the same inputs share one run;
- an interrupted batch resumes without re-running what finished;
- a cluster needs no shared disk: a worker runs in a folder of its own and sends back the result and its
  small files (result.json, history.csv), which the caller stores;
- a run whose worker died goes on from its last periodic checkpoint (the solvers write one every few
  minutes into that folder, `partial_dir`) when the batch runs again.
Calibrations are made first (one per layer, method, fidelity and seed) and sent with each run, so that no
worker calibrates on its own. Whenever a worker is free it gets the longest ready job (run_cost.py); a run is
ready as soon as its own calibration is there. A failed job is reported with its error and does not stop the
others; a failed calibration fails its runs with its error.
"""
from __future__ import annotations

import dataclasses
import json
import os
import shutil
import tempfile
import time
from pathlib import Path

from .errors import RockcutError
from .provenance import input_hash

CONNECT_TIMEOUT_S = 10
# with nothing finished, this often a new look for free worker threads (a cluster's workers may join later)
DISPATCH_POLL_S = 5.0


@dataclasses.dataclass(frozen=True)
class Job:
    kind: str                         # "run" (indentation / linear_cut) or "lab" (ucs / bts / triaxial)
    study: str                        # the study folder
    layer: str
    method: str
    test: str
    fidelity: str
    seed: int = 0
    velocity: float | None = None
    elastic: bool = False
    conditions: tuple = ()            # sorted (column, value) pairs, user units
    mechanisms: tuple = ()            # sorted (name, theta or None) pairs
    model: tuple = ()                 # sorted (key, value) pairs: the [model] switches given with --model

    @classmethod
    def make(cls, kind, study, layer, method, test, fidelity, seed=0, velocity=None, elastic=False,
             conditions=None, mechanisms=None, model=()):
        return cls(kind, str(Path(study).resolve()), layer, method, test, fidelity, seed, velocity, elastic,
                   tuple(sorted((conditions or {}).items())), tuple(sorted((mechanisms or {}).items())),
                   tuple(sorted(dict(model).items())))

    @property
    def label(self):
        extra = "".join(f" {k}={v}" for k, v in self.conditions)
        extra += "".join(f" +{k}" + ("" if v is None else f"={v:g}") for k, v in self.mechanisms)
        extra += "".join(f" {k}={v}" for k, v in self.model)
        return f"{self.method} {self.test} {self.layer} {self.fidelity} s{self.seed}{extra}"


def job_study(job):
    """The job's study, read from its folder with the job's --model switches applied."""
    from .case import load_study, with_model
    return with_model(load_study(job.study), dict(job.model))


def study_id(job):
    """What tells two jobs' studies apart: the folder and the --model switches."""
    return job.study, job.model


def job_key(job, study=None):
    """The job's input hash, the same one the run writes into its result.json (so caches agree)."""
    from . import runner
    study = study or job_study(job)
    solver = runner.solver_module(job.method)
    cal = runner._calibration_key(study, job.layer, job.method, job.fidelity, job.seed, solver)[1]
    fields = dataclasses.asdict(job) | {"study": Path(job.study).name}
    if not job.model:
        del fields["model"]   # no --model: the same inputs, and the same hash, as before the option existed
    return input_hash(job=fields, calibration=cal,
                      solver_code=runner.code_fingerprint(solver))


def _quiet(*args, **kwargs):
    pass


def execute(job_fields, calibration=None, progress_id=None):
    """Run one job in a private folder (on a worker, or in this process); return its result and files.

    On a Dask worker, its solver's progress goes to the caller as events tagged `progress_id`."""
    from .progress import reporting
    worker = _current_worker() if progress_id is not None else None
    if worker is None:
        return _execute(job_fields, calibration)
    with reporting(progress_id, worker):
        return _execute(job_fields, calibration)


def _current_worker():
    try:
        from distributed import get_worker
        return get_worker()
    except (ImportError, ValueError):
        return None


def _execute(job_fields, calibration):
    from . import runner
    job = Job(**{k: tuple(tuple(p) for p in v) if k in ("conditions", "mechanisms", "model") else v
                 for k, v in job_fields.items()})
    study = job_study(job)
    t0 = time.monotonic()
    if job.kind == "run":
        return _execute_run(runner, study, job, calibration, t0)
    with tempfile.TemporaryDirectory(prefix="rockcut-job-") as tmp:
        out = Path(tmp) / "run"
        out.mkdir()
        if calibration is not None:
            runner.write_json(out / "calibration.json", calibration)
        if job.kind == "calibrate":
            data, _ = runner.calibration(study, job.layer, job.method, job.fidelity, job.seed, out, _quiet)
            return {"result": data, "files": {}, "wall_s": time.monotonic() - t0}
        result = runner.run_lab(study, job.layer, job.method, job.test, job.fidelity, out, job.seed, _quiet,
                                dict(job.conditions), dict(job.mechanisms))
        return _payload(out, result, t0)


def _payload(out, result, t0):
    # the VTK snapshots too: a cluster has no shared disk, and the report renders them
    files = {p.name: p.read_text() for p in out.iterdir() if p.suffix in (".json", ".csv", ".vtu")}
    return {"result": json.loads(json.dumps(result, default=str)), "files": files, "wall_s": time.monotonic() - t0}


def partial_dir(key):
    """Where a run works on the worker's disk until it is done: its periodic checkpoints live there, so a run
    whose worker died (the report stopped with Ctrl-C, a cluster shut down, a machine rebooted) goes on from
    its last checkpoint when the batch runs again, instead of from the start."""
    return cache_dir() / "partial" / key


def _execute_run(runner, study, job, calibration, t0):
    args = (study, job.layer, job.method, job.test, job.fidelity)
    extra = dict(velocity=job.velocity, seed=job.seed, elastic=job.elastic)
    conditions, mechanisms = dict(job.conditions), dict(job.mechanisms)
    key = runner.run_key(*args, **extra, conditions=conditions, mechanisms=mechanisms)
    out = partial_dir(key)

    def run(resume):
        out.mkdir(parents=True, exist_ok=True)
        if calibration is not None:
            runner.write_json(out / "calibration.json", calibration)
        if resume:
            # what the run would have written had it been stopped with Ctrl-C: binds the checkpoint to its inputs
            runner.write_json(out / "result.json", {"input_hash": key, "interrupted": True})
        return runner.run_test(*args, out, job.velocity, job.seed, job.elastic, resume, _quiet, conditions, mechanisms,
                               overwrite=not resume)
    resume = (out / "checkpoint.npz").is_file()
    try:
        result = run(resume)
    except RockcutError:
        if not resume:
            raise
        shutil.rmtree(out, ignore_errors=True)      # a checkpoint it cannot take: start again
        result = run(False)
    payload = _payload(out, result, t0)
    shutil.rmtree(out, ignore_errors=True)
    return payload


def cache_dir():
    from .runner import cache_root
    return cache_root() / "runs"


def cached(key):
    path = cache_dir() / key / "result.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _store(key, payload):
    from .runner import write_json
    folder = cache_dir() / key
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in payload["files"].items():
        if name != "result.json":
            (folder / name).write_text(text)
    write_json(folder / "result.json", payload["result"])      # last: its presence marks the job done


def connect(scheduler=None, workers=None):
    """A dask Client: to `scheduler` (an address, with a timeout) or to a new local cluster with one worker per
    core (or `workers`), one thread each, numba held to one thread per worker."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:                                  # pragma: no cover - a declared dependency
        raise RockcutError(f"batches need dask.distributed ({exc})") from None
    if scheduler:
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise RockcutError(f"--scheduler {scheduler}: cannot connect within {CONNECT_TIMEOUT_S} s "
                               f"({type(exc).__name__})") from None
    n = workers or os.cpu_count() or 1
    if not (isinstance(n, int) and 1 <= n <= 256):
        raise RockcutError(f"--workers {n!r}: expected an integer in [1, 256]")
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                           env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}, silence_logs=40)
    return Client(cluster, timeout=CONNECT_TIMEOUT_S)


def run_batch(jobs, *, scheduler=None, workers=None, client=None, progress=True, label="batch"):
    """Run `jobs` (cached ones are not run again); return (results, stats).

    results: one dict per job, in order: {"job", "key", "result" or None, "error" or None, "cached"}.
    stats: {"runs", "cached", "failed", "interrupted", "wall_s", "calibrations"}.
    """
    t0 = time.monotonic()
    jobs = list(jobs)
    studies = {}
    keys = []
    for job in jobs:
        if study_id(job) not in studies:
            studies[study_id(job)] = job_study(job)
        study = studies[study_id(job)]
        keys.append(job_key(job, study))
    entries = [{"job": job, "key": key, "result": cached(key), "error": None, "cached": False} for job, key in
               zip(jobs, keys)]
    for e in entries:
        e["cached"] = e["result"] is not None
    todo = {}
    for e in entries:
        if not e["cached"]:
            todo.setdefault(e["key"], e["job"])
    stats = {"runs": 0, "cached": sum(e["cached"] for e in entries), "failed": 0, "interrupted": False,
             "calibrations": 0}
    if todo:
        own = client is None
        client = client or connect(scheduler, workers)
        try:
            stats["calibrations"] = _run_jobs(client, todo, studies, progress, label)
        except KeyboardInterrupt:
            stats["interrupted"] = True
        finally:
            if own:
                cluster = getattr(client, "cluster", None)
                client.close()
                if cluster is not None:
                    cluster.close()
        for e in entries:
            if e["result"] is None:
                e["result"] = cached(e["key"])
                failure = _FAILURES.pop(e["key"], None)
                if failure:
                    e["error"] = failure
        stats["runs"] = sum(1 for k in todo if cached(k) is not None)
        stats["failed"] = sum(1 for e in entries if e["error"])
    stats["wall_s"] = time.monotonic() - t0
    return entries, stats


_FAILURES = {}


def _run_jobs(client, todo, studies, progress, label):
    from distributed import wait

    from . import runner
    from .run_cost import run_cost
    # one calibration per (layer, method, fidelity, seed), made on a worker and kept in the caller's cache
    def ident_of(job):
        return study_id(job), job.layer, job.method, job.fidelity, job.seed
    waiting = {}
    for key, job in todo.items():
        waiting.setdefault(ident_of(job), []).append(key)
    calibrations, missing = {}, {}
    for ident, keys in waiting.items():
        job = todo[keys[0]]
        got = runner.cached_calibration(studies[study_id(job)], job.layer, job.method, job.fidelity, job.seed)
        if got is not None:
            calibrations[ident] = got[0]
        else:
            missing[ident] = dataclasses.replace(job, kind="calibrate")
    # The queue is kept here, not in Dask: Dask places a task on a worker when it is submitted, so a long run
    # could wait behind a short one on a busy worker while the other idles. Whenever a worker thread is free it
    # gets the ready job with the longest chain ahead of it: a run's own expected time, a calibration's plus
    # that of its longest run (run_cost.py). A run is ready once its own calibration is there.
    cost = {key: run_cost(job, studies[study_id(job)]) for key, job in todo.items()}
    ready = [(cost[key], "run", key) for ident in calibrations for key in waiting[ident]]
    ready += [(run_cost(cal, studies[study_id(cal)]) + max(cost[k] for k in waiting[ident]), "calibrate", ident)
              for ident, cal in missing.items()]
    bar = BatchProgress(client, label, len(missing) + len(todo)) if progress else None
    futures, n_cal = {}, 0
    running = set()

    def dispatch():
        free = max(1, sum(client.nthreads().values())) - sum(not f.done() for f in futures)
        ready.sort(key=lambda r: r[0])
        while free > 0 and ready:
            _, what, item = ready.pop()
            job = missing[item] if what == "calibrate" else todo[item]
            # a fresh dask key per submission (a retried job runs again), named after the batch
            name = _dask_name("calibrate" if what == "calibrate" else item, job, label)
            if bar:
                bar.name(name, f"calibrate {job.method} {job.layer} {job.fidelity} s{job.seed}"
                         if what == "calibrate" else job.label)
            fut = client.submit(execute, dataclasses.asdict(job), None if what == "calibrate" else
                                calibrations[ident_of(job)], name, pure=False, key=name)
            futures[fut] = (what, item)
            running.add(fut)
            free -= 1

    def finished():
        """The futures that have ended; every DISPATCH_POLL_S without one, a new look for free workers (a
        cluster's workers may join after the batch has started)."""
        while True:
            try:
                return wait(list(running), timeout=DISPATCH_POLL_S, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                dispatch()
    try:
        dispatch()
        while running:
            for fut in finished():
                running.discard(fut)
                what, item = futures[fut]
                if bar:
                    bar.advance()
                if what == "calibrate":
                    try:
                        data = fut.result()["result"]
                    except Exception as exc:               # its runs fail with its error; the others go on
                        error = f"calibration failed: {type(exc).__name__}: {exc}".splitlines()[0]
                        for key in waiting[item]:
                            _FAILURES[key] = error
                            if bar:
                                bar.advance()
                    else:
                        study = studies[item[0]]
                        solver = runner.solver_module(item[2])
                        name, _ = runner._calibration_key(study, item[1], item[2], item[3], item[4], solver)
                        runner._cache_dir().mkdir(parents=True, exist_ok=True)
                        runner.write_json(runner._cache_dir() / name, data)
                        calibrations[item] = data
                        n_cal += 1
                        ready.extend((cost[key], "run", key) for key in waiting[item])
                else:
                    try:
                        payload = fut.result()
                    except Exception as exc:                  # a failed run is named and does not stop the others
                        _FAILURES[item] = f"{type(exc).__name__}: {exc}".splitlines()[0]
                    else:
                        _store(item, payload)
            dispatch()
    except KeyboardInterrupt:
        for fut in futures:
            fut.cancel()
        raise
    finally:
        if bar:
            bar.stop()
    return n_cal


def _dask_name(key, job, label):
    return f"{label.replace(' ', '_')}-{key}-{job.method}-{time.time_ns()}"


class BatchProgress:
    """rich progress: one bar with an ETA over the whole batch (calibrations and runs), and one bar per running
    solver, fed by the events its worker sends (compare.progress.WorkerProgress)."""

    def __init__(self, client, label, total):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn, TimeRemainingColumn
        from .progress import TOPIC
        self.p = Progress("[bold]{task.description}", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                          "eta", TimeRemainingColumn(), transient=False)
        self.task = self.p.add_task(label, total=total)
        self.labels, self.running = {}, {}
        self.client, self.topic = client, TOPIC
        self.p.start()
        try:
            client.subscribe_topic(TOPIC, self._event)
        except Exception:                    # an old scheduler without topics: the batch bar alone
            self.topic = None

    def name(self, job, label):
        self.labels[job] = label

    def _event(self, event):
        msg = event[1] if isinstance(event, (tuple, list)) else event
        if not isinstance(msg, dict) or msg.get("job") not in self.labels:
            return
        job = msg["job"]
        if msg.get("finished"):
            task = self.running.pop(job, None)
            if task is not None:
                self.p.remove_task(task)
            return
        total = msg["total"] or None                  # a lab test runs until its peak: no total, no ETA
        what = f"  {self.labels[job]}" + (" (to its first chip)" if msg.get("upper_bound") else "")
        if msg.get("label") and msg["label"].startswith("calibrate"):
            what = f"  {self.labels[job]} trial"
        if job not in self.running:
            self.running[job] = self.p.add_task(what, total=total)
        self.p.update(self.running[job], description=what, total=total, completed=msg["step"])

    def advance(self):
        self.p.advance(self.task)

    def stop(self):
        if self.topic:
            try:
                self.client.unsubscribe_topic(self.topic)
            except Exception:
                pass
        for task in self.running.values():
            self.p.remove_task(task)
        self.p.stop()
