"""`rockcut run` / `rockcut compare` over several layers and seeds (--layers all|L,... --seeds 0-4): one batch
through compare/batch.py, each run's files copied under --out, and one summary table at the end (mean and
Student-t 95 % CI over the seeds, compare/stats.py describe())."""
from __future__ import annotations

import math
from pathlib import Path

from .batch import Job, cache_dir, run_batch
from .provenance import provenance
from .runner import write_json
from .stats import describe

SUMMARY = {"indentation": (("fmax_kn", "F-max kN"), ("depth_at_fmax_mm", "depth mm"), ("volume_cm3", "V cm3")),
           "linear_cut": (("fmax_kn", "F-bar-max kN"), ("fmean_kn", "mean Fc kN"), ("volume_cm3", "V cm3"),
                          ("se_kwh_m3", "SE kWh/m3"), ("icr_m3_h", "ICR m3/h"))}


def batch_jobs(study, layers, methods, tests, fidelity, seeds, velocity=None):
    return [Job.make("run", study.folder, layer, m, t, fidelity, seed=s, velocity=velocity, model=study.model_overrides)
            for layer in layers for m in methods for t in tests for s in seeds]


def summarize(entries):
    """[{layer, method, test, n, failed, not_run, metrics: {key: {mean, ci95, n}}}] over the seeds of each group:
    `failed` names the runs that ended in an error, `not_run` those an interrupt left unmade."""
    groups = {}
    for e in entries:
        j = e["job"]
        groups.setdefault((j.layer, j.method, j.test), []).append(e)
    rows = []
    for (layer, method, test), es in groups.items():
        ok = [e["result"] for e in es if e["result"] is not None]
        metrics = {}
        for key, _ in SUMMARY[test]:
            vals = [r.get(key) for r in ok if isinstance(r.get(key), (int, float)) and math.isfinite(r.get(key))]
            s = describe(vals)
            metrics[key] = {"mean": s.mean, "ci95": list(s.ci95), "n": s.n}
        rows.append({"layer": layer, "method": method, "test": test, "seeds": [e["job"].seed for e in es],
                     "n": len(ok), "failed": [e["job"].label + ": " + e["error"] for e in es
                                              if e["result"] is None and e["error"]],
                     "not_run": [e["job"].label for e in es if e["result"] is None and not e["error"]],
                     "metrics": metrics})
    return rows


def _cell(m):
    if m["n"] == 0 or m["mean"] is None or not math.isfinite(m["mean"]):
        return "-"
    if m["n"] < 2:
        return f"{m['mean']:.3g}"
    return f"{m['mean']:.3g} [{m['ci95'][0]:.3g}, {m['ci95'][1]:.3g}]"


def format_summary(rows, study=None):
    lines = []
    for test in ("indentation", "linear_cut"):
        sub = [r for r in rows if r["test"] == test]
        if not sub:
            continue
        cols = SUMMARY[test]
        extra = "lab F-max kN (95 % CI)" if test == "indentation" else ""
        lines.append(f"{test}: mean [95 % CI over seeds]")
        lines.append(f"  {'layer':<6}{'method':<7}{'n':>3}  " + "".join(f"{label:<24}" for _, label in cols) + extra)
        for r in sub:
            ref = ""
            if test == "indentation" and study is not None:
                s = describe([x.fmax_kn for x in study.specimens_of(r["layer"])])
                ref = f"{s.mean:.2f} [{s.ci95[0]:.2f}, {s.ci95[1]:.2f}]" if s.n >= 2 else f"{s.mean:.2f}"
            lines.append(f"  {r['layer']:<6}{r['method']:<7}{r['n']:>3}  " +
                         "".join(f"{_cell(r['metrics'][k]):<24}" for k, _ in cols) + ref)
        lines.append("")
    fails = [f for r in rows for f in r["failed"]]
    if fails:
        lines.append(f"{len(fails)} run(s) failed:")
        lines += [f"  {f}" for f in fails]
    unmade = [f for r in rows for f in r["not_run"]]
    if unmade:
        lines.append(f"{len(unmade)} run(s) not made (interrupted; the same command resumes):")
        lines += [f"  {f}" for f in unmade]
    return "\n".join(lines).rstrip()


def run_and_summarize(study, layers, methods, tests, fidelity, seeds, out, scheduler=None, workers=None, velocity=None,
                      log=print, label="batch"):
    """Run the batch, copy each run's result.json and history.csv under out/<layer>/<method>_<test>_s<seed>/,
    write out/summary.json, print the table. Returns (rows, stats)."""
    from .batch import connect
    jobs = batch_jobs(study, layers, methods, tests, fidelity, seeds, velocity)
    client = None
    if scheduler is None:
        from .batch import cached, job_key
        if any(cached(job_key(j, study)) is None for j in jobs):
            client = connect(None, workers)
    try:
        entries, stats = run_batch(jobs, scheduler=scheduler, workers=workers, client=client, label=label)
    finally:
        if client is not None:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
    out = Path(out)
    for e in entries:
        if e["result"] is None:
            continue
        j = e["job"]
        folder = out / j.layer / f"{j.method}_{j.test}_s{j.seed}"
        folder.mkdir(parents=True, exist_ok=True)
        write_json(folder / "result.json", e["result"])
        hist = cache_dir() / e["key"] / "history.csv"
        if hist.is_file():
            (folder / "history.csv").write_text(hist.read_text())
    rows = summarize(entries)
    out.mkdir(parents=True, exist_ok=True)
    summary = {"rows": rows, "batch": stats, "interrupted": bool(stats.get("interrupted")),
               "provenance": provenance(None, None, None)}
    if summary["interrupted"]:
        summary["partial"] = "interrupted: runs missing from rows were not made; the same command resumes"
    write_json(out / "summary.json", summary)
    log(format_summary(rows, study))
    log(f"{stats['runs']} run(s) made, {stats['cached']} from the cache, {stats['failed']} failed, "
        f"{stats['wall_s']:.0f} s -> {out}/summary.json")
    return rows, stats
