"""femcut indentation of the five layers against Table 4 (mean and 95 % CI of its five specimens), through
compare's runner (calibrating at the fidelity first, the calibration cached). The FEM mesh has no random
draw, so each layer gives one F-max; where it falls against the lab's 95 % CI is the result.
Writes benchmarks/results/fem_indent_layers_<fidelity>.json.

    .venv/bin/python benchmarks/fem_indent_layers.py [coarse] [layers, comma-separated]
"""
import json
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
from compare.case import load_study
from compare.runner import run_test
from compare.stats import describe


def main():
    fid = sys.argv[1] if len(sys.argv) > 1 else "coarse"
    study = load_study(HERE.parent / "cases" / "chuanyandong")
    layers = sys.argv[2].split(",") if len(sys.argv) > 2 else list(study.layers)
    out = {}
    for name in layers:
        lab = describe([s.fmax_kn for s in study.specimens if s.layer == name])
        t0 = time.perf_counter()
        s = run_test(study, name, "fem", "indentation", fid, Path("runs/fem_indent") / fid / name, log=lambda *a: None)
        lo, hi = lab.ci95
        out[name] = {"fmax_kn": s["fmax_kn"], "chipped": s["chipped"], "depth_at_fmax_mm": s["depth_at_fmax_mm"],
                     "chip_volume_cm3": s.get("chip_volume_cm3"), "lab_mean_kn": lab.mean, "lab_ci95_kn": [lo, hi],
                     "rel_to_lab_mean": s["fmax_kn"] / lab.mean - 1, "inside_ci95": lo <= s["fmax_kn"] <= hi,
                     "n_elements": s["n_bodies"], "steps": s["steps"], "wall_s": time.perf_counter() - t0,
                     "calibration": s["calibration"]}
        print(f"{name}: FEM F-max {s['fmax_kn']:.2f} kN at {s['depth_at_fmax_mm']:.2f} mm "
              f"({'chip' if s['chipped'] else 'NO chip'}, {out[name]['chip_volume_cm3'] or 0:.2f} cm3)  "
              f"Table 4 {lab.mean:.2f} (95 % CI {lo:.2f}-{hi:.2f}): {100 * out[name]['rel_to_lab_mean']:+.0f} %, "
              f"{'inside' if out[name]['inside_ci95'] else 'OUTSIDE'} the CI; {s['steps']} steps, "
              f"{out[name]['wall_s']:.0f} s", flush=True)
    (HERE / "results").mkdir(exist_ok=True)
    (HERE / "results" / f"fem_indent_layers_{fid}.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
