"""Progress of long runs: a line (steps, displacement, force, elapsed, time left) in this process, or, on a
Dask worker, events that the caller's progress display turns into one bar per running solver."""
from __future__ import annotations

import sys
import threading
import time

TOPIC = "rockcut-progress"
# (job id, worker) while batch.execute runs a job on a Dask worker; per thread, because a worker with
# several threads runs several jobs at once
_worker_job = threading.local()


def progress_for(label, **kw):
    """The progress callable a run gets: a printed line here, events to the caller on a worker."""
    job = getattr(_worker_job, "value", None)
    if job is not None:
        return WorkerProgress(label, *job, **kw)
    return ProgressPrinter(label, **kw)


class reporting:
    """While a batch job runs on `worker`, its solvers' progress goes to the caller as events tagged `job`."""

    def __init__(self, job, worker):
        self.job, self.worker = job, worker

    def __enter__(self):
        self._previous = getattr(_worker_job, "value", None)
        _worker_job.value = (self.job, self.worker)
        return self

    def __exit__(self, *exc):
        _worker_job.value = self._previous
        WorkerProgress(None, self.job, self.worker).finish()
        return False


class _Throttled:
    """The solvers' progress(step, total_steps, displacement, force, elapsed_s), acted on at most every every_s
    seconds, and at the last step."""
    every_s = 1.0
    _last = -1e9
    last_step = 0

    def _due(self, step, total_steps):
        self.last_step = step
        now = time.monotonic()
        if now - self._last < self.every_s and step < total_steps:
            return False
        self._last = now
        return True


class WorkerProgress(_Throttled):
    """Same call as ProgressPrinter; sends (job, label, step, total, elapsed) to the caller at most once a second."""

    def __init__(self, label, job, worker, every_s=1.0, upper_bound=False, lab=False):
        self.label, self.job, self.worker, self.every_s = label, job, worker, every_s
        self.lab, self.upper_bound = lab, upper_bound

    def __call__(self, step, total_steps, displacement, force, elapsed_s):
        if not self._due(step, total_steps):
            return
        self._send({"job": self.job, "label": self.label, "step": int(step),
                    "total": 0 if self.lab else int(total_steps), "elapsed_s": float(elapsed_s),
                    "upper_bound": self.upper_bound})

    def done(self):
        pass

    def finish(self):
        self._send({"job": self.job, "finished": True})

    def _send(self, msg):
        try:
            self.worker.log_event(TOPIC, msg)
        except Exception:                   # progress is a courtesy: it never stops a run
            pass


class ProgressPrinter(_Throttled):
    """Callable matching the solvers' progress(step, total_steps, displacement, force, elapsed_s).

    On a terminal it rewrites one line; otherwise (logs, CI) it prints a line every `every_s` seconds.
    """

    def __init__(self, label, stream=None, every_s=5.0, upper_bound=False, lab=False):
        self.label = label
        # a virtual lab test reports (step, total or 0, axial strain, axial stress in Pa, elapsed): it runs until
        # its peak has passed, so it has no step total to estimate from
        self.lab = lab
        # a test that stops at its first chip ends at an unknown step: its time left is at most the estimate
        self.upper_bound = upper_bound
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.every_s = 0.25 if self.tty else every_s

    def __call__(self, step, total_steps, displacement, force, elapsed_s):
        if not self._due(step, total_steps):
            return
        if self.lab:
            line = (f"{self.label}: step {step}  strain {displacement:8.2e}  sigma1 {force / 1e6:7.2f} MPa  "
                    f"{elapsed_s:7.1f} s elapsed (runs until the peak has passed)")
            self.stream.write(("\r" + line + "\033[K") if self.tty else line + "\n")
            self.stream.flush()
            return
        frac = step / total_steps if total_steps else 0.0
        left = elapsed_s * (1.0 - frac) / frac if frac > 0 else float("nan")
        line = (f"{self.label}: step {step}/{total_steps} ({frac:5.1%})  travel {displacement * 1e3:6.2f} mm  "
                f"F {force / 1e3:7.3f} kN  {elapsed_s:7.1f} s elapsed  "
                f"{'at most ' if self.upper_bound else '~'}{_fmt(left)} left"
                f"{' (stops at the first chip)' if self.upper_bound else ''}")
        if self.tty:
            self.stream.write("\r" + line + "\033[K")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def done(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _fmt(seconds):
    if seconds != seconds:
        return "?"
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"
