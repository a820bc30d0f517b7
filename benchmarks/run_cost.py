"""What one `rockcut run` costs, per solver, against the baseline-fidelity issue's speed targets: a coarse
indentation at most 5 min (demcut) and 2 min (femcut) on 2 cores, a paper-fidelity linear cut of layer b at
most 20 min per solver.

Each run goes through compare's runner as `rockcut run` makes it (the study's default model, its set-up, the
result folder with its VTK snapshots), after the layer's calibration, which is made first if it is not cached
and is timed on its own. The wall time of the run is split into the solver's stepping (`RunResult.wall_s`)
and everything else (building the packing or the mesh, writing the results). Run it alone on an idle
machine; numba uses every core unless NUMBA_NUM_THREADS says otherwise. Writes
benchmarks/results/run_cost_<fidelity>_<tests>_<layer>.json.

    .venv/bin/python benchmarks/run_cost.py [methods, default dem,fem] [tests, default indentation]
                                            [fidelity, default coarse] [layer, default b]
    .venv/bin/python benchmarks/run_cost.py dem,fem linear_cut paper          # the paper-fidelity cut
"""
import json
import sys
import tempfile
import time
from pathlib import Path

import numba

from compare import runner
from compare.case import load_study

HERE = Path(__file__).resolve().parent
STUDY = HERE.parent / "cases" / "chuanyandong"
# the baseline-fidelity issue's targets, s: (method, test, fidelity) -> at most
TARGET_S = {("dem", "indentation", "coarse"): 300.0, ("fem", "indentation", "coarse"): 120.0,
            ("dem", "linear_cut", "paper"): 1200.0, ("fem", "linear_cut", "paper"): 1200.0}


def main():
    methods = (sys.argv[1] if len(sys.argv) > 1 else "dem,fem").split(",")
    tests = (sys.argv[2] if len(sys.argv) > 2 else "indentation").split(",")
    fidelity = sys.argv[3] if len(sys.argv) > 3 else "coarse"
    layer = sys.argv[4] if len(sys.argv) > 4 else "b"
    study = load_study(STUDY)
    out = {"fidelity": fidelity, "layer": layer, "threads": numba.get_num_threads(), "runs": []}
    for method in methods:
        cached = runner.cached_calibration(study, layer, method, fidelity, 0) is not None
        t0 = time.perf_counter()
        runner.calibration(study, layer, method, fidelity, 0, log=lambda *a: None)
        calibration_s = time.perf_counter() - t0
        for test in tests:
            with tempfile.TemporaryDirectory(prefix="rockcut-run-cost-") as tmp:
                t0 = time.perf_counter()
                summary = runner.run_test(study, layer, method, test, fidelity, Path(tmp) / "run",
                                          log=lambda *a: None)
                total = time.perf_counter() - t0
            target = TARGET_S.get((method, test, fidelity))
            row = {"method": method, "test": test, "calibration_s": calibration_s, "calibration_cached": cached,
                   "run_s": total,
                   "stepping_s": summary["wall_s"], "other_s": total - summary["wall_s"],
                   "steps": summary["steps"], "bodies": summary["n_bodies"],
                   "us_per_body_step": summary["wall_s"] / max(summary["steps"] * summary["n_bodies"], 1) * 1e6,
                   "fmax_kn": summary["fmax_kn"], "target_s": target,
                   "meets_target": None if target is None else total <= target}
            out["runs"].append(row)
            verdict = "" if target is None else (f"  target {target / 60:.0f} min: "
                                                 f"{'met' if row['meets_target'] else 'MISSED'}")
            print(f"{method} {test} {fidelity} layer {layer}: {total:.1f} s "
                  f"(stepping {row['stepping_s']:.1f} s, {row['steps']} steps x {row['bodies']} bodies = "
                  f"{row['us_per_body_step'] * 1e3:.1f} ns per body-step; other {row['other_s']:.1f} s); "
                  f"calibration {calibration_s:.1f} s{' (cached)' if cached else ''}; "
                  f"F-max {row['fmax_kn']:.3f} kN{verdict}", flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    path = HERE / "results" / f"run_cost_{fidelity}_{'_'.join(tests)}_{layer}.json"
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
