"""Indentation of the five layers against Table 4 (mean and 95 % CI of five specimens), five seeds per
layer through compare's runner (calibrating at the fidelity first). Writes
benchmarks/results/dem_indent_layers_<fidelity>.json.

    NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/dem_indent_layers.py [smoke] [nseeds]
"""
import json
import sys
from pathlib import Path

import numpy as np
from scipy import stats

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
from compare.case import load_study          # noqa: E402
from compare.runner import run_test          # noqa: E402

TABLE4 = {"bU": 2.22, "b": 1.47, "bD": 1.85, "a": 1.86, "aD": 2.23}


def main():
    fid = sys.argv[1] if len(sys.argv) > 1 else "smoke"
    ns = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    out = {}
    for L in TABLE4:
        f = []
        for seed in range(ns):
            s = run_test(study, L, "dem", "indentation", fid, Path("/tmp/dem_indent") / fid / L / str(seed),
                         seed=seed, log=lambda *a: None)
            f.append(s["fmax_kn"])
        f = np.array(f)
        half = stats.t.ppf(0.975, ns - 1) * f.std(ddof=1) / np.sqrt(ns) if ns > 1 else float("nan")
        out[L] = {"fmax_kn": f.tolist(), "mean": float(f.mean()), "ci95": float(half), "table4_mean": TABLE4[L]}
        print(f"{L}: DEM fmax {f.mean():.2f} +- {half:.2f} kN (n={ns})  Table 4 mean {TABLE4[L]}", flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"dem_indent_layers_{fid}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
